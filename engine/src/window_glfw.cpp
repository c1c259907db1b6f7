// The only translation unit that knows GLFW: window creation, input and the Vulkan surface.
#include <vulkan/vulkan.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <mutex>

#include "engine/window.hpp"
#include "vk_util.hpp"

namespace figurine::engine {
namespace {

class GlfwWindow final : public Window {
 public:
  ~GlfwWindow() override {
    if (m_window) glfwDestroyWindow(m_window);
    glfwTerminate();
  }

  core::Status init(const Desc& desc) {
    glfwSetErrorCallback([](int, const char*) {});
    if (!glfwInit()) {
      return core::Status::deviceError("cannot open a window: no display (set DISPLAY or use xvfb-run)");
    }
    if (!glfwVulkanSupported()) {
      return core::Status::deviceError("cannot open a window: GLFW finds no Vulkan loader");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    m_window = glfwCreateWindow(desc.width, desc.height, desc.title.c_str(), nullptr, nullptr);
    if (!m_window) return core::Status::deviceError("glfwCreateWindow failed");
    glfwSetWindowUserPointer(m_window, this);
    glfwSetScrollCallback(m_window, [](GLFWwindow* w, double, double dy) {
      static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w))->m_input.scroll += dy;
    });
    glfwSetKeyCallback(m_window, [](GLFWwindow* w, int key, int, int action, int) {
      if (action != GLFW_PRESS) return;
      auto* self = static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w));
      if (key == GLFW_KEY_ESCAPE) {
        self->m_input.keys.push_back(27);
      } else if (key >= GLFW_KEY_SPACE && key <= GLFW_KEY_Z) {
        self->m_input.keys.push_back(key);
      }
    });
    glfwGetCursorPos(m_window, &m_last_x, &m_last_y);
    return core::Status::ok();
  }

  WindowInput pollEvents() override {
    glfwPollEvents();
    double x = 0, y = 0;
    glfwGetCursorPos(m_window, &x, &y);
    const double dx = x - m_last_x, dy = y - m_last_y;
    m_last_x = x;
    m_last_y = y;
    if (glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
      m_input.drag_dx += dx;
      m_input.drag_dy += dy;
    }
    if (glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
        glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) {
      m_input.pan_dx += dx;
      m_input.pan_dy += dy;
    }
    WindowInput out = std::move(m_input);
    m_input = WindowInput{};
    return out;
  }

  void waitEvents() override { glfwWaitEventsTimeout(0.1); }
  bool shouldClose() const override { return glfwWindowShouldClose(m_window); }
  void requestClose() override { glfwSetWindowShouldClose(m_window, GLFW_TRUE); }
  void framebufferSize(int& width, int& height) const override {
    glfwGetFramebufferSize(m_window, &width, &height);
  }
  void setTitle(const std::string& title) override { glfwSetWindowTitle(m_window, title.c_str()); }

  std::vector<std::string> requiredInstanceExtensions() const override {
    std::uint32_t n = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&n);
    std::vector<std::string> out;
    for (std::uint32_t i = 0; i < n; ++i) out.emplace_back(names[i]);
    return out;
  }

  core::Status createSurface(void* vk_instance, void* vk_surface_out) const override {
    return vk::check(glfwCreateWindowSurface(static_cast<VkInstance>(vk_instance), m_window, nullptr,
                                             static_cast<VkSurfaceKHR*>(vk_surface_out)),
                     "glfwCreateWindowSurface");
  }

 private:
  GLFWwindow* m_window = nullptr;
  WindowInput m_input;
  double m_last_x = 0, m_last_y = 0;
};

}  // namespace

core::Result<std::unique_ptr<Window>> Window::create(const Desc& desc) {
  auto w = std::make_unique<GlfwWindow>();
  FIG_RETURN_IF_ERROR(w->init(desc));
  return std::unique_ptr<Window>(std::move(w));
}

}  // namespace figurine::engine
