// CPU skinning invariants: the bind pose reproduces the rest mesh, rigid single-joint vertices,
// linearity in the weights, dual quaternions against candy-wrapper collapse, input validation.
#include <filesystem>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "avatar/animation.hpp"
#include "avatar/pool.hpp"
#include "avatar/skinning.hpp"

namespace figurine::avatar {
namespace {

const Pool& femalePool() {
  static const Pool kPool = [] {
    auto p = loadPool(std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
    EXPECT_TRUE(p.isOk()) << p.status().message();
    return p.isOk() ? std::move(p).value() : Pool{};
  }();
  return kPool;
}

struct Skinned {
  std::vector<glm::vec3> positions, normals;
};

Skinned skin(const Pool& pool, std::span<const Transform> pose, SkinningMethod method) {
  const Skeleton& sk = pool.skeleton;
  std::vector<glm::mat4> model(sk.bones.size()), k(sk.bones.size());
  std::vector<DualQuat> dq(sk.bones.size());
  EXPECT_TRUE((LocalToModelJob{&sk, pose, model}.run().isOk()));
  EXPECT_TRUE(skinningMatrices(sk, model, k).isOk());
  EXPECT_TRUE(toDualQuats(k, dq).isOk());
  Skinned out;
  out.positions.resize(pool.mesh.vertexCount());
  out.normals.resize(pool.mesh.vertexCount());
  SkinningJob job;
  job.method = method;
  job.joint_matrices = k;
  job.joint_dual_quats = dq;
  job.in_positions = pool.mesh.positions;
  job.in_normals = pool.mesh.normals;
  job.joints = pool.mesh.joints;
  job.weights = pool.mesh.weights;
  job.out_positions = out.positions;
  job.out_normals = out.normals;
  const core::Status st = job.run();
  EXPECT_TRUE(st.isOk()) << st.message();
  return out;
}

std::vector<Transform> rest(const Skeleton& s) {
  std::vector<Transform> r(s.bones.size());
  EXPECT_TRUE(restLocalPose(s, r).isOk());
  return r;
}

TEST(Skinning, BindPoseReproducesTheRestMesh) {
  const Pool& pool = femalePool();
  ASSERT_FALSE(pool.mesh.positions.empty());
  ASSERT_FALSE(pool.mesh.normals.empty());
  const auto r = rest(pool.skeleton);
  for (SkinningMethod m : {SkinningMethod::kLinear, SkinningMethod::kDualQuaternion}) {
    const Skinned s = skin(pool, r, m);
    float worst = 0.0f, worst_n = 0.0f;
    for (std::size_t v = 0; v < s.positions.size(); ++v) {
      worst = std::max(worst, glm::length(s.positions[v] - pool.mesh.positions[v]));
      worst_n = std::max(worst_n, glm::length(s.normals[v] - pool.mesh.normals[v]));
    }
    EXPECT_LT(worst, 1e-5f) << "method " << static_cast<int>(m);
    EXPECT_LT(worst_n, 1e-4f) << "method " << static_cast<int>(m);
  }
}

TEST(Skinning, PoolWeightsAreNormalised) {
  const Pool& pool = femalePool();
  for (std::size_t v = 0; v < pool.mesh.weights.size(); ++v) {
    const glm::vec4 w = pool.mesh.weights[v];
    ASSERT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-4f) << v;
    for (int k = 0; k < 4; ++k) ASSERT_GE(w[k], 0.0f);
  }
}

TEST(Skinning, FullyWeightedVerticesMoveRigidlyWithTheirBone) {
  const Pool& pool = femalePool();
  const Skeleton& sk = pool.skeleton;
  auto pose = rest(sk);
  // The non-root bone with the most vertices weighted to it alone (pool weights are smoothed, so
  // that is not every bone).
  std::vector<int> alone(sk.bones.size(), 0);
  for (std::size_t v = 0; v < pool.mesh.weights.size(); ++v)
    if (pool.mesh.weights[v].x >= 0.9999f) ++alone[pool.mesh.joints[v].x];
  int arm = 1;
  for (std::size_t b = 1; b < alone.size(); ++b)
    if (alone[b] > alone[arm]) arm = static_cast<int>(b);
  ASSERT_GT(alone[arm], 10) << "no bone has vertices weighted to it alone";
  pose[arm].rotation = glm::angleAxis(glm::radians(70.0f), glm::normalize(glm::vec3(0.3f, 1, 0.2f)));
  pose[0].translation += glm::vec3(0.1f, 0.0f, -0.2f);
  pose[0].rotation = glm::angleAxis(glm::radians(30.0f), glm::vec3(0, 1, 0));
  std::vector<glm::mat4> model(sk.bones.size());
  ASSERT_TRUE((LocalToModelJob{&sk, pose, model}.run().isOk()));
  for (SkinningMethod m : {SkinningMethod::kLinear, SkinningMethod::kDualQuaternion}) {
    const Skinned s = skin(pool, pose, m);
    int checked = 0;
    for (std::size_t v = 0; v < s.positions.size(); ++v) {
      const glm::vec4 w = pool.mesh.weights[v];
      if (w.x < 0.9999f || pool.mesh.joints[v].x != arm) continue;
      ++checked;
      // Rigid: the vertex keeps its position in the bone's frame.
      const glm::vec3 expect = glm::vec3(model[arm] * glm::vec4(pool.mesh.positions[v] - sk.bones[arm].head_m, 1));
      ASSERT_LT(glm::length(s.positions[v] - expect), 2e-5f) << v;
    }
    EXPECT_GT(checked, 10);
  }
}

TEST(Skinning, LinearBlendIsLinearInTheWeights) {
  const glm::mat4 a = glm::translate(glm::mat4(1), glm::vec3(1, 0, 0));
  const glm::mat4 b = glm::rotate(glm::mat4(1), glm::radians(90.0f), glm::vec3(0, 0, 1));
  const std::vector<glm::mat4> k = {a, b};
  const std::vector<glm::vec3> p = {{1, 0, 0}};
  const std::vector<glm::u16vec4> j = {{0, 1, 0, 0}};
  const std::vector<glm::vec4> w = {{0.25f, 0.75f, 0, 0}};
  std::vector<glm::vec3> out(1);
  SkinningJob job;
  job.joint_matrices = k;
  job.in_positions = p;
  job.joints = j;
  job.weights = w;
  job.out_positions = out;
  ASSERT_TRUE(job.run().isOk());
  const glm::vec3 expect = 0.25f * glm::vec3(2, 0, 0) + 0.75f * glm::vec3(0, 1, 0);
  EXPECT_LT(glm::length(out[0] - expect), 1e-6f);
}

// Candy wrapper: a vertex weighted half/half between a fixed joint and one twisted by 180
// degrees about the bone axis collapses onto the axis under LBS; DQS keeps its distance.
TEST(Skinning, DualQuaternionsAvoidTheCandyWrapper) {
  const glm::mat4 fixed(1.0f);
  const glm::mat4 twisted = glm::rotate(glm::mat4(1), glm::radians(170.0f), glm::vec3(1, 0, 0));
  const std::vector<glm::mat4> k = {fixed, twisted};
  std::vector<DualQuat> dq(2);
  ASSERT_TRUE(toDualQuats(k, dq).isOk());
  const std::vector<glm::vec3> p = {{0.5f, 0.05f, 0.0f}};  // 5 cm from the x axis
  const std::vector<glm::u16vec4> j = {{0, 1, 0, 0}};
  const std::vector<glm::vec4> w = {{0.5f, 0.5f, 0, 0}};
  std::vector<glm::vec3> lbs(1), dqs(1);
  SkinningJob job;
  job.joint_matrices = k;
  job.joint_dual_quats = dq;
  job.in_positions = p;
  job.joints = j;
  job.weights = w;
  job.out_positions = lbs;
  ASSERT_TRUE(job.run().isOk());
  job.method = SkinningMethod::kDualQuaternion;
  job.out_positions = dqs;
  ASSERT_TRUE(job.run().isOk());
  const float r_lbs = glm::length(glm::vec2(lbs[0].y, lbs[0].z));
  const float r_dqs = glm::length(glm::vec2(dqs[0].y, dqs[0].z));
  EXPECT_LT(r_lbs, 0.01f);              // collapsed to under 1 cm of the axis
  EXPECT_NEAR(r_dqs, 0.05f, 1e-5f);     // radius kept
  EXPECT_NEAR(dqs[0].x, 0.5f, 1e-5f);
}

TEST(Skinning, RejectsBadInputWithoutWriting) {
  const std::vector<glm::mat4> k = {glm::mat4(1)};
  const std::vector<glm::vec3> p = {{1, 2, 3}};
  const std::vector<glm::u16vec4> j = {{3, 0, 0, 0}};
  const std::vector<glm::vec4> w = {{1, 0, 0, 0}};
  std::vector<glm::vec3> out = {{9, 9, 9}};
  SkinningJob job;
  job.joint_matrices = k;
  job.in_positions = p;
  job.joints = j;
  job.weights = w;
  job.out_positions = out;
  const core::Status st = job.run();
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("joint 3 must be below the joint count 1"), std::string::npos)
      << st.message();
  EXPECT_EQ(out[0].x, 9.0f);
  std::vector<glm::vec3> none;
  job.out_positions = none;
  EXPECT_FALSE(job.run().isOk());
  job.out_positions = out;
  job.joint_matrices = {};
  EXPECT_FALSE(job.run().isOk());
  std::vector<DualQuat> dq(1);
  const std::vector<glm::mat4> bad = {glm::mat4(NAN)};
  EXPECT_FALSE(toDualQuats(bad, dq).isOk());
}

}  // namespace
}  // namespace figurine::avatar
