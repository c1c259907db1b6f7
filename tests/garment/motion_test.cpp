// Garments on a moving body (garment/motion.hpp) on synthetic bodies: the frame checks find
// penetration, tunnelling and explosions they are shown; a tight tube stays on a torso that sways
// and turns, and on a thin limb that swings fast; every bad input is rejected with a clear message.
// (The shipped T-shirt and skirt on the default female figurine through the generated clips are
// tested end to end in tests/apps/animate_test.cpp, where avatar skinning is available.)
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "cloth/fabric.hpp"
#include "garment/motion.hpp"

namespace figurine::garment {
namespace {

using Json = nlohmann::json;
constexpr float kPi = 3.14159265f;

// Closed surface of revolution around +y through (radius, height) pairs, bottom to top (both
// ends at the axis), counter-clockwise seen from outside.
Body revolved(const std::vector<glm::vec2>& profile, int seg, const char* region, float anchor_y, float radius) {
  Body b;
  for (const glm::vec2 pr : profile)
    for (int s = 0; s < seg; ++s) {
      const float a = 2.0f * kPi * static_cast<float>(s) / static_cast<float>(seg);
      b.positions_m.emplace_back(pr.x * std::sin(a), pr.y, pr.x * std::cos(a));
    }
  const auto n = static_cast<std::uint32_t>(seg);
  for (std::uint32_t r = 0; r + 1 < profile.size(); ++r)
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t s1 = (s + 1) % n;
      const std::uint32_t a = r * n + s, b1 = r * n + s1, c = (r + 1) * n + s, d = (r + 1) * n + s1;
      b.triangles.insert(b.triangles.end(), {a, b1, d, a, d, c});
    }
  b.regions.push_back({region, {0.0f, anchor_y, 0.0f}, {0, 1, 0}, {0, 0, 1}, radius});
  return b;
}

// A torso: a cylinder of radius 15 cm widening into shoulders at the top.
Body torso() {
  return revolved({{0.0f, 0.30f}, {0.15f, 0.30f}, {0.15f, 0.50f}, {0.15f, 0.70f}, {0.15f, 0.85f},
                   {0.15f, 1.00f}, {0.20f, 1.05f}, {0.25f, 1.10f}, {0.0f, 1.10f}},
                  40, "torso", 1.0f, 0.15f);
}

// A limb: a vertical cylinder of radius 5 cm, 40 cm long.
Body limb() {
  std::vector<glm::vec2> profile = {{0.0f, 0.60f}};
  for (int i = 0; i <= 8; ++i) profile.push_back({0.05f, 0.60f + 0.05f * static_cast<float>(i)});
  profile.push_back({0.0f, 1.00f});
  return revolved(profile, 24, "torso", 0.92f, 0.05f);
}

// A tube of the given girth and length (two panels sewn at both sides), placed on `region`.
Pattern tube(float girth_cm, float length_cm, const char* region = "torso") {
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
    p["points"] = Json::array({Json::array({-w, 0}), Json::array({w, 0}), Json::array({w, length_cm}),
                               Json::array({-w, length_cm})});
    p["placement"] = {{"region", region}, {"side", side}, {"anchor_y_cm", length_cm}};
    j["panels"].push_back(p);
  }
  auto r = parsePattern(j.dump(), "tube");
  EXPECT_TRUE(r.isOk()) << r.status().message();
  return *r;
}

DrapedGarment drapeTube(const Pattern& p, const Body& body, float edge_cm) {
  DrapeOptions o;
  o.edge_cm = edge_cm;
  o.sew_frames = 60;
  o.max_settle_frames = 60;
  auto g = drape(p, "S", body, o);
  EXPECT_TRUE(g.isOk()) << g.status().message();
  return std::move(*g);
}

std::vector<glm::vec3> transformed(const std::vector<glm::vec3>& p, const glm::mat4& m) {
  std::vector<glm::vec3> out;
  out.reserve(p.size());
  for (const glm::vec3& x : p) out.emplace_back(m * glm::vec4(x, 1.0f));
  return out;
}

struct RunFigures {
  int frames = 0;
  float max_penetration_m = 0.0f;
  int penetrating = 0, tunnelled = 0;
  bool exploded = false;
  float max_axis_distance_m = 0.0f;  // garment centroid from the moving body axis, horizontally
};

