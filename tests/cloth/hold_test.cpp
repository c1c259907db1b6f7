// The per-particle hold (SimParams::hold_speed_m_s): cloth resting on a sphere is held still
// (positions unchanged, velocities zero) and let go as soon as the sphere pushes it; cloth in
// free fall is never held, however high the threshold; 1 and 2 threads agree bit for bit; bad
// values are rejected with the field's name.
#include "cloth/solver.hpp"
#include "test_fabric.hpp"

#include <memory>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

constexpr float kFrame_s = 1.0f / 60.0f;

// A 12 × 12 cloth of 0.3 m, 5 mm above the top of a sphere of radius 1 m (top at y = 0), no
// instance sleeping (so only the hold can stop it).
Instance clothOnSphere(float hold_speed, Sphere& sphere) {
  auto fabric = gridFabric(12, 0.3f);
  std::vector<glm::vec3> start(fabric->restPositions().begin(), fabric->restPositions().end());
  for (auto& p : start) p = glm::vec3(p.x - 0.15f, 0.005f, p.z - 0.15f);
  auto created = Instance::create(fabric, start);
  EXPECT_TRUE(created.isOk()) << created.status().message();
  Instance inst = std::move(created).value();
  SimParams p;
  p.sleep_speed_m_s = 0.0f;
  p.hold_speed_m_s = hold_speed;
  EXPECT_TRUE(inst.setParams(p).isOk());
  sphere = Sphere{glm::vec3(0.0f, -1.0f, 0.0f), 1.0f};
  EXPECT_TRUE(inst.setSpheres(std::span(&sphere, 1)).isOk());
  return inst;
}

// How many particles did not move at all over one step.
int unmoved(std::span<const glm::vec3> before, std::span<const glm::vec3> after) {
  int same = 0;
  for (std::size_t k = 0; k < before.size(); ++k) same += before[k] == after[k] ? 1 : 0;
  return same;
}

TEST(Hold, ClothRestingOnASphereIsHeldAndLetGoWhenPushed) {
  Sphere sphere;
  Instance inst = clothOnSphere(0.05f, sphere);
  auto solver = Solver::create({1});
  ASSERT_TRUE(solver.isOk());
  for (int f = 0; f < 180; ++f) ASSERT_TRUE(solver.value().step(inst, kFrame_s).isOk());
  std::vector<glm::vec3> before(inst.positions().begin(), inst.positions().end());
  ASSERT_TRUE(solver.value().step(inst, kFrame_s).isOk());
  // The cloth lies on the cap (|x − c| ≈ r + skin offset), and the hold keeps most of it still.
  const int held = unmoved(before, inst.positions());
  EXPECT_GT(held, static_cast<int>(inst.particleCount()) / 2) << held << " of " << inst.particleCount();
  for (std::size_t k = 0; k < inst.particleCount(); ++k) {
    if (before[k] == inst.positions()[k]) {
      EXPECT_EQ(inst.velocities()[k], glm::vec3(0.0f)) << k;
    }
  }
  EXPECT_FALSE(inst.asleep());
  // The sphere rises 2 cm: every particle is pushed out with it (none stays held inside).
  sphere.center.y += 0.02f;
  ASSERT_TRUE(inst.setSpheres(std::span(&sphere, 1)).isOk());
  before.assign(inst.positions().begin(), inst.positions().end());
  ASSERT_TRUE(solver.value().step(inst, kFrame_s).isOk());
  for (std::size_t k = 0; k < inst.particleCount(); ++k) {
    EXPECT_GT(inst.positions()[k].y, before[k].y + 0.01f) << k;
    EXPECT_GE(glm::length(inst.positions()[k] - sphere.center), sphere.radius_m) << k;
  }
}

