#include "engine/camera.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace figurine::engine {

void Bounds::add(const glm::vec3& p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}

void Bounds::add(const Bounds& b) {
  if (b.empty()) return;
  add(b.min);
  add(b.max);
}

const char* viewName(View v) {
  switch (v) {
    case View::kFront: return "front";
    case View::kSide: return "side";
    case View::kBack: return "back";
    case View::kThreeQuarter: return "three-quarter";
  }
  return "front";
}

std::optional<View> parseView(const std::string& name) {
  for (View v : {View::kFront, View::kSide, View::kBack, View::kThreeQuarter}) {
    if (name == viewName(v)) return v;
  }
  return std::nullopt;
}

void OrbitCamera::setView(View v) {
  switch (v) {
    case View::kFront: yaw_deg = 0; pitch_deg = 5; break;
    case View::kSide: yaw_deg = 90; pitch_deg = 5; break;
    case View::kBack: yaw_deg = 180; pitch_deg = 5; break;
    case View::kThreeQuarter: yaw_deg = 35; pitch_deg = 12; break;
  }
}

glm::vec3 OrbitCamera::eye() const {
  const float yaw = glm::radians(yaw_deg), pitch = glm::radians(pitch_deg);
  const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  return target + dir * distance_m;
}

glm::mat4 OrbitCamera::view() const { return glm::lookAt(eye(), target, glm::vec3(0, 1, 0)); }

glm::mat4 OrbitCamera::projection(float aspect, float near_m, float far_m) const {
  glm::mat4 p = glm::perspectiveRH_ZO(glm::radians(fov_y_deg), aspect, near_m, far_m);
  p[1][1] *= -1.0f;  // Vulkan clip space has y pointing down
  return p;
}

void OrbitCamera::frame(const Bounds& b, float aspect, float margin) {
  if (b.empty()) return;
  target = b.center();
  // Fit the 8 bounding-box corners in camera space: for each corner the distance along the view
  // axis at which it touches the vertical or horizontal frustum edge (pinhole model).
  const float yaw = glm::radians(yaw_deg), pitch = glm::radians(pitch_deg);
  const glm::vec3 fwd = -glm::vec3(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                                   std::cos(yaw) * std::cos(pitch));
  const glm::vec3 right = glm::normalize(glm::cross(fwd, glm::vec3(0, 1, 0)));
  const glm::vec3 up = glm::cross(right, fwd);
  const float ty = std::tan(glm::radians(fov_y_deg) * 0.5f) * (1.0f - margin);
  const float tx = ty * aspect;
  float d = 0.1f;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 c((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                      (i & 4) ? b.max.z : b.min.z);
    const glm::vec3 r = c - target;
    const float z = glm::dot(r, fwd);  // positive = farther than the target
    d = std::max(d, std::abs(glm::dot(r, right)) / tx - z);
    d = std::max(d, std::abs(glm::dot(r, up)) / ty - z);
  }
  distance_m = d;
}

}  // namespace figurine::engine