// Plays the rigid body motion `pose(t)` for `seconds` at 30 fps, checking every frame.
template <class Pose>
RunFigures play(const DrapedGarment& g, const Pattern& p, const Body& body, float seconds, Pose pose,
                const MotionOptions& options = {}) {
  RunFigures f;
  auto motion = GarmentMotion::create(g, p, body, options);
  EXPECT_TRUE(motion.isOk()) << motion.status().message();
  MotionCheckOptions co;
  co.allowed_depth_m = motion->skinOffsetM();
  auto check = MotionCheck::create(body.triangles, g.fabric, co);
  EXPECT_TRUE(check.isOk()) << check.status().message();
  EXPECT_TRUE(check->begin(body.positions_m, motion->positions()).isOk());
  const float dt = 1.0f / 30.0f;
  for (int k = 1; k * dt <= seconds + 1e-4f; ++k) {
    const glm::mat4 m = pose(static_cast<float>(k) * dt);
    const std::vector<glm::vec3> x = transformed(body.positions_m, m);
    const core::Status s = motion->advance(x, dt);
    EXPECT_TRUE(s.isOk()) << "frame " << k << ": " << s.message();
    if (!s) break;
    auto fc = check->check(x, motion->positions());
    EXPECT_TRUE(fc.isOk()) << fc.status().message();
    f.max_penetration_m = std::max(f.max_penetration_m, fc->max_penetration_m);
    f.penetrating += fc->penetrating;
    f.tunnelled += fc->tunnelled;
    f.exploded = f.exploded || fc->exploded;
    glm::vec3 c(0.0f);
    for (const glm::vec3& q : motion->positions()) c += q;
    c /= static_cast<float>(motion->positions().size());
    const glm::vec3 axis_point = m * glm::vec4(0.0f, c.y, 0.0f, 1.0f);
    f.max_axis_distance_m = std::max(f.max_axis_distance_m, glm::length(glm::vec2(c.x - axis_point.x, c.z - axis_point.z)));
    ++f.frames;
  }
  return f;
}

// ---- MotionCheck on hand-placed points ------------------------------------------------------

TEST(MotionCheck, OutsidePointsPassInsidePointsPenetrate) {
  const Body body = limb();
  auto check = MotionCheck::create(body.triangles, nullptr);
  ASSERT_TRUE(check.isOk()) << check.status().message();
  const std::vector<glm::vec3> outside = {{0.07f, 0.8f, 0.0f}, {0.0f, 0.75f, -0.06f}};
  ASSERT_TRUE(check->begin(body.positions_m, outside).isOk());
  auto a = check->check(body.positions_m, outside);
  ASSERT_TRUE(a.isOk());
  EXPECT_EQ(a->penetrating, 0);
  EXPECT_EQ(a->tunnelled, 0);
  EXPECT_FLOAT_EQ(a->max_penetration_m, 0.0f);
  EXPECT_TRUE(a->ok());
  // One point 1 cm inside, towards a corner of the 24-sided section (radius 5 cm): its depth is
  // 1 cm times cos(7.5 deg) to the two faces meeting there.
  const std::vector<glm::vec3> inside = {{0.07f, 0.8f, 0.0f}, {0.0f, 0.75f, -0.04f}};
  auto b = check->check(body.positions_m, inside);
  ASSERT_TRUE(b.isOk());
  EXPECT_EQ(b->penetrating, 1);
  EXPECT_NEAR(b->max_penetration_m, 0.01f * std::cos(kPi / 24.0f), 0.0005f);
  EXPECT_FALSE(b->ok());
}

TEST(MotionCheck, FindsAPointTheLimbPassedThrough) {
  const Body body = limb();
  auto check = MotionCheck::create(body.triangles, nullptr);
  ASSERT_TRUE(check.isOk());
  // Two points 3 cm left of the limb (-x).
  const std::vector<glm::vec3> start = {{-0.08f, 0.8f, 0.0f}, {-0.08f, 0.7f, 0.0f}};
  ASSERT_TRUE(check->begin(body.positions_m, start).isOk());
  // The limb moves 16 cm to the left: the first point stays (the limb went through it, now it is
  // 3 cm right of the limb); the second moves with the limb.
  const auto moved = transformed(body.positions_m, glm::translate(glm::mat4(1.0f), {-0.16f, 0.0f, 0.0f}));
  const std::vector<glm::vec3> after = {{-0.08f, 0.8f, 0.0f}, {-0.24f, 0.7f, 0.0f}};
  auto fc = check->check(moved, after);
  ASSERT_TRUE(fc.isOk()) << fc.status().message();
  EXPECT_EQ(fc->tunnelled, 1);
  EXPECT_EQ(fc->penetrating, 0);
  // The next frame starts from the new anchors: nothing moves, nothing tunnels.
  auto again = check->check(moved, after);
  ASSERT_TRUE(again.isOk());
  EXPECT_EQ(again->tunnelled, 0);
}

