// Uniform hash grid of triangles for closest-triangle queries, shared by the garment module's
// drape checks and the body proxy (internal).
#pragma once

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

namespace figurine::garment::detail {

struct TriangleGrid {
  float cell = 0.03f;  ///< cell edge in metres (> 0)
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;

  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x & 0x1fffff) << 42) | (static_cast<std::uint64_t>(y & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(z & 0x1fffff);
  }
  std::int64_t c(float v) const { return static_cast<std::int64_t>(std::floor(v / cell)); }

  // Files each triangle (its number t, corners T[3t..3t+2]) in every cell its bounding box touches.
  void insert(const std::vector<glm::vec3>& P, const std::vector<std::uint32_t>& T) {
    for (std::uint32_t t = 0; 3 * static_cast<std::size_t>(t) + 2 < T.size(); ++t) {
      const glm::vec3 lo = glm::min(glm::min(P[T[3 * t]], P[T[3 * t + 1]]), P[T[3 * t + 2]]);
      const glm::vec3 hi = glm::max(glm::max(P[T[3 * t]], P[T[3 * t + 1]]), P[T[3 * t + 2]]);
      for (std::int64_t x = c(lo.x); x <= c(hi.x); ++x)
        for (std::int64_t y = c(lo.y); y <= c(hi.y); ++y)
          for (std::int64_t z = c(lo.z); z <= c(hi.z); ++z) cells[key(x, y, z)].push_back(t);
    }
  }

  // Calls f(t) for the triangles filed in the 3x3x3 cells around p: with cell >= the search
  // radius, every triangle within it (a triangle in two cells is visited twice).
  template <class F>
  void forEachNear(const glm::vec3& p, F&& f) const {
    const std::int64_t cx = c(p.x), cy = c(p.y), cz = c(p.z);
    for (std::int64_t x = cx - 1; x <= cx + 1; ++x)
      for (std::int64_t y = cy - 1; y <= cy + 1; ++y)
        for (std::int64_t z = cz - 1; z <= cz + 1; ++z) {
          const auto it = cells.find(key(x, y, z));
          if (it == cells.end()) continue;
          for (std::uint32_t t : it->second) f(t);
        }
  }
};

}  // namespace figurine::garment::detail
