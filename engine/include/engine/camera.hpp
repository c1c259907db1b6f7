// Orbit camera with named views and automatic framing of bounds (pure math, no GPU).
#pragma once

#include <optional>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace figurine::engine {

/// Axis-aligned bounds in metres; empty when min > max.
struct Bounds {
  glm::vec3 min{1e30f};
  glm::vec3 max{-1e30f};

  bool empty() const { return min.x > max.x; }
  void add(const glm::vec3& p);
  void add(const Bounds& b);
  glm::vec3 center() const { return (min + max) * 0.5f; }
  glm::vec3 size() const { return empty() ? glm::vec3(0.0f) : max - min; }
};

/// Named views around a figurine whose front faces +Z and whose up is +Y.
enum class View { kFront, kSide, kBack, kThreeQuarter };

/// "front" / "side" / "back" / "three-quarter".
const char* viewName(View v);
/// Parses a view name; nullopt for anything else.
std::optional<View> parseView(const std::string& name);

/// A camera orbiting `target`: yaw about +Y (0 = looking at the front, from +Z), pitch above the
/// horizon, distance in metres.
struct OrbitCamera {
  glm::vec3 target{0.0f, 0.9f, 0.0f};
  float yaw_deg = 0.0f;
  float pitch_deg = 5.0f;
  float distance_m = 3.0f;
  float fov_y_deg = 30.0f;   ///< vertical field of view

  /// Sets yaw and pitch of a named view (front 0°, side 90° (from the figurine's left, +X),
  /// back 180°, three-quarter 35° with 12° pitch).
  void setView(View v);
  /// Moves target and distance so that `b` fills the frame of the given aspect (width / height)
  /// with `margin` (0.1 = 10 %) to spare, at the current yaw and pitch.
  void frame(const Bounds& b, float aspect, float margin = 0.08f);

  glm::vec3 eye() const;
  glm::mat4 view() const;
  /// Vulkan clip space (y down, depth 0..1), near/far fitted to `scene` around the target.
  glm::mat4 projection(float aspect, float near_m, float far_m) const;
};

}  // namespace figurine::engine
