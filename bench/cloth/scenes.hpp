// Scenes of bench_cloth (issue 6): a 2 m cloth of N×N particles, 200 g/m², at 1/60 s frames,
// either dropped 0.25 m onto a sphere of radius 0.5 m ("drape") or pinned at two adjacent corners
// ("hang"). Each solver runs the same scene through the ClothRun interface; the metrics are
// computed here from the particle positions alone, independently of the solver.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace figurine::bench {

inline constexpr float kClothSize_m = 2.0f;
inline constexpr float kDensity_kg_m2 = 0.2f;
inline constexpr float kSphereRadius_m = 0.5f;
inline constexpr float kDropGap_m = 0.25f;         // sphere top to cloth
inline constexpr float kFrame_s = 1.0f / 60.0f;
inline constexpr int kFrames = 300;                // 5 s
inline constexpr float kRestSpeed_m_s = 0.05f;

enum class SceneKind { kDrape, kHang };

struct SceneSpec {
  std::string name;  // drape64, ...
  SceneKind kind = SceneKind::kDrape;
  int n = 64;        // particles per side
  /// Drape only: the sphere reaches our solver as a 41,184-triangle body mesh (lat-long, the size
  /// of a skinned figurine), re-sent every frame with updateBodyPositions as a skinned body would
  /// be, instead of as an analytic sphere collider. Figurine only (no Bullet row).
  bool body_mesh = false;
  /// Body-mesh scenes only: the sphere "breathes" (radius 0.500 → 0.505 m and back, 0.5 Hz), so
  /// every frame brings new positions, as from a skinned figurine in motion.
  bool body_moves = false;
  /// The cloth's start grid is turned by this angle about the vertical axis through the sphere's
  /// centre (radians; `bench_cloth --rotations K`): the same drop, other rounding, to show how
  /// chaotic the time to rest is.
  float rotation_rad = 0.0f;
};

/// The lat-long sphere of the body-mesh scenes: `stacks` × `slices` quads split in two, the poles
/// as fans; counter-clockwise seen from outside (front out).
void sphereBodyMesh(float radius_m, int stacks, int slices, std::vector<glm::vec3>& positions,
                    std::vector<unsigned>& indices);

std::vector<SceneSpec> allScenes();

/// Initial particle positions: row-major N×N grid in the plane y = height, index r*N + c.
std::vector<glm::vec3> initialGrid(const SceneSpec& scene);
/// Height of the cloth at the start and the sphere centre (origin).
float startHeight_m(const SceneSpec& scene);
/// The two pinned corners of the hang scene (indices).
std::vector<unsigned> hangPins(const SceneSpec& scene);

/// One solver running one scene.
class ClothRun {
 public:
  virtual ~ClothRun() = default;
  /// Advances one frame; false when the solver reported a failure.
  virtual bool stepFrame() = 0;
  /// Current positions in the grid's particle order.
  virtual std::span<const glm::vec3> positions() = 0;
};

/// What bench_cloth reports per scene and solver.
struct SceneResult {
  std::string scene, solver;
  int particles = 0;
  double ms_per_frame = 0, ms_per_frame_p95 = 0;  // wall clock
  double cpu_ms_per_frame = 0;                     // process CPU time (all threads)
  // Frames in which some particle moved (a sleeping solver's frames move nothing) and the CPU
  // time per such frame: the cost while the cloth is in motion, free of the resting tail.
  int active_frames = 0;
  double cpu_ms_per_active_frame = 0;
  double max_edge_ratio = 0, mean_strain = 0;
  // Where and when the largest edge ratio occurred: frame (0-based), the edge's first particle
  // (grid index row * N + col) and the largest ratio of the last frame (the steady state, when
  // the cloth has come to rest).
  int max_edge_ratio_frame = -1;
  int max_edge_ratio_particle = -1;
  double last_frame_max_edge_ratio = 0;
  /// Mean particle height of the last frame (m): where a drape comes to rest; a cloth held off
  /// its equilibrium rests higher (more potential energy) than one that settled.
  double final_mean_y_m = 0;
  std::optional<int> penetrating;           // empty for scenes without a sphere
  std::optional<double> max_penetration_mm;
  std::optional<int> frames_to_rest;        // empty when never at rest
  bool failed = false;                      // the solver reported a failure or produced NaN
  int threads = 1;
  double rotation_rad = 0;
};

/// Runs `frames` frames of `run` on `scene` and measures it (timing of stepFrame only).
SceneResult measure(const SceneSpec& scene, const std::string& solver, ClothRun& run,
                    int frames = kFrames);

/// Our solver (threads 1 or 2). `allow_sleep` = false turns sleeping off (SimParams::
/// sleep_speed_m_s = 0), so that every frame is a full solver step (the Google Benchmark timings).
std::unique_ptr<ClothRun> makeFigurineRun(const SceneSpec& scene, int threads,
                                          bool allow_sleep = true);
/// Bullet soft body (btSoftRigidDynamicsWorld); settings in bullet_scenes.cpp.
std::unique_ptr<ClothRun> makeBulletRun(const SceneSpec& scene);
/// One line describing the Bullet settings used (for the report).
std::string bulletSettings();

}  // namespace figurine::bench
