// Garments on a moving body (GarmentMotion) and the solver-independent frame checks
// (MotionCheck). See garment/motion.hpp.
#include "garment/motion.hpp"
#include "triangle_math.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <glm/common.hpp>
#include <glm/ext/vector_int3.hpp>
#include <glm/geometric.hpp>

#include "cloth/constraints.hpp"
#include "cloth/instance.hpp"
#include "cloth/motion_contact.hpp"
#include "ray_triangle.hpp"
#include "cloth/solver.hpp"

namespace figurine::garment {

using core::Status;

namespace {

template <class T>
Status bad(const char* field, T value, const char* rule) {
  return Status::invalidArgument(std::string(field) + " = " + std::to_string(value) + " must be " + rule);
}

using detail::barycentric;
using detail::finite;

Status checkPositions(std::span<const glm::vec3> p, std::size_t expected, const char* what) {
  if (p.size() != expected)
    return Status::invalidArgument(std::string(what) + ": " + std::to_string(p.size()) + " positions given, " +
                                   std::to_string(expected) + " expected (one per vertex)");
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!finite(p[i]))
      return Status::invalidArgument(std::string(what) + ": position " + std::to_string(i) + " is not finite");
  return Status::ok();
}

Status checkTriangles(std::span<const std::uint32_t> tris, std::size_t vertex_count, const char* what) {
  if (tris.empty() || tris.size() % 3 != 0)
    return Status::invalidArgument(std::string(what) + ": triangle index count " + std::to_string(tris.size()) +
                                   " must be a positive multiple of 3");
  for (std::uint32_t i : tris)
    if (i >= vertex_count)
      return Status::invalidArgument(std::string(what) + ": triangle index " + std::to_string(i) +
                                     " is out of range (" + std::to_string(vertex_count) + " vertices)");
  return Status::ok();
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}


glm::vec3 unitNormal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 n = glm::cross(b - a, c - a);
  const float l = glm::length(n);
  return l > 1e-20f ? n / l : glm::vec3(0.0f);
}

// A dense uniform grid of boxes (CSR: cell -> entries), rebuilt in place without allocating once
// its arrays have grown. Entries are indices into the box lists given to build().
struct TriangleGrid {
  glm::vec3 origin{0.0f};
  float cell = 0.03f;
  glm::ivec3 dim{1};
  std::vector<std::uint32_t> start, items, cursor;
  glm::ivec3 cellOf(const glm::vec3& p) const {
    return glm::clamp(glm::ivec3(glm::floor((p - origin) / cell)), glm::ivec3(0), dim - 1);
  }
  std::size_t index(int x, int y, int z) const { return (std::size_t(z) * dim.y + y) * dim.x + x; }
  void build(std::span<const glm::vec3> lo_box, std::span<const glm::vec3> hi_box, float cell_m);
  // Calls f(entry) for every entry of the cells the box [lo, hi] touches (an entry spanning
  // several cells comes once per cell: deduplicate in f).
  template <class F>
  void visit(const glm::vec3& lo, const glm::vec3& hi, F&& f) const {
    const glm::ivec3 a = cellOf(lo), b = cellOf(hi);
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) {
          const std::size_t c = index(x, y, z);
          for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) f(items[k]);
        }
  }
};

// Counting sort of (cell, entry) pairs into CSR (count, prefix sum, fill): entry i covers the
// cells of the box of cell coordinates [a, b] that range(i, a, b) gives; cells are numbered
// (z * ny + y) * nx + x, entries within a cell in increasing order. Keeps its arrays' capacity.
template <class Range>
void fillCellLists(const glm::ivec3& dim, std::size_t entries, Range&& range, std::vector<std::uint32_t>& start,
                   std::vector<std::uint32_t>& items, std::vector<std::uint32_t>& cursor) {
  const std::size_t cells = std::size_t(dim.x) * dim.y * dim.z;
  auto index = [&](int x, int y, int z) { return (std::size_t(z) * dim.y + y) * dim.x + x; };
  start.assign(cells + 1, 0);
  for (std::size_t i = 0; i < entries; ++i) {
    glm::ivec3 a, b;
    range(i, a, b);
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) ++start[index(x, y, z) + 1];
  }
  for (std::size_t c = 1; c <= cells; ++c) start[c] += start[c - 1];
  items.resize(start[cells]);
  cursor.assign(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < entries; ++i) {
    glm::ivec3 a, b;
    range(i, a, b);
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) items[cursor[index(x, y, z)]++] = static_cast<std::uint32_t>(i);
  }
}

void TriangleGrid::build(std::span<const glm::vec3> lo_box, std::span<const glm::vec3> hi_box, float cell_m) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t i = 0; i < lo_box.size(); ++i) {
    lo = glm::min(lo, lo_box[i]);
    hi = glm::max(hi, hi_box[i]);
  }
  cell = cell_m;
  if (lo_box.empty()) lo = hi = glm::vec3(0.0f);
  // At most ~1M cells: a huge box gets larger cells.
  const glm::vec3 ext = glm::max(hi - lo, glm::vec3(1e-3f));
  cell = std::max(cell, std::cbrt(ext.x * ext.y * ext.z / 1e6f));
  origin = lo;
  dim = glm::max(glm::ivec3(glm::ceil(ext / cell)), glm::ivec3(1));
  fillCellLists(
      dim, lo_box.size(),
      [&](std::size_t i, glm::ivec3& a, glm::ivec3& b) {
        a = cellOf(lo_box[i]);
        b = cellOf(hi_box[i]);
      },
      start, items, cursor);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// GarmentMotion

Status MotionOptions::validate() const {
  if (!(max_step_s >= 0.001f && max_step_s <= 0.05f)) return bad("max_step_s", max_step_s, "in 0.001..0.05");
  if (substeps < 1 || substeps > 256) return bad("substeps", substeps, "in 1..256");
  if (threads < 1 || threads > 16) return bad("threads", threads, "in 1..16");
  if (!(damping_per_s >= 0.0f && damping_per_s <= 100.0f)) return bad("damping_per_s", damping_per_s, "in 0..100");
  if (!(body_point_thickness_m >= 0.0f && body_point_thickness_m <= 0.02f))
    return bad("body_point_thickness_m", body_point_thickness_m, "in 0..0.02");
  if (!(skin_offset_m >= 0.0f && skin_offset_m <= 0.05f)) return bad("skin_offset_m", skin_offset_m, "in 0..0.05");
  return Status::ok();
}

struct GarmentMotion::State {
  State(const MotionOptions& o, cloth::Instance i, cloth::Solver sv)
      : options(o), instance(std::move(i)), solver(std::move(sv)) {}
  MotionOptions options;
  cloth::Instance instance;
  cloth::Solver solver;
  std::vector<glm::vec3> body_prev, body_now, body_step;
  MotionTimings timings;
  std::optional<cloth::MotionContact> contact;
  std::vector<glm::vec3> cloth_start, body_step_start, body_normals;
  std::vector<std::uint32_t> body_triangles;
  // Body vertex -> incident triangles (CSR), for the normals of the selected points only.
  std::vector<std::uint32_t> vt_start, vt_tris;
  // Per cloth step, the body points near the cloth: vertex ids, positions at the step's two ends,
  // outward normals, and their positions at the current substep's two ends (per-substep pass).
  std::vector<std::uint32_t> candidates;  // MotionOptions::body_point_vertices, or every vertex
  std::vector<std::uint32_t> sel;
  std::vector<glm::vec3> sel_start, sel_end, sel_normals, sub_start, sub_end;
  // Pinch guard: the body triangles without a point-contact vertex near the selected points
  // (the hip beside a swinging hand), their corners at the step's two ends, and scratch.
  std::vector<std::uint8_t> thin_tri;  // per body triangle: has a point-contact vertex
  std::vector<std::uint32_t> guard;
  std::vector<glm::vec3> guard_start, guard_end, guard_now, before;
  std::vector<std::uint8_t> cells;
  Status hook_status;
  // Pinch pass (MotionOptions::resolve_pinches). At create: the body triangles within the
  // garment's reach. Per step: those near the cloth in a grid, the particles near two opposing ones and, per particle, its
  // candidate triangles (CSR); per substep they are interpolated between the step's two ends.
  std::vector<std::uint32_t> pinch_capable;
  TriangleGrid pinch_grid;
  std::vector<std::uint32_t> pinch_tri;  // per step: pinch-capable triangles near the cloth
  std::vector<glm::vec3> pinch_lo, pinch_hi;  // their boxes over the step
  std::vector<float> pinch_motion;       // farthest corner motion over the step
  std::vector<glm::vec3> pinch_n;        // their unit normals at the step's end
  std::vector<float> pinch_cand_d;  // per candidate of the current particle: its distance to the triangle's plane
  std::vector<std::uint32_t> pinch_stamp;  // per entry: the last particle whose query met it
  // Per selected particle: its candidates (CSR, pinch_first -> pinch_cand), each an entry of
  // pinch_tri / pinch_n (the triangle and its normal at the step's end).
  std::vector<std::uint32_t> pinch_p, pinch_first, pinch_cand;
  std::span<const glm::vec3> step_end;  // the body at the end of the current step
  // Waistband anchors pinned to the body (MotionOptions::pin_waistband): particle, body triangle,
  // barycentrics of its rest closest point and height above it along the triangle's normal.
  struct BodyPin {
    std::uint32_t particle, tri;
    glm::vec3 bary;
    float height_m;
  };
  std::vector<BodyPin> pins;
  bool hook_points = false;  // the body-point pass runs in the hook
  // Limb capsules: at the previous and the coming frame's end, and at the current step's ends.
  std::vector<LimbCapsule> caps_prev, caps_now, caps_step0, caps_step1;
  void resolveCapsules(std::span<glm::vec3> x, std::span<const glm::vec3> x0, std::span<const float> w, float t0,
                       float t1);
  void selectPinches(std::span<const glm::vec3> end, float h);
  void resolvePinches(std::span<glm::vec3> x, std::span<const float> w, float t1);
  Status movePins(std::span<const glm::vec3> end);
  void selectPoints(std::span<const glm::vec3> end);
  void selectGuard(std::span<const glm::vec3> end);
  void guardPinched(std::span<glm::vec3> x, float t1);
  void substepHook(cloth::Instance& inst, float t0, float t1);
  void pushWithBodyPoints(cloth::Instance& inst, float t0, float t1);
};

