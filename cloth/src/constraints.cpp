#include "cloth/constraints.hpp"

#include <algorithm>

namespace figurine::cloth {

void projectDistanceBatch(const DistanceBatch& batch, glm::vec3* x, const float* w, float* tmp) {
  const std::size_t m = batch.count;
  float* dx = tmp;
  float* dy = tmp + m;
  float* dz = tmp + 2 * m;
  float* sc = tmp + 3 * m;
  for (std::size_t k = 0; k < m; ++k) {
    const glm::vec3 d = x[batch.i[k]] - x[batch.j[k]];
    dx[k] = d.x;
    dy[k] = d.y;
    dz[k] = d.z;
  }
  // Δλ/|d| per constraint (so that Δx = w Δλ d/|d| needs no further division); branch-free so
  // that it vectorises (the cloth target builds with -fno-math-errno for this loop).
  const float* rest = batch.rest_length_m;
  const float* inv_den = batch.inv_denominator;
  for (std::size_t k = 0; k < m; ++k) {
    const float len2 = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    const float len = std::sqrt(len2);
    // For coincident particles (|d| → 0) the correction w·Δλ·d/|d| stays bounded by the rest
    // length, and is 0 for d = 0 exactly.
    sc[k] = (rest[k] - len) * inv_den[k] / std::max(len, kDegenerateLength_m);
  }
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t i = batch.i[k], j = batch.j[k];
    const glm::vec3 d(dx[k], dy[k], dz[k]);
    x[i] += (w[i] * sc[k]) * d;
    x[j] -= (w[j] * sc[k]) * d;
  }
}

}  // namespace figurine::cloth
