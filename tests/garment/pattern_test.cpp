// Garment pattern parsing, validation, grading and meshing.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "garment/mesher.hpp"
#include "garment/pattern.hpp"

namespace figurine::garment {
namespace {

using Json = nlohmann::json;

// A tube skirt: front and back rectangles 50 x 60 cm sewn at both sides, 2 cm wider per size.
Json tubeJson() {
  return Json::parse(R"({
    "format": "figurine-garment", "version": 1, "name": "tube", "units": "cm",
    "sex": "female", "sizes": ["36", "38", "40"], "base_size": "38",
    "fabric": {"name": "test", "areal_density_g_m2": 150},
    "panels": [
      {"name": "front", "points": [[-25, 0], [25, 0], [25, 60], [-25, 60]],
       "grade_cm_per_step": [[-0.5, 0], [0.5, 0], [0.5, 0], [-0.5, 0]],
       "placement": {"region": "pelvis", "side": "front", "anchor_y_cm": 60}},
      {"name": "back", "points": [[-25, 0], [25, 0], [25, 60], [-25, 60]],
       "grade_cm_per_step": [[-0.5, 0], [0.5, 0], [0.5, 0], [-0.5, 0]],
       "placement": {"region": "pelvis", "side": "back", "anchor_y_cm": 60}}
    ],
    "seams": [
      {"name": "left", "a": {"panel": "front", "from": 1, "to": 2},
                       "b": {"panel": "back", "from": 0, "to": 3, "reversed": true}},
      {"name": "right", "a": {"panel": "front", "from": 0, "to": 3, "reversed": true},
                        "b": {"panel": "back", "from": 1, "to": 2}}
    ],
    "measures": [{"name": "hip", "region": "hip", "y_cm": 40, "panels": ["front", "back"]}]
  })");
}

core::Result<Pattern> parse(const Json& j) { return parsePattern(j.dump(), "tube.json"); }

TEST(Pattern, ParsesAndGrades) {
  auto p = parse(tubeJson());
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_EQ(p->panels.size(), 2u);
  EXPECT_EQ(*p->sizeStep("40"), 1);
  EXPECT_EQ(*p->sizeStep("36"), -1);
  // Girth at the hip line: 2 x 50 cm in the base size, +2 cm per panel per size step.
  EXPECT_NEAR(*p->finishedGirth_cm(p->measures[0], "38"), 100.0f, 1e-4f);
  EXPECT_NEAR(*p->finishedGirth_cm(p->measures[0], "40"), 102.0f, 1e-4f);
  EXPECT_NEAR(*p->finishedGirth_cm(p->measures[0], "36"), 98.0f, 1e-4f);
}

TEST(Pattern, UnknownSizeNamesTheKnownOnes) {
  auto p = parse(tubeJson());
  ASSERT_TRUE(p.isOk());
  auto s = p->sizeStep("52");
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("36, 38, 40"), std::string::npos) << s.status().message();
}

void expectRejected(const Json& j, const std::string& fragment) {
  auto p = parse(j);
  ASSERT_FALSE(p.isOk()) << "accepted, expected: " << fragment;
  EXPECT_NE(p.status().message().find(fragment), std::string::npos) << p.status().message();
}

TEST(Pattern, RejectsMalformedFiles) {
  EXPECT_FALSE(parsePattern("{", "x.json").isOk());
  EXPECT_FALSE(parsePattern("[]", "x.json").isOk());
  Json j = tubeJson();
  j["format"] = "other";
  expectRejected(j, "format");
  j = tubeJson();
  j.erase("panels");
  expectRejected(j, "panels is missing");
  j = tubeJson();
  j["panels"][0]["points"][1] = "x";
  expectRejected(j, "points[1]");
  j = tubeJson();
  j["fabric"]["areal_density_g_m2"] = -3;
  expectRejected(j, "fabric.areal_density_g_m2 = -3");
}

