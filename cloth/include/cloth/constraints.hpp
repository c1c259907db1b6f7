// Constraint projections of the cloth solver: small stateless functions, one per constraint type.
// Each takes particle positions (metres) and inverse masses (1/kg, 0 = pinned) and moves the
// positions so that the constraint is satisfied (hard) or relaxed (compliant, XPBD).
//
// Sources:
//   [PBD]    Müller, Heidelberger, Hennix, Ratcliff 2007, "Position Based Dynamics", JVCI 18(2).
//   [XPBD]   Macklin, Müller, Chentanez 2016, "XPBD: Position-Based Simulation of Compliant
//            Constrained Dynamics", MIG '16.
//   [Small]  Macklin, Storey, Lu, Terdiman, Chentanez, Jeschke, Müller 2019, "Small Steps in
//            Physics Simulation", SCA '19.
//   [LRA]    Kim, Chentanez, Müller 2012, "Long Range Attachments - A Method to Simulate
//            Inextensible Clothing in Computer Games", SCA '12.
//   [UPP]    Macklin, Müller, Chentanez, Kim 2014, "Unified Particle Physics for Real-Time
//            Applications", SIGGRAPH '14.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace figurine::cloth {

/// Below this length a direction is undefined and a projection does nothing (metres).
inline constexpr float kDegenerateLength_m = 1e-9f;

/// XPBD distance constraint C = |x_i − x_j| − rest_length_m between two particles.
/// `alpha_tilde` is the time-step-scaled compliance α/Δt² ([XPBD] eq. 4; 0 = rigid, the PBD case
/// of [PBD] eq. 10-11). `lambda` is the accumulated multiplier of this constraint in the current
/// substep (0 with one iteration per substep, [Small] §4). Returns Δλ ([XPBD] eq. 18):
///   Δλ = (−C − α̃ λ) / (w_i + w_j + α̃),   Δx_i = +w_i Δλ n,   Δx_j = −w_j Δλ n,   n = (x_i−x_j)/|x_i−x_j|
/// Does nothing when both particles are pinned or coincide.
inline float projectDistance(glm::vec3& x_i, float w_i, glm::vec3& x_j, float w_j,
                             float rest_length_m, float alpha_tilde, float lambda = 0.0f) {
  const float w = w_i + w_j + alpha_tilde;
  if (w <= 0.0f) return 0.0f;
  const glm::vec3 d = x_i - x_j;
  const float len = std::sqrt(glm::dot(d, d));
  if (len < kDegenerateLength_m) return 0.0f;
  const float c = len - rest_length_m;
  const float dlambda = (-c - alpha_tilde * lambda) / w;
  const glm::vec3 n = d * (1.0f / len);
  x_i += (w_i * dlambda) * n;
  x_j -= (w_j * dlambda) * n;
  return dlambda;
}

/// Structure-of-arrays view of distance constraints that share no particle (one colour of a
/// phase), for projectDistanceBatch.
struct DistanceBatch {
  const std::uint32_t* i = nullptr;
  const std::uint32_t* j = nullptr;
  const float* rest_length_m = nullptr;
  /// 1 / (w_i + w_j + α̃) per constraint, or 0 where both particles are pinned.
  const float* inv_denominator = nullptr;
  std::size_t count = 0;
};

/// projectDistance for a batch of independent constraints, with λ = 0 (one iteration per
/// substep, [Small]): Δλ_k = −C_k / (w_i + w_j + α̃) ([XPBD] eq. 18), applied as
/// Δx_i = w_i Δλ_k n_k, Δx_j = −w_j Δλ_k n_k. Split into gather / arithmetic / scatter passes so
/// that the arithmetic (square root and division) vectorises. `tmp` holds 4 × min(count, 256)
/// floats.
void projectDistanceBatch(const DistanceBatch& batch, glm::vec3* x, const float* w, float* tmp);

/// Long-range attachment (tether) of a particle to its pinned anchor: the unilateral constraint
/// C = |x − anchor| − max_length_m ≤ 0 ([LRA] eq. 3-4). The anchor has inverse mass 0, so the
/// particle alone moves, straight back onto the sphere of radius max_length_m. Returns whether it
/// moved.
inline bool projectTether(glm::vec3& x, const glm::vec3& anchor, float max_length_m) {
  const glm::vec3 d = x - anchor;
  const float len2 = glm::dot(d, d);
  if (len2 <= max_length_m * max_length_m) return false;
  const float len = std::sqrt(len2);
  x = anchor + d * (max_length_m / len);
  return true;
}

/// Attachment of a particle to a world-space target point with compliance: XPBD distance
/// constraint with rest length 0 against a static point ([XPBD] eq. 18 with w_target = 0).
inline void projectAttachment(glm::vec3& x, float w, const glm::vec3& target, float alpha_tilde) {
  const float denom = w + alpha_tilde;
  if (w <= 0.0f || denom <= 0.0f) return;
  x += (target - x) * (w / denom);
}

