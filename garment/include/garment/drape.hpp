// Placing a meshed garment around a body, sewing it (seam constraints shrink to zero, then stay
// welded) and draping it to rest with the cloth solver; then measuring its fit. The body arrives
// as plain data (triangles plus named regions and girth rings); garment knows nothing of avatars.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "cloth/fabric.hpp"
#include "cloth/instance.hpp"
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
  /// Settled when, over a window of `rest_frames` frames, no particle drifted faster than this
  /// (its displacement between the window's ends / the window's duration): the motion one sees,
  /// not the solver's last-substep velocity, which carries that substep's strain-limiting and
  /// contact corrections (a persistent 1-2 m/s on a garment that hangs still).
  float rest_speed_m_s = 0.02f;
  int rest_frames = 10;           ///< length of the rest window in frames (1..100)
  float dt_s = 1.0f / 60.0f;      ///< frame time (s)
  int substeps = 10;              ///< solver substeps per frame (1..256)
  int threads = 1;                ///< solver threads (1..16)
  /// Gravity during the drape phase (off: the garment keeps the shape sewing gave it; for tests
  /// of the fit measurement that must not depend on how a garment hangs).
  bool gravity = true;
  /// Anchoring after sewing ("friction + pinning to the body"): the waistband of pelvis and leg
  /// garments is pinned round the body's "waist" ring (its waist measure line on the ring plane,
  /// standing off by the band's ease), the shoulder seams of torso garments are pinned onto the
  /// shoulders below them; every other particle is tied to its two nearest pins by long-range
  /// attachments (Kim 2012, LRA) so the fabric cannot sag-stretch under its weight. Off: the
  /// garment hangs on friction alone.
  bool anchor = true;
  /// Frames over which pinned particles move from where sewing left them to their targets (1..1000).
  int anchor_frames = 20;
  /// Slack of the long-range attachments over the rest distance (fraction, 0..1).
  float tether_slack = 0.01f;
  /// Strain-limiting sweeps per frame (cloth::SimParams::strain_limit_iterations, 0..16).
  int strain_limit_iterations = 4;
  /// Only body triangles within this distance of where the panels can go take part in collision
  /// (cm, 1..500; garment/body_collider.hpp): the placed panels and the radial segments from them
  /// in to their region's axis (sewing pulls panels inwards). The rest of the body is out of the
  /// garment's reach.
  float collision_margin_cm = 10.0f;
  /// The collider is a coarse conservative proxy of that body subset (garment/body_proxy.hpp)
  /// with triangles of about this edge (cm, 0.5..20), pushed outward until no point of the real
  /// subset lies in front of it; the solver's skin offset is reduced by the proxy's mean gap
  /// (down to half the fabric's), so the cloth rests about as far from the real body as on the
  /// exact subset. 0: the exact subset (every body triangle near the garment).
  float collision_proxy_edge_cm = 3.0f;
  /// Bending across sewn seams: the fabric's bend pairs continued over every seam edge (the
  /// vertices opposite it on its two sides, at the fabric's bend compliance), so a seam bends as
  /// stiffly as the cloth beside it. Off: a seam is a free hinge and folds into a ridge standing
  /// out from the garment (a skirt's side seams 1.3 cm; a T-shirt's hem corners catch on them).
  bool seam_bending = true;
  /// Cloth-cloth contact inside the garment (cloth::SimParams::self_collision).
  bool self_collision = true;
  /// Called after every frame with (frame, total frames planned); may be empty.
  std::function<void(int, int)> progress;
  /// Diagnostics: called after every frame with (frame, the particle positions in metres, one per
  /// mesh vertex, valid during the call); may be empty.
  std::function<void(int, std::span<const glm::vec3>)> observe;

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
  /// Per vertex: the same over its edges within 45° of the pattern's horizontal (round the body:
  /// the stretch a too-small garment shows; what the fit map draws).
  std::vector<float> cross_strain;
  /// Per vertex: the mean stretch len/rest − 1 (signed: negative = slack) of the edges within 45°
  /// of the pattern's horizontal at it, pooled over welded vertices: the local counterpart of
  /// RegionFit::girth_strain (a mean, not a maximum, so one stretched edge does not colour a band
  /// that fits), smoothed twice over the mesh neighbours. What the fit map draws (fitMapColour).
  std::vector<float> fit_strain;
  int frames = 0;                       ///< frames simulated (sewing + settling)
  bool settled = false;                 ///< reached rest before max_settle_frames
  double wall_s = 0.0;                  ///< wall time of the simulation
  double ms_per_frame_draped = 0.0;     ///< mean solver time per frame over the settle phase
  std::vector<std::uint32_t> anchors;   ///< pinned particles (waistband, shoulder seams)
  std::size_t collision_triangles = 0;  ///< body triangles the solver collided against
  /// With a collision proxy (DrapeOptions::collision_proxy_edge_cm): the real body's mean and
  /// largest distance behind it (mm), and the skin offset the solver used (mm).
  float collision_proxy_mean_gap_mm = 0.0f;
  float collision_proxy_max_gap_mm = 0.0f;
  float collision_skin_offset_mm = 0.0f;
  float final_max_speed_m_s = 0.0f;     ///< solver's fastest particle velocity after the last frame
  /// Fastest particle over the last frame: largest displacement / dt (m/s; frame-to-frame flicker).
  float final_frame_speed_m_s = 0.0f;
  /// Fastest drift over the last rest window (m/s; the rest check; +inf before the first window).
  float final_drift_speed_m_s = std::numeric_limits<float>::infinity();
  std::vector<float> final_speed_m_s;   ///< per particle: displacement over the last frame / dt (m/s)
  int settle_frames = 0;                ///< frames of the settle phase (after sewing and anchoring)
  float thickness_mm = 0.0f;            ///< the fabric's thickness (Pattern::fabric)
  int layer = 1;                        ///< Pattern::layer
  std::size_t under_triangles = 0;      ///< shell triangles of garments under it it collided with
};

