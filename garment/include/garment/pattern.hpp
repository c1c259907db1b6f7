// Garment sewing patterns: 2D panels in cm, seams joining panel edge ranges, a fabric, a grain
// direction per panel and a size range given as a base size plus grading rules. The file format
// ("figurine-garment" JSON) is documented in assets/garments/README.md.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>

#include "core/status.hpp"

namespace figurine::garment {

/// Physical properties of the garment's fabric.
struct FabricSpec {
  std::string name;                     ///< e.g. "cotton jersey"
  float areal_density_g_m2 = 160.0f;    ///< mass per area, 20..1000 g/m²
  float stretch_compliance = 0.0f;      ///< XPBD compliance (m/N), 0..1e-2; 0 = inextensible
  float shear_compliance = 1e-5f;       ///< XPBD compliance (m/N), 0..1
  float bend_compliance = 2e-2f;        ///< XPBD compliance (m/N), 0..10
  float thickness_mm = 1.0f;            ///< cloth thickness, 0.1..10 mm
  float friction = 0.4f;                ///< friction coefficient against the body, 0..2
};

/// Where a panel starts before sewing: wrapped on a cylinder around a body region.
struct Placement {
  /// Body region the panel wraps: "torso", "pelvis", "left_arm", "right_arm", "left_leg",
  /// "right_leg" (the body frame given to the placer must contain it).
  std::string region;
  /// Which way the panel's centre faces: "front", "back", "left", "right".
  std::string side = "front";
  /// Panel y (cm) that sits at the region's anchor height (top of the region: shoulder line of
  /// the torso, waist of the pelvis, shoulder of an arm, crotch of a leg).
  float anchor_y_cm = 0.0f;
};

/// One flat panel of the pattern.
struct Panel {
  std::string name;                  ///< unique within the garment, e.g. "front"
  std::vector<glm::vec2> points_cm;  ///< simple polygon, counter-clockwise seen from outside
  /// Grading: displacement of each point per size step (cm/step), same count as points_cm
  /// (empty = no grading for this panel).
  std::vector<glm::vec2> grade_cm_per_step;
  glm::vec2 grain{0.0f, 1.0f};       ///< warp direction in panel coordinates (unit)
  Placement placement;
};

/// One side of a seam: the boundary path of `panel` from point `from` to point `to`, walking
/// forward (index + 1, wrapping) or, when `reversed`, backward (index − 1).
struct SeamSide {
  std::string panel;
  int from = 0;
  int to = 1;
  bool reversed = false;
};

/// Two boundary paths sewn together: a.from meets b.from and a.to meets b.to.
struct Seam {
  std::string name;
  SeamSide a;
  SeamSide b;
};

/// A finished-garment measurement: the girth of the garment along the horizontal line y = y_cm
/// (pattern coordinates, graded by grade_y_cm_per_step) summed over the listed panels.
struct Measure {
  std::string name;    ///< e.g. "chest"
  std::string region;  ///< size-chart/body girth it is compared with: "chest", "waist", "hip", ...
  float y_cm = 0.0f;
  float grade_y_cm_per_step = 0.0f;
  std::vector<std::string> panels;
  /// Intended ease (cm) per size (same order as Pattern::sizes): finished girth minus the size
  /// chart's body girth of that size. The fit verdict compares the draped ease with it; empty =
  /// not given (absolute thresholds are used). Each −20..60 cm.
  std::vector<float> design_ease_cm;
  /// Intended ease in size `label` (NaN when not given or the label is unknown).
  float designEase_cm(const std::vector<std::string>& sizes, std::string_view label) const;
};

/// A whole garment pattern in its base size with grading rules.
struct Pattern {
  std::string name;         ///< e.g. "tshirt"
  std::string description;
  std::string sex = "female";  ///< size-chart section the labels belong to
  std::vector<std::string> sizes;  ///< consecutive size labels, smallest first (≥ 1)
  std::string base_size;           ///< the size the panels are drawn in; one of sizes
  float seam_tolerance_cm = 1.0f;       ///< allowed |length(a) − length(b)| of a seam ...
  float seam_tolerance_fraction = 0.03f;  ///< ... or this fraction of the longer side
  FabricSpec fabric;
  /// Layer from the skin outwards, 1..9 (JSON "layer", default 1): when garments are draped
  /// together, lower layers are draped first and each later one over those before it (equal
  /// layers: in the order given). The shipped skirt, shorts and dress are 1, the T-shirt 2 (worn
  /// over a waistband, untucked).
  int layer = 1;
  std::vector<Panel> panels;
  std::vector<Seam> seams;
  std::vector<Measure> measures;

  /// Index of a panel by name, −1 when absent.
  int panelIndex(std::string_view panel_name) const;
  /// Size step of `label` relative to the base size; kNotFound naming the known labels.
  core::Result<int> sizeStep(std::string_view label) const;
  /// The panels graded to size `label` (same count and order as panels).
  core::Result<std::vector<Panel>> gradedPanels(std::string_view label) const;
  /// Finished girth (cm) of measure `m` in size `label`.
  core::Result<float> finishedGirth_cm(const Measure& m, std::string_view label) const;
  /// Checks the pattern in every size: fields, simple non-degenerate panels, seam references,
  /// seam length agreement, edges used by at most one seam, measures. Names the first violation.
  core::Status validate() const;
};

/// Number of points of the boundary path of a seam side (including both ends) on a panel of
/// `point_count` points.
int seamSidePointCount(const SeamSide& side, int point_count);
/// Point indices along a seam side, from `from` to `to`.
std::vector<int> seamSidePoints(const SeamSide& side, int point_count);
/// Length (cm) of a seam side on `panel`.
float seamSideLength_cm(const SeamSide& side, const Panel& panel);

/// Parses and validates a garment file's text; `source` names it in errors.
core::Result<Pattern> parsePattern(std::string_view json_text, const std::string& source);
/// Reads, parses and validates a garment file.
core::Result<Pattern> loadPattern(const std::filesystem::path& path);

}  // namespace figurine::garment
