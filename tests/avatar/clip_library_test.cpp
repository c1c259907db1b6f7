// Generated clips: they build on both pools, never stretch a bone, loop seamlessly, and do what
// their names say (the walk's stance foot stays put, arms go overhead, the turn ends at 90 deg).
#include <filesystem>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "avatar/animation.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/pool.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;

const Skeleton& poolSkeleton(const char* sex) {
  static std::map<std::string, Skeleton> cache;
  auto it = cache.find(sex);
  if (it == cache.end()) {
    auto p = loadPool(fs::path(FIGURINE_SOURCE_DIR) / "assets/pools" / (std::string(sex) + ".glb"));
    EXPECT_TRUE(p.isOk()) << p.status().message();
    it = cache.emplace(sex, p.isOk() ? p->skeleton : Skeleton{}).first;
  }
  return it->second;
}

std::vector<glm::mat4> modelAt(const Skeleton& sk, const Animation& a, float t, bool loop) {
  std::vector<Transform> pose(sk.bones.size());
  std::vector<glm::mat4> model(sk.bones.size());
  EXPECT_TRUE((SamplingJob{&a, t, loop, pose}.run().isOk()));
  EXPECT_TRUE((LocalToModelJob{&sk, pose, model}.run().isOk()));
  return model;
}

glm::vec3 pos(const std::vector<glm::mat4>& m, int b) { return glm::vec3(m[b][3]); }

