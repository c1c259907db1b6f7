// Angle-weighted pseudonormals of a triangle mesh for inside/outside signs (internal).
//
// Bærentzen & Aanæs 2005, "Signed distance computation using the angle weighted pseudonormal"
// (IEEE TVCG 11(3)): the sign of p − q, q the closest point of a closed mesh to p, is the sign of
// (p − q) · n(q), where n is the pseudonormal of the feature q lies on: the face normal inside a
// face, the sum of the two face normals on an edge (each face's angle there is π), and at a
// vertex the sum of the incident unit face normals weighted by their angles at the vertex (their
// Theorem 1). One face's normal is not enough where q lies on an edge or vertex: beside a crease
// whose faces turn by more than 90°, a point outside can be behind the face that happened to be
// found first.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace figurine::garment::detail {

class PseudoNormals {
 public:
  /// Builds them for triangles T (3 indices each) over positions P. Vertices at the same position
  /// (a mesh split at texture seams, a garment's welded copies) share one vertex normal.
  PseudoNormals(const std::vector<glm::vec3>& P, const std::vector<std::uint32_t>& T) {
    // One id per distinct position (exact equality: split copies carry identical coordinates).
    struct Hash {
      std::size_t operator()(const glm::vec3& v) const {
        std::size_t h = 1469598103934665603ull;
        for (int k = 0; k < 3; ++k) {
          std::uint32_t bits;
          const float f = v[k] == 0.0f ? 0.0f : v[k];  // +0 and -0 alike
          static_assert(sizeof(bits) == sizeof(f));
          std::memcpy(&bits, &f, sizeof(bits));
          h = (h ^ bits) * 1099511628211ull;
        }
        return h;
      }
    };
    std::unordered_map<glm::vec3, std::uint32_t, Hash> ids;
    m_id.resize(P.size());
    for (std::size_t v = 0; v < P.size(); ++v)
      m_id[v] = ids.emplace(P[v], static_cast<std::uint32_t>(ids.size())).first->second;
    m_vertex.assign(ids.size(), glm::vec3(0.0f));
    m_face.resize(T.size() / 3);
    for (std::size_t t = 0; t + 2 < T.size(); t += 3) {
      const glm::vec3 c = glm::cross(P[T[t + 1]] - P[T[t]], P[T[t + 2]] - P[T[t]]);
      const float l = glm::length(c);
      const glm::vec3 n = l > 0.0f ? c / l : glm::vec3(0.0f);
      m_face[t / 3] = n;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = T[t + static_cast<std::size_t>(k)];
        const glm::vec3 e1 = P[T[t + static_cast<std::size_t>((k + 1) % 3)]] - P[i];
        const glm::vec3 e2 = P[T[t + static_cast<std::size_t>((k + 2) % 3)]] - P[i];
        const float l1 = glm::length(e1), l2 = glm::length(e2);
        if (!(l1 > 0.0f) || !(l2 > 0.0f)) continue;
        const float angle = std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0f, 1.0f));
        m_vertex[m_id[i]] += angle * n;
        m_edge[edgeKey(m_id[i], m_id[T[t + static_cast<std::size_t>((k + 1) % 3)]])] += n;
      }
    }
  }

  /// The pseudonormal (not normalised) at point q of triangle number `tri` (corners
  /// T[3 tri .. 3 tri + 2]), q being the closest point of that triangle to some query point.
  glm::vec3 at(const std::vector<glm::vec3>& P, const std::vector<std::uint32_t>& T, std::uint32_t tri,
               const glm::vec3& q) const {
    const std::uint32_t i[3] = {T[3 * tri], T[3 * tri + 1], T[3 * tri + 2]};
    // Barycentric coordinates of q (Ericson 2005, "Real-Time Collision Detection" §3.4).
    const glm::vec3 v0 = P[i[1]] - P[i[0]], v1 = P[i[2]] - P[i[0]], v2 = q - P[i[0]];
    const float d00 = glm::dot(v0, v0), d01 = glm::dot(v0, v1), d11 = glm::dot(v1, v1);
    const float d20 = glm::dot(v2, v0), d21 = glm::dot(v2, v1);
    const float den = d00 * d11 - d01 * d01;
    if (!(den > 0.0f)) return m_face[tri];
    const float b1 = (d11 * d20 - d01 * d21) / den, b2 = (d00 * d21 - d01 * d20) / den;
    const float b[3] = {1.0f - b1 - b2, b1, b2};
    // A coordinate within kFeatureEps of 0: q is on the edge opposite that corner.
    constexpr float kFeatureEps = 1e-5f;
    int zero = 0, last_zero = -1, last_nonzero = -1;
    for (int k = 0; k < 3; ++k) {
      if (b[k] <= kFeatureEps) { ++zero; last_zero = k; }
      else last_nonzero = k;
    }
    if (zero >= 2 && last_nonzero >= 0) return m_vertex[m_id[i[last_nonzero]]];
    if (zero == 1) {
      const auto it = m_edge.find(edgeKey(m_id[i[(last_zero + 1) % 3]], m_id[i[(last_zero + 2) % 3]]));
      if (it != m_edge.end()) return it->second;
    }
    return m_face[tri];
  }

 private:
  static std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  }
  std::vector<std::uint32_t> m_id;   // vertex -> distinct position
  std::vector<glm::vec3> m_vertex;   // per distinct position: Σ angle · unit face normal
  std::vector<glm::vec3> m_face;     // per triangle: unit normal
  std::unordered_map<std::uint64_t, glm::vec3> m_edge;  // per edge: Σ unit normals of its faces
};

}  // namespace figurine::garment::detail
