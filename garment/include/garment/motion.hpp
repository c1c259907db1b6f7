// Garments on a moving body: a garment draped at rest keeps being simulated while the body moves
// (the caller poses and skins the body; garment knows nothing of skeletons or clips), and a
// solver-independent check of every frame (penetration, tunnelling through a limb, explosion).
//
// Per frame the caller passes the skinned body positions (same vertex order and triangles as the
// rest body the garment was draped on). GarmentMotion splits the frame into cloth steps of at most
// MotionOptions::max_step_s, moves the body collider linearly between the last and the new
// positions across those steps (Instance::updateBodyPositions; inside a step the solver sweeps
// every body triangle over the substeps, so a fast limb cannot jump over a particle), then steps.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "cloth/fabric.hpp"
#include "core/status.hpp"
#include "garment/drape.hpp"
#include "garment/pattern.hpp"

namespace figurine::garment {

/// How a garment is simulated on a moving body.
struct MotionOptions {
  /// Longest cloth step (s, 0.001..0.05): a frame longer than this is split into equal steps
  /// with the body interpolated linearly between frames. 1/60 s is the solver's shipped frame.
  float max_step_s = 1.0f / 60.0f;
  int substeps = 10;              ///< solver substeps per cloth step (1..256)
  int threads = 1;                ///< solver threads (1..16)
  /// Velocity damping (1/s, 0..100). Lower than the drape's 6/s so garments swing with the body.
  float damping_per_s = 4.0f;
  /// Body vertices push cloth triangles (cloth::MotionContact): a hand or a forearm smaller than
  /// the particle spacing cannot slip through the cloth between particles.
  bool body_point_contacts = false;
  /// Where that pass runs: inside the solver's substep loop (a cloth::SubstepHook, right after
  /// the particle-triangle collider pass, with the body interpolated to each substep's time), so
  /// both contact kinds are resolved together; or, with false, once after each cloth step (the
  /// first version: it pushed cloth caught between a swinging hand and the hip into the hip,
  /// which the solver only got back one step later).
  bool body_point_contacts_per_substep = true;
  /// The body vertices that take part in that pass (each below the body's vertex count; empty =
  /// every vertex). Thin, fast parts (hands, fingers, forearms) are what slips between particles;
  /// big convex parts (thighs, hips) are kept out by the particle-triangle contacts, and pushing
  /// the cloth with their vertices as well drives it into the neighbouring part (bench/README.md,
  /// animation).
  std::vector<std::uint32_t> body_point_vertices;
  /// Per-substep pass only: a particle the body points pushed into another (thick) body part,
  /// cloth pinched between a hand and the hip, goes back onto that part's surface at the skin
  /// offset (the hand then overlaps the cloth rather than the cloth the hip).
  bool body_point_pinch_guard = true;
  /// Contact thickness of that pass (metres, 0..0.02; see cloth::MotionContactOptions).
  float body_point_thickness_m = 0.0015f;
  /// Cloth pinched between two body parts (the upper arm pressed onto the torso, the thighs):
  /// where two opposing body surfaces are closer than twice the skin offset, no position keeps
  /// the cloth at the offset from both, and the solver's collider pass, which projects a particle
  /// onto one triangle after the other, leaves it wherever the last one put it: up to the offset
  /// inside the other part. With this on, a pass inside every substep (after the collider pass)
  /// puts such a particle at the offset from both surfaces when there is room, else midway
  /// between them (outside both while they do not overlap).
  bool resolve_pinches = true;
  /// The waistband of pelvis and leg garments (the DrapedGarment::anchors on pelvis and leg
  /// panels, which drape() pinned round the waist) is pinned to the moving body, as an elastic
  /// waistband grips the waist: each band particle rides on the body triangle it was closest to
  /// at rest, at its rest height above it. Off: the garment hangs on friction alone (shorts slid
  /// down to the shins). Shoulder-seam anchors stay free: pinned to the skin at the shoulder
  /// joint they held the T-shirt inside the upper arm when the arm swung in (the turn: 11.8 mm).
  bool pin_waistband = true;
  /// Skin offset the solver keeps the cloth above the collider (metres, 0..0.05); 0: the fabric's
  /// (fabricSimParams). A conservative proxy collider (garment/motion_proxy.hpp) stands off the
  /// real body by its own gap, so the caller lowers the offset by it, as drape() does.
  float skin_offset_m = 0.0f;