TEST(Pattern, RejectsSelfIntersectingPanel) {
  Json j = tubeJson();
  // A bow tie: edges 0 and 2 cross.
  j["panels"][0]["points"] = Json::parse("[[-25, 0], [25, 60], [25, 0], [-25, 60]]");
  expectRejected(j, "intersect");
}

TEST(Pattern, RejectsZeroAreaPanel) {
  Json j = tubeJson();
  j["panels"][0]["points"] = Json::parse("[[0, 0], [10, 0], [20, 0], [30, 0]]");
  j.erase("seams");
  j.erase("measures");
  expectRejected(j, "zero-area");
}

TEST(Pattern, RejectsClockwisePanel) {
  Json j = tubeJson();
  j["panels"][0]["points"] = Json::parse("[[-25, 0], [-25, 60], [25, 60], [25, 0]]");
  expectRejected(j, "clockwise");
}

TEST(Pattern, RejectsSeamLengthMismatch) {
  Json j = tubeJson();
  j["panels"][1]["points"] = Json::parse("[[-25, 0], [25, 0], [25, 50], [-25, 50]]");
  expectRejected(j, "seam 'left' (size 36)");
}

TEST(Pattern, RejectsGradingThatBreaksASeamInAnotherSize) {
  Json j = tubeJson();
  // The back grows taller per size, the front does not: fine in 38, 2 x 3 cm off in 36/40.
  j["panels"][1]["grade_cm_per_step"] = Json::parse("[[-0.5, 0], [0.5, 0], [0.5, 3], [-0.5, 3]]");
  expectRejected(j, "seam 'left' (size 36)");
}

TEST(Pattern, DesignEasePerSize) {
  Json j = tubeJson();
  j["measures"][0]["design_ease_cm"] = Json::array({5.0, 6.0, 7.0});
  auto p = parse(j);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_FLOAT_EQ(p->measures[0].designEase_cm(p->sizes, "40"), 7.0f);
  EXPECT_TRUE(std::isnan(p->measures[0].designEase_cm(p->sizes, "52")));
  j["measures"][0]["design_ease_cm"] = Json::array({5.0, 6.0});
  expectRejected(j, "design_ease_cm must be an array of 3 numbers");
  j["measures"][0]["design_ease_cm"] = Json::array({5.0, 6.0, 99.0});
  expectRejected(j, "design_ease_cm[2] = 99 cm must be in -20..60");
}

TEST(Pattern, LayerDefaultsToOneAndIsChecked) {
  Json j = tubeJson();
  auto p = parse(j);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_EQ(p->layer, 1);
  j["layer"] = 2;
  p = parse(j);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_EQ(p->layer, 2);
  j["layer"] = 0;
  expectRejected(j, "layer = 0 must be in 1..9");
  j["layer"] = 1.5;
  expectRejected(j, "layer = 1.5 must be an integer 1..9");
  j["layer"] = "outer";
  expectRejected(j, "must be an integer 1..9");
}

TEST(Pattern, RejectsUnknownPanelsAndSizes) {
  Json j = tubeJson();
  j["seams"][0]["b"]["panel"] = "sleeve";
  expectRejected(j, "unknown panel 'sleeve'");
  j = tubeJson();
  j["base_size"] = "42";
  expectRejected(j, "base_size = '42'");
  j = tubeJson();
  j["measures"][0]["panels"][0] = "yoke";
  expectRejected(j, "unknown panel 'yoke'");
  j = tubeJson();
  j["panels"][0]["placement"]["region"] = "head";
  expectRejected(j, "placement.region = \"head\"");
}

TEST(Pattern, RejectsEdgeSewnTwice) {
  Json j = tubeJson();
  j["seams"][1]["a"] = j["seams"][0]["a"];
  expectRejected(j, "already sewn");
}

