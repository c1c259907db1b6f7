// Placement, sewing, draping and fit on a synthetic body: a closed cylinder (girth 94.2 cm) with
// a cone widening above it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "cloth/fabric.hpp"
#include "garment/drape.hpp"

namespace figurine::garment {
namespace {

using Json = nlohmann::json;
constexpr float kBodyRadius_m = 0.15f;

// Surface of revolution around +y through profile (radius, height) pairs, bottom to top, with
// both ends closed at the axis; triangles counter-clockwise seen from outside.
Body revolvedBody() {
  const std::vector<glm::vec2> profile = {{0.0f, 0.30f}, {0.15f, 0.30f}, {0.15f, 0.50f},
                                          {0.15f, 0.70f}, {0.15f, 0.85f}, {0.15f, 1.00f},
                                          {0.20f, 1.05f}, {0.25f, 1.10f}, {0.0f, 1.10f}};
  const int seg = 40;
  Body b;
  for (const glm::vec2 pr : profile)
    for (int s = 0; s < seg; ++s) {
      const float a = 2.0f * 3.14159265f * s / seg;
      b.positions_m.emplace_back(pr.x * std::sin(a), pr.y, pr.x * std::cos(a));
    }
  for (std::uint32_t r = 0; r + 1 < profile.size(); ++r)
    for (std::uint32_t s = 0; s < static_cast<std::uint32_t>(seg); ++s) {
      const std::uint32_t s1 = (s + 1) % seg;
      const std::uint32_t a = r * seg + s, b1 = r * seg + s1, c = (r + 1) * seg + s, d = (r + 1) * seg + s1;
      b.triangles.insert(b.triangles.end(), {a, b1, d, a, d, c});
    }
  b.regions.push_back({"torso", {0.0f, 1.1f, 0.0f}, {0, 1, 0}, {0, 0, 1}, 0.25f});
  b.rings.push_back({"chest", {"torso"}, {0.0f, 0.9f, 0.0f}, {0, 1, 0},
                     2.0f * 3.14159265f * kBodyRadius_m});
  return b;
}

// A tube of the given girth, 30 cm long, wrapped around `region`.
Pattern tube(float girth_cm, const char* region = "torso") {
  const float w = girth_cm / 4.0f;
  Json j = Json::parse(R"({
    "format": "figurine-garment", "version": 1, "name": "tube", "sizes": ["S"], "base_size": "S",
    "fabric": {"areal_density_g_m2": 150, "bend_compliance": 0.05},
    "seams": [
      {"name": "left", "a": {"panel": "front", "from": 1, "to": 2},
                       "b": {"panel": "back", "from": 0, "to": 3, "reversed": true}},
      {"name": "right", "a": {"panel": "front", "from": 0, "to": 3, "reversed": true},
                        "b": {"panel": "back", "from": 1, "to": 2}}
    ]})");
  for (const char* side : {"front", "back"}) {
    Json p;
    p["name"] = side;
    p["points"] = Json::array({Json::array({-w, 0}), Json::array({w, 0}), Json::array({w, 30}),
                               Json::array({-w, 30})});
    p["placement"] = {{"region", region}, {"side", side}, {"anchor_y_cm", 30}};
    j["panels"].push_back(p);
  }
  auto r = parsePattern(j.dump(), "tube");
  EXPECT_TRUE(r.isOk()) << r.status().message();
  return *r;
}

DrapeOptions fastOptions() {
  DrapeOptions o;
  o.edge_cm = 4.0f;
  o.sew_frames = 60;
  o.max_settle_frames = 90;
  return o;
}

TEST(Drape, PlacementIsOutsideTheBody) {
  const Body body = revolvedBody();
  const Pattern p = tube(100.0f);
  auto mesh = meshPattern(p, *p.gradedPanels("S"), 4.0f);
  ASSERT_TRUE(mesh.isOk());
  auto placed = placePanels(p, "S", *mesh, body, 3.0f);
  ASSERT_TRUE(placed.isOk()) << placed.status().message();
  for (const glm::vec3& x : *placed)
    EXPECT_GT(std::hypot(x.x, x.z), 0.25f + 0.02f);
}

// A back leg panel reaching above the crotch (trousers' seat) is placed around the pelvis there,
// not on the leg's cylinder, which crosses the midline and would put the seat inside the buttocks.
TEST(Drape, LegPanelAboveTheCrotchIsPlacedAroundThePelvis) {
  Body body = revolvedBody();
  body.regions.push_back({"pelvis", {0.0f, 1.0f, 0.0f}, {0, 1, 0}, {0, 0, 1}, 0.20f});
  body.regions.push_back({"left_leg", {0.09f, 0.7f, 0.0f}, {0, 1, 0}, {0, 0, 1}, 0.09f});
  // The tube's top 30 cm (anchor at its bottom, y = 0) lies above the leg's anchor height.
  Pattern p = tube(60.0f, "left_leg");
  for (Panel& pn : p.panels) pn.placement.anchor_y_cm = 0.0f;
  auto mesh = meshPattern(p, *p.gradedPanels("S"), 4.0f);
  ASSERT_TRUE(mesh.isOk());
  const float clearance_cm = 3.0f;
  auto placed = placePanels(p, "S", *mesh, body, clearance_cm);
  ASSERT_TRUE(placed.isOk()) << placed.status().message();
  int above_blend = 0;
  const int back = p.panelIndex("back");
  for (std::size_t v = 0; v < placed->size(); ++v) {
    if (mesh->panel[v] != back) continue;       // the seat; front panels stay on the leg
    if (mesh->points_cm[v].y < 4.0f) continue;  // within the blend above the crotch
    ++above_blend;
    const glm::vec3 x = (*placed)[v];
    EXPECT_GE(std::hypot(x.x, x.z), 0.20f + clearance_cm * 0.01f - 1e-4f) << "vertex " << v;
  }
  EXPECT_GT(above_blend, 10);
  // Without a pelvis region the leg's cylinder (radius 0.09 + 0.03 m around x = 0.09) is used.
  body.regions.erase(body.regions.end() - 2);
  auto leg_only = placePanels(p, "S", *mesh, body, clearance_cm);
  ASSERT_TRUE(leg_only.isOk()) << leg_only.status().message();
  float nearest = 1e9f;
  for (std::size_t v = 0; v < leg_only->size(); ++v)
    if (mesh->panel[v] == back) nearest = std::min(nearest, std::hypot((*leg_only)[v].x, (*leg_only)[v].z));
  EXPECT_LT(nearest, 0.10f);
}

TEST(Drape, MissingRegionCannotBePlaced) {
  Body body = revolvedBody();
  body.regions[0].name = "pelvis";
  auto r = drape(tube(100.0f), "S", body, fastOptions());
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("cannot be placed"), std::string::npos) << r.status().message();
}

