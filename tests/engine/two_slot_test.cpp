// Two frames in flight (RendererDesc::frames_in_flight = 2, engine/src/two_slot_renderer.cpp):
// streamed frames (submitFrame, then finishOldestFrame of the previous one) come back in order and
// bit-identical to drawFrame on one renderer, both slots see every mesh change, the calls that need
// the frames finish all of them, bad input is rejected without leaving a frame in flight, and the
// validation layer stays silent on both slots.
#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "image_compare.hpp"
#include "tube_scene.hpp"

namespace figurine::engine {
namespace {

constexpr int kSize = 96;

struct Scene {
  std::unique_ptr<Renderer> renderer;
  MeshHandle mesh;
  Tube tube = makeTube(12, 16);
};

Scene makeScene(int frames_in_flight, bool validation = false) {
  Scene s;
  RendererDesc desc;
  desc.width = desc.height = kSize;
  desc.msaa_samples = 1;
  desc.frames_in_flight = frames_in_flight;
  desc.validation = validation;
  s.renderer = createRendererOrFail(desc);
  if (!s.renderer) return s;
  auto m = s.renderer->createMesh(skinnedTubeMesh(s.tube));
  EXPECT_TRUE(m.isOk()) << m.status().message();
  s.mesh = m.isOk() ? *m : MeshHandle{};
  return s;
}

FrameDesc camera() {
  FrameDesc f;
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f, 0.6f, 0.0f);
  cam.distance_m = 2.6f;
  f.view = cam.view();
  f.projection = cam.projection(1.0f, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.shadow_center = cam.target;
  return f;
}

// Frame i: joint 1 bent by 12 i degrees about z at mid-height, so every frame differs.
std::vector<glm::mat4> pose(int i) { return bendAbout(0.6f, 12.0f * static_cast<float>(i)); }

constexpr int kFrames = 6;

std::vector<Rgba8Image> referenceImages() {
  Scene s = makeScene(1);
  std::vector<Rgba8Image> out;
  if (!s.renderer) return out;
  for (int i = 0; i < kFrames; ++i) {
    const std::vector<glm::mat4> joints = pose(i);
    DrawItem item{s.mesh, glm::mat4(1.0f), joints, {}, false};
    EXPECT_TRUE(s.renderer->drawFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
    out.push_back(*s.renderer->readback());
  }
  return out;
}

TEST(TwoSlots, StreamedFramesComeBackInOrderAndMatchDrawFrame) {
  const std::vector<Rgba8Image> ref = referenceImages();
  ASSERT_EQ(ref.size(), static_cast<size_t>(kFrames));
  EXPECT_GT(compareImages(ref[0], ref[3]).mean_abs, 0.5);  // the poses are told apart
  Scene s = makeScene(2);
  ASSERT_TRUE(s.renderer);
  std::vector<Rgba8Image> got;
  for (int i = 0; i < kFrames; ++i) {
    const std::vector<glm::mat4> joints = pose(i);
    DrawItem item{s.mesh, glm::mat4(1.0f), joints, {}, false};
    ASSERT_TRUE(s.renderer->submitFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
    if (i == 0) continue;
    EXPECT_TRUE(s.renderer->frameInFlight());
    auto img = s.renderer->finishOldestFrame();
    ASSERT_TRUE(img.isOk()) << img.status().message();
    got.push_back(*img);
    EXPECT_TRUE(s.renderer->frameInFlight());  // the newer frame keeps rendering
  }
  auto last = s.renderer->finishOldestFrame();
  ASSERT_TRUE(last.isOk());
  got.push_back(*last);
  EXPECT_FALSE(s.renderer->frameInFlight());
  EXPECT_FALSE(s.renderer->finishOldestFrame().isOk());  // none in flight
  ASSERT_EQ(got.size(), ref.size());
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(compareImages(got[static_cast<size_t>(i)], ref[static_cast<size_t>(i)]).mean_abs, 0.0)
        << "frame " << i;
  }
}

TEST(TwoSlots, CallsThatNeedTheFramesFinishAllOfThem) {
  const std::vector<Rgba8Image> ref = referenceImages();
  ASSERT_EQ(ref.size(), static_cast<size_t>(kFrames));
  Scene s = makeScene(2);
  ASSERT_TRUE(s.renderer);
  // Three submits in a row: the third finishes the first itself; readback() gives the newest.
  for (int i = 0; i < 3; ++i) {
    const std::vector<glm::mat4> joints = pose(i);
    DrawItem item{s.mesh, glm::mat4(1.0f), joints, {}, false};
    ASSERT_TRUE(s.renderer->submitFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
  }
  auto img = s.renderer->readback();
  ASSERT_TRUE(img.isOk());
  EXPECT_FALSE(s.renderer->frameInFlight());
  EXPECT_EQ(compareImages(*img, ref[2]).mean_abs, 0.0);
  // drawFrame is submit + finish of everything, on whichever slot is next.
  for (int i = 3; i < kFrames; ++i) {
    const std::vector<glm::mat4> joints = pose(i);
    DrawItem item{s.mesh, glm::mat4(1.0f), joints, {}, false};
    ASSERT_TRUE(s.renderer->drawFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
    EXPECT_EQ(compareImages(*s.renderer->readback(), ref[static_cast<size_t>(i)]).mean_abs, 0.0)
        << "frame " << i;
    EXPECT_EQ(s.renderer->lastFrameStats().triangles, s.tube.indices.size() / 3);
  }
}

TEST(TwoSlots, MeshChangesReachBothSlots) {
  Scene one = makeScene(1), two = makeScene(2);
  ASSERT_TRUE(one.renderer && two.renderer);
  std::vector<glm::vec3> wider = one.tube.positions;
  for (glm::vec3& p : wider) p *= glm::vec3(1.6f, 1.0f, 1.6f);
  MeshUpdate u;
  u.positions = wider;
  ASSERT_TRUE(one.renderer->updateMesh(one.mesh, u).isOk());
  ASSERT_TRUE(two.renderer->updateMesh(two.mesh, u).isOk());
  const std::vector<glm::mat4> joints = pose(1);
  DrawItem a{one.mesh, glm::mat4(1.0f), joints, {}, false};
  ASSERT_TRUE(one.renderer->drawFrame(camera(), std::span<const DrawItem>(&a, 1)).isOk());
  const Rgba8Image expected = *one.renderer->readback();
  DrawItem b{two.mesh, glm::mat4(1.0f), joints, {}, false};
  for (int i = 0; i < 2; ++i) {  // one frame on each slot
    ASSERT_TRUE(two.renderer->submitFrame(camera(), std::span<const DrawItem>(&b, 1)).isOk());
  }
  for (int i = 0; i < 2; ++i) {
    auto img = two.renderer->finishOldestFrame();
    ASSERT_TRUE(img.isOk());
    EXPECT_EQ(compareImages(*img, expected).mean_abs, 0.0) << "slot frame " << i;
  }
  // A bad update changes neither slot; a destroyed mesh is gone from both; handles stay agreed.
  std::vector<glm::vec3> short_list(3, glm::vec3(0.0f));
  u.positions = short_list;
  EXPECT_FALSE(two.renderer->updateMesh(two.mesh, u).isOk());
  ASSERT_TRUE(two.renderer->destroyMesh(two.mesh).isOk());
  EXPECT_EQ(two.renderer->meshCount(), 0u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(two.renderer->submitFrame(camera(), std::span<const DrawItem>(&b, 1)).isOk());
    EXPECT_FALSE(two.renderer->frameInFlight());
  }
  MeshDesc d;
  d.positions = two.tube.positions;
  d.normals = two.tube.normals;
  d.indices = two.tube.indices;
  auto again = two.renderer->createMesh(d);
  ASSERT_TRUE(again.isOk()) << again.status().message();
  DrawItem c{*again, glm::mat4(1.0f), {}, {}, false};
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(two.renderer->submitFrame(camera(), std::span<const DrawItem>(&c, 1)).isOk())
        << "slot " << i;
  }
  EXPECT_TRUE(two.renderer->finishFrame().isOk());
}

TEST(TwoSlots, OneSlotFinishOldestFrameIsFinishAndReadback) {
  Scene s = makeScene(1);
  ASSERT_TRUE(s.renderer);
  EXPECT_FALSE(s.renderer->finishOldestFrame().isOk());
  const std::vector<glm::mat4> joints = pose(2);
  DrawItem item{s.mesh, glm::mat4(1.0f), joints, {}, false};
  ASSERT_TRUE(s.renderer->submitFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
  auto img = s.renderer->finishOldestFrame();
  ASSERT_TRUE(img.isOk());
  EXPECT_FALSE(s.renderer->frameInFlight());
  EXPECT_EQ(compareImages(*img, *s.renderer->readback()).mean_abs, 0.0);
  FrameDesc no_readback = camera();
  no_readback.readback = false;
  ASSERT_TRUE(s.renderer->submitFrame(no_readback, std::span<const DrawItem>(&item, 1)).isOk());
  auto none = s.renderer->finishOldestFrame();
  ASSERT_TRUE(none.isOk());
  EXPECT_TRUE(none->pixels.empty());
}

TEST(TwoSlots, RejectsBadSettings) {
  RendererDesc desc;
  desc.width = desc.height = kSize;
  desc.frames_in_flight = 3;
  auto r = Renderer::create(desc);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("frames_in_flight = 3"), std::string::npos)
      << r.status().message();
  desc.frames_in_flight = 2;
  desc.cpu_raster_threads = -1;
  r = Renderer::create(desc);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("cpu_raster_threads = -1"), std::string::npos)
      << r.status().message();
}

TEST(TwoSlots, ValidationLayerReportsNothingOnEitherSlot) {
  Scene s = makeScene(2, true);
  ASSERT_TRUE(s.renderer);
  ASSERT_TRUE(s.renderer->validationActive());
  for (int i = 0; i < 5; ++i) {
    const std::vector<glm::mat4> joints = pose(i);
    DrawItem item{s.mesh, glm::mat4(1.0f), joints, {}, true};
    ASSERT_TRUE(s.renderer->submitFrame(camera(), std::span<const DrawItem>(&item, 1)).isOk());
    if (i > 0) {
      ASSERT_TRUE(s.renderer->finishOldestFrame().isOk());
    }
  }
  ASSERT_TRUE(s.renderer->finishFrame().isOk());
  for (const std::string& m : s.renderer->validationMessages()) ADD_FAILURE() << m;
}

}  // namespace
}  // namespace figurine::engine
