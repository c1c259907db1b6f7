// The moving collision proxy (see garment/motion_proxy.hpp).
#include "garment/motion_proxy.hpp"
#include "triangle_math.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "cloth/constraints.hpp"
#include "triangle_grid.hpp"

namespace figurine::garment {

using core::Status;

namespace {

using detail::barycentric;
using detail::finite;


// Orthonormal frame of a triangle: e1 along a->b, n the unit normal (counter-clockwise), e2 = n x e1.
// A degenerate triangle gives a zero frame (its points then sit on the closest point alone).
struct Frame {
  glm::vec3 e1{0.0f}, e2{0.0f}, n{0.0f};
};
Frame frameOf(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  Frame f;
  const glm::vec3 ab = b - a, nn = glm::cross(ab, c - a);
  const float lab = glm::length(ab), ln = glm::length(nn);
  if (!(lab > 1e-12f && ln > 1e-20f)) return f;
  f.e1 = ab / lab;
  f.n = nn / ln;
  f.e2 = glm::cross(f.n, f.e1);
  return f;
}

}  // namespace

Status MovingProxyOptions::validate() const { return proxy.validate(); }

core::Result<SurfaceAttachment> SurfaceAttachment::create(std::span<const glm::vec3> positions_m,
                                                          std::span<const std::uint32_t> triangles,
                                                          std::span<const glm::vec3> points_m,
                                                          std::span<const glm::vec3> point_normals) {
  if (triangles.empty() || triangles.size() % 3 != 0)
    return Status::invalidArgument("attachment: triangle index count = " + std::to_string(triangles.size()) +
                                   " must be a positive multiple of 3");
  for (std::size_t k = 0; k < triangles.size(); ++k)
    if (triangles[k] >= positions_m.size())
      return Status::invalidArgument("attachment: triangle index [" + std::to_string(k) + "] = " +
                                     std::to_string(triangles[k]) + " must be below the vertex count " +
                                     std::to_string(positions_m.size()));
  for (std::size_t i = 0; i < positions_m.size(); ++i)
    if (!finite(positions_m[i]))
      return Status::invalidArgument("attachment: body position [" + std::to_string(i) + "] must be finite");
  for (std::size_t i = 0; i < points_m.size(); ++i)
    if (!finite(points_m[i]))
      return Status::invalidArgument("attachment: point [" + std::to_string(i) + "] must be finite");
  if (!point_normals.empty() && point_normals.size() != points_m.size())
    return Status::invalidArgument("attachment: " + std::to_string(point_normals.size()) + " point normals given for " +
                                   std::to_string(points_m.size()) + " points (none, or one each)");
  for (std::size_t i = 0; i < point_normals.size(); ++i)
    if (!finite(point_normals[i]))
      return Status::invalidArgument("attachment: point normal [" + std::to_string(i) + "] must be finite");

  const std::vector<glm::vec3> P(positions_m.begin(), positions_m.end());
  const std::vector<std::uint32_t> T(triangles.begin(), triangles.end());
  const std::size_t nt = T.size() / 3;
  detail::TriangleGrid grid;
  grid.cell = 0.03f;  // a proxy vertex lies within its push (millimetres) of the surface
  grid.insert(P, T);

  SurfaceAttachment sa;
  std::vector<std::uint32_t> point_tri(points_m.size());
  sa.m_bary.resize(points_m.size());
  sa.m_offset.resize(points_m.size());
  // Unit triangle normals, for the facing test.
  std::vector<glm::vec3> tn(nt);
  for (std::size_t t = 0; t < nt; ++t) tn[t] = frameOf(P[T[3 * t]], P[T[3 * t + 1]], P[T[3 * t + 2]]).n;
  constexpr float kMinFacingCos = 0.3f;  // 72 degrees
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const glm::vec3 p = points_m[i];
    float best = grid.cell * grid.cell;
    std::uint32_t tri = 0;
    bool found = false;
    glm::vec3 q_best(0.0f);
    glm::vec3 facing(0.0f);
    if (!point_normals.empty()) {
      const float l = glm::length(point_normals[i]);
      if (l > 1e-20f) facing = point_normals[i] / l;
    }
    auto test = [&](std::uint32_t t) {
      if (facing != glm::vec3(0.0f) && glm::dot(facing, tn[t]) < kMinFacingCos) return;
      const glm::vec3 q = cloth::closestPointOnTriangle(p, P[T[3 * t]], P[T[3 * t + 1]], P[T[3 * t + 2]]);
      const float d2 = glm::dot(q - p, q - p);
      if (d2 < best || (d2 == best && found && t < tri)) {
        best = d2;
        tri = t;
        q_best = q;
        found = true;
      }
    };
    // Every triangle within one cell of p is in the 3 x 3 x 3 cells round it; a point farther
    // from the surface than that is searched over all triangles.
    grid.forEachNear(p, test);
    if (!found) {
      best = 1e30f;
      for (std::uint32_t t = 0; t < nt; ++t) test(t);
    }
    if (!found) {  // nothing faces its way: the closest of all
      facing = glm::vec3(0.0f);
      best = 1e30f;
      for (std::uint32_t t = 0; t < nt; ++t) test(t);
    }
    const glm::vec3 &a = P[T[3 * tri]], &b = P[T[3 * tri + 1]], &c = P[T[3 * tri + 2]];
    const Frame f = frameOf(a, b, c);
    const glm::vec3 d = p - q_best;
    point_tri[i] = tri;
    sa.m_bary[i] = barycentric(q_best, a, b, c);
    sa.m_offset[i] = {glm::dot(d, f.e1), glm::dot(d, f.e2), glm::dot(d, f.n)};
  }
  // Local corner numbering: the body vertices used, ascending.
  for (const std::uint32_t t : point_tri)
    for (int k = 0; k < 3; ++k) sa.m_vertices.push_back(T[3 * t + k]);
  std::sort(sa.m_vertices.begin(), sa.m_vertices.end());
  sa.m_vertices.erase(std::unique(sa.m_vertices.begin(), sa.m_vertices.end()), sa.m_vertices.end());
  sa.m_tri.resize(3 * points_m.size());
  for (std::size_t i = 0; i < points_m.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = T[3 * point_tri[i] + k];
      sa.m_tri[3 * i + k] =
          static_cast<std::uint32_t>(std::lower_bound(sa.m_vertices.begin(), sa.m_vertices.end(), v) - sa.m_vertices.begin());
    }
  return sa;
}

