#include "garment/body_proxy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "cloth/constraints.hpp"
#include "triangle_grid.hpp"

namespace figurine::garment {
namespace {

using core::Status;

// A symmetric 4x4 quadric (Garland & Heckbert 1997, §5: Q = Σ p pᵀ over the planes p = (n, d)
// of the triangles around a vertex; the error of a position v is vᵀ Q v, the sum of its squared
// distances to those planes), stored as its 10 distinct entries.
struct Quadric {
  double q[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  void addPlane(const glm::dvec3& n, double d) {
    const double a = n.x, b = n.y, c = n.z;
    q[0] += a * a; q[1] += a * b; q[2] += a * c; q[3] += a * d;
    q[4] += b * b; q[5] += b * c; q[6] += b * d;
    q[7] += c * c; q[8] += c * d; q[9] += d * d;
  }
  Quadric& operator+=(const Quadric& o) {
    for (int k = 0; k < 10; ++k) q[k] += o.q[k];
    return *this;
  }
  double error(const glm::vec3& p) const {
    const double x = p.x, y = p.y, z = p.z;
    return q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x + q[4] * y * y +
           2 * q[5] * y * z + 2 * q[6] * y + q[7] * z * z + 2 * q[8] * z + q[9];
  }
};

struct Candidate {
  double cost;
  std::uint32_t keep, drop;  // collapse `drop` into `keep`
  std::uint32_t ver_keep, ver_drop;
  glm::vec3 target;
  bool operator>(const Candidate& o) const { return cost > o.cost; }
};

glm::vec3 faceNormal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  return glm::cross(b - a, c - a);
}

}  // namespace

Status BodyProxyOptions::validate() const {
  if (!(target_edge_m >= 0.002f && target_edge_m <= 0.5f))
    return Status::invalidArgument("target_edge_m = " + std::to_string(target_edge_m) + " must be in 0.002..0.5 m");
  if (!(max_plane_error_m > 0.0f && max_plane_error_m <= 0.1f))
    return Status::invalidArgument("max_plane_error_m = " + std::to_string(max_plane_error_m) +
                                   " must be in (0, 0.1] m");
  if (push_rounds < 1 || push_rounds > 16)
    return Status::invalidArgument("push_rounds = " + std::to_string(push_rounds) + " must be in 1..16");
  return Status::ok();
}

core::Result<BodyProxy> buildBodyProxy(std::span<const glm::vec3> positions_m,
                                       std::span<const std::uint32_t> triangles,
                                       const BodyProxyOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  if (triangles.empty() || triangles.size() % 3 != 0)
    return Status::invalidArgument("triangle index count = " + std::to_string(triangles.size()) +
                                   " must be a positive multiple of 3");
  for (std::size_t k = 0; k < triangles.size(); ++k)
    if (triangles[k] >= positions_m.size())
      return Status::invalidArgument("triangle index [" + std::to_string(k) + "] = " + std::to_string(triangles[k]) +
                                     " must be below the vertex count " + std::to_string(positions_m.size()));
  for (std::size_t i = 0; i < positions_m.size(); ++i) {
    const glm::vec3& p = positions_m[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      return Status::invalidArgument("position [" + std::to_string(i) + "] must be finite");
  }
  const std::size_t nv = positions_m.size(), nt = triangles.size() / 3;
  std::vector<glm::vec3> P(positions_m.begin(), positions_m.end());
  std::vector<std::array<std::uint32_t, 3>> T(nt);
  for (std::size_t t = 0; t < nt; ++t) T[t] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
  std::vector<std::uint8_t> alive(nt, 1);
  std::vector<std::vector<std::uint32_t>> vt(nv);  // triangles around each vertex (may hold dead ones)
  for (std::uint32_t t = 0; t < nt; ++t)
    for (std::uint32_t v : T[t]) vt[v].push_back(t);

  // Boundary vertices (an edge used by one triangle) and vertices of degenerate input triangles
  // stay fixed: the proxy keeps the subset's outline, and no collapse has to reason about them.
  std::vector<std::uint8_t> locked(nv, 0);
  {
    std::unordered_map<std::uint64_t, int> edge_use;
    edge_use.reserve(3 * nt);
    for (const auto& t : T)
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = t[static_cast<std::size_t>(e)], b = t[static_cast<std::size_t>((e + 1) % 3)];
        ++edge_use[(static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b)];
      }
    for (const auto& [k, n] : edge_use)
      if (n != 2) {
        locked[k >> 32] = 1;
        locked[k & 0xffffffffu] = 1;
      }
    for (const auto& t : T)
      if (glm::length(faceNormal(P[t[0]], P[t[1]], P[t[2]])) < 1e-12f)
        for (std::uint32_t v : t) locked[v] = 1;
  }
  // Vertex quadrics from the unit planes of their triangles (Garland & Heckbert 1997, eq. 2).
  std::vector<Quadric> Q(nv);
  for (const auto& t : T) {
    const glm::vec3 n = faceNormal(P[t[0]], P[t[1]], P[t[2]]);
    const float len = glm::length(n);
    if (len < 1e-12f) continue;
    const glm::dvec3 u = glm::dvec3(n) / static_cast<double>(len);
    const double d = -glm::dot(u, glm::dvec3(P[t[0]]));
    for (std::uint32_t v : t) Q[v].addPlane(u, d);
  }

  std::vector<std::uint32_t> version(nv, 0);
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> heap;
  const float max_edge = options.target_edge_m;
  auto propose = [&](std::uint32_t a, std::uint32_t b) {
    if (locked[a] && locked[b]) return;
    if (glm::length(P[a] - P[b]) > max_edge) return;
    Quadric q = Q[a];
    q += Q[b];
    // Placement among the two ends and the midpoint (the cheap variant of §4, which keeps the
    // proxy's vertices on the surface where the ends are).
    Candidate best{1e300, a, b, version[a], version[b], P[a]};
    auto consider = [&](std::uint32_t keep, std::uint32_t drop, const glm::vec3& p) {
      const double c = q.error(p);
      if (c < best.cost) best = {c, keep, drop, version[keep], version[drop], p};
    };
    if (!locked[b]) consider(a, b, P[a]);
    if (!locked[a]) consider(b, a, P[b]);
    if (!locked[a] && !locked[b]) consider(a, b, 0.5f * (P[a] + P[b]));
    heap.push(best);
  };
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = T[t][static_cast<std::size_t>(e)], b = T[t][static_cast<std::size_t>((e + 1) % 3)];
      if (a < b) propose(a, b);
    }

