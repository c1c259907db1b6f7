// The part of a body that cloth can touch, as a small collider mesh for the cloth solver: the body
// triangles within a margin of where the cloth is (a garment's placed panels, its draped
// particles, or its particles over a whole clip), compacted, with the map back to the body's
// vertices so that a moving (skinned) body updates the collider by gathering. Selection over
// several body poses keeps every triangle that comes near the cloth in any of them (the limbs'
// swept range over a clip). Knows nothing of avatars: the body is plain positions and triangles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "core/status.hpp"

namespace figurine::garment {

/// A subset of a body's triangles as a compact mesh (what cloth::Instance::setBodyMesh takes).
struct BodySubset {
  /// Body vertex of each collider vertex, ascending (collider vertex i = body vertex vertices[i]).
  std::vector<std::uint32_t> vertices;
  /// Collider triangles (3 indices each, into `vertices`), counter-clockwise as in the body.
  std::vector<std::uint32_t> triangles;
  /// Body triangle (index into the body's triangle list / 3) of each collider triangle.
  std::vector<std::uint32_t> body_triangles;

  std::size_t triangleCount() const { return triangles.size() / 3; }
  /// Collider positions for the body at `body_positions_m` (one per body vertex; the caller
  /// guarantees the count, as from the body the subset was selected on): out[i] =
  /// body_positions_m[vertices[i]]. `out` is resized.
  void gather(std::span<const glm::vec3> body_positions_m, std::vector<glm::vec3>& out) const;
};

/// Accumulates which body triangles cloth can touch, over one or several body poses.
class BodySubsetSelector {
 public:
  /// A selector for a body of `vertex_count` vertices and these triangles (3 indices each,
  /// copied). Fails (kInvalidArgument) when the index count is not a positive multiple of 3 or an
  /// index is out of range.
  static core::Result<BodySubsetSelector> create(std::size_t vertex_count,
                                                 std::span<const std::uint32_t> triangles);

  /// Marks every triangle that comes within `margin_m` of any of `points_m` with the body at
  /// `body_positions_m` (one per body vertex, finite). The test is conservative: a triangle is
  /// kept when a point lies within margin_m of its bounding sphere (centroid, farthest corner),
  /// so everything truly within margin_m is kept, plus at most a triangle's size beyond. Points are
  /// hashed in a uniform grid of cells of margin_m (0.1 mm .. 10 m). Fails naming the bad count,
  /// value or margin.
  core::Status addPose(std::span<const glm::vec3> body_positions_m,
                       std::span<const glm::vec3> points_m, float margin_m);

  /// Number of triangles marked so far.
  std::size_t selectedCount() const;
  /// The marked triangles as a compact mesh (empty when none is marked).
  BodySubset subset() const;

 private:
  BodySubsetSelector() = default;
  std::size_t m_vertex_count = 0;
  std::vector<std::uint32_t> m_triangles;
  std::vector<std::uint8_t> m_keep;
};

/// One pose in one call: the triangles of (body_positions_m, triangles) within margin_m of
/// points_m (see BodySubsetSelector::addPose).
core::Result<BodySubset> selectBodySubset(std::span<const glm::vec3> body_positions_m,
                                          std::span<const std::uint32_t> triangles,
                                          std::span<const glm::vec3> points_m, float margin_m);

}  // namespace figurine::garment