TEST(MotionCheck, ASlideRoundTheLimbIsNotATunnel) {
  // A point 3 mm outside the limb (radius 5 cm) slides 45 degrees round it between two frames:
  // the straight path from its anchor cuts a chord ~2 cm long but only ~1.5 mm deep under the
  // surface (below tunnel_min_depth_m). With the depth rule off (0) the same chord counts.
  const Body body = limb();
  const float r = 0.053f, a = 0.25f * kPi;
  const std::vector<glm::vec3> start = {{r, 0.8f, 0.0f}};
  const std::vector<glm::vec3> slid = {{r * std::cos(a), 0.8f, r * std::sin(a)}};
  auto check = MotionCheck::create(body.triangles, nullptr);
  ASSERT_TRUE(check.isOk());
  ASSERT_TRUE(check->begin(body.positions_m, start).isOk());
  auto fc = check->check(body.positions_m, slid);
  ASSERT_TRUE(fc.isOk()) << fc.status().message();
  EXPECT_EQ(fc->tunnelled, 0);
  EXPECT_EQ(fc->penetrating, 0);
  MotionCheckOptions lengths_only;
  lengths_only.tunnel_min_depth_m = 0.0f;
  lengths_only.tunnel_min_depth_fraction = 0.0f;
  auto strict = MotionCheck::create(body.triangles, nullptr, lengths_only);
  ASSERT_TRUE(strict.isOk());
  ASSERT_TRUE(strict->begin(body.positions_m, start).isOk());
  auto fs = strict->check(body.positions_m, slid);
  ASSERT_TRUE(fs.isOk());
  EXPECT_EQ(fs->tunnelled, 1);
}

TEST(MotionCheck, ALongSlideRoundTheLimbIsNotATunnelAPassThroughItIs) {
  // A point 3 mm outside the limb slides 100 degrees round it between two frames: its straight
  // path's inside stretch is ~1.8 cm deep in the middle (over tunnel_min_depth_m), but that is
  // 2d / (d + e) = 1 - cos(50 deg) = 0.36 of the limb's half-thickness: a chord, not a pass.
  const Body body = limb();
  const float r = 0.053f, a = 100.0f * kPi / 180.0f;
  const std::vector<glm::vec3> start = {{r, 0.8f, 0.0f}, {-0.08f, 0.8f, 0.0f}};
  const std::vector<glm::vec3> slid = {{r * std::cos(a), 0.8f, r * std::sin(a)}, {-0.08f, 0.8f, 0.0f}};
  auto check = MotionCheck::create(body.triangles, nullptr);
  ASSERT_TRUE(check.isOk());
  ASSERT_TRUE(check->begin(body.positions_m, start).isOk());
  auto fc = check->check(body.positions_m, slid);
  ASSERT_TRUE(fc.isOk()) << fc.status().message();
  EXPECT_EQ(fc->tunnelled, 0);
  // The depth rule alone (fraction 0) counts the same chord.
  MotionCheckOptions depth_only;
  depth_only.tunnel_min_depth_fraction = 0.0f;
  auto strict = MotionCheck::create(body.triangles, nullptr, depth_only);
  ASSERT_TRUE(strict.isOk());
  ASSERT_TRUE(strict->begin(body.positions_m, start).isOk());
  auto fs = strict->check(body.positions_m, slid);
  ASSERT_TRUE(fs.isOk());
  EXPECT_EQ(fs->tunnelled, 1);
  // The limb moves 16 cm left through the second point, a quarter radius off its axis (z = 1.25
  // cm): the path's middle is 3.75 cm deep of a 5 cm half-thickness (ratio 0.75), a tunnel.
  const std::vector<glm::vec3> beside = {{r, 0.8f, 0.0f}, {-0.08f, 0.8f, 0.0125f}};
  ASSERT_TRUE(check->begin(body.positions_m, beside).isOk());
  const auto moved = transformed(body.positions_m, glm::translate(glm::mat4(1.0f), {-0.16f, 0.0f, 0.0f}));
  const std::vector<glm::vec3> after = {{r - 0.16f, 0.8f, 0.0f}, {-0.08f, 0.8f, 0.0125f}};
  auto through = check->check(moved, after);
  ASSERT_TRUE(through.isOk());
  EXPECT_EQ(through->tunnelled, 1);
  ASSERT_EQ(through->tunnelled_vertices.size(), 1u);
  EXPECT_EQ(through->tunnelled_vertices[0], 1u);
}

