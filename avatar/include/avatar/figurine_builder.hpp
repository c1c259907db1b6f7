// Computing the individual figurine (Grabbe 2003 §4): a person's 36 measurements + a pool of base
// figurines → one skinned mesh whose measurements are the person's.
//
// Shape (STYLE.md, input → build → runtime): FigurineBuilder::create(pool) precomputes everything
// that does not depend on the person (member chain, plane frames and projected near sets, hull
// candidates, per-vertex body area and blend factor q of eq. 21, the eq. 7 coefficient table, the
// vertical Jacobian); build(person) then runs
//   1. horizontal (§4.2): per plane, solve the interpolation factor(s) for the wanted girth /
//      width / depth (eqs. 17-19, Illinois root finder on the monotone girth(r)), after the input
//      check of §4.2.5 / eq. 20;
//   2. the adapted mesh (§4.2.6): each vertex blends the factors of its area's planes (eq. 21) and
//      interpolates the pool members (a streaming pass);
//   3. vertical (§4.1): bone lengths from eq. 7, applied as linear blend skinning with a scale
//      along each bone (cross-sections kept), then Gauss-Newton corrections of the bone scales
//      (and of three lifts: hip joints, clavicles, neck base; the foot's height) until every
//      imposed vertical measurement is met;
//   4. correction: the girths are re-measured on the finished mesh (joint regions move under the
//      bone scaling) and the plane targets corrected by fixed-point iterations.
// update(figurine, id, value) redoes only what one changed measurement needs (a slider): the
// planes carrying it, the vertices of their areas, the bones whose transform moved, the normals
// of the triangles that moved.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avatar/measurement.hpp"
#include "avatar/pool.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// Values of all 36 measurements in cm, by measurement index (e.g. FilledMeasurements::value_cm).
using MeasurementValues = std::array<double, kMeasurementCount>;

/// One row of the build report.
struct MeasurementOutcome {
  MeasurementId id = MeasurementId::kBodyHeight;
  double wanted_cm = 0.0;
  /// Measured on the finished mesh; nullopt when the figurine has no plane or landmark for it.
  std::optional<double> measured_cm;
  /// True when the builder imposed it (a plane or vertical measurement the consistency rules
  /// keep on the mesh); false for e.g. a third measurement on a plane or a redundant length.
  bool imposed = false;
  std::string note;  ///< why it is not imposed (empty when imposed)
};

/// Wall-clock time of each stage of one build (milliseconds, single thread).
struct FigurineTimings {
  double solve_planes_ms = 0.0;  ///< root finding per plane (eqs. 17-19), all passes
  double blend_ms = 0.0;         ///< per-vertex factor blend + member interpolation (eq. 21)
  double skeleton_ms = 0.0;      ///< eq. 7 + Gauss-Newton on the landmarks
  double skin_ms = 0.0;          ///< bone-length pass over all vertices (LBS with scale)
  double measure_ms = 0.0;       ///< hull measurements of the correction passes
  double normals_ms = 0.0;       ///< vertex normals of the finished mesh
  double total_ms = 0.0;
  int correction_passes = 0;     ///< fixed-point passes of stage 4
};

/// One entry of the eq. 7 coefficient table: len(bone) = Σ a_k (w(upper_k) − w(lower_k)).
struct BoneLengthTerm {
  MeasurementId upper;
  std::optional<MeasurementId> lower;  ///< nullopt: the term is a length, not a difference
  double a = 1.0;                      ///< coefficient a_sjk (metres per metre)
};
/// The eq. 7 row of one bone (left and right share a row).
struct BoneLengthRule {
  std::string bone;                    ///< bone name (left side for paired bones)
  std::vector<BoneLengthTerm> terms;   ///< empty: the bone keeps the pool's length
};

/// Per-plane solution (what the paper's Table 1 lists for the built figurine).
struct PlaneSolution {
  std::string plane;
  double r_u = 0.0;  ///< chain factor along the tag axis u (widths), 0 .. members-1
  double r_v = 0.0;  ///< chain factor for the rest (girth, depth), 0 .. members-1
  /// Scale of the hull along the plane's length axis (u for a width, v for a depth) that meets
  /// the length of an E_ul plane with FigurineBuilderOptions::length_by_scale; 1 elsewhere.
  double length_scale = 1.0;
};

/// Choices of FigurineBuilder::create().
struct FigurineBuilderOptions {
  /// E_ul planes (girth + width or depth): false (default) is the paper's eq. 19, a factor r_l
  /// for the length axis and r_u for the other; true interpolates the hull with one factor and
  /// scales it along the length axis to the wanted length (one member blend per vertex plus an
  /// affine scale; PlaneSolution::length_scale). Both meet the measurements; neither is smoother
  /// at the worst edge on the default pools (see bench/README.md), so the paper's stays default.
  bool length_by_scale = false;
};

