#include "cloth/solver.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/ext/vector_int3.hpp>

#include "cloth/constraints.hpp"
#include "scratch.hpp"

namespace figurine::cloth {

using core::Result;
using core::Status;

// ---------------------------------------------------------------------------------------------
// Worker pool: the calling thread plus threads−1 workers run one range split per dispatch.
// Dispatches are short (one colour of constraints) and many, so waiting threads spin briefly and
// then block on the atomic (futex) — spinning alone is ruinous when the machine is oversubscribed.
struct Solver::Pool {
  static constexpr int kSpins = 4000;
  int threads = 1;
  bool reuse_body_candidates = true;  // SolverOptions::reuse_body_candidates
  std::vector<std::thread> workers;
  std::atomic<std::uint64_t> generation{0};
  std::atomic<int> pending{0};
  std::atomic<bool> quit{false};
  const std::function<void(int, std::size_t, std::size_t)>* job = nullptr;
  std::size_t job_count = 0;

  explicit Pool(int n) : threads(n) {
    for (int t = 1; t < n; ++t) workers.emplace_back([this, t] { workerLoop(t); });
  }
  ~Pool() {
    quit.store(true, std::memory_order_release);
    generation.fetch_add(1, std::memory_order_acq_rel);
    generation.notify_all();
    for (auto& w : workers) w.join();
  }

  std::pair<std::size_t, std::size_t> split(int t, std::size_t count) const {
    const std::size_t per = (count + threads - 1) / threads;
    const std::size_t b = std::min(count, per * t), e = std::min(count, b + per);
    return {b, e};
  }

  void workerLoop(int t) {
    std::uint64_t seen = 0;
    for (;;) {
      std::uint64_t g = generation.load(std::memory_order_acquire);
      for (int spins = 0; g == seen && spins < kSpins; ++spins)
        g = generation.load(std::memory_order_acquire);
      while (g == seen) {
        generation.wait(seen, std::memory_order_acquire);
        g = generation.load(std::memory_order_acquire);
      }
      seen = g;
      if (quit.load(std::memory_order_acquire)) return;
      const auto [b, e] = split(t, job_count);
      if (b < e) (*job)(t, b, e);
      if (pending.fetch_sub(1, std::memory_order_acq_rel) == 1) pending.notify_one();
    }
  }

