#include "avatar/mesh_ops.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace figurine::avatar {
namespace {

/// Does the segment p->q cross triangle (a, b, c) strictly inside both? (Moller & Trumbore 1997.)
bool segmentHitsTriangle(glm::dvec3 p, glm::dvec3 q, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 d = q - p, e1 = b - a, e2 = c - a;
  const glm::dvec3 h = glm::cross(d, e2);
  const double det = glm::dot(e1, h);
  if (std::abs(det) < 1e-18) return false;
  const double inv = 1.0 / det;
  const glm::dvec3 s = p - a;
  const double u = inv * glm::dot(s, h);
  if (u <= 0.0 || u >= 1.0) return false;
  const glm::dvec3 qv = glm::cross(s, e1);
  const double v = inv * glm::dot(d, qv);
  if (v <= 0.0 || u + v >= 1.0) return false;
  const double t = inv * glm::dot(e2, qv);
  return t > 0.0 && t < 1.0;
}

}  // namespace

std::vector<TrianglePair> findSelfIntersections(std::span<const glm::vec3> pos,
                                                std::span<const std::uint32_t> idx, float cell_m,
                                                std::size_t max_pairs) {
  std::vector<TrianglePair> out;
  const std::size_t nt = idx.size() / 3;
  if (nt == 0 || cell_m <= 0.0f) return out;
  auto key = [](int x, int y, int z) {
    return (std::int64_t(x & 0x1fffff) << 42) | (std::int64_t(y & 0x1fffff) << 21) | std::int64_t(z & 0x1fffff);
  };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  std::vector<std::array<int, 6>> boxes(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    glm::vec3 lo = pos[idx[3 * t]], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = glm::min(lo, pos[idx[3 * t + k]]);
      hi = glm::max(hi, pos[idx[3 * t + k]]);
    }
    auto& bx = boxes[t];
    for (int k = 0; k < 3; ++k) {
      bx[k] = int(std::floor(lo[k] / cell_m));
      bx[k + 3] = int(std::floor(hi[k] / cell_m));
    }
    for (int x = bx[0]; x <= bx[3]; ++x)
      for (int y = bx[1]; y <= bx[4]; ++y)
        for (int z = bx[2]; z <= bx[5]; ++z) grid[key(x, y, z)].push_back(std::uint32_t(t));
  }
  std::vector<std::uint32_t> stamp(nt, UINT32_MAX);
  for (std::uint32_t a = 0; a < nt; ++a) {
    const auto& bx = boxes[a];
    for (int x = bx[0]; x <= bx[3]; ++x)
      for (int y = bx[1]; y <= bx[4]; ++y)
        for (int z = bx[2]; z <= bx[5]; ++z) {
          auto it = grid.find(key(x, y, z));
          if (it == grid.end()) continue;
          for (std::uint32_t b : it->second) {
            if (b <= a || stamp[b] == a) continue;
            stamp[b] = a;
            const std::uint32_t* A = &idx[3 * a];
            const std::uint32_t* B = &idx[3 * b];
            bool shared = false;
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j) shared = shared || A[i] == B[j];
            if (shared) continue;
            bool hit = false;
            for (int k = 0; k < 3 && !hit; ++k) {
              hit = segmentHitsTriangle(pos[A[k]], pos[A[(k + 1) % 3]], pos[B[0]], pos[B[1]], pos[B[2]]) ||
                    segmentHitsTriangle(pos[B[k]], pos[B[(k + 1) % 3]], pos[A[0]], pos[A[1]], pos[A[2]]);
            }
            if (hit) {
              out.push_back({a, b});
              if (out.size() >= max_pairs) return out;
            }
          }
        }
  }
  return out;
}

}  // namespace figurine::avatar
