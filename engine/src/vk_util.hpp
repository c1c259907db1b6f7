// Engine-internal Vulkan helpers: VkResult checking into core::Status, buffers, images.
#pragma once

#include <vulkan/vulkan.h>

#include <cstring>
#include <string>

#include "core/status.hpp"

namespace figurine::engine::vk {

/// Name of a VkResult ("VK_ERROR_DEVICE_LOST").
const char* resultName(VkResult r);

inline core::Status check(VkResult r, const char* what) {
  if (r == VK_SUCCESS) return core::Status::ok();
  return core::Status::deviceError(std::string(what) + " failed: " + resultName(r));
}

}  // namespace figurine::engine::vk

/// Returns a kDeviceError Status from the enclosing function when a Vulkan call fails.
#define FIG_VK(call) FIG_RETURN_IF_ERROR(::figurine::engine::vk::check((call), #call))