  // Runs fn(thread, begin, end) over [0, count) on all threads and waits for them.
  template <class Fn>
  void run(std::size_t count, const Fn& fn) {
    if (threads == 1 || count < 64) {
      fn(0, std::size_t{0}, count);
      return;
    }
    const std::function<void(int, std::size_t, std::size_t)> f = fn;
    job = &f;
    job_count = count;
    pending.store(threads - 1, std::memory_order_release);
    generation.fetch_add(1, std::memory_order_acq_rel);
    generation.notify_all();
    const auto [b, e] = split(0, count);
    if (b < e) fn(0, b, e);
    int p = pending.load(std::memory_order_acquire);
    for (int spins = 0; p != 0 && spins < kSpins; ++spins) p = pending.load(std::memory_order_acquire);
    while (p != 0) {
      pending.wait(p, std::memory_order_acquire);
      p = pending.load(std::memory_order_acquire);
    }
  }
};

Status SolverOptions::validate() const {
  if (threads < 1 || threads > 16)
    return Status::invalidArgument("threads = " + std::to_string(threads) +
                                   ": must be within [1, 16]");
  return Status::ok();
}

Result<Solver> Solver::create(const SolverOptions& options) {
  FIG_RETURN_IF_ERROR(options.validate());
  Solver s;
  s.m_pool = std::make_unique<Pool>(options.threads);
  s.m_pool->reuse_body_candidates = options.reuse_body_candidates;
  return s;
}

Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;
Solver::~Solver() = default;
int Solver::threads() const { return m_pool ? m_pool->threads : 1; }

// ---------------------------------------------------------------------------------------------
namespace {

constexpr float kAirDensity_kg_m3 = 1.2f;
constexpr bool kVectorVelocityPass = true;

inline std::uint32_t hashCell(int x, int y, int z, std::uint32_t table) {
  // Teschner et al. 2003, "Optimized Spatial Hashing for Collision Detection of Deformable
  // Objects", §4.1: XOR of coordinates times large primes.
  const std::uint32_t h = (static_cast<std::uint32_t>(x) * 73856093u) ^
                          (static_cast<std::uint32_t>(y) * 19349663u) ^
                          (static_cast<std::uint32_t>(z) * 83492791u);
  return h % table;
}

inline int cellOf(float v, float inv_cell) { return static_cast<int>(std::floor(v * inv_cell)); }

struct Box {
  glm::vec3 lo{std::numeric_limits<float>::max()};
  glm::vec3 hi{-std::numeric_limits<float>::max()};
  void add(const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(float r) {
    lo -= glm::vec3(r);
    hi += glm::vec3(r);
  }
  bool overlaps(const Box& o) const {
    return lo.x <= o.hi.x && o.lo.x <= hi.x && lo.y <= o.hi.y && o.lo.y <= hi.y &&
           lo.z <= o.hi.z && o.lo.z <= hi.z;
  }
};

void vertexNormals(std::span<const glm::vec3> x, std::span<const std::uint32_t> tris,
                   std::vector<glm::vec3>& n) {
  std::fill(n.begin(), n.end(), glm::vec3(0.0f));
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    const glm::vec3 fn = glm::cross(x[tris[t + 1]] - x[tris[t]], x[tris[t + 2]] - x[tris[t]]);
    n[tris[t]] += fn;
    n[tris[t + 1]] += fn;
    n[tris[t + 2]] += fn;
  }
  for (auto& v : n) {
    const float l = glm::length(v);
    v = l > 0.0f ? v / l : glm::vec3(0.0f);
  }
}

void buildClusters(const Fabric& fabric, Instance::Scratch& s) {
  const auto rest = fabric.restPositions();
  const float inv_cell = 1.0f / (3.0f * fabric.meanStretchLength_m());
  std::unordered_map<std::uint64_t, std::uint32_t> ids;
  std::vector<std::uint32_t> of(rest.size());
  s.cluster_cell.clear();
  for (std::size_t k = 0; k < rest.size(); ++k) {
    const glm::ivec3 c(cellOf(rest[k].x, inv_cell), cellOf(rest[k].y, inv_cell),
                       cellOf(rest[k].z, inv_cell));
    const std::uint64_t key = (static_cast<std::uint64_t>(c.x & 0x1fffff) << 42) |
                              (static_cast<std::uint64_t>(c.y & 0x1fffff) << 21) |
                              static_cast<std::uint64_t>(c.z & 0x1fffff);
    auto [it, inserted] = ids.emplace(key, static_cast<std::uint32_t>(s.cluster_cell.size()));
    if (inserted) s.cluster_cell.push_back(c);
    of[k] = it->second;
  }
  const std::size_t nc = s.cluster_cell.size();
  s.cluster_first.assign(nc + 1, 0);
  for (std::uint32_t c : of) ++s.cluster_first[c + 1];
  for (std::size_t c = 0; c < nc; ++c) s.cluster_first[c + 1] += s.cluster_first[c];
  s.cluster_members.resize(rest.size());
  std::vector<std::uint32_t> cursor(s.cluster_first.begin(), s.cluster_first.end() - 1);
  for (std::uint32_t k = 0; k < rest.size(); ++k) s.cluster_members[cursor[of[k]]++] = k;
  // Each triangle belongs to the cluster of its first vertex.
  const auto tris = fabric.triangles();
  const std::size_t nt = tris.size() / 3;
  s.cluster_tri_first.assign(nc + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) ++s.cluster_tri_first[of[tris[3 * t]] + 1];
  for (std::size_t c = 0; c < nc; ++c) s.cluster_tri_first[c + 1] += s.cluster_tri_first[c];
  s.cluster_tris.resize(nt);
  std::vector<std::uint32_t> tcur(s.cluster_tri_first.begin(), s.cluster_tri_first.end() - 1);
  for (std::uint32_t t = 0; t < nt; ++t) s.cluster_tris[tcur[of[tris[3 * t]]]++] = t;
}

inline bool boxesOverlap(const glm::vec3& alo, const glm::vec3& ahi, const glm::vec3& blo,
                         const glm::vec3& bhi) {
  return alo.x <= bhi.x && blo.x <= ahi.x && alo.y <= bhi.y && blo.y <= ahi.y && alo.z <= bhi.z &&
         blo.z <= ahi.z;
}

// How far the foot of p lies outside triangle f: the largest distance of p behind one of its
// inward edge planes (the edge-plane form of the barycentric test, Ericson 2005, "Real-Time
// Collision Detection" §5.1.5 / §3.4, as footInsideTriangle); ≤ 0 where the foot is inside. The
// edge normals are unit, so the value changes by at most |Δp| when p moves.
inline float footOutside(const TriangleFrame& f, const glm::vec3& p) {
  return -std::min({glm::dot(p - f.a, f.e_ab), glm::dot(p - f.b, f.e_bc), glm::dot(p - f.c, f.e_ca)});
}

// The static narrow phase's rounding margin for a particle at x_step: 10 µm, scaled with the
// coordinates' magnitude.
inline float narrowEps(const glm::vec3& xs) {
  return 1e-5f * (1.0f + std::max({std::abs(xs.x), std::abs(xs.y), std::abs(xs.z)}));
}

// The static narrow phase's three skip radii for one candidate (see the collider pass): the
// particle may move this far from x_step with the candidate's test still certain to change
// nothing, in front of the offset (above), beyond the push-out depth behind the plane (below),
// with its foot outside the triangle (outside); ≤ 0: that skip does not apply.
struct SkipRadii {
  float above, below, outside;
};
inline SkipRadii skipRadii(const Instance::Scratch::CandBound& cb, float offset, float depth,
                           float peps) {
  return {cb.plane - offset - peps, -cb.plane - peps - depth,
          cb.outside - (std::max(1e-6f, offset) + peps)};
}

// The velocity pass of one substep with the next substep's prediction, over particles [b, e)
// ([Small] Alg. 1 lines 10 and 4-6): v = (x − x_prev)/h·damp, rest damping below the rest speed,
// then x_prev = x and, for a free particle, v += g·h, implicit normal drag, x += v·h; a pinned one
// follows its moving pin. Written without branches (each choice a select of values computed the
// same way as the branchy form), so that it vectorises; the same bits as
// Solver::step's per-particle form (tested through the bit-identity tests of the solver).
struct VelocityPass {
  float* x;
  float* v;
  float* x_prev;
  const float* w;
  const float* normal;
  const float* pin_start;
  const float* pin_target;
  const std::uint8_t* pin_moving;
  float v_scale, rest_damp_h, rest_v2, inv_rest_v;
  float gh[3];  // g·h
  float h, drag_per_mass, t1_next;
  bool predict;
};

template <bool kRest, bool kDrag, bool kPredict>
inline __attribute__((always_inline)) void velocityLoop(const VelocityPass& p, std::size_t b,
                                                        std::size_t e) {
  float* __restrict x = p.x;
  float* __restrict v = p.v;
  float* __restrict xp = p.x_prev;
  const float* __restrict w = p.w;
  const float* __restrict nrm = p.normal;
  const float* __restrict ps = p.pin_start;
  const float* __restrict pt = p.pin_target;
  const std::uint8_t* __restrict pm = p.pin_moving;
  const float v_scale = p.v_scale, rest_damp_h = p.rest_damp_h, rest_v2 = p.rest_v2;
  const float inv_rest_v = p.inv_rest_v, h = p.h, dpm = p.drag_per_mass, t1 = p.t1_next;
  const float ghx = p.gh[0], ghy = p.gh[1], ghz = p.gh[2];
  for (std::size_t k = b; k < e; ++k) {
    const float x0 = x[3 * k], x1 = x[3 * k + 1], x2 = x[3 * k + 2];
    float v0 = (x0 - xp[3 * k]) * v_scale;
    float v1 = (x1 - xp[3 * k + 1]) * v_scale;
    float v2 = (x2 - xp[3 * k + 2]) * v_scale;
    if constexpr (kRest) {
      const float s2 = v0 * v0 + v1 * v1 + v2 * v2;
      const float f = std::max(0.0f, 1.0f - rest_damp_h * (1.0f - std::sqrt(s2) * inv_rest_v));
      const bool slow = s2 < rest_v2;
      v0 = slow ? v0 * f : v0;
      v1 = slow ? v1 * f : v1;
      v2 = slow ? v2 * f : v2;
    }
    if constexpr (!kPredict) {
      v[3 * k] = v0;
      v[3 * k + 1] = v1;
      v[3 * k + 2] = v2;
    } else {
      xp[3 * k] = x0;
      xp[3 * k + 1] = x1;
      xp[3 * k + 2] = x2;
      // Free particle: gravity, drag, position.
      float u0 = v0 + ghx, u1 = v1 + ghy, u2 = v2 + ghz;
      if constexpr (kDrag) {
        const float n0 = nrm[3 * k], n1 = nrm[3 * k + 1], n2 = nrm[3 * k + 2];
        const float vn = u0 * n0 + u1 * n1 + u2 * n2;
        // Implicit in the normal speed so the drag can never reverse it: vn' = vn/(1+k|vn|h).
        const float vn_new = vn / (1.0f + dpm * std::abs(vn) * h);
        const float dv = vn_new - vn;
        u0 = u0 + n0 * dv;
        u1 = u1 + n1 * dv;
        u2 = u2 + n2 * dv;
      }
      const bool pinned = w[k] == 0.0f;
      const bool moving = pm[k] != 0;
      // Pinned: velocity as measured, position on its pin's path (or where it is).
      const float q0 = moving ? ps[3 * k] + (pt[3 * k] - ps[3 * k]) * t1 : x0;
      const float q1 = moving ? ps[3 * k + 1] + (pt[3 * k + 1] - ps[3 * k + 1]) * t1 : x1;
      const float q2 = moving ? ps[3 * k + 2] + (pt[3 * k + 2] - ps[3 * k + 2]) * t1 : x2;
      v[3 * k] = pinned ? v0 : u0;
      v[3 * k + 1] = pinned ? v1 : u1;
      v[3 * k + 2] = pinned ? v2 : u2;
      x[3 * k] = pinned ? q0 : x0 + u0 * h;
      x[3 * k + 1] = pinned ? q1 : x1 + u1 * h;
      x[3 * k + 2] = pinned ? q2 : x2 + u2 * h;
    }
  }
}

__attribute__((target_clones("avx2", "default")))
void velocityPass(const VelocityPass& p, std::size_t b, std::size_t e) {
  const bool rest = p.rest_damp_h > 0.0f, drag = p.drag_per_mass > 0.0f;
  if (!p.predict) {
    if (rest) velocityLoop<true, false, false>(p, b, e);
    else velocityLoop<false, false, false>(p, b, e);
  } else if (rest) {
    if (drag) velocityLoop<true, true, true>(p, b, e);
    else velocityLoop<true, false, true>(p, b, e);
  } else {
    if (drag) velocityLoop<false, true, true>(p, b, e);
    else velocityLoop<false, false, true>(p, b, e);
  }
}

bool isSeam(const Instance::Scratch& s, std::uint32_t a, std::uint32_t b) {
  const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  return std::binary_search(s.seam_keys.begin(), s.seam_keys.end(), key);
}

// Per-substep strain limit (SimParams::max_stretch): strain limiting after Provot 1995 ("Deformation
// Constraints in a Mass-Spring Model to Describe Rigid Cloth Behavior", §5: an edge longer than
// (1 + τ_c)·rest is shortened to that length), ordered and weighted as shock propagation
// (Guendelman, Bridson & Fedkiw 2003, "Nonconvex Rigid Bodies with Stacking", §7: the supporting
// body is treated as immovable while the one it supports is projected, processed from the support
// outwards). Here the support of a hanging cloth is upwards: for an edge (i, j) above the limit
// the higher particle along −g (a pinned one always) stays and the lower one moves by the whole
// excess along the edge, x_low ← x_low + (len − L)·(x_high − x_low)/len, and the edges are taken
// from a max-heap on the height of their higher end, an edge re-entering the heap when a move
// pushes it over the limit; so one pass straightens a whole chain top-down, where a Gauss-Seidel
// sweep in colour order moves a correction one or two edges. Only edges above the limit are
// touched (the XPBD stretch phase before it does the physics; this removes its residual, which
// grows with the chain length at a fixed iteration count). Without gravity both ends move by
// their inverse masses. Serial, in a fixed order: the same for any thread count.
void limitStretch(Instance::Scratch& s, std::vector<glm::vec3>& x, const std::vector<float>& w,
                  const glm::vec3& gravity, float limit_ratio) {
  const auto& soa = s.phase[static_cast<int>(Phase::kStretch)];
  const std::size_t ne = soa.i.size();
  const float g_len = glm::length(gravity);
  const glm::vec3 up = g_len > 0.0f ? -gravity / g_len : glm::vec3(0.0f);
  auto height = [&](std::uint32_t k) {
    return w[k] == 0.0f ? std::numeric_limits<float>::max() : glm::dot(x[k], up);
  };
  auto over = [&](std::uint32_t e) {
    const glm::vec3 d = x[soa.j[e]] - x[soa.i[e]];
    const float lim = limit_ratio * soa.rest[e];
    return glm::dot(d, d) > lim * lim;
  };
  auto less = [](const Instance::Scratch::LimitItem& a, const Instance::Scratch::LimitItem& b) {
    return a.height < b.height || (a.height == b.height && a.edge > b.edge);
  };
  auto& heap = s.limit_heap;
  heap.clear();
  for (std::uint32_t e = 0; e < ne; ++e)
    if (over(e)) heap.push_back({std::max(height(soa.i[e]), height(soa.j[e])), e});
  if (heap.empty()) return;
  std::make_heap(heap.begin(), heap.end(), less);
  // Bounded work: where the limit cannot be met (pins farther apart than the limit allows, a
  // level chain pulled at both ends), the excess would be handed back and forth.
  std::size_t budget = std::min(4 * ne, 2 * heap.size() + 64);
  while (!heap.empty() && budget > 0) {
    --budget;
    std::pop_heap(heap.begin(), heap.end(), less);
    const std::uint32_t e = heap.back().edge;
    heap.pop_back();
    const std::uint32_t i = soa.i[e], j = soa.j[e];
    const glm::vec3 d = x[j] - x[i];
    const float len2 = glm::dot(d, d);
    const float lim = limit_ratio * soa.rest[e];
    if (!(len2 > lim * lim) || (w[i] == 0.0f && w[j] == 0.0f)) continue;
    const float len = std::sqrt(len2);
    const glm::vec3 corr = d * ((len - lim) / len);  // the whole excess, from i towards j
    // Shares of the excess: by inverse mass for a level edge, all of it to the lower end for an
    // edge steeper than 30° (elevation e = min(1, 2 |Δh| / len)), blended in between; a pinned
    // end never moves.
    const bool i_high = height(i) >= height(j);
    const std::uint32_t hi_k = i_high ? i : j, lo_k = i_high ? j : i;  // higher / lower end
    const float dh = std::abs(glm::dot(d, up));
    const float elev = std::min(1.0f, 2.0f * dh / len);
    const float mass_share = w[lo_k] / (w[lo_k] + w[hi_k]);
    const float lo_share = w[lo_k] == 0.0f ? 0.0f : mass_share + elev * (1.0f - mass_share);
    const float share_i = i_high ? 1.0f - lo_share : lo_share;
    std::uint32_t moved[2];
    int nm = 0;
    if (share_i > 0.0f) {
      x[i] += corr * share_i;
      moved[nm++] = i;
    }
    if (share_i < 1.0f) {
      x[j] -= corr * (1.0f - share_i);
      moved[nm++] = j;
    }
    for (int m = 0; m < nm; ++m) {
      const std::uint32_t k = moved[m];
      for (std::uint32_t a = s.stretch_adj_first[k]; a < s.stretch_adj_first[k + 1]; ++a) {
        const std::uint32_t e2 = s.stretch_adj[a];
        // Downwards only: the edges that k now hangs below it (without gravity, none).
        const std::uint32_t other = soa.i[e2] == k ? soa.j[e2] : soa.i[e2];
        if (e2 == e || !(height(k) > height(other)) || !over(e2)) continue;
        heap.push_back({std::max(height(soa.i[e2]), height(soa.j[e2])), e2});
        std::push_heap(heap.begin(), heap.end(), less);
      }
    }
  }
}

}  // namespace

// The step, as in [Small] Algorithm 1 with collision detection hoisted out of the substep loop
// (candidates are gathered once per step from swept bounds, then tested exactly every substep).
Status Solver::step(Instance& inst, float dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0f || dt_s > 0.1f)
    return Status::invalidArgument("dt_s = " + std::to_string(dt_s) + ": must be within (0, 0.1]");
  if (inst.m_asleep) {
    // Asleep: nothing that could move the cloth has changed since it came to rest.
    inst.m_stats.max_speed_m_s = 0.0f;
    inst.m_stats.max_step_speed_m_s = 0.0f;
    inst.m_stats.self_pairs = 0;
    inst.m_stats.asleep = true;
    return Status::ok();
  }
  Pool& pool = *m_pool;
  const Fabric& fabric = *inst.m_fabric;
  const SimParams& prm = inst.m_params;
  Instance::Scratch& s = *inst.m_scratch;
  const std::size_t n = inst.m_x.size();
  std::vector<glm::vec3>& x = inst.m_x;
  std::vector<glm::vec3>& v = inst.m_v;
  const std::vector<float>& w = inst.m_w;