TEST(Mesher, SeamSidesHaveEqualCountsAndMatchingPositions) {
  auto p = parse(tubeJson());
  ASSERT_TRUE(p.isOk());
  auto panels = p->gradedPanels("38");
  ASSERT_TRUE(panels.isOk());
  auto m = meshPattern(*p, *panels, 5.0f);
  ASSERT_TRUE(m.isOk()) << m.status().message();
  // 60 cm sides at 5 cm: 13 samples per side, 2 seams.
  EXPECT_EQ(m->seam_pairs.size(), 26u);
  for (const auto& pr : m->seam_pairs) {
    // Both tubes sides run bottom to top: the pattern heights agree.
    EXPECT_NEAR(m->points_cm[pr[0]].y, m->points_cm[pr[1]].y, 1e-3f);
    EXPECT_NE(m->panel[pr[0]], m->panel[pr[1]]);
  }
}

TEST(Mesher, EvenEdgesAndFullCover) {
  auto p = parse(tubeJson());
  ASSERT_TRUE(p.isOk());
  const float h = 3.0f;
  auto m = meshPattern(*p, *p->gradedPanels("38"), h);
  ASSERT_TRUE(m.isOk());
  double area = 0.0;
  float min_e = 1e9f, max_e = 0.0f;
  for (std::size_t t = 0; t < m->triangles.size(); t += 3) {
    const glm::vec2 a = m->points_cm[m->triangles[t]], b = m->points_cm[m->triangles[t + 1]],
                    c = m->points_cm[m->triangles[t + 2]];
    const float a2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    EXPECT_GT(a2, 0.0f) << "triangle " << t / 3 << " is not counter-clockwise";
    area += 0.5 * a2;
    for (float e : {glm::length(b - a), glm::length(c - b), glm::length(a - c)}) {
      min_e = std::min(min_e, e);
      max_e = std::max(max_e, e);
    }
  }
  EXPECT_NEAR(area, 2 * 50.0 * 60.0, 1e-2);  // the triangles tile both panels exactly
  EXPECT_GT(min_e, 0.4f * h);
  EXPECT_LT(max_e, 1.8f * h);
}

TEST(Mesher, WeldingClosesTheTube) {
  auto p = parse(tubeJson());
  ASSERT_TRUE(p.isOk());
  auto m = meshPattern(*p, *p->gradedPanels("40"), 4.0f);
  ASSERT_TRUE(m.isOk());
  std::uint32_t welded = 0;
  const auto weld = weldMap(*m, &welded);
  EXPECT_EQ(m->points_cm.size() - welded, m->seam_pairs.size());
  // Before welding the side edges are open; after it only the hem (y = 0) and the waist (y = 60)
  // remain open.
  std::uint32_t unwelded_count = 0;
  std::vector<std::uint32_t> identity(m->points_cm.size());
  for (std::uint32_t i = 0; i < identity.size(); ++i) identity[i] = i;
  (void)unwelded_count;
  const auto open_before = boundaryEdges(*m, identity);
  const auto open_after = boundaryEdges(*m, weld);
  EXPECT_LT(open_after.size(), open_before.size());
  for (const auto& e : open_after) {
    for (std::uint32_t v : e) {
      const float y = m->points_cm[v].y;
      EXPECT_TRUE(std::abs(y) < 1e-3f || std::abs(y - 60.0f) < 1e-3f)
          << "open edge at y = " << y << " after welding";
    }
  }
  // The hem is one closed loop: every open vertex has exactly two open edges.
  std::map<std::uint32_t, int> degree;
  for (const auto& e : open_after) { ++degree[e[0]]; ++degree[e[1]]; }
  for (const auto& [v, d] : degree) EXPECT_EQ(d, 2) << "vertex " << v;
}

TEST(Mesher, RejectsBadEdgeLength) {
  auto p = parse(tubeJson());
  ASSERT_TRUE(p.isOk());
  EXPECT_FALSE(meshPattern(*p, *p->gradedPanels("38"), 0.0f).isOk());
  EXPECT_FALSE(meshPattern(*p, *p->gradedPanels("38"), std::nanf("")).isOk());
}

}  // namespace
}  // namespace figurine::garment
