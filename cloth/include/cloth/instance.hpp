// Instance: one simulated piece of cloth — particles (positions, velocities, pins), the colliders
// it meets (a moving body triangle mesh, spheres, capsules), extra constraints (seams,
// attachments) and the simulation parameters. A Solver steps it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "cloth/fabric.hpp"
#include "core/status.hpp"

namespace figurine::cloth {

/// A sphere collider (metres).
struct Sphere {
  glm::vec3 center{0.0f};
  float radius_m = 0.0f;
};

/// A capsule collider: the segment [a, b] swept by radius_m (metres).
struct Capsule {
  glm::vec3 a{0.0f};
  glm::vec3 b{0.0f};
  float radius_m = 0.0f;
};

/// Simulation parameters. The defaults are the shipped, tested values: stable at 1/60 s frames
/// for fabrics of 100-400 g/m² at 1-5 cm particle spacing.
struct SimParams {
  glm::vec3 gravity_m_s2{0.0f, -9.81f, 0.0f};
  /// Substeps per step() call, 1..256 ([Small]: many substeps with one iteration each).
  int substeps = 10;
  /// XPBD compliance per phase (m/N, ≥ 0; 0 = rigid): stretch, shear, bend.
  float stretch_compliance = 0.0f;
  float shear_compliance = 1e-5f;
  float bend_compliance = 2e-2f;
  /// Long-range attachments to pinned particles ([LRA]); slack allowed over the rest distance
  /// (fraction, 0..1).
  bool tethers = true;
  float tether_slack = 0.02f;
  /// Rigid stretch-only sweeps in the last substep of each step (strain limiting, Provot 1995),
  /// 0..16.
  int strain_limit_iterations = 2;
  /// Per-substep strain limit on the stretch edges (largest len/rest − 1 kept after each
  /// substep's stretch phase, 0..1; 0 = off): every stretch edge found longer than
  /// (1 + max_stretch) · rest is shortened to that length by moving the particle lower along
  /// gravity towards the higher one (the higher one carries the lower: shock propagation), edges
  /// taken from the highest down so one pass straightens a whole hanging chain. Pinned particles
  /// are always the higher end; without gravity both ends move by their inverse masses. In the
  /// last substep of a step in which self-collision found pairs, the limit runs a second time
  /// after the self-collision pass, whose pushes would otherwise leave hem edges of a fold
  /// 1.3-1.5× long at the end of the step.
  /// Off by default: on the 128² drape, 0.08 holds the largest edge ratio at 1.09-1.10 over 6
  /// rotated drops (1.14-1.33 without), but costs +20 % per moving frame (bench/README.md);
  /// a limit far below the XPBD residual (0.05 against 0.32, or 0.06 on the 128² drape) fights
  /// the stretch sweep and swings the cloth.
  float max_stretch = 0.0f;
  /// Linear velocity damping (1/s, ≥ 0): v ← v · max(0, 1 − damping·Δt) each substep. Lumps
  /// the fabric's internal friction and the viscous part of air resistance; 3/s settles a draped
  /// 2 m cloth in about 3-4 s and slows a free fall of 0.25 m by under 10 %.
  float damping_per_s = 3.0f;
  /// Rest damping (1/s, ≥ 0) below a speed (m/s, > 0): a particle slower than rest_speed_m_s is
  /// damped by a further rest_damping_per_s · (1 − |v| / rest_speed_m_s), fading in linearly as it
  /// slows (a velocity-dependent "sleep damping", as the sleeping / stabilisation thresholds of
  /// rigid-body engines: PhysX's sleep threshold, Bullet's linear sleeping threshold). Free fall,
  /// swinging and sliding above that speed are untouched; slow creep of folds and of cloth on a
  /// faceted body dies out instead of lasting seconds. 0 turns it off.
  float rest_damping_per_s = 30.0f;
  float rest_speed_m_s = 0.1f;
  /// Per-particle hold (a static-friction-like lock in the integrator, the per-body
  /// deactivation of Bullet / PhysX brought down to one particle), m/s, 0..1; 0 = off (the
  /// default). A particle whose displacement over each of hold_substeps consecutive substeps
  /// stayed below hold_speed_m_s · h while its constraints and contacts held it against gravity
  /// (their correction of its predicted position at least half of |g| h²) keeps its position of
  /// the substep's start, with zero velocity, until a constraint or contact moves it further.
  /// An unsupported particle is never held (free fall moves it |g| h² per substep, with no
  /// correction). Without gravity it is off, and so it is in a step whose body moves or with a
  /// substep hook (a move smaller than the release distance would be undone); spheres and
  /// capsules moved by setSpheres/setCapsules are not detected, so a particle they push by less
  /// than hold_speed_m_s · h per substep may end that far inside them. A held particle is let go when its displacement
  /// over a substep from rest exceeds hold_release_m_s2 · h², i.e. when the net acceleration of
  /// gravity, constraints and contacts on it exceeds hold_release_m_s2 (m/s², ≥ 0; 0 = let go
  /// only at the capture threshold hold_speed_m_s · h): as static friction, it holds a particle
  /// only near an equilibrium (a flap held off its rest by a distance A with the pendulum
  /// frequency ω is let go once ω² A exceeds it), like the bending hysteresis of real fabric.
  float hold_speed_m_s = 0.0f;
  int hold_substeps = 10;
  float hold_release_m_s2 = 0.0f;
  /// Air drag coefficient (≥ 0, dimensionless C_d) along the cloth normal:
  /// a = −(½ ρ_air C_d / areal density) (v·n)|v·n| n, ρ_air = 1.2 kg/m³.
  float drag_coefficient = 0.8f;
  /// Skin offset: how far above colliders the cloth stays (metres, 0..0.05).
  float skin_offset_m = 0.003f;
  /// Friction coefficients against colliders ([UPP] eq. 24), 0..2, dynamic ≤ static.
  float static_friction = 0.5f;
  float dynamic_friction = 0.4f;
  /// Deepest a particle may be found behind a body triangle and still be pushed out (metres, > 0).
  float max_body_depth_m = 0.05f;
  /// Particle-particle self-collision: particles closer than self_thickness_m are pushed apart,
  /// except pairs closer than that at rest. 0 = automatic: half the mean stretch rest length.
  bool self_collision = true;
  float self_thickness_m = 0.0f;
  /// Explosion detection: a particle faster than this (m/s) fails the step, > 0.
  float max_speed_m_s = 100.0f;
  /// Sleeping (deactivation, as PhysX / Bullet / NvCloth put resting bodies to sleep): once the
  /// fastest particle's speed over a step (StepStats::max_step_speed_m_s) has stayed below
  /// sleep_speed_m_s for sleep_steps consecutive steps, the
  /// instance sleeps: velocities are zeroed and step() returns at once, leaving the cloth where
  /// it rests, until anything that could move it changes (new positions, velocities, pins,
  /// parameters, colliders, a moving body, seams, attachments, reset). 0 m/s = never sleep.
  float sleep_speed_m_s = 0.03f;
  int sleep_steps = 30;