namespace {
// Pinch pass: two body triangles oppose each other when their normals are more than ~107
// degrees apart; the body triangles within kReachM of the draped garment's box take part.
constexpr float kOpposedCos = -0.3f;
// Two parts skinning pushed into each other by more than this are not a pinch (MotionCheck
// treats such overlaps as buried surfaces).
constexpr float kMaxOverlapM = 0.004f;
constexpr float kReachM = 0.4f;
constexpr float kPinchCellM = 0.02f;
// Anchors farther than this from the rest body are left free.
constexpr float kPinSearchM = 0.05f;
constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();
}  // namespace

// The particles that may be pinched during the coming step: near (within twice the skin offset,
// 5 mm and their own travel over the step, plus the triangle's) two pinch-capable body triangles
// whose normals oppose each other at the step's end.
void GarmentMotion::State::selectPinches(std::span<const glm::vec3> end, float h) {
  pinch_p.clear();
  pinch_first.assign(1, 0);
  pinch_cand.clear();
  if (pinch_capable.empty()) return;
  const float offset = instance.params().skin_offset_m;
  const auto x = instance.positions();
  const auto v = instance.velocities();
  const auto w = instance.inverseMasses();
  glm::vec3 lo(1e30f), hi(-1e30f);
  float vmax = 0.0f;
  for (std::size_t p = 0; p < x.size(); ++p) {
    if (w[p] == 0.0f) continue;
    lo = glm::min(lo, x[p]);
    hi = glm::max(hi, x[p]);
    vmax = std::max(vmax, glm::length(v[p]));
  }
  const float grow = 2.0f * offset + 0.005f + vmax * h;
  lo -= glm::vec3(grow);
  hi += glm::vec3(grow);
  pinch_tri.clear();
  pinch_lo.clear();
  pinch_hi.clear();
  pinch_motion.clear();
  for (const std::uint32_t t : pinch_capable) {
    glm::vec3 a(1e30f), b(-1e30f);
    float m2 = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3& p0 = body_step_start[body_triangles[3 * t + k]];
      const glm::vec3& p1 = end[body_triangles[3 * t + k]];
      a = glm::min(a, glm::min(p0, p1));
      b = glm::max(b, glm::max(p0, p1));
      m2 = std::max(m2, glm::dot(p1 - p0, p1 - p0));
    }
    if (b.x < lo.x || b.y < lo.y || b.z < lo.z || a.x > hi.x || a.y > hi.y || a.z > hi.z) continue;
    pinch_tri.push_back(t);
    pinch_lo.push_back(a);
    pinch_hi.push_back(b);
    pinch_motion.push_back(std::sqrt(m2));
  }
  if (pinch_tri.empty()) return;
  pinch_n.resize(pinch_tri.size());
  for (std::size_t e = 0; e < pinch_tri.size(); ++e) {
    const std::uint32_t t = 3 * pinch_tri[e];
    pinch_n[e] = unitNormal(end[body_triangles[t]], end[body_triangles[t + 1]], end[body_triangles[t + 2]]);
  }
  // Each triangle is filed in every cell its box over the step covers, so a particle's query
  // reads only the cells of its own small box (a loose grid keyed on centroids had to grow every
  // query by the largest triangle's reach plus its motion: hundreds of cells for a coarse
  // collision proxy's 3 cm triangles or a swinging hand).
  pinch_grid.build(pinch_lo, pinch_hi, kPinchCellM);
  pinch_stamp.assign(pinch_tri.size(), std::numeric_limits<std::uint32_t>::max());
  for (std::size_t p = 0; p < x.size(); ++p) {
    if (w[p] == 0.0f) continue;
    const float reach = 2.0f * offset + 0.005f + glm::length(v[p]) * h;
    const glm::vec3 qlo = x[p] - glm::vec3(reach), qhi = x[p] + glm::vec3(reach);
    const std::size_t first = pinch_cand.size();
    pinch_grid.visit(qlo, qhi, [&](std::uint32_t e) {
      if (pinch_stamp[e] == static_cast<std::uint32_t>(p)) return;  // met in another cell already
      pinch_stamp[e] = static_cast<std::uint32_t>(p);
      const glm::vec3 &a = pinch_lo[e], &b = pinch_hi[e];
      if (b.x < qlo.x || b.y < qlo.y || b.z < qlo.z || a.x > qhi.x || a.y > qhi.y || a.z > qhi.z) return;
      const std::uint32_t t = pinch_tri[e];
      const glm::vec3 q = cloth::closestPointOnTriangle(x[p], body_step_start[body_triangles[3 * t]],
                                                        body_step_start[body_triangles[3 * t + 1]],
                                                        body_step_start[body_triangles[3 * t + 2]]);
      const float r = reach + pinch_motion[e];
      if (glm::dot(q - x[p], q - x[p]) <= r * r) {
        pinch_cand.push_back(e);
        pinch_cand_d.push_back(glm::dot(x[p] - q, pinch_n[e]));
      }
    });
    // Keep the particle only if two of its triangles face each other (normals at the step's end,
    // computed once per triangle and step).
    // ... with the particle between them: the sum of its two distances is the gap between the
    // surfaces, from a small overlap (-kMaxOverlapM) to twice the skin offset plus what the two
    // can close over the step (a slab, both distances negative, is a thin part with the
    // particle inside).
    bool opposed = false;
    const std::uint32_t* cand = pinch_cand.data() + first;
    const std::size_t found = pinch_cand.size() - first;
    for (std::size_t i = 0; i < found && !opposed; ++i) {
      const glm::vec3& ni = pinch_n[cand[i]];
      for (std::size_t j = i + 1; j < found; ++j) {
        // The gap can close during the step by at most the two triangles' motions.
        const float gap = pinch_cand_d[i] + pinch_cand_d[j];
        const float closing = pinch_motion[cand[i]] + pinch_motion[cand[j]];
        if (glm::dot(ni, pinch_n[cand[j]]) < kOpposedCos && gap > -kMaxOverlapM &&
            gap < 2.0f * offset + 0.002f + closing) {
          opposed = true;
          break;
        }
      }
    }
    pinch_cand_d.clear();
    if (!opposed) {
      pinch_cand.resize(first);
      continue;
    }
    pinch_p.push_back(static_cast<std::uint32_t>(p));
    pinch_first.push_back(static_cast<std::uint32_t>(pinch_cand.size()));
  }
}