  std::vector<std::uint32_t> stamp(nv, 0), ring_a, ring_b;
  std::uint32_t stamp_now = 0;
  auto ring = [&](std::uint32_t v, std::vector<std::uint32_t>& out) {
    out.clear();
    for (std::uint32_t t : vt[v])
      if (alive[t])
        for (std::uint32_t w : T[t])
          if (w != v) out.push_back(w);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  const float min_cos = 0.5f;  // a collapse may turn no surviving triangle by more than 60°
  while (!heap.empty()) {
    const Candidate c = heap.top();
    heap.pop();
    const std::uint32_t a = c.keep, b = c.drop;
    if (version[a] != c.ver_keep || version[b] != c.ver_drop) continue;  // stale
    // Link condition (Dey et al. 1999): the edge's two ends share exactly the two vertices
    // opposite it, so the collapse keeps the surface a manifold.
    ring(a, ring_a);
    ring(b, ring_b);
    if (!std::binary_search(ring_a.begin(), ring_a.end(), b)) continue;  // no longer an edge
    std::size_t shared = 0;
    for (std::uint32_t w : ring_a) shared += std::binary_search(ring_b.begin(), ring_b.end(), w) ? 1 : 0;
    if (shared != 2) continue;
    // Surviving triangles: no flip, no sliver, no edge beyond the target, and the new position
    // within max_plane_error_m of each of their current planes.
    bool ok = true;
    for (std::uint32_t v : {a, b}) {
      for (std::uint32_t t : vt[v]) {
        if (!alive[t]) continue;
        const auto& tr = T[t];
        if ((tr[0] == a || tr[1] == a || tr[2] == a) && (tr[0] == b || tr[1] == b || tr[2] == b)) continue;
        glm::vec3 q[3];
        for (int k = 0; k < 3; ++k) q[k] = (tr[static_cast<std::size_t>(k)] == a || tr[static_cast<std::size_t>(k)] == b) ? c.target : P[tr[static_cast<std::size_t>(k)]];
        const glm::vec3 n0 = faceNormal(P[tr[0]], P[tr[1]], P[tr[2]]);
        const glm::vec3 n1 = faceNormal(q[0], q[1], q[2]);
        const float l0 = glm::length(n0), l1 = glm::length(n1);
        if (l1 < 1e-10f || l0 < 1e-12f || glm::dot(n0, n1) < min_cos * l0 * l1) { ok = false; break; }
        // Sliver guard: area against the longest edge squared (an equilateral triangle has 0.43).
        const float e2 = std::max({glm::dot(q[1] - q[0], q[1] - q[0]), glm::dot(q[2] - q[1], q[2] - q[1]),
                                   glm::dot(q[0] - q[2], q[0] - q[2])});
        if (e2 > max_edge * max_edge || 0.5f * l1 < 0.05f * e2) { ok = false; break; }
        const glm::vec3 p0 = P[tr[0]];
        if (std::abs(glm::dot(c.target - p0, n0)) > options.max_plane_error_m * l0) { ok = false; break; }
      }
      if (!ok) break;
    }
    if (!ok) continue;
    // Collapse b into a.
    P[a] = c.target;
    Q[a] += Q[b];
    for (std::uint32_t t : vt[b]) {
      if (!alive[t]) continue;
      auto& tr = T[t];
      if (tr[0] == a || tr[1] == a || tr[2] == a) {
        alive[t] = 0;
        continue;
      }
      for (auto& w : tr)
        if (w == b) w = a;
      vt[a].push_back(t);
    }
    vt[b].clear();
    ++version[a];
    version[b] = 0xffffffffu;
    auto& lst = vt[a];
    lst.erase(std::remove_if(lst.begin(), lst.end(), [&](std::uint32_t t) { return !alive[t]; }), lst.end());
    ++stamp_now;
    for (std::uint32_t t : lst)
      for (std::uint32_t w : T[t])
        if (w != a && stamp[w] != stamp_now) {
          stamp[w] = stamp_now;
          propose(a, w);
        }
  }

  // Compact.
  BodyProxy proxy;
  std::vector<std::uint32_t> remap(nv, 0xffffffffu);
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (!alive[t]) continue;
    for (std::uint32_t v : T[t]) {
      if (remap[v] == 0xffffffffu) {
        remap[v] = static_cast<std::uint32_t>(proxy.positions_m.size());
        proxy.positions_m.push_back(P[v]);
      }
      proxy.triangles.push_back(remap[v]);
    }
  }

