// Clips, sampling, blending and local-to-model: hand-computed cases and validation.
#include <cmath>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "avatar/animation.hpp"

namespace figurine::avatar {
namespace {

constexpr float kTol = 1e-5f;

// A three-bone chain: root at (0,1,0), child 0.5 m up, grandchild 0.4 m up.
Skeleton chain() {
  Skeleton s;
  s.bones.push_back({"root", -1, {0, 1, 0}, {0, 1.5f, 0}});
  s.bones.push_back({"mid", 0, {0, 1.5f, 0}, {0, 1.9f, 0}});
  s.bones.push_back({"tip", 1, {0, 1.9f, 0}, {0, 2.2f, 0}});
  return s;
}

glm::quat qz(float deg) { return glm::angleAxis(glm::radians(deg), glm::vec3(0, 0, 1)); }

// Rotation angle of a^-1 b (radians), well conditioned near zero (atan2, not acos).
float angleBetween(const glm::quat& a, const glm::quat& b) {
  const glm::quat d = glm::inverse(a) * b;
  return 2.0f * std::atan2(glm::length(glm::vec3(d.x, d.y, d.z)), std::fabs(d.w));
}

Clip twoKeyClip(Interpolation interp = Interpolation::kLinear) {
  Clip c;
  c.name = "test";
  c.duration_s = 2.0f;
  BoneTrack t;
  t.bone = "mid";
  t.rotation.interpolation = interp;
  t.rotation.times_s = {0.0f, 2.0f};
  t.rotation.values = {qz(0), qz(90)};
  c.tracks.push_back(t);
  BoneTrack r;
  r.bone = "root";
  r.translation.interpolation = interp;
  r.translation.times_s = {0.0f, 1.0f, 2.0f};
  r.translation.values = {{0, 0, 0}, {0, 0, 1}, {0, 0, 3}};
  c.tracks.push_back(r);
  return c;
}

std::vector<Transform> sample(const Animation& a, float t, bool loop = true) {
  std::vector<Transform> out(a.boneCount());
  SamplingJob job{&a, t, loop, out};
  EXPECT_TRUE(job.run().isOk());
  return out;
}

TEST(AnimationClip, DefaultClipIsRejected) {
  Clip c;
  const core::Status st = c.validate();
  EXPECT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("duration_s"), std::string::npos) << st.message();
}

TEST(AnimationClip, RejectsEachBrokenRule) {
  auto expectBad = [](Clip c, const char* needle) {
    const core::Status st = c.validate();
    EXPECT_FALSE(st.isOk()) << needle;
    EXPECT_NE(st.message().find(needle), std::string::npos) << st.message();
  };
  Clip c = twoKeyClip();
  c.tracks[0].rotation.times_s = {0.0f, 0.0f};
  expectBad(c, "above the previous key");
  c = twoKeyClip();
  c.tracks[0].rotation.times_s = {0.0f, 3.0f};
  expectBad(c, "must not exceed duration_s");
  c = twoKeyClip();
  c.tracks[0].rotation.values.pop_back();
  expectBad(c, "1 values for 2 keys");
  c = twoKeyClip(Interpolation::kCubicSpline);
  expectBad(c, "cubic needs 3 per key");
  c = twoKeyClip();
  c.tracks[0].rotation.values[1] = glm::quat(0, 0, 0, 0);
  expectBad(c, "non-zero quaternion");
  c = twoKeyClip();
  c.tracks[1].translation.values[1].x = NAN;
  expectBad(c, "must be finite");
  c = twoKeyClip();
  c.tracks[1].bone = "mid";
  expectBad(c, "more than one track");
  c = twoKeyClip();
  c.tracks[0].bone.clear();
  expectBad(c, "no bone name");
  c = twoKeyClip();
  c.tracks[0].rotation.times_s[0] = -1.0f;
  expectBad(c, ">= 0");
}

TEST(AnimationBuild, UnknownBoneIsNotFoundUnlessIgnored) {
  Clip c = twoKeyClip();
  c.tracks[0].bone = "finger";
  auto a = buildAnimation(c, chain());
  ASSERT_FALSE(a.isOk());
  EXPECT_EQ(a.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(a.status().message().find("finger"), std::string::npos);
  AnimationBuildOptions o;
  o.ignore_unknown_bones = true;
  EXPECT_TRUE(buildAnimation(c, chain(), o).isOk());
}

TEST(AnimationSampling, AtKeysGivesKeyValues) {
  auto a = buildAnimation(twoKeyClip(), chain());
  ASSERT_TRUE(a.isOk()) << a.status().message();
  auto p = sample(*a, 0.0f, false);
  EXPECT_LT(angleBetween(p[1].rotation, qz(0)), kTol);
  EXPECT_NEAR(p[0].translation.z, 0.0f, kTol);
  EXPECT_NEAR(p[0].translation.y, 1.0f, kTol);  // rest translation kept
  p = sample(*a, 1.0f, false);
  EXPECT_NEAR(p[0].translation.z, 1.0f, kTol);
  p = sample(*a, 2.0f, false);
  EXPECT_LT(angleBetween(p[1].rotation, qz(90)), 1e-3f);
  EXPECT_NEAR(p[0].translation.z, 3.0f, kTol);
  // Bones without a track stay at rest.
  EXPECT_NEAR(p[2].translation.y, 0.4f, kTol);
  EXPECT_LT(angleBetween(p[2].rotation, glm::quat(1, 0, 0, 0)), kTol);
}

TEST(AnimationSampling, BetweenKeysInterpolates) {
  auto a = buildAnimation(twoKeyClip(), chain());
  ASSERT_TRUE(a.isOk());
  auto p = sample(*a, 0.5f, false);
  // Slerp at a quarter: 22.5 degrees about z; lerp of translation 0 -> 1 at 0.5.
  EXPECT_LT(angleBetween(p[1].rotation, qz(22.5f)), 1e-4f);
  EXPECT_NEAR(p[0].translation.z, 0.5f, kTol);
  p = sample(*a, 1.5f, false);
  EXPECT_NEAR(p[0].translation.z, 2.0f, kTol);
  EXPECT_NEAR(glm::length(p[1].rotation), 1.0f, kTol);
}

TEST(AnimationSampling, StepHoldsThePreviousKey) {
  auto a = buildAnimation(twoKeyClip(Interpolation::kStep), chain());
  ASSERT_TRUE(a.isOk());
  auto p = sample(*a, 1.999f, false);
  EXPECT_NEAR(p[0].translation.z, 1.0f, kTol);
  EXPECT_LT(angleBetween(p[1].rotation, qz(0)), kTol);
}

TEST(AnimationSampling, CubicSplineFollowsGltfHermite) {
  Clip c;
  c.name = "cubic";
  c.duration_s = 1.0f;
  BoneTrack t;
  t.bone = "root";
  t.translation.interpolation = Interpolation::kCubicSpline;
  t.translation.times_s = {0.0f, 1.0f};
  // in, value, out per key: p0 = 0 with out-tangent 3; p1 = 1 with in-tangent 0.
  t.translation.values = {{0, 0, 0}, {0, 0, 0}, {3, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 0, 0}};
  c.tracks.push_back(t);
  auto a = buildAnimation(c, chain());
  ASSERT_TRUE(a.isOk()) << a.status().message();
  const float s = 0.25f;
  const float h = (-2 * s * s * s + 3 * s * s) * 1.0f + (s * s * s - 2 * s * s + s) * 3.0f;
  auto p = sample(*a, s, false);
  EXPECT_NEAR(p[0].translation.x, h, kTol);
  EXPECT_NEAR(sample(*a, 1.0f, false)[0].translation.x, 1.0f, kTol);
}

TEST(AnimationSampling, LoopingWrapsAndAccumulatesRootMotion) {
  Clip c = twoKeyClip();
  c.loop_displacement_m = {0, 0, 3};
  auto a = buildAnimation(c, chain());
  ASSERT_TRUE(a.isOk());
  auto p = sample(*a, 2.5f, true);  // one loop + 0.5 s
  EXPECT_NEAR(p[0].translation.z, 3.0f + 0.5f, kTol);
  EXPECT_LT(angleBetween(p[1].rotation, qz(22.5f)), 1e-4f);
  p = sample(*a, -0.5f, true);  // wraps backwards into the previous loop
  EXPECT_NEAR(p[0].translation.z, -3.0f + 2.0f, kTol);
  p = sample(*a, 2.5f, false);  // clamped
  EXPECT_NEAR(p[0].translation.z, 3.0f, kTol);
}

TEST(AnimationSampling, RootMotionScalesWithLegLength) {
  Skeleton legs;
  legs.bones.push_back({"pelvis", -1, {0, 1, 0}, {0, 1.1f, 0}});
  legs.bones.push_back({"thigh_l", 0, {0.1f, 1, 0}, {0.1f, 0.5f, 0}});
  legs.bones.push_back({"calf_l", 1, {0.1f, 0.5f, 0}, {0.1f, 0.1f, 0}});
  EXPECT_NEAR(legLengthM(legs), 0.9f, kTol);
  Clip c;
  c.name = "walk";
  c.duration_s = 1.0f;
  c.reference_leg_length_m = 0.6f;
  BoneTrack t;
  t.bone = "pelvis";
  t.translation.times_s = {0.0f, 1.0f};
  t.translation.values = {{0, 0, 0}, {0, 0, 1}};
  c.tracks.push_back(t);
  auto a = buildAnimation(c, legs);
  ASSERT_TRUE(a.isOk());
  EXPECT_NEAR(a->translationScale(), 1.5f, kTol);
  EXPECT_NEAR(sample(*a, 1.0f, false)[0].translation.z, 1.5f, kTol);
}

TEST(AnimationSampling, RejectsBadInputWithoutWriting) {
  auto a = buildAnimation(twoKeyClip(), chain());
  ASSERT_TRUE(a.isOk());
  std::vector<Transform> out(2);
  out[0].translation = {7, 7, 7};
  SamplingJob job{&*a, 0.0f, true, out};
  EXPECT_FALSE(job.run().isOk());
  EXPECT_EQ(out[0].translation.x, 7.0f);
  std::vector<Transform> ok(3);
  SamplingJob nan_job{&*a, NAN, true, ok};
  EXPECT_FALSE(nan_job.run().isOk());
  SamplingJob null_job{nullptr, 0.0f, true, ok};
  EXPECT_FALSE(null_job.run().isOk());
}

TEST(Slerp, TakesTheShortestPath) {
  const glm::quat a = qz(10.0f);
  const glm::quat b = -qz(30.0f);  // same rotation as qz(30), opposite hemisphere
  const glm::quat m = slerpShortest(a, b, 0.5f);
  EXPECT_LT(angleBetween(m, qz(20.0f)), 1e-4f);
  // Through 180: from +170 to -170 degrees the short way is 20 degrees, not 340.
  const glm::quat c = slerpShortest(qz(170.0f), qz(-170.0f), 0.5f);
  EXPECT_LT(angleBetween(c, qz(180.0f)), 1e-3f);
  // Nearly parallel inputs (nlerp branch) stay unit.
  EXPECT_NEAR(glm::length(slerpShortest(qz(1.0f), qz(1.01f), 0.3f)), 1.0f, kTol);
  // Constant angular speed: a quarter of the way is a quarter of the angle.
  EXPECT_LT(angleBetween(slerpShortest(qz(0), qz(120), 0.25f), qz(30)), 1e-4f);
}

TEST(Blending, WeightsMixPoses) {
  std::vector<Transform> a(2), b(2), out(2);
  a[0].translation = {0, 0, 0};
  b[0].translation = {2, 4, 0};
  a[1].rotation = qz(0);
  b[1].rotation = -qz(80);
  b[1].scale = {3, 3, 3};
  BlendingJob job{a, b, 0.25f, out};
  ASSERT_TRUE(job.run().isOk());
  EXPECT_NEAR(out[0].translation.x, 0.5f, kTol);
  EXPECT_NEAR(out[0].translation.y, 1.0f, kTol);
  EXPECT_LT(angleBetween(out[1].rotation, qz(20)), 1e-4f);
  EXPECT_NEAR(out[1].scale.x, 1.5f, kTol);
  BlendingJob zero{a, b, 0.0f, out};
  ASSERT_TRUE(zero.run().isOk());
  EXPECT_NEAR(out[0].translation.x, 0.0f, kTol);
  BlendingJob one{a, b, 1.0f, out};
  ASSERT_TRUE(one.run().isOk());
  EXPECT_NEAR(out[0].translation.y, 4.0f, kTol);
  BlendingJob bad{a, b, 1.5f, out};
  EXPECT_FALSE(bad.run().isOk());
  std::vector<Transform> small(1);
  BlendingJob mismatch{a, small, 0.5f, out};
  EXPECT_FALSE(mismatch.run().isOk());
}

TEST(LocalToModel, RestPoseGivesBoneHeads) {
  const Skeleton s = chain();
  std::vector<Transform> rest(3);
  ASSERT_TRUE(restLocalPose(s, rest).isOk());
  std::vector<glm::mat4> m(3);
  LocalToModelJob job{&s, rest, m};
  ASSERT_TRUE(job.run().isOk());
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(glm::length(glm::vec3(m[i][3]) - s.bones[i].head_m), kTol) << i;
}

TEST(LocalToModel, RotationPropagatesToChildren) {
  const Skeleton s = chain();
  std::vector<Transform> pose(3);
  ASSERT_TRUE(restLocalPose(s, pose).isOk());
  pose[1].rotation = qz(90);  // mid bends: the tip (0.4 m above mid's head) swings to -x
  std::vector<glm::mat4> m(3);
  LocalToModelJob job{&s, pose, m};
  ASSERT_TRUE(job.run().isOk());
  EXPECT_LT(glm::length(glm::vec3(m[2][3]) - glm::vec3(-0.4f, 1.5f, 0)), kTol);
  std::vector<glm::mat4> wrong(2);
  LocalToModelJob bad{&s, pose, wrong};
  EXPECT_FALSE(bad.run().isOk());
}

}  // namespace
}  // namespace figurine::avatar