  /// Checks every field; the message names the field, its value and the rule.
  core::Status validate() const;
};

/// What the last step() did (for diagnostics and rest detection).
struct StepStats {
  float max_speed_m_s = 0.0f;     ///< fastest particle after the step (its last substep's velocity)
  /// Fastest particle over the whole step: max |x_end − x_start| / Δt (what an observer sees
  /// frame to frame; the sleep test uses it, free of the last substep's correction jitter).
  float max_step_speed_m_s = 0.0f;
  int body_contacts = 0;          ///< particles touching a collider in the last substep
  /// Particles whose cached body-triangle candidates were reused this step (static body; see
  /// SolverOptions::reuse_body_candidates); the others were searched afresh.
  int body_candidates_reused = 0;
  int self_pairs = 0;             ///< self-collision candidate pairs of the step
  bool asleep = false;            ///< the instance slept through the step (see SimParams)
};

class Instance;

/// Per-substep hook: user code run inside Solver::step() once per substep, e.g. a contact push of
/// body vertices against cloth triangles (cloth::MotionContact) that must act at the substep's
/// resolution rather than once per frame. Arguments: the instance being stepped, the substep
/// index (0 .. substeps−1), the substep count of the step, and the fractions t0 < t1 of the step
/// (in [0, 1]) at which the substep starts and ends (a body that moves over the step is at
/// lerp(previous, current, t1) at the end of the substep).
///
/// Where it runs, within each substep ([Small] Algorithm 1): predict → constraint projections
/// (bend, shear, stretch, strain-limiting sweeps in the last substep, tethers, seams,
/// attachments) → self-collision → sphere / capsule / body collider pass (with friction) → the
/// self-collision pre-stabilisation shifts of the substep start positions → **the hook** →
/// velocities from positions, v = (x − x_start) / h, and damping. So a particle the hook moves
/// stays where the hook put it at the end of the substep, and its velocity includes the move (as
/// for a collider push); the next substep starts from there.
///
/// Inside the hook, read and write through the Instance accessors: substepPositions() (positions
/// at the end of the substep, writable), substepStartPositions() (at its start),
/// inverseMasses() (0 = pinned: leave those alone). The hook must not call any other mutating
/// Instance function (setPositions, setBodyMesh, ...) nor step the instance. It runs on the
/// thread that called step(), serially, so results stay deterministic for any thread count if
/// the hook is. Non-finite positions it writes fail the step like any divergence (rolled back).
/// A sleeping instance skips its steps, and with them the hook: call wake() when what the hook
/// acts on changes. Unset (the default), it costs one branch per substep.
using SubstepHook =
    std::function<void(Instance& instance, int substep, int substeps, float t0, float t1)>;

/// One simulated cloth.
class Instance {
 public:
  /// Creates an instance at `initial_positions` (one per fabric particle; empty = rest shape).
  static core::Result<Instance> create(std::shared_ptr<const Fabric> fabric,
                                       std::span<const glm::vec3> initial_positions = {});

