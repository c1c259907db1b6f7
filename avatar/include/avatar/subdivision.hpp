// Catmull-Clark subdivision of a closed quad mesh (Catmull & Clark 1978) with arbitrary per-vertex
// attributes carried by the same stencils (positions, skin weights, texture coordinates...).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/status.hpp"

namespace figurine::avatar {

/// A quad mesh whose vertices carry `stride` floats each (e.g. xyz then weights).
struct QuadMesh {
  int stride = 3;
  std::vector<float> attributes;                  ///< stride floats per vertex
  std::vector<std::array<std::uint32_t, 4>> quads;

  std::size_t vertexCount() const { return stride > 0 ? attributes.size() / stride : 0; }
};

/// One Catmull-Clark step: face points, edge points (v0 + v1 + f0 + f1) / 4 and vertex points
/// (F + 2R + (n - 3) P) / n, applied to every attribute. The mesh must be closed and 2-manifold
/// (every edge in exactly two quads); otherwise an error names the first bad edge.
core::Result<QuadMesh> catmullClark(const QuadMesh& mesh);

/// Checks that every undirected edge is used by exactly two faces with opposite directions
/// (closed, oriented 2-manifold) and that every vertex's faces form one fan.
core::Status checkClosedManifold(std::size_t vertex_count,
                                 const std::vector<std::array<std::uint32_t, 4>>& quads);

}  // namespace figurine::avatar
