// A desktop window (GLFW, in one source file) with the input the viewer needs. No GLFW or Vulkan
// types leak from here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace figurine::engine {

/// Input gathered since the last pollEvents().
struct WindowInput {
  double drag_dx = 0, drag_dy = 0;  ///< left-button drag in pixels
  double pan_dx = 0, pan_dy = 0;    ///< right/middle-button drag in pixels
  double scroll = 0;                ///< wheel steps (positive = away from the user)
  std::vector<int> keys;            ///< printable keys pressed, as upper-case ASCII; 27 = Escape
};

/// One window; create() fails with kDeviceError when there is no display.
class Window {
 public:
  struct Desc {
    std::string title = "figurine";
    int width = 1280;
    int height = 720;
  };
  static core::Result<std::unique_ptr<Window>> create(const Desc& desc);
  virtual ~Window() = default;

  /// Processes window-system events (non-blocking) and returns the input since the last call.
  virtual WindowInput pollEvents() = 0;
  /// Blocks until an event arrives (used while minimised).
  virtual void waitEvents() = 0;
  virtual bool shouldClose() const = 0;
  virtual void requestClose() = 0;
  /// Framebuffer size in pixels (0 x 0 while minimised).
  virtual void framebufferSize(int& width, int& height) const = 0;
  virtual void setTitle(const std::string& title) = 0;

  /// Opaque hooks for the renderer (engine-internal use).
  virtual std::vector<std::string> requiredInstanceExtensions() const = 0;
  virtual core::Status createSurface(void* vk_instance, void* vk_surface_out) const = 0;
};

}  // namespace figurine::engine
