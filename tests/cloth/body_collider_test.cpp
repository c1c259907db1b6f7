// Body collider: the per-frame update of a moving (skinned) body, the prepared-triangle
// projection, and that the collider's caches (static body hash, candidate pruning) change nothing
// in the result.
#include "cloth/constraints.hpp"
#include "cloth/fabric.hpp"
#include "cloth/instance.hpp"
#include "cloth/solver.hpp"
#include "test_fabric.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

constexpr float kFrame_s = 1.0f / 60.0f;

std::vector<glm::vec3> lifted(std::span<const glm::vec3> p, float dy) {
  std::vector<glm::vec3> out(p.begin(), p.end());
  for (auto& q : out) q.y += dy;
  return out;
}

Instance makeInstance(std::shared_ptr<const Fabric> f, std::span<const glm::vec3> x) {
  auto i = Instance::create(std::move(f), x);
  EXPECT_TRUE(i.isOk()) << i.status().message();
  return std::move(i).value();
}

Solver makeSolver() {
  auto s = Solver::create({1});
  EXPECT_TRUE(s.isOk());
  return std::move(s).value();
}

// A floor of 2 × m × m triangles at height y over [-1, 1]², front +Y.
void floorMesh(int m, float y, std::vector<glm::vec3>& v, std::vector<std::uint32_t>& t) {
  v.clear();
  t.clear();
  for (int r = 0; r <= m; ++r)
    for (int c = 0; c <= m; ++c)
      v.emplace_back(-1.0f + 2.0f * static_cast<float>(c) / static_cast<float>(m), y,
                     -1.0f + 2.0f * static_cast<float>(r) / static_cast<float>(m));
  auto id = [m](int r, int c) { return static_cast<std::uint32_t>(r * (m + 1) + c); };
  // Counter-clockwise seen from +Y: (r, c) → (r+1, c) → (r+1, c+1) turns from +Z to +X.
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c)
      t.insert(t.end(), {id(r, c), id(r + 1, c), id(r + 1, c + 1), id(r, c), id(r + 1, c + 1),
                         id(r, c + 1)});
}

