#include "avatar/hull.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace figurine::avatar {
namespace {

double cross(glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

}  // namespace

std::vector<glm::vec2> convexHull(std::span<const glm::vec2> points) {
  // Andrew's monotone chain (Andrew 1979): sort by x then y, build lower and upper chains,
  // dropping points that do not make a strict left turn.
  std::vector<glm::vec2> p(points.begin(), points.end());
  std::sort(p.begin(), p.end(), [](glm::vec2 a, glm::vec2 b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<glm::vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double polygonPerimeter(std::span<const glm::vec2> polygon) {
  if (polygon.size() < 2) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    glm::dvec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    sum += glm::length(b - a);
  }
  return sum;
}

double extentAlong(std::span<const glm::vec2> polygon, glm::vec2 dir) {
  if (polygon.empty()) return 0.0;
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (glm::vec2 p : polygon) {
    double d = double(p.x) * dir.x + double(p.y) * dir.y;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return hi - lo;
}

PlaneFrame PlaneFrame::make(glm::vec3 origin, glm::vec3 normal, glm::vec3 tag) {
  // Grabbe 2003, eqs. 8-9: the plane normal is the bone direction; the tag vector, made
  // orthogonal to it (Gram-Schmidt), is the first in-plane axis.
  PlaneFrame f;
  f.origin = origin;
  f.normal = glm::normalize(normal);
  glm::vec3 u = tag - glm::dot(tag, f.normal) * f.normal;
  if (glm::length(u) < 1e-6f) {
    u = std::abs(f.normal.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
    u -= glm::dot(u, f.normal) * f.normal;
  }
  f.u = glm::normalize(u);
  f.v = glm::cross(f.normal, f.u);
  return f;
}

glm::vec2 PlaneFrame::project(glm::vec3 p) const {
  glm::vec3 d = p - origin;
  return {glm::dot(d, u), glm::dot(d, v)};
}

float PlaneFrame::signedDistance(glm::vec3 p) const { return glm::dot(p - origin, normal); }

HullFigures measureHull(std::span<const glm::vec3> positions, std::span<const std::uint32_t> near,
                        const PlaneFrame& frame) {
  std::vector<glm::vec2> pts;
  pts.reserve(near.size());
  for (std::uint32_t i : near)
    if (i < positions.size()) pts.push_back(frame.project(positions[i]));
  std::vector<glm::vec2> hull = convexHull(pts);
  HullFigures f;
  f.girth_m = polygonPerimeter(hull);
  f.width_m = extentAlong(hull, {1.0f, 0.0f});
  f.depth_m = extentAlong(hull, {0.0f, 1.0f});
  return f;
}

}  // namespace figurine::avatar