TEST(Drape, TightTubeIsTooTightLooseTubeIsLoose) {
  const Body body = revolvedBody();
  // The tight tube starts around the cylinder just below the cone; the loose one above the cone,
  // from where it falls onto it.
  Body below = body;
  below.regions[0].anchor_m.y = 1.0f;
  below.regions[0].radius_m = kBodyRadius_m;
  const DrapeOptions o = fastOptions();
  const Pattern tight_p = tube(84.0f), loose_p = tube(140.0f);
  auto tight = drape(tight_p, "S", below, o);
  ASSERT_TRUE(tight.isOk()) << tight.status().message();
  // Without gravity the loose tube stays where sewing closed it (on a straight cylinder nothing
  // could hold it up).
  DrapeOptions no_gravity = o;
  no_gravity.gravity = false;
  auto loose = drape(loose_p, "S", below, no_gravity);
  ASSERT_TRUE(loose.isOk()) << loose.status().message();
  const FitReport ft = measureFit(*tight, tight_p, body);
  const FitReport fl = measureFit(*loose, loose_p, body);
  ASSERT_EQ(ft.regions.size(), 1u);
  ASSERT_EQ(fl.regions.size(), 1u);
  EXPECT_EQ(ft.regions[0].verdict, "too_tight") << fitReportJson({ft});
  EXPECT_EQ(fl.regions[0].verdict, "loose") << fitReportJson({fl});
  EXPECT_GT(ft.regions[0].max_strain, fl.regions[0].max_strain + 0.02f);
  EXPECT_NEAR(ft.regions[0].body_girth_cm, 94.25f, 0.1f);

  // Independent of the solver: exact signed distances of every draped vertex to the body.
  for (const DrapedGarment* g : {&*tight, &*loose}) {
    const std::vector<float> sd = signedDistanceToBody(body, g->positions_m);
    float worst = 0.0f;
    for (float s : sd) worst = std::min(worst, s);
    EXPECT_GT(worst, -0.003f) << g->garment << ": a vertex lies " << -worst * 1000 << " mm inside";
  }
}

