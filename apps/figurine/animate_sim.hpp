// The frame loop of `figurine animate` (and bench/animation): a figurine plays a clip while its
// garments, draped in the rest pose, are simulated on the moving body. Per frame: sample the clip
// (blended in from the rest pose when its first frame is far from it), local-to-model, skinning
// matrices, CPU linear blend skinning of the body, body collider update + cloth step per garment,
// and the solver-independent check (garment::MotionCheck). Then the result as an animated glTF.
// No engine dependency (so the ASan configuration, built without the engine, covers it); the
// rendered PNG frames are in animate_render.hpp.
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "avatar/animation.hpp"
#include "avatar/pool.hpp"
#include "core/status.hpp"
#include "garment/drape.hpp"
#include "garment/motion.hpp"
#include "garment_glue.hpp"

namespace figurine::app {

struct AnimatedFigurine;

/// What to animate.
struct AnimateRequest {
  std::filesystem::path figurine;      ///< figurine .glb (from `figurine build`, or a pool file)
  std::string clip;                    ///< generated clip name (idle, walk, turn, arms_raised) or a .bvh file
  std::vector<GarmentRequest> garments;
  float seconds = 2.0f;                ///< length of the result (0 < s <= 60)
  float fps = 30.0f;                   ///< frames per second (1..120)
  float edge_cm = 3.0f;                ///< garment mesh edge length
  int threads = 2;                     ///< cloth solver threads
  float blend_in_s = 0.3f;             ///< blend from the rest pose when the clip starts far from it
  /// Limb capsules (garment::LimbCapsule) round the forearms, hands and thumbs, fitted to the
  /// rest body (limbCapsules) and moved with their bones every frame. On the 5 cm walk they
  /// leave the tunnelling where it was (skirt 58 -> 57 vertex-frames) but keep the skirt's
  /// stretch at 2.2x instead of 3.3x (bench/README.md, animation).
  bool limb_capsules = true;
  /// Layering as `figurine drape`: garments draped by layer from the skin outwards, each outer
  /// one over the inner ones and, on the moving body, colliding with their shells too.
  bool layers = true;
  /// The moving body's collider: per garment a conservative proxy (garment/motion_proxy.hpp)
  /// with triangles of about this edge (cm, 0.5..20; drape()'s default is 3) of the body part the
  /// garment can reach over the clip (the body within 5 cm of the draped garment, carried
  /// through every pose the clip plays, and the triangles within 8 cm of it in any of them),
  /// rebuilt each frame from only the body vertices it rests on, so only those are skinned on
  /// the CPU. The solver's skin offset is lowered by the proxy's mean gap (as drape() does);
  /// garment::MotionCheck still checks against the whole skinned body at the fabric's offset.
  /// 0: no proxy (see collision_subset). 2 cm: on the walk at 3 and 4 cm some T-shirt sleeve
  /// cloth ended 6-26 mm inside the upper arm (motion_diag walk, 5 cm cloth; bench/README.md).
  float collision_proxy_edge_cm = 2.0f;
  /// With collision_proxy_edge_cm = 0: true, the exact triangles of that reachable part (only
  /// its vertices skinned); false, the whole skinned body.
  bool collision_subset = true;
  /// How each garment is simulated on the moving body (threads come from `threads`).
  garment::MotionOptions motion;
  /// Diagnostics: called after each frame k >= 1 of the clip, per garment g (order given), with
  /// the collider the solver met at the frame's end (positions, triangles; body or proxy first,
  /// then the shells). May be empty.
  std::function<void(int, std::size_t, std::span<const glm::vec3>, std::span<const std::uint32_t>)> observe_collider;
  /// Called after each frame k of the clip (0 .. frames - 1) is simulated and stored (its pose in
  /// poses[k], skinning[k], the garments in garment_frames[g][k]), with the animation so far: a
  /// caller renders frame k here while the next one is simulated (bench/animation's pipelined
  /// frame). During the loop the per-garment vectors are in draping order (by layer), not yet the
  /// order given. An error stops the simulation with it. May be empty.
  std::function<core::Status(int, const AnimatedFigurine&)> on_frame;
  /// Called with (stage, done, total): stage "drape NAME:SIZE" or "animate". May be empty.
  std::function<void(const std::string&, int, int)> progress;
};

/// Mean and worst wall time of one per-frame stage, milliseconds.
struct StageTime {
  double mean_ms = 0.0;
  double max_ms = 0.0;
  void add(double ms, int frames);
};

/// What the check found for one garment over the whole clip.
struct GarmentMotionFigures {
  std::string garment, size;
  float max_penetration_mm = 0.0f;  ///< deepest vertex inside the body over all frames
  int penetrating_vertex_frames = 0;  ///< vertices deeper than the skin offset, summed over frames
  int tunnelled_vertex_frames = 0;
  float max_edge_ratio = 1.0f;
  bool exploded = false;
  float skin_offset_mm = 0.0f;
  int vertex_frames = 0;            ///< garment vertices times checked frames
  int max_buried_triangles = 0;     ///< body triangles inside another body part (skinning overlap)
  int capsule_pushes = 0;           ///< particle-substeps a limb capsule stopped (pre-roll included)
  std::size_t collider_triangles = 0;     ///< body (or proxy) triangles the solver meets, shells excluded
  std::size_t collider_body_vertices = 0; ///< body vertices skinned per frame for that collider
  float collider_mean_gap_mm = 0.0f;      ///< proxy: the real body's mean distance behind it (mm)
  float solver_skin_offset_mm = 0.0f;     ///< skin offset the solver keeps above the collider
};

/// A limb capsule in the rest pose and the bone that carries it (posed by that bone's skinning
/// matrix K_b, so it follows the skinned body).
struct BoneCapsule {
  int bone = -1;
  garment::LimbCapsule rest;
};

/// The simulated animation.
struct AnimatedFigurine {
  std::filesystem::path figurine_path;
  avatar::Pool pool;
  garment::Body rest_body;
  std::string clip_name;
  float fps = 30.0f;
  int frames = 0;                    ///< frame k is at time k / fps, k = 0 .. frames - 1
  bool blended_in = false;           ///< the clip was blended in from the rest pose (pre-roll)
  float preroll_s = 0.0f;            ///< length of that pre-roll (blend + 0.25 s hold), not in the result
  std::vector<avatar::Transform> rest_pose;
  std::vector<std::vector<avatar::Transform>> poses;   ///< [frame][bone] local transforms
  std::vector<std::vector<glm::mat4>> skinning;        ///< [frame][joint] skinning matrices K_j
  glm::vec3 body_min{1e30f}, body_max{-1e30f};         ///< box of the skinned body over all frames
  std::vector<garment::DrapedGarment> draped;          ///< at rest
  std::vector<std::vector<std::vector<glm::vec3>>> garment_frames;  ///< [garment][frame][particle]
  std::vector<GarmentMotionFigures> figures;
  std::vector<BoneCapsule> capsules;                   ///< limb capsules used (empty: off)
  StageTime sampling, skinning_cpu, collider, cloth;   ///< per frame (cloth: all garments)
  /// Process CPU time per frame of those four stages together (all threads; on a loaded
  /// machine the wall times above include waits for the CPU, this does not).
  StageTime frame_cpu;
  /// Wall time of the last frame's test instrument (whole-body skinning for the check,
  /// garment::MotionCheck, the bounds, storing the frame): what a game would not run.
  double last_instrument_ms = 0.0;
};

/// Capsules fitted to the rest body round the core of the forearms, hands and thumbs:
/// for each of those bones, the rest vertices skinned mostly to it (weight >= 0.5), in the frame
/// of the bone's axis (head -> tail) and of the principal axes of their offsets across it (width
/// w, thickness k; 2 x 2 covariance eigenvectors). Half thickness h = 75th percentile of |r.k|,
/// half width the same of |r.w|; core radius 0.75 h. A flat part (the hand) gets parallel
/// capsules of radius h spread across its width at most a core radius apart (overlapping cores:
/// no slit between them), a round one one capsule; each spans the 5th-95th percentile of the
/// vertices along the axis, inset by h. Bones with fewer than 20 such vertices get none.
std::vector<BoneCapsule> limbCapsules(const avatar::Pool& pool, const garment::Body& rest_body);

/// The capsules posed by the skinning matrices K_j of a frame (one per bone).
void poseCapsules(std::span<const BoneCapsule> capsules, std::span<const glm::mat4> skinning,
                  std::vector<garment::LimbCapsule>& out);

/// Runs the whole simulation. Errors name the input (bad clip name, unreadable BVH, garment
/// that cannot be draped, cloth that explodes at frame k).
core::Result<AnimatedFigurine> simulateAnimation(const AnimateRequest& request);

/// Writes the animated glTF: the dressed figurine (body + garments skinned to the body's skeleton
/// as `figurine drape` writes them), the baked skeletal animation (one key per frame, linear) and,
/// per garment, one morph target per frame holding the simulated cloth in bind space (inverse of
/// the vertex's blended skinning matrix), switched by a STEP-interpolated weights channel.
core::Status writeAnimatedGltf(const AnimatedFigurine& anim, const std::filesystem::path& out);

/// The animation report as JSON text: {clip, fps, frames, seconds, blended_in, garments: [...],
/// timings_ms: {...}}.
std::string animationReportJson(const AnimatedFigurine& anim, double render_ms);

/// Welded output vertex order of a draped garment (what writeDressedGltf writes): for output
/// vertex o, the particle whose position it takes.
std::vector<std::uint32_t> weldedOutputParticles(const garment::DrapedGarment& g);

}  // namespace figurine::app
