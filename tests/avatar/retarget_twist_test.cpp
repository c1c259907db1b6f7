// Swing-twist decomposition and the twist alignment of retargeting: hand-computed decompositions,
// the invariants (q = swing * twist, twist about the axis, swing perpendicular to it), and on
// the CMU walk: the BVH rest pose maps to twist-free local rotations with alignment and to
// twisted ones without it, while bone directions stay those of the source either way.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "avatar/animation.hpp"
#include "avatar/bvh.hpp"
#include "avatar/pool.hpp"
#include "avatar/retarget.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;
constexpr float kEps = 1e-5f;
constexpr float kRestTwistTolDeg = 0.05f;  // float round-off of the aligned rest rotations

float angleBetween(const glm::quat& a, const glm::quat& b) {
  return 2.0f * std::acos(std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b)))));
}

TEST(SwingTwist, PureTwistAndPureSwing) {
  const glm::vec3 y(0, 1, 0);
  const SwingTwist t = swingTwist(glm::angleAxis(0.7f, y), y);
  EXPECT_NEAR(t.twist_rad, 0.7f, kEps);
  EXPECT_LT(angleBetween(t.swing, glm::quat(1, 0, 0, 0)), 1e-4f);
  const SwingTwist s = swingTwist(glm::angleAxis(0.7f, glm::vec3(1, 0, 0)), y);
  EXPECT_NEAR(s.twist_rad, 0.0f, kEps);
  EXPECT_LT(angleBetween(s.swing, glm::angleAxis(0.7f, glm::vec3(1, 0, 0))), 1e-4f);
  // Negative twists keep their sign; the axis length does not matter.
  EXPECT_NEAR(swingTwist(glm::angleAxis(-1.2f, y), 3.0f * y).twist_rad, -1.2f, kEps);
  // q and -q are the same rotation.
  EXPECT_NEAR(swingTwist(-glm::angleAxis(0.4f, y), y).twist_rad, 0.4f, kEps);
}

TEST(SwingTwist, SwingThenTwistIsRecoveredExactly) {
  // q = S(0.5 rad about x) * T(0.9 rad about y): the decomposition about y returns both.
  const glm::quat swing = glm::angleAxis(0.5f, glm::vec3(1, 0, 0));
  const glm::quat twist = glm::angleAxis(0.9f, glm::vec3(0, 1, 0));
  const SwingTwist st = swingTwist(swing * twist, glm::vec3(0, 1, 0));
  EXPECT_NEAR(st.twist_rad, 0.9f, 1e-5f);
  EXPECT_LT(angleBetween(st.swing, swing), 1e-4f);
  EXPECT_LT(angleBetween(st.twist, twist), 1e-4f);
}

TEST(SwingTwist, InvariantsOnRandomRotations) {
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (int i = 0; i < 500; ++i) {
    const glm::quat q = glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
    const glm::vec3 axis = glm::normalize(glm::vec3(n(rng), n(rng), n(rng)));
    const SwingTwist st = swingTwist(q, axis);
    EXPECT_LT(angleBetween(st.swing * st.twist, q), 1e-3f) << i;
    // The twist's axis is `axis`; the swing's axis is perpendicular to it.
    const glm::vec3 tv(st.twist.x, st.twist.y, st.twist.z), sv(st.swing.x, st.swing.y, st.swing.z);
    if (glm::length(tv) > 1e-4f) {
      EXPECT_GT(std::abs(glm::dot(glm::normalize(tv), axis)), 0.9999f) << i;
    }
    if (glm::length(sv) > 1e-4f) {
      EXPECT_LT(std::abs(glm::dot(glm::normalize(sv), axis)), 1e-3f) << i;
    }
    EXPECT_LE(std::abs(st.twist_rad), glm::pi<float>() + kEps);
  }
}

TEST(SwingTwist, DegenerateInputs) {
  // Zero axis: identity parts. A 180 degree swing: the twist is undefined, reported as none.
  const SwingTwist z = swingTwist(glm::angleAxis(0.3f, glm::vec3(0, 0, 1)), glm::vec3(0));
  EXPECT_EQ(z.twist_rad, 0.0f);
  const SwingTwist half = swingTwist(glm::angleAxis(glm::pi<float>(), glm::vec3(1, 0, 0)), glm::vec3(0, 1, 0));
  EXPECT_EQ(half.twist_rad, 0.0f);
  EXPECT_LT(angleBetween(half.swing * half.twist, glm::angleAxis(glm::pi<float>(), glm::vec3(1, 0, 0))), 1e-4f);
}