TEST(MotionCheck, FindsAnExplodedGarment) {
  auto fabric = cloth::Fabric::build(cloth::gridFabricDesc(4, 4, 0.3f, 0.3f, 0.15f));
  ASSERT_TRUE(fabric.isOk()) << fabric.status().message();
  auto shared = std::make_shared<const cloth::Fabric>(std::move(*fabric));
  const Body body = limb();
  auto check = MotionCheck::create(body.triangles, shared);
  ASSERT_TRUE(check.isOk());
  std::vector<glm::vec3> x(shared->restPositions().begin(), shared->restPositions().end());
  for (glm::vec3& p : x) p += glm::vec3(0.5f, 0.0f, 0.0f);  // well away from the limb
  ASSERT_TRUE(check->begin(body.positions_m, x).isOk());
  auto rest = check->check(body.positions_m, x);
  ASSERT_TRUE(rest.isOk());
  EXPECT_NEAR(rest->max_edge_ratio, 1.0f, 1e-4f);
  EXPECT_FALSE(rest->exploded);
  x[0] += glm::vec3(0.0f, 1.0f, 0.0f);  // one particle flung 1 m away
  auto blown = check->check(body.positions_m, x);
  ASSERT_TRUE(blown.isOk());
  EXPECT_GT(blown->max_edge_ratio, 3.0f);
  EXPECT_TRUE(blown->exploded);
  x[1].x = std::nanf("");
  auto nan = check->check(body.positions_m, x);
  ASSERT_TRUE(nan.isOk());
  EXPECT_FALSE(nan->finite);
  EXPECT_TRUE(nan->exploded);
}

TEST(MotionCheck, RejectsBadInput) {
  const Body body = limb();
  MotionCheckOptions o;
  o.max_edge_ratio = 1.0f;
  auto r = MotionCheck::create(body.triangles, nullptr, o);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("max_edge_ratio = 1"), std::string::npos) << r.status().message();
  o = {};
  o.tunnel_min_depth_m = -0.001f;
  r = MotionCheck::create(body.triangles, nullptr, o);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("tunnel_min_depth_m"), std::string::npos) << r.status().message();
  o = {};
  o.tunnel_min_depth_fraction = 1.5f;
  r = MotionCheck::create(body.triangles, nullptr, o);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("tunnel_min_depth_fraction = 1.5"), std::string::npos) << r.status().message();
  auto empty = MotionCheck::create({}, nullptr);
  ASSERT_FALSE(empty.isOk());
  EXPECT_NE(empty.status().message().find("multiple of 3"), std::string::npos) << empty.status().message();
  auto check = MotionCheck::create(body.triangles, nullptr);
  ASSERT_TRUE(check.isOk());
  const std::vector<glm::vec3> pts = {{0.2f, 0.8f, 0.0f}};
  auto early = check->check(body.positions_m, pts);
  ASSERT_FALSE(early.isOk());
  EXPECT_NE(early.status().message().find("before begin"), std::string::npos);
  const std::vector<glm::vec3> few(body.positions_m.begin(), body.positions_m.begin() + 10);
  const core::Status s = check->begin(few, pts);
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("10 positions given"), std::string::npos) << s.message();
}

// ---- GarmentMotion on moving synthetic bodies ------------------------------------------------