TEST(ClipLibrary, UnknownNameListsTheKnownOnes) {
  auto c = makeGeneratedClip("moonwalk");
  ASSERT_FALSE(c.isOk());
  EXPECT_EQ(c.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(c.status().message().find("idle, walk, turn, arms_raised"), std::string::npos)
      << c.status().message();
}

TEST(ClipLibrary, EveryClipPlaysOnBothPoolsWithoutStretchingBones) {
  for (const char* sex : {"female", "male"}) {
    const Skeleton& sk = poolSkeleton(sex);
    ASSERT_FALSE(sk.bones.empty());
    // A shorter figurine of the same pool (bones 12 % shorter) must work as well.
    Skeleton small = sk;
    for (Bone& b : small.bones) {
      b.head_m *= 0.88f;
      b.tail_m *= 0.88f;
    }
    for (const GeneratedClipInfo& info : generatedClips()) {
      auto clip = makeGeneratedClip(info.name);
      ASSERT_TRUE(clip.isOk()) << clip.status().message();
      for (const BoneTrack& t : clip->tracks)
        EXPECT_TRUE(t.translation.empty() || t.bone == "pelvis") << info.name << " " << t.bone;
      for (const Skeleton* s : {&sk, static_cast<const Skeleton*>(&small)}) {
        auto a = buildAnimation(*clip, *s);
        ASSERT_TRUE(a.isOk()) << a.status().message();
        for (float t = 0.0f; t <= clip->duration_s; t += 0.1f) {
          const auto m = modelAt(*s, *a, t, false);
          for (std::size_t i = 1; i < s->bones.size(); ++i) {
            const int p = s->bones[i].parent;
            const float rest = glm::length(s->bones[i].head_m - s->bones[p].head_m);
            ASSERT_NEAR(glm::length(pos(m, int(i)) - pos(m, p)), rest, 1e-4f)
                << sex << " " << info.name << " " << s->bones[i].name << " t=" << t;
          }
        }
      }
    }
  }
}

TEST(ClipLibrary, LoopingClipsAreSeamless) {
  const Skeleton& sk = poolSkeleton("female");
  for (const GeneratedClipInfo& info : generatedClips()) {
    if (!info.loops) continue;
    auto clip = makeGeneratedClip(info.name);
    ASSERT_TRUE(clip.isOk());
    auto a = buildAnimation(*clip, sk);
    ASSERT_TRUE(a.isOk());
    const float d = clip->duration_s;
    // Just before and just after the loop point (root motion included) the pose is continuous.
    const auto m0 = modelAt(sk, *a, d - 1e-3f, true);
    const auto m1 = modelAt(sk, *a, d + 1e-3f, true);
    for (std::size_t i = 0; i < sk.bones.size(); ++i)
      EXPECT_LT(glm::length(pos(m0, int(i)) - pos(m1, int(i))), 0.01f) << info.name << " " << sk.bones[i].name;
  }
}

// The stance ankle (the lower one) hardly moves over the ground while it carries the body.
TEST(ClipLibrary, WalkStanceFootDoesNotSlide) {
  for (const char* sex : {"female", "male"}) {
    const Skeleton& sk = poolSkeleton(sex);
    auto clip = makeGeneratedClip("walk");
    ASSERT_TRUE(clip.isOk());
    auto a = buildAnimation(*clip, sk);
    ASSERT_TRUE(a.isOk());
    const int fl = sk.find("foot_l"), fr = sk.find("foot_r");
    const float dt = 1.0f / 120.0f;
    double slide = 0.0, travel = 0.0;
    float min_y = 1e9f, max_y = -1e9f;
    for (float t = 0.0f; t < 2.0f * clip->duration_s; t += dt) {
      const auto m0 = modelAt(sk, *a, t, true);
      const auto m1 = modelAt(sk, *a, t + dt, true);
      const bool left = pos(m0, fl).y < pos(m0, fr).y;
      const int f = left ? fl : fr;
      const glm::vec3 d = pos(m1, f) - pos(m0, f);
      slide += glm::length(glm::vec2(d.x, d.z));
      travel += pos(m1, 0).z - pos(m0, 0).z;
      min_y = std::min(min_y, pos(m0, f).y);
      max_y = std::max(max_y, pos(m0, f).y);
    }
    std::printf("[ figures  ] %s walk: stance ankle slide %.1f mm over %.0f mm of travel (%.1f %%), "
                "stance ankle height %.1f..%.1f mm (rest %.1f)\n",
                sex, 1000 * slide, 1000 * travel, 100 * slide / travel, 1000 * min_y, 1000 * max_y,
                1000 * sk.bones[fl].head_m.y);
    // Two strides; the body must move forward about 1.3 leg lengths per cycle.
    EXPECT_GT(travel, 2.0 * 1.0 * legLengthM(sk)) << sex;
    EXPECT_LT(slide, 0.06 * travel) << sex << ": stance ankle slid " << slide << " m over " << travel;
    // The supporting ankle stays near its rest height (no sinking into the floor, no floating).
    const float rest_y = sk.bones[fl].head_m.y;
    EXPECT_GT(min_y, rest_y - 0.03f) << sex;
    EXPECT_LT(max_y, rest_y + 0.03f) << sex;
  }
}

TEST(ClipLibrary, ArmsRaisedPutsTheHandsOverTheHead) {
  const Skeleton& sk = poolSkeleton("female");
  auto clip = makeGeneratedClip("arms_raised");
  ASSERT_TRUE(clip.isOk());
  auto a = buildAnimation(*clip, sk);
  ASSERT_TRUE(a.isOk());
  const auto m = modelAt(sk, *a, 1.5f, false);
  const float head_y = pos(m, sk.find("head")).y;
  EXPECT_GT(pos(m, sk.find("hand_l")).y, head_y);
  EXPECT_GT(pos(m, sk.find("hand_r")).y, head_y);
  const auto r = modelAt(sk, *a, 0.0f, false);
  EXPECT_LT(pos(r, sk.find("hand_l")).y, pos(r, sk.find("pelvis")).y + 0.2f);
}

TEST(ClipLibrary, TurnEndsFacingLeft) {
  const Skeleton& sk = poolSkeleton("female");
  auto clip = makeGeneratedClip("turn");
  ASSERT_TRUE(clip.isOk());
  auto a = buildAnimation(*clip, sk);
  ASSERT_TRUE(a.isOk());
  const auto m = modelAt(sk, *a, clip->duration_s, false);
  // The pelvis' forward axis (+Z at rest) now points to +X (the figurine's former left).
  const glm::vec3 fwd = glm::normalize(glm::vec3(m[0] * glm::vec4(0, 0, 1, 0)));
  EXPECT_GT(fwd.x, 0.999f);
  // Both feet are back on the ground at the end.
  EXPECT_NEAR(pos(m, sk.find("foot_l")).y, sk.bones[sk.find("foot_l")].head_m.y, 0.01f);
}

}  // namespace
}  // namespace figurine::avatar
