// MotionContact (cloth/motion_contact.hpp): body points against cloth triangles. Bad options and
// inputs are rejected; a point passing through a coarse sheet between its particles pushes the
// sheet ahead of it (hand-computed cases on one horizontal sheet); points beside the sheet, far
// from it or moving parallel to it change nothing; pinned particles stay put; and with the solver,
// a thin "finger" of points swept fast through a pinned sheet coarser than the finger stays on
// its side of the sheet at every step, while without the pass it goes through; run inside the
// solver's substep loop (resolveSubstep from a SubstepHook) it also stops a 3 m/s finger.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include "cloth/fabric.hpp"
#include "cloth/instance.hpp"
#include "cloth/motion_contact.hpp"
#include "cloth/solver.hpp"
#include "test_fabric.hpp"

namespace figurine::cloth {
namespace {

constexpr float kTol = 1e-5f;

Instance instanceOf(std::shared_ptr<const Fabric> f) {
  auto i = Instance::create(std::move(f));
  EXPECT_TRUE(i.isOk()) << i.status().message();
  return std::move(i).value();
}

MotionContact contactFor(const Fabric& f, const MotionContactOptions& o = {}) {
  auto c = MotionContact::create(f, o);
  EXPECT_TRUE(c.isOk()) << c.status().message();
  return std::move(c).value();
}

// Height of the sheet (its triangle under the point, barycentric in XZ) at (x, z); NaN if none.
float sheetHeightAt(const Instance& inst, float x, float z) {
  const auto tris = inst.fabric().triangles();
  const auto p = inst.positions();
  for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
    const glm::vec3 a = p[tris[t]], b = p[tris[t + 1]], c = p[tris[t + 2]];
    const float den = (b.z - c.z) * (a.x - c.x) + (c.x - b.x) * (a.z - c.z);
    if (std::fabs(den) < 1e-12f) continue;
    const float u = ((b.z - c.z) * (x - c.x) + (c.x - b.x) * (z - c.z)) / den;
    const float v = ((c.z - a.z) * (x - c.x) + (a.x - c.x) * (z - c.z)) / den;
    const float w = 1.0f - u - v;
    if (u >= -1e-4f && v >= -1e-4f && w >= -1e-4f) return u * a.y + v * b.y + w * c.y;
  }
  return std::nanf("");
}

// Outward body normals, one per point, along y: -1 (default) for a body part above the sheet
// whose surface faces down onto it, +1 for one below facing up.
std::vector<glm::vec3> facing(const std::vector<glm::vec3>& p, float sign = -1.0f) {
  return std::vector<glm::vec3>(p.size(), glm::vec3(0.0f, sign, 0.0f));
}

TEST(MotionContactOptions, DefaultsAreValidAndEachBadFieldIsNamed) {
  EXPECT_TRUE(MotionContactOptions{}.validate().isOk());
  MotionContactOptions o;
  o.thickness_m = -0.001f;
  EXPECT_NE(o.validate().message().find("thickness_m"), std::string::npos);
  o = {};
  o.thickness_m = 0.5f;
  EXPECT_NE(o.validate().message().find("thickness_m"), std::string::npos);
  o = {};
  o.max_push_m = 0.0f;
  EXPECT_NE(o.validate().message().find("max_push_m"), std::string::npos);
  o = {};
  o.max_push_m = std::nanf("");
  EXPECT_NE(o.validate().message().find("max_push_m"), std::string::npos);
  o = {};
  o.iterations = 0;
  EXPECT_NE(o.validate().message().find("iterations"), std::string::npos);
  o.iterations = 9;
  EXPECT_NE(o.validate().message().find("iterations"), std::string::npos);
  auto f = gridFabric(3, 0.1f);
  EXPECT_FALSE(MotionContact::create(*f, o).isOk());
}

TEST(MotionContact, RejectsMismatchedAndNonFiniteInput) {
  auto f = gridFabric(3, 0.1f);
  Instance inst = instanceOf(f);
  MotionContact mc = contactFor(*f);
  const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
  const std::vector<glm::vec3> p0 = {{0.0f, 0.01f, 0.0f}}, p1 = {{0.0f, -0.01f, 0.0f}};
  EXPECT_FALSE(mc.resolve(inst, start, p0, p1, facing(p1), 0.0f).isOk());
  EXPECT_FALSE(mc.resolve(inst, start, p0, p1, facing(p1), std::nanf("")).isOk());
  const std::vector<glm::vec3> short_start(start.begin(), start.end() - 1);
  auto r = mc.resolve(inst, short_start, p0, p1, facing(p1), 0.01f);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("cloth_start"), std::string::npos) << r.status().message();
  const std::vector<glm::vec3> two = {{0, 0, 0}, {0, 0, 0}};
  r = mc.resolve(inst, start, p0, two, facing(two), 0.01f);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("body_end"), std::string::npos) << r.status().message();
  r = mc.resolve(inst, start, p0, p1, facing(two), 0.01f);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("body_normals"), std::string::npos) << r.status().message();
  const std::vector<glm::vec3> bad = {{0.0f, std::nanf(""), 0.0f}};
  r = mc.resolve(inst, start, bad, p1, facing(p1), 0.01f);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("not finite"), std::string::npos) << r.status().message();
  // Nothing moved by a failing call.
  for (std::size_t i = 0; i < start.size(); ++i) EXPECT_EQ(inst.positions()[i], start[i]);
  // A cloth of another fabric.
  Instance other = instanceOf(gridFabric(4, 0.1f));
  const std::vector<glm::vec3> other_start(other.positions().begin(), other.positions().end());
  EXPECT_FALSE(mc.resolve(other, other_start, p0, p1, facing(p1), 0.01f).isOk());
}

