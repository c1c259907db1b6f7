// 2D convex hulls and the plane measurements of Grabbe 2003 §4.2.2: girth as the perimeter of the
// convex hull of the near vertices projected into a cutting plane (eqs. 12-13), widths and depths
// as the hull's extent along the plane's tag vector (eq. 14). A tape measure spans concave parts
// of a body (between the breasts, the buttocks), which is why a hull is the right model.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace figurine::avatar {

/// Convex hull of `points` (Andrew's monotone chain, O(n log n)), counter-clockwise, without
/// collinear points. Fewer than 3 distinct points give those points.
std::vector<glm::vec2> convexHull(std::span<const glm::vec2> points);

/// Perimeter of a closed polygon (units of the input).
double polygonPerimeter(std::span<const glm::vec2> polygon);

/// Extent (max - min) of `polygon` along the unit direction `dir`.
double extentAlong(std::span<const glm::vec2> polygon, glm::vec2 dir);

/// An oriented plane with an in-plane orthonormal basis (Grabbe 2003, eqs. 8-9): origin o, unit
/// normal n, and axes u (the tag direction, e.g. the body's left for widths) and v = n x u.
struct PlaneFrame {
  glm::vec3 origin{0.0f};
  glm::vec3 normal{0.0f, 1.0f, 0.0f};
  glm::vec3 u{1.0f, 0.0f, 0.0f};
  glm::vec3 v{0.0f, 0.0f, 1.0f};

  /// Builds a frame from a normal and a wanted tag direction (made orthogonal to the normal).
  static PlaneFrame make(glm::vec3 origin, glm::vec3 normal, glm::vec3 tag);
  glm::vec2 project(glm::vec3 p) const;
  float signedDistance(glm::vec3 p) const;
};

/// What a plane measures on a set of vertices, in metres.
struct HullFigures {
  double girth_m = 0.0;  ///< hull perimeter (eq. 13)
  double width_m = 0.0;  ///< extent along u (eq. 14)
  double depth_m = 0.0;  ///< extent along v
};

/// Projects `positions[near[i]]` into `frame` and measures the hull.
HullFigures measureHull(std::span<const glm::vec3> positions,
                        std::span<const std::uint32_t> near, const PlaneFrame& frame);

}  // namespace figurine::avatar