// Cloth pressed between two body parts. The solver's collider pass projects a particle onto its
// body triangles one after the other ([PBD] §4.4 eq. 26, Gauss-Seidel), so where two opposing
// surfaces leave less than twice the skin offset the last projection wins and the particle can
// end up to the offset inside the other part. Here both unilateral constraints
// C_A = n_A·(x − a) − offset >= 0 and C_B = n_B·(x − b) − offset >= 0 are solved together along
// the most violated one's normal n_A (n_B ≈ −n_A, k = −n_A·n_B): the smallest move into the
// feasible interval when it is not empty, else the point where both distances are equal,
// midway between the surfaces, which is outside both as long as they do not overlap.
void GarmentMotion::State::resolvePinches(std::span<glm::vec3> x, std::span<const float> w, float t1) {
  const float offset = instance.params().skin_offset_m;
  const float max_depth = instance.params().max_body_depth_m;
  const std::span<const glm::vec3> end = step_end;
  for (std::size_t i = 0; i < pinch_p.size(); ++i) {
    const std::uint32_t p = pinch_p[i];
    if (w[p] == 0.0f) continue;
    glm::vec3& xp = x[p];
    float d_a = offset;
    glm::vec3 n_a(0.0f);
    // Distances to the candidates over their interiors, at the end of the substep.
    constexpr std::size_t kMax = 64;
    float dist[kMax];
    glm::vec3 nrm[kMax];
    std::size_t m = 0;
    for (std::uint32_t c = pinch_first[i]; c < pinch_first[i + 1] && m < kMax; ++c) {
      const std::uint32_t e = pinch_cand[c];
      const std::uint32_t t = 3 * pinch_tri[e];
      glm::vec3 corner[3];
      const glm::vec3& s0 = body_step_start[body_triangles[t]];
      corner[0] = s0 + (end[body_triangles[t]] - s0) * t1;
      // Cheap rejection first: the distance to the plane with the step-end normal (a step turns
      // a triangle by a few degrees: 2 mm of slack), then the exact frame for the rest.
      const float d_est = glm::dot(xp - corner[0], pinch_n[e]);
      if (d_est > 2.0f * offset + 0.002f || d_est < -max_depth - 0.002f) continue;
      for (int k = 1; k < 3; ++k) {
        const glm::vec3& sk = body_step_start[body_triangles[t + k]];
        corner[k] = sk + (end[body_triangles[t + k]] - sk) * t1;
      }
      const cloth::TriangleFrame f = cloth::makeTriangleFrame(corner[0], corner[1], corner[2]);
      if (glm::dot(f.n, f.n) < 0.5f) continue;
      const float d = glm::dot(xp - f.a, f.n);
      if (d >= 2.0f * offset || d < -max_depth) continue;
      if (!cloth::footInsideTriangle(f, xp, std::max(1e-6f, d))) continue;
      dist[m] = d;
      nrm[m] = f.n;
      ++m;
      if (d < d_a) {
        d_a = d;
        n_a = f.n;
      }
    }
    if (!(d_a < offset)) continue;  // no constraint violated
    float d_b = 1e30f, k = 0.0f;
    for (std::size_t j = 0; j < m; ++j) {
      const float c = glm::dot(n_a, nrm[j]);
      // Facing A across a gap (or a small overlap), not the far side of a thin part the particle
      // is inside (there both distances are negative and their sum is minus its thickness).
      if (c < kOpposedCos && dist[j] < d_b && d_a + dist[j] > -kMaxOverlapM) {
        d_b = dist[j];
        k = -c;
      }
    }
    if (d_b > 1e29f) continue;  // one-sided: the collider pass's business
    const float lo = offset - d_a, hi = (d_b - offset) / k;
    const float delta = lo <= hi ? lo : (d_b - d_a) / (1.0f + k);
    if (!(delta > 0.0f)) continue;
    xp += n_a * delta;
    ++timings.pinched;
  }
}

// Each anchor pinned to the body rides on its rest triangle, at its rest height along the
// triangle's normal; the solver moves it there linearly over the step.
Status GarmentMotion::State::movePins(std::span<const glm::vec3> end) {
  for (const BodyPin& pin : pins) {
    const glm::vec3& a = end[body_triangles[3 * pin.tri]];
    const glm::vec3& b = end[body_triangles[3 * pin.tri + 1]];
    const glm::vec3& c = end[body_triangles[3 * pin.tri + 2]];
    const glm::vec3 target = a * pin.bary.x + b * pin.bary.y + c * pin.bary.z + unitNormal(a, b, c) * pin.height_m;
    FIG_RETURN_IF_ERROR(instance.movePinned(pin.particle, target));
  }
  return Status::ok();
}

// The body vertices that can meet the cloth during the coming step: those whose straight path
// over the step comes within a margin of the cloth's box at the step's start (the margin covers
// the cloth's own motion over one step: 5 cm, or 3 m/s over the step).
void GarmentMotion::State::selectPoints(std::span<const glm::vec3> end) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& x : instance.positions()) {
    lo = glm::min(lo, x);
    hi = glm::max(hi, x);
  }
  const float margin = std::max(0.05f, 3.0f * options.max_step_s);
  lo -= glm::vec3(margin);
  hi += glm::vec3(margin);
  sel.clear();
  sel_start.clear();
  sel_end.clear();
  sel_normals.clear();
  for (const std::uint32_t v : candidates) {
    const glm::vec3 a = glm::min(body_step_start[v], end[v]), b = glm::max(body_step_start[v], end[v]);
    if (b.x < lo.x || b.y < lo.y || b.z < lo.z || a.x > hi.x || a.y > hi.y || a.z > hi.z) continue;
    sel.push_back(v);
    sel_start.push_back(body_step_start[v]);
    sel_end.push_back(end[v]);
    // Outward vertex normal at the step's end: the area-weighted sum of the incident face normals
    // (counter-clockwise triangles; unnormalised, MotionContact only needs its direction).
    glm::vec3 n(0.0f);
    for (std::uint32_t k = vt_start[v]; k < vt_start[v + 1]; ++k) {
      const std::uint32_t t = 3 * vt_tris[k];
      const glm::vec3& p0 = end[body_triangles[t]];
      n += glm::cross(end[body_triangles[t + 1]] - p0, end[body_triangles[t + 2]] - p0);
    }
    sel_normals.push_back(n);
  }
  sub_start.resize(sel.size());
  sub_end.resize(sel.size());
  selectGuard(end);
}

// The triangles the pinch guard tests: those of the thick parts (no point-contact vertex) within
// a cell (4 cm) of a selected point's path over the step, found through a dense bitmap of 4 cm
// cells over the selected points' box (dilated by one cell).
void GarmentMotion::State::selectGuard(std::span<const glm::vec3> end) {
  guard.clear();
  guard_start.clear();
  guard_end.clear();
  if (sel.empty()) return;
  constexpr float kCell = 0.04f;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::size_t i = 0; i < sel.size(); ++i) {
    lo = glm::min(lo, glm::min(sel_start[i], sel_end[i]));
    hi = glm::max(hi, glm::max(sel_start[i], sel_end[i]));
  }
  lo -= glm::vec3(kCell);
  hi += glm::vec3(kCell);
  const glm::ivec3 dim = glm::max(glm::ivec3(glm::ceil((hi - lo) / kCell)), glm::ivec3(1));
  cells.assign(std::size_t(dim.x) * dim.y * dim.z, 0);
  auto cellOf = [&](const glm::vec3& p) { return glm::clamp(glm::ivec3(glm::floor((p - lo) / kCell)), glm::ivec3(0), dim - 1); };
  auto index = [&](const glm::ivec3& c) { return (std::size_t(c.z) * dim.y + c.y) * dim.x + c.x; };
  for (std::size_t i = 0; i < sel.size(); ++i) {
    const glm::ivec3 a = glm::max(glm::min(cellOf(sel_start[i]), cellOf(sel_end[i])) - 1, glm::ivec3(0));
    const glm::ivec3 b = glm::min(glm::max(cellOf(sel_start[i]), cellOf(sel_end[i])) + 1, dim - 1);
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) cells[index({x, y, z})] = 1;
  }
  const std::size_t n = body_triangles.size() / 3;
  for (std::size_t t = 0; t < n; ++t) {
    if (thin_tri[t]) continue;
    const glm::vec3 c = (end[body_triangles[3 * t]] + end[body_triangles[3 * t + 1]] + end[body_triangles[3 * t + 2]]) / 3.0f;
    if (c.x < lo.x || c.y < lo.y || c.z < lo.z || c.x > hi.x || c.y > hi.y || c.z > hi.z) continue;
    if (!cells[index(cellOf(c))]) continue;
    guard.push_back(static_cast<std::uint32_t>(t));
    for (int k = 0; k < 3; ++k) {
      guard_start.push_back(body_step_start[body_triangles[3 * t + k]]);
      guard_end.push_back(end[body_triangles[3 * t + k]]);
    }
  }
  guard_now.resize(guard_start.size());
}