/// The individual figurine: a single-member pool (member "individual") in the pool file format,
/// so that `figurine measure` and every pool tool read it, plus the build report.
struct Figurine {
  Pool pool;
  MeasurementValues wanted_cm{};
  std::vector<MeasurementOutcome> outcomes;  ///< all 36, in catalogue order
  std::vector<PlaneSolution> planes;
  std::vector<double> bone_scale;            ///< new length / pool length, per bone
  /// Elbow flexion of the rest pose (degrees, both arms, forearm turned forward about the
  /// elbow) that lets arm_length, upper_arm_length and forearm_length hold together; 0 when the
  /// pool has no elbow or the arm stays straight.
  double elbow_flexion_deg = 0.0;
  FigurineTimings timings;

  /// Internal state kept for update() (plane targets, factors); opaque to callers.
  struct State;
  std::shared_ptr<State> state;
};

/// Options of FigurineBuilder::update().
struct FigurineUpdateOptions {
  /// Re-skin every vertex and recompute every normal, as update() did before it tracked which
  /// vertices move (same result within float rounding); for benchmarks and checks.
  bool whole_mesh = false;
};

/// Immutable precomputation for one pool; build() and update() are const and thread-compatible.
class FigurineBuilder {
 public:
  /// Precomputes everything person-independent. Fails when the pool breaks an invariant the
  /// builder needs (no members, a plane without near vertices, a vertical measurement whose
  /// landmarks are missing, ...), naming it.
  static core::Result<FigurineBuilder> create(const Pool& pool);
  /// As above, with options.
  static core::Result<FigurineBuilder> create(const Pool& pool, const FigurineBuilderOptions& options);

  FigurineBuilder(FigurineBuilder&&) noexcept;
  FigurineBuilder& operator=(FigurineBuilder&&) noexcept;
  ~FigurineBuilder();

  /// Builds the figurine for `person_cm` (all 36 values in cm, e.g. from fillMeasurements).
  /// kOutOfRange when a value is outside what the pool reaches, with a message such as
  /// `hip_girth = 160.0 cm: this pool reaches 78.4–142.1 cm`; kInvalidArgument for non-finite
  /// or non-positive values.
  core::Result<Figurine> build(const MeasurementValues& person_cm) const;
  /// As above; a width or depth whose `required` flag is false (not entered by the user: from a
  /// size chart or predicted) that the pool cannot reach together with its plane's girth (§4.2.5, eq. 20) is
  /// left off the mesh and reported as not imposed instead of failing the build.
  core::Result<Figurine> build(const MeasurementValues& person_cm,
                               const std::array<bool, kMeasurementCount>& required) const;

  /// Changes one measurement of an already built figurine (a slider): re-solves only the plane
  /// carrying it (or only the skeleton for a vertical one) and refreshes the mesh. On error the
  /// figurine is left unchanged.
  core::Status update(Figurine& figurine, MeasurementId id, double value_cm) const;
  /// As above, with options.
  core::Status update(Figurine& figurine, MeasurementId id, double value_cm,
                      const FigurineUpdateOptions& options) const;

  /// Range (cm) that the pool reaches for a plane measurement of the person; nullopt for
  /// measurements that are not on a plane. For the length of an E_ul plane this is the member
  /// range; for its girth eq. 20 narrows it once the length is fixed (checked in build()).
  std::optional<std::array<double, 2>> reachableRange(MeasurementId id) const;

  /// The eq. 7 coefficient table of this pool (documented, derived from the base member).
  const std::vector<BoneLengthRule>& boneLengthTable() const;

  /// The pool members in chain order (ascending girths), e.g. {"thin", "average", "thick"}.
  std::vector<std::string> memberChain() const;

  /// Figures (girth, width, depth in cm) of one plane of the mesh interpolated with uniform
  /// chain factor r over the whole body (r = 0: first member of the chain, members-1: last),
  /// in the pool's rest pose. For the "Table 1" figures.
  core::Result<HullFigures> planeFiguresAt(const std::string& plane, double r_u, double r_v) const;

  const Pool& pool() const;

  struct Impl;  ///< opaque precomputation (defined in figurine_builder.cpp)

 private:
  explicit FigurineBuilder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

/// Measures every plane and vertical measurement carried by member `member` of `pool` (cm),
/// by measurement index; nullopt where the pool carries none. Plane frames come from the pool's
/// skeleton, so this is what `figurine measure` reports for a figurine.
std::array<std::optional<double>, kMeasurementCount> measureFigurine(const Pool& pool,
                                                                     int member);

}  // namespace figurine::avatar