// A tube skirt on the straight part of the synthetic body: with anchoring its top edge (the
// waistband) is pinned round the "waist" ring and stays there; without, it slides down.
TEST(Drape, WaistbandHoldsAtTheWaist) {
  Body body = revolvedBody();
  const float waist_y = 0.85f;
  body.regions.push_back({"pelvis", {0.0f, waist_y, 0.0f}, {0, 1, 0}, {0, 0, 1}, kBodyRadius_m});
  body.rings.push_back({"waist", {"pelvis"}, {0.0f, waist_y, 0.0f}, {0, 1, 0},
                        2.0f * 3.14159265f * kBodyRadius_m});
  const Pattern p = tube(104.0f, "pelvis");
  auto topY = [](const DrapedGarment& g) {
    float sum = 0.0f;
    int n = 0;
    for (std::size_t v = 0; v < g.positions_m.size(); ++v)
      if (g.mesh.on_boundary[v] && g.mesh.points_cm[v].y > 29.9f) { sum += g.positions_m[v].y; ++n; }
    return n > 0 ? sum / static_cast<float>(n) : 0.0f;
  };
  DrapeOptions o = fastOptions();
  auto held = drape(p, "S", body, o);
  ASSERT_TRUE(held.isOk()) << held.status().message();
  EXPECT_FALSE(held->anchors.empty());
  EXPECT_NEAR(topY(*held), waist_y, 0.01f);
  o.anchor = false;
  auto loose = drape(p, "S", body, o);
  ASSERT_TRUE(loose.isOk()) << loose.status().message();
  EXPECT_TRUE(loose->anchors.empty());
  EXPECT_LT(topY(*loose), waist_y - 0.05f) << "without the waistband pins the tube should slide down";
  // Anchored, the tube does not stretch under its weight: the girth strain at the waist stays
  // within the tethers' slack.
  const FitReport fit = measureFit(*held, p, body);
  ASSERT_FALSE(fit.regions.empty());
  for (const RegionFit& r : fit.regions) EXPECT_LT(r.girth_strain, 0.02f) << r.region;
}

// The waistband's pins go round the waist by the band's rest length: on an oval waist (1.4:1)
// the edges between them are as long as on the flat pattern (within the ease stand-off). Sent
// radially out from where sewing left them, as before, they were spread by angle, which an oval
// turns into 17 % stretch at its ends and compression at its flat sides (the skirt 38's band,
// orange in the fit map over a waist that fits).
TEST(Drape, WaistbandPinsAreSpreadByRestLengthRoundAnOvalWaist) {
  Body body = revolvedBody();
  constexpr float kOval = 1.4f;
  for (glm::vec3& x : body.positions_m) x.x *= kOval;
  const float a = kBodyRadius_m * kOval, b = kBodyRadius_m;
  // Ramanujan's approximation of the ellipse perimeter.
  const float girth = 3.14159265f * (3.0f * (a + b) - std::sqrt((3.0f * a + b) * (a + 3.0f * b)));
  const float waist_y = 0.85f;
  body.regions[0].radius_m = a;
  body.regions.push_back({"pelvis", {0.0f, waist_y, 0.0f}, {0, 1, 0}, {0, 0, 1}, a});
  body.rings.push_back({"waist", {"pelvis"}, {0.0f, waist_y, 0.0f}, {0, 1, 0}, girth});
  const Pattern p = tube(girth * 100.0f + 4.0f, "pelvis");
  DrapeOptions o = fastOptions();
  o.edge_cm = 3.0f;
  auto g = drape(p, "S", body, o);
  ASSERT_TRUE(g.isOk()) << g.status().message();
  ASSERT_GE(g->anchors.size(), 16u);
  std::vector<std::uint8_t> pinned(g->positions_m.size(), 0);
  for (std::uint32_t v : g->anchors) pinned[v] = 1;
  float lo = 1e9f, hi = -1e9f;
  int edges = 0;
  for (const cloth::DistanceConstraint& c : g->fabric->constraints(cloth::Phase::kStretch)) {
    if (!pinned[c.i] || !pinned[c.j] || !(c.rest_length_m > 0.0f)) continue;
    const float e = glm::length(g->positions_m[c.i] - g->positions_m[c.j]) / c.rest_length_m - 1.0f;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
    ++edges;
  }
  ASSERT_GT(edges, 10);
  EXPECT_GT(lo, -0.04f) << "an edge between two pins is compressed";
  EXPECT_LT(hi, 0.04f) << "an edge between two pins is stretched";
}