std::string sharedData() {
  if (const char* e = std::getenv("FIGURINE_SHARED_DATA"); e != nullptr && *e != '\0') return e;
  return FIGURINE_SHARED_DATA;
}

// Largest |twist| (degrees) about its own rest direction over the bones' first key, in the BVH
// rest pose (every channel zero).
float worstRestTwistDeg(const Clip& clip, const Skeleton& sk, std::string* which) {
  float worst = 0.0f;
  for (const BoneTrack& t : clip.tracks) {
    const int b = sk.find(t.bone);
    if (b <= 0 || t.rotation.values.empty()) continue;
    const float deg = std::abs(glm::degrees(swingTwist(t.rotation.values[0], sk.bones[b].direction()).twist_rad));
    if (deg > worst) {
      worst = deg;
      *which = t.bone;
    }
  }
  return worst;
}

TEST(RetargetTwist, CmuRestPoseMapsToTwistFreeRotationsAndDirectionsAreKept) {
  const fs::path file = fs::path(sharedData()) / "mocap/cmu-via-makehuman-history/12_03.bvh";
  if (!fs::exists(file)) GTEST_SKIP() << "shared data not found (" << file << "): needs the CMU BVH files";
  auto pool = loadPool(fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
  ASSERT_TRUE(pool.isOk()) << pool.status().message();
  auto motion = loadBvh(file);
  ASSERT_TRUE(motion.isOk()) << motion.status().message();
  // Two frames of the BVH rest pose (all channels zero).
  BvhMotion rest = *motion;
  rest.frame_count = 2;
  rest.frames.assign(static_cast<size_t>(2 * rest.channel_count), 0.0f);
  RetargetOptions with, without;
  without.align_twist = false;
  auto a = retargetBvh(rest, pool->skeleton, cmuBoneMap(), with);
  auto b = retargetBvh(rest, pool->skeleton, cmuBoneMap(), without);
  ASSERT_TRUE(a.isOk() && b.isOk());
  std::string bone_a, bone_b;
  const float twist_with = worstRestTwistDeg(*a, pool->skeleton, &bone_a);
  const float twist_without = worstRestTwistDeg(*b, pool->skeleton, &bone_b);
  std::printf("worst rest-pose twist: %.2f deg (%s) with alignment, %.2f deg (%s) without\n", twist_with,
              bone_a.c_str(), twist_without, bone_b.c_str());
  EXPECT_LT(twist_with, kRestTwistTolDeg);
  EXPECT_GT(twist_without, 5.0f) << "the CMU T-pose and our A-pose differ: without alignment a twist shows";

  // On the real walk, every mapped bone points the same way with and without alignment (the
  // correction only rolls bones about their own axes).
  RetargetOptions o;
  o.duration_s = 1.0f;
  RetargetOptions o2 = o;
  o2.align_twist = false;
  auto wa = retargetBvh(*motion, pool->skeleton, cmuBoneMap(), o);
  auto wb = retargetBvh(*motion, pool->skeleton, cmuBoneMap(), o2);
  ASSERT_TRUE(wa.isOk() && wb.isOk());
  auto aa = buildAnimation(*wa, pool->skeleton);
  auto ab = buildAnimation(*wb, pool->skeleton);
  ASSERT_TRUE(aa.isOk() && ab.isOk());
  const Skeleton& sk = pool->skeleton;
  std::vector<Transform> la(sk.bones.size()), lb(sk.bones.size());
  std::vector<glm::mat4> ma(sk.bones.size()), mb(sk.bones.size());
  float worst_dir_deg = 0.0f;
  for (float t = 0.0f; t < 1.0f; t += 0.1f) {
    ASSERT_TRUE((SamplingJob{&*aa, t, false, la}.run()).isOk());
    ASSERT_TRUE((SamplingJob{&*ab, t, false, lb}.run()).isOk());
    ASSERT_TRUE((LocalToModelJob{&sk, la, ma}.run()).isOk());
    ASSERT_TRUE((LocalToModelJob{&sk, lb, mb}.run()).isOk());
    for (size_t i = 0; i < sk.bones.size(); ++i) {
      const glm::vec3 d = sk.bones[i].direction();
      const glm::vec3 da = glm::normalize(glm::vec3(ma[i] * glm::vec4(d, 0.0f)));
      const glm::vec3 db = glm::normalize(glm::vec3(mb[i] * glm::vec4(d, 0.0f)));
      worst_dir_deg = std::max(worst_dir_deg, glm::degrees(std::acos(std::min(1.0f, glm::dot(da, db)))));
    }
  }
  EXPECT_LT(worst_dir_deg, 0.1f);
}

}  // namespace
}  // namespace figurine::avatar