TEST(MotionContact, APointThroughTheSheetPushesItAhead) {
  // 3x3 particles over 20 cm: 10 cm cells, much wider than the "finger" point.
  auto f = gridFabric(3, 0.2f);
  Instance inst = instanceOf(f);
  MotionContactOptions o;
  o.thickness_m = 0.002f;
  o.iterations = 8;
  MotionContact mc = contactFor(*f, o);
  const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
  // From 2 cm above to 3 cm below the sheet, at a point inside a triangle (not on an edge).
  const std::vector<glm::vec3> p0 = {{0.03f, 0.02f, 0.06f}}, p1 = {{0.03f, -0.03f, 0.06f}};
  auto r = mc.resolve(inst, start, p0, p1, facing(p1), 0.01f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->crossings, 1);
  // The sheet under the point is now below it by the thickness: the point stayed on its side.
  const float y = sheetHeightAt(inst, 0.03f, 0.06f);
  ASSERT_TRUE(std::isfinite(y));
  EXPECT_NEAR(y, -0.03f - o.thickness_m, 1e-4f);
  EXPECT_GT(r->max_push_m, 0.01f);
  // Moved particles carry the push as velocity (push / dt, downwards); untouched ones do not.
  int moved = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const float dy = inst.positions()[i].y - start[i].y;
    if (std::fabs(dy) > kTol) {
      ++moved;
      EXPECT_LT(dy, 0.0f);
      EXPECT_NEAR(inst.velocities()[i].y, dy / 0.01f, 1e-2f);
    } else {
      EXPECT_NEAR(glm::length(inst.velocities()[i]), 0.0f, kTol);
    }
  }
  EXPECT_EQ(moved, 3);  // one triangle's three particles
}

TEST(MotionContact, PointsBesideFarOrParallelChangeNothing) {
  auto f = gridFabric(3, 0.2f);
  Instance inst = instanceOf(f);
  MotionContact mc = contactFor(*f);
  const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
  const std::vector<glm::vec3> p0 = {
      {0.15f, 0.02f, 0.0f},    // beside the sheet (x > 0.1): passes its plane outside it
      {0.0f, 0.30f, 0.0f},     // far above, moving down but not reaching it
      {-0.05f, 0.01f, -0.05f}  // 1 cm above, sliding parallel
  };
  const std::vector<glm::vec3> p1 = {{0.15f, -0.02f, 0.0f}, {0.0f, 0.10f, 0.0f}, {0.05f, 0.01f, 0.05f}};
  auto r = mc.resolve(inst, start, p0, p1, facing(p1), 0.01f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->crossings, 0);
  EXPECT_EQ(r->proximity, 0);
  for (std::size_t i = 0; i < start.size(); ++i) EXPECT_EQ(inst.positions()[i], start[i]);
}

TEST(MotionContact, APointEndingInsideTheThicknessIsKeptAtIt) {
  auto f = gridFabric(3, 0.2f);
  Instance inst = instanceOf(f);
  MotionContactOptions o;
  o.thickness_m = 0.004f;
  o.iterations = 8;
  MotionContact mc = contactFor(*f, o);
  const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
  // Below the sheet, rising to 1 mm under it: the sheet is pushed up to 4 mm above the point.
  const std::vector<glm::vec3> p0 = {{-0.04f, -0.02f, 0.03f}}, p1 = {{-0.04f, -0.001f, 0.03f}};
  auto r = mc.resolve(inst, start, p0, p1, facing(p1, 1.0f), 0.01f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->proximity, 1);
  EXPECT_EQ(r->crossings, 0);
  EXPECT_NEAR(sheetHeightAt(inst, -0.04f, 0.03f), -0.001f + 0.004f, 1e-4f);
}

