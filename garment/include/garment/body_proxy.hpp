// A coarse, conservative collision proxy of a body mesh for the cloth solver: the body (usually
// the subset that a garment can reach, garment/body_collider.hpp) simplified by edge collapses
// ordered by the quadric error metric (Garland & Heckbert 1997, "Surface Simplification Using
// Quadric Error Metrics") to triangles of about a target edge length, then pushed outward along
// its vertex normals until no sample of the original surface (its vertices and triangle
// centroids) lies in front of it. Cloth kept at the skin offset from the proxy is therefore kept
// off the real body too, while the solver tests each particle against a few large triangles
// instead of many small ones. Knows nothing of avatars or cloth: plain positions and triangles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "core/status.hpp"

namespace figurine::garment {

/// How a proxy is built.
struct BodyProxyOptions {
  /// Longest edge a collapse may create (metres, 0.002..0.5): the proxy's triangle size.
  float target_edge_m = 0.03f;
  /// Largest distance of a collapsed vertex's new position from the planes of the triangles
  /// around it before the collapse (metres, > 0): keeps collapses off sharp features (fingers,
  /// nose, the crease under the bust); the outward push corrects what remains.
  float max_plane_error_m = 0.003f;
  /// Rounds of the outward push (1..16); each re-measures the samples against the moved proxy.
  int push_rounds = 6;
  core::Status validate() const;
};

/// A proxy mesh and how far it lies from the surface it stands for.
struct BodyProxy {
  std::vector<glm::vec3> positions_m;
  std::vector<std::uint32_t> triangles;  ///< 3 indices each, counter-clockwise as the input
  /// Largest distance of an original sample in front of the proxy after the push (metres; 0 when
  /// every sample is behind or on it, which is what the push aims for).
  float max_outside_m = 0.0f;
  /// Distance of the original samples behind the proxy: mean and largest (metres). The cloth
  /// rests this much farther from the real body than the skin offset.
  float mean_gap_m = 0.0f;
  float max_gap_m = 0.0f;
  std::size_t triangleCount() const { return triangles.size() / 3; }
};

/// Builds the proxy of the mesh (positions_m, triangles: 3 indices each, counter-clockwise seen
/// from outside). Boundary vertices of an open mesh (a body subset) stay where they are. Fails
/// (kInvalidArgument) naming a bad index count, index, non-finite position or option.
core::Result<BodyProxy> buildBodyProxy(std::span<const glm::vec3> positions_m,
                                       std::span<const std::uint32_t> triangles,
                                       const BodyProxyOptions& options = {});

}  // namespace figurine::garment
