// glTF animation export/import through core::gltf: a clip written with a pool figurine and read
// back samples to the same poses; foreign content is rejected or reported.
#include <filesystem>

#include <gtest/gtest.h>

#include "avatar/animation.hpp"
#include "avatar/animation_gltf.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/pool.hpp"
#include "core/gltf.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;

fs::path poolPath() { return fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb"; }

fs::path tempGlb(const char* name) {
  const fs::path dir = fs::temp_directory_path() / "figurine_anim_test";
  fs::create_directories(dir);
  return dir / (std::string(name) + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".glb");
}

void expectSamePoses(const Animation& a, const Animation& b, float duration) {
  std::vector<Transform> pa(a.boneCount()), pb(b.boneCount());
  ASSERT_EQ(pa.size(), pb.size());
  for (float t = 0.0f; t <= duration; t += 0.05f) {
    ASSERT_TRUE((SamplingJob{&a, t, false, pa}.run().isOk()));
    ASSERT_TRUE((SamplingJob{&b, t, false, pb}.run().isOk()));
    for (std::size_t i = 0; i < pa.size(); ++i) {
      EXPECT_LT(glm::length(pa[i].translation - pb[i].translation), 1e-5f) << i << " t=" << t;
      EXPECT_GT(std::fabs(glm::dot(pa[i].rotation, pb[i].rotation)), 1.0f - 1e-6f) << i << " t=" << t;
    }
  }
}

TEST(AnimationGltf, WalkRoundTripsThroughAGlb) {
  auto pool = loadPool(poolPath());
  ASSERT_TRUE(pool.isOk()) << pool.status().message();
  auto doc = core::gltf::load(poolPath());
  ASSERT_TRUE(doc.isOk()) << doc.status().message();
  auto walk = makeGeneratedClip("walk");
  ASSERT_TRUE(walk.isOk());
  ASSERT_TRUE(appendClipToGltf(*walk, pool->skeleton, *doc).isOk());
  auto idle = makeGeneratedClip("idle");
  ASSERT_TRUE(idle.isOk());
  ASSERT_TRUE(appendClipToGltf(*idle, pool->skeleton, *doc).isOk());
  const fs::path out = tempGlb("walk");
  ASSERT_TRUE(core::gltf::save(*doc, out).isOk());
  auto back = core::gltf::load(out);
  ASSERT_TRUE(back.isOk()) << back.status().message();
  fs::remove(out);
  const int wi = findGltfAnimation(*back, "walk");
  ASSERT_GE(wi, 0);
  EXPECT_GE(findGltfAnimation(*back, "idle"), 0);
  auto clip = clipFromGltf(*back, wi, &pool->skeleton);
  ASSERT_TRUE(clip.isOk()) << clip.status().message();
  EXPECT_NEAR(clip->duration_s, walk->duration_s, 1e-5f);
  auto a = buildAnimation(*walk, pool->skeleton);
  auto b = buildAnimation(*clip, pool->skeleton);
  ASSERT_TRUE(a.isOk() && b.isOk());
  expectSamePoses(*a, *b, walk->duration_s);
}

TEST(AnimationGltf, StepAndCubicSamplersSurvive) {
  auto doc = core::gltf::load(poolPath());
  auto pool = loadPool(poolPath());
  ASSERT_TRUE(doc.isOk() && pool.isOk());
  Clip c;
  c.name = "mixed";
  c.duration_s = 1.0f;
  BoneTrack t;
  t.bone = "head";
  t.rotation.interpolation = Interpolation::kStep;
  t.rotation.times_s = {0.0f, 0.5f};
  t.rotation.values = {glm::quat(1, 0, 0, 0), glm::angleAxis(0.5f, glm::vec3(0, 1, 0))};
  c.tracks.push_back(t);
  BoneTrack r;
  r.bone = "pelvis";
  r.translation.interpolation = Interpolation::kCubicSpline;
  r.translation.times_s = {0.0f, 1.0f};
  r.translation.values = {{0, 0, 0}, {0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0.1f, 0.5f}, {0, 0, 0}};
  c.tracks.push_back(r);
  ASSERT_TRUE(appendClipToGltf(c, pool->skeleton, *doc).isOk());
  const fs::path out = tempGlb("mixed");
  ASSERT_TRUE(core::gltf::save(*doc, out).isOk());
  auto back = core::gltf::load(out);
  fs::remove(out);
  ASSERT_TRUE(back.isOk()) << back.status().message();
  auto clip = clipFromGltf(*back, findGltfAnimation(*back, "mixed"));
  ASSERT_TRUE(clip.isOk()) << clip.status().message();
  EXPECT_EQ(clip->find("head")->rotation.interpolation, Interpolation::kStep);
  EXPECT_EQ(clip->find("pelvis")->translation.interpolation, Interpolation::kCubicSpline);
  auto a = buildAnimation(c, pool->skeleton);
  auto b = buildAnimation(*clip, pool->skeleton);
  ASSERT_TRUE(a.isOk() && b.isOk());
  expectSamePoses(*a, *b, 1.0f);
}

TEST(AnimationGltf, RejectsWhatItCannotRepresent) {
  auto doc = core::gltf::load(poolPath());
  auto pool = loadPool(poolPath());
  ASSERT_TRUE(doc.isOk() && pool.isOk());
  EXPECT_FALSE(clipFromGltf(*doc, 0).isOk());  // the pool has no animation
  Clip c;
  c.name = "x";
  c.duration_s = 1.0f;
  BoneTrack t;
  t.bone = "tail";
  t.rotation.times_s = {0.0f};
  t.rotation.values = {glm::quat(1, 0, 0, 0)};
  c.tracks.push_back(t);
  const core::Status st = appendClipToGltf(c, pool->skeleton, *doc);
  EXPECT_EQ(st.code(), core::StatusCode::kNotFound);
  EXPECT_NE(st.message().find("'tail'"), std::string::npos);
  // A node with a rest rotation cannot take our rest-relative rotations.
  core::gltf::Document d = *doc;
  c.tracks[0].bone = "head";
  d.nodes[d.nodes.size() > 5 ? 5 : 0].rotation = glm::angleAxis(0.3f, glm::vec3(1, 0, 0));
  ASSERT_TRUE(appendClipToGltf(c, pool->skeleton, *doc).isOk());
  d.animations = doc->animations;
  auto r = clipFromGltf(d, static_cast<int>(d.animations.size()) - 1);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), core::StatusCode::kUnsupported);
}

}  // namespace
}  // namespace figurine::avatar