TEST(MotionContact, APointAlreadyInFrontOfTheClothIsLeftAlone) {
  // The body surface faces down (the cloth belongs below it) but the point starts below the
  // sheet already, as a convex bump of the body pokes through a coarse cloth's flat triangle:
  // pushing the sheet below the point would drive cloth into the body, so nothing moves.
  auto f = gridFabric(3, 0.2f);
  Instance inst = instanceOf(f);
  MotionContact mc = contactFor(*f);
  const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
  const std::vector<glm::vec3> p0 = {{0.03f, -0.002f, 0.06f}}, p1 = {{0.03f, -0.004f, 0.06f}};
  auto r = mc.resolve(inst, start, p0, p1, facing(p1), 0.01f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->crossings + r->proximity, 0);
  for (std::size_t i = 0; i < start.size(); ++i) EXPECT_EQ(inst.positions()[i], start[i]);
}

TEST(MotionContact, PinnedParticlesStayPut) {
  auto f = gridFabric(3, 0.2f);
  Instance inst = instanceOf(f);
  std::vector<std::uint32_t> all(f->particleCount());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  ASSERT_TRUE(inst.setPinned(all).isOk());
  MotionContact mc = contactFor(*f);
  const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
  const std::vector<glm::vec3> p0 = {{0.03f, 0.02f, 0.06f}}, p1 = {{0.03f, -0.03f, 0.06f}};
  auto r = mc.resolve(inst, start, p0, p1, facing(p1), 0.01f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->crossings, 1);  // found, but nothing can move
  for (std::size_t i = 0; i < start.size(); ++i) EXPECT_EQ(inst.positions()[i], start[i]);
}

// A "finger" (a short column of points 1 cm apart) sweeps down at `speed` into a free 40 cm sheet
// of 8 cm cells (no gravity, no body mesh: only this pass can stop it). Returns how many
// (step, point) pairs found a finger point below the sheet (on the far side from where it
// started).
int fingerThroughSheet(bool with_contact, float speed) {
  auto f = gridFabric(6, 0.4f);
  Instance inst = instanceOf(f);
  SimParams prm;
  prm.gravity_m_s2 = glm::vec3(0.0f);
  prm.self_collision = false;
  EXPECT_TRUE(inst.setParams(prm).isOk());
  auto solver = Solver::create({1});
  EXPECT_TRUE(solver.isOk());
  MotionContact mc = contactFor(*f);
  const float dt = 1.0f / 60.0f;
  std::vector<glm::vec3> p0, p1;
  for (int i = 0; i < 3; ++i) p1.push_back({0.03f, 0.05f + 0.01f * static_cast<float>(i), 0.05f});
  int below = 0;
  for (int step = 0; step < 12; ++step) {
    p0 = p1;
    for (glm::vec3& p : p1) p.y -= speed * dt;
    const std::vector<glm::vec3> start(inst.positions().begin(), inst.positions().end());
    EXPECT_TRUE(solver->step(inst, dt).isOk());
    if (with_contact) {
      auto r = mc.resolve(inst, start, p0, p1, facing(p1), dt);
      EXPECT_TRUE(r.isOk()) << r.status().message();
    }
    for (const glm::vec3& p : p1) {
      const float y = sheetHeightAt(inst, p.x, p.z);
      if (std::isfinite(y) && p.y < y) ++below;
    }
  }
  return below;
}

TEST(MotionContact, AFastFingerDoesNotPassThroughACoarseSheet) {
  // 1 m/s (a hand's speed in the walk): 1.7 cm per step against 8 cm cells. (At 3 m/s the stretch
  // constraints pull the pushed triangle back by more than the pass can push per step: the limit
  // of a pass that runs between steps instead of inside the substeps.)
  EXPECT_GT(fingerThroughSheet(false, 1.0f), 0) << "without the pass the finger must go through (test premise)";
  EXPECT_EQ(fingerThroughSheet(true, 1.0f), 0);
}

