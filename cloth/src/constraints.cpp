#include "cloth/constraints.hpp"

#include <algorithm>

namespace figurine::cloth {

namespace {

// One chunk of a batch: small enough that its scratch stays in L1 next to the positions.
inline __attribute__((always_inline)) void projectChunk(const DistanceBatch& batch, std::size_t b, std::size_t m, glm::vec3* x,
                  const float* w, float* tmp) {
  float* dx = tmp;
  float* dy = tmp + m;
  float* dz = tmp + 2 * m;
  float* sc = tmp + 3 * m;
  const std::uint32_t* bi = batch.i + b;
  const std::uint32_t* bj = batch.j + b;
  for (std::size_t k = 0; k < m; ++k) {
    const glm::vec3 d = x[bi[k]] - x[bj[k]];
    dx[k] = d.x;
    dy[k] = d.y;
    dz[k] = d.z;
  }
  // Δλ/|d| per constraint (so that Δx = w Δλ d/|d| needs no further division); branch-free so
  // that it vectorises (the cloth target builds with -fno-math-errno for this loop).
  const float* rest = batch.rest_length_m + b;
  const float* inv_den = batch.inv_denominator + b;
  for (std::size_t k = 0; k < m; ++k) {
    const float len2 = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
    const float len = std::sqrt(len2);
    // For coincident particles (|d| → 0) the correction w·Δλ·d/|d| stays bounded by the rest
    // length, and is 0 for d = 0 exactly.
    sc[k] = (rest[k] - len) * inv_den[k] / std::max(len, kDegenerateLength_m);
  }
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t i = bi[k], j = bj[k];
    const glm::vec3 d(dx[k], dy[k], dz[k]);
    x[i] += (w[i] * sc[k]) * d;
    x[j] -= (w[j] * sc[k]) * d;
  }
}

}  // namespace

__attribute__((target_clones("avx2", "default")))
void projectDistanceBatch(const DistanceBatch& batch, glm::vec3* x, const float* w, float* tmp) {
  constexpr std::size_t kChunk = 256;
  for (std::size_t b = 0; b < batch.count; b += kChunk)
    projectChunk(batch, b, std::min(kChunk, batch.count - b), x, w, tmp);
}

}  // namespace figurine::cloth
