// A collision proxy that follows a moving body: the coarse, conservative proxy of the body part a
// garment can reach (garment/body_proxy.hpp, built once in the rest pose), with every proxy vertex
// attached to its closest rest body triangle (the closest point's barycentrics plus the offset in
// that triangle's frame: edge, in-plane normal, surface normal). Per frame the proxy is rebuilt
// from the posed body's attached triangles only: a few thousand body vertices for a proxy of one or
// two thousand triangles instead of the whole body's 41k in every cloth step. Knows nothing of
// skeletons: the caller poses (skins) the body vertices bodyVertices() names.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "core/status.hpp"
#include "garment/body_proxy.hpp"

namespace figurine::garment {

/// How a moving proxy is built.
struct MovingProxyOptions {
  BodyProxyOptions proxy;  ///< the rest-pose proxy (target edge 3 cm, as drape's default)
  core::Status validate() const;
};

/// Points attached to a body surface at rest and carried with it: point i sits at barycentrics
/// bary[i] of triangle tri[i] plus offset[i] in that triangle's frame (e1 along its first edge,
/// e2 = n x e1, n its unit normal), so a rigidly moved triangle carries its points rigidly and a
/// stretched one carries them with its surface.
class SurfaceAttachment {
 public:
  /// Attaches each of `points_m` to its closest triangle of (positions_m, triangles) (exact
  /// closest point, Ericson 2005 §5.1.5, over a uniform grid). With `point_normals` (empty, or
  /// one outward direction per point), only triangles facing the same way (normals within 72
  /// degrees) count, unless none is near: a proxy vertex at the armpit then rides on the arm it
  /// covers, not on the torso closer by across the gap. Fails (kInvalidArgument) on a bad index
  /// count or index, non-finite input, a normal count that matches neither, or no triangles.
  static core::Result<SurfaceAttachment> create(std::span<const glm::vec3> positions_m,
                                                std::span<const std::uint32_t> triangles,
                                                std::span<const glm::vec3> points_m,
                                                std::span<const glm::vec3> point_normals = {});

  /// The body vertices the attached points depend on (ascending, unique).
  std::span<const std::uint32_t> bodyVertices() const { return m_vertices; }
  /// The points for the body at `vertex_positions_m`, one per bodyVertices() entry in the same
  /// order (the caller skins only those). `out` gets one position per attached point. No
  /// allocation once `out` has grown. Fails (kInvalidArgument) on a wrong count.
  core::Status place(std::span<const glm::vec3> vertex_positions_m, std::vector<glm::vec3>& out) const;
  std::size_t size() const { return m_tri.size(); }

 private:
  std::vector<std::uint32_t> m_vertices;      // body vertex of each local corner index
  std::vector<std::uint32_t> m_tri;           // per point: 3 local corner indices (into m_vertices)
  std::vector<glm::vec3> m_bary, m_offset;
};

/// The proxy of a body subset for cloth on that body in motion.
class MovingBodyProxy {
 public:
  /// Builds the proxy of the rest body's triangles `subset_triangles` (indices into
  /// rest_positions_m, counter-clockwise from outside; garment/body_collider.hpp gives them) and
  /// attaches its vertices to those triangles. Fails naming a bad option, index or position.
  static core::Result<MovingBodyProxy> create(std::span<const glm::vec3> rest_positions_m,
                                              std::span<const std::uint32_t> subset_triangles,
                                              const MovingProxyOptions& options = {});

  /// The proxy in the rest pose (positions, triangles counter-clockwise from outside).
  const std::vector<glm::vec3>& restPositions() const { return m_rest.positions_m; }
  const std::vector<std::uint32_t>& triangles() const { return m_rest.triangles; }
  /// The real body's mean and largest distance behind the rest proxy (metres).
  float meanGapM() const { return m_rest.mean_gap_m; }
  float maxGapM() const { return m_rest.max_gap_m; }
  /// Body vertices the proxy follows (ascending; what the caller poses each frame).
  std::span<const std::uint32_t> bodyVertices() const { return m_attach.bodyVertices(); }
  /// Proxy positions for the posed body (vertex_positions_m: one per bodyVertices() entry).
  core::Status place(std::span<const glm::vec3> vertex_positions_m, std::vector<glm::vec3>& out) const {
    return m_attach.place(vertex_positions_m, out);
  }

 private:
  BodyProxy m_rest;
  SurfaceAttachment m_attach;
};

}  // namespace figurine::garment
