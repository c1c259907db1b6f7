// Retargeting: a BVH made from our own skeleton reproduces its motion exactly (rest pose kept,
// rotations transferred); CMU motion on our pools keeps every bone length and follows the
// source bone directions; root motion scales with leg length.
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "avatar/animation.hpp"
#include "avatar/bvh.hpp"
#include "avatar/pool.hpp"
#include "avatar/retarget.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;

std::string sharedData() {
  if (const char* e = std::getenv("FIGURINE_SHARED_DATA"); e != nullptr && *e != '\0') return e;
  return FIGURINE_SHARED_DATA;
}

const Skeleton& female() {
  static const Skeleton kSk = [] {
    auto p = loadPool(fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
    EXPECT_TRUE(p.isOk()) << p.status().message();
    return p.isOk() ? p->skeleton : Skeleton{};
  }();
  return kSk;
}

// BVH text of `sk` itself (units = metres): every bone a joint with a zero-channel "<name>_tip"
// child at its tail; frames with random Euler angles (ZXY) per bone and a moving root.
std::string selfBvh(const Skeleton& sk, int frames, std::uint32_t seed, bool zero) {
  std::ostringstream s;
  s << "HIERARCHY\n";
  std::vector<std::vector<int>> kids(sk.bones.size());
  for (std::size_t i = 1; i < sk.bones.size(); ++i) kids[sk.bones[i].parent].push_back(int(i));
  std::function<void(int, int)> write = [&](int b, int depth) {
    const Bone& bone = sk.bones[b];
    const std::string ind(depth, ' ');
    const glm::vec3 off = bone.parent < 0 ? glm::vec3(0) : bone.head_m - sk.bones[bone.parent].head_m;
    s << ind << (bone.parent < 0 ? "ROOT " : "JOINT ") << bone.name << "\n" << ind << "{\n";
    s << ind << " OFFSET " << off.x << " " << off.y << " " << off.z << "\n";
    s << ind << (bone.parent < 0 ? " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                 : " CHANNELS 3 Zrotation Xrotation Yrotation\n");
    const glm::vec3 d = bone.direction();
    s << ind << " JOINT " << bone.name << "_tip\n" << ind << " {\n" << ind << "  OFFSET " << d.x << " "
      << d.y << " " << d.z << "\n" << ind << "  CHANNELS 0\n" << ind << " }\n";
    for (int c : kids[b]) write(c, depth + 1);
    s << ind << "}\n";
  };
  write(0, 0);
  s << "MOTION\nFrames: " << frames << "\nFrame Time: 0.1\n";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ang(-40.0f, 40.0f);
  for (int f = 0; f < frames; ++f) {
    const glm::vec3 root = sk.bones[0].head_m + glm::vec3(0.1f * f, 0.0f, 0.05f * f);
    s << (zero ? sk.bones[0].head_m.x : root.x) << " " << (zero ? sk.bones[0].head_m.y : root.y) << " "
      << (zero ? sk.bones[0].head_m.z : root.z);
    for (std::size_t b = 0; b < sk.bones.size(); ++b)
      for (int k = 0; k < 3; ++k) s << " " << (zero ? 0.0f : ang(rng));
    s << "\n";
  }
  return s.str();
}

BoneMap selfMap(const Skeleton& sk) {
  BoneMap m;
  m.name = "self";
  m.root_bvh = sk.bones[0].name;
  m.bvh_hip = "thigh_l";
  m.bvh_knee = "calf_l";
  m.bvh_ankle = "foot_l";
  for (const Bone& b : sk.bones) m.entries.push_back({b.name, b.name, b.name + "_tip"});
  return m;
}

std::vector<glm::vec3> heads(const Skeleton& sk, const Animation& a, float t) {
  std::vector<Transform> pose(sk.bones.size());
  std::vector<glm::mat4> model(sk.bones.size());
  EXPECT_TRUE((SamplingJob{&a, t, false, pose}.run().isOk()));
  EXPECT_TRUE((LocalToModelJob{&sk, pose, model}.run().isOk()));
  std::vector<glm::vec3> h(sk.bones.size());
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = glm::vec3(model[i][3]);
  return h;
}

TEST(Retarget, OwnRestPoseMapsToTheIdentity) {
  const Skeleton& sk = female();
  ASSERT_FALSE(sk.bones.empty());
  auto bvh = parseBvh(selfBvh(sk, 2, 1, true));
  ASSERT_TRUE(bvh.isOk()) << bvh.status().message();
  RetargetOptions o;
  o.fps = 0.0f;
  auto clip = retargetBvh(*bvh, sk, selfMap(sk), o);
  ASSERT_TRUE(clip.isOk()) << clip.status().message();
  for (const BoneTrack& t : clip->tracks)
    for (const glm::quat& q : t.rotation.values) EXPECT_NEAR(std::fabs(q.w), 1.0f, 1e-5f) << t.bone;
  auto a = buildAnimation(*clip, sk);
  ASSERT_TRUE(a.isOk());
  const auto h = heads(sk, *a, 0.0f);
  for (std::size_t i = 0; i < h.size(); ++i)
    EXPECT_LT(glm::length(h[i] - sk.bones[i].head_m), 1e-5f) << sk.bones[i].name;
}

TEST(Retarget, OwnMotionIsReproduced) {
  const Skeleton& sk = female();
  ASSERT_FALSE(sk.bones.empty());
  auto bvh = parseBvh(selfBvh(sk, 5, 7, false));
  ASSERT_TRUE(bvh.isOk()) << bvh.status().message();
  RetargetOptions o;
  o.fps = 0.0f;  // the source rate: keys on the frames
  auto clip = retargetBvh(*bvh, sk, selfMap(sk), o);
  ASSERT_TRUE(clip.isOk()) << clip.status().message();
  auto a = buildAnimation(*clip, sk);
  ASSERT_TRUE(a.isOk());
  const std::vector<glm::vec3> rest = bvh->restPositions();
  for (int f = 0; f < 5; ++f) {
    // Forward kinematics of the BVH itself.
    std::vector<glm::mat4> g(bvh->joints.size());
    for (std::size_t j = 0; j < bvh->joints.size(); ++j) {
      glm::mat4 local = glm::mat4_cast(bvh->localRotation(int(j), f));
      local[3] = glm::vec4(bvh->localTranslation(int(j), f), 1.0f);
      g[j] = bvh->joints[j].parent >= 0 ? g[bvh->joints[j].parent] * local : local;
    }
    const auto h = heads(sk, *a, 0.1f * f);
    for (std::size_t i = 1; i < sk.bones.size(); ++i) {
      const int j = bvh->find(sk.bones[i].name);
      // The root moves relative to its first-frame floor position; compare relative to it.
      const glm::vec3 expect = glm::vec3(g[j][3]) - glm::vec3(g[0][3]);
      const glm::vec3 got = h[i] - h[0];
      EXPECT_LT(glm::length(expect - got), 1e-4f) << sk.bones[i].name << " frame " << f;
    }
    EXPECT_NEAR(h[0].x - sk.bones[0].head_m.x, 0.1f * f, 1e-4f);
    EXPECT_NEAR(h[0].y, sk.bones[0].head_m.y, 1e-4f);
  }
}

TEST(Retarget, CmuMotionKeepsBoneLengthsAndFollowsTheSource) {
  const fs::path file = fs::path(sharedData()) / "mocap/cmu-via-makehuman-history/12_03.bvh";
  if (sharedData().empty() || !fs::exists(file))
    GTEST_SKIP() << "shared data not found (" << file << "): needs the CMU BVH files";
  const Skeleton& sk = female();
  auto bvh = loadBvh(file);
  ASSERT_TRUE(bvh.isOk()) << bvh.status().message();
  auto clip = retargetBvh(*bvh, sk);
  ASSERT_TRUE(clip.isOk()) << clip.status().message();
  EXPECT_NEAR(clip->duration_s, (bvh->frame_count - 1) * bvh->frame_time_s, 1.0f / 30.0f);
  auto a = buildAnimation(*clip, sk);
  ASSERT_TRUE(a.isOk());
  const std::vector<glm::vec3> rest_bvh = bvh->restPositions();
  const int arm_b = sk.find("upperarm_l");
  const int fore = bvh->find("LeftArm"), fore_tip = bvh->find("LeftForeArm");
  for (float t = 0.0f; t < clip->duration_s; t += 0.37f) {
    const auto h = heads(sk, *a, t);
    for (std::size_t i = 1; i < sk.bones.size(); ++i) {
      const int p = sk.bones[i].parent;
      const float rest_len = glm::length(sk.bones[i].head_m - sk.bones[p].head_m);
      ASSERT_NEAR(glm::length(h[i] - h[p]), rest_len, 1e-4f) << sk.bones[i].name << " at " << t;
    }
    // The upper arm points where the BVH's LeftArm bone points (global rotations of the source).
    const int f = std::min(bvh->frame_count - 1, static_cast<int>(std::lround(t / bvh->frame_time_s)));
    glm::quat g(1, 0, 0, 0);
    std::vector<int> chain;
    for (int j = fore; j >= 0; j = bvh->joints[j].parent) chain.insert(chain.begin(), j);
    for (int j : chain) g = g * bvh->localRotation(j, f);
    const glm::vec3 src_dir = glm::normalize(g * (rest_bvh[fore_tip] - rest_bvh[fore]));
    const int lower = sk.find("lowerarm_l");
    const glm::vec3 our_dir = glm::normalize(h[lower] - h[arm_b]);
    EXPECT_GT(glm::dot(src_dir, our_dir), 0.995f) << "t = " << t;
  }
}

TEST(Retarget, RootMotionScalesWithLegLength) {
  const fs::path file = fs::path(sharedData()) / "mocap/cmu-via-makehuman-history/12_03.bvh";
  if (sharedData().empty() || !fs::exists(file))
    GTEST_SKIP() << "shared data not found (" << file << "): needs the CMU BVH files";
  auto bvh = loadBvh(file);
  ASSERT_TRUE(bvh.isOk());
  Skeleton tall = female();
  for (Bone& b : tall.bones) {
    b.head_m *= 1.2f;
    b.tail_m *= 1.2f;
  }
  auto c1 = retargetBvh(*bvh, female());
  auto c2 = retargetBvh(*bvh, tall);
  ASSERT_TRUE(c1.isOk() && c2.isOk());
  const Vec3Track& t1 = c1->find("pelvis")->translation;
  const Vec3Track& t2 = c2->find("pelvis")->translation;
  ASSERT_EQ(t1.values.size(), t2.values.size());
  const glm::vec3 d1 = t1.values.back() - t1.values.front();
  const glm::vec3 d2 = t2.values.back() - t2.values.front();
  EXPECT_GT(glm::length(d1), 0.05f);
  EXPECT_NEAR(glm::length(d2) / glm::length(d1), 1.2f, 1e-3f);
  // The same clip bound to the tall skeleton scales by the leg ratio as well.
  auto a = buildAnimation(*c1, tall);
  ASSERT_TRUE(a.isOk());
  EXPECT_NEAR(a->translationScale(), 1.2f, 1e-4f);
}

TEST(Retarget, MissingJointsAreReported) {
  auto bvh = parseBvh(
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Yrotation Xrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n"
      "0 0 0 0 0 0\n");
  ASSERT_TRUE(bvh.isOk()) << bvh.status().message();
  auto c = retargetBvh(*bvh, female());
  ASSERT_FALSE(c.isOk());
  EXPECT_EQ(c.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(c.status().message().find("LowerBack"), std::string::npos) << c.status().message();
}

}  // namespace
}  // namespace figurine::avatar