TEST(Drape, SeamsAreClosedAfterSewing) {
  const Body body = revolvedBody();
  const Pattern p = tube(110.0f);
  auto g = drape(p, "S", body, fastOptions());
  ASSERT_TRUE(g.isOk()) << g.status().message();
  for (const auto& pr : g->mesh.seam_pairs)
    EXPECT_LT(glm::length(g->positions_m[pr[0]] - g->positions_m[pr[1]]), 1e-6f);
  EXPECT_LT(g->welded_count, g->mesh.points_cm.size());
}

// The drape is a pure function of its inputs: the same garment draped twice, and on 1 or 2 solver
// threads, gives bit-identical positions (load on the machine cannot change a result).
TEST(Drape, IsDeterministicForAnyThreadCount) {
  const Body body = revolvedBody();
  const Pattern p = tube(110.0f);
  DrapeOptions o = fastOptions();
  o.edge_cm = 3.0f;  // 300+ particles: enough for the solver to split its passes over threads
  auto a = drape(p, "S", body, o);
  auto b = drape(p, "S", body, o);
  o.threads = 2;
  auto c = drape(p, "S", body, o);
  ASSERT_TRUE(a.isOk() && b.isOk() && c.isOk());
  ASSERT_GT(a->positions_m.size(), 256u);
  EXPECT_EQ(a->frames, c->frames);
  for (std::size_t v = 0; v < a->positions_m.size(); ++v) {
    ASSERT_EQ(a->positions_m[v], b->positions_m[v]) << "vertex " << v << " differs between two runs";
    ASSERT_EQ(a->positions_m[v], c->positions_m[v]) << "vertex " << v << " differs between 1 and 2 threads";
  }
}