TEST(GarmentMotion, TightTubeStaysOnASwayingTurningTorso) {
  Body body = torso();
  body.regions[0].anchor_m.y = 1.0f;
  const Pattern p = tube(84.0f, 30.0f);
  const DrapedGarment g = drapeTube(p, body, 4.0f);
  // Sway 8 cm sideways at 1 Hz while turning 90 degrees over the second.
  const RunFigures f = play(g, p, body, 1.0f, [](float t) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), {0.08f * std::sin(2.0f * kPi * t), 0.0f, 0.0f});
    return glm::rotate(m, 0.5f * kPi * std::min(t, 1.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  });
  EXPECT_EQ(f.frames, 30);
  EXPECT_EQ(f.penetrating, 0) << "deepest " << f.max_penetration_m * 1e3f << " mm";
  EXPECT_EQ(f.tunnelled, 0);
  EXPECT_FALSE(f.exploded);
  EXPECT_LT(f.max_axis_distance_m, 0.02f);  // the tube went with the torso
}

TEST(GarmentMotion, SleeveStaysOnAFastLimb) {
  const Body body = limb();
  const Pattern p = tube(28.0f, 20.0f);
  const DrapedGarment g = drapeTube(p, body, 2.5f);
  // The limb swings 12 cm sideways at 2.5 Hz: up to 1.9 m/s, 6 cm per 30 fps frame, more than
  // its radius, so only the swept collider keeps the sleeve on.
  const RunFigures f = play(g, p, body, 0.8f, [](float t) {
    return glm::translate(glm::mat4(1.0f), {0.12f * std::sin(2.0f * kPi * 2.5f * t), 0.0f, 0.0f});
  });
  EXPECT_EQ(f.frames, 24);
  EXPECT_EQ(f.penetrating, 0) << "deepest " << f.max_penetration_m * 1e3f << " mm";
  EXPECT_EQ(f.tunnelled, 0);
  EXPECT_FALSE(f.exploded);
  EXPECT_LT(f.max_axis_distance_m, 0.02f);
}

TEST(GarmentMotion, SleeveStaysOnAFastLimbWithBodyPointContacts) {
  // The same swing with the body-vertex pass on (cloth::MotionContact inside the substep loop):
  // it must not push the sleeve into the limb or make it tunnel.
  const Body body = limb();
  const Pattern p = tube(28.0f, 20.0f);
  const DrapedGarment g = drapeTube(p, body, 2.5f);
  MotionOptions o;
  o.body_point_contacts = true;
  const RunFigures f = play(
      g, p, body, 0.8f,
      [](float t) { return glm::translate(glm::mat4(1.0f), {0.12f * std::sin(2.0f * kPi * 2.5f * t), 0.0f, 0.0f}); }, o);
  EXPECT_EQ(f.frames, 24);
  EXPECT_EQ(f.penetrating, 0) << "deepest " << f.max_penetration_m * 1e3f << " mm";
  EXPECT_EQ(f.tunnelled, 0);
  EXPECT_FALSE(f.exploded);
  EXPECT_LT(f.max_axis_distance_m, 0.02f);
}

TEST(GarmentMotion, SleeveStaysOnAFastLimbWithBodyPointContactsAfterEachStep) {
  // The first version of the pass (once after each cloth step instead of inside the substeps).
  const Body body = limb();
  const Pattern p = tube(28.0f, 20.0f);
  const DrapedGarment g = drapeTube(p, body, 2.5f);
  MotionOptions o;
  o.body_point_contacts = true;
  o.body_point_contacts_per_substep = false;
  const RunFigures f = play(
      g, p, body, 0.8f,
      [](float t) { return glm::translate(glm::mat4(1.0f), {0.12f * std::sin(2.0f * kPi * 2.5f * t), 0.0f, 0.0f}); }, o);
  EXPECT_EQ(f.penetrating, 0) << "deepest " << f.max_penetration_m * 1e3f << " mm";
  EXPECT_EQ(f.tunnelled, 0);
  EXPECT_FALSE(f.exploded);
}

// A torso with an arm beside it (a vertical cylinder of radius 5 cm, 6 cm from the torso at
// rest): the arm then presses onto the torso's side, leaving a gap of `gap_m` between the two
// surfaces, and holds there. Every particle must end outside both parts; where the gap is below
// twice the skin offset that is only possible midway between them.
struct Pinch {
  float worst_inside_m = 0.0f;  // deepest particle inside either part, over the last frames
  int pinched = 0;              // particle-substeps the pinch pass moved
};

