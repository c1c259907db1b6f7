// Host skinning (RendererDesc::skinning): the same skinned and morphed frames rendered with the
// deformation in the vertex shaders (SkinningMode::kDevice) and on the host (kHost) must give the
// same image. Both evaluate p' = sum_k w_k J_k (p + sum_t m_t d_t) in float, so they agree far
// inside the render-golden tolerance: mean |diff| <= 0.05 per 8-bit channel and at most 0.05 % of
// the pixels off by more than 24 (lavapipe, Mesa 22.3.6: measured 0 and 0 %). A joint turned by
// 4 degrees must fail the same comparison, so the comparison can see a skinning error.
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "image_compare.hpp"
#include "tube_scene.hpp"

namespace figurine::engine {
namespace {

constexpr int kSize = 160;
constexpr double kMeanAbsTolerance = 0.05;
constexpr double kBigShareTolerance = 0.0005;

// A vertical capsule-like tube (rings x segments), 1.2 m tall, two joints blended over the middle
// third (so most vertices have two non-zero weights), and two morph targets: a bulge (positions
// and normals) and a shift in +x.
Tube makeSkinningTube(int rings, int segments) {
  TubeShape shape;
  shape.wave_m = 0.05f;
  shape.wave_freq = 6.2831853f;
  shape.blend_start = 1.0f / 3.0f;
  shape.blend_scale = 3.0f;
  return makeTube(rings, segments, shape);
}

// Joint 1 bent about z at the middle of the tube, and the whole tube turned about y.
std::vector<glm::mat4> bentJoints(float bend_deg) {
  const glm::mat4 turn = glm::rotate(glm::mat4(1.0f), glm::radians(25.0f), glm::vec3(0, 1, 0));
  const glm::vec3 pivot(0.0f, 0.6f, 0.0f);
  const glm::mat4 bend = glm::translate(glm::mat4(1.0f), pivot) *
                         glm::rotate(glm::mat4(1.0f), glm::radians(bend_deg), glm::vec3(0, 0, 1)) *
                         glm::translate(glm::mat4(1.0f), -pivot);
  return {turn, turn * bend};
}

FrameDesc camera() {
  OrbitCamera cam;
  cam.setView(View::kThreeQuarter);
  Bounds b;
  b.add(glm::vec3(-0.5f, 0.0f, -0.5f));
  b.add(glm::vec3(0.5f, 1.3f, 0.5f));
  cam.frame(b, 1.0f);
  FrameDesc f;
  f.view = cam.view();
  f.projection = cam.projection(1.0f, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.shadow_center = b.center();
  f.shadow_radius_m = 1.0f;
  return f;
}

class HostSkinning : public ::testing::Test {
 protected:
  Tube tube = makeSkinningTube(48, 40);

  std::unique_ptr<Renderer> make(SkinningMode mode, int msaa = 4, bool validation = false) {
    RendererDesc desc;
    desc.width = desc.height = kSize;
    desc.msaa_samples = msaa;
    desc.skinning = mode;
    desc.validation = validation;
    return createRendererOrFail(desc);
  }

  MeshHandle upload(Renderer& r) {
    MeshDesc d = skinnedTubeMesh(tube);
    d.target_positions = {tube.bulge, tube.shift};
    d.target_normals = {tube.bulge_normals, {}};
    d.material.base_color = glm::vec4(0.8f, 0.55f, 0.45f, 1.0f);
    auto m = r.createMesh(d);
    EXPECT_TRUE(m.isOk()) << m.status().message();
    return m.isOk() ? *m : MeshHandle{};
  }

  // Two draws of the one mesh in the same frame (different joints, morphs and models): each
  // must get its own deformed vertices.
  Rgba8Image render(Renderer& r, MeshHandle mesh, float bend_deg, bool wireframe = false) {
    const std::vector<glm::mat4> j0 = bentJoints(bend_deg), j1 = bentJoints(-0.5f * bend_deg);
    const float w0[2] = {0.7f, 0.0f}, w1[2] = {0.3f, 1.0f};
    DrawItem items[2];
    items[0].mesh = mesh;
    items[0].joint_matrices = j0;
    items[0].morph_weights = w0;
    items[0].model = glm::translate(glm::mat4(1.0f), glm::vec3(-0.25f, 0.0f, 0.0f));
    items[0].wireframe = wireframe;
    items[1].mesh = mesh;
    items[1].joint_matrices = j1;
    items[1].morph_weights = w1;
    items[1].model = glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, 0.0f, 0.1f));
    const core::Status s = r.drawFrame(camera(), items);
    EXPECT_TRUE(s.isOk()) << s.message();
    auto img = r.readback();
    EXPECT_TRUE(img.isOk()) << img.status().message();
    return img.isOk() ? *img : Rgba8Image{};
  }
};

TEST_F(HostSkinning, AutoSkinsOnTheHostExactlyWhenTheDeviceIsACpu) {
  auto r = make(SkinningMode::kAuto);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->hostSkinning(), r->device().is_cpu);
  auto d = make(SkinningMode::kDevice);
  auto h = make(SkinningMode::kHost);
  ASSERT_TRUE(d && h);
  EXPECT_FALSE(d->hostSkinning());
  EXPECT_TRUE(h->hostSkinning());
}