// The same finger, with the pass inside the solver's substep loop (a SubstepHook calling
// resolveSubstep with the points interpolated to the substep's two ends).
int fingerThroughSheetPerSubstep(float speed) {
  auto f = gridFabric(6, 0.4f);
  Instance inst = instanceOf(f);
  SimParams prm;
  prm.gravity_m_s2 = glm::vec3(0.0f);
  prm.self_collision = false;
  EXPECT_TRUE(inst.setParams(prm).isOk());
  auto solver = Solver::create({1});
  EXPECT_TRUE(solver.isOk());
  MotionContact mc = contactFor(*f);
  const float dt = 1.0f / 60.0f;
  std::vector<glm::vec3> p0, p1, q0, q1;
  for (int i = 0; i < 3; ++i) p1.push_back({0.03f, 0.05f + 0.01f * static_cast<float>(i), 0.05f});
  q0 = q1 = p1;
  int failures = 0;
  inst.setSubstepHook([&](Instance& in, int, int, float t0, float t1) {
    for (std::size_t i = 0; i < p1.size(); ++i) {
      q0[i] = p0[i] + (p1[i] - p0[i]) * t0;
      q1[i] = p0[i] + (p1[i] - p0[i]) * t1;
    }
    if (!mc.resolveSubstep(in.substepStartPositions(), in.substepPositions(), in.inverseMasses(), q0, q1, facing(q1)))
      ++failures;
  });
  int below = 0;
  for (int step = 0; step < 12; ++step) {
    p0 = p1;
    for (glm::vec3& p : p1) p.y -= speed * dt;
    inst.wake();  // the points moved: the hook acts on them
    EXPECT_TRUE(solver->step(inst, dt).isOk());
    for (const glm::vec3& p : p1) {
      const float y = sheetHeightAt(inst, p.x, p.z);
      if (std::isfinite(y) && p.y < y) ++below;
    }
  }
  EXPECT_EQ(failures, 0);
  return below;
}

TEST(MotionContact, PerSubstepAFastFingerDoesNotPassThroughACoarseSheet) {
  EXPECT_GT(fingerThroughSheet(false, 3.0f), 0) << "without the pass the finger must go through (test premise)";
  EXPECT_EQ(fingerThroughSheetPerSubstep(1.0f), 0);
  EXPECT_EQ(fingerThroughSheetPerSubstep(3.0f), 0);
}

TEST(MotionContact, ResolveSubstepMovesTheGivenPositionsInPlace) {
  auto f = gridFabric(3, 0.2f);
  MotionContactOptions o;
  o.thickness_m = 0.002f;
  o.iterations = 8;
  MotionContact mc = contactFor(*f, o);
  const std::vector<glm::vec3> start(f->restPositions().begin(), f->restPositions().end());
  std::vector<glm::vec3> end = start;
  const std::vector<float> w(start.size(), 1.0f);
  const std::vector<glm::vec3> p0 = {{0.03f, 0.02f, 0.06f}}, p1 = {{0.03f, -0.03f, 0.06f}};
  auto r = mc.resolveSubstep(start, end, w, p0, p1, facing(p1));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->crossings, 1);
  int moved = 0;
  for (std::size_t i = 0; i < end.size(); ++i)
    if (std::fabs(end[i].y - start[i].y) > kTol) {
      ++moved;
      EXPECT_LT(end[i].y, 0.0f);  // pushed ahead of the point, downwards
    }
  EXPECT_EQ(moved, 3);  // one triangle's three particles
  // The sheet under the point is now below it by the thickness, as resolve() leaves it.
  Instance moved_sheet = instanceOf(f);
  ASSERT_TRUE(moved_sheet.setPositions(end).isOk());
  EXPECT_NEAR(sheetHeightAt(moved_sheet, 0.03f, 0.06f), -0.03f - o.thickness_m, 1e-4f);
  // Pinned (w = 0) particles stay; wrong sizes and non-finite points fail and change nothing.
  std::vector<glm::vec3> end2 = start;
  const std::vector<float> pinned(start.size(), 0.0f);
  ASSERT_TRUE(mc.resolveSubstep(start, end2, pinned, p0, p1, facing(p1)).isOk());
  EXPECT_EQ(end2, start);
  EXPECT_FALSE(mc.resolveSubstep(start, end2, std::vector<float>(2, 1.0f), p0, p1, facing(p1)).isOk());
  EXPECT_FALSE(mc.resolveSubstep(std::vector<glm::vec3>(2), end2, w, p0, p1, facing(p1)).isOk());
  const std::vector<glm::vec3> bad = {{0.03f, std::nanf(""), 0.06f}};
  EXPECT_FALSE(mc.resolveSubstep(start, end2, w, p0, bad, facing(p1)).isOk());
  EXPECT_EQ(end2, start);
}

}  // namespace
}  // namespace figurine::cloth