  /// Checks every field; the message names the field, the value and the rule.
  core::Status validate() const;
};

/// A capsule round the core of a limb (forearm, hand, thumb, upper arm), moved with the skeleton
/// by the caller and passed to every GarmentMotion::advance() at the frame's end. The body mesh
/// keeps the cloth off the limb's surface; the capsule stops what that discrete per-substep
/// projection cannot: a particle carried into a thin part past its middle, which the nearest-
/// triangle push then ejects through the far side. Swept per substep: the particle's start is
/// taken relative to the capsule's motion over the substep (its translation at the closest axis
/// point), and a particle whose path from there crosses the core, or ends in it, is put back on
/// the side it came from, radius_m plus the skin offset from the axis.
struct LimbCapsule {
  glm::vec3 a{0.0f};            ///< axis end points (metres, finite)
  glm::vec3 b{0.0f};
  float core_radius_m = 0.0f;   ///< no particle path crosses within this of the axis (> 0)
  float radius_m = 0.0f;        ///< the limb's surface round the axis (>= core_radius_m, <= 0.2)
};

/// Timings of the last advance() (milliseconds of wall time).
struct MotionTimings {
  double collider_ms = 0.0;  ///< interpolating the body and Instance::updateBodyPositions
  double cloth_ms = 0.0;     ///< Solver::step (includes the solver's per-step body hash rebuild)
  double contact_ms = 0.0;   ///< body vertices against cloth triangles (cloth::MotionContact; per
                             ///< substep: the points' selection and normals, the pass itself runs
                             ///< inside cloth_ms)
  double pinch_ms = 0.0;     ///< selecting the particles of the pinch pass (the pass itself runs
                             ///< inside cloth_ms) and moving the anchors with the body
  int pinched = 0;           ///< particle-substeps the pinch pass moved (resolve_pinches)
  int capsule_pushes = 0;    ///< particle-substeps a limb capsule stopped (LimbCapsule)
  int crossings = 0;         ///< body vertices that passed through a cloth triangle (then pushed)
  int proximity = 0;         ///< body vertices that ended within the contact thickness
  int steps = 0;             ///< cloth steps taken
};

/// One garment simulated on a moving body. Move-only.
class GarmentMotion {
 public:
  /// Starts from `draped` (positions as draped on `rest_body`): the same fabric, the welded seam
  /// pairs held by rigid zero-length seams, the fabric parameters of `pattern` (as drape() uses
  /// them) with gravity, and `rest_body` as the collider. Fails on bad options, a body without
  /// triangles or indices out of range, or a draped garment that does not match its fabric.
  static core::Result<GarmentMotion> create(const DrapedGarment& draped, const Pattern& pattern,
                                            const Body& rest_body, const MotionOptions& options = {});

  GarmentMotion(GarmentMotion&&) noexcept;
  GarmentMotion& operator=(GarmentMotion&&) noexcept;
  ~GarmentMotion();

  /// Advances by `dt_s` (0 < dt_s <= 1 s) while the body moves from its last positions to
  /// `body_positions_m` (one finite position per rest body vertex). No allocation. Fails
  /// (kInvalidArgument) on a wrong size, a non-finite position or a bad dt_s, and (kNumerical,
  /// naming the particle) when the cloth explodes; the garment then keeps its state before the
  /// failing cloth step.
  core::Status advance(std::span<const glm::vec3> body_positions_m, float dt_s);
  /// The same with limb capsules at the frame's end (see LimbCapsule), interpolated linearly
  /// from those of the previous advance() over the cloth steps and substeps (the first call, or
  /// a call with a different count, starts them where they are). Empty: no capsules. Also fails
  /// (kInvalidArgument, naming the capsule) on a non-finite end point or a bad radius.
  core::Status advance(std::span<const glm::vec3> body_positions_m, float dt_s,
                       std::span<const LimbCapsule> limb_capsules);

