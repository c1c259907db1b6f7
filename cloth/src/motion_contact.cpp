// Body points against cloth triangles after a solver step. See cloth/motion_contact.hpp.
#include "cloth/motion_contact.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/common.hpp>
#include <glm/ext/vector_int3.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

namespace figurine::cloth {

using core::Status;

namespace {

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

Status checkSpan(std::span<const glm::vec3> p, std::size_t expected, const char* what) {
  if (p.size() != expected)
    return Status::invalidArgument(std::string(what) + ": " + std::to_string(p.size()) + " positions given, " +
                                   std::to_string(expected) + " expected");
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!finite(p[i])) return Status::invalidArgument(std::string(what) + ": position " + std::to_string(i) + " is not finite");
  return Status::ok();
}

inline std::uint32_t hashCell(int x, int y, int z, std::uint32_t table) {
  // Teschner et al. 2003, "Optimized Spatial Hashing for Collision Detection of Deformable
  // Objects", §4.1: XOR of the cell coordinates times large primes.
  return ((static_cast<std::uint32_t>(x) * 73856093u) ^ (static_cast<std::uint32_t>(y) * 19349663u) ^
          (static_cast<std::uint32_t>(z) * 83492791u)) %
         table;
}

// Barycentric coordinates of the projection of p onto the plane of (a, b, c) (Ericson 2005,
// "Real-Time Collision Detection", §3.4). False for a degenerate triangle.
bool barycentric(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, glm::vec3& out) {
  const glm::vec3 e1 = b - a, e2 = c - a, f = p - a;
  const float d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
  const float d20 = glm::dot(f, e1), d21 = glm::dot(f, e2);
  const float den = d00 * d11 - d01 * d01;
  if (!(den > 1e-20f)) return false;
  const float v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  out = {1.0f - v - w, v, w};
  return true;
}

bool unitNormal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, glm::vec3& n) {
  n = glm::cross(b - a, c - a);
  const float l2 = glm::dot(n, n);
  if (!(l2 > 1e-20f)) return false;
  n *= 1.0f / std::sqrt(l2);
  return true;
}

// A foot point counts as inside the triangle within this barycentric tolerance: a point passing
// exactly through a shared cloth edge is caught by one of the two triangles.
constexpr float kBaryTolerance = 1e-3f;
bool inside(const glm::vec3& w) { return w.x >= -kBaryTolerance && w.y >= -kBaryTolerance && w.z >= -kBaryTolerance; }

}  // namespace

Status MotionContactOptions::validate() const {
  if (!(thickness_m >= 0.0f && thickness_m <= 0.02f))
    return Status::invalidArgument("thickness_m = " + std::to_string(thickness_m) + " must be in 0..0.02");
  if (!(max_push_m > 0.0f && std::isfinite(max_push_m)))
    return Status::invalidArgument("max_push_m = " + std::to_string(max_push_m) + " must be finite and > 0");
  if (iterations < 1 || iterations > 8)
    return Status::invalidArgument("iterations = " + std::to_string(iterations) + " must be in 1..8");
  return Status::ok();
}

core::Result<MotionContact> MotionContact::create(const Fabric& fabric, const MotionContactOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  if (fabric.triangles().empty()) return Status::invalidArgument("fabric has no triangles");
  MotionContact mc;
  mc.m_options = options;
  mc.m_tris.assign(fabric.triangles().begin(), fabric.triangles().end());
  mc.m_particles = fabric.particleCount();
  return mc;
}