  // Outward push: samples of the original surface (vertices and triangle centroids) in front of
  // the proxy push the corners of their closest proxy triangle out along the corners' normals by
  // the sample's distance over the corner's worst normal alignment (so the triangle's plane moves
  // at least that far), until no sample is in front. Boundary vertices move too: they lie on the
  // original surface but a concave neighbour may need them out.
  std::vector<glm::vec3> samples(positions_m.begin(), positions_m.end());
  for (std::size_t t = 0; t < nt; ++t) {
    const glm::vec3 a = positions_m[triangles[3 * t]], b = positions_m[triangles[3 * t + 1]],
                    cc = positions_m[triangles[3 * t + 2]];
    samples.push_back((a + b + cc) * (1.0f / 3.0f));
  }
  // Only samples on used geometry count (an isolated input vertex is in no triangle).
  std::vector<std::uint8_t> used(nv, 0);
  for (std::uint32_t i : triangles) used[i] = 1;
  // Samples lie within a few millimetres of the proxy (max_plane_error_m per collapse): each
  // one's candidate triangles are those in the 1 cm cells around it, found once on the
  // unpushed proxy and kept over the rounds (the push moves the proxy by millimetres).
  const float cell = 0.01f;
  const float slack = 2e-4f;  // the push overshoots by 0.2 mm so float rounding cannot leave a sample out
  auto& X = proxy.positions_m;
  const auto& PT = proxy.triangles;
  const std::size_t np = X.size();
  std::vector<std::uint32_t> cand_first(1, 0), cand;
  {
    detail::TriangleGrid grid;
    grid.cell = cell;
    grid.insert(X, PT);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (i >= nv || used[i]) {
        const glm::vec3& p = samples[i];
        const std::size_t start = cand.size();
        grid.forEachNear(p, [&](std::uint32_t t) { cand.push_back(t); });
        std::sort(cand.begin() + static_cast<std::ptrdiff_t>(start), cand.end());
        cand.erase(std::unique(cand.begin() + static_cast<std::ptrdiff_t>(start), cand.end()), cand.end());
      }
      cand_first.push_back(static_cast<std::uint32_t>(cand.size()));
    }
  }
  // Signed distance of sample i to its closest candidate triangle (positive in front), or none.
  auto closest = [&](std::size_t i, std::uint32_t& tri_out, float& signed_out) {
    const glm::vec3& s = samples[i];
    float best = 1e30f;
    bool found = false;
    for (std::uint32_t k = cand_first[i]; k < cand_first[i + 1]; ++k) {
      const std::uint32_t t = cand[k];
      const glm::vec3 a = X[PT[3 * t]], b = X[PT[3 * t + 1]], cc = X[PT[3 * t + 2]];
      const glm::vec3 q = cloth::closestPointOnTriangle(s, a, b, cc);
      const float d2 = glm::dot(s - q, s - q);
      if (d2 < best) {
        best = d2;
        found = true;
        tri_out = t;
        const glm::vec3 n = faceNormal(a, b, cc);
        const float len = glm::length(n);
        // The distance along the face normal from the face's plane: how far the plane must move
        // (off the face, at an edge or corner, the same side test as on it).
        signed_out = len > 0.0f ? glm::dot(s - a, n) / len : 0.0f;
      }
    }
    return found;
  };
  std::vector<float> need(np);
  std::vector<glm::vec3> vn(np);
  std::vector<float> align(np);
  for (int round = 0; round < options.push_rounds; ++round) {
    std::fill(need.begin(), need.end(), 0.0f);
    float worst = 0.0f;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      std::uint32_t t = 0;
      float sd = 0.0f;
      if (!closest(i, t, sd) || sd <= 0.0f) continue;
      worst = std::max(worst, sd);
      for (int k = 0; k < 3; ++k) {
        float& nd = need[PT[3 * t + static_cast<std::size_t>(k)]];
        nd = std::max(nd, sd + slack);
      }
    }
    if (worst <= 0.0f) break;
    std::fill(vn.begin(), vn.end(), glm::vec3(0.0f));
    for (std::size_t t = 0; 3 * t + 2 < PT.size(); ++t) {
      const glm::vec3 n = faceNormal(X[PT[3 * t]], X[PT[3 * t + 1]], X[PT[3 * t + 2]]);
      for (int k = 0; k < 3; ++k) vn[PT[3 * t + static_cast<std::size_t>(k)]] += n;
    }
    for (std::size_t v = 0; v < np; ++v) {
      const float l = glm::length(vn[v]);
      vn[v] = l > 0.0f ? vn[v] / l : glm::vec3(0.0f);
    }
    std::fill(align.begin(), align.end(), 1.0f);
    for (std::size_t t = 0; 3 * t + 2 < PT.size(); ++t) {
      glm::vec3 n = faceNormal(X[PT[3 * t]], X[PT[3 * t + 1]], X[PT[3 * t + 2]]);
      const float l = glm::length(n);
      if (l <= 0.0f) continue;
      n /= l;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = PT[3 * t + static_cast<std::size_t>(k)];
        align[v] = std::min(align[v], glm::dot(vn[v], n));
      }
    }
    for (std::size_t v = 0; v < np; ++v)
      if (need[v] > 0.0f) X[v] += vn[v] * (need[v] / std::max(align[v], 0.5f));
  }
  // Final figures against the moved proxy.
  double gap_sum = 0.0;
  std::size_t gap_n = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    std::uint32_t t = 0;
    float sd = 0.0f;
    if (!closest(i, t, sd)) continue;
    if (sd > 0.0f) {
      proxy.max_outside_m = std::max(proxy.max_outside_m, sd);
    } else {
      proxy.max_gap_m = std::max(proxy.max_gap_m, -sd);
      gap_sum += -sd;
      ++gap_n;
    }
  }
  proxy.mean_gap_m = gap_n > 0 ? static_cast<float>(gap_sum / static_cast<double>(gap_n)) : 0.0f;
  return proxy;
}

}  // namespace figurine::garment