Pinch pressArmOntoTorso(bool resolve, float gap_m) {
  const Body t = torso();
  constexpr float kArmR = 0.05f, kRestX = 0.15f + 0.06f + kArmR;
  std::vector<glm::vec2> profile = {{0.0f, 0.62f}};
  for (int i = 0; i <= 8; ++i) profile.push_back({kArmR, 0.62f + 0.05f * static_cast<float>(i)});
  profile.push_back({0.0f, 1.02f});
  Body arm = revolved(profile, 24, "arm", 1.0f, kArmR);
  for (glm::vec3& p : arm.positions_m) p.x += kRestX;
  Body body = t;
  const auto base = static_cast<std::uint32_t>(body.positions_m.size());
  body.positions_m.insert(body.positions_m.end(), arm.positions_m.begin(), arm.positions_m.end());
  for (std::uint32_t i : arm.triangles) body.triangles.push_back(base + i);
  const Pattern p = tube(90.0f, 30.0f);
  const DrapedGarment g = drapeTube(p, body, 2.5f);
  MotionOptions o;
  o.resolve_pinches = resolve;
  auto motion = GarmentMotion::create(g, p, body, o);
  EXPECT_TRUE(motion.isOk()) << motion.status().message();
  Pinch r;
  if (!motion.isOk()) return r;
  // The torso's 40-sided section is flat between its corners: the arm touches a face's middle
  // (at angle 0, +x is a corner; the face centred on +x lies at angle pi/40 off, so press along
  // the face normal there) at its inscribed radius.
  const float face = kPi / 40.0f;
  const glm::vec3 dir(std::sin(kPi / 2.0f - face) , 0.0f, std::cos(kPi / 2.0f - face));
  const float inscribed = 0.15f * std::cos(face);
  const glm::vec3 rest_c(kRestX, 0.0f, 0.0f), press_c = dir * (inscribed + gap_m + kArmR * std::cos(kPi / 24.0f));
  const float dt = 1.0f / 30.0f;
  for (int k = 1; k <= 21; ++k) {
    const float s = std::min(1.0f, static_cast<float>(k) / 12.0f);  // press over 0.4 s, hold 0.3 s
    const glm::vec3 c = rest_c + (press_c - rest_c) * (s * s * (3.0f - 2.0f * s));
    std::vector<glm::vec3> x = body.positions_m;
    Body posed_arm = arm;
    for (std::size_t i = 0; i < arm.positions_m.size(); ++i) {
      posed_arm.positions_m[i] = arm.positions_m[i] - rest_c + c;
      x[base + i] = posed_arm.positions_m[i];
    }
    const core::Status st = motion->advance(x, dt);
    EXPECT_TRUE(st.isOk()) << st.message();
    if (!st) return r;
    r.pinched += motion->lastTimings().pinched;
    if (k < 14) continue;
    const std::vector<glm::vec3> cloth(motion->positions().begin(), motion->positions().end());
    for (const Body* part : {&t, static_cast<const Body*>(&posed_arm)})
      for (float d : signedDistanceToBody(*part, cloth, 0.1f)) r.worst_inside_m = std::max(r.worst_inside_m, -d);
  }
  return r;
}

TEST(GarmentMotion, ClothPinchedBetweenArmAndTorsoStaysOutsideBoth) {
  // 1 mm between the surfaces: with the pinch pass every particle ends outside both parts (the
  // midpoint is 0.5 mm from each; 0.3 mm allows for the faceted arm's corners).
  const Pinch on = pressArmOntoTorso(true, 0.001f);
  EXPECT_GT(on.pinched, 0);
  EXPECT_LE(on.worst_inside_m, 0.0003f) << "deepest " << on.worst_inside_m * 1e3f << " mm";
  // Without it the solver's collider pass leaves the pinched particles where the last projection
  // put them: at the skin offset (3 mm) from one part, so 2 mm inside the other.
  const Pinch off = pressArmOntoTorso(false, 0.001f);
  EXPECT_EQ(off.pinched, 0);
  EXPECT_GT(off.worst_inside_m, 0.001f) << "deepest " << off.worst_inside_m * 1e3f << " mm";
}

