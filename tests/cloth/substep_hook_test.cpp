// Instance::setSubstepHook (cloth::SubstepHook): called once per substep, in order, with the
// substep's fractions of the step; sees the substep's start and end positions; what it moves
// stays moved; a no-op hook changes nothing; deterministic for 1 and 2 threads; a non-finite
// write fails the step and rolls it back.
#include "cloth/solver.hpp"
#include "test_fabric.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

using core::StatusCode;

constexpr float kFrame_s = 1.0f / 60.0f;

Instance makeInstance(std::shared_ptr<const Fabric> f, float lift_m = 0.0f) {
  std::vector<glm::vec3> x(f->restPositions().begin(), f->restPositions().end());
  for (auto& p : x) p.y += lift_m;
  auto i = Instance::create(std::move(f), x);
  EXPECT_TRUE(i.isOk()) << i.status().message();
  return std::move(i).value();
}

Solver makeSolver(int threads = 1) {
  auto s = Solver::create({threads});
  EXPECT_TRUE(s.isOk()) << s.status().message();
  return std::move(s).value();
}

struct Call {
  int substep, substeps;
  float t0, t1;
};

TEST(SubstepHook, CalledOncePerSubstepInOrderWithItsFractions) {
  auto f = gridFabric(6, 0.5f);
  Instance inst = makeInstance(f);
  SimParams p;
  p.substeps = 7;
  ASSERT_TRUE(inst.setParams(p).isOk());
  std::vector<Call> calls;
  inst.setSubstepHook([&](Instance&, int sub, int subs, float t0, float t1) {
    calls.push_back({sub, subs, t0, t1});
  });
  EXPECT_TRUE(inst.hasSubstepHook());
  Solver solver = makeSolver();
  constexpr int kSteps = 3;
  for (int k = 0; k < kSteps; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  ASSERT_EQ(calls.size(), static_cast<std::size_t>(kSteps * p.substeps));
  for (std::size_t c = 0; c < calls.size(); ++c) {
    const int sub = static_cast<int>(c) % p.substeps;
    EXPECT_EQ(calls[c].substep, sub) << c;
    EXPECT_EQ(calls[c].substeps, p.substeps) << c;
    EXPECT_NEAR(calls[c].t0, static_cast<float>(sub) / 7.0f, 1e-6f) << c;
    EXPECT_NEAR(calls[c].t1, static_cast<float>(sub + 1) / 7.0f, 1e-6f) << c;
    EXPECT_LT(calls[c].t0, calls[c].t1) << c;
  }
  EXPECT_EQ(calls.front().t0, 0.0f);
  EXPECT_EQ(calls.back().t1, 1.0f);

  inst.setSubstepHook({});
  EXPECT_FALSE(inst.hasSubstepHook());
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_EQ(calls.size(), static_cast<std::size_t>(kSteps * p.substeps)) << "removed: not called";
}

TEST(SubstepHook, SeesTheSubstepStartAndWhatItMovesStaysMoved) {
  // Zero gravity, so a cloth at rest would stay exactly at rest: every motion comes from the hook,
  // which holds one free particle 2 cm above its rest position every substep.
  auto f = gridFabric(8, 0.4f);
  Instance inst = makeInstance(f);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  ASSERT_TRUE(inst.setParams(p).isOk());
  const std::uint32_t held = 3 * 8 + 4;
  const glm::vec3 target = f->restPositions()[held] + glm::vec3(0.0f, 0.02f, 0.0f);
  const std::vector<glm::vec3> before(inst.positions().begin(), inst.positions().end());
  std::vector<glm::vec3> last_end;  // positions as the previous hook call left them
  int mismatched_starts = 0, calls = 0;
  bool first_start_is_step_start = false;
  inst.setSubstepHook([&](Instance& in, int sub, int, float, float) {
    const auto start = in.substepStartPositions();
    EXPECT_EQ(start.size(), in.particleCount());
    if (sub == 0 && calls == 0)
      first_start_is_step_start = std::equal(start.begin(), start.end(), before.begin());
    if (!last_end.empty())
      for (std::size_t k = 0; k < start.size(); ++k)
        if (start[k] != last_end[k]) ++mismatched_starts;
    EXPECT_GT(in.inverseMasses()[held], 0.0f);
    in.substepPositions()[held] = target;
    last_end.assign(in.positions().begin(), in.positions().end());
    ++calls;
  });
  Solver solver = makeSolver();
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_TRUE(first_start_is_step_start);
  EXPECT_EQ(mismatched_starts, 0) << "each substep starts where the previous hook left the cloth";
  EXPECT_EQ(inst.positions()[held], target) << "the hook's move is the step's result";
  // The move acted on the cloth: its neighbours were pulled along.
  EXPECT_GT(inst.positions()[held + 1].y, before[held + 1].y);
  // And it stays: the next step, without the hook, starts there.
  inst.setSubstepHook({});
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_GT(inst.positions()[held].y, before[held].y + 0.01f);
}

TEST(SubstepHook, NoOpHookChangesNothing) {
  auto f = gridFabric(16, 1.0f);
  std::vector<std::vector<glm::vec3>> results;
  for (bool hook : {false, true}) {
    Instance inst = makeInstance(f, 0.6f);
    const Sphere s{{0, 0, 0}, 0.5f};
    ASSERT_TRUE(inst.setSpheres(std::span(&s, 1)).isOk());
    if (hook) inst.setSubstepHook([](Instance&, int, int, float, float) {});
    Solver solver = makeSolver();
    for (int k = 0; k < 30; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    results.emplace_back(inst.positions().begin(), inst.positions().end());
  }
  for (std::size_t k = 0; k < results[0].size(); ++k) EXPECT_EQ(results[0][k], results[1][k]) << k;
}

TEST(SubstepHook, ContactPushIsDeterministicForOneAndTwoThreads) {
  // The hook pushes particles out of a floor that rises over each step (as a body-vertex contact
  // push would): interpolated to the substep's end fraction t1.
  auto f = gridFabric(24, 1.0f);
  std::vector<std::vector<glm::vec3>> results;
  for (int threads : {1, 2}) {
    Instance inst = makeInstance(f, 0.05f);
    int frame = 0;
    inst.setSubstepHook([&](Instance& in, int, int, float, float t1) {
      const float floor_y = 0.01f * (static_cast<float>(frame) + t1);
      auto x = in.substepPositions();
      const auto w = in.inverseMasses();
      for (std::size_t k = 0; k < x.size(); ++k)
        if (w[k] > 0.0f && x[k].y < floor_y) x[k].y = floor_y;
    });
    Solver solver = makeSolver(threads);
    for (frame = 0; frame < 20; ++frame) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    for (const auto& x : inst.positions()) EXPECT_GE(x.y, 0.01f * 20.0f - 1e-6f);
    results.emplace_back(inst.positions().begin(), inst.positions().end());
  }
  for (std::size_t k = 0; k < results[0].size(); ++k) EXPECT_EQ(results[0][k], results[1][k]) << k;
}

TEST(SubstepHook, NonFiniteWriteFailsTheStepAndRollsBack) {
  auto f = gridFabric(6, 0.5f);
  Instance inst = makeInstance(f);
  Solver solver = makeSolver();
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  const std::vector<glm::vec3> before(inst.positions().begin(), inst.positions().end());
  inst.setSubstepHook([](Instance& in, int sub, int, float, float) {
    if (sub == 3) in.substepPositions()[5].x = std::numeric_limits<float>::quiet_NaN();
  });
  const core::Status st = solver.step(inst, kFrame_s);
  EXPECT_EQ(st.code(), StatusCode::kNumerical) << st.message();
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(inst.positions()[k], before[k]) << k;
}

TEST(SubstepHook, SettingAHookWakesASleepingInstance) {
  auto f = gridFabric(6, 0.5f);
  Instance inst = makeInstance(f);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  p.sleep_steps = 2;
  ASSERT_TRUE(inst.setParams(p).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  ASSERT_TRUE(inst.asleep());
  int calls = 0;
  inst.setSubstepHook([&](Instance&, int, int, float, float) { ++calls; });
  EXPECT_FALSE(inst.asleep());
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_EQ(calls, p.substeps);
}

}  // namespace
}  // namespace figurine::cloth