  Instance(Instance&&) noexcept;
  Instance& operator=(Instance&&) noexcept;
  ~Instance();

  const Fabric& fabric() const { return *m_fabric; }
  std::size_t particleCount() const { return m_x.size(); }
  std::span<const glm::vec3> positions() const { return m_x; }
  std::span<const glm::vec3> velocities() const { return m_v; }
  /// Inverse masses (1/kg); 0 for pinned particles.
  std::span<const float> inverseMasses() const { return m_w; }

  /// Replaces all positions (finite, one per particle); velocities are kept.
  core::Status setPositions(std::span<const glm::vec3> positions);
  /// Replaces all velocities (finite, m/s).
  core::Status setVelocities(std::span<const glm::vec3> velocities_m_s);

  /// Pins (inverse mass 0) exactly the listed particles; rebuilds tethers.
  core::Status setPinned(std::span<const std::uint32_t> particles);
  /// Moves a pinned particle kinematically (it reaches `position` at the end of the next step).
  core::Status movePinned(std::uint32_t particle, const glm::vec3& position);

  /// Sets the parameters after validating them (on failure the old ones stay).
  core::Status setParams(const SimParams& params);
  const SimParams& params() const { return m_params; }

  /// Sets the body triangle mesh (topology and positions). Triangles are one-sided: the body is
  /// on the back of each counter-clockwise triangle. Pass empty spans to remove the body.
  core::Status setBodyMesh(std::span<const glm::vec3> positions_m,
                           std::span<const std::uint32_t> indices);
  /// Moves the body for the next step (a skinned body: same topology, new positions; one call
  /// per frame, then one step): the current positions become the previous ones, and within the
  /// step's substeps the solver interpolates each vertex linearly from the previous to these
  /// positions and sweeps the triangles along (continuous collision, friction relative to the
  /// body's motion). After the step the body rests at these positions until the next update.
  /// Cost: the body's spatial hash is rebuilt for the triangles near the cloth; passing the same
  /// positions as before keeps the body static and the hash is reused.
  core::Status updateBodyPositions(std::span<const glm::vec3> positions_m);
  /// Puts the body at new positions without sweeping from the old ones (a cut or a jump in an
  /// animation, where no motion in between happened). Same checks as updateBodyPositions.
  core::Status teleportBodyPositions(std::span<const glm::vec3> positions_m);
  /// Sets the sphere / capsule colliders (they are static over a step).
  core::Status setSpheres(std::span<const Sphere> spheres);
  core::Status setCapsules(std::span<const Capsule> capsules);

