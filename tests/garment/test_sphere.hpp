// Test meshes for the body-proxy tests (tests/garment): a UV sphere and a brute-force signed
// distance to a triangle mesh, independent of the code under test.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "cloth/constraints.hpp"

namespace figurine::garment::test_mesh {

struct Mesh {
  std::vector<glm::vec3> x;
  std::vector<std::uint32_t> t;
};

// UV sphere of radius r at the origin, counter-clockwise seen from outside.
inline Mesh sphere(int rings, int seg, float r) {
  Mesh m;
  m.x.emplace_back(0.0f, r, 0.0f);
  for (int i = 1; i < rings; ++i)
    for (int s = 0; s < seg; ++s) {
      const float th = 3.14159265f * static_cast<float>(i) / rings, ph = 6.2831853f * static_cast<float>(s) / seg;
      m.x.emplace_back(r * std::sin(th) * std::cos(ph), r * std::cos(th), r * std::sin(th) * std::sin(ph));
    }
  m.x.emplace_back(0.0f, -r, 0.0f);
  const auto ring = [&](int i, int s) { return static_cast<std::uint32_t>(1 + (i - 1) * seg + (s % seg)); };
  const auto south = static_cast<std::uint32_t>(m.x.size() - 1);
  for (int s = 0; s < seg; ++s) m.t.insert(m.t.end(), {0u, ring(1, s + 1), ring(1, s)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int s = 0; s < seg; ++s) {
      const auto a = ring(i, s), b = ring(i, s + 1), c = ring(i + 1, s), d = ring(i + 1, s + 1);
      m.t.insert(m.t.end(), {a, b, c, b, d, c});
    }
  for (int s = 0; s < seg; ++s) m.t.insert(m.t.end(), {south, ring(rings - 1, s), ring(rings - 1, s + 1)});
  return m;
}

// Signed distance of p to the closest of the mesh's triangles, positive in front of it (brute force).
inline float signedDistance(const std::vector<glm::vec3>& X, const std::vector<std::uint32_t>& T, const glm::vec3& p) {
  float best = 1e30f, sd = 0.0f;
  for (std::size_t t = 0; t + 2 < T.size(); t += 3) {
    const glm::vec3 a = X[T[t]], b = X[T[t + 1]], c = X[T[t + 2]];
    const glm::vec3 q = cloth::closestPointOnTriangle(p, a, b, c);
    const float d2 = glm::dot(p - q, p - q);
    if (d2 < best) {
      best = d2;
      const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
      sd = glm::dot(p - q, n) >= 0.0f ? std::sqrt(d2) : -std::sqrt(d2);
    }
  }
  return sd;
}

}  // namespace figurine::garment::test_mesh