/// The cloth solver parameters of a garment fabric (compliances, friction, skin offset from the
/// fabric thickness + 2 mm, cloth-cloth contact thickness equal to that offset, whatever the
/// mesh's edge length) at `substeps` substeps; drape() and GarmentMotion both start from it.
cloth::SimParams fabricSimParams(const FabricSpec& fabric, int substeps);

/// Places the panels of `pattern` in size `size` around `body` (each on a cylinder around its
/// region, outside the body), without simulating. Fails (kNotFound) naming a missing region.
core::Result<std::vector<glm::vec3>> placePanels(const Pattern& pattern, const std::string& size,
                                                 const PatternMesh& mesh, const Body& body,
                                                 float clearance_cm);

/// Meshes, places, sews and drapes one garment on `body` at rest.
core::Result<DrapedGarment> drape(const Pattern& pattern, const std::string& size, const Body& body,
                                  const DrapeOptions& options);

/// Layering: drapes the garment on `body` over garments already draped on it (`under`; a skirt
/// under a T-shirt). Each of them is an extra collider, its surface offset outward by its
/// fabric's thickness (garmentShell), so this garment lies over it at its own skin offset.
/// `under` empty: the same as the overload without it.
core::Result<DrapedGarment> drape(const Pattern& pattern, const std::string& size, const Body& body,
                                  const DrapeOptions& options, std::span<const DrapedGarment> under);

/// A draped garment as a collider for the garments over it: its welded surface (one vertex per
/// welded particle, degenerate triangles dropped), every vertex moved out along its normal by
/// offset_m. Triangles face outward (counter-clockwise seen from outside, as the pattern mesh).
struct GarmentShell {
  std::vector<glm::vec3> positions_m;
  std::vector<std::uint32_t> triangles;
};
GarmentShell garmentShell(const DrapedGarment& garment, float offset_m);

/// Appends `garment`'s shell offset by its fabric's thickness (the collider the garments over it
/// meet) to a collider mesh: vertices after `positions_m`, triangles re-indexed onto them.
/// Returns the number of triangles appended.
std::size_t appendGarmentShell(const DrapedGarment& garment, std::vector<glm::vec3>& positions_m,
                               std::vector<std::uint32_t>& triangles);

/// How far garment `outer` lies inside garment `inner`'s shell (exact, independent of the
/// solver): every welded vertex of outer within search_m of inner's surface whose closest point
/// there is not on inner's open edge (a waistband's top, a hem: beyond it the vertex is not over
/// inner) has a signed distance d to inner's draped surface (closest point, Ericson 2005
/// §5.1.5; signed by the angle-weighted pseudonormal of the face, edge or vertex the closest point
/// lies on, Bærentzen & Aanæs 2005); it is inside when d < thickness_m.
struct LayerPenetration {
  float max_depth_mm = 0.0f;  ///< largest thickness_m − d over the vertices inside (mm; 0: none)
  std::size_t inside = 0;     ///< outer welded vertices inside
  std::size_t checked = 0;    ///< outer welded vertices over inner's surface (within search_m)
  std::uint32_t deepest_vertex = 0;  ///< outer vertex of max_depth_mm (when inside > 0)
};
LayerPenetration layerPenetration(const DrapedGarment& outer, const DrapedGarment& inner,
                                  float thickness_m, float search_m = 0.03f);