// Pinch guard: a particle the body points pushed that now lies inside a thick body part (cloth
// caught between a hand and the hip, pushed by the hand into the hip) is put back on that part's
// surface at the skin offset: the hand then overlaps the cloth there, which is what the pinch
// leaves room for, instead of the cloth ending inside the hip. Inside/outside by the closest
// guard triangle (Ericson 2005 §5.1.5) and the side of its plane.
void GarmentMotion::State::guardPinched(std::span<glm::vec3> x, float t1) {
  if (guard.empty()) return;
  for (std::size_t i = 0; i < guard_start.size(); ++i) guard_now[i] = guard_start[i] + (guard_end[i] - guard_start[i]) * t1;
  const float offset = instance.params().skin_offset_m;
  constexpr float kReachM = 0.03f;
  for (std::size_t p = 0; p < x.size(); ++p) {
    if (x[p] == before[p]) continue;
    float best = kReachM * kReachM;
    glm::vec3 q(0.0f), n(0.0f);
    for (std::size_t g = 0; g < guard.size(); ++g) {
      const glm::vec3& a = guard_now[3 * g];
      const glm::vec3& b = guard_now[3 * g + 1];
      const glm::vec3& c = guard_now[3 * g + 2];
      const glm::vec3 qt = cloth::closestPointOnTriangle(x[p], a, b, c);
      const float d2 = glm::dot(qt - x[p], qt - x[p]);
      if (d2 < best) {
        best = d2;
        q = qt;
        n = glm::cross(b - a, c - a);
      }
    }
    const float nl = glm::length(n);
    if (!(nl > 1e-20f)) continue;
    n /= nl;
    if (glm::dot(x[p] - q, n) < offset) x[p] = q + n * offset;
  }
}

namespace {
// Squared distance between the segments [p1, q1] and [p2, q2]: closest points by clamping the
// parameters of the infinite lines' solution (Ericson 2005, "Real-Time Collision Detection",
// §5.1.9, ClosestPtSegmentSegment).
float segmentSegmentDistance2(const glm::vec3& p1, const glm::vec3& q1, const glm::vec3& p2, const glm::vec3& q2) {
  const glm::vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const float a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  float s = 0.0f, t = 0.0f;
  constexpr float kEps = 1e-12f;
  if (a <= kEps && e <= kEps) return glm::dot(r, r);
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0f, 1.0f);
  } else {
    const float c = glm::dot(d1, r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0f, 1.0f);
    } else {
      const float b = glm::dot(d1, d2), den = a * e - b * b;
      s = den > kEps ? std::clamp((b * f - c * e) / den, 0.0f, 1.0f) : 0.0f;
      t = (b * s + f) / e;
      if (t < 0.0f) {
        t = 0.0f;
        s = std::clamp(-c / a, 0.0f, 1.0f);
      } else if (t > 1.0f) {
        t = 1.0f;
        s = std::clamp((b - c) / a, 0.0f, 1.0f);
      }
    }
  }
  const glm::vec3 d = (p1 + d1 * s) - (p2 + d2 * t);
  return glm::dot(d, d);
}

float segmentParameter(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 ab = b - a;
  const float l2 = glm::dot(ab, ab);
  return l2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
}
}  // namespace

// Limb capsules over one substep [t0, t1] of the step. The capsule moves from (a0, b0) to
// (a1, b1); a particle's start x0 is carried along by the translation of the axis point nearest
// it (the rotation over a substep, under 0.01 rad for a swinging forearm, is left out), so p0 ->
// x is its path relative to the capsule at t1. A path that ends inside the core, or crosses it
// (segment-segment distance below core_radius_m with the two ends on opposite sides of the axis),
// went into or through the limb's middle: the particle goes back to the side it started on (its
// radial offset mirrored across the plane through the axis normal to the start's), at the limb's
// surface plus the skin offset. A particle that started inside the core takes the nearest way
// out. Paths outside the core are left to the solver's body-mesh contacts.
void GarmentMotion::State::resolveCapsules(std::span<glm::vec3> x, std::span<const glm::vec3> x0,
                                           std::span<const float> w, float t0, float t1) {
  if (x0.size() != x.size()) return;
  const float offset = instance.params().skin_offset_m;
  for (std::size_t c = 0; c < caps_step1.size(); ++c) {
    const LimbCapsule &s0 = caps_step0[c], &s1 = caps_step1[c];
    const glm::vec3 a0 = s0.a + (s1.a - s0.a) * t0, b0 = s0.b + (s1.b - s0.b) * t0;
    const glm::vec3 a1 = s0.a + (s1.a - s0.a) * t1, b1 = s0.b + (s1.b - s0.b) * t1;
    const float core = s0.core_radius_m + (s1.core_radius_m - s0.core_radius_m) * t1;
    const float surface = s0.radius_m + (s1.radius_m - s0.radius_m) * t1 + offset;
    const float motion = std::max(glm::length(a1 - a0), glm::length(b1 - b0));
    const glm::vec3 lo = glm::min(glm::min(a0, b0), glm::min(a1, b1)) - glm::vec3(core + motion);
    const glm::vec3 hi = glm::max(glm::max(a0, b0), glm::max(a1, b1)) + glm::vec3(core + motion);
    for (std::size_t p = 0; p < x.size(); ++p) {
      if (w[p] == 0.0f) continue;
      const glm::vec3 pl = glm::min(x0[p], x[p]), ph = glm::max(x0[p], x[p]);
      if (ph.x < lo.x || ph.y < lo.y || ph.z < lo.z || pl.x > hi.x || pl.y > hi.y || pl.z > hi.z) continue;
      const float s = segmentParameter(x0[p], a0, b0);
      const glm::vec3 p0 = x0[p] + (a1 + (b1 - a1) * s) - (a0 + (b0 - a0) * s);
      const glm::vec3 n0 = p0 - cloth::closestPointOnSegment(p0, a1, b1);
      const glm::vec3 q1 = cloth::closestPointOnSegment(x[p], a1, b1);
      const glm::vec3 d1 = x[p] - q1;
      const float l0 = glm::length(n0), l1 = glm::length(d1);
      const bool started_out = l0 >= core && l0 > 1e-7f;
      const bool ends_in = l1 < core;
      if (!ends_in) {
        if (!started_out || glm::dot(n0, d1) >= 0.0f) continue;
        if (!(segmentSegmentDistance2(p0, x[p], a1, b1) < core * core)) continue;
      }
      glm::vec3 n;
      if (started_out) {
        const glm::vec3 u = n0 / l0;
        n = d1;
        const float along = glm::dot(n, u);
        if (along < 0.0f) n -= 2.0f * along * u;
        const float ln = glm::length(n);
        n = ln > 1e-7f ? n / ln : u;
      } else if (l1 > 1e-7f) {
        n = d1 / l1;
      } else if (l0 > 1e-7f) {
        n = n0 / l0;
      } else {
        continue;  // on the axis from start to end: no side to choose
      }
      x[p] = q1 + n * surface;
      ++timings.capsule_pushes;
    }
  }
}

// Inside the solver's substep loop (cloth::SubstepHook), after its particle-triangle collider
// pass: the selected body points, linear over the step, from the substep's start to its end.
void GarmentMotion::State::substepHook(cloth::Instance& inst, float t0, float t1) {
  if (!hook_status) return;
  if (!caps_step1.empty()) resolveCapsules(inst.substepPositions(), inst.substepStartPositions(), inst.inverseMasses(), t0, t1);
  if (hook_points && !sel.empty()) pushWithBodyPoints(inst, t0, t1);
  if (options.resolve_pinches && !pinch_p.empty()) resolvePinches(inst.substepPositions(), inst.inverseMasses(), t1);
}

void GarmentMotion::State::pushWithBodyPoints(cloth::Instance& inst, float t0, float t1) {
  before.assign(inst.substepPositions().begin(), inst.substepPositions().end());
  for (std::size_t i = 0; i < sel.size(); ++i) {
    sub_start[i] = sel_start[i] + (sel_end[i] - sel_start[i]) * t0;
    sub_end[i] = sel_start[i] + (sel_end[i] - sel_start[i]) * t1;
  }
  auto r = contact->resolveSubstep(inst.substepStartPositions(), inst.substepPositions(), inst.inverseMasses(), sub_start,
                                   sub_end, sel_normals);
  if (!r) {
    hook_status = r.status();
    return;
  }
  timings.crossings += r->crossings;
  timings.proximity += r->proximity;
  if (r->crossings + r->proximity > 0 && options.body_point_pinch_guard) guardPinched(inst.substepPositions(), t1);
}

GarmentMotion::GarmentMotion() = default;
GarmentMotion::GarmentMotion(GarmentMotion&&) noexcept = default;
GarmentMotion& GarmentMotion::operator=(GarmentMotion&&) noexcept = default;
GarmentMotion::~GarmentMotion() = default;

