// Body-collider broad phase: the per-particle candidate cache of a static body
// (SolverOptions::reuse_body_candidates) must give exactly the results of a fresh search every
// step, for any thread count; it must actually be used once the cloth settles; it must be
// dropped when the body or the collider parameters change; and triangles far larger than the
// hash cells (filed in the "oversized" list) must still be found far from their corners.
#include "cloth/fabric.hpp"
#include "cloth/instance.hpp"
#include "cloth/solver.hpp"
#include "test_fabric.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

constexpr float kFrame_s = 1.0f / 60.0f;

// A UV sphere of radius r at c, counter-clockwise seen from outside (the body inside).
void sphereMesh(int rings, int segments, float r, const glm::vec3& c, std::vector<glm::vec3>& v,
                std::vector<std::uint32_t>& t) {
  v.clear();
  t.clear();
  const float pi = std::numbers::pi_v<float>;
  for (int i = 0; i <= rings; ++i) {
    const float th = pi * static_cast<float>(i) / static_cast<float>(rings);
    for (int j = 0; j < segments; ++j) {
      const float ph = 2.0f * pi * static_cast<float>(j) / static_cast<float>(segments);
      v.push_back(c + r * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
    }
  }
  auto id = [segments](int i, int j) {
    return static_cast<std::uint32_t>(i * segments + (j % segments));
  };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      // Ring i is above ring i+1; (i,j) → (i,j+1) → (i+1,j) is counter-clockwise from outside.
      if (i > 0) t.insert(t.end(), {id(i, j), id(i, j + 1), id(i + 1, j)});
      if (i + 1 < rings) t.insert(t.end(), {id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
    }
}

struct DropRun {
  std::vector<std::vector<glm::vec3>> frames;  // positions after every step
  long reused = 0;                              // sum of StepStats::body_candidates_reused
  long particle_steps = 0;                      // free particles × steps
  long reused_late = 0, particle_steps_late = 0;  // the same over the last 30 steps
};

// A 24² cloth of 0.8 m dropped 5 cm onto a 0.3 m sphere mesh; after `teleport_at` steps the
// sphere jumps 1 cm sideways (the cache must be dropped), after `offset_at` the skin offset
// changes (likewise).
DropRun dropOnSphere(bool reuse, int threads, int steps, int teleport_at, int offset_at) {
  DropRun out;
  auto f = gridFabric(24, 0.8f);
  std::vector<glm::vec3> start(f->restPositions().begin(), f->restPositions().end());
  for (auto& p : start) p.y = 0.35f;
  auto inst_r = Instance::create(f, start);
  EXPECT_TRUE(inst_r.isOk());
  Instance inst = std::move(inst_r).value();
  std::vector<glm::vec3> bv;
  std::vector<std::uint32_t> bt;
  sphereMesh(24, 48, 0.3f, glm::vec3(0.0f), bv, bt);
  EXPECT_TRUE(inst.setBodyMesh(bv, bt).isOk());
  SolverOptions o;
  o.threads = threads;
  o.reuse_body_candidates = reuse;
  auto solver_r = Solver::create(o);
  EXPECT_TRUE(solver_r.isOk());
  Solver solver = std::move(solver_r).value();
  for (int k = 0; k < steps; ++k) {
    if (k == teleport_at) {
      for (auto& p : bv) p.x += 0.01f;
      EXPECT_TRUE(inst.teleportBodyPositions(bv).isOk());
    }
    if (k == offset_at) {
      SimParams p = inst.params();
      p.skin_offset_m = 0.006f;
      EXPECT_TRUE(inst.setParams(p).isOk());
    }
    EXPECT_TRUE(solver.step(inst, kFrame_s).isOk()) << "step " << k;
    out.frames.emplace_back(inst.positions().begin(), inst.positions().end());
    if (inst.lastStats().asleep) continue;
    out.reused += inst.lastStats().body_candidates_reused;
    out.particle_steps += static_cast<long>(inst.particleCount());
    if (k >= steps - 30) {
      out.reused_late += inst.lastStats().body_candidates_reused;
      out.particle_steps_late += static_cast<long>(inst.particleCount());
    }
  }
  return out;
}

void expectSameFrames(const DropRun& a, const DropRun& b, const char* what) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f)
    for (std::size_t k = 0; k < a.frames[f].size(); ++k)
      ASSERT_EQ(a.frames[f][k], b.frames[f][k]) << what << ": step " << f << ", particle " << k;
}