void MotionContact::buildGrid(std::span<const glm::vec3> x0, std::span<const glm::vec3> x1) {
  const std::size_t n = m_tris.size() / 3;
  m_tri_lo.resize(n);
  m_tri_hi.resize(n);
  m_all_lo = glm::vec3(1e30f);
  m_all_hi = glm::vec3(-1e30f);
  double ext = 0.0;
  const float grow = m_options.thickness_m;
  for (std::size_t t = 0; t < n; ++t) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = m_tris[3 * t + k];
      lo = glm::min(lo, glm::min(x0[i], x1[i]));
      hi = glm::max(hi, glm::max(x0[i], x1[i]));
    }
    lo -= glm::vec3(grow);
    hi += glm::vec3(grow);
    m_tri_lo[t] = lo;
    m_tri_hi[t] = hi;
    m_all_lo = glm::min(m_all_lo, lo);
    m_all_hi = glm::max(m_all_hi, hi);
    const glm::vec3 e = hi - lo;
    ext += std::max({e.x, e.y, e.z});
  }
  // Cells of the mean swept triangle extent: a triangle lands in a few cells, a body point's
  // short motion segment in one or two.
  const float cell = std::max(1e-3f, static_cast<float>(ext / static_cast<double>(std::max<std::size_t>(n, 1))));
  m_inv_cell = 1.0f / cell;
  m_table = static_cast<std::uint32_t>(2 * n + 1);
  m_cell_start.assign(m_table + 1, 0);
  auto range = [&](const glm::vec3& lo, const glm::vec3& hi, glm::ivec3& a, glm::ivec3& b) {
    a = glm::ivec3(glm::floor(lo * m_inv_cell));
    b = glm::min(glm::ivec3(glm::floor(hi * m_inv_cell)), a + glm::ivec3(8));  // huge triangles: box test filters
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t t = 0; t < n; ++t) {
      glm::ivec3 a, b;
      range(m_tri_lo[t], m_tri_hi[t], a, b);
      for (int z = a.z; z <= b.z; ++z)
        for (int y = a.y; y <= b.y; ++y)
          for (int x = a.x; x <= b.x; ++x) {
            const std::uint32_t c = hashCell(x, y, z, m_table);
            if (pass == 0) ++m_cell_start[c + 1];
            else m_cell_items[m_cursor[c]++] = static_cast<std::uint32_t>(t);
          }
    }
    if (pass == 0) {
      for (std::uint32_t c = 0; c < m_table; ++c) m_cell_start[c + 1] += m_cell_start[c];
      m_cell_items.resize(m_cell_start[m_table]);
      m_cursor.assign(m_cell_start.begin(), m_cell_start.end() - 1);
    }
  }
}

Status MotionContact::checkInput(std::size_t particles, std::span<const glm::vec3> cloth_start,
                                std::span<const glm::vec3> body_start, std::span<const glm::vec3> body_end,
                                std::span<const glm::vec3> body_normals, float dt_s) const {
  if (!(dt_s > 0.0f && std::isfinite(dt_s)))
    return Status::invalidArgument("dt_s = " + std::to_string(dt_s) + " must be finite and > 0");
  if (particles != m_particles)
    return Status::invalidArgument("cloth: " + std::to_string(particles) + " particles, the fabric has " +
                                   std::to_string(m_particles));
  FIG_RETURN_IF_ERROR(checkSpan(cloth_start, m_particles, "cloth_start"));
  FIG_RETURN_IF_ERROR(checkSpan(body_start, body_start.size(), "body_start"));
  FIG_RETURN_IF_ERROR(checkSpan(body_end, body_start.size(), "body_end"));
  FIG_RETURN_IF_ERROR(checkSpan(body_normals, body_start.size(), "body_normals"));
  return Status::ok();
}