TEST_F(HostSkinning, HostAndDeviceSkinningGiveTheSameImage) {
  for (const int msaa : {1, 4}) {
    auto device = make(SkinningMode::kDevice, msaa);
    auto host = make(SkinningMode::kHost, msaa);
    ASSERT_TRUE(device && host);
    const MeshHandle dm = upload(*device), hm = upload(*host);
    for (const bool wire : {false, true}) {
      const Rgba8Image a = render(*device, dm, 35.0f, wire);
      EXPECT_EQ(device->lastFrameStats().host_skinned_vertices, 0u);
      const Rgba8Image b = render(*host, hm, 35.0f, wire);
      EXPECT_EQ(host->lastFrameStats().host_skinned_vertices, 2 * tube.positions.size());
      const ImageDiff diff = compareImages(a, b);
      std::printf("msaa %d wireframe %d: mean |diff| %.4f, share > %d: %.4f %%\n", msaa, wire ? 1 : 0, diff.mean_abs,
                  kImageBigDiff, 100.0 * diff.big_share);
      EXPECT_LE(diff.mean_abs, kMeanAbsTolerance) << "msaa " << msaa << " wireframe " << wire;
      EXPECT_LE(diff.big_share, kBigShareTolerance) << "msaa " << msaa << " wireframe " << wire;
    }
  }
}

// 24,600 vertices: skinned in three parts with 3 threads (8192 vertices per thread at least), the
// image must be bit-identical to one thread's and agree with the device's.
TEST_F(HostSkinning, ThreadsSplitALargeMeshWithoutChangingTheImage) {
  tube = makeSkinningTube(204, 120);
  ASSERT_EQ(tube.positions.size(), 24600u);
  auto device = make(SkinningMode::kDevice, 1);
  ASSERT_TRUE(device);
  const Rgba8Image reference = render(*device, upload(*device), 35.0f);
  Rgba8Image single;
  for (const int threads : {1, 3}) {
    RendererDesc desc;
    desc.width = desc.height = kSize;
    desc.msaa_samples = 1;
    desc.skinning = SkinningMode::kHost;
    desc.skinning_threads = threads;
    auto r = Renderer::create(desc);
    ASSERT_TRUE(r.isOk()) << r.status().message();
    const Rgba8Image img = render(**r, upload(**r), 35.0f);
    if (threads == 1) single = img;
    else EXPECT_EQ(img.pixels, single.pixels);
    const ImageDiff diff = compareImages(reference, img);
    EXPECT_LE(diff.mean_abs, kMeanAbsTolerance) << threads << " threads";
    EXPECT_LE(diff.big_share, kBigShareTolerance) << threads << " threads";
  }
}

TEST_F(HostSkinning, TheComparisonSeesAFourDegreeJointError) {
  auto device = make(SkinningMode::kDevice);
  auto host = make(SkinningMode::kHost);
  ASSERT_TRUE(device && host);
  const MeshHandle dm = upload(*device), hm = upload(*host);
  const ImageDiff diff = compareImages(render(*device, dm, 35.0f), render(*host, hm, 39.0f));
  std::printf("4 degree error: mean |diff| %.4f, share > %d: %.4f %%\n", diff.mean_abs, kImageBigDiff, 100.0 * diff.big_share);
  EXPECT_TRUE(diff.mean_abs > kMeanAbsTolerance || diff.big_share > kBigShareTolerance)
      << "mean " << diff.mean_abs << ", big share " << diff.big_share;
}