core::Result<GarmentMotion> GarmentMotion::create(const DrapedGarment& draped, const Pattern& pattern,
                                                  const Body& rest_body, const MotionOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  FIG_RETURN_IF_ERROR(checkTriangles(rest_body.triangles, rest_body.positions_m.size(), "body"));
  FIG_RETURN_IF_ERROR(checkPositions(rest_body.positions_m, rest_body.positions_m.size(), "body"));
  if (!draped.fabric) return Status::invalidArgument("draped garment '" + draped.garment + "' has no fabric");
  FIG_RETURN_IF_ERROR(checkPositions(draped.positions_m, draped.fabric->particleCount(), "draped garment"));
  if (draped.weld.size() != draped.positions_m.size())
    return Status::invalidArgument("draped garment '" + draped.garment + "': weld map has " +
                                   std::to_string(draped.weld.size()) + " entries, " +
                                   std::to_string(draped.positions_m.size()) + " expected");
  for (std::uint32_t w : draped.weld)
    if (w >= draped.positions_m.size())
      return Status::invalidArgument("draped garment '" + draped.garment + "': weld target " + std::to_string(w) +
                                     " is out of range");

  FIG_ASSIGN_OR_RETURN(cloth::Instance inst, cloth::Instance::create(draped.fabric, draped.positions_m));
  // The fabric's solver parameters as drape() uses them, with gravity on from the start: the
  // garment is already sewn and at rest.
  cloth::SimParams params = fabricSimParams(pattern.fabric, options.substeps);
  params.tethers = false;
  params.damping_per_s = options.damping_per_s;
  if (options.skin_offset_m > 0.0f) params.skin_offset_m = options.skin_offset_m;
  FIG_RETURN_IF_ERROR(inst.setParams(params).withContext("garment '" + draped.garment + "'"));
  FIG_RETURN_IF_ERROR(inst.setBodyMesh(rest_body.positions_m, rest_body.triangles));
  // Welded seam vertices stay welded: a rigid zero-length seam to their representative.
  for (std::uint32_t v = 0; v < draped.weld.size(); ++v)
    if (draped.weld[v] != v) FIG_RETURN_IF_ERROR(inst.addSeam(v, draped.weld[v], 0.0f, 0.0f).status());
  FIG_ASSIGN_OR_RETURN(cloth::Solver solver, cloth::Solver::create({options.threads}));

  GarmentMotion gm;
  gm.m = std::make_unique<State>(options, std::move(inst), std::move(solver));
  gm.m->body_prev = rest_body.positions_m;
  gm.m->body_now = rest_body.positions_m;
  gm.m->body_step.resize(rest_body.positions_m.size());
  gm.m->body_step_start = rest_body.positions_m;
  gm.m->body_triangles = rest_body.triangles;
  if (options.body_point_contacts) {
    cloth::MotionContactOptions co;
    co.thickness_m = options.body_point_thickness_m;
    FIG_ASSIGN_OR_RETURN(cloth::MotionContact contact, cloth::MotionContact::create(*draped.fabric, co));
    State& s = *gm.m;
    s.contact.emplace(std::move(contact));
    for (std::uint32_t v : options.body_point_vertices)
      if (v >= rest_body.positions_m.size())
        return Status::invalidArgument("body_point_vertices: vertex " + std::to_string(v) + " is out of range (" +
                                       std::to_string(rest_body.positions_m.size()) + " body vertices)");
    s.candidates = options.body_point_vertices;
    if (s.candidates.empty()) {
      s.candidates.resize(rest_body.positions_m.size());
      for (std::size_t v = 0; v < s.candidates.size(); ++v) s.candidates[v] = static_cast<std::uint32_t>(v);
    }
    std::vector<std::uint8_t> thin_vertex(rest_body.positions_m.size(), 0);
    for (std::uint32_t v : s.candidates) thin_vertex[v] = 1;
    s.thin_tri.assign(rest_body.triangles.size() / 3, 0);
    for (std::size_t t = 0; t < s.thin_tri.size(); ++t)
      s.thin_tri[t] = thin_vertex[rest_body.triangles[3 * t]] | thin_vertex[rest_body.triangles[3 * t + 1]] |
                      thin_vertex[rest_body.triangles[3 * t + 2]];
    s.body_normals.resize(rest_body.positions_m.size());
    s.vt_start.assign(rest_body.positions_m.size() + 1, 0);
    for (std::uint32_t i : s.body_triangles) ++s.vt_start[i + 1];
    for (std::size_t v = 0; v < rest_body.positions_m.size(); ++v) s.vt_start[v + 1] += s.vt_start[v];
    s.vt_tris.resize(s.body_triangles.size());
    std::vector<std::uint32_t> cursor(s.vt_start.begin(), s.vt_start.end() - 1);
    for (std::size_t k = 0; k < s.body_triangles.size(); ++k) s.vt_tris[cursor[s.body_triangles[k]]++] = static_cast<std::uint32_t>(k / 3);
    s.hook_points = options.body_point_contacts_per_substep;
  }
  State& s = *gm.m;
  if (options.resolve_pinches || (options.pin_waistband && !draped.anchors.empty())) {
    // The rest body's triangles in a grid, for the two set-up searches below.
    const auto& x = rest_body.positions_m;
    const auto& tris = rest_body.triangles;
    const std::size_t nt = tris.size() / 3;
    std::vector<glm::vec3> lo(nt), hi(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      lo[t] = glm::min(x[tris[3 * t]], glm::min(x[tris[3 * t + 1]], x[tris[3 * t + 2]]));
      hi[t] = glm::max(x[tris[3 * t]], glm::max(x[tris[3 * t + 1]], x[tris[3 * t + 2]]));
    }
    TriangleGrid grid;
    grid.build(lo, hi, kPinchCellM);
    std::vector<std::uint32_t> stamp(nt, 0);
    std::uint32_t query = 0;
    if (options.resolve_pinches) {
      // The triangles within the garment's reach (its draped box grown by 0.4 m: a swinging hem
      // or sleeve); the rest of the body never meets it. Every one of them can take part in a
      // pinch: restricting them to where two parts face each other at rest missed the upper arm
      // pressed onto the torso in the turn (the arm hangs farther out at rest).
      glm::vec3 glo(1e30f), ghi(-1e30f);
      for (const glm::vec3& p : draped.positions_m) {
        glo = glm::min(glo, p);
        ghi = glm::max(ghi, p);
      }
      glo -= glm::vec3(kReachM);
      ghi += glm::vec3(kReachM);
      for (std::size_t t = 0; t < nt; ++t) {
        const glm::vec3 ctr = (x[tris[3 * t]] + x[tris[3 * t + 1]] + x[tris[3 * t + 2]]) / 3.0f;
        if (glm::all(glm::greaterThanEqual(ctr, glo)) && glm::all(glm::lessThanEqual(ctr, ghi)))
          s.pinch_capable.push_back(static_cast<std::uint32_t>(t));
      }
    }
    if (options.pin_waistband) {
      // Each waistband anchor (on a pelvis or leg panel) on its closest rest triangle (Ericson
      // 2005 §5.1.5), at its height above it.
      std::vector<std::uint32_t> pinned;
      for (const std::uint32_t a : draped.anchors) {
        if (a >= draped.positions_m.size())
          return Status::invalidArgument("draped garment '" + draped.garment + "': anchor " + std::to_string(a) +
                                         " is out of range");
        if (a >= draped.mesh.panel.size() || draped.mesh.panel[a] >= pattern.panels.size()) continue;
        const std::string& region = pattern.panels[draped.mesh.panel[a]].placement.region;
        if (region != "pelvis" && region != "left_leg" && region != "right_leg") continue;
        const glm::vec3 p = draped.positions_m[a];
        float best = kPinSearchM * kPinSearchM;
        std::uint32_t tri = kNoTriangle;
        glm::vec3 q_best(0.0f);
        ++query;
        grid.visit(p - glm::vec3(kPinSearchM), p + glm::vec3(kPinSearchM), [&](std::uint32_t u) {
          if (stamp[u] == query) return;
          stamp[u] = query;
          const glm::vec3 q = cloth::closestPointOnTriangle(p, x[tris[3 * u]], x[tris[3 * u + 1]], x[tris[3 * u + 2]]);
          const float d2 = glm::dot(q - p, q - p);
          if (d2 < best) {
            best = d2;
            tri = u;
            q_best = q;
          }
        });
        if (tri == kNoTriangle) continue;
        const glm::vec3 &ta = x[tris[3 * tri]], &tb = x[tris[3 * tri + 1]], &tc = x[tris[3 * tri + 2]];
        s.pins.push_back({a, tri, barycentric(q_best, ta, tb, tc), glm::dot(p - q_best, unitNormal(ta, tb, tc))});
        pinned.push_back(a);
      }
      if (!pinned.empty()) FIG_RETURN_IF_ERROR(s.instance.setPinned(pinned));
    }
  }
  {
    // Also for limb capsules, which any advance() may bring.
    State* sp = gm.m.get();  // the State stays put when the GarmentMotion is moved
    s.instance.setSubstepHook([sp](cloth::Instance& cloth_inst, int, int, float t0, float t1) { sp->substepHook(cloth_inst, t0, t1); });
  }
  return gm;
}

Status GarmentMotion::advance(std::span<const glm::vec3> body_positions_m, float dt_s) {
  return advance(body_positions_m, dt_s, {});
}