/// Position-based friction at a contact ([UPP] eq. 24): the tangential part of the particle's
/// displacement over the substep, `tangential_disp_m` (relative to the collider), is removed if it
/// is below μ_s·d (static) and otherwise shortened by μ_k·d, where d is the penetration depth that
/// the contact resolved. Returns the correction to add to the particle position.
inline glm::vec3 frictionCorrection(const glm::vec3& tangential_disp_m, float depth_m,
                                    float static_mu, float dynamic_mu) {
  const float len = std::sqrt(glm::dot(tangential_disp_m, tangential_disp_m));
  if (len < kDegenerateLength_m) return glm::vec3(0.0f);
  if (len < static_mu * depth_m) return -tangential_disp_m;
  const float k = std::min(dynamic_mu * depth_m / len, 1.0f);
  return -tangential_disp_m * k;
}

/// Result of a collision projection: how deep the particle was (metres, > 0 when it was moved)
/// and the contact normal (unit, pointing out of the collider).
struct Contact {
  float depth_m = 0.0f;
  glm::vec3 normal{0.0f};
};

/// Particle against a sphere grown by `offset_m`: C = |x − c| − (r + offset) ≥ 0 ([PBD] §3.5,
/// inequality constraint, projected only when violated).
inline Contact projectSphere(glm::vec3& x, const glm::vec3& center, float radius_m, float offset_m) {
  const glm::vec3 d = x - center;
  const float r = radius_m + offset_m;
  const float len2 = glm::dot(d, d);
  if (len2 >= r * r) return {};
  const float len = std::sqrt(len2);
  const glm::vec3 n = len > kDegenerateLength_m ? d * (1.0f / len) : glm::vec3(0.0f, 1.0f, 0.0f);
  x = center + n * r;
  return {r - len, n};
}

/// Closest point to `p` on the segment [a, b].
inline glm::vec3 closestPointOnSegment(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 ab = b - a;
  const float l2 = glm::dot(ab, ab);
  const float t = l2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
  return a + ab * t;
}

/// Particle against a capsule (segment [a, b] swept by radius_m) grown by offset_m: the sphere
/// constraint against the closest point of the segment.
inline Contact projectCapsule(glm::vec3& x, const glm::vec3& a, const glm::vec3& b, float radius_m,
                              float offset_m) {
  return projectSphere(x, closestPointOnSegment(x, a, b), radius_m, offset_m);
}

/// Closest point on triangle (a, b, c) to p, by the Voronoi-region walk of Ericson 2005,
/// "Real-Time Collision Detection" §5.1.5.
inline glm::vec3 closestPointOnTriangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                        const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + ab * (d1 / (d1 - d3));
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// A body triangle prepared for many point queries: corners, unit normal n (zero when
/// degenerate) and the unit in-plane normals of its edges pointing inwards, so that "the foot of
/// p lies inside" is three dot products (the edge-plane form of the barycentric test, Ericson
/// 2005, "Real-Time Collision Detection" §5.1.5 / §3.4).
struct TriangleFrame {
  glm::vec3 a{0.0f}, b{0.0f}, c{0.0f};
  glm::vec3 n{0.0f};
  glm::vec3 e_ab{0.0f}, e_bc{0.0f}, e_ca{0.0f};
};

/// Prepares the counter-clockwise triangle (a, b, c) for projectTriangle.
inline TriangleFrame makeTriangleFrame(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  TriangleFrame f;
  f.a = a;
  f.b = b;
  f.c = c;
  const glm::vec3 n = glm::cross(b - a, c - a);
  const float n_len = std::sqrt(glm::dot(n, n));
  if (n_len < kDegenerateLength_m * kDegenerateLength_m) return f;
  f.n = n * (1.0f / n_len);
  auto edge = [&](const glm::vec3& p, const glm::vec3& q) {
    const glm::vec3 e = glm::cross(f.n, q - p);
    const float l = std::sqrt(glm::dot(e, e));
    return l > 0.0f ? e * (1.0f / l) : glm::vec3(0.0f);
  };
  f.e_ab = edge(a, b);
  f.e_bc = edge(b, c);
  f.e_ca = edge(c, a);
  return f;
}

/// Whether the point p, projected along the normal, falls inside the triangle, or outside it by
/// at most `tolerance_m` (default 1 µm).
inline bool footInsideTriangle(const TriangleFrame& f, const glm::vec3& p,
                               float tolerance_m = 1e-6f) {
  return glm::dot(p - f.a, f.e_ab) >= -tolerance_m && glm::dot(p - f.b, f.e_bc) >= -tolerance_m &&
         glm::dot(p - f.c, f.e_ca) >= -tolerance_m;
}