  /// Particle positions, one per garment mesh vertex (unwelded order, as DrapedGarment).
  std::span<const glm::vec3> positions() const;
  /// The body positions of the last advance() (the rest body before the first).
  std::span<const glm::vec3> bodyPositions() const;
  /// Skin offset the solver keeps the cloth above the body (metres).
  float skinOffsetM() const;
  const MotionTimings& lastTimings() const;

 private:
  GarmentMotion();
  struct State;
  std::unique_ptr<State> m;
};

/// What MotionCheck looks for.
struct MotionCheckOptions {
  /// A garment vertex deeper inside the body than this counts as penetrating (metres, >= 0):
  /// the solver's skin offset (cloth kept this far outside) is the natural bound.
  float allowed_depth_m = 0.003f;
  /// Garment vertices farther than this from the body get no anchor and no tunnelling test
  /// (metres, 0.01..1).
  float anchor_search_m = 0.2f;
  /// Stretch beyond this ratio of an edge's rest length counts as an explosion (> 1).
  float max_edge_ratio = 3.0f;
  /// A tunnelling path must run inside the body for more than this (metres, 0..0.1): thinner
  /// stretches are two body surfaces pressed together, not a limb (the thinnest, a wrist, is 4 cm).
  float tunnel_min_thickness_m = 0.005f;
  /// ... and its middle must lie deeper inside than this (metres, 0..0.05): a vertex that slid
  /// round a curved body part between two frames (cloth sliding on a swinging thigh) has a
  /// straight path that cuts a shallow chord under the surface without passing through anything;
  /// a path through the thinnest part a garment meets, a finger (~1 cm), is ~5 mm deep in its
  /// middle, through a wrist (~4 cm) ~2 cm.
  float tunnel_min_depth_m = 0.004f;
  /// ... and that middle must lie nearer the body part's core than its surface: its depth is at
  /// least this fraction (0..1) of the part's half-thickness there (depth d to the nearest
  /// surface, plus the distance e on through the part to its far surface: ratio 2d / (d + e)).
  /// Cloth sliding by an angle θ round a round limb between two frames cuts a chord of ratio
  /// 1 − cos(θ/2) (0.5 at 120 degrees); a pass through the limb near its axis approaches 1.
  /// 0 turns this test off.
  float tunnel_min_depth_fraction = 0.5f;
  /// Skinning can make two body parts overlap (armpit, groin); with this on, garment vertices
  /// inside the body at such a buried surface, and paths entering or leaving through one, are not
  /// counted (FrameCheck::buried_triangles says how much of the body overlaps).
  bool ignore_self_intersections = true;

  core::Status validate() const;
};

/// The check of one frame.
struct FrameCheck {
  float max_penetration_m = 0.0f;  ///< deepest garment vertex inside the body (0 if none)
  int penetrating = 0;             ///< vertices deeper than allowed_depth_m
  /// Vertices whose straight path from their anchor (the closest body point of the previous
  /// frame, carried along with the body) to their new position enters and leaves the body, inside
  /// for more than tunnel_min_thickness_m and deeper than tunnel_min_depth_m (and than
  /// tunnel_min_depth_fraction of the part's half-thickness) in the middle of that stretch: the vertex went through a body part (e.g. an arm).
  int tunnelled = 0;
  float max_edge_ratio = 1.0f;     ///< longest stretch edge / its rest length
  /// Body triangles found inside another part of the body, among those the check looked at (the
  /// closest triangle of each vertex inside the body, the ends of each tunnel candidate's inside
  /// stretches): buried status is decided on demand.
  int buried_triangles = 0;
  bool finite = true;              ///< every garment position finite
  bool exploded = false;           ///< !finite or max_edge_ratio above the option's bound

