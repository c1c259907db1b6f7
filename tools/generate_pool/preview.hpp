// A tiny software rasteriser for looking at pool members before (and besides) the Vulkan
// renderer: orthographic front, side, back and three-quarter views, Lambert-shaded, as one PNG.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/vec3.hpp>

#include "core/status.hpp"

namespace figurine::tools {

/// Renders the triangles (indices into `positions`, metres, Y up, +Z front) from four sides into
/// one PNG of 4 panels of `panel_h / 2` x `panel_h` pixels.
core::Status writePreview(const std::vector<glm::vec3>& positions,
                          const std::vector<std::uint32_t>& indices,
                          const std::filesystem::path& png, int panel_h = 600);

}  // namespace figurine::tools