// Mean angle (degrees) between the normals of two welded triangles sharing an edge, over the
// edges on a seam (seam = true) or inside the panels (false): how sharply the garment folds there.
float meanFold(const DrapedGarment& g, bool seam) {
  const auto& T = g.mesh.triangles;
  const auto& X = g.positions_m;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edges;  // welded edge -> triangles
  std::vector<std::uint8_t> sewn(X.size(), 0);
  for (const auto& pr : g.mesh.seam_pairs) sewn[g.weld[pr[0]]] = sewn[g.weld[pr[1]]] = 1;
  for (std::size_t t = 0; t + 2 < T.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = g.weld[T[t + e]], b = g.weld[T[t + (e + 1) % 3]];
      edges[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  auto normal = [&](std::size_t t) {
    return glm::normalize(glm::cross(X[T[t + 1]] - X[T[t]], X[T[t + 2]] - X[T[t]]));
  };
  float sum = 0.0f;
  int count = 0;
  for (const auto& [e, ts] : edges) {
    if (ts.size() != 2) continue;
    // A seam edge joins two panels: both its ends sewn and its triangles on different panels.
    const bool on_seam = sewn[e.first] && sewn[e.second] &&
                         g.mesh.panel[T[ts[0]]] != g.mesh.panel[T[ts[1]]];
    if (on_seam != seam) continue;
    const float c = std::clamp(glm::dot(normal(ts[0]), normal(ts[1])), -1.0f, 1.0f);
    sum += std::acos(c) * 180.0f / 3.14159265f;
    ++count;
  }
  return count > 0 ? sum / static_cast<float>(count) : 0.0f;
}

// Bending continues across a sewn seam (DrapeOptions::seam_bending): a loose tube hanging on the
// body's cone folds at its side seams no more sharply than inside its panels. As free hinges the
// seams folded into ridges standing out from the garment (a skirt's side seams 1.3 cm), which
// caught a T-shirt's hem draped over them.
TEST(Drape, SeamsBendLikeTheClothBesideThem) {
  const Body body = revolvedBody();
  const Pattern p = tube(140.0f);
  DrapeOptions o = fastOptions();
  o.edge_cm = 3.0f;
  auto bent = drape(p, "S", body, o);
  o.seam_bending = false;
  auto hinged = drape(p, "S", body, o);
  ASSERT_TRUE(bent.isOk()) << bent.status().message();
  ASSERT_TRUE(hinged.isOk()) << hinged.status().message();
  // Measured: 18.1° at the seams, 20.6° in the panels; hinged 38.3° against 22.5° (before the
  // contact thickness was the fabric's, 1.5 cm of self-contact at these 3 cm edges pushed the
  // cloth beside a seam off the panel across it: 15.8° / 16.1° bent, 58.8° / 18.1° hinged).
  EXPECT_LT(meanFold(*bent, true), 1.5f * meanFold(*bent, false))
      << meanFold(*bent, true) << "° at the seams against " << meanFold(*bent, false) << "° in the panels";
  EXPECT_GT(meanFold(*hinged, true), 1.5f * meanFold(*hinged, false))
      << "the fold measure cannot see a hinge: " << meanFold(*hinged, true) << "° against " << meanFold(*hinged, false) << "°";
}

// A tube skirt pinned at the waist hangs and comes to rest: the drape stops before its frame
// limit, and the rest it reports is real (positions no longer drift between the window's ends).
TEST(Drape, EndsAtRestBeforeTheFrameLimit) {
  Body body = revolvedBody();
  body.regions.push_back({"pelvis", {0.0f, 0.85f, 0.0f}, {0, 1, 0}, {0, 0, 1}, kBodyRadius_m});
  body.rings.push_back({"waist", {"pelvis"}, {0.0f, 0.85f, 0.0f}, {0, 1, 0}, 2.0f * 3.14159265f * kBodyRadius_m});
  DrapeOptions o = fastOptions();
  o.max_settle_frames = 400;
  auto g = drape(tube(104.0f, "pelvis"), "S", body, o);
  ASSERT_TRUE(g.isOk()) << g.status().message();
  EXPECT_TRUE(g->settled) << "drift " << g->final_drift_speed_m_s << " m/s after " << g->frames << " frames";
  EXPECT_LT(g->settle_frames, o.max_settle_frames);
  EXPECT_LT(g->final_drift_speed_m_s, o.rest_speed_m_s);
  ASSERT_EQ(g->final_speed_m_s.size(), g->positions_m.size());
  DrapeOptions bad = o;
  bad.rest_frames = 0;
  EXPECT_FALSE(drape(tube(104.0f, "pelvis"), "S", body, bad).isOk());
}

TEST(Drape, FitReportJsonHasTheDocumentedShape) {
  FitReport r;
  r.garment = "tshirt";
  r.size = "38";
  r.regions.push_back({"chest", 96.04f, 88.0f, 8.04f, 0.0123f, "fits"});
  r.max_penetration_mm = 1.26f;
  const Json j = Json::parse(fitReportJson({r}));
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j[0]["garment"], "tshirt");
  EXPECT_EQ(j[0]["size"], "38");
  EXPECT_DOUBLE_EQ(j[0]["regions"][0]["ease_cm"].get<double>(), 8.0);
  EXPECT_EQ(j[0]["regions"][0]["verdict"], "fits");
  EXPECT_DOUBLE_EQ(j[0]["max_penetration_mm"].get<double>(), 1.3);
}

// The fit map's colours follow the too-tight girth strain threshold: blue without stretch, green
// up to the threshold (fits), orange just beyond it, red at twice it; a tighter threshold moves them.
TEST(Drape, FitMapColoursFollowTheVerdictThreshold) {
  const FitThresholds th;
  const float t = th.tight_girth_strain;
  auto isBlue = [](glm::vec3 c) { return c.b > 0.8f && c.r < 0.2f; };
  auto isGreen = [](glm::vec3 c) { return c.g > 0.8f && c.r < 0.2f && c.b < 0.3f; };
  auto isRed = [](glm::vec3 c) { return c.r > 0.8f && c.g < 0.1f; };
  EXPECT_TRUE(isBlue(fitMapColour(-0.02f, th)));
  EXPECT_TRUE(isBlue(fitMapColour(0.0f, th)));
  EXPECT_TRUE(isBlue(fitMapColour(std::nanf(""), th)));
  EXPECT_TRUE(isGreen(fitMapColour(0.5f * t, th)));
  EXPECT_TRUE(isGreen(fitMapColour(t, th)));
  const glm::vec3 above = fitMapColour(t * 1.01f, th);
  EXPECT_GT(above.r, 0.9f) << "just beyond the threshold must not look green";
  EXPECT_TRUE(isRed(fitMapColour(2.0f * t, th)));
  EXPECT_TRUE(isRed(fitMapColour(10.0f * t, th)));
  FitThresholds strict = th;
  strict.tight_girth_strain = 0.5f * t;
  EXPECT_GT(fitMapColour(t, strict).r, 0.8f);
}

TEST(Drape, RejectsBadOptions) {
  DrapeOptions o = fastOptions();
  o.dt_s = 0.0f;
  EXPECT_FALSE(drape(tube(100.0f), "S", revolvedBody(), o).isOk());
  o = fastOptions();
  EXPECT_FALSE(drape(tube(100.0f), "XL", revolvedBody(), o).isOk());
}

}  // namespace
}  // namespace figurine::garment