  /// Adds a seam: particles i and j are pulled to `target_length_m` (XPBD, compliance in m/N).
  /// Seam pairs are exempt from self-collision. Returns the seam's index.
  core::Result<std::uint32_t> addSeam(std::uint32_t i, std::uint32_t j, float target_length_m,
                                      float compliance = 0.0f);
  /// Changes a seam's target length (seams are shrunk over time, then welded by the caller).
  core::Status setSeamLength(std::uint32_t seam, float target_length_m);
  /// Adds an attachment of particle i to a world point (XPBD, compliance m/N). Returns its index.
  core::Result<std::uint32_t> addAttachment(std::uint32_t i, const glm::vec3& target_m,
                                            float compliance = 0.0f);
  /// Moves an attachment's target point.
  core::Status setAttachmentTarget(std::uint32_t attachment, const glm::vec3& target_m);

  /// Sets (or, with an empty function, removes) the per-substep hook (see SubstepHook); wakes
  /// the instance.
  void setSubstepHook(SubstepHook hook);
  bool hasSubstepHook() const { return static_cast<bool>(m_substep_hook); }
  /// Positions at the end of the current substep, writable: for a SubstepHook only (elsewhere use
  /// setPositions, which also wakes a sleeping instance).
  std::span<glm::vec3> substepPositions() { return m_x; }
  /// Positions at the start of the current substep (for a SubstepHook: the particle's path over
  /// the substep runs from here to substepPositions()). Empty before the first step.
  std::span<const glm::vec3> substepStartPositions() const;

  /// Back to the initial positions, zero velocities (after a numerical failure, for example).
  void reset();

  /// Stats of the last successful step.
  const StepStats& lastStats() const { return m_stats; }
  /// Whether the instance is asleep (SimParams::sleep_speed_m_s); any change that could move
  /// the cloth wakes it, and so does wake().
  bool asleep() const { return m_asleep; }
  void wake() {
    m_asleep = false;
    m_quiet_steps = 0;
  }

  /// The solver's working memory for this instance (opaque; defined in cloth/src).
  struct Scratch;

 private:
  friend class Solver;
  Instance() = default;
  void rebuildTethers();

  std::shared_ptr<const Fabric> m_fabric;
  SimParams m_params;
  std::vector<glm::vec3> m_x, m_v, m_x_initial;
  std::vector<float> m_w;         // inverse masses, 0 = pinned
  std::vector<float> m_w_free;    // inverse masses when not pinned
  std::vector<glm::vec3> m_pin_target;
  std::vector<std::uint8_t> m_pin_moving;

  struct Tether {
    std::uint32_t particle;
    std::uint32_t anchor;
    float max_length_m;
  };
  std::vector<Tether> m_tethers;

  struct Seam {
    std::uint32_t i, j;
    float length_m;
    float compliance;
  };
  std::vector<Seam> m_seams;
  struct Attachment {
    std::uint32_t i;
    glm::vec3 target;
    float compliance;
  };
  std::vector<Attachment> m_attachments;

  std::vector<glm::vec3> m_body_prev, m_body_now;
  std::uint64_t m_body_version = 0;  // changes whenever the body's topology or positions do
  std::vector<std::uint32_t> m_body_indices;
  std::vector<Sphere> m_spheres;
  std::vector<Capsule> m_capsules;

  SubstepHook m_substep_hook;
  StepStats m_stats;
  bool m_asleep = false;
  int m_quiet_steps = 0;  // consecutive steps with every particle below sleep_speed_m_s
  std::unique_ptr<Scratch> m_scratch;
};

}  // namespace figurine::cloth
