// Solver invariants: rest stays rest, damping removes energy, no tunnelling through a body
// triangle, two layers do not pass through each other, invalid input is rejected, divergence is
// detected and rolled back. Small cloths so that the suite is quick under ASan.
#include "cloth/solver.hpp"

#include "cloth/constraints.hpp"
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

Instance makeInstance(std::shared_ptr<const Fabric> f, std::span<const glm::vec3> x = {}) {
  auto i = Instance::create(std::move(f), x);
  EXPECT_TRUE(i.isOk()) << i.status().message();
  return std::move(i).value();
}

Solver makeSolver(int threads = 1) {
  auto s = Solver::create({threads});
  EXPECT_TRUE(s.isOk()) << s.status().message();
  return std::move(s).value();
}

std::vector<glm::vec3> translated(std::span<const glm::vec3> p, const glm::vec3& t) {
  std::vector<glm::vec3> out(p.begin(), p.end());
  for (auto& q : out) q += t;
  return out;
}

TEST(Solver, ClothAtRestStaysAtRest) {
  auto f = gridFabric(12, 1.0f);
  Instance inst = makeInstance(f);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  ASSERT_TRUE(inst.setParams(p).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  for (std::size_t k = 0; k < inst.particleCount(); ++k) {
    EXPECT_LT(glm::length(inst.positions()[k] - f->restPositions()[k]), 1e-6f) << k;
    EXPECT_LT(glm::length(inst.velocities()[k]), 1e-6f) << k;
  }
}

TEST(Solver, ClothRestingOnSphereStaysPut) {
  // A small cloth lying on top of a large sphere: gravity, contact and friction balance.
  auto f = gridFabric(8, 0.2f);
  const auto start = translated(f->restPositions(), {0, 2.0f + 0.003f + 0.0104f, 0});
  Instance inst = makeInstance(f, start);
  const Sphere s{{0, 0, 0}, 2.0f};
  ASSERT_TRUE(inst.setSpheres(std::span(&s, 1)).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 120; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  const glm::vec3 c0 = inst.positions()[f->particleCount() / 2];
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_LT(inst.lastStats().max_speed_m_s, 0.01f);
  EXPECT_LT(glm::length(inst.positions()[f->particleCount() / 2] - c0), 0.005f);
  for (const auto& x : inst.positions()) EXPECT_GT(glm::length(x), 2.0f);
}

TEST(Solver, RestingClothSleepsAndWakesWhenDisturbed) {
  auto f = gridFabric(8, 0.2f);
  const auto start = translated(f->restPositions(), {0, 2.0f + 0.003f + 0.0104f, 0});
  Instance inst = makeInstance(f, start);
  const Sphere s{{0, 0, 0}, 2.0f};
  ASSERT_TRUE(inst.setSpheres(std::span(&s, 1)).isOk());
  Solver solver = makeSolver();
  int slept_at = -1;
  for (int k = 0; k < 240 && slept_at < 0; ++k) {
    ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    if (inst.asleep()) slept_at = k;
    else EXPECT_FALSE(inst.lastStats().asleep);
  }
  ASSERT_GE(slept_at, inst.params().sleep_steps - 1) << "never slept";
  // Asleep: steps change nothing, velocities are zero.
  const std::vector<glm::vec3> rest(inst.positions().begin(), inst.positions().end());
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_TRUE(inst.lastStats().asleep);
  for (std::size_t k = 0; k < rest.size(); ++k) {
    EXPECT_EQ(inst.positions()[k], rest[k]) << k;
    EXPECT_EQ(inst.velocities()[k], glm::vec3(0.0f)) << k;
  }
  // Removing the sphere wakes it: the cloth falls.
  ASSERT_TRUE(inst.setSpheres({}).isOk());
  EXPECT_FALSE(inst.asleep());
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_FALSE(inst.lastStats().asleep);
  EXPECT_LT(inst.positions()[0].y, rest[0].y - 0.01f);
  // Disabled (speed 0): never sleeps.
  Instance awake = makeInstance(f, start);
  SimParams p;
  p.sleep_speed_m_s = 0.0f;
  ASSERT_TRUE(awake.setParams(p).isOk());
  ASSERT_TRUE(awake.setSpheres(std::span(&s, 1)).isOk());
  for (int k = 0; k < 240; ++k) ASSERT_TRUE(solver.step(awake, kFrame_s).isOk());
  EXPECT_FALSE(awake.asleep());
}

double mechanicalEnergy(const Instance& inst, const glm::vec3& g) {
  double e = 0.0;
  const auto m = inst.fabric().masses();
  for (std::size_t k = 0; k < inst.particleCount(); ++k) {
    if (inst.inverseMasses()[k] == 0.0f) continue;
    const glm::vec3 v = inst.velocities()[k];
    e += 0.5 * m[k] * glm::dot(v, v) - m[k] * glm::dot(g, inst.positions()[k]);
  }
  return e;
}

TEST(Solver, HangingClothEnergyDecreasesWithDamping) {
  auto f = gridFabric(10, 0.5f);
  const int n = 10;
  std::vector<double> e_damped, e_free;
  for (float damping : {3.0f, 0.0f}) {
    Instance inst = makeInstance(f);
    SimParams p;
    p.damping_per_s = damping;
    p.rest_damping_per_s = damping > 0.0f ? p.rest_damping_per_s : 0.0f;
    p.sleep_speed_m_s = 0.0f;  // measure the damping, not the sleeping
    p.drag_coefficient = 0.0f;
    ASSERT_TRUE(inst.setParams(p).isOk());
    const std::uint32_t pins[] = {0, static_cast<std::uint32_t>(n - 1)};
    ASSERT_TRUE(inst.setPinned(pins).isOk());
    Solver solver = makeSolver();
    auto& out = damping > 0.0f ? e_damped : e_free;
    for (int k = 0; k < 240; ++k) {
      ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
      if (k % 30 == 29) out.push_back(mechanicalEnergy(inst, p.gravity_m_s2));
    }
  }
  // Damped: the energy falls second by half-second (position-based projection can only remove
  // energy, damping removes more), and ends lower than without damping.
  for (std::size_t k = 1; k < e_damped.size(); ++k) EXPECT_LT(e_damped[k], e_damped[k - 1]) << k;
  EXPECT_LT(e_damped.back(), e_free.back());
  EXPECT_LT(e_damped.back(), e_damped.front());
}

TEST(Solver, HangingClothStretchIsBoundedByTethers) {
  auto f = gridFabric(24, 1.0f);
  Instance inst = makeInstance(f);
  const std::uint32_t pins[] = {0, 23};
  ASSERT_TRUE(inst.setPinned(pins).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 120; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  float worst = 0.0f;
  for (float e : stretchStrain(*f, inst.positions())) worst = std::max(worst, e);
  EXPECT_LT(worst, 0.10f);
  EXPECT_EQ(inst.positions()[0], f->restPositions()[0]);  // pins do not move
}

// Body: a square floor of two triangles at y = 0, front +Y.
const std::vector<glm::vec3> kFloor = {{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}};
const std::vector<std::uint32_t> kFloorTris = {0, 1, 2, 0, 2, 3};

TEST(Solver, StrainLimitingReducesStretch) {
  // A 32-particle chain-like strip hanging from one end: the stretch Gauss-Seidel leaves at the
  // top shrinks with the extra stretch sweeps (tethers off, so they do not hide the effect).
  const auto run = [](int iterations) {
    auto f = Fabric::build(gridFabricDesc(3, 32, 0.06f, 1.0f, 0.2f));
    EXPECT_TRUE(f.isOk());
    auto fabric = std::make_shared<const Fabric>(std::move(f).value());
    Instance inst = makeInstance(fabric);
    SimParams p;
    p.tethers = false;
    p.strain_limit_iterations = iterations;
    EXPECT_TRUE(inst.setParams(p).isOk());
    const std::uint32_t pins[] = {0, 1, 2};
    EXPECT_TRUE(inst.setPinned(pins).isOk());
    Solver solver = makeSolver();
    for (int k = 0; k < 120; ++k) EXPECT_TRUE(solver.step(inst, kFrame_s).isOk());
    float worst = 0.0f;
    for (float e : stretchStrain(*fabric, inst.positions())) worst = std::max(worst, e);
    return worst;
  };
  const float plain = run(0), limited = run(4);
  EXPECT_GT(plain, 0.0f);
  EXPECT_LT(limited, plain);
}

TEST(Solver, FastClothNeverEndsInsideBodyTriangle) {
  for (float speed : {5.0f, 50.0f, 90.0f}) {
    auto f = gridFabric(4, 0.1f);
    const auto start = translated(f->restPositions(), {0, 0.05f, 0});
    Instance inst = makeInstance(f, start);
    SimParams p;
    p.drag_coefficient = 0.0f;
    ASSERT_TRUE(inst.setParams(p).isOk());
    ASSERT_TRUE(inst.setBodyMesh(kFloor, kFloorTris).isOk());
    std::vector<glm::vec3> v(f->particleCount(), glm::vec3(0, -speed, 0));
    ASSERT_TRUE(inst.setVelocities(v).isOk());
    Solver solver = makeSolver();
    for (int k = 0; k < 10; ++k) {
      ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
      for (const auto& x : inst.positions()) ASSERT_GE(x.y, 0.0f) << "speed " << speed;
    }
    for (const auto& x : inst.positions()) EXPECT_NEAR(x.y, p.skin_offset_m, 1e-3f);
  }
}

TEST(Solver, FastMovingBodyPushesClothInsteadOfPassing) {
  // The floor rises 0.5 m per frame (30 m/s) through a cloth hanging in the air.
  auto f = gridFabric(4, 0.1f);
  const auto start = translated(f->restPositions(), {0, 0.3f, 0});
  Instance inst = makeInstance(f, start);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  p.max_speed_m_s = 1000.0f;
  ASSERT_TRUE(inst.setParams(p).isOk());
  ASSERT_TRUE(inst.setBodyMesh(kFloor, kFloorTris).isOk());
  Solver solver = makeSolver();
  float floor_y = 0.0f;
  for (int k = 0; k < 4; ++k) {
    floor_y += 0.5f;
    ASSERT_TRUE(inst.updateBodyPositions(translated(kFloor, {0, floor_y, 0})).isOk());
    ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    for (const auto& x : inst.positions()) ASSERT_GE(x.y, floor_y) << "frame " << k;
  }
}

TEST(Solver, DrapeOnTriangleMeshSphereStaysOutside) {
  // An octahedron subdivided and pushed to a sphere of radius 0.3 m (the body as plain mesh).
  std::vector<glm::vec3> v = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<std::uint32_t> t = {0, 2, 4, 4, 2, 1, 1, 2, 5, 5, 2, 0,
                                  4, 3, 0, 1, 3, 4, 5, 3, 1, 0, 3, 5};
  for (int level = 0; level < 4; ++level) {
    std::vector<std::uint32_t> nt;
    for (std::size_t k = 0; k < t.size(); k += 3) {
      std::uint32_t m[3];
      for (int e = 0; e < 3; ++e) {
        v.push_back(glm::normalize(v[t[k + e]] + v[t[k + (e + 1) % 3]]));
        m[e] = static_cast<std::uint32_t>(v.size() - 1);
      }
      nt.insert(nt.end(), {t[k], m[0], m[2], m[0], t[k + 1], m[1], m[2], m[1], t[k + 2], m[0],
                           m[1], m[2]});
    }
    t.swap(nt);
  }
  for (auto& p : v) p = glm::normalize(p) * 0.3f;
  auto f = gridFabric(12, 0.6f);
  Instance inst = makeInstance(f, translated(f->restPositions(), {0, 0.35f, 0}));
  ASSERT_TRUE(inst.setBodyMesh(v, t).isOk());
  Solver solver = makeSolver();
  bool touched = false;
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    touched = touched || inst.lastStats().body_contacts > 0;
    for (const auto& x : inst.positions()) ASSERT_GT(glm::length(x), 0.3f - 1e-3f) << k;
  }
  EXPECT_TRUE(touched);
  EXPECT_LT(inst.positions()[6 * 12 + 6].y, 0.31f);  // it did fall onto the sphere
}

TEST(Solver, ClothFoldsOverCapsuleAndStaysOutside) {
  auto f = gridFabric(10, 0.6f);
  Instance inst = makeInstance(f, translated(f->restPositions(), {0, 0.2f, 0}));
  const Capsule c{{-0.5f, 0, 0}, {0.5f, 0, 0}, 0.1f};  // a horizontal bar along x
  ASSERT_TRUE(inst.setCapsules(std::span(&c, 1)).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    for (const auto& x : inst.positions()) {
      const glm::vec3 q = closestPointOnSegment(x, c.a, c.b);
      ASSERT_GT(glm::length(x - q), c.radius_m - 1e-4f) << "frame " << k;
    }
  }
  // It hangs over the bar: the middle rests on top, the free edges fell below it.
  EXPECT_NEAR(inst.positions()[5 * 10 + 5].y, 0.1f + 0.003f, 0.01f);
  EXPECT_LT(inst.positions()[0].y, -0.05f);
}

TEST(Solver, BodyMeshCanBeRemoved) {
  auto f = gridFabric(4, 0.1f);
  Instance inst = makeInstance(f, translated(f->restPositions(), {0, 0.05f, 0}));
  ASSERT_TRUE(inst.setBodyMesh(kFloor, kFloorTris).isOk());
  ASSERT_TRUE(inst.setBodyMesh({}, {}).isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_LT(inst.positions()[0].y, -0.1f);  // nothing to stop it any more
}

// Two layers of one fabric (apart in the rest shape), stacked 2 cm apart: the lower one (8×8,
// 0.4 m) is pinned, the upper one (6×6, 0.2 m, centred and shifted so that its particles lie over
// neither edges nor vertices of the lower one) is thrown down at 3 m/s onto it.
struct Layers {
  std::shared_ptr<const Fabric> fabric;
  std::vector<glm::vec3> start;
  std::vector<std::uint32_t> lower;
  std::size_t first_upper = 0;
};

Layers twoLayers() {
  const FabricDesc lo = gridFabricDesc(8, 8, 0.4f, 0.4f, 0.2f);
  const FabricDesc hi = gridFabricDesc(6, 6, 0.2f, 0.2f, 0.2f);
  FabricDesc d;
  Layers l;
  for (const FabricDesc* part : {&lo, &hi}) {
    const std::uint32_t base = static_cast<std::uint32_t>(d.rest_positions.size());
    const glm::vec3 rest_shift(part == &lo ? 0.0f : 1.0f, 0, 0);
    const glm::vec3 start_shift = part == &lo ? glm::vec3(0) : glm::vec3(0.011f, 0.02f, 0.007f);
    for (const auto& p : part->rest_positions) {
      d.rest_positions.push_back(p + rest_shift);
      l.start.push_back(p + start_shift);
    }
    for (std::uint32_t i : part->triangles) d.triangles.push_back(base + i);
    for (int ph = 0; ph < kPhaseCount; ++ph)
      for (const auto& e : part->pairs[ph]) d.pairs[ph].push_back({base + e[0], base + e[1]});
  }
  l.first_upper = lo.rest_positions.size();
  for (std::uint32_t k = 0; k < l.first_upper; ++k) l.lower.push_back(k);
  auto f = Fabric::build(d);
  EXPECT_TRUE(f.isOk()) << f.status().message();
  l.fabric = std::make_shared<const Fabric>(std::move(f).value());
  return l;
}

float lowestUpper(const Instance& inst, std::size_t first_upper) {
  float lowest = std::numeric_limits<float>::max();
  for (std::size_t k = first_upper; k < inst.particleCount(); ++k)
    lowest = std::min(lowest, inst.positions()[k].y);
  return lowest;
}

TEST(Solver, SelfCollisionKeepsTwoLayersApart) {
  const Layers l = twoLayers();
  for (bool self : {true, false}) {
    Instance inst = makeInstance(l.fabric, l.start);
    SimParams p;
    p.self_collision = self;
    p.self_thickness_m = 0.01f;
    ASSERT_TRUE(inst.setParams(p).isOk());
    ASSERT_TRUE(inst.setPinned(l.lower).isOk());
    std::vector<glm::vec3> v(inst.particleCount(), glm::vec3(0.0f));
    for (std::size_t k = l.first_upper; k < inst.particleCount(); ++k) v[k].y = -3.0f;
    ASSERT_TRUE(inst.setVelocities(v).isOk());
    Solver solver = makeSolver();
    for (int k = 0; k < 30; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    if (self) {
      EXPECT_GT(lowestUpper(inst, l.first_upper), 0.009f) << "the upper layer must rest on the lower one";
      EXPECT_GT(inst.lastStats().self_pairs, 0);
    } else {
      EXPECT_LT(lowestUpper(inst, l.first_upper), -0.1f) << "without self-collision it falls through";
    }
  }
}

TEST(Solver, RestDampingSlowsOnlySlowParticles) {
  // Free particles without gravity, drag or constraints acting (a 2×2 cloth moving rigidly):
  // half a second at 0.05 m/s loses most of its speed to rest damping, at 1 m/s only the linear
  // damping (e^−1.5 ≈ 0.22 after 0.5 s; 1 m/s stays above 0.1 m/s) applies.
  auto f = gridFabric(2, 0.1f);
  for (float speed : {0.05f, 1.0f}) {
    double ratio[2];
    for (float rest_damping : {0.0f, 30.0f}) {
      Instance inst = makeInstance(f);
      SimParams p;
      p.gravity_m_s2 = glm::vec3(0.0f);
      p.drag_coefficient = 0.0f;
      p.rest_damping_per_s = rest_damping;
      ASSERT_TRUE(inst.setParams(p).isOk());
      std::vector<glm::vec3> v(inst.particleCount(), glm::vec3(speed, 0.0f, 0.0f));
      ASSERT_TRUE(inst.setVelocities(v).isOk());
      Solver solver = makeSolver();
      for (int k = 0; k < 30; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
      ratio[rest_damping > 0.0f ? 1 : 0] = inst.velocities()[0].x / speed;
    }
    EXPECT_NEAR(ratio[0], std::exp(-1.5), 0.01) << speed;  // linear damping alone
    if (speed < 0.1f)
      EXPECT_LT(ratio[1], 0.1 * ratio[0]) << "slow motion must die out";
    else
      EXPECT_NEAR(ratio[1], ratio[0], 0.02 * ratio[0]) << "only once it has slowed down";
  }
}

TEST(Solver, OverlappingLayersSeparateWithoutBeingKicked) {
  // The upper layer starts at rest 4 mm above the pinned lower one, inside the 10 mm
  // self-collision thickness: the layers are pushed apart, but that correction of a gap that
  // existed before the step is not turned into velocity (pre-stabilisation), so the upper layer
  // does not fly up; gravity is off so that only the collision acts.
  const Layers l = twoLayers();
  Instance inst = makeInstance(l.fabric, l.start);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  p.self_thickness_m = 0.01f;
  ASSERT_TRUE(inst.setParams(p).isOk());
  ASSERT_TRUE(inst.setPinned(l.lower).isOk());
  std::vector<glm::vec3> x(inst.positions().begin(), inst.positions().end());
  for (std::size_t k = l.first_upper; k < x.size(); ++k) x[k].y = 0.004f;
  ASSERT_TRUE(inst.setPositions(x).isOk());
  Solver solver = makeSolver();
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_GT(lowestUpper(inst, l.first_upper), 0.0095f) << "separated to the thickness";
  // Without pre-stabilisation: 4.3 m/s, and the layer flies 0.47 m up.
  EXPECT_LT(inst.lastStats().max_speed_m_s, 0.2f) << "without a kick";
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_LT(lowestUpper(inst, l.first_upper), 0.012f) << "and stays there";
}

TEST(Solver, OneAndTwoThreadsGiveTheSameResult) {
  auto f = gridFabric(16, 1.0f);
  std::vector<std::vector<glm::vec3>> results;
  for (int threads : {1, 2}) {
    Instance inst = makeInstance(f, translated(f->restPositions(), {0, 0.6f, 0}));
    const Sphere s{{0, 0, 0}, 0.5f};
    ASSERT_TRUE(inst.setSpheres(std::span(&s, 1)).isOk());
    Solver solver = makeSolver(threads);
    EXPECT_EQ(solver.threads(), threads);
    for (int k = 0; k < 30; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    results.emplace_back(inst.positions().begin(), inst.positions().end());
  }
  // Constraints of one colour share no particle and per-particle passes are independent, so
  // the split between threads changes nothing.
  for (std::size_t k = 0; k < results[0].size(); ++k) EXPECT_EQ(results[0][k], results[1][k]) << k;
}

TEST(Solver, SeamPullsParticlesTogetherAndAttachmentHolds) {
  auto f = gridFabric(6, 0.5f);
  Instance inst = makeInstance(f);
  SimParams p;
  p.gravity_m_s2 = glm::vec3(0.0f);
  p.self_collision = true;
  ASSERT_TRUE(inst.setParams(p).isOk());
  auto seam = inst.addSeam(0, 5, 0.5f);  // opposite corners of the first row, rest 0.5 m apart
  ASSERT_TRUE(seam.isOk());
  ASSERT_TRUE(inst.setSeamLength(*seam, 0.3f).isOk());
  auto att = inst.addAttachment(35, glm::vec3(0.3f, 0.2f, 0.3f));
  ASSERT_TRUE(att.isOk());
  Solver solver = makeSolver();
  for (int k = 0; k < 120; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_LT(glm::length(inst.positions()[0] - inst.positions()[5]), 0.32f);
  EXPECT_LT(glm::length(inst.positions()[35] - glm::vec3(0.3f, 0.2f, 0.3f)), 0.01f);
  EXPECT_FALSE(inst.setSeamLength(7, 0.1f).isOk());
  EXPECT_FALSE(inst.addSeam(0, 0, 0.1f).isOk());
  EXPECT_FALSE(inst.addAttachment(99, glm::vec3(0)).isOk());
}

TEST(Solver, MovedPinReachesItsTarget) {
  auto f = gridFabric(5, 0.4f);
  Instance inst = makeInstance(f);
  const std::uint32_t pins[] = {0, 4};
  ASSERT_TRUE(inst.setPinned(pins).isOk());
  ASSERT_TRUE(inst.movePinned(0, f->restPositions()[0] + glm::vec3(0, 0.1f, 0)).isOk());
  Solver solver = makeSolver();
  ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
  EXPECT_NEAR(inst.positions()[0].y, 0.1f, 1e-6f);
  EXPECT_FALSE(inst.movePinned(7, glm::vec3(0)).isOk());  // not pinned
}

TEST(Solver, DivergenceIsReportedRolledBackAndResettable) {
  auto f = gridFabric(5, 0.4f);
  Instance inst = makeInstance(f);
  SimParams p;
  p.max_speed_m_s = 10.0f;
  ASSERT_TRUE(inst.setParams(p).isOk());
  std::vector<glm::vec3> v(f->particleCount(), glm::vec3(0.0f));
  v[7] = glm::vec3(1e4f, 0, 0);
  ASSERT_TRUE(inst.setVelocities(v).isOk());
  const std::vector<glm::vec3> before(inst.positions().begin(), inst.positions().end());
  Solver solver = makeSolver();
  const core::Status s = solver.step(inst, kFrame_s);
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kNumerical);
  EXPECT_NE(s.message().find("max_speed_m_s"), std::string::npos) << s.message();
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(inst.positions()[k], before[k]);
  inst.reset();
  for (const auto& vel : inst.velocities()) EXPECT_EQ(vel, glm::vec3(0.0f));
  EXPECT_TRUE(solver.step(inst, kFrame_s).isOk());
}

// --- Invalid input: each parameter is rejected with a message naming it --------------------

void expectParamRejected(void (*edit)(SimParams&), const std::string& needle) {
  auto f = gridFabric(3, 0.1f);
  Instance inst = makeInstance(f);
  SimParams p;
  edit(p);
  const core::Status s = inst.setParams(p);
  ASSERT_FALSE(s.isOk()) << needle;
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find(needle), std::string::npos) << s.message();
  EXPECT_EQ(inst.params().substeps, SimParams{}.substeps);  // the old parameters stay
}

TEST(SimParamsValidate, DefaultsAreValid) { EXPECT_TRUE(SimParams{}.validate().isOk()); }

TEST(SimParamsValidate, EachFieldIsChecked) {
  expectParamRejected([](SimParams& p) { p.substeps = 0; }, "substeps = 0");
  expectParamRejected([](SimParams& p) { p.substeps = 1000; }, "substeps = 1000");
  expectParamRejected([](SimParams& p) { p.gravity_m_s2.y = std::nanf(""); }, "gravity_m_s2");
  expectParamRejected([](SimParams& p) { p.strain_limit_iterations = -1; }, "strain_limit_iterations = -1");
  expectParamRejected([](SimParams& p) { p.stretch_compliance = -1.0f; }, "stretch_compliance = -1");
  expectParamRejected([](SimParams& p) { p.shear_compliance = std::nanf(""); }, "shear_compliance");
  expectParamRejected([](SimParams& p) { p.bend_compliance = -0.5f; }, "bend_compliance");
  expectParamRejected([](SimParams& p) { p.tether_slack = 2.0f; }, "tether_slack = 2");
  expectParamRejected([](SimParams& p) { p.damping_per_s = -1.0f; }, "damping_per_s");
  expectParamRejected([](SimParams& p) { p.rest_damping_per_s = -1.0f; }, "rest_damping_per_s = -1");
  expectParamRejected([](SimParams& p) { p.rest_speed_m_s = 0.0f; }, "rest_speed_m_s = 0");
  expectParamRejected([](SimParams& p) { p.drag_coefficient = 50.0f; }, "drag_coefficient");
  expectParamRejected([](SimParams& p) { p.skin_offset_m = 0.2f; }, "skin_offset_m = 0.2");
  expectParamRejected([](SimParams& p) { p.static_friction = -0.1f; }, "static_friction");
  expectParamRejected([](SimParams& p) { p.dynamic_friction = 0.9f; }, "dynamic_friction = 0.9 must not exceed static_friction");
  expectParamRejected([](SimParams& p) { p.max_body_depth_m = 0.0f; }, "max_body_depth_m");
  expectParamRejected([](SimParams& p) { p.self_thickness_m = 1.0f; }, "self_thickness_m");
  expectParamRejected([](SimParams& p) { p.max_speed_m_s = 0.0f; }, "max_speed_m_s");
  expectParamRejected([](SimParams& p) { p.sleep_speed_m_s = -1.0f; }, "sleep_speed_m_s = -1");
  expectParamRejected([](SimParams& p) { p.sleep_steps = 0; }, "sleep_steps = 0");
}

TEST(SolverValidate, BadThreadsAndTimeStep) {
  auto s0 = Solver::create({0});
  ASSERT_FALSE(s0.isOk());
  EXPECT_NE(s0.status().message().find("threads = 0"), std::string::npos);
  EXPECT_FALSE(Solver::create({17}).isOk());
  auto f = gridFabric(3, 0.1f);
  Instance inst = makeInstance(f);
  Solver solver = makeSolver();
  for (float dt : {0.0f, -0.01f, 0.5f, std::numeric_limits<float>::quiet_NaN()}) {
    const core::Status s = solver.step(inst, dt);
    ASSERT_FALSE(s.isOk()) << dt;
    EXPECT_NE(s.message().find("dt_s"), std::string::npos) << s.message();
  }
}

TEST(InstanceValidate, BadInputIsRejectedWithTheField) {
  auto f = gridFabric(3, 0.1f);
  EXPECT_FALSE(Instance::create(nullptr).isOk());
  std::vector<glm::vec3> few(4, glm::vec3(0));
  auto bad = Instance::create(f, few);
  ASSERT_FALSE(bad.isOk());
  EXPECT_NE(bad.status().message().find("initial_positions: 4 points"), std::string::npos);
  Instance inst = makeInstance(f);
  const std::uint32_t pins[] = {3, 42};
  const core::Status ps = inst.setPinned(pins);
  ASSERT_FALSE(ps.isOk());
  EXPECT_NE(ps.message().find("pinned[1] = 42"), std::string::npos) << ps.message();
  std::vector<glm::vec3> nan_pos(inst.particleCount(), glm::vec3(0));
  nan_pos[2].x = std::nanf("");
  EXPECT_NE(inst.setPositions(nan_pos).message().find("positions[2]"), std::string::npos);
  const std::uint32_t tris[] = {0, 1, 5};
  const glm::vec3 verts[] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_NE(inst.setBodyMesh(verts, tris).message().find("body indices[2] = 5"), std::string::npos);
  ASSERT_TRUE(inst.setBodyMesh(verts, std::span(tris, 0)).isOk());
  EXPECT_NE(inst.updateBodyPositions(std::span(verts, 2)).message().find("body positions: 2"),
            std::string::npos);
  const Sphere sp{{0, 0, 0}, -1.0f};
  EXPECT_NE(inst.setSpheres(std::span(&sp, 1)).message().find("spheres[0]"), std::string::npos);
  const Capsule cp{{0, 0, 0}, {0, 1, 0}, 0.0f};
  EXPECT_NE(inst.setCapsules(std::span(&cp, 1)).message().find("capsules[0]"), std::string::npos);
}

}  // namespace
}  // namespace figurine::cloth