Status GarmentMotion::advance(std::span<const glm::vec3> body_positions_m, float dt_s,
                              std::span<const LimbCapsule> limb_capsules) {
  if (!(dt_s > 0.0f && dt_s <= 1.0f)) return bad("dt_s", dt_s, "in (0, 1] s");
  FIG_RETURN_IF_ERROR(checkPositions(body_positions_m, m->body_now.size(), "body"));
  for (std::size_t c = 0; c < limb_capsules.size(); ++c) {
    const LimbCapsule& lc = limb_capsules[c];
    // The name is built only for an error: this check runs every frame for every capsule.
    const auto where = [c] { return "limb capsule " + std::to_string(c); };
    if (!finite(lc.a) || !finite(lc.b)) return Status::invalidArgument(where() + ": end points must be finite");
    if (!(lc.core_radius_m > 0.0f && lc.core_radius_m <= lc.radius_m))
      return Status::invalidArgument(where() + ": core_radius_m = " + std::to_string(lc.core_radius_m) +
                                     " must be above 0 and at most radius_m = " + std::to_string(lc.radius_m));
    if (!(lc.radius_m <= 0.2f)) return bad((where() + ": radius_m").c_str(), lc.radius_m, "at most 0.2");
  }
  State& s = *m;
  s.timings = {};
  if (limb_capsules.size() != s.caps_now.size()) s.caps_now.assign(limb_capsules.begin(), limb_capsules.end());
  s.caps_prev = s.caps_now;
  s.caps_now.assign(limb_capsules.begin(), limb_capsules.end());
  s.caps_step0.resize(limb_capsules.size());
  s.caps_step1.resize(limb_capsules.size());
  // A sleeping instance skips its steps and the hook with them: moving capsules wake it.
  for (std::size_t c = 0; c < s.caps_now.size(); ++c)
    if (s.caps_now[c].a != s.caps_prev[c].a || s.caps_now[c].b != s.caps_prev[c].b) {
      s.instance.wake();
      break;
    }
  std::copy(s.body_now.begin(), s.body_now.end(), s.body_prev.begin());
  std::copy(body_positions_m.begin(), body_positions_m.end(), s.body_now.begin());
  const int steps = std::max(1, static_cast<int>(std::ceil(dt_s / s.options.max_step_s - 1e-4f)));
  const float h = dt_s / static_cast<float>(steps);
  for (int k = 1; k <= steps; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    // The body between two frames, linearly (its triangles are then swept over the substeps).
    const float a = static_cast<float>(k) / static_cast<float>(steps);
    std::span<const glm::vec3> target = s.body_now;
    auto capsuleAt = [&](std::size_t c, float f) {
      const LimbCapsule &p = s.caps_prev[c], &n = s.caps_now[c];
      return LimbCapsule{p.a + (n.a - p.a) * f, p.b + (n.b - p.b) * f, p.core_radius_m + (n.core_radius_m - p.core_radius_m) * f,
                         p.radius_m + (n.radius_m - p.radius_m) * f};
    };
    for (std::size_t c = 0; c < s.caps_now.size(); ++c) {
      s.caps_step0[c] = capsuleAt(c, static_cast<float>(k - 1) / static_cast<float>(steps));
      s.caps_step1[c] = capsuleAt(c, a);
    }
    if (k < steps) {
      for (std::size_t i = 0; i < s.body_step.size(); ++i) s.body_step[i] = s.body_prev[i] + (s.body_now[i] - s.body_prev[i]) * a;
      target = s.body_step;
    }
    FIG_RETURN_IF_ERROR(s.instance.updateBodyPositions(target));
    s.timings.collider_ms += msSince(t0);
    s.step_end = target;
    if (k == 1) std::copy(s.body_prev.begin(), s.body_prev.end(), s.body_step_start.begin());
    if (!s.pins.empty() || s.options.resolve_pinches) {
      const auto t2 = std::chrono::steady_clock::now();
      FIG_RETURN_IF_ERROR(s.movePins(target));
      if (s.options.resolve_pinches) s.selectPinches(target, h);
      s.timings.pinch_ms += msSince(t2);
    }
    if (s.contact) {
      const auto t2 = std::chrono::steady_clock::now();
      if (s.options.body_point_contacts_per_substep) s.selectPoints(target);
      else s.cloth_start.assign(s.instance.positions().begin(), s.instance.positions().end());
      s.timings.contact_ms += msSince(t2);
    }
    const auto t1 = std::chrono::steady_clock::now();
    const Status st = s.solver.step(s.instance, h);
    s.timings.cloth_ms += msSince(t1);
    if (!st) return st;
    if (!s.hook_status) return s.hook_status.withContext("body points against the cloth");
    s.step_end = {};
    if (s.contact && !s.options.body_point_contacts_per_substep) {
      // Body vertices against the cloth's triangles over the same step (the solver has kept the
      // particles out of the body's triangles; this keeps the body's vertices out of the cloth's).
      const auto t2 = std::chrono::steady_clock::now();
      // Outward vertex normals of the body at the step's end: area-weighted sums of the face
      // normals (counter-clockwise triangles; unnormalised, MotionContact only needs directions).
      std::fill(s.body_normals.begin(), s.body_normals.end(), glm::vec3(0.0f));
      for (std::size_t t = 0; t + 2 < s.body_triangles.size(); t += 3) {
        const std::uint32_t i0 = s.body_triangles[t], i1 = s.body_triangles[t + 1], i2 = s.body_triangles[t + 2];
        const glm::vec3 fn = glm::cross(target[i1] - target[i0], target[i2] - target[i0]);
        s.body_normals[i0] += fn;
        s.body_normals[i1] += fn;
        s.body_normals[i2] += fn;
      }
      FIG_ASSIGN_OR_RETURN(const cloth::MotionContactStats cs,
                           s.contact->resolve(s.instance, s.cloth_start, s.body_step_start, target, s.body_normals, h));
      s.timings.crossings += cs.crossings;
      s.timings.proximity += cs.proximity;
      s.timings.contact_ms += msSince(t2);
    }
    std::copy(target.begin(), target.end(), s.body_step_start.begin());
    ++s.timings.steps;
  }
  return Status::ok();
}

std::span<const glm::vec3> GarmentMotion::positions() const { return m->instance.positions(); }
std::span<const glm::vec3> GarmentMotion::bodyPositions() const { return m->body_now; }
float GarmentMotion::skinOffsetM() const { return m->instance.params().skin_offset_m; }
const MotionTimings& GarmentMotion::lastTimings() const { return m->timings; }

// ---------------------------------------------------------------------------------------------
// MotionCheck

namespace {

constexpr std::uint32_t kNoAnchor = std::numeric_limits<std::uint32_t>::max();
constexpr float kAnchorLiftM = 0.001f;
constexpr std::uint8_t kBuriedUnknown = 0, kNotBuried = 1, kBuried = 2;

// Segment p + t d, t in [0, 1], against triangle (a, b, c), both sides. Returns t or a negative
// value.
float segmentTriangle(const glm::vec3& p, const glm::vec3& d, const glm::vec3& a, const glm::vec3& b,
                      const glm::vec3& c) {
  const float t = detail::rayTriangle(p, d, a, b, c, 1e-20f);
  return t <= 1.0f ? t : -1.0f;
}

}  // namespace

Status MotionCheckOptions::validate() const {
  if (!(allowed_depth_m >= 0.0f && allowed_depth_m <= 0.1f)) return bad("allowed_depth_m", allowed_depth_m, "in 0..0.1");
  if (!(anchor_search_m >= 0.01f && anchor_search_m <= 1.0f)) return bad("anchor_search_m", anchor_search_m, "in 0.01..1");
  if (!(max_edge_ratio > 1.0f && std::isfinite(max_edge_ratio))) return bad("max_edge_ratio", max_edge_ratio, "finite and > 1");
  if (!(tunnel_min_thickness_m >= 0.0f && tunnel_min_thickness_m <= 0.1f))
    return bad("tunnel_min_thickness_m", tunnel_min_thickness_m, "in 0..0.1");
  if (!(tunnel_min_depth_m >= 0.0f && tunnel_min_depth_m <= 0.05f))
    return bad("tunnel_min_depth_m", tunnel_min_depth_m, "in 0..0.05");
  if (!(tunnel_min_depth_fraction >= 0.0f && tunnel_min_depth_fraction <= 1.0f))
    return bad("tunnel_min_depth_fraction", tunnel_min_depth_fraction, "in 0..1");
  return Status::ok();
}

core::Result<MotionCheck> MotionCheck::create(std::vector<std::uint32_t> triangles,
                                              std::shared_ptr<const cloth::Fabric> fabric,
                                              const MotionCheckOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  std::uint32_t max_index = 0;
  for (std::uint32_t i : triangles) max_index = std::max(max_index, i);
  FIG_RETURN_IF_ERROR(checkTriangles(triangles, std::size_t(max_index) + 1, "body"));
  MotionCheck c;
  c.m_vertex_count = max_index + 1;
  c.m_triangles = std::move(triangles);
  c.m_fabric = std::move(fabric);
  c.m_options = options;
  c.m_stamp.assign(c.m_triangles.size() / 3, 0);
  return c;
}