TEST(Hold, WithoutHoldTheSameClothKeepsMoving) {
  // The control of the test above: the same cloth without the hold, after the same 180 steps,
  // still moves somewhere (the creep the hold stops), so the count above measures the hold.
  Sphere sphere;
  Instance inst = clothOnSphere(0.0f, sphere);
  auto solver = Solver::create({1});
  ASSERT_TRUE(solver.isOk());
  for (int f = 0; f < 180; ++f) ASSERT_TRUE(solver.value().step(inst, kFrame_s).isOk());
  std::vector<glm::vec3> before(inst.positions().begin(), inst.positions().end());
  ASSERT_TRUE(solver.value().step(inst, kFrame_s).isOk());
  EXPECT_LT(unmoved(before, inst.positions()), static_cast<int>(inst.particleCount()) / 2);
}

TEST(Hold, AFallingClothIsNeverHeld) {
  // Released at rest in mid-air, the cloth's first substeps are slower than any threshold, but
  // nothing supports it: with the highest threshold it falls exactly as without the hold.
  auto fabric = gridFabric(10, 0.5f);
  auto run = [&](float hold_speed) {
    auto created = Instance::create(fabric);
    EXPECT_TRUE(created.isOk());
    Instance inst = std::move(created).value();
    SimParams p;
    p.hold_speed_m_s = hold_speed;
    EXPECT_TRUE(inst.setParams(p).isOk());
    auto solver = Solver::create({1});
    EXPECT_TRUE(solver.isOk());
    for (int f = 0; f < 20; ++f) EXPECT_TRUE(solver.value().step(inst, kFrame_s).isOk());
    return std::vector<glm::vec3>(inst.positions().begin(), inst.positions().end());
  };
  const auto held = run(1.0f), free = run(0.0f);
  ASSERT_EQ(held.size(), free.size());
  for (std::size_t k = 0; k < held.size(); ++k) ASSERT_EQ(held[k], free[k]) << k;
  // 20 frames of free fall from rest: ½ g t² = 0.55 m without drag, 0.32 m with it.
  EXPECT_LT(held[0].y, fabric->restPositions()[0].y - 0.25f);
}

TEST(Hold, OneAndTwoThreadsAgree) {
  // Run until most of the cloth is held (as in the first test), so the hold itself is compared.
  struct State {
    std::vector<glm::vec3> x, v;
    int held = 0;
  };
  auto run = [](int threads) {
    Sphere sphere;
    Instance inst = clothOnSphere(0.05f, sphere);
    auto solver = Solver::create({threads});
    EXPECT_TRUE(solver.isOk());
    for (int f = 0; f < 180; ++f) EXPECT_TRUE(solver.value().step(inst, kFrame_s).isOk());
    const std::vector<glm::vec3> before(inst.positions().begin(), inst.positions().end());
    EXPECT_TRUE(solver.value().step(inst, kFrame_s).isOk());
    State st{{inst.positions().begin(), inst.positions().end()}, {inst.velocities().begin(), inst.velocities().end()}, 0};
    st.held = unmoved(before, inst.positions());
    return st;
  };
  const State one = run(1), two = run(2);
  EXPECT_GT(one.held, static_cast<int>(one.x.size()) / 2);
  EXPECT_EQ(one.held, two.held);
  for (std::size_t k = 0; k < one.x.size(); ++k) {
    ASSERT_EQ(one.x[k], two.x[k]) << k;
    ASSERT_EQ(one.v[k], two.v[k]) << k;
  }
}

TEST(Hold, BadValuesAreRejected) {
  SimParams p;
  p.hold_speed_m_s = -0.1f;
  core::Status s = p.validate();
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("hold_speed_m_s"), std::string::npos) << s.message();
  p.hold_speed_m_s = 0.05f;
  p.hold_substeps = 0;
  s = p.validate();
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("hold_substeps = 0"), std::string::npos) << s.message();
  p.hold_substeps = 10;
  EXPECT_TRUE(p.validate().isOk());
}

}  // namespace
}  // namespace figurine::cloth