void MotionContact::detect(std::span<const glm::vec3> cloth_start, std::span<const glm::vec3> x1,
                           std::span<const glm::vec3> body_start, std::span<const glm::vec3> body_end,
                           std::span<const glm::vec3> body_normals, MotionContactStats& st) {
  buildGrid(cloth_start, x1);
  const float h = m_options.thickness_m;
  const std::size_t n_tris = m_tris.size() / 3;
  m_mark.assign(n_tris, 0xffffffffu);
  m_contacts.clear();

  // Narrow phase per (point, triangle): signed distances to the triangle's plane at the step's
  // two ends, d0 = n0·(p0 − a0) and d1 = n1·(p1 − a1), the distance taken as linear in between
  // (the exact vertex-face time of contact is the root of a cubic, Provot 1997; over one 1/60 s
  // step of a hand or a thigh the linear root is within a fraction of a millimetre).
  for (std::size_t p = 0; p < body_start.size(); ++p) {
    const glm::vec3& p0 = body_start[p];
    const glm::vec3& p1 = body_end[p];
    const glm::vec3 lo = glm::min(p0, p1), hi = glm::max(p0, p1);
    if (glm::any(glm::lessThan(hi, m_all_lo)) || glm::any(glm::greaterThan(lo, m_all_hi))) continue;
    const glm::ivec3 a = glm::ivec3(glm::floor(lo * m_inv_cell));
    const glm::ivec3 b = glm::min(glm::ivec3(glm::floor(hi * m_inv_cell)), a + glm::ivec3(8));
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) {
          const std::uint32_t c = hashCell(x, y, z, m_table);
          for (std::uint32_t e = m_cell_start[c]; e < m_cell_start[c + 1]; ++e) {
            const std::uint32_t t = m_cell_items[e];
            if (m_mark[t] == p) continue;
            m_mark[t] = static_cast<std::uint32_t>(p);
            if (glm::any(glm::lessThan(hi, m_tri_lo[t])) || glm::any(glm::greaterThan(lo, m_tri_hi[t]))) continue;
            ++st.candidates;
            const std::uint32_t i0 = m_tris[3 * t], i1 = m_tris[3 * t + 1], i2 = m_tris[3 * t + 2];
            glm::vec3 n0, n1;
            if (!unitNormal(cloth_start[i0], cloth_start[i1], cloth_start[i2], n0) || !unitNormal(x1[i0], x1[i1], x1[i2], n1))
              continue;
            if (glm::dot(n0, n1) < 0.0f) continue;  // the triangle flipped over the step: no side to keep
            const float d0 = glm::dot(p0 - cloth_start[i0], n0);
            const float d1 = glm::dot(p1 - x1[i0], n1);
            if (std::fabs(d0) < 1e-6f) continue;  // on the plane at the start: no side to keep
            // The side the point must stay on: behind the cloth as seen along the body's outward
            // normal (cloth outside the body). Points facing the triangle edge-on, or already in
            // front of it at the start, are not this pass's to resolve.
            const float facing = glm::dot(body_normals[p], n1);
            const float nb = glm::length(body_normals[p]);
            if (!(std::fabs(facing) > 0.2f * nb)) continue;
            const float side = facing > 0.0f ? -1.0f : 1.0f;
            if (side * d0 < 0.0f) continue;
            if (side * d1 >= h) continue;
            glm::vec3 bary;
            if (side * d1 < 0.0f) {
              // Crossed the plane: inside the triangle where it crossed?
              const float s = d0 / (d0 - d1);
              const glm::vec3 pt = p0 + (p1 - p0) * s;
              const glm::vec3 at = cloth_start[i0] + (x1[i0] - cloth_start[i0]) * s;
              const glm::vec3 bt = cloth_start[i1] + (x1[i1] - cloth_start[i1]) * s;
              const glm::vec3 ct = cloth_start[i2] + (x1[i2] - cloth_start[i2]) * s;
              if (!barycentric(pt, at, bt, ct, bary) || !inside(bary)) continue;
              ++st.crossings;
            } else {
              // Ends within the thickness on its own side, over the triangle.
              if (!barycentric(p1, x1[i0], x1[i1], x1[i2], bary) || !inside(bary)) continue;
              ++st.proximity;
            }
            m_contacts.push_back({static_cast<std::uint32_t>(p), t, side});
          }
        }
  }
}