Status SurfaceAttachment::place(std::span<const glm::vec3> x, std::vector<glm::vec3>& out) const {
  if (x.size() != m_vertices.size())
    return Status::invalidArgument("attachment: " + std::to_string(x.size()) + " body positions given, " +
                                   std::to_string(m_vertices.size()) + " expected (one per bodyVertices() entry)");
  const std::size_t n = m_bary.size();
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 &a = x[m_tri[3 * i]], &b = x[m_tri[3 * i + 1]], &c = x[m_tri[3 * i + 2]];
    const Frame f = frameOf(a, b, c);
    const glm::vec3& w = m_bary[i];
    const glm::vec3& o = m_offset[i];
    out[i] = a * w.x + b * w.y + c * w.z + f.e1 * o.x + f.e2 * o.y + f.n * o.z;
  }
  return Status::ok();
}

core::Result<MovingBodyProxy> MovingBodyProxy::create(std::span<const glm::vec3> rest_positions_m,
                                                      std::span<const std::uint32_t> subset_triangles,
                                                      const MovingProxyOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  MovingBodyProxy mp;
  FIG_ASSIGN_OR_RETURN(mp.m_rest, buildBodyProxy(rest_positions_m, subset_triangles, options.proxy));
  // Proxy vertex normals: area-weighted sums of its (counter-clockwise) face normals.
  const auto& X = mp.m_rest.positions_m;
  const auto& PT = mp.m_rest.triangles;
  std::vector<glm::vec3> normals(X.size(), glm::vec3(0.0f));
  for (std::size_t t = 0; t + 2 < PT.size(); t += 3) {
    const glm::vec3 n = glm::cross(X[PT[t + 1]] - X[PT[t]], X[PT[t + 2]] - X[PT[t]]);
    for (int k = 0; k < 3; ++k) normals[PT[t + static_cast<std::size_t>(k)]] += n;
  }
  FIG_ASSIGN_OR_RETURN(mp.m_attach, SurfaceAttachment::create(rest_positions_m, subset_triangles, X, normals));
  return mp;
}

}  // namespace figurine::garment