Status MotionCheck::validateInput(std::span<const glm::vec3> body, std::span<const glm::vec3> garment) const {
  if (body.size() < m_vertex_count)
    return Status::invalidArgument("body: " + std::to_string(body.size()) + " positions given, the triangles need " +
                                   std::to_string(m_vertex_count));
  FIG_RETURN_IF_ERROR(checkPositions(body, body.size(), "body"));
  if (m_fabric && garment.size() != m_fabric->particleCount())
    return Status::invalidArgument("garment: " + std::to_string(garment.size()) + " positions given, the fabric has " +
                                   std::to_string(m_fabric->particleCount()) + " particles");
  if (!m_anchor_tri.empty() && garment.size() != m_anchor_tri.size())
    return Status::invalidArgument("garment: " + std::to_string(garment.size()) + " positions given, begin() had " +
                                   std::to_string(m_anchor_tri.size()));
  return Status::ok();
}

void MotionCheck::buildGrid(std::span<const glm::vec3> body) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (std::uint32_t v = 0; v < m_vertex_count; ++v) { lo = glm::min(lo, body[v]); hi = glm::max(hi, body[v]); }
  // About 3 cm cells, fewer for a huge body so the grid stays at most ~2M cells.
  const glm::vec3 ext = hi - lo;
  m_cell_m = std::max(0.03f, std::cbrt(std::max(ext.x, 1e-3f) * std::max(ext.y, 1e-3f) * std::max(ext.z, 1e-3f) / 2e6f));
  m_grid_min = lo - glm::vec3(m_cell_m * 0.5f);
  auto dim = [&](float e) { return std::max(1, static_cast<int>(std::ceil((e + m_cell_m) / m_cell_m))); };
  m_nx = dim(ext.x);
  m_ny = dim(ext.y);
  m_nz = dim(ext.z);
  const std::size_t tri_count = m_triangles.size() / 3;
  auto range = [&](std::size_t t, glm::ivec3& a, glm::ivec3& b) {
    const glm::vec3& p0 = body[m_triangles[3 * t]];
    const glm::vec3& p1 = body[m_triangles[3 * t + 1]];
    const glm::vec3& p2 = body[m_triangles[3 * t + 2]];
    const glm::vec3 mn = (glm::min(p0, glm::min(p1, p2)) - m_grid_min) / m_cell_m;
    const glm::vec3 mx = (glm::max(p0, glm::max(p1, p2)) - m_grid_min) / m_cell_m;
    a = glm::clamp(glm::ivec3(glm::floor(mn)), glm::ivec3(0), glm::ivec3(m_nx - 1, m_ny - 1, m_nz - 1));
    b = glm::clamp(glm::ivec3(glm::floor(mx)), glm::ivec3(0), glm::ivec3(m_nx - 1, m_ny - 1, m_nz - 1));
  };
  fillCellLists(glm::ivec3(m_nx, m_ny, m_nz), tri_count, range, m_cell_start, m_cell_tris, m_cursor);
}

std::uint32_t MotionCheck::closest(std::span<const glm::vec3> body, const glm::vec3& p, float radius_m,
                                   std::uint32_t skip, glm::vec3& q_out) {
  const glm::ivec3 c(glm::floor((p - m_grid_min) / m_cell_m));
  const int max_ring = static_cast<int>(std::ceil(radius_m / m_cell_m));
  float best = radius_m * radius_m;
  std::uint32_t best_t = kNoAnchor;
  ++m_query;
  // Shells of cells at Chebyshev distance r; stop once the best point is closer than the
  // nearest cell the next shell could hold.
  for (int r = 0; r <= max_ring; ++r) {
    const float reach = (static_cast<float>(r) - 1.0f) * m_cell_m;
    if (best_t != kNoAnchor && reach > 0.0f && reach * reach > best) break;
    for (int z = c.z - r; z <= c.z + r; ++z)
      for (int y = c.y - r; y <= c.y + r; ++y)
        for (int x = c.x - r; x <= c.x + r; ++x) {
          if (std::max({std::abs(x - c.x), std::abs(y - c.y), std::abs(z - c.z)}) != r) continue;
          if (x < 0 || y < 0 || z < 0 || x >= m_nx || y >= m_ny || z >= m_nz) continue;
          const std::size_t cell = (std::size_t(z) * m_ny + y) * m_nx + x;
          for (std::uint32_t k = m_cell_start[cell]; k < m_cell_start[cell + 1]; ++k) {
            const std::uint32_t t = m_cell_tris[k];
            if (m_stamp[t] == m_query || t == skip) continue;
            m_stamp[t] = m_query;
            const glm::vec3 q = cloth::closestPointOnTriangle(p, body[m_triangles[3 * t]], body[m_triangles[3 * t + 1]],
                                                              body[m_triangles[3 * t + 2]]);
            const float d2 = glm::dot(q - p, q - p);
            if (d2 < best) {
              best = d2;
              best_t = t;
              q_out = q;
            }
          }
        }
  }
  return best_t;
}

glm::vec3 MotionCheck::triangleNormal(std::span<const glm::vec3> body, std::uint32_t t) const {
  const glm::vec3& p0 = body[m_triangles[3 * t]];
  const glm::vec3 n = glm::cross(body[m_triangles[3 * t + 1]] - p0, body[m_triangles[3 * t + 2]] - p0);
  const float l = glm::length(n);
  return l > 1e-20f ? n / l : glm::vec3(0.0f);
}

void MotionCheck::findBuried(std::span<const glm::vec3> /*body*/) {
  // Buried or not is decided on demand (isBuried) for the triangles the check meets, cached for
  // the frame: evaluating every body triangle each frame was 61 % of `figurine animate`'s CPU.
  m_buried.assign(m_triangles.size() / 3, kBuriedUnknown);
  m_buried_count = 0;
}

bool MotionCheck::isBuried(std::span<const glm::vec3> body, std::uint32_t t) {
  // A triangle is buried when a point 1 mm above its centroid lies inside another part of the
  // body: skinning made two parts overlap there (armpit, groin). Cloth cannot be outside such a
  // surface, so contacts with it are not counted against the garment.
  if (!m_options.ignore_self_intersections) return false;
  if (m_buried[t] == kBuriedUnknown) {
    const glm::vec3 nt = triangleNormal(body, t);
    const glm::vec3 c = (body[m_triangles[3 * t]] + body[m_triangles[3 * t + 1]] + body[m_triangles[3 * t + 2]]) / 3.0f +
                        nt * kAnchorLiftM;
    glm::vec3 q(0.0f);
    const std::uint32_t o = closest(body, c, 0.03f, t, q);
    const bool buried = o != kNoAnchor && glm::dot(c - q, triangleNormal(body, o)) < 0.0f;
    m_buried[t] = buried ? kBuried : kNotBuried;
    m_buried_count += buried ? 1 : 0;
  }
  return m_buried[t] == kBuried;
}

void MotionCheck::anchor(std::span<const glm::vec3> body, std::span<const glm::vec3> garment) {
  m_anchor_tri.assign(garment.size(), kNoAnchor);
  m_anchor_bary.assign(garment.size(), glm::vec3(0.0f));
  for (std::size_t g = 0; g < garment.size(); ++g) {
    const glm::vec3 p = garment[g];
    if (!finite(p)) continue;
    glm::vec3 q(0.0f);
    const std::uint32_t t = closest(body, p, m_options.anchor_search_m, kNoAnchor, q);
    if (t == kNoAnchor) continue;
    m_anchor_tri[g] = t;
    m_anchor_bary[g] = barycentric(q, body[m_triangles[3 * t]], body[m_triangles[3 * t + 1]], body[m_triangles[3 * t + 2]]);
  }
}

float MotionCheck::insideDepth(std::span<const glm::vec3> body, const glm::vec3& p, glm::vec3* q_out) {
  // Distance to the closest body triangle (Ericson 2005 §5.1.5) from a point known to be inside:
  // its depth. Searched within 5 cm; deeper counts as 5 cm.
  glm::vec3 q(0.0f);
  constexpr float kReachM = 0.05f;
  const bool found = closest(body, p, kReachM, kNoAnchor, q) != kNoAnchor;
  if (q_out) *q_out = found ? q : p;
  return found ? glm::length(q - p) : kReachM;
}