TEST_F(HostSkinning, SkinnedVerticesFollowEachFrameAndMeshUpdates) {
  auto device = make(SkinningMode::kDevice);
  auto host = make(SkinningMode::kHost);
  ASSERT_TRUE(device && host);
  const MeshHandle dm = upload(*device), hm = upload(*host);
  // A new pose after a first frame: the host buffers are rewritten, not kept.
  render(*host, hm, 10.0f);
  const Rgba8Image before = render(*host, hm, 50.0f);
  EXPECT_LE(compareImages(render(*device, dm, 50.0f), before).mean_abs, kMeanAbsTolerance);
  // New rest positions (updateMesh): scaled by 1.2 in x; both paths skin the new rest shape.
  std::vector<glm::vec3> wider = tube.positions;
  for (glm::vec3& p : wider) p.x *= 1.2f;
  MeshUpdate u;
  u.positions = wider;
  ASSERT_TRUE(device->updateMesh(dm, u).isOk());
  ASSERT_TRUE(host->updateMesh(hm, u).isOk());
  const Rgba8Image after = render(*host, hm, 50.0f);
  const ImageDiff changed = compareImages(before, after);
  EXPECT_GT(changed.mean_abs, kMeanAbsTolerance);
  const ImageDiff diff = compareImages(render(*device, dm, 50.0f), after);
  EXPECT_LE(diff.mean_abs, kMeanAbsTolerance);
  EXPECT_LE(diff.big_share, kBigShareTolerance);
}

TEST_F(HostSkinning, MorphOnlyMeshesAreDeformedOnTheHostToo) {
  auto device = make(SkinningMode::kDevice);
  auto host = make(SkinningMode::kHost);
  ASSERT_TRUE(device && host);
  MeshDesc d;
  d.positions = tube.positions;
  d.normals = tube.normals;
  d.indices = tube.indices;
  d.target_positions = {tube.bulge};
  auto dm = device->createMesh(d);
  auto hm = host->createMesh(d);
  ASSERT_TRUE(dm.isOk() && hm.isOk());
  const float w = 1.0f;
  DrawItem item;
  item.morph_weights = std::span<const float>(&w, 1);
  item.mesh = *dm;
  ASSERT_TRUE(device->drawFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
  item.mesh = *hm;
  ASSERT_TRUE(host->drawFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
  EXPECT_EQ(host->lastFrameStats().host_skinned_vertices, tube.positions.size());
  const ImageDiff diff = compareImages(*device->readback(), *host->readback());
  EXPECT_LE(diff.mean_abs, kMeanAbsTolerance);
  EXPECT_LE(diff.big_share, kBigShareTolerance);
}

TEST_F(HostSkinning, RejectsABadThreadCount) {
  for (const int threads : {0, 9}) {
    RendererDesc desc;
    desc.width = desc.height = 32;
    desc.skinning_threads = threads;
    auto r = Renderer::create(desc);
    ASSERT_FALSE(r.isOk());
    EXPECT_NE(r.status().message().find("skinning_threads = " + std::to_string(threads)), std::string::npos)
        << r.status().message();
  }
}

// The validation layer (core + synchronization) stays silent on both paths.
TEST_F(HostSkinning, ValidationLayerReportsNothingOnEitherPath) {
  for (const SkinningMode mode : {SkinningMode::kDevice, SkinningMode::kHost}) {
    RendererDesc desc;
    desc.width = desc.height = 64;
    desc.skinning = mode;
    desc.validation = true;
    auto created = Renderer::create(desc);
    if (!created && created.status().message().find("VK_LAYER_KHRONOS_validation") != std::string::npos) {
      GTEST_SKIP() << created.status().message();
    }
    ASSERT_TRUE(created.isOk()) << created.status().message();
    Renderer& r = **created;
    const MeshHandle m = upload(r);
    for (int frame = 0; frame < 3; ++frame) render(r, m, 10.0f * static_cast<float>(frame), frame == 1);
    const std::vector<std::string> messages = r.validationMessages();
    EXPECT_TRUE(messages.empty()) << messages.size() << " validation messages, first: " << messages.front();
  }
}

}  // namespace
}  // namespace figurine::engine
