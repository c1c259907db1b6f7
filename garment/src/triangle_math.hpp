// Small triangle helpers shared by the garment module's sources (internal).
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace figurine::garment::detail {

inline bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Barycentric coordinates of p (on or near the plane of a, b, c), Ericson 2005 §3.4.
inline glm::vec3 barycentric(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 v0 = b - a, v1 = c - a, v2 = p - a;
  const float d00 = glm::dot(v0, v0), d01 = glm::dot(v0, v1), d11 = glm::dot(v1, v1);
  const float d20 = glm::dot(v2, v0), d21 = glm::dot(v2, v1);
  const float den = d00 * d11 - d01 * d01;
  if (!(std::fabs(den) > 1e-30f)) return {1.0f, 0.0f, 0.0f};  // degenerate triangle: its first corner
  const float v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1.0f - v - w, v, w};
}

}  // namespace figurine::garment::detail
