// The per-substep strain limit (SimParams::max_stretch): a hanging strip whose Gauss-Seidel
// residual exceeds the limit is held within it every step without being kicked; without gravity
// the limit moves both ends and keeps the centre of mass; 1 and 2 threads agree bit for bit;
// bad values are rejected with the field's name.
#include "cloth/solver.hpp"
#include "test_fabric.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

constexpr float kFrame_s = 1.0f / 60.0f;

// The largest extension len/rest − 1 over the stretch edges (compression does not count).
float worstStretch(const Fabric& f, std::span<const glm::vec3> x) {
  float worst = 0.0f;
  for (const auto& c : f.constraints(Phase::kStretch))
    worst = std::max(worst, glm::length(x[c.i] - x[c.j]) / c.rest_length_m - 1.0f);
  return worst;
}

// A 3 × 64 strip, 2 m long, hanging from its top row (the grid's rows run along z, so the rest
// shape is turned to hang along −y), with few substeps and no tethers or strain-limiting sweeps:
// the XPBD residual at the top is large (32 %). A limit far below it (5 %) fights the rigid
// stretch sweep every substep and swings the strip (measured: 1.6 m/s after 4 s); 10 % holds.
// Returns the worst stretch strain over all frames and the
// fastest particle speed of the last frame.
struct StripRun {
  float worst = 0.0f;
  float last_speed = 0.0f;
};

StripRun hangStrip(float max_stretch, int threads, std::vector<glm::vec3>* final_positions = nullptr) {
  auto fabric = gridFabric(3, 64, 0.06f, 2.0f);
  std::vector<glm::vec3> start(fabric->restPositions().begin(), fabric->restPositions().end());
  for (auto& p : start) p = glm::vec3(p.x, -p.z, 0.0f);
  auto created = Instance::create(fabric, start);
  EXPECT_TRUE(created.isOk()) << created.status().message();
  Instance inst = std::move(created).value();
  SimParams p;
  p.substeps = 4;
  p.tethers = false;
  p.strain_limit_iterations = 0;
  p.self_collision = false;
  p.sleep_speed_m_s = 0.0f;
  p.max_stretch = max_stretch;
  EXPECT_TRUE(inst.setParams(p).isOk());
  // The top row: the particles highest in the turned shape.
  float top = -std::numeric_limits<float>::max();
  for (const auto& q : start) top = std::max(top, q.y);
  std::vector<std::uint32_t> pins;
  for (std::uint32_t k = 0; k < start.size(); ++k)
    if (start[k].y == top) pins.push_back(k);
  EXPECT_EQ(pins.size(), 3u);
  EXPECT_TRUE(inst.setPinned(pins).isOk());
  auto solver = Solver::create({threads});
  EXPECT_TRUE(solver.isOk());
  StripRun r;
  std::vector<glm::vec3> prev(inst.positions().begin(), inst.positions().end());
  for (int k = 0; k < 240; ++k) {
    EXPECT_TRUE(solver.value().step(inst, kFrame_s).isOk());
    r.worst = std::max(r.worst, worstStretch(*fabric, inst.positions()));
    float fastest = 0.0f;
    for (std::size_t q = 0; q < prev.size(); ++q)
      fastest = std::max(fastest, glm::length(inst.positions()[q] - prev[q]) / kFrame_s);
    r.last_speed = fastest;
    prev.assign(inst.positions().begin(), inst.positions().end());
  }
  if (final_positions) final_positions->assign(inst.positions().begin(), inst.positions().end());
  return r;
}

TEST(StretchLimit, HoldsAHangingStripWithinTheLimit) {
  const StripRun plain = hangStrip(0.0f, 1);
  ASSERT_GT(plain.worst, 0.25f) << "the strip must stretch beyond the limit without it";
  const StripRun limited = hangStrip(0.1f, 1);
  // Every frame, every edge: the limit is the last position change in the substep here.
  EXPECT_LE(limited.worst, 0.10f + 1e-4f);
  // It straightens the chain without a kick: the strip still comes to rest.
  EXPECT_LT(limited.last_speed, 0.05f);
}

TEST(StretchLimit, OneAndTwoThreadsAgree) {
  std::vector<glm::vec3> one, two;
  hangStrip(0.1f, 1, &one);
  hangStrip(0.1f, 2, &two);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].x, two[k].x) << k;
    EXPECT_EQ(one[k].y, two[k].y) << k;
    EXPECT_EQ(one[k].z, two[k].z) << k;
  }
}

TEST(StretchLimit, WithoutGravityBothEndsMoveAndTheCentreStays) {
  // A soft 8 × 8 sheet stretched to 1.5× its rest size in x, without gravity: the soft XPBD
  // stretch barely acts within a step; the limit pulls both sides in, by the inverse masses, so
  // the centre of mass stays.
  auto fabric = gridFabric(8, 8, 0.7f, 0.7f);
  std::vector<glm::vec3> start(fabric->restPositions().begin(), fabric->restPositions().end());
  for (auto& q : start) q.x *= 1.5f;
  const auto oneStep = [&](float max_stretch) {
    auto created = Instance::create(fabric, start);
    EXPECT_TRUE(created.isOk());
    Instance inst = std::move(created).value();
    SimParams p;
    p.gravity_m_s2 = glm::vec3(0.0f);
    p.substeps = 1;
    p.stretch_compliance = 10.0f;
    p.shear_compliance = 10.0f;
    p.bend_compliance = 10.0f;
    p.strain_limit_iterations = 0;
    p.self_collision = false;
    p.drag_coefficient = 0.0f;
    p.damping_per_s = 0.0f;
    p.rest_damping_per_s = 0.0f;
    p.max_stretch = max_stretch;
    EXPECT_TRUE(inst.setParams(p).isOk());
    auto solver = Solver::create({1});
    EXPECT_TRUE(solver.isOk());
    EXPECT_TRUE(solver.value().step(inst, kFrame_s).isOk());
    return std::vector<glm::vec3>(inst.positions().begin(), inst.positions().end());
  };
  const auto plain = oneStep(0.0f), limited = oneStep(0.05f);
  glm::vec3 c0(0.0f), c1(0.0f);
  float xmin_plain = 1e9f, xmax_plain = -1e9f, xmin = 1e9f, xmax = -1e9f;
  for (std::size_t k = 0; k < start.size(); ++k) {
    c0 += start[k];
    c1 += limited[k];
    xmin_plain = std::min(xmin_plain, plain[k].x);
    xmax_plain = std::max(xmax_plain, plain[k].x);
    xmin = std::min(xmin, limited[k].x);
    xmax = std::max(xmax, limited[k].x);
  }
  // Equal masses except at the border (lumped areas): the centre stays within 0.1 mm.
  EXPECT_LT(glm::length(c1 - c0) / static_cast<float>(start.size()), 1e-4f);
  // Both sides moved inwards, further than the soft constraints alone move them.
  EXPECT_GT(xmin, xmin_plain + 0.01f);
  EXPECT_LT(xmax, xmax_plain - 0.01f);
}

TEST(StretchLimit, BadValuesAreRejected) {
  for (float bad : {-0.1f, 1.5f, std::numeric_limits<float>::quiet_NaN()}) {
    SimParams p;
    p.max_stretch = bad;
    const auto st = p.validate();
    EXPECT_FALSE(st.isOk()) << bad;
    EXPECT_NE(st.message().find("max_stretch"), std::string::npos) << st.message();
  }
  SimParams off;
  off.max_stretch = 0.0f;
  EXPECT_TRUE(off.validate().isOk());
}

}  // namespace
}  // namespace figurine::cloth