TEST(TriangleFrame, NormalAndEdgesOfAHandComputedTriangle) {
  // Right triangle in the XZ plane, counter-clockwise seen from +Y.
  const TriangleFrame f = makeTriangleFrame({0, 0, 0}, {0, 0, 1}, {1, 0, 0});
  EXPECT_NEAR(f.n.y, 1.0f, 1e-6f);
  EXPECT_NEAR(glm::length(f.e_ab), 1.0f, 1e-6f);
  EXPECT_TRUE(footInsideTriangle(f, {0.2f, 5.0f, 0.2f}));   // above the interior
  EXPECT_FALSE(footInsideTriangle(f, {0.6f, 0.0f, 0.6f}));  // beyond the hypotenuse
  EXPECT_FALSE(footInsideTriangle(f, {-0.1f, 0.0f, 0.5f}));
  const TriangleFrame degenerate = makeTriangleFrame({0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  glm::vec3 x(0.5f, -0.001f, 0.0f);
  EXPECT_EQ(projectTriangle(x, x, degenerate, 0.003f, 0.05f).depth_m, 0.0f);
}

TEST(TriangleFrame, ProjectionMatchesTheCornerForm) {
  // The prepared form and the corner form agree on a spread of points above, inside, below and
  // beside a tilted triangle, with and without a plane crossing in the substep.
  const glm::vec3 a(0.1f, 0.0f, 0.0f), b(0.0f, 0.2f, 1.0f), c(1.0f, 0.1f, 0.2f);
  const TriangleFrame f = makeTriangleFrame(a, b, c);
  int moved = 0;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      for (float h : {-0.04f, -0.001f, 0.001f, 0.02f}) {
        const glm::vec3 base = a + (b - a) * (0.15f * i - 0.1f) + (c - a) * (0.15f * j - 0.1f);
        const glm::vec3 prev = base + f.n * 0.01f;
        glm::vec3 x1 = base + f.n * h, x2 = x1;
        const Contact c1 = projectTriangle(x1, prev, a, b, c, 0.003f, 0.05f);
        const Contact c2 = projectTriangle(x2, prev, f, 0.003f, 0.05f);
        EXPECT_NEAR(c1.depth_m, c2.depth_m, 1e-6f);
        EXPECT_LT(glm::length(x1 - x2), 1e-6f);
        if (c2.depth_m > 0.0f) {
          ++moved;
          EXPECT_NEAR(glm::dot(x2 - a, f.n), 0.003f, 1e-5f);  // put at the skin offset
        }
      }
  EXPECT_GT(moved, 20);
}

TEST(BodyCollider, UpdatingWithUnchangedPositionsChangesNothing) {
  // A skinned body that does not move: sending its positions every frame gives bit-identical
  // results to setting the mesh once (the static hash is reused either way).
  auto f = gridFabric(12, 0.8f);
  std::vector<glm::vec3> fv;
  std::vector<std::uint32_t> ft;
  floorMesh(24, 0.0f, fv, ft);
  const auto start = lifted(f->restPositions(), 0.1f);
  Instance once = makeInstance(f, start), every = makeInstance(f, start);
  ASSERT_TRUE(once.setBodyMesh(fv, ft).isOk());
  ASSERT_TRUE(every.setBodyMesh(fv, ft).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 40; ++k) {
    ASSERT_TRUE(every.updateBodyPositions(fv).isOk());
    ASSERT_TRUE(solver.step(once, kFrame_s).isOk());
    ASSERT_TRUE(solver.step(every, kFrame_s).isOk());
  }
  ASSERT_GT(once.lastStats().body_contacts, 0);
  for (std::size_t k = 0; k < f->particleCount(); ++k)
    ASSERT_EQ(once.positions()[k], every.positions()[k]) << k;
}

TEST(BodyCollider, AStaticBodyLetsTheClothSleepAMovingOneWakesIt) {
  // Cloth resting on a floor that is re-sent unchanged every frame falls asleep; a floor that
  // then rises wakes it and carries it up.
  auto f = gridFabric(8, 0.4f);
  std::vector<glm::vec3> fv;
  std::vector<std::uint32_t> ft;
  floorMesh(8, 0.0f, fv, ft);
  Instance inst = makeInstance(f, lifted(f->restPositions(), 0.02f));
  ASSERT_TRUE(inst.setBodyMesh(fv, ft).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 300 && !inst.asleep(); ++k) {
    ASSERT_TRUE(inst.updateBodyPositions(fv).isOk());
    ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  }
  ASSERT_TRUE(inst.asleep()) << "a cloth on a static floor comes to rest";
  const float y0 = inst.positions()[0].y;
  for (auto& p : fv) p.y += 0.01f;
  ASSERT_TRUE(inst.updateBodyPositions(fv).isOk());
  EXPECT_FALSE(inst.asleep());
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_GT(inst.positions()[0].y, y0 + 0.009f) << "the rising floor carries it";
}

TEST(BodyCollider, RisingBodyCarriesTheClothAndStopsWhenUpdatesStop) {
  // The floor rises 1 cm per frame for 20 frames under a resting cloth, then stays: the cloth is
  // carried (never below the floor), and further steps without updates do not sweep the last
  // motion again (the cloth does not keep rising).
  auto f = gridFabric(10, 0.6f);
  std::vector<glm::vec3> fv;
  std::vector<std::uint32_t> ft;
  floorMesh(16, 0.0f, fv, ft);
  Instance inst = makeInstance(f, lifted(f->restPositions(), 0.004f));
  ASSERT_TRUE(inst.setBodyMesh(fv, ft).isOk());
  Solver solver = makeSolver();
  float y = 0.0f;
  for (int k = 0; k < 20; ++k) {
    y += 0.01f;
    ASSERT_TRUE(inst.updateBodyPositions(lifted(fv, y)).isOk());
    ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    for (const auto& x : inst.positions()) ASSERT_GE(x.y, y) << "frame " << k;
  }
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  for (const auto& x : inst.positions()) {
    EXPECT_GE(x.y, y);
    EXPECT_LT(x.y, y + 0.02f);  // settled back onto the floor, not launched by repeated sweeps
  }
}

TEST(BodyCollider, StepWithoutUpdateHoldsTheBodyWhereItArrived) {
  // The floor rises from y = 0 to 0.2 m in one frame and carries the cloth up. The cloth is then
  // put back at 0.1 m, 10 cm behind the floor (deeper than max_body_depth_m): a step without a
  // new update must hold the floor at 0.2 m, not sweep it from 0 to 0.2 m through the cloth again.
  auto f = gridFabric(8, 0.4f);
  std::vector<glm::vec3> fv;
  std::vector<std::uint32_t> ft;
  floorMesh(8, 0.0f, fv, ft);
  const auto start = lifted(f->restPositions(), 0.1f);
  Instance inst = makeInstance(f, start);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  p.max_speed_m_s = 1000.0f;
  ASSERT_TRUE(inst.setParams(p).isOk());
  ASSERT_TRUE(inst.setBodyMesh(fv, ft).isOk());
  ASSERT_TRUE(inst.updateBodyPositions(lifted(fv, 0.2f)).isOk());
  Solver solver = makeSolver();
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  for (const auto& x : inst.positions()) ASSERT_GE(x.y, 0.2f);
  ASSERT_TRUE(inst.setPositions(start).isOk());
  ASSERT_TRUE(inst.setVelocities(std::vector<glm::vec3>(start.size(), glm::vec3(0.0f))).isOk());
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  for (const auto& x : inst.positions()) EXPECT_NEAR(x.y, 0.1f, 1e-4f);
}

TEST(BodyCollider, TeleportDoesNotSweepThroughTheCloth) {
  // The floor jumps from under the cloth to 0.5 m above it: swept, it would carry the cloth up
  // with it; teleported, the cloth is left where it was (it is now behind the floor, deeper than
  // max_body_depth_m, so it is not pushed either).
  auto f = gridFabric(8, 0.4f);
  std::vector<glm::vec3> fv;
  std::vector<std::uint32_t> ft;
  floorMesh(8, 0.0f, fv, ft);
  const auto start = lifted(f->restPositions(), 0.1f);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  p.max_speed_m_s = 1000.0f;
  Instance swept = makeInstance(f, start), jumped = makeInstance(f, start);
  for (Instance* inst : {&swept, &jumped}) {
    ASSERT_TRUE(inst->setParams(p).isOk());
    ASSERT_TRUE(inst->setBodyMesh(fv, ft).isOk());
  }
  ASSERT_TRUE(swept.updateBodyPositions(lifted(fv, 0.5f)).isOk());
  ASSERT_TRUE(jumped.teleportBodyPositions(lifted(fv, 0.5f)).isOk());
  Solver solver = makeSolver();
  ASSERT_TRUE(solver.step(swept, kFrame_s).isOk());
  ASSERT_TRUE(solver.step(jumped, kFrame_s).isOk());
  for (std::size_t k = 0; k < f->particleCount(); ++k) {
    EXPECT_GE(swept.positions()[k].y, 0.5f) << k;
    EXPECT_NEAR(jumped.positions()[k].y, 0.1f, 1e-4f) << k;
  }
  // Same checks as updateBodyPositions.
  EXPECT_FALSE(jumped.teleportBodyPositions(std::span(fv.data(), 2)).isOk());
  std::vector<glm::vec3> bad = fv;
  bad[3].x = std::nanf("");
  EXPECT_FALSE(jumped.teleportBodyPositions(bad).isOk());
}

}  // namespace
}  // namespace figurine::cloth