/// Particle against a one-sided triangle (front = counter-clockwise side) with skin offset.
/// `x_prev` is the particle at the start of the substep. Two cases:
///  - continuous: the segment x_prev → x crosses the triangle plane from front to back inside the
///    triangle (ray/triangle test, Möller & Trumbore 1997) — the particle is put back on the front
///    at `offset_m` above the crossing point, so no speed tunnels through;
///  - proximity: the particle is within `offset_m` in front of the triangle, or behind it by less
///    than `max_depth_m`, over its interior — it is pushed along the normal to `offset_m` in front
///    (the unilateral constraint C = n·(x − q) − offset ≥ 0, [PBD] §4.4 eq. 26 with static triangle).
///    In front, at height d, "over the interior" allows the foot up to d outside the triangle's
///    edges: over a convex edge of a closed mesh the two triangles' prisms leave a wedge of width
///    ≈ d·θ (θ the dihedral angle) that belongs to neither, and a particle there would fall
///    through the skin offset unopposed and be kicked out when it reached the next prism (a cloth
///    resting on a 41k-triangle sphere jittered at 0.15 m/s this way). Pushing it to the offset
///    above the extended plane leaves it at least that far from a convex surface.
/// Returns the contact (depth 0 when the particle was not moved).
inline Contact projectTriangle(glm::vec3& x, const glm::vec3& x_prev, const TriangleFrame& f,
                               float offset_m, float max_depth_m) {
  if (glm::dot(f.n, f.n) < 0.5f) return {};
  const float d_now = glm::dot(x - f.a, f.n);
  if (d_now >= offset_m) return {};
  const float d_prev = glm::dot(x_prev - f.a, f.n);
  if (d_prev >= 0.0f && d_now < 0.0f) {
    // Crossed the plane during the substep: is the crossing point inside the triangle?
    const float t = d_prev / (d_prev - d_now);
    const glm::vec3 hit = x_prev + (x - x_prev) * t;
    if (footInsideTriangle(f, hit)) {
      x += f.n * (offset_m - d_now);
      return {offset_m - d_now, f.n};
    }
  }
  if (d_now < -max_depth_m) return {};
  // Proximity: only over the triangle's interior (projection of x falls inside; in front, within
  // the particle's height of it), so neighbouring triangles of a closed mesh do not fight over a
  // particle behind an edge.
  if (!footInsideTriangle(f, x, std::max(1e-6f, d_now))) return {};
  x += f.n * (offset_m - d_now);
  return {offset_m - d_now, f.n};
}

/// projectTriangle for a triangle given by its corners (prepares the frame on the fly).
inline Contact projectTriangle(glm::vec3& x, const glm::vec3& x_prev, const glm::vec3& a,
                               const glm::vec3& b, const glm::vec3& c, float offset_m,
                               float max_depth_m) {
  return projectTriangle(x, x_prev, makeTriangleFrame(a, b, c), offset_m, max_depth_m);
}

/// Two-sided point-triangle constraint between cloth particles (self-collision):
/// C = side · n·(p − a) − thickness ≥ 0 with n the unit normal of (a, b, c) and `side` = ±1 the
/// side p was on at the start of the step, so a particle that crossed within the step is put back
/// ([PBD] §4.4, eq. 26, with the triangle's vertices moving too, weighted by the barycentric
/// coordinates (b0, b1, b2) of the foot point, as Bridson et al. 2002 distribute impulses).
/// Acts only when the foot of p lies inside the triangle and p is less than the thickness behind
/// it. Returns whether anything moved.
inline bool projectPointTriangleTwoSided(glm::vec3& p, float wp, glm::vec3& a, float wa,
                                         glm::vec3& b, float wb, glm::vec3& c, float wc,
                                         float side, float thickness_m) {
  const glm::vec3 e1 = b - a, e2 = c - a;
  glm::vec3 n = glm::cross(e1, e2);
  const float n2 = glm::dot(n, n);
  if (n2 < 1e-20f) return false;
  n *= 1.0f / std::sqrt(n2);
  const float d = side * glm::dot(p - a, n);
  // Deeper than the thickness on the far side, the particle came around the triangle's border
  // (or the side was wrong): pushing it back through would tear the cloth, so leave it.
  if (d >= thickness_m || d <= -thickness_m) return false;
  // Barycentric coordinates of the foot point (Ericson 2005, §3.4).
  const glm::vec3 f = p - a;
  const float d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
  const float d20 = glm::dot(f, e1), d21 = glm::dot(f, e2);
  const float den = d00 * d11 - d01 * d01;
  if (den <= 0.0f) return false;
  const float v = (d11 * d20 - d01 * d21) / den;
  const float w = (d00 * d21 - d01 * d20) / den;
  const float u = 1.0f - v - w;
  if (u < 0.0f || v < 0.0f || w < 0.0f) return false;
  const float denom = wp + wa * u * u + wb * v * v + wc * w * w;
  if (denom <= 0.0f) return false;
  const float s = (thickness_m - d) / denom;
  const glm::vec3 sn = n * (side * s);
  p += wp * sn;
  a -= (wa * u) * sn;
  b -= (wb * v) * sn;
  c -= (wc * w) * sn;
  return true;
}

}  // namespace figurine::cloth