  s.x_prev.resize(n);
  if (s.prestab_shift.size() != n) {
    s.prestab_shift.assign(n, glm::vec3(0.0f));
    s.prestab_flag.assign(n, 0);
    s.prestab_touched.clear();
  }
  s.normals.resize(n);
  s.contact.resize(n, 0);
  s.x_frame = x;
  s.v_frame = v;
  s.pin_start = x;

  const int substeps = prm.substeps;
  const float h = dt_s / static_cast<float>(substeps);
  const float inv_h = 1.0f / h;
  const float inv_h2 = inv_h * inv_h;
  const float offset = prm.skin_offset_m;
  const float self_h = prm.self_thickness_m > 0.0f ? prm.self_thickness_m
                                                   : 0.5f * fabric.meanStretchLength_m();

  // Normals for air drag, once per step.
  const bool drag = prm.drag_coefficient > 0.0f;
  if (drag) vertexNormals(x, fabric.triangles(), s.normals);

  const float g_len = glm::length(prm.gravity_m_s2);

  // --- Self-collision candidate pairs ------------------------------------------------------
  // Particles are grouped into clusters by their rest position (cells of 3 mean edge lengths).
  // Each step, the clusters' bounds swept over the step are pruned by sweep and prune; only
  // clusters that are not neighbours in the rest shape are searched pair by pair. Neighbours in
  // the rest shape are kept apart by the fabric's own stretch/shear/bend constraints (a fold
  // tighter than ~3 edges is what the bend constraints prevent), so in-layer pairs, the bulk of
  // all near pairs, are never enumerated.
  s.self_pairs.clear();
  if (prm.self_collision) {
    if (s.cluster_first.empty()) buildClusters(fabric, s);
    const std::size_t nc = s.cluster_first.size() - 1;
    // Per-step bounds, computed once and shared by all cluster pairs: each particle's swept box
    // (where it may go this step, grown by the contact reach) and each triangle's box at the
    // start of the step with its mean velocity.
    const auto tris = fabric.triangles();
    const std::size_t nt = tris.size() / 3;
    const float grow_p = 0.75f * self_h;
    s.particle_lo.resize(n);
    s.particle_hi.resize(n);
    s.particle_reach.resize(n);  // |v|·Δt, read by every cluster pair the particle is in
    // (These per-particle, per-triangle and per-cluster bounds are independent of each other:
    // split over the threads.)
    pool.run(n, [&](int, std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        s.particle_reach[k] = glm::length(v[k]) * dt_s;
        const glm::vec3 xe = x[k] + v[k] * dt_s + prm.gravity_m_s2 * (dt_s * dt_s);
        s.particle_lo[k] = glm::min(x[k], xe) - glm::vec3(grow_p);
        s.particle_hi[k] = glm::max(x[k], xe) + glm::vec3(grow_p);
      }
    });
    s.tri_lo.resize(nt);
    s.tri_hi.resize(nt);
    s.tri_v.resize(nt);
    s.tri_glo.resize(nt);
    s.tri_ghi.resize(nt);
    // The grown boxes bound every pair's reach below: |v_i − v_t| ≤ |v_i| + |v_t|, so a particle
    // outside (grown box ± |v_i|·Δt) is outside the pair's box too; 10 µm covers rounding.
    constexpr float kRoundingSlack_m = 1e-5f;
    pool.run(nt, [&](int, std::size_t tb, std::size_t te) {
      for (std::size_t t = tb; t < te; ++t) {
        const glm::vec3 &a = x[tris[3 * t]], &b = x[tris[3 * t + 1]], &c = x[tris[3 * t + 2]];
        s.tri_lo[t] = glm::min(a, glm::min(b, c));
        s.tri_hi[t] = glm::max(a, glm::max(b, c));
        s.tri_v[t] = (v[tris[3 * t]] + v[tris[3 * t + 1]] + v[tris[3 * t + 2]]) * (1.0f / 3.0f);
        const float grow = 1.5f * self_h + glm::length(s.tri_v[t]) * dt_s + kRoundingSlack_m;
        s.tri_glo[t] = s.tri_lo[t] - glm::vec3(grow);
        s.tri_ghi[t] = s.tri_hi[t] + glm::vec3(grow);
      }
    });
    // Two boxes per cluster: its particles' swept boxes, and its triangles swept over the step
    // (a triangle belongs to the cluster of its first corner but reaches into the neighbouring
    // ones). A pair of clusters is searched one way when the particle box of one meets the
    // triangle box of the other; `cluster_lo/hi` is the union of both, for the sweep.
    s.cluster_lo.resize(nc);
    s.cluster_hi.resize(nc);
    s.cluster_plo.resize(nc);
    s.cluster_phi.resize(nc);
    s.cluster_tlo.resize(nc);
    s.cluster_thi.resize(nc);
    pool.run(nc, [&](int, std::size_t cb, std::size_t ce) {
      for (std::size_t c = cb; c < ce; ++c) {
        Box bp, bt;
        for (std::uint32_t q = s.cluster_first[c]; q < s.cluster_first[c + 1]; ++q) {
          const std::uint32_t k = s.cluster_members[q];
          bp.lo = glm::min(bp.lo, s.particle_lo[k]);
          bp.hi = glm::max(bp.hi, s.particle_hi[k]);
        }
        for (std::uint32_t q = s.cluster_tri_first[c]; q < s.cluster_tri_first[c + 1]; ++q)
          for (int e = 0; e < 3; ++e) {
            const std::uint32_t k = tris[3 * s.cluster_tris[q] + e];
            bt.lo = glm::min(bt.lo, s.particle_lo[k]);
            bt.hi = glm::max(bt.hi, s.particle_hi[k]);
          }
        s.cluster_plo[c] = bp.lo;
        s.cluster_phi[c] = bp.hi;
        s.cluster_tlo[c] = bt.lo;
        s.cluster_thi[c] = bt.hi;
        s.cluster_lo[c] = glm::min(bp.lo, bt.lo);
        s.cluster_hi[c] = glm::max(bp.hi, bt.hi);
      }
    });
    // Sweep along the axis where the cluster centres spread most (a cloth hanging in the YZ
    // plane would make an x sweep quadratic).
    glm::vec3 mean(0.0f), sq(0.0f);
    for (std::size_t c = 0; c < nc; ++c) {
      const glm::vec3 m = 0.5f * (s.cluster_lo[c] + s.cluster_hi[c]);
      mean += m;
      sq += m * m;
    }
    mean /= static_cast<float>(nc);
    const glm::vec3 var = sq / static_cast<float>(nc) - mean * mean;
    const int ax = var.x >= var.y && var.x >= var.z ? 0 : (var.y >= var.z ? 1 : 2);
    s.cluster_order.resize(nc);
    for (std::uint32_t c = 0; c < nc; ++c) s.cluster_order[c] = c;
    std::sort(s.cluster_order.begin(), s.cluster_order.end(), [&](std::uint32_t l, std::uint32_t r) {
      return s.cluster_lo[l][ax] < s.cluster_lo[r][ax];
    });
    // The boxes in sweep order, contiguous, so that the sweep below streams through memory.
    s.sweep_lo.resize(nc);
    s.sweep_hi.resize(nc);
    for (std::size_t o = 0; o < nc; ++o) {
      s.sweep_lo[o] = s.cluster_lo[s.cluster_order[o]];
      s.sweep_hi[o] = s.cluster_hi[s.cluster_order[o]];
    }
    const auto rest = fabric.restPositions();
    const bool seams = !s.seam_keys.empty();
    const float self_h2 = self_h * self_h;
    // Split over the threads by ranges of the sweep order; the per-thread lists are joined in
    // thread order, which is the serial order (results do not depend on the thread count).
    s.self_pairs_t.resize(static_cast<std::size_t>(pool.threads));
    for (auto& part : s.self_pairs_t) part.clear();
    pool.run(nc, [&](int th, std::size_t oa_begin, std::size_t oa_end) {
      auto& out = s.self_pairs_t[static_cast<std::size_t>(th)];
      for (std::size_t oa = oa_begin; oa < oa_end; ++oa) {
        const std::uint32_t ca = s.cluster_order[oa];
        const glm::vec3 alo = s.sweep_lo[oa], ahi = s.sweep_hi[oa];
        const float a_end = ahi[ax];
        for (std::size_t ob = oa + 1; ob < nc; ++ob) {
          const glm::vec3& blo = s.sweep_lo[ob];
          if (blo[ax] > a_end) break;
          const glm::vec3& bhi = s.sweep_hi[ob];
          if (blo.y > ahi.y || alo.y > bhi.y || blo.z > ahi.z || alo.z > bhi.z) continue;
          const std::uint32_t cb = s.cluster_order[ob];
          const glm::ivec3 dc = s.cluster_cell[ca] - s.cluster_cell[cb];
          if (std::abs(dc.x) <= 1 && std::abs(dc.y) <= 1 && std::abs(dc.z) <= 1) continue;
          // Particles of one cluster against the triangles of the other, both ways.
          for (int dir = 0; dir < 2; ++dir) {
            const std::uint32_t cp = dir == 0 ? ca : cb, ctri = dir == 0 ? cb : ca;
            const glm::vec3& clo = s.cluster_tlo[ctri];
            const glm::vec3& chi = s.cluster_thi[ctri];
            if (!boxesOverlap(s.cluster_plo[cp], s.cluster_phi[cp], clo, chi)) continue;
            for (std::uint32_t qa = s.cluster_first[cp]; qa < s.cluster_first[cp + 1]; ++qa) {
              const std::uint32_t i = s.cluster_members[qa];
              // The particle's swept bounds against the other cluster's triangles.
              if (!boxesOverlap(s.particle_lo[i], s.particle_hi[i], clo, chi)) continue;
              // Only the nearest triangle of the other cluster: neighbouring triangles of a curved
              // layer would otherwise disagree about which side the particle is on.
              const glm::vec3 xi = x[i];
              const float reach_i = s.particle_reach[i];
              const glm::vec3 plo = xi - glm::vec3(reach_i), phi = xi + glm::vec3(reach_i);
              float best = std::numeric_limits<float>::max();
              Instance::Scratch::SelfPair pick{0, 0, 0.0f};
              for (std::uint32_t qt = s.cluster_tri_first[ctri]; qt < s.cluster_tri_first[ctri + 1];
                   ++qt) {
                const std::uint32_t t = s.cluster_tris[qt];
                // Conservative rejection first (no square root), then the exact pair bound.
                if (!boxesOverlap(plo, phi, s.tri_glo[t], s.tri_ghi[t])) continue;
                // Pair-local bound on the approach within the step: relative motion + thickness;
                // cheap rejection by the triangle's bounding box first.
                const float reach = 1.5f * self_h + glm::length(v[i] - s.tri_v[t]) * dt_s;
                const glm::vec3 lo = s.tri_lo[t] - glm::vec3(reach);
                const glm::vec3 hi = s.tri_hi[t] + glm::vec3(reach);
                if (xi.x < lo.x || xi.y < lo.y || xi.z < lo.z || xi.x > hi.x || xi.y > hi.y ||
                    xi.z > hi.z)
                  continue;
                const std::uint32_t ia = tris[3 * t], ib = tris[3 * t + 1], ic = tris[3 * t + 2];
                if (i == ia || i == ib || i == ic) continue;
                if (w[i] == 0.0f && w[ia] == 0.0f && w[ib] == 0.0f && w[ic] == 0.0f) continue;
                const glm::vec3 q = closestPointOnTriangle(xi, x[ia], x[ib], x[ic]);
                const float dq2 = glm::dot(xi - q, xi - q);
                if (dq2 > reach * reach || dq2 >= best) continue;
                // Pairs close at rest are not collisions (they are neighbours by construction).
                const glm::vec3 qr = closestPointOnTriangle(rest[i], rest[ia], rest[ib], rest[ic]);
                if (glm::dot(rest[i] - qr, rest[i] - qr) < self_h2) continue;
                if (seams && (isSeam(s, i, ia) || isSeam(s, i, ib) || isSeam(s, i, ic))) continue;
                // The side at the start of the step; too close to the plane to tell, the layers
                // already touch there and the pair is left out.
                const glm::vec3 nrm = glm::normalize(glm::cross(x[ib] - x[ia], x[ic] - x[ia]));
                const float sd = glm::dot(xi - x[ia], nrm);
                if (!(std::abs(sd) > 0.1f * self_h)) continue;
                best = dq2;
                pick = {i, t, sd > 0.0f ? 1.0f : -1.0f};
              }
              if (pick.side != 0.0f) out.push_back(pick);
            }
          }
        }
      }
    });
    for (const auto& part : s.self_pairs_t)
      s.self_pairs.insert(s.self_pairs.end(), part.begin(), part.end());
  }

  // --- Body triangle candidates per particle (triangle hash grid over the swept body) --------
  // Broad phase once per step, narrow phase every substep on the candidates only. Each particle's
  // query box is its explicit motion over the step grown by a local margin (the skin offset, a
  // quarter of the self-collision thickness and half the travel of the fastest particle among its
  // stretch neighbours, for what the constraints add). Only triangles whose swept box meets the
  // cloth's swept box are hashed (a garment covers part of a body), and the box candidates are
  // pruned by their exact distance at the start of the step against how far particle and
  // triangle can approach during it. The search is split over the threads by particle ranges,
  // each thread's output joined in thread order (the serial order).
  //
  // A static body (the drape's rest-pose body) keeps, per particle, a cached candidate list from
  // a search around the position x0 it was made at, over a larger radius R than the particle
  // needs; while the particle's whole query stays within R of x0 the cached list is a superset
  // of what a fresh search would find (triangle inequality, see below) and is only filtered, so a
  // resting cloth does no grid walk and almost no closest-point computation. The result is the
  // fresh search's candidate set, in triangle order (tested bit-identical with the cache off).
  const auto& tri = inst.m_body_indices;
  const std::size_t n_tris = tri.size() / 3;
  const bool body = n_tris > 0;
  s.cand_first.assign(n + 1, 0);
  s.cand_tris.clear();
  s.used_tris.clear();
  bool body_static = true;
  int cache_reused = 0;
  if (body) {
    const auto& bp = inst.m_body_prev;
    const auto& bn = inst.m_body_now;
    const glm::vec3 g_step = prm.gravity_m_s2 * (dt_s * dt_s);
    // Local travel: the fastest of each particle and its stretch neighbours.
    s.local_speed.resize(n);
    for (std::size_t k = 0; k < n; ++k) s.local_speed[k] = glm::length(v[k]);
    s.local_reach.assign(s.local_speed.begin(), s.local_speed.end());
    for (const auto& c : fabric.constraints(Phase::kStretch)) {
      s.local_reach[c.i] = std::max(s.local_reach[c.i], s.local_speed[c.j]);
      s.local_reach[c.j] = std::max(s.local_reach[c.j], s.local_speed[c.i]);
    }
    s.query_lo.resize(n);
    s.query_hi.resize(n);
    Box cloth_box;
    double margin_sum = 0.0;
    std::size_t free_count = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (w[k] == 0.0f) continue;
      const float margin =
          offset + 0.25f * self_h + 0.5f * (s.local_reach[k] * dt_s + g_len * dt_s * dt_s);
      s.local_reach[k] = margin;  // from here on: the particle's query margin
      const glm::vec3 xe = x[k] + v[k] * dt_s + g_step;
      s.query_lo[k] = glm::min(x[k], xe) - glm::vec3(margin);
      s.query_hi[k] = glm::max(x[k], xe) + glm::vec3(margin);
      cloth_box.lo = glm::min(cloth_box.lo, s.query_lo[k]);
      cloth_box.hi = glm::max(cloth_box.hi, s.query_hi[k]);
      margin_sum += margin;
      ++free_count;
    }
    // The body's triangle hash. A static body (no new positions since the hash was built) keeps
    // its hash from step to step, built once over all its triangles; a moving one is hashed anew
    // each step, only the triangles whose swept box meets the cloth's.
    const bool body_moving = !std::equal(bp.begin(), bp.end(), bn.begin());
    body_static = !body_moving;
    const bool reuse = !body_moving && s.grid_static && s.grid_version == inst.m_body_version &&
                       s.grid_tri_count == n_tris;
    // Cells per axis beyond which a triangle is filed in the "oversized" list instead (every
    // query visits that list), and cells per query beyond which a query scans all triangles.
    constexpr int kMaxCellsPerAxis = 16;
    constexpr std::size_t kMaxQueryCells = 4096;
    auto cellRange = [&](const glm::vec3& blo, const glm::vec3& bhi, int lo[3], int hi[3]) {
      bool clamped = false;
      for (int ax = 0; ax < 3; ++ax) {
        lo[ax] = cellOf(blo[ax], s.grid_inv_cell);
        hi[ax] = cellOf(bhi[ax], s.grid_inv_cell);
        if (hi[ax] > lo[ax] + kMaxCellsPerAxis) {
          hi[ax] = lo[ax] + kMaxCellsPerAxis;
          clamped = true;
        }
      }
      return clamped;
    };
    if (!reuse && free_count > 0) {
      // Triangles (near the cloth, if the body moves) with their swept boxes grown by the skin
      // offset, and the farthest any of their corners moves over the step.
      s.body_tris.clear();
      s.body_lo.clear();
      s.body_hi.clear();
      s.body_motion.clear();
      double ext = 0.0;
      for (std::size_t t = 0; t < n_tris; ++t) {
        Box b;
        float motion2 = 0.0f;
        for (int k = 0; k < 3; ++k) {
          const glm::vec3& p0 = bp[tri[3 * t + k]];
          const glm::vec3& p1 = bn[tri[3 * t + k]];
          b.add(p0);
          b.add(p1);
          motion2 = std::max(motion2, glm::dot(p1 - p0, p1 - p0));
        }
        b.grow(offset);
        if (body_moving && !b.overlaps(cloth_box)) continue;
        s.body_tris.push_back(static_cast<std::uint32_t>(t));
        s.body_lo.push_back(b.lo);
        s.body_hi.push_back(b.hi);
        s.body_motion.push_back(std::sqrt(motion2));
        const glm::vec3 e = b.hi - b.lo;
        ext += std::max(e.x, std::max(e.y, e.z));
      }
      const std::size_t kept_now = s.body_tris.size();
      // Cell size: the mean triangle extent, but at least twice the mean query margin, so that a
      // triangle lands in a handful of cells and a particle query covers a few.
      const float mean_margin = static_cast<float>(margin_sum / static_cast<double>(free_count));
      const float cell =
          std::max({kept_now > 0 ? static_cast<float>(ext / static_cast<double>(kept_now)) : 0.0f,
                    2.0f * mean_margin, 1e-3f});
      // Twice that: queries then visit few cells (measured on a 41k-triangle body: 1× → 10.9,
      // 2× → 8.9 ms per frame; smaller cells are much slower for fast particles' long boxes).
      s.grid_inv_cell = 0.5f / cell;
      s.grid_table = static_cast<std::uint32_t>(4 * kept_now + 1);
      const std::uint32_t table = s.grid_table;
      s.cell_start.assign(table + 1, 0);
      s.item_cell.clear();
      s.grid_oversized.clear();
      for (std::size_t q = 0; q < kept_now; ++q) {
        int lo[3], hi[3];
        if (cellRange(s.body_lo[q], s.body_hi[q], lo, hi)) {
          s.grid_oversized.push_back(static_cast<std::uint32_t>(q));
          continue;
        }
        for (int cz = lo[2]; cz <= hi[2]; ++cz)
          for (int cy = lo[1]; cy <= hi[1]; ++cy)
            for (int cx = lo[0]; cx <= hi[0]; ++cx) {
              const std::uint32_t c = hashCell(cx, cy, cz, table);
              ++s.cell_start[c + 1];
              s.item_cell.push_back(c);
            }
      }
      for (std::uint32_t c = 0; c < table; ++c) s.cell_start[c + 1] += s.cell_start[c];
      s.cell_items.resize(s.item_cell.size());
      s.cell_cursor.assign(s.cell_start.begin(), s.cell_start.end() - 1);
      std::size_t item = 0;
      for (std::size_t q = 0; q < kept_now; ++q) {
        int lo[3], hi[3];
        if (cellRange(s.body_lo[q], s.body_hi[q], lo, hi)) continue;  // oversized, as above
        const std::size_t cells = static_cast<std::size_t>(hi[0] - lo[0] + 1) *
                                  static_cast<std::size_t>(hi[1] - lo[1] + 1) *
                                  static_cast<std::size_t>(hi[2] - lo[2] + 1);
        for (std::size_t k = 0; k < cells; ++k)
          s.cell_items[s.cell_cursor[s.item_cell[item++]]++] = static_cast<std::uint32_t>(q);
      }
      s.grid_static = !body_moving;
      s.grid_version = inst.m_body_version;
      s.grid_tri_count = n_tris;
      ++s.grid_generation;
      if (s.grid_static) {
        // A static body's triangles, prepared once for the narrow phase of every later step.
        s.static_frames.resize(kept_now);
        for (std::size_t q = 0; q < kept_now; ++q) {
          const std::uint32_t t = s.body_tris[q];
          s.static_frames[q] = makeTriangleFrame(bn[tri[3 * t]], bn[tri[3 * t + 1]], bn[tri[3 * t + 2]]);
        }
      }
    }
    const std::size_t kept = free_count > 0 ? s.body_tris.size() : 0;
    // Per-thread scratch: visit stamps (one per kept triangle) and the outputs of the thread's
    // particle range.
    s.body_threads.resize(static_cast<std::size_t>(pool.threads));
    for (auto& bt : s.body_threads) {
      if (bt.mark.size() != kept) {
        bt.mark.assign(kept, 0);
        bt.stamp = 0;
      }
      bt.cand.clear();
      bt.cand_bound.clear();
      bt.items.clear();
      bt.reused = 0;
    }
    s.cand_count.assign(n, 0);
    // Visits every kept triangle whose cells meet the box [lo, hi] once (plus the oversized ones;
    // all triangles when the box spans too many cells).
    auto forEachNear = [&](Instance::Scratch::BodyThread& bt, const glm::vec3& lo_box,
                           const glm::vec3& hi_box, const auto& fn) {
      if (++bt.stamp == 0) {
        std::fill(bt.mark.begin(), bt.mark.end(), 0u);
        bt.stamp = 1;
      }
      const std::uint32_t stamp = bt.stamp;
      int lo[3], hi[3];
      const bool clamped = cellRange(lo_box, hi_box, lo, hi);
      const std::size_t cells = static_cast<std::size_t>(hi[0] - lo[0] + 1) *
                                static_cast<std::size_t>(hi[1] - lo[1] + 1) *
                                static_cast<std::size_t>(hi[2] - lo[2] + 1);
      if (clamped || cells > kMaxQueryCells) {
        for (std::uint32_t q = 0; q < kept; ++q) fn(q);
        return;
      }
      const std::uint32_t table = s.grid_table;
      for (int cz = lo[2]; cz <= hi[2]; ++cz)
        for (int cy = lo[1]; cy <= hi[1]; ++cy)
          for (int cx = lo[0]; cx <= hi[0]; ++cx) {
            const std::uint32_t c = hashCell(cx, cy, cz, table);
            for (std::uint32_t e = s.cell_start[c]; e < s.cell_start[c + 1]; ++e) {
              const std::uint32_t q = s.cell_items[e];
              if (bt.mark[q] == stamp) continue;
              bt.mark[q] = stamp;
              fn(q);
            }
          }
      for (const std::uint32_t q : s.grid_oversized) fn(q);
    };
    // The fresh search's test for one triangle: the particle's query box meets the triangle's
    // swept box, and the distance at the start of the step is within the largest approach
    // (particle reach + triangle motion + skin offset); behind the triangle the deepest push-out
    // distance counts too.
    auto exactKeep = [&](std::uint32_t i, std::uint32_t q, float reach_p) {
      const std::uint32_t t = s.body_tris[q];
      const glm::vec3& a = bp[tri[3 * t]];
      const glm::vec3& b = bp[tri[3 * t + 1]];
      const glm::vec3& cc = bp[tri[3 * t + 2]];
      const glm::vec3 d = x[i] - closestPointOnTriangle(x[i], a, b, cc);
      const float reach = reach_p + s.body_motion[q] + offset;
      const float d2 = glm::dot(d, d);
      if (d2 > reach * reach) {
        const glm::vec3 nrm = glm::cross(b - a, cc - a);
        const bool behind = glm::dot(x[i] - a, nrm) < 0.0f;
        const float deep = reach + prm.max_body_depth_m;
        if (!behind || d2 > deep * deep) return false;
      }
      return true;
    };
    if (kept > 0 && !body_static) {
      // Moving body: a fresh search per particle every step; triangles numbered by first use.
      pool.run(n, [&](int th, std::size_t b, std::size_t e) {
        auto& bt = s.body_threads[static_cast<std::size_t>(th)];
        for (std::size_t ii = b; ii < e; ++ii) {
          const auto i = static_cast<std::uint32_t>(ii);
          if (w[i] == 0.0f) continue;
          const glm::vec3& plo = s.query_lo[i];
          const glm::vec3& phi = s.query_hi[i];
          // How far the particle may get from x[i]: its explicit motion plus its margin.
          const float reach_p = glm::length(v[i] * dt_s + g_step) + s.local_reach[i];
          const std::size_t before = bt.cand.size();
          forEachNear(bt, plo, phi, [&](std::uint32_t q) {
            if (!boxesOverlap(s.body_lo[q], s.body_hi[q], plo, phi)) return;
            if (exactKeep(i, q, reach_p)) bt.cand.push_back(q);
          });
          s.cand_count[i] = static_cast<std::uint32_t>(bt.cand.size() - before);
        }
      });
      s.used_of.assign(kept, 0xffffffffu);
      std::uint32_t total = 0;
      for (std::size_t i = 0; i < n; ++i) {
        s.cand_first[i] = total;
        total += s.cand_count[i];
      }
      s.cand_tris.reserve(total);
      for (const auto& bt : s.body_threads)
        for (const std::uint32_t q : bt.cand) {
          if (s.used_of[q] == 0xffffffffu) {
            s.used_of[q] = static_cast<std::uint32_t>(s.used_tris.size());
            s.used_tris.push_back(s.body_tris[q]);
          }
          s.cand_tris.push_back(s.used_of[q]);
        }
    } else if (kept > 0) {
      // Static body: the per-particle candidate cache. A list made at x0 with the query box B
      // and reach r0 of that step holds every triangle whose box meets B grown by a slack σ, and
      // whose distance d0 from x0 is at most R + offset with R = r0 + σ (or R + offset + max
      // depth where x0 is at most σ in front of the triangle's plane: plane distance p0 ≤ σ). A
      // later query at x with box B' and reach r may use the list while B' lies in B ± σ,
      // s = |x − x0| ≤ σ and s + r ≤ R: any triangle a fresh search keeps is then in the list (its
      // box meets B' ⊆ B ± σ; d(x) ≤ r + offset gives d0 ≤ d(x) + s ≤ R + offset; x behind the
      // plane means p0 ≤ s ≤ σ). The fresh test is decided from the bounds d0 − s ≤ d(x) ≤ d0 + s
      // and p(x) ≥ p0 − s where they are conclusive (with a 10 µm rounding margin), exactly
      // otherwise; the list is sorted by triangle, so the candidates come in the same order
      // whichever way they were found.
      if (s.cache_offset != offset || s.cache_depth != prm.max_body_depth_m) {
        s.cache_offset = offset;
        s.cache_depth = prm.max_body_depth_m;
        ++s.grid_generation;
      }
      if (s.cache_gen.size() != n) {
        s.cache_gen.assign(n, 0);
        s.cache_x0.assign(n, glm::vec3(0.0f));
        s.cache_lo.assign(n, glm::vec3(0.0f));
        s.cache_hi.assign(n, glm::vec3(0.0f));
        s.cache_radius.assign(n, 0.0f);
        s.cache_first.assign(n + 1, 0);
        s.cache_items.clear();
      }
      s.cache_count.resize(n);
      s.cand_skip.resize(n);
      const bool allow_reuse = pool.reuse_body_candidates;
      const std::uint64_t generation = s.grid_generation;
      const float depth = prm.max_body_depth_m;
      // σ = 2 mm: a resting particle (≤ 0.03 m/s, 0.5 mm per step) keeps its list for several
      // steps (T-shirt at 1 cm, once draped: lists of 6.2 triangles for 4.0 candidates per
      // particle, 99 % of the particles reuse theirs; σ = 1 / 4 mm: 5.1 / 8.3 triangles, 98 / 99 %).
      constexpr float slack = 0.002f;
      pool.run(n, [&](int th, std::size_t b, std::size_t e) {
        auto& bt = s.body_threads[static_cast<std::size_t>(th)];
        for (std::size_t ii = b; ii < e; ++ii) {
          const auto i = static_cast<std::uint32_t>(ii);
          s.cache_count[i] = 0;
          if (w[i] == 0.0f) {
            s.cache_gen[i] = 0;
            continue;
          }
          const glm::vec3& plo = s.query_lo[i];
          const glm::vec3& phi = s.query_hi[i];
          const float reach_p = glm::length(v[i] * dt_s + g_step) + s.local_reach[i];
          const glm::vec3 xi = x[i];
          const float eps = narrowEps(xi);
          const float s_move = glm::length(xi - s.cache_x0[i]);
          const std::size_t first_item = bt.items.size();
          const glm::vec3& clo_old = s.cache_lo[i];
          const glm::vec3& chi_old = s.cache_hi[i];
          if (allow_reuse && s.cache_gen[i] == generation && s_move + eps <= slack &&
              s_move + reach_p + eps <= s.cache_radius[i] && plo.x >= clo_old.x &&
              plo.y >= clo_old.y && plo.z >= clo_old.z && phi.x <= chi_old.x &&
              phi.y <= chi_old.y && phi.z <= chi_old.z) {
            const auto* old = s.cache_items.data() + s.cache_first[i];
            bt.items.insert(bt.items.end(), old, old + (s.cache_first[i + 1] - s.cache_first[i]));
            ++bt.reused;
          } else {
            const float radius = reach_p + slack;
            const glm::vec3 clo = plo - glm::vec3(slack), chi = phi + glm::vec3(slack);
            forEachNear(bt, clo, chi, [&](std::uint32_t q) {
              if (!boxesOverlap(s.body_lo[q], s.body_hi[q], clo, chi)) return;
              const std::uint32_t t = s.body_tris[q];
              const glm::vec3& a = bp[tri[3 * t]];
              const float d0 =
                  glm::length(xi - closestPointOnTriangle(xi, a, bp[tri[3 * t + 1]], bp[tri[3 * t + 2]]));
              const glm::vec3& nrm = s.static_frames[q].n;
              const float p0 = glm::dot(nrm, nrm) > 0.5f ? glm::dot(xi - a, nrm)
                                                         : -std::numeric_limits<float>::max();
              if (d0 <= radius + offset + eps ||
                  (p0 <= slack + eps && d0 <= radius + offset + depth + eps))
                bt.items.push_back({q, d0, p0});
            });
            std::sort(bt.items.begin() + static_cast<std::ptrdiff_t>(first_item), bt.items.end(),
                      [](const auto& l, const auto& r) { return l.q < r.q; });
            s.cache_gen[i] = generation;
            s.cache_x0[i] = xi;
            s.cache_lo[i] = clo;
            s.cache_hi[i] = chi;
            s.cache_radius[i] = radius;
          }
          s.cache_count[i] = static_cast<std::uint32_t>(bt.items.size() - first_item);
          // The fresh search's candidates, from the list.
          const float s_now = glm::length(xi - s.cache_x0[i]);
          const float reach = reach_p + offset;
          const float deep = reach + depth;
          const std::size_t before = bt.cand.size();
          float skip_radius = std::numeric_limits<float>::max();
          for (std::size_t k = first_item; k < bt.items.size(); ++k) {
            const Instance::Scratch::BodyCacheItem& it = bt.items[k];
            if (!boxesOverlap(s.body_lo[it.q], s.body_hi[it.q], plo, phi)) continue;
            const float d_lo = it.d0 - s_now - eps, d_hi = it.d0 + s_now + eps;
            bool keep;
            if (d_hi <= reach)
              keep = true;
            else if (d_lo > deep || (d_lo > reach && it.p0 - s_now - eps > 0.0f))
              keep = false;
            else
              keep = exactKeep(i, it.q, reach_p);
            if (keep) {
              bt.cand.push_back(it.q);
              const TriangleFrame& f = s.static_frames[it.q];
              const Instance::Scratch::CandBound cb{glm::dot(xi - f.a, f.n), footOutside(f, xi)};
              bt.cand_bound.push_back(cb);
              const SkipRadii r = skipRadii(cb, offset, depth, eps);
              skip_radius = std::min(skip_radius, std::max({r.above, r.below, r.outside}));
            }
          }
          s.cand_skip[i] = skip_radius;
          s.cand_count[i] = static_cast<std::uint32_t>(bt.cand.size() - before);
        }
      });
      // Join in thread order: the caches and the candidates (kept-triangle indices, which index
      // static_frames directly).
      std::uint32_t total = 0, total_items = 0;
      for (std::size_t i = 0; i < n; ++i) {
        s.cand_first[i] = total;
        total += s.cand_count[i];
        s.cache_first[i] = total_items;
        total_items += s.cache_count[i];
      }
      s.cache_first[n] = total_items;
      s.cache_items.resize(total_items);
      s.cand_tris.resize(total);
      s.cand_bound.resize(total);
      // Each thread copies its own output to where its first particle's entries start (the same
      // split as the search above, so thread t's output is particles [b, e) in order).
      pool.run(n, [&](int th, std::size_t b, std::size_t) {
        const auto& bt = s.body_threads[static_cast<std::size_t>(th)];
        std::copy(bt.items.begin(), bt.items.end(), s.cache_items.begin() + s.cache_first[b]);
        std::copy(bt.cand.begin(), bt.cand.end(), s.cand_tris.begin() + s.cand_first[b]);
        std::copy(bt.cand_bound.begin(), bt.cand_bound.end(), s.cand_bound.begin() + s.cand_first[b]);
      });
      for (const auto& bt : s.body_threads) cache_reused += bt.reused;
    }
    s.cand_first[n] = static_cast<std::uint32_t>(s.cand_tris.size());
    if (!body_static) {
      // Per candidate triangle: its corners' mean motion per substep (for friction); the corners
      // and normal themselves are interpolated per substep.
      const float inv_sub = 1.0f / static_cast<float>(prm.substeps);
      s.used_motion.resize(s.used_tris.size());
      for (std::size_t u = 0; u < s.used_tris.size(); ++u) {
        const std::uint32_t t = s.used_tris[u];
        glm::vec3 m(0.0f);
        for (int k = 0; k < 3; ++k) m += bn[tri[3 * t + k]] - bp[tri[3 * t + k]];
        s.used_motion[u] = m * (inv_sub / 3.0f);
      }
      s.sub_tris.resize(s.used_tris.size());
      s.frame0.resize(s.used_tris.size());
      s.frame1.resize(s.used_tris.size());
      for (std::size_t u = 0; u < s.used_tris.size(); ++u) {
        const std::uint32_t t = s.used_tris[u];
        const std::uint32_t ia = tri[3 * t], ib = tri[3 * t + 1], ic = tri[3 * t + 2];
        s.frame1[u] = makeTriangleFrame(bn[ia], bn[ib], bn[ic]);
        s.frame0[u] = makeTriangleFrame(bp[ia], bp[ib], bp[ic]);
      }
    }
  }
  // The narrow phase's triangles: a static body's prepared once (indexed by kept triangle), a
  // moving one's interpolated per substep (indexed by candidate triangle, with their motion).
  const TriangleFrame* const narrow_tris = body_static ? s.static_frames.data() : s.sub_tris.data();
  const glm::vec3* const narrow_motion = body_static ? nullptr : s.used_motion.data();

  // --- Substeps ---------------------------------------------------------------------------
  // Drag per unit mass: ½ ρ C_d / ρ_areal (a particle's area over its mass is 1/ρ_areal).
  const float drag_per_mass = drag ? 0.5f * kAirDensity_kg_m3 * prm.drag_coefficient /
                                        fabric.arealDensity_kg_m2() : 0.0f;
  const float damp = std::max(0.0f, 1.0f - prm.damping_per_s * h);
  const float rest_damp_h = prm.rest_damping_per_s * h;
  const float rest_v2 = prm.rest_speed_m_s * prm.rest_speed_m_s;
  const float inv_rest_v = 1.0f / prm.rest_speed_m_s;
  const glm::vec3 g = prm.gravity_m_s2;
  const float alpha[kPhaseCount] = {prm.stretch_compliance * inv_h2, prm.shear_compliance * inv_h2,
                                    prm.bend_compliance * inv_h2};
  int contacts = 0;
  // Per-constraint denominators 1/(w_i + w_j + α̃) of [XPBD] eq. 18 for this step's α̃ and pins.
  // They depend on the inverse masses and α̃ only, so they are kept from step to step until
  // either changes (a pin, a parameter or the step length): the same values, without ~4 divisions
  // per particle and step.
  const bool den_fresh = s.den_w == w && s.den_alpha[0] == alpha[0] && s.den_alpha[1] == alpha[1] &&
                         s.den_alpha[2] == alpha[2];
  if (!den_fresh) {
    s.den_w = w;
    for (int p = 0; p < kPhaseCount; ++p) s.den_alpha[p] = alpha[p];
  }
  std::size_t largest_colour = 0;
  for (int p = 0; p < kPhaseCount; ++p) {
    const auto cs = fabric.constraints(static_cast<Phase>(p));
    auto& soa = s.phase[p];
    if (soa.i.size() != cs.size()) {
      soa.i.resize(cs.size());
      soa.j.resize(cs.size());
      soa.rest.resize(cs.size());
      for (std::size_t k = 0; k < cs.size(); ++k) {
        soa.i[k] = cs[k].i;
        soa.j[k] = cs[k].j;
        soa.rest[k] = cs[k].rest_length_m;
      }
    }
    if (!den_fresh || soa.inv_den.size() != cs.size()) {
      soa.inv_den.resize(cs.size());
      for (std::size_t k = 0; k < cs.size(); ++k) {
        const float den = w[cs[k].i] + w[cs[k].j] + alpha[p];
        soa.inv_den[k] = den > 0.0f ? 1.0f / den : 0.0f;
      }
    }
    const auto off = fabric.colourOffsets(static_cast<Phase>(p));
    for (std::size_t c = 0; c + 1 < off.size(); ++c)
      largest_colour = std::max<std::size_t>(largest_colour, off[c + 1] - off[c]);
  }
  {  // rigid (α̃ = 0) stretch denominators for the strain-limiting sweeps
    const auto& soa = s.phase[static_cast<int>(Phase::kStretch)];
    if (!den_fresh || s.stretch_rigid_inv_den.size() != soa.i.size()) {
      s.stretch_rigid_inv_den.resize(soa.i.size());
      for (std::size_t k = 0; k < soa.i.size(); ++k) {
        const float den = w[soa.i[k]] + w[soa.j[k]];
        s.stretch_rigid_inv_den[k] = den > 0.0f ? 1.0f / den : 0.0f;
      }
    }
  }
  // Stretch constraints per particle, for the per-substep strain limit (built once).
  const bool limit_on = prm.max_stretch > 0.0f;
  if (limit_on && s.stretch_adj_first.size() != n + 1) {
    const auto& soa = s.phase[static_cast<int>(Phase::kStretch)];
    s.stretch_adj_first.assign(n + 1, 0);
    for (std::size_t k = 0; k < soa.i.size(); ++k) {
      ++s.stretch_adj_first[soa.i[k] + 1];
      ++s.stretch_adj_first[soa.j[k] + 1];
    }
    for (std::size_t k = 0; k < n; ++k) s.stretch_adj_first[k + 1] += s.stretch_adj_first[k];
    s.stretch_adj.resize(2 * soa.i.size());
    std::vector<std::uint32_t> cur(s.stretch_adj_first.begin(), s.stretch_adj_first.end() - 1);
    for (std::uint32_t k = 0; k < soa.i.size(); ++k) {
      s.stretch_adj[cur[soa.i[k]]++] = k;
      s.stretch_adj[cur[soa.j[k]]++] = k;
    }
  }
  s.batch_tmp.resize(static_cast<std::size_t>(pool.threads));
  for (auto& t : s.batch_tmp) t.resize(4 * largest_colour);

  // Predict one particle for the substep ending at fraction t1 of the step.
  // Raw pointers for the per-particle passes: the arrays are not resized within the step, and
  // locals (unlike the vectors' own pointers) cannot alias the floats the passes store, so the
  // compiler need not reload them after every store.
  glm::vec3* const px = x.data();
  glm::vec3* const pv = v.data();
  glm::vec3* const pxp = s.x_prev.data();
  const float* const pw = w.data();
  const glm::vec3* const pnormal = s.normals.data();
  const glm::vec3* const ppin_start = s.pin_start.data();
  const glm::vec3* const ppin_target = inst.m_pin_target.data();
  const std::uint8_t* const ppin_moving = inst.m_pin_moving.data();
  // Per-particle hold (SimParams::hold_speed_m_s): on only with gravity. Thresholds on squared
  // lengths per substep: the displacement below v_hold·h, the correction of the prediction by
  // the constraints and contacts at least ½|g|h² (the particle is supported against gravity).
  // Only against still colliders and without a substep hook: a body that moves, or a hook that
  // moves particles, by less than the release distance per substep would be undone by the hold
  // (the particle put back to its start, inside the moved body).
  const bool hold_on = prm.hold_speed_m_s > 0.0f && g_len > 0.0f && body_static && !inst.m_substep_hook;
  const float hold_d2 = (prm.hold_speed_m_s * h) * (prm.hold_speed_m_s * h);
  const float support2 = (0.5f * g_len * h * h) * (0.5f * g_len * h * h);
  const float release_d = prm.hold_release_m_s2 * h * h;
  const float release_d2 = prm.hold_release_m_s2 > 0.0f ? std::min(hold_d2, release_d * release_d) : hold_d2;
  const auto hold_n = static_cast<std::uint16_t>(prm.hold_substeps);
  if (hold_on) {
    s.x_pred.resize(n);
    if (s.hold_count.size() != n) s.hold_count.assign(n, 0);
  } else {
    s.hold_count.clear();  // a hold switched on again starts counting afresh
  }
  glm::vec3* const ppred = hold_on ? s.x_pred.data() : nullptr;
  std::uint16_t* const phold = hold_on ? s.hold_count.data() : nullptr;
  auto predict = [px, pv, pxp, pw, pnormal, ppin_start, ppin_target, ppin_moving, g, h,
                  drag_per_mass, ppred](std::size_t k, float t1) {
    pxp[k] = px[k];
    if (pw[k] == 0.0f) {
      if (ppin_moving[k]) px[k] = ppin_start[k] + (ppin_target[k] - ppin_start[k]) * t1;
      return;
    }
    glm::vec3 vk = pv[k] + g * h;
    if (drag_per_mass > 0.0f) {
      const float vn = glm::dot(vk, pnormal[k]);
      // Implicit in the normal speed so the drag can never reverse it: vn' = vn/(1+k|vn|h).
      const float vn_new = vn / (1.0f + drag_per_mass * std::abs(vn) * h);
      vk += pnormal[k] * (vn_new - vn);
    }
    pv[k] = vk;
    px[k] += vk * h;
    if (ppred) ppred[k] = px[k];
  };
  // The hold of one particle at the end of a substep, before its velocity is taken: a particle
  // quiet and supported for hold_substeps substeps in a row goes back to its start position
  // (zero velocity), as static friction holds a body whose driving force it balances; any
  // substep that moves it further (or leaves it unsupported) releases it and restarts the count.
  auto hold = [px, pxp, pw, ppred, phold, hold_d2, release_d2, support2, hold_n](std::size_t k) {
    if (pw[k] == 0.0f) return;
    const glm::vec3 d = px[k] - pxp[k];
    const glm::vec3 c = px[k] - ppred[k];
    const float limit2 = phold[k] >= hold_n ? release_d2 : hold_d2;  // held: the release test
    if (glm::dot(d, d) < limit2 && glm::dot(c, c) >= support2) {
      if (phold[k] < hold_n) ++phold[k];
      if (phold[k] >= hold_n) px[k] = pxp[k];
    } else {
      phold[k] = 0;
    }
  };

  for (int sub = 0; sub < substeps; ++sub) {
    const float t1 = static_cast<float>(sub + 1) / static_cast<float>(substeps);
    if (body && !body_static) {
      // Candidate body triangles where the body is at the end of this substep: corners
      // interpolated linearly between the previous and the current frame's positions; normal and
      // edge normals interpolated between the frames of the step's two ends (the normal made unit
      // again), which for the small rotation of one frame stays within the 1 µm tolerance.
      for (std::size_t u = 0; u < s.used_tris.size(); ++u) {
        const TriangleFrame& f0 = s.frame0[u];
        const TriangleFrame& f1 = s.frame1[u];
        TriangleFrame& f = s.sub_tris[u];
        f.a = f0.a + (f1.a - f0.a) * t1;
        f.b = f0.b + (f1.b - f0.b) * t1;
        f.c = f0.c + (f1.c - f0.c) * t1;
        const glm::vec3 nl = f0.n + (f1.n - f0.n) * t1;
        const float l2 = glm::dot(nl, nl);
        f.n = l2 > 0.25f ? nl * (1.0f / std::sqrt(l2)) : glm::vec3(0.0f);
        f.e_ab = f0.e_ab + (f1.e_ab - f0.e_ab) * t1;
        f.e_bc = f0.e_bc + (f1.e_bc - f0.e_bc) * t1;
        f.e_ca = f0.e_ca + (f1.e_ca - f0.e_ca) * t1;
      }
    }

    // Predict (symplectic Euler on positions, [Small] Alg. 1 lines 4-6): for the first substep
    // here, for the later ones fused into the previous substep's velocity pass below.
    if (sub == 0)
      pool.run(n, [&](int, std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) predict(k, t1);
      });

    // Constraint phases, colour by colour (Gauss-Seidel across colours, parallel within one).
    // Bend and shear go first and stretch last, so that each substep ends with the stiff stretch
    // constraints satisfied: the cross-edge bend constraints also push along the cloth, and
    // projecting them last would leave that in-plane push (stretch) in the result.
    auto projectPhase = [&](Phase phase, const std::vector<float>& inv_den) {
      const int p = static_cast<int>(phase);
      const auto off = fabric.colourOffsets(phase);
      const auto& soa = s.phase[p];
      for (std::size_t c = 0; c + 1 < off.size(); ++c) {
        const std::size_t b0 = off[c], count = off[c + 1] - off[c];
        pool.run(count, [&](int t, std::size_t b, std::size_t e) {
          DistanceBatch batch;
          batch.i = soa.i.data() + b0 + b;
          batch.j = soa.j.data() + b0 + b;
          batch.rest_length_m = soa.rest.data() + b0 + b;
          batch.inv_denominator = inv_den.data() + b0 + b;
          batch.count = e - b;
          projectDistanceBatch(batch, x.data(), w.data(), s.batch_tmp[t].data());
        });
      }
    };
    for (const Phase phase : {Phase::kBend, Phase::kShear, Phase::kStretch})
      projectPhase(phase, s.phase[static_cast<int>(phase)].inv_den);
    // Strain limiting (Provot 1995, "Deformation Constraints in a Mass-Spring Model to Describe
    // Rigid Cloth Behavior", §5): extra rigid Gauss-Seidel sweeps over the stretch constraints in
    // the last substep of the step, before the colliders and the velocity update, so that friction
    // and velocities see the corrected positions (sweeps applied after the step as a position-only
    // teleport were fought by the next step's substeps and kept the drape from coming to rest).
    if (sub == substeps - 1)
      for (int it = 0; it < prm.strain_limit_iterations; ++it)
        projectPhase(Phase::kStretch, s.stretch_rigid_inv_den);

    if (limit_on)
      limitStretch(s, x, w, prm.gravity_m_s2, 1.0f + prm.max_stretch);

    // Tethers (split over the threads), then seams and attachments (few; serial). A tether moves
    // its free particle only (the anchor is pinned), and the tethers come grouped by particle
    // (Instance::rebuildTethers), so each thread's range is moved to particle boundaries: every
    // particle's tethers run in their order on one thread, the same for any thread count.
    if (prm.tethers && !inst.m_tethers.empty()) {
      const float slack = 1.0f + prm.tether_slack;
      const auto* const tethers = inst.m_tethers.data();
      const std::size_t nt = inst.m_tethers.size();
      pool.run(nt, [&](int, std::size_t b, std::size_t e) {
        while (b > 0 && b < nt && tethers[b].particle == tethers[b - 1].particle) ++b;
        while (e > 0 && e < nt && tethers[e].particle == tethers[e - 1].particle) ++e;
        for (std::size_t q = b; q < e; ++q)
          projectTether(px[tethers[q].particle], px[tethers[q].anchor], tethers[q].max_length_m * slack);
      });
    }
    for (const auto& sm : inst.m_seams)
      projectDistance(x[sm.i], w[sm.i], x[sm.j], w[sm.j], sm.length_m, sm.compliance * inv_h2);
    for (const auto& at : inst.m_attachments)
      projectAttachment(x[at.i], w[at.i], at.target, at.compliance * inv_h2);

    // Self-collision: two-sided point-triangle constraints, each particle kept on the side of
    // the triangle it was on at the start of the step. Pre-stabilisation ([UPP] §4.4): the part
    // of a correction that resolves a gap deficit already present at the start of the substep
    // (not caused by this substep's approach) is applied to the substep's start positions too,
    // so it moves the layers apart without adding velocity. Otherwise a pair that hovers just
    // inside the thickness is kicked apart, falls back and is kicked again (measured: cloth
    // resting on a body mesh jittered at 0.15 m/s and never came to rest).
    {
      const auto tris = fabric.triangles();
      for (const Instance::Scratch::SelfPair& sp : s.self_pairs) {
        const std::uint32_t ip = sp.particle;
        const std::uint32_t ia = tris[3 * sp.tri], ib = tris[3 * sp.tri + 1], ic = tris[3 * sp.tri + 2];
        const glm::vec3 p0 = x[ip], a0 = x[ia], b0 = x[ib], c0 = x[ic];
        if (!projectPointTriangleTwoSided(x[ip], w[ip], x[ia], w[ia], x[ib], w[ib], x[ic], w[ic],
                                          sp.side, self_h))
          continue;
        const glm::vec3 nc = glm::cross(b0 - a0, c0 - a0);
        const float nl2 = glm::dot(nc, nc);
        if (!(nl2 > 0.0f)) continue;
        const glm::vec3 nrm = nc * (sp.side / std::sqrt(nl2));
        const float d_now = glm::dot(p0 - a0, nrm);
        const float d_start = glm::dot(s.x_prev[ip] - s.x_prev[ia], nrm);
        const float needed = self_h - d_now;
        if (!(needed > 0.0f)) continue;
        const float approach = std::clamp(std::min(d_start, self_h) - d_now, 0.0f, needed);
        const float stale = 1.0f - approach / needed;
        if (stale <= 0.0f) continue;
        // Collected here and applied to x_prev after the collider pass: the body collider's
        // side and sweep tests need the true start of the substep (a start position shifted
        // towards a moving body let cloth caught between two limbs be pushed through one).
        const std::uint32_t ids[4] = {ip, ia, ib, ic};
        const glm::vec3 moved[4] = {x[ip] - p0, x[ia] - a0, x[ib] - b0, x[ic] - c0};
        // Particles the body pushed in the previous substep take no shift: their velocity is the
        // body's push, which they must keep to follow a moving body.
        for (int q = 0; q < 4; ++q) {
          if (s.contact[ids[q]]) continue;
          glm::vec3& sh = s.prestab_shift[ids[q]];
          if (!s.prestab_flag[ids[q]]) {
            s.prestab_flag[ids[q]] = 1;
            s.prestab_touched.push_back(ids[q]);
          }
          sh += moved[q] * stale;
        }
      }
    }

    // The strain limit once more after the last substep's self-collision pass: a point-triangle
    // push moves a light hem particle by up to twice the thickness (on the 128² drape, one whole
    // 1.57 cm edge: edge ratios of 1.3-1.5 at the end of the frame where two layers of a flap
    // meet, in 2 of 6 rotated drops). Limiting again here leaves the step's end within the limit;
    // a pair the limit pulls back inside the thickness is pushed out again in the next substep.
    // Only where self-collision had pairs this step (without them nothing but tethers, seams and
    // attachments moved the cloth since the limit above). Run in every step, the second pass
    // also shortens edges the first left long (its top-down order re-queues only the edges
    // below a moved particle): worst of 6 drops 1.102 instead of 1.117, but it then also moves
    // cloth without gravity or self-collision, where the first pass alone is tested.
    if (limit_on && sub == substeps - 1 && !s.self_pairs.empty())
      limitStretch(s, x, w, prm.gravity_m_s2, 1.0f + prm.max_stretch);
    // Colliders last, so that every substep ends outside them; friction from the substep's
    // tangential displacement relative to the collider ([UPP] eq. 24).
    // One particle against the colliders; returns whether it touched one.
    auto collideParticle = [&](std::size_t k) __attribute__((always_inline)) -> bool {
      glm::vec3& xk = x[k];
      bool hit = false;
      auto friction = [&](const Contact& ct, const glm::vec3& collider_motion) {
        const glm::vec3 disp = (xk - s.x_prev[k]) - collider_motion;
        const glm::vec3 tang = disp - ct.normal * glm::dot(disp, ct.normal);
        xk += frictionCorrection(tang, ct.depth_m, prm.static_friction, prm.dynamic_friction);
        hit = true;
      };
      for (const Sphere& sp : inst.m_spheres) {
        const Contact ct = projectSphere(xk, sp.center, sp.radius_m, offset);
        if (ct.depth_m > 0.0f) friction(ct, glm::vec3(0.0f));
      }
      for (const Capsule& cp : inst.m_capsules) {
        const Contact ct = projectCapsule(xk, cp.a, cp.b, cp.radius_m, offset);
        if (ct.depth_m > 0.0f) friction(ct, glm::vec3(0.0f));
      }
      if (body && body_static) {
        // A static body's candidate is skipped where its plane distance at the start of the
        // step, p, and the particle's displacement since then bound the test's outcome: with
        // p − |x − x_step| above the offset the particle is still in front of the offset
        // (projectTriangle returns at d ≥ offset); with p + |x − x_step| below −max depth and
        // p + |x_start − x_step| below 0 it neither crossed the plane in this substep nor is
        // within the push-out depth. A third skip uses o, how far the foot of x_step lies
        // outside the triangle's edges (footOutside, 1-Lipschitz in the point): every point
        // projectTriangle tests for "foot inside" (x, or the plane crossing on the segment
        // x_start → x) lies within max(|x − x_step|, |x_start − x_step|) of x_step, and its
        // tolerance is at most max(1 µm, offset), so with o − that tolerance above the distance
        // both the crossing and the proximity test fail. All three only skip calls that would
        // change nothing (10 µm rounding margin), so the result is the same.
        // The broad phase kept, per particle, the smallest over its candidates of the largest
        // of the three skip radii (cand_skip): while the particle stays within it, every
        // candidate would be skipped, so the list is skipped whole with one test (the same
        // result; most particles of a draped garment are not in contact).
        const glm::vec3 xs = s.x_frame[k];
        const glm::vec3 ds = s.x_prev[k] - xs;
        const float ds2 = glm::dot(ds, ds);
        {
          const glm::vec3 dx = xk - xs;
          const float rho = s.cand_skip[k];
          if (rho > 0.0f && rho * rho > std::max(glm::dot(dx, dx), ds2)) {
            s.contact[k] = hit ? 1 : 0;
            return hit;
          }
        }
        const float peps = narrowEps(xs);
        const float depth = prm.max_body_depth_m;
        for (std::uint32_t q = s.cand_first[k]; q < s.cand_first[k + 1]; ++q) {
          const SkipRadii r = skipRadii(s.cand_bound[q], offset, depth, peps);
          const glm::vec3 dx = xk - xs;
          const float dx2 = glm::dot(dx, dx);
          if (r.above > 0.0f && r.above * r.above > dx2) continue;
          if (r.below > 0.0f && r.below * r.below > dx2 && (r.below + depth) * (r.below + depth) > ds2)
            continue;
          if (r.outside > 0.0f && r.outside * r.outside > std::max(dx2, ds2)) continue;
          const Contact ct = projectTriangle(xk, s.x_prev[k], narrow_tris[s.cand_tris[q]], offset, depth);
          if (ct.depth_m > 0.0f) friction(ct, glm::vec3(0.0f));
        }
      } else if (body) {
        for (std::uint32_t q = s.cand_first[k]; q < s.cand_first[k + 1]; ++q) {
          const std::uint32_t u = s.cand_tris[q];
          const Contact ct =
              projectTriangle(xk, s.x_prev[k], narrow_tris[u], offset, prm.max_body_depth_m);
          if (ct.depth_m > 0.0f) friction(ct, narrow_motion[u]);
        }
      }
      s.contact[k] = hit ? 1 : 0;
      return hit;
    };
    // Velocities from positions, with damping ([Small] Alg. 1 line 10), then the next substep's
    // prediction of the same particle (one pass over the particles instead of two). Rest damping
    // below rest_speed_m_s (see SimParams): factor 1 − c·h·(1 − |v|/v_rest).
    const bool last = sub + 1 == substeps;
    const float t1_next = static_cast<float>(sub + 2) / static_cast<float>(substeps);
    const float v_scale = inv_h * damp;
    auto velocityAndPredict = [&](std::size_t k) __attribute__((always_inline)) {
      if (hold_on) hold(k);
      glm::vec3 vk = (px[k] - pxp[k]) * v_scale;
      if (rest_damp_h > 0.0f) {
        const float s2 = glm::dot(vk, vk);
        if (s2 < rest_v2) vk *= std::max(0.0f, 1.0f - rest_damp_h * (1.0f - std::sqrt(s2) * inv_rest_v));
      }
      pv[k] = vk;
      if (!last) predict(k, t1_next);
    };
    std::atomic<int> touched{0};
    if (!body && inst.m_capsules.empty() && inst.m_spheres.size() == 1) {
      // One sphere and nothing else (the same arithmetic as collideParticle, with the sphere
      // and the parameters in locals instead of reloaded per particle).
      const Sphere sphere = inst.m_spheres[0];
      const float mu_s = prm.static_friction, mu_k = prm.dynamic_friction;
      std::uint8_t* const pcontact = s.contact.data();
      pool.run(n, [&](int, std::size_t b, std::size_t e) {
        int local = 0;
        for (std::size_t k = b; k < e; ++k) {
          if (pw[k] == 0.0f) continue;
          glm::vec3 xk = px[k];
          const Contact ct = projectSphere(xk, sphere.center, sphere.radius_m, offset);
          const bool hit = ct.depth_m > 0.0f;
          if (hit) {
            const glm::vec3 disp = (xk - pxp[k]) - glm::vec3(0.0f);
            const glm::vec3 tang = disp - ct.normal * glm::dot(disp, ct.normal);
            xk += frictionCorrection(tang, ct.depth_m, mu_s, mu_k);
            ++local;
          }
          px[k] = xk;  // also where projectSphere moved it by a depth that rounds to 0
          pcontact[k] = hit ? 1 : 0;
        }
        touched.fetch_add(local, std::memory_order_relaxed);
      });
    } else {
      pool.run(n, [&](int, std::size_t b, std::size_t e) {
        int local = 0;
        for (std::size_t k = b; k < e; ++k)
          if (w[k] != 0.0f && collideParticle(k)) ++local;
        touched.fetch_add(local, std::memory_order_relaxed);
      });
    }
    contacts = touched.load();
    for (std::uint32_t k : s.prestab_touched) {
      s.x_prev[k] += s.prestab_shift[k];
      s.prestab_shift[k] = glm::vec3(0.0f);
      s.prestab_flag[k] = 0;
    }
    s.prestab_touched.clear();

    // The user's per-substep hook (SubstepHook): after the collider pass, before the velocities
    // are taken from the positions, so whatever it moves stays moved.
    if (inst.m_substep_hook)
      inst.m_substep_hook(inst, sub, substeps, static_cast<float>(sub) / static_cast<float>(substeps), t1);

    // (A single pass doing colliders, velocity and prediction per particle was measured: it ran
    // more instructions than the two passes, drape64 callgrind 2.72e9 → 2.82e9 for 100 frames.)
    // The per-particle hold (SimParams::hold_speed_m_s) needs the predictions recorded and its
    // test before each velocity: it takes the scalar pass.
    if (kVectorVelocityPass && !hold_on) {
      VelocityPass vp{reinterpret_cast<float*>(px), reinterpret_cast<float*>(pv), reinterpret_cast<float*>(pxp),
                      pw, reinterpret_cast<const float*>(pnormal), reinterpret_cast<const float*>(ppin_start),
                      reinterpret_cast<const float*>(ppin_target), ppin_moving, v_scale, rest_damp_h, rest_v2,
                      inv_rest_v, {g.x * h, g.y * h, g.z * h}, h, drag_per_mass, t1_next, !last};
      pool.run(n, [&](int, std::size_t b, std::size_t e) { velocityPass(vp, b, e); });
    } else {
      pool.run(n, [&](int, std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) velocityAndPredict(k);
      });
    }
  }

  // --- Explosion / NaN detection ----------------------------------------------------------
  float vmax2 = 0.0f, step_max2 = 0.0f;
  for (std::size_t k = 0; k < n; ++k) {
    const float s2 = glm::dot(v[k], v[k]);
    const bool bad = !(std::isfinite(x[k].x) && std::isfinite(x[k].y) && std::isfinite(x[k].z)) ||
                     !std::isfinite(s2) || s2 > prm.max_speed_m_s * prm.max_speed_m_s;
    if (bad) {
      const std::string what =
          std::isfinite(s2) ? "speed " + std::to_string(std::sqrt(s2)) + " m/s exceeds " +
                                  "max_speed_m_s = " + std::to_string(prm.max_speed_m_s)
                            : std::string("position or velocity is not finite");
      x = s.x_frame;
      v = s.v_frame;
      s.hold_count.clear();  // the counts describe the discarded substeps
      return Status::numerical("cloth particle " + std::to_string(k) + ": " + what +
                               " (the solver diverged; state rolled back to before the step)");
    }
    vmax2 = std::max(vmax2, s2);
    const glm::vec3 dx = x[k] - s.x_frame[k];
    step_max2 = std::max(step_max2, glm::dot(dx, dx));
  }
  for (std::size_t k = 0; k < n; ++k) inst.m_pin_moving[k] = 0;
  // The body has arrived where updateBodyPositions put it: a further step without an update
  // holds it there instead of sweeping the same motion again.
  if (body) std::copy(inst.m_body_now.begin(), inst.m_body_now.end(), inst.m_body_prev.begin());
  inst.m_stats.max_speed_m_s = std::sqrt(vmax2);
  inst.m_stats.body_contacts = contacts;
  inst.m_stats.body_candidates_reused = cache_reused;
  inst.m_stats.self_pairs = static_cast<int>(s.self_pairs.size());
  inst.m_stats.max_step_speed_m_s = std::sqrt(step_max2) / dt_s;
  inst.m_stats.asleep = false;
  // Sleeping: after sleep_steps quiet steps in a row the cloth is put to rest.
  if (prm.sleep_speed_m_s > 0.0f && inst.m_stats.max_step_speed_m_s < prm.sleep_speed_m_s) {
    if (++inst.m_quiet_steps >= prm.sleep_steps) {
      inst.m_asleep = true;
      std::fill(v.begin(), v.end(), glm::vec3(0.0f));
    }
  } else {
    inst.m_quiet_steps = 0;
  }
  return Status::ok();
}

}  // namespace figurine::cloth