// A loose tube (a skirt 6 cm wider than the hips) on a straight "pelvis" with a waist ring:
// drape() pins its waistband round the waist; on the moving body (bobbing 4 cm at 1.5 Hz while
// swaying) the pinned band rides with the waist, a free one slides down the straight body.
float waistbandDrop(bool pin) {
  Body body = revolved({{0.0f, 0.30f}, {0.12f, 0.30f}, {0.12f, 0.50f}, {0.12f, 0.70f}, {0.12f, 0.85f},
                        {0.12f, 1.00f}, {0.12f, 1.05f}, {0.0f, 1.05f}},
                       40, "pelvis", 1.0f, 0.12f);
  body.rings.push_back({"waist", {"pelvis"}, {0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 2.0f * kPi * 0.12f});
  const Pattern p = tube(2.0f * kPi * 12.0f + 6.0f, 25.0f, "pelvis");
  const DrapedGarment g = drapeTube(p, body, 3.0f);
  EXPECT_FALSE(g.anchors.empty());
  MotionOptions o;
  o.pin_waistband = pin;
  auto motion = GarmentMotion::create(g, p, body, o);
  EXPECT_TRUE(motion.isOk()) << motion.status().message();
  if (!motion.isOk() || g.anchors.empty()) return 0.0f;
  auto bandY = [&](std::span<const glm::vec3> x) {
    float y = 0.0f;
    for (std::uint32_t a : g.anchors) y += x[a].y;
    return y / static_cast<float>(g.anchors.size());
  };
  const float rest_y = bandY(motion->positions());
  const float dt = 1.0f / 30.0f;
  glm::vec3 shift(0.0f);
  for (int k = 1; k <= 30; ++k) {
    const float t = static_cast<float>(k) * dt;
    shift = {0.05f * std::sin(2.0f * kPi * t), 0.04f * std::sin(2.0f * kPi * 1.5f * t), 0.0f};
    const core::Status st = motion->advance(transformed(body.positions_m, glm::translate(glm::mat4(1.0f), shift)), dt);
    EXPECT_TRUE(st.isOk()) << st.message();
    if (!st) break;
  }
  return rest_y + shift.y - bandY(motion->positions());
}

TEST(GarmentMotion, WaistbandPinnedToTheBodyRidesWithTheWaist) {
  EXPECT_LT(std::abs(waistbandDrop(true)), 0.003f);
  // The same band without the pins: gravity and the bobbing pull it down the straight body.
  EXPECT_GT(waistbandDrop(false), 0.02f);
}

// Limb capsules (LimbCapsule, swept per substep): a flat "hand", nine parallel capsules 8 mm
// apart (surface 10 mm, core 8 mm: the cores overlap, so the plate has no slit between them),
// sweeps at 24 m/s (20 mm per substep, more than its core's width) through a sleeve floating free
// of the body, in 25 ms. No particle of its path (within 2.5 cm of its middle) may end behind it
// inside its band (sliding round its edges is allowed); without the capsules it passes through.
int particlesTheHandPassed(bool with_capsules) {
  const Body body = limb();
  const Pattern p = tube(28.0f, 20.0f);
  DrapedGarment g = drapeTube(p, body, 2.5f);
  for (glm::vec3& x : g.positions_m) x.x += 1.0f;  // away from the limb: only the capsules meet it
  auto motion = GarmentMotion::create(g, p, body);
  EXPECT_TRUE(motion.isOk()) << motion.status().message();
  if (!motion.isOk()) return -1;
  float yc = 0.0f;
  for (const glm::vec3& x : g.positions_m) yc += x.y;
  yc /= static_cast<float>(g.positions_m.size());
  const float dt = 1.0f / 120.0f, x_start = 1.25f, x_end = 0.65f;
  std::vector<std::uint32_t> in_path;
  for (std::uint32_t i = 0; i < g.positions_m.size(); ++i)
    if (std::fabs(g.positions_m[i].y - yc) < 0.025f) in_path.push_back(i);
  EXPECT_GE(in_path.size(), 8u);
  std::vector<LimbCapsule> caps(9);
  for (int k = 0; k <= 3; ++k) {
    const float rx = x_start + (x_end - x_start) * static_cast<float>(k) / 3.0f;
    for (int c = 0; c < 9; ++c) {
      const float y = yc + 0.008f * static_cast<float>(c - 4);
      caps[c].a = {rx, y, -0.1f};
      caps[c].b = {rx, y, 0.1f};
      caps[c].core_radius_m = 0.008f;
      caps[c].radius_m = 0.010f;
    }
    const core::Status s =
        motion->advance(body.positions_m, dt, with_capsules ? std::span<const LimbCapsule>(caps) : std::span<const LimbCapsule>());
    EXPECT_TRUE(s.isOk()) << s.message();
    if (!s) return -1;
  }
  int behind = 0;
  for (std::uint32_t i : in_path) {
    const glm::vec3 q = motion->positions()[i];
    if (q.x > x_end && std::fabs(q.y - yc) < 0.03f) ++behind;

  }
  return behind;
}

TEST(GarmentMotion, AFastFlatHandOfCapsulesCannotPassThroughTheCloth) {
  EXPECT_EQ(particlesTheHandPassed(true), 0);
  EXPECT_GT(particlesTheHandPassed(false), 0);
}

TEST(GarmentMotion, RejectsBadLimbCapsules) {
  const Body body = limb();
  const Pattern p = tube(28.0f, 20.0f);
  const DrapedGarment g = drapeTube(p, body, 2.5f);
  auto motion = GarmentMotion::create(g, p, body);
  ASSERT_TRUE(motion.isOk()) << motion.status().message();
  std::vector<LimbCapsule> caps(1);
  caps[0].b = {0.0f, 0.1f, 0.0f};
  caps[0].core_radius_m = 0.02f;
  caps[0].radius_m = 0.01f;
  core::Status s = motion->advance(body.positions_m, 1.0f / 30.0f, caps);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("core_radius_m"), std::string::npos) << s.message();
  caps[0].core_radius_m = 0.005f;
  caps[0].a.x = std::nanf("");
  s = motion->advance(body.positions_m, 1.0f / 30.0f, caps);
  EXPECT_NE(s.message().find("limb capsule 0"), std::string::npos) << s.message();
  caps[0].a.x = 0.0f;
  caps[0].radius_m = 0.5f;
  s = motion->advance(body.positions_m, 1.0f / 30.0f, caps);
  EXPECT_NE(s.message().find("radius_m"), std::string::npos) << s.message();
}