float MotionCheck::rayExit(std::span<const glm::vec3> body, const glm::vec3& o, const glm::vec3& dir, float max_m) {
  // The first body triangle the ray o + t dir (unit dir, 0 < t <= max_m) meets (Möller & Trumbore
  // 1997): the grid cells of points a quarter cell apart along it, each triangle tested once.
  float best = max_m;
  ++m_query;
  const int samples = std::max(1, static_cast<int>(std::ceil(max_m / (0.25f * m_cell_m))));
  std::size_t last_cell = std::numeric_limits<std::size_t>::max();
  for (int k = 0; k <= samples; ++k) {
    const float t = max_m * static_cast<float>(k) / static_cast<float>(samples);
    if (t > best + m_cell_m) break;
    const glm::ivec3 c = glm::clamp(glm::ivec3(glm::floor((o + dir * t - m_grid_min) / m_cell_m)), glm::ivec3(0),
                                    glm::ivec3(m_nx - 1, m_ny - 1, m_nz - 1));
    const std::size_t cell = (std::size_t(c.z) * m_ny + c.y) * m_nx + c.x;
    if (cell == last_cell) continue;
    last_cell = cell;
    for (std::uint32_t e = m_cell_start[cell]; e < m_cell_start[cell + 1]; ++e) {
      const std::uint32_t tri = m_cell_tris[e];
      if (m_stamp[tri] == m_query) continue;
      m_stamp[tri] = m_query;
      const float th = detail::rayTriangle(o, dir, body[m_triangles[3 * tri]], body[m_triangles[3 * tri + 1]],
                                           body[m_triangles[3 * tri + 2]], 1e-20f);
      if (th > 1e-6f && th < best) best = th;
    }
  }
  return best;
}

// Whether the middle m of an inside stretch lies in the core of the body part: its depth d, and
// the distance e from m on through the part, away from the nearest surface point, to the far
// surface; the part is d + e thick there, and m is in its core when 2d / (d + e) reaches the
// option's fraction. Also deeper than tunnel_min_depth_m.
bool MotionCheck::deepInside(std::span<const glm::vec3> body, const glm::vec3& m) {
  glm::vec3 q(0.0f);
  const float d = insideDepth(body, m, &q);
  if (!(d > m_options.tunnel_min_depth_m)) return false;
  if (m_options.tunnel_min_depth_fraction <= 0.0f) return true;
  const glm::vec3 away = m - q;
  const float l = glm::length(away);
  if (!(l > 1e-7f)) return true;
  const float e = rayExit(body, m, away / l, 0.5f);
  return 2.0f * d / (d + e) >= m_options.tunnel_min_depth_fraction;
}

int MotionCheck::passes(std::span<const glm::vec3> body, const glm::vec3& a, const glm::vec3& b, float min_inside_m) {
  const glm::vec3 d = b - a;
  const float len = glm::length(d);
  if (!(len > 1e-6f)) return 0;
  const glm::ivec3 lo = glm::clamp(glm::ivec3(glm::floor((glm::min(a, b) - m_grid_min) / m_cell_m)), glm::ivec3(0),
                                   glm::ivec3(m_nx - 1, m_ny - 1, m_nz - 1));
  const glm::ivec3 hi = glm::clamp(glm::ivec3(glm::floor((glm::max(a, b) - m_grid_min) / m_cell_m)), glm::ivec3(0),
                                   glm::ivec3(m_nx - 1, m_ny - 1, m_nz - 1));
  m_hits.clear();
  ++m_query;
  for (int z = lo.z; z <= hi.z; ++z)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const std::size_t cell = (std::size_t(z) * m_ny + y) * m_nx + x;
        for (std::uint32_t k = m_cell_start[cell]; k < m_cell_start[cell + 1]; ++k) {
          const std::uint32_t t = m_cell_tris[k];
          if (m_stamp[t] == m_query) continue;
          m_stamp[t] = m_query;
          const float th = segmentTriangle(a, d, body[m_triangles[3 * t]], body[m_triangles[3 * t + 1]],
                                           body[m_triangles[3 * t + 2]]);
          if (th >= 0.0f) m_hits.push_back({th, t});
        }
      }
  // A segment through a shared edge or vertex hits several triangles at the same point: count it
  // once (hits closer than 0.05 mm along the segment merge). The segment starts outside, so
  // hits 0-1, 2-3, ... bound the stretches inside the body; a stretch counts when it is thicker
  // than min_inside_m (two body surfaces pressed together, e.g. the inner thighs, leave inside
  // stretches of a millimetre or so, which are not a limb) and neither of its ends is buried.
  std::sort(m_hits.begin(), m_hits.end(), [](const Hit& x, const Hit& y) { return x.t < y.t; });
  int n = 0, through = 0;
  float last = -1.0f;
  Hit entered{0.0f, 0};
  for (const Hit& h : m_hits) {
    if (n == 0 || (h.t - last) * len > 5e-5f) {
      if (n % 2 == 0) entered = h;
      else if ((h.t - entered.t) * len > min_inside_m && !isBuried(body, entered.tri) && !isBuried(body, h.tri) &&
               deepInside(body, a + d * (0.5f * (entered.t + h.t))))
        ++through;
      ++n;
    }
    last = h.t;
  }
  return through;
}

Status MotionCheck::begin(std::span<const glm::vec3> body_positions_m, std::span<const glm::vec3> garment_positions_m) {
  m_anchor_tri.clear();
  FIG_RETURN_IF_ERROR(validateInput(body_positions_m, garment_positions_m));
  buildGrid(body_positions_m);
  anchor(body_positions_m, garment_positions_m);
  return Status::ok();
}

core::Result<FrameCheck> MotionCheck::check(std::span<const glm::vec3> body_positions_m,
                                            std::span<const glm::vec3> garment_positions_m) {
  if (m_anchor_tri.empty() && !garment_positions_m.empty())
    return Status::invalidArgument("MotionCheck::check before begin()");
  FIG_RETURN_IF_ERROR(validateInput(body_positions_m, garment_positions_m));
  FrameCheck fc;
  for (const glm::vec3& p : garment_positions_m)
    if (!finite(p)) fc.finite = false;
  if (m_fabric && fc.finite)
    for (const cloth::DistanceConstraint& c : m_fabric->constraints(cloth::Phase::kStretch))
      if (c.rest_length_m > 0.0f)
        fc.max_edge_ratio = std::max(
            fc.max_edge_ratio, glm::length(garment_positions_m[c.i] - garment_positions_m[c.j]) / c.rest_length_m);
  fc.exploded = !fc.finite || fc.max_edge_ratio > m_options.max_edge_ratio;
  if (!fc.finite) return fc;

  // Penetration: exact signed distance on the posed body.
  Body posed;
  posed.positions_m.assign(body_positions_m.begin(), body_positions_m.end());
  posed.triangles = m_triangles;
  const std::vector<float> sd = signedDistanceToBody(
      posed, std::vector<glm::vec3>(garment_positions_m.begin(), garment_positions_m.end()), 0.1f);
  buildGrid(body_positions_m);
  findBuried(body_positions_m);
  for (std::size_t g = 0; g < sd.size(); ++g) {
    if (!(sd[g] < 0.0f)) continue;
    glm::vec3 q(0.0f);
    const std::uint32_t t = closest(body_positions_m, garment_positions_m[g], 0.1f, kNoAnchor, q);
    if (t != kNoAnchor && isBuried(body_positions_m, t)) continue;  // inside where the body overlaps itself
    fc.max_penetration_m = std::max(fc.max_penetration_m, -sd[g]);
    if (-sd[g] > m_options.allowed_depth_m) {
      ++fc.penetrating;
      fc.penetrating_vertices.push_back(static_cast<std::uint32_t>(g));
    }
  }

  // Tunnelling: from each anchor, carried along with the body, to the vertex's new position.
  for (std::size_t g = 0; g < garment_positions_m.size(); ++g) {
    const std::uint32_t t = m_anchor_tri[g];
    if (t == kNoAnchor) continue;
    const glm::vec3 w = m_anchor_bary[g];
    const glm::vec3& p0 = body_positions_m[m_triangles[3 * t]];
    const glm::vec3& p1 = body_positions_m[m_triangles[3 * t + 1]];
    const glm::vec3& p2 = body_positions_m[m_triangles[3 * t + 2]];
    // The anchor lifted 1 mm off the surface along its triangle's outward normal, so the segment
    // starts outside: a stretch inside the body between two crossings means it passed through.
    const glm::vec3 nrm = glm::cross(p1 - p0, p2 - p0);
    const float nl = glm::length(nrm);
    const glm::vec3 a = p0 * w.x + p1 * w.y + p2 * w.z + (nl > 1e-20f ? nrm * (kAnchorLiftM / nl) : glm::vec3(0.0f));
    if (passes(body_positions_m, a, garment_positions_m[g], m_options.tunnel_min_thickness_m) > 0) {
      ++fc.tunnelled;
      fc.tunnelled_vertices.push_back(static_cast<std::uint32_t>(g));
    }
  }
  fc.buried_triangles = m_buried_count;
  anchor(body_positions_m, garment_positions_m);
  return fc;
}

}  // namespace figurine::garment