/// Signed distance (metres) of every point to the body surface: negative inside, signed by the
/// angle-weighted pseudonormal at the closest point (Bærentzen & Aanæs 2005: face, edge or vertex
/// normal; correct beside creases, where one face's normal is not). Exact closest-point search (Ericson 2005 §5.1.5)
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
  /// Girth stretch: length of the garment's cut along the cloth, draped / rest (from the flat
  /// pattern) − 1. Positive = the garment is stretched round the body there.
  float girth_strain = 0.0f;
  float rest_girth_cm = 0.0f;   ///< length of the same cut on the flat pattern (cm)
  /// Ease of the garment as cut: rest_girth_cm − body_girth_cm (the finished, unstretched
  /// garment against the body; does not depend on how the drape stretched it or on the mesh).
  float rest_ease_cm = 0.0f;
  float design_ease_cm = std::numeric_limits<float>::quiet_NaN();  ///< pattern's intended ease
  float plane_offset_cm = 0.0f; ///< where the cut was taken, along the ring normal from the ring
};

/// Thresholds of the verdicts (documented in assets/garments/README.md).
struct FitThresholds {
  /// 90th-percentile vertex stretch near the ring above this: too_tight (a gross local
  /// over-stretch; the girth strain below is the measure of a garment pulling round the body).
  float tight_strain = 0.25f;
  /// Ease below this (least wearing ease), draped or as cut (RegionFit::rest_ease_cm): too_tight.
  float tight_ease_cm = 2.0f;
  float loose_ease_torso_cm = 16.0f;  ///< chest, waist, hip: ease above this is loose
  float loose_ease_limb_cm = 10.0f;   ///< arm and leg rings: ease above this is loose
  /// Girth stretch (RegionFit::girth_strain) above this: too_tight. Above the solver's baseline:
  /// garments in the wearer's size show 0.3-3.2 % (assets/garments/README.md).
  float tight_girth_strain = 0.04f;
  /// With a design ease (Measure::design_ease_cm): ease more than this above it is loose (two
  /// 4 cm chest/waist size steps); without one, loose_ease_torso_cm / loose_ease_limb_cm apply.
  float loose_above_design_cm = 8.0f;
};

/// The fit report of one draped garment.
struct FitReport {
  std::string garment;
  std::string size;
  std::vector<RegionFit> regions;
  float max_penetration_mm = 0.0f;  ///< deepest garment vertex inside the body (0 if none)
  /// Layering (set by the caller, e.g. figurine drape, from layerPenetration against every
  /// garment draped under this one): whether any was, and the deepest vertex inside one's shell
  /// (mm; JSON "under_penetration_mm", written only when some garment was under it).
  bool layered = false;
  float under_penetration_mm = 0.0f;
};

/// Measures the fit on every ring of `body` whose region the garment covers (that region's panels
/// cut by the ring plane all the way round; where the plane misses the garment's edge, the nearest
/// plane within ±3 cm that does): garment girth = length of the cut along the draped cloth, its
/// rest length from the same cut on the flat pattern, girth strain = draped / rest − 1; vertex
/// strain from the draped edges. Verdicts: see FitThresholds and assets/garments/README.md.
FitReport measureFit(const DrapedGarment& draped, const Pattern& pattern, const Body& body,
                     const FitThresholds& thresholds = {});

/// Fit-map colour (linear RGB) of a vertex's fit strain (DrapedGarment::fit_strain), tied to the
/// too-tight girth strain t = thresholds.tight_girth_strain (4 %): blue at 0 or less (slack, no
/// strain), blending to green at t/2, green up to t (fits), then orange just above t turning red
/// at 2t and beyond (stretched past the too-tight threshold).
glm::vec3 fitMapColour(float fit_strain, const FitThresholds& thresholds = {});

/// The fit reports as JSON text: [{"garment", "size", "regions": [...], "max_penetration_mm"}].
std::string fitReportJson(const std::vector<FitReport>& reports);

}  // namespace figurine::garment
