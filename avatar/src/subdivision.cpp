#include "avatar/subdivision.hpp"

#include <map>
#include <unordered_map>
#include <utility>

namespace figurine::avatar {
namespace {

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}

}  // namespace

core::Status checkClosedManifold(std::size_t vertex_count,
                                 const std::vector<std::array<std::uint32_t, 4>>& quads) {
  // Directed edges must be unique and each must have its reverse: closed and consistently
  // oriented. Then each vertex's incident faces must form a single fan (no pinched vertices).
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(quads.size() * 4);
  for (std::size_t f = 0; f < quads.size(); ++f) {
    for (int k = 0; k < 4; ++k) {
      std::uint32_t a = quads[f][k], b = quads[f][(k + 1) % 4];
      if (a >= vertex_count || b >= vertex_count)
        return core::Status::invalidArgument("quad " + std::to_string(f) + " indexes vertex " +
                                             std::to_string(std::max(a, b)) + " of " +
                                             std::to_string(vertex_count));
      if (a == b) return core::Status::invalidArgument("quad " + std::to_string(f) + " is degenerate");
      std::uint64_t key = (std::uint64_t(a) << 32) | b;
      if (!directed.emplace(key, static_cast<int>(f)).second)
        return core::Status::invalidArgument("edge " + std::to_string(a) + "-" + std::to_string(b) +
                                             " is used twice in the same direction");
    }
  }
  for (const auto& [key, f] : directed) {
    std::uint32_t a = std::uint32_t(key >> 32), b = std::uint32_t(key & 0xffffffffu);
    if (!directed.count((std::uint64_t(b) << 32) | a))
      return core::Status::invalidArgument("edge " + std::to_string(a) + "-" + std::to_string(b) +
                                           " of quad " + std::to_string(f) + " is a boundary edge");
  }
  // Fan check: walking around a vertex from one outgoing edge must visit all its faces.
  std::vector<int> face_count(vertex_count, 0);
  std::unordered_map<std::uint64_t, std::uint32_t> next_out;  // (v, a) -> next neighbour around v
  for (const auto& q : quads) {
    for (int k = 0; k < 4; ++k) {
      std::uint32_t v = q[k], nxt = q[(k + 1) % 4], prv = q[(k + 3) % 4];
      ++face_count[v];
      next_out[(std::uint64_t(v) << 32) | nxt] = prv;  // around v: edge v->nxt, then v->prv
    }
  }
  std::vector<char> seen(vertex_count, 0);
  for (const auto& q : quads) {
    for (int k = 0; k < 4; ++k) {
      std::uint32_t v = q[k];
      if (seen[v]) continue;
      seen[v] = 1;
      std::uint32_t start = q[(k + 1) % 4], cur = start;
      int steps = 0;
      do {
        auto it = next_out.find((std::uint64_t(v) << 32) | cur);
        if (it == next_out.end()) break;
        cur = it->second;
        ++steps;
      } while (cur != start && steps <= face_count[v]);
      if (steps != face_count[v])
        return core::Status::invalidArgument("vertex " + std::to_string(v) +
                                             " is not manifold (its faces form several fans)");
    }
  }
  return core::Status::ok();
}

core::Result<QuadMesh> catmullClark(const QuadMesh& mesh) {
  const std::size_t nv = mesh.vertexCount();
  const int s = mesh.stride;
  if (s <= 0 || mesh.attributes.size() != nv * s)
    return core::Status::invalidArgument("quad mesh: attributes size " +
                                         std::to_string(mesh.attributes.size()) +
                                         " is not a multiple of stride " + std::to_string(s));
  FIG_RETURN_IF_ERROR(checkClosedManifold(nv, mesh.quads));
  const std::size_t nf = mesh.quads.size();

  // Edge numbering in order of first appearance (deterministic).
  std::unordered_map<std::uint64_t, std::uint32_t> edge_index;
  edge_index.reserve(nf * 2);
  std::vector<std::array<std::uint32_t, 2>> edges;
  std::vector<std::array<std::uint32_t, 2>> edge_faces;
  std::vector<std::array<std::uint32_t, 4>> face_edges(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 4; ++k) {
      std::uint32_t a = mesh.quads[f][k], b = mesh.quads[f][(k + 1) % 4];
      auto [it, inserted] = edge_index.emplace(edgeKey(a, b), std::uint32_t(edges.size()));
      if (inserted) {
        edges.push_back({a, b});
        edge_faces.push_back({std::uint32_t(f), std::uint32_t(f)});
      } else {
        edge_faces[it->second][1] = std::uint32_t(f);
      }
      face_edges[f][k] = it->second;
    }
  }
  const std::size_t ne = edges.size();
  QuadMesh out;
  out.stride = s;
  out.attributes.assign((nv + ne + nf) * s, 0.0f);
  const float* in = mesh.attributes.data();
  float* face_pt = out.attributes.data() + (nv + ne) * s;
  float* edge_pt = out.attributes.data() + nv * s;
  float* vert_pt = out.attributes.data();

  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 4; ++k)
      for (int c = 0; c < s; ++c) face_pt[f * s + c] += 0.25f * in[mesh.quads[f][k] * s + c];
  for (std::size_t e = 0; e < ne; ++e)
    for (int c = 0; c < s; ++c)
      edge_pt[e * s + c] = 0.25f * (in[edges[e][0] * s + c] + in[edges[e][1] * s + c] +
                                    face_pt[edge_faces[e][0] * s + c] +
                                    face_pt[edge_faces[e][1] * s + c]);
  // Vertex points: (F + 2R + (n - 3) P) / n with F the mean of adjacent face points, R the mean of
  // incident edge midpoints and n the valence (Catmull & Clark 1978).
  std::vector<double> fsum(nv * s, 0.0), rsum(nv * s, 0.0);
  std::vector<int> valence(nv, 0), nfaces(nv, 0);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 4; ++k) {
      std::uint32_t v = mesh.quads[f][k];
      ++nfaces[v];
      for (int c = 0; c < s; ++c) fsum[v * s + c] += face_pt[f * s + c];
    }
  for (std::size_t e = 0; e < ne; ++e)
    for (int j = 0; j < 2; ++j) {
      std::uint32_t v = edges[e][j];
      ++valence[v];
      for (int c = 0; c < s; ++c)
        rsum[v * s + c] += 0.5 * (in[edges[e][0] * s + c] + in[edges[e][1] * s + c]);
    }
  for (std::size_t v = 0; v < nv; ++v) {
    const double n = valence[v];
    if (n == 0) {
      for (int c = 0; c < s; ++c) vert_pt[v * s + c] = in[v * s + c];
      continue;
    }
    for (int c = 0; c < s; ++c) {
      double F = fsum[v * s + c] / nfaces[v], R = rsum[v * s + c] / n;
      vert_pt[v * s + c] = float((F + 2.0 * R + (n - 3.0) * in[v * s + c]) / n);
    }
  }
  out.quads.reserve(nf * 4);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t fp = std::uint32_t(nv + ne + f);
    for (int k = 0; k < 4; ++k) {
      std::uint32_t v = mesh.quads[f][k];
      std::uint32_t e_next = std::uint32_t(nv + face_edges[f][k]);
      std::uint32_t e_prev = std::uint32_t(nv + face_edges[f][(k + 3) % 4]);
      out.quads.push_back({v, e_next, fp, e_prev});
    }
  }
  return out;
}

}  // namespace figurine::avatar