void MotionContact::project(std::span<glm::vec3> x, std::span<const float> w, std::span<const glm::vec3> body_end,
                            MotionContactStats& st) const {
  const float h = m_options.thickness_m;
  // Projection: C = side · n·(p − x(β)) − h ≥ 0 with x(β) the triangle point under p (barycentric
  // β) and the body point kinematic; the correction is shared by the three particles in
  // proportion to w_i β_i (Bridson, Fedkiw & Anderson 2002, §7.1 impulse distribution; the PBD
  // point-triangle constraint of Müller et al. 2007, §4.4, with p of infinite mass).
  for (int it = 0; it < m_options.iterations; ++it) {
    for (const Contact& ct : m_contacts) {
      const std::uint32_t i0 = m_tris[3 * ct.tri], i1 = m_tris[3 * ct.tri + 1], i2 = m_tris[3 * ct.tri + 2];
      const glm::vec3& p = body_end[ct.point];
      glm::vec3 n, bary;
      if (!unitNormal(x[i0], x[i1], x[i2], n) || !barycentric(p, x[i0], x[i1], x[i2], bary)) continue;
      bary = glm::clamp(bary, glm::vec3(0.0f), glm::vec3(1.0f));
      const float bs = bary.x + bary.y + bary.z;
      if (!(bs > 0.0f)) continue;
      bary /= bs;
      const glm::vec3 q = x[i0] * bary.x + x[i1] * bary.y + x[i2] * bary.z;
      const float c = h - ct.side * glm::dot(p - q, n);
      if (!(c > 0.0f) || c > m_options.max_push_m) continue;
      const float den = w[i0] * bary.x * bary.x + w[i1] * bary.y * bary.y + w[i2] * bary.z * bary.z;
      if (!(den > 0.0f)) continue;
      const glm::vec3 dir = -ct.side * n * (c / den);
      const std::uint32_t idx[3] = {i0, i1, i2};
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 dx = dir * (w[idx[k]] * bary[k]);
        x[idx[k]] += dx;
        st.max_push_m = std::max(st.max_push_m, glm::length(dx));
      }
    }
  }
}

core::Result<MotionContactStats> MotionContact::resolve(Instance& cloth, std::span<const glm::vec3> cloth_start,
                                                        std::span<const glm::vec3> body_start,
                                                        std::span<const glm::vec3> body_end,
                                                        std::span<const glm::vec3> body_normals, float dt_s) {
  FIG_RETURN_IF_ERROR(checkInput(cloth.particleCount(), cloth_start, body_start, body_end, body_normals, dt_s));
  MotionContactStats st;
  const std::span<const glm::vec3> x1 = cloth.positions();
  detect(cloth_start, x1, body_start, body_end, body_normals, st);
  if (m_contacts.empty()) return st;
  m_x.assign(x1.begin(), x1.end());
  project(m_x, cloth.inverseMasses(), body_end, st);
  if (m_options.add_velocity) {
    m_v.assign(cloth.velocities().begin(), cloth.velocities().end());
    const float inv_dt = 1.0f / dt_s;
    for (std::size_t i = 0; i < m_x.size(); ++i) m_v[i] += (m_x[i] - x1[i]) * inv_dt;
    FIG_RETURN_IF_ERROR(cloth.setVelocities(m_v));
  }
  FIG_RETURN_IF_ERROR(cloth.setPositions(m_x));
  return st;
}

core::Result<MotionContactStats> MotionContact::resolveSubstep(std::span<const glm::vec3> cloth_start,
                                                               std::span<glm::vec3> cloth_end,
                                                               std::span<const float> inverse_masses,
                                                               std::span<const glm::vec3> body_start,
                                                               std::span<const glm::vec3> body_end,
                                                               std::span<const glm::vec3> body_normals) {
  FIG_RETURN_IF_ERROR(checkInput(cloth_end.size(), cloth_start, body_start, body_end, body_normals, 1.0f));
  if (inverse_masses.size() != m_particles)
    return Status::invalidArgument("inverse_masses: " + std::to_string(inverse_masses.size()) + " given, " +
                                   std::to_string(m_particles) + " expected");
  FIG_RETURN_IF_ERROR(checkSpan(cloth_end, m_particles, "cloth_end"));
  MotionContactStats st;
  detect(cloth_start, cloth_end, body_start, body_end, body_normals, st);
  if (!m_contacts.empty()) project(cloth_end, inverse_masses, body_end, st);
  return st;
}

}  // namespace figurine::cloth
