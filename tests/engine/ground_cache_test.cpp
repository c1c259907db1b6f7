// The cached ground (RendererDesc::disable_ground_cache, renderer.cpp groundCacheBox): a
// frame that starts from the stored image of the unshadowed ground must be bit-identical to one
// that shades the ground again, for skinned and static meshes, with geometry below the ground
// plane (which the ground must still hide), and after the camera, the light or the background
// changed (each must rebuild the cache), at 1x and 4x MSAA. A camera below the ground does not use
// it.
#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "image_compare.hpp"
#include "tube_scene.hpp"

namespace figurine::engine {
namespace {

constexpr int kWidth = 200, kHeight = 150;

struct Scene {
  std::unique_ptr<Renderer> renderer;
  MeshHandle skinned, rigid;
};

Scene makeScene(bool cache, int msaa = 1, bool validation = false) {
  Scene s;
  RendererDesc desc;
  desc.width = kWidth;
  desc.height = kHeight;
  desc.msaa_samples = msaa;
  desc.disable_ground_cache = !cache;
  desc.validation = validation;
  s.renderer = createRendererOrFail(desc);
  if (!s.renderer) return s;
  const Tube tube = makeTube(16, 24);
  MeshDesc d;
  d.positions = tube.positions;
  d.normals = tube.normals;
  d.indices = tube.indices;
  d.material.shading = ShadingModel::kSkin;
  auto rigid = s.renderer->createMesh(d);
  d.joints = tube.joints;
  d.weights = tube.weights;
  d.joint_count = 2;
  auto skinned = s.renderer->createMesh(d);
  EXPECT_TRUE(rigid.isOk() && skinned.isOk());
  if (rigid.isOk()) s.rigid = *rigid;
  if (skinned.isOk()) s.skinned = *skinned;
  return s;
}

FrameDesc camera(float yaw_deg, float pitch_deg = 35.0f) {
  FrameDesc f;
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f, 0.2f, 0.0f);
  cam.distance_m = 3.5f;
  cam.yaw_deg = yaw_deg;
  cam.pitch_deg = pitch_deg;
  f.view = cam.view();
  f.projection = cam.projection(static_cast<float>(kWidth) / kHeight, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.shadow_center = cam.target;
  return f;
}

std::vector<glm::mat4> bend(float deg) { return bendAbout(0.6f, deg); }

struct Shot {
  Rgba8Image image;
  FrameStats stats;
};

// Frame i of a sequence: the skinned tube bends a little more each frame (shadow and host skinning
// change), the rigid one stands beside it, sunk 0.7 m into the ground from frame 3 on (the ground
// must hide that part, seen through it well outside the shadow's screen box).
std::vector<Shot> sequence(Scene& s, const std::vector<FrameDesc>& frames) {
  std::vector<Shot> out;
  for (size_t i = 0; i < frames.size(); ++i) {
    const std::vector<glm::mat4> joints = bend(8.0f * static_cast<float>(i));
    const float sink = i >= 3 ? -0.7f : 0.0f;
    const DrawItem items[2] = {
        {s.skinned,
         glm::translate(glm::mat4(1.0f), glm::vec3(-0.3f, 0.0f, 0.0f)),
         joints,
         {},
         false},
        {s.rigid, glm::translate(glm::mat4(1.0f), glm::vec3(0.6f, sink, 0.3f)), {}, {}, false}};
    EXPECT_TRUE(s.renderer->drawFrame(frames[i], items).isOk());
    out.push_back({*s.renderer->readback(), s.renderer->lastFrameStats()});
  }
  return out;
}

TEST(GroundCache, FramesFromTheCachedGroundAreBitIdentical) {
  // A light from nearly overhead: the shadow's screen box stays close around the tubes' feet, so
  // the sunk part, seen through the ground in front of them, lies outside it.
  FrameDesc f = camera(30.0f);
  f.lights = {Light{glm::vec3(0.05f, 1.0f, 0.05f), glm::vec3(1.0f), 2.0f}};
  std::vector<FrameDesc> frames(6, f);
  frames[4] = camera(75.0f);  // the camera moves (and the default lights return): rebuild
  frames[5] = frames[4];
  frames[5].lights = {
      Light{glm::vec3(-0.5f, 0.7f, 0.4f), glm::vec3(1.0f), 2.5f}};  // the light moves
  Scene cached = makeScene(true), shaded = makeScene(false);
  ASSERT_TRUE(cached.renderer && shaded.renderer);
  const std::vector<Shot> a = sequence(cached, frames), b = sequence(shaded, frames);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].stats.ground_cached) << "frame " << i;
    EXPECT_FALSE(b[i].stats.ground_cached) << "frame " << i;
    EXPECT_EQ(compareImages(a[i].image, b[i].image).mean_abs, 0.0) << "frame " << i;
  }
  // The frames differ from each other, so a stale cache (old camera, old light) would show; frame 3
  // fails (the sunk part shows below the rigid tube) if the ground is not redrawn over it.
  EXPECT_GT(compareImages(a[3].image, a[4].image).mean_abs, 1.0);
  EXPECT_GT(compareImages(a[4].image, a[5].image).mean_abs, 0.2);
}

TEST(GroundCache, TheBackgroundIsPartOfTheKey) {
  Scene cached = makeScene(true), shaded = makeScene(false);
  ASSERT_TRUE(cached.renderer && shaded.renderer);
  std::vector<FrameDesc> frames(2, camera(10.0f));
  frames[1].background = glm::vec3(0.2f, 0.3f, 0.5f);
  const std::vector<Shot> a = sequence(cached, frames), b = sequence(shaded, frames);
  EXPECT_GT(compareImages(a[0].image, a[1].image).mean_abs, 5.0);
  EXPECT_EQ(compareImages(a[1].image, b[1].image).mean_abs, 0.0);
}

TEST(GroundCache, NotUsedFromBelowTheGround) {
  Scene below = makeScene(true);
  ASSERT_TRUE(below.renderer);
  const std::vector<Shot> a = sequence(below, {camera(20.0f, -20.0f), camera(20.0f, -20.0f)});
  for (const Shot& s : a) EXPECT_FALSE(s.stats.ground_cached);
}

TEST(GroundCache, MultisampledFramesAreBitIdenticalToo) {
  Scene cached = makeScene(true, 4), shaded = makeScene(false, 4);
  ASSERT_TRUE(cached.renderer && shaded.renderer);
  const std::vector<FrameDesc> frames(5, camera(40.0f));
  const std::vector<Shot> a = sequence(cached, frames), b = sequence(shaded, frames);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].stats.ground_cached) << "frame " << i;
    EXPECT_EQ(compareImages(a[i].image, b[i].image).mean_abs, 0.0) << "frame " << i;
  }
}

TEST(GroundCache, ValidationLayerReportsNothing) {
  for (int msaa : {1, 4}) {
    Scene s = makeScene(true, msaa, true);
    ASSERT_TRUE(s.renderer);
    ASSERT_TRUE(s.renderer->validationActive());
    std::vector<FrameDesc> frames(5, camera(30.0f));
    frames[4] = camera(60.0f);
    const std::vector<Shot> a = sequence(s, frames);
    EXPECT_TRUE(a.back().stats.ground_cached);
    for (const std::string& m : s.renderer->validationMessages())
      ADD_FAILURE() << "msaa " << msaa << ": " << m;
  }
}

}  // namespace
}  // namespace figurine::engine
