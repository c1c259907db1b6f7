// The engine tests' "test tube": a vertical tube of rings x segments quads around the y axis,
// skinned to two joints blended over part of its height, with three morph targets (a bulge with
// normal deltas, a shift in +x and an all-zero target). Each test picks its height, radius profile
// and blend band through TubeShape.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/gtc/type_precision.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace figurine::engine {

/// Radius at height fraction s in [0, 1]: radius_m + wave_m * sin(wave_freq * s); joint 1's weight
/// clamp((s - blend_start) * blend_scale, 0, 1), joint 0's the rest.
struct TubeShape {
  float height_m = 1.2f;
  float radius_m = 0.15f;
  float wave_m = 0.0f;
  float wave_freq = 0.0f;
  float blend_start = 0.4f;
  float blend_scale = 5.0f;
};

struct Tube {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> indices;  ///< counter-clockwise seen from outside
  /// Morph targets: a bulge of 8 cm at mid-height (with normal deltas), 10 cm in +x, nothing.
  std::vector<glm::vec3> bulge, bulge_normals, shift, zero;
};

inline Tube makeTube(int rings, int segments, const TubeShape& shape = {}) {
  Tube t;
  for (int r = 0; r <= rings; ++r) {
    const float s = static_cast<float>(r) / static_cast<float>(rings);
    const float radius = shape.radius_m + shape.wave_m * std::sin(shape.wave_freq * s);
    const float w1 = std::clamp((s - shape.blend_start) * shape.blend_scale, 0.0f, 1.0f);
    for (int c = 0; c < segments; ++c) {
      const float a = 6.2831853f * static_cast<float>(c) / static_cast<float>(segments);
      const glm::vec3 n(std::cos(a), 0.0f, std::sin(a));
      t.positions.push_back(glm::vec3(radius * n.x, shape.height_m * s, radius * n.z));
      t.normals.push_back(n);
      t.bulge.push_back(0.08f * std::sin(3.14159265f * s) * n);
      t.bulge_normals.push_back(glm::vec3(0.0f, 0.2f * std::cos(3.14159265f * s), 0.0f));
      t.shift.push_back(glm::vec3(0.1f, 0.0f, 0.0f));
      t.joints.emplace_back(0, 1, 0, 0);
      t.weights.emplace_back(1.0f - w1, w1, 0.0f, 0.0f);
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int c = 0; c < segments; ++c) {
      const auto at = [&](int rr, int cc) {
        return static_cast<std::uint32_t>(rr * segments + (cc % segments));
      };
      t.indices.insert(t.indices.end(), {at(r, c), at(r + 1, c), at(r, c + 1), at(r, c + 1),
                                         at(r + 1, c), at(r + 1, c + 1)});
    }
  }
  t.zero.assign(t.positions.size(), glm::vec3(0.0f));
  return t;
}

}  // namespace figurine::engine
