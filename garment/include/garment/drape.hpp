// Placing a meshed garment around a body, sewing it (seam constraints shrink to zero, then stay
// welded) and draping it to rest with the cloth solver; then measuring its fit. The body arrives
// as plain data (triangles plus named regions and girth rings); garment knows nothing of avatars.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "cloth/fabric.hpp"
#include "core/status.hpp"
#include "garment/mesher.hpp"
#include "garment/pattern.hpp"

namespace figurine::garment {

/// A body region a panel can be wrapped around: a cylinder axis with a front direction.
struct BodyRegion {
  std::string name;         ///< "torso", "pelvis", "left_arm", ... (see Placement::region)
  glm::vec3 anchor_m{0.0f}; ///< point on the axis at the region's anchor (top) height
  glm::vec3 axis{0.0f, 1.0f, 0.0f};   ///< unit, the direction of increasing panel y
  glm::vec3 front{0.0f, 0.0f, 1.0f};  ///< unit, perpendicular to axis: where "front" panels face
  float radius_m = 0.0f;    ///< largest distance of the body from the axis in this region (> 0)
};

/// A horizontal girth ring of the body for the fit report (a cutting plane of the figurine).
struct BodyRing {
  std::string name;          ///< "chest", "waist", "hip", "upper_arm", "thigh", ...
  /// Garment regions whose panels are measured there ("torso", "pelvis", ...).
  std::vector<std::string> regions;
  glm::vec3 center_m{0.0f};  ///< centre of the body cross-section
  glm::vec3 normal{0.0f, 1.0f, 0.0f};  ///< plane normal (unit)
  float girth_m = 0.0f;      ///< body girth there (> 0)
};

/// The body as plain data. Triangles are counter-clockwise seen from outside.
struct Body {
  std::vector<glm::vec3> positions_m;
  std::vector<std::uint32_t> triangles;
  std::vector<BodyRegion> regions;
  std::vector<BodyRing> rings;
};

/// How a drape runs.
struct DrapeOptions {
  float edge_cm = 2.0f;           ///< mesh edge length (0.5..20 cm)
  float clearance_cm = 3.0f;      ///< gap between the body and the placed panels (0..30 cm)
  int sew_frames = 90;            ///< frames over which seams shrink to zero (1..10000)
  int max_settle_frames = 240;    ///< frames of draping after sewing, at most (0..100000)
  float rest_speed_m_s = 0.03f;   ///< settled when the fastest particle is slower than this
  float dt_s = 1.0f / 60.0f;      ///< frame time (s)
  int substeps = 10;              ///< solver substeps per frame (1..256)
  int threads = 1;                ///< solver threads (1..16)
  /// Gravity during the drape phase (off: the garment keeps the shape sewing gave it; for tests
  /// of the fit measurement that must not depend on how a garment hangs).
  bool gravity = true;
  /// Called after every frame with (frame, total frames planned); may be empty.
  std::function<void(int, int)> progress;

  core::Status validate() const;
};

/// A garment draped on a body.
struct DrapedGarment {
  std::string garment;                  ///< pattern name
  std::string size;                     ///< size label
  PatternMesh mesh;                     ///< meshed panels (unwelded)
  std::vector<std::uint32_t> weld;      ///< weldMap(mesh)
  std::uint32_t welded_count = 0;       ///< distinct vertices after welding
  std::shared_ptr<const cloth::Fabric> fabric;
  std::vector<glm::vec3> positions_m;   ///< draped particle positions (one per mesh vertex)
  std::vector<float> strain;            ///< per vertex: largest max(0, len/rest − 1) of its edges
  int frames = 0;                       ///< frames simulated (sewing + settling)
  bool settled = false;                 ///< reached rest before max_settle_frames
  double wall_s = 0.0;                  ///< wall time of the simulation
  double ms_per_frame_draped = 0.0;     ///< mean solver time per frame over the settle phase
};

/// Places the panels of `pattern` in size `size` around `body` (each on a cylinder around its
/// region, outside the body), without simulating. Fails (kNotFound) naming a missing region.
core::Result<std::vector<glm::vec3>> placePanels(const Pattern& pattern, const std::string& size,
                                                 const PatternMesh& mesh, const Body& body,
                                                 float clearance_cm);

/// Meshes, places, sews and drapes one garment on `body` at rest.
core::Result<DrapedGarment> drape(const Pattern& pattern, const std::string& size, const Body& body,
                                  const DrapeOptions& options);

/// Signed distance (metres) of every point to the body surface: negative inside, using the
/// closest body triangle's normal for the sign. Exact closest-point search (Ericson 2005 §5.1.5)
/// over the triangles within `search_m` (a uniform grid); points farther away get +search_m.
std::vector<float> signedDistanceToBody(const Body& body, const std::vector<glm::vec3>& points,
                                        float search_m = 0.05f);

/// Fit of one body region.
struct RegionFit {
  std::string region;       ///< ring name ("chest", ...)
  float garment_girth_cm = 0.0f;
  float body_girth_cm = 0.0f;
  float ease_cm = 0.0f;     ///< garment − body
  float max_strain = 0.0f;  ///< largest vertex strain within ±3 cm of the ring plane
  std::string verdict;      ///< "too_tight", "fits" or "loose"
};

/// Thresholds of the verdicts (documented in assets/garments/README.md).
struct FitThresholds {
  float tight_strain = 0.10f;   ///< 90th-percentile stretch near the ring above this: too_tight
  float tight_ease_cm = 2.0f;   ///< ease below this: too_tight
  float loose_ease_torso_cm = 16.0f;  ///< chest, waist, hip: ease above this is loose
  float loose_ease_limb_cm = 10.0f;   ///< arm and leg rings: ease above this is loose
};

/// The fit report of one draped garment.
struct FitReport {
  std::string garment;
  std::string size;
  std::vector<RegionFit> regions;
  float max_penetration_mm = 0.0f;  ///< deepest garment vertex inside the body (0 if none)
};

/// Measures the fit on every ring of `body` whose region the garment covers: garment girth =
/// perimeter of the convex hull (Andrew 1979, monotone chain) of the garment's intersection with
/// the ring plane (that region's panels only), strain from the draped edges.
FitReport measureFit(const DrapedGarment& draped, const Pattern& pattern, const Body& body,
                     const FitThresholds& thresholds = {});

/// The fit reports as JSON text: [{"garment", "size", "regions": [...], "max_penetration_mm"}].
std::string fitReportJson(const std::vector<FitReport>& reports);

}  // namespace figurine::garment