  std::vector<std::uint32_t> penetrating_vertices;  ///< which (garment vertex indices)
  std::vector<std::uint32_t> tunnelled_vertices;    ///< which

  bool ok() const { return penetrating == 0 && tunnelled == 0 && !exploded; }
};

/// Solver-independent checks of a garment against a moving body, frame by frame. Penetration is
/// signedDistanceToBody() on the posed body (exact closest triangle, Ericson 2005 §5.1.5);
/// tunnelling is a crossing test: a segment from just outside the surface that enters the body
/// and leaves it again passed through a body part (a closed surface separates inside from outside,
/// Jordan-Brouwer), found by Möller & Trumbore 1997 segment-triangle tests over a uniform grid.
class MotionCheck {
 public:
  /// `triangles` index the body positions given to every call (counter-clockwise from outside);
  /// `fabric` (may be null) supplies the stretch edges for the explosion test.
  static core::Result<MotionCheck> create(std::vector<std::uint32_t> triangles,
                                          std::shared_ptr<const cloth::Fabric> fabric,
                                          const MotionCheckOptions& options = {});

  /// Anchors every garment vertex on the body (no check). Call once before the first check().
  core::Status begin(std::span<const glm::vec3> body_positions_m,
                     std::span<const glm::vec3> garment_positions_m);
  /// Checks one frame against the anchors of the previous one, then re-anchors.
  core::Result<FrameCheck> check(std::span<const glm::vec3> body_positions_m,
                                 std::span<const glm::vec3> garment_positions_m);

 private:
  MotionCheck() = default;
  core::Status validateInput(std::span<const glm::vec3> body, std::span<const glm::vec3> garment) const;
  void buildGrid(std::span<const glm::vec3> body);
  void anchor(std::span<const glm::vec3> body, std::span<const glm::vec3> garment);
  int passes(std::span<const glm::vec3> body, const glm::vec3& a, const glm::vec3& b, float min_inside_m);
  float insideDepth(std::span<const glm::vec3> body, const glm::vec3& p, glm::vec3* q_out = nullptr);
  float rayExit(std::span<const glm::vec3> body, const glm::vec3& o, const glm::vec3& dir, float max_m);
  bool deepInside(std::span<const glm::vec3> body, const glm::vec3& m);
  std::uint32_t closest(std::span<const glm::vec3> body, const glm::vec3& p, float radius_m, std::uint32_t skip,
                        glm::vec3& q_out);
  glm::vec3 triangleNormal(std::span<const glm::vec3> body, std::uint32_t t) const;
  void findBuried(std::span<const glm::vec3> body);
  bool isBuried(std::span<const glm::vec3> body, std::uint32_t t);

  std::vector<std::uint32_t> m_triangles;
  std::shared_ptr<const cloth::Fabric> m_fabric;
  MotionCheckOptions m_options;
  std::uint32_t m_vertex_count = 0;
  // Uniform grid over the body triangles (CSR: cell -> triangle ids), rebuilt per frame.
  glm::vec3 m_grid_min{0.0f};
  float m_cell_m = 0.03f;
  int m_nx = 0, m_ny = 0, m_nz = 0;
  std::vector<std::uint32_t> m_cell_start, m_cell_tris, m_cursor;
  std::vector<std::uint32_t> m_stamp;  // per triangle: last query that tested it
  std::uint32_t m_query = 0;
  // Anchor per garment vertex: triangle (or UINT32_MAX for none) and barycentrics.
  std::vector<std::uint32_t> m_anchor_tri;
  std::vector<glm::vec3> m_anchor_bary;
  struct Hit {
    float t;
    std::uint32_t tri;
  };
  std::vector<Hit> m_hits;
  std::vector<std::uint8_t> m_buried;
  int m_buried_count = 0;
};

}  // namespace figurine::garment
