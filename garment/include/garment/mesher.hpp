// Meshing a graded pattern: each panel becomes an even triangle mesh at a chosen edge length, in
// the panel's own 2D coordinates (so rest lengths come from the flat pattern), with the same
// number of vertices on both sides of every seam, paired one to one.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "core/status.hpp"
#include "garment/pattern.hpp"

namespace figurine::garment {

/// The meshed pattern: all panels in one vertex array, panels not yet connected.
struct PatternMesh {
  std::vector<glm::vec2> points_cm;         ///< vertex position in its panel's 2D frame (cm)
  std::vector<std::uint16_t> panel;         ///< panel index of each vertex
  std::vector<std::uint8_t> on_boundary;    ///< 1 for vertices on the panel outline
  /// Triangles, 3 vertex indices each, counter-clockwise in panel coordinates (= seen from outside).
  std::vector<std::uint32_t> triangles;
  /// Seam vertex pairs (side a vertex, side b vertex): the vertices to be sewn together.
  std::vector<std::array<std::uint32_t, 2>> seam_pairs;
  /// Seam index of each pair.
  std::vector<std::uint16_t> seam_of_pair;
};

/// Meshes `panels` (graded panels of `pattern`, same order) with target edge length `edge_cm`
/// (0.5..20 cm): boundary resampled at edge_cm (seam sides of a seam get equal counts, split at
/// the corners of either side), interior points on an equilateral lattice aligned with the grain,
/// Delaunay triangulation (Bowyer 1981 / Watson 1981) clipped to the outline.
core::Result<PatternMesh> meshPattern(const Pattern& pattern, const std::vector<Panel>& panels,
                                      float edge_cm);

/// Welds seam pairs: returns for every vertex the index of its representative (union-find over
/// seam_pairs, smallest index wins), and the number of distinct vertices in `welded_count`.
std::vector<std::uint32_t> weldMap(const PatternMesh& mesh, std::uint32_t* welded_count);

/// Boundary edges (edges used by one triangle) of the mesh after applying `weld` (a weldMap);
/// each edge as (lower, higher) welded vertex index.
std::vector<std::array<std::uint32_t, 2>> boundaryEdges(const PatternMesh& mesh,
                                                        const std::vector<std::uint32_t>& weld);

}  // namespace figurine::garment
