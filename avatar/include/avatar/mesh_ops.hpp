// Mesh checks used on pools: self-intersection search over a uniform grid.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace figurine::avatar {

/// One pair of intersecting triangles (indices of triangles, first < second).
struct TrianglePair {
  std::uint32_t a = 0, b = 0;
};

/// Pairs of triangles that do not share a vertex and whose interiors intersect (an edge of one
/// crosses the other; Moller-Trumbore segment test). Candidates come from a uniform grid of
/// `cell_m` cells over the triangles' bounding boxes. Stops after `max_pairs` pairs.
std::vector<TrianglePair> findSelfIntersections(std::span<const glm::vec3> positions,
                                                std::span<const std::uint32_t> indices,
                                                float cell_m = 0.02f, std::size_t max_pairs = 100);

}  // namespace figurine::avatar