TEST(GarmentMotion, RejectsBadInput) {
  Body body = limb();
  const Pattern p = tube(28.0f, 20.0f);
  const DrapedGarment g = drapeTube(p, body, 4.0f);
  MotionOptions o;
  o.max_step_s = 0.5f;
  auto bad_opt = GarmentMotion::create(g, p, body, o);
  ASSERT_FALSE(bad_opt.isOk());
  EXPECT_NE(bad_opt.status().message().find("max_step_s = 0.5"), std::string::npos) << bad_opt.status().message();
  o = {};
  o.body_point_thickness_m = 0.5f;
  auto bad_thickness = GarmentMotion::create(g, p, body, o);
  ASSERT_FALSE(bad_thickness.isOk());
  EXPECT_NE(bad_thickness.status().message().find("body_point_thickness_m"), std::string::npos);
  o = {};
  o.body_point_contacts = true;
  o.body_point_vertices = {0, static_cast<std::uint32_t>(body.positions_m.size())};
  auto bad_vertex = GarmentMotion::create(g, p, body, o);
  ASSERT_FALSE(bad_vertex.isOk());
  EXPECT_NE(bad_vertex.status().message().find("body_point_vertices"), std::string::npos) << bad_vertex.status().message();
  DrapedGarment no_fabric = g;
  no_fabric.fabric.reset();
  EXPECT_FALSE(GarmentMotion::create(no_fabric, p, body).isOk());
  auto m = GarmentMotion::create(g, p, body);
  ASSERT_TRUE(m.isOk()) << m.status().message();
  const core::Status dt = m->advance(body.positions_m, 0.0f);
  ASSERT_FALSE(dt.isOk());
  EXPECT_NE(dt.message().find("dt_s = 0"), std::string::npos) << dt.message();
  std::vector<glm::vec3> few(body.positions_m.begin(), body.positions_m.end() - 1);
  const core::Status sz = m->advance(few, 1.0f / 30.0f);
  ASSERT_FALSE(sz.isOk());
  EXPECT_NE(sz.message().find("expected"), std::string::npos) << sz.message();
  std::vector<glm::vec3> nan = body.positions_m;
  nan[3].y = std::nanf("");
  const core::Status nf = m->advance(nan, 1.0f / 30.0f);
  ASSERT_FALSE(nf.isOk());
  EXPECT_NE(nf.message().find("position 3 is not finite"), std::string::npos) << nf.message();
  // Nothing moved: the garment is where it was draped.
  for (std::size_t i = 0; i < g.positions_m.size(); ++i) EXPECT_EQ(m->positions()[i], g.positions_m[i]);
}

}  // namespace
}  // namespace figurine::garment