TEST(BodyCandidateCache, ReuseGivesTheFreshSearchResultForOneAndTwoThreads) {
  // Sleeping would end the comparison early; the defaults let it sleep only after ~2 s.
  const DropRun fresh = dropOnSphere(false, 1, 150, -1, -1);
  const DropRun cached1 = dropOnSphere(true, 1, 150, -1, -1);
  // Two threads over the first 80 steps (the worker pool is slow on an oversubscribed machine).
  DropRun cached2 = dropOnSphere(true, 2, 80, -1, -1);
  EXPECT_EQ(fresh.reused, 0) << "reuse off searches every particle afresh";
  expectSameFrames(fresh, cached1, "cached, 1 thread");
  DropRun fresh80 = fresh;
  fresh80.frames.resize(80);
  expectSameFrames(fresh80, cached2, "cached, 2 threads");
  EXPECT_GT(cached2.reused, 0);
  // The cache is used: once the cloth lies on the sphere most particles keep their lists.
  ASSERT_GT(cached1.particle_steps_late, 0);
  EXPECT_GT(static_cast<double>(cached1.reused_late) / static_cast<double>(cached1.particle_steps_late), 0.5)
      << "reused " << cached1.reused_late << " of " << cached1.particle_steps_late;
  // The cloth lies on the sphere (the comparison is not between two cloths that missed it).
  float top = -1.0f;
  for (const auto& p : cached1.frames.back()) top = std::max(top, p.y);
  EXPECT_LT(top, 0.32f);
  EXPECT_GT(top, 0.29f);
}

TEST(BodyCandidateCache, ATeleportAndAChangedOffsetDropTheLists) {
  const DropRun fresh = dropOnSphere(false, 1, 100, 60, 80);
  const DropRun cached = dropOnSphere(true, 1, 100, 60, 80);
  expectSameFrames(fresh, cached, "teleport at 60, offset at 80");
  EXPECT_GT(cached.reused, 0) << "the lists were in use around both changes";
}

TEST(BodyCandidateCache, MovingBodyIsTheSameForOneAndTwoThreads) {
  std::vector<std::vector<glm::vec3>> ends;
  for (int threads : {1, 2}) {
    auto f = gridFabric(20, 0.8f);
    std::vector<glm::vec3> start(f->restPositions().begin(), f->restPositions().end());
    for (auto& p : start) p.y = 0.33f;
    Instance inst = std::move(Instance::create(f, start)).value();
    std::vector<glm::vec3> bv;
    std::vector<std::uint32_t> bt;
    sphereMesh(16, 32, 0.3f, glm::vec3(0.0f), bv, bt);
    ASSERT_TRUE(inst.setBodyMesh(bv, bt).isOk());
    SolverOptions o;
    o.threads = threads;
    Solver solver = std::move(Solver::create(o)).value();
    for (int k = 0; k < 30; ++k) {
      for (auto& p : bv) p += glm::vec3(0.002f, 0.001f * std::sin(0.2f * static_cast<float>(k)), 0.0f);
      ASSERT_TRUE(inst.updateBodyPositions(bv).isOk());
      ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
      EXPECT_EQ(inst.lastStats().body_candidates_reused, 0) << "a moving body has no cache";
    }
    ends.emplace_back(inst.positions().begin(), inst.positions().end());
  }
  for (std::size_t k = 0; k < ends[0].size(); ++k) ASSERT_EQ(ends[0][k], ends[1][k]) << k;
}

TEST(BodyCandidateCache, AHugeTriangleAmongSmallOnesIsFoundFarFromItsCorners) {
  // 2,000 tiny triangles (1 mm) far away make the hash cells small; the floor is two 6 m
  // triangles, spanning hundreds of cells. A cloth dropped onto the floor's middle, metres from
  // its corners, must land on it: such triangles are filed in a list every query visits (they
  // used to be filed in the first 16 cells per axis only, and the cloth fell through).
  std::vector<glm::vec3> bv = {{-3.0f, 0.0f, -3.0f}, {-3.0f, 0.0f, 3.0f}, {3.0f, 0.0f, 3.0f},
                               {3.0f, 0.0f, -3.0f}};
  std::vector<std::uint32_t> bt = {0, 1, 2, 0, 2, 3};  // counter-clockwise from +Y
  for (int k = 0; k < 2000; ++k) {
    const glm::vec3 o(10.0f + 0.01f * static_cast<float>(k % 50), 5.0f, 0.01f * static_cast<float>(k / 50));
    const auto base = static_cast<std::uint32_t>(bv.size());
    bv.insert(bv.end(), {o, o + glm::vec3(0.0f, 0.0f, 0.001f), o + glm::vec3(0.001f, 0.0f, 0.0f)});
    bt.insert(bt.end(), {base, base + 1, base + 2});
  }
  for (const bool reuse : {false, true}) {
    auto f = gridFabric(10, 0.3f);
    std::vector<glm::vec3> start(f->restPositions().begin(), f->restPositions().end());
    for (auto& p : start) p += glm::vec3(0.5f, 0.05f, 0.7f);
    Instance inst = std::move(Instance::create(f, start)).value();
    ASSERT_TRUE(inst.setBodyMesh(bv, bt).isOk());
    SolverOptions o;
    o.reuse_body_candidates = reuse;
    Solver solver = std::move(Solver::create(o)).value();
    for (int k = 0; k < 60; ++k) ASSERT_TRUE(solver.step(inst, kFrame_s).isOk());
    float lowest = 1.0f;
    for (const auto& p : inst.positions()) lowest = std::min(lowest, p.y);
    EXPECT_GT(lowest, 0.002f) << "reuse " << reuse << ": the cloth stays on the floor";
    EXPECT_LT(lowest, 0.01f) << "reuse " << reuse << ": and lies on it";
  }
}

}  // namespace
}  // namespace figurine::cloth
