// Per-instance working memory of the solver (private): reused from step to step so that a step
// allocates nothing once the sizes are known.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <glm/ext/vector_int3.hpp>
#include <glm/vec3.hpp>

#include "cloth/constraints.hpp"
#include "cloth/instance.hpp"

namespace figurine::cloth {

struct Instance::Scratch {
  std::vector<glm::vec3> x_prev;            // positions at the start of the substep
  // Pre-stabilisation shifts of the substep start positions (self-collision, [UPP] §4.4),
  // applied to x_prev after the collider pass, and the particles that have one.
  std::vector<glm::vec3> prestab_shift;
  std::vector<std::uint32_t> prestab_touched;
  std::vector<std::uint8_t> prestab_flag;   // per particle: in prestab_touched
  std::vector<glm::vec3> x_frame;           // positions at the start of the step (for rollback)
  std::vector<glm::vec3> v_frame;           // velocities at the start of the step
  std::vector<glm::vec3> pin_start;         // pinned positions at the start of the step
  std::vector<glm::vec3> normals;           // cloth vertex normals at the start of the step
  // Body-triangle candidates per particle (CSR): cand_tris[first[p] .. first[p+1]) index
  // used_tris, the body triangles that are a candidate of some particle this step.
  std::vector<std::uint32_t> cand_first;
  std::vector<std::uint32_t> cand_tris;
  // Static body, per candidate: the particle's height above the triangle's plane and how far its
  // foot lies outside the triangle's edges, both at the start of the step (the narrow phase's
  // skip bounds).
  struct CandBound {
    float plane;
    float outside;
  };
  std::vector<CandBound> cand_bound;
  // Static body, per particle: the distance from x_step within which all its candidates' tests
  // are certain to change nothing (the smallest of the candidates' largest skip radius).
  std::vector<float> cand_skip;
  // Spatial hash scratch (counting sort into a table of cells).
  std::vector<std::uint32_t> cell_start;
  std::vector<std::uint32_t> cell_items;
  std::vector<std::uint32_t> item_cell;
  std::vector<std::uint32_t> cell_cursor;
  // What the hash holds: built for body version grid_version (a static body's hash is reused).
  std::uint64_t grid_version = 0;
  bool grid_static = false;
  std::size_t grid_tri_count = 0;
  float grid_inv_cell = 1.0f;
  std::uint32_t grid_table = 1;
  std::vector<std::uint32_t> grid_oversized;  // kept triangles spanning too many cells to file
  std::uint64_t grid_generation = 0;        // bumped at every hash build (and cache-key change)
  // Per-thread broad-phase scratch: visit stamps per kept triangle and the outputs of the
  // thread's particle range (joined in thread order).
  struct BodyCacheItem {
    std::uint32_t q;  // kept triangle
    float d0;         // its distance from the list's centre x0
    float p0;         // x0's height above its plane (−max: degenerate)
  };
  struct BodyThread {
    std::vector<std::uint32_t> mark;
    std::uint32_t stamp = 0;
    std::vector<std::uint32_t> cand;
    std::vector<CandBound> cand_bound;
    std::vector<BodyCacheItem> items;
    int reused = 0;
  };
  std::vector<BodyThread> body_threads;
  std::vector<std::uint32_t> cand_count;    // per particle: candidates this step
  // Static body: per particle a cached candidate list (CSR over cache_items) searched around
  // cache_x0 over cache_radius, valid while cache_gen equals grid_generation.
  std::vector<std::uint64_t> cache_gen;
  std::vector<glm::vec3> cache_x0;
  std::vector<glm::vec3> cache_lo, cache_hi;  // the box the list covers
  std::vector<float> cache_radius;
  std::vector<std::uint32_t> cache_first, cache_count;
  std::vector<BodyCacheItem> cache_items;
  float cache_offset = -1.0f, cache_depth = -1.0f;  // what the lists were made for
  std::vector<TriangleFrame> static_frames;  // per kept triangle of a static body's hash
  std::vector<float> local_speed;           // per particle |v| at the start of the step
  std::vector<float> local_reach;           // per particle: neighbourhood speed, then query margin
  std::vector<glm::vec3> query_lo, query_hi;  // per particle: body query box of this step
  // Body triangles near the cloth this step: index, swept box, farthest corner motion (metres).
  std::vector<std::uint32_t> body_tris;
  std::vector<glm::vec3> body_lo, body_hi;
  std::vector<float> body_motion;
  std::vector<std::uint32_t> used_of;       // per kept triangle: index in used_tris or ~0
  std::vector<std::uint32_t> used_tris;     // body triangle index per candidate triangle
  std::vector<glm::vec3> used_motion;       // mean corner motion per substep (metres)
  std::vector<TriangleFrame> sub_tris;      // candidate triangles at the current substep
  std::vector<TriangleFrame> frame0, frame1;  // ... at the start and the end of the step
  // Self-collision clusters (by rest position, built on the first step) and their swept bounds.
  std::vector<std::uint32_t> cluster_first;  // CSR over cluster_members
  std::vector<std::uint32_t> cluster_members;
  std::vector<std::uint32_t> cluster_tri_first, cluster_tris;  // triangles per cluster (CSR)
  std::vector<glm::ivec3> cluster_cell;      // rest-shape cell of each cluster
  std::vector<glm::vec3> cluster_lo, cluster_hi;    // union of the two boxes below
  std::vector<glm::vec3> cluster_plo, cluster_phi;  // swept boxes of the cluster's particles
  std::vector<glm::vec3> cluster_tlo, cluster_thi;  // swept boxes of the cluster's triangles
  std::vector<glm::vec3> particle_lo, particle_hi;  // per particle: swept box of this step
  std::vector<float> particle_reach;                // per particle: |v|·Δt of this step
  std::vector<glm::vec3> tri_lo, tri_hi, tri_v;     // per triangle: box and mean velocity
  std::vector<glm::vec3> tri_glo, tri_ghi;          // ... box grown by the largest pair reach
  std::vector<std::uint32_t> cluster_order;
  std::vector<glm::vec3> sweep_lo, sweep_hi;        // cluster_lo/hi in cluster_order
  // Self-collision candidate pairs of this step.
  struct SelfPair {
    std::uint32_t particle;
    std::uint32_t tri;
    float side;  // +1 / −1: the side of the triangle the particle started the step on
  };
  std::vector<SelfPair> self_pairs;
  std::vector<std::vector<SelfPair>> self_pairs_t;  // per thread, joined into self_pairs
  std::vector<std::uint64_t> seam_keys;     // sorted seam pairs (exempt from self-collision)
  std::vector<std::uint8_t> contact;        // per particle: touched a collider last substep
  // Constraints of each phase as structure of arrays, with this step's XPBD denominators.
  struct PhaseSoa {
    std::vector<std::uint32_t> i, j;
    std::vector<float> rest, inv_den;
  };
  PhaseSoa phase[kPhaseCount];
  // What the denominators were computed for: the inverse masses and α̃ per phase (NaN = never).
  std::vector<float> den_w;
  float den_alpha[kPhaseCount] = {std::numeric_limits<float>::quiet_NaN(),
                                  std::numeric_limits<float>::quiet_NaN(),
                                  std::numeric_limits<float>::quiet_NaN()};
  std::vector<float> stretch_rigid_inv_den;  // 1/(w_i + w_j) per stretch constraint
  // Per-substep strain limit: stretch constraints of each particle (CSR, built once) and the
  // heap of edges above the limit, keyed by the height of their higher end.
  std::vector<std::uint32_t> stretch_adj_first, stretch_adj;
  struct LimitItem {
    float height;
    std::uint32_t edge;
  };
  std::vector<LimitItem> limit_heap;
  // Per-particle hold (SimParams::hold_speed_m_s): predicted positions of the substep and the
  // consecutive quiet, supported substeps of each particle (saturating at hold_substeps).
  std::vector<glm::vec3> x_pred;
  std::vector<std::uint16_t> hold_count;
  std::vector<std::vector<float>> batch_tmp;  // per thread, 4 floats per constraint of a colour
};

}  // namespace figurine::cloth
