// Ray/triangle intersection shared by the garment module's drape and motion checks (internal).
#pragma once

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace figurine::garment::detail {

// Möller & Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection", both faces: the ray
// parameter t >= 0 of the hit o + t d on triangle (a, b, c), or a negative value for none.
// `min_det` rejects rays (nearly) parallel to the triangle's plane.
inline float rayTriangle(const glm::vec3& o, const glm::vec3& d, const glm::vec3& a, const glm::vec3& b,
                         const glm::vec3& c, float min_det) {
  const glm::vec3 e1 = b - a, e2 = c - a;
  const glm::vec3 pv = glm::cross(d, e2);
  const float det = glm::dot(e1, pv);
  if (std::fabs(det) < min_det) return -1.0f;
  const float inv = 1.0f / det;
  const glm::vec3 tv = o - a;
  const float u = glm::dot(tv, pv) * inv;
  if (u < 0.0f || u > 1.0f) return -1.0f;
  const glm::vec3 qv = glm::cross(tv, e1);
  const float v = glm::dot(d, qv) * inv;
  if (v < 0.0f || u + v > 1.0f) return -1.0f;
  const float t = glm::dot(e2, qv) * inv;
  return t >= 0.0f ? t : -1.0f;
}

}  // namespace figurine::garment::detail
