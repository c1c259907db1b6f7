// Renderer::submitFrame / finishFrame: a frame submitted without waiting gives the same image and
// statistics as drawFrame, every call that needs the frame finishes it first (readback, updateMesh,
// createMesh, setLines, the next submit), the caller's inputs may change as soon as submitFrame
// returns, and the validation layer stays silent over a sequence of pipelined frames.
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "image_compare.hpp"
#include "tube_scene.hpp"

namespace figurine::engine {
namespace {

constexpr int kSize = 128;

struct Scene {
  std::unique_ptr<Renderer> renderer;
  MeshHandle mesh;
  FrameDesc frame;
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> indices;
};

// A skinned tube (two joints blended over its middle), seen from the front.
Scene makeScene(bool validation) {
  Scene s;
  RendererDesc desc;
  desc.width = desc.height = kSize;
  desc.validation = validation;
  s.renderer = createRendererOrFail(desc);
  if (!s.renderer) return s;
  TubeShape shape;
  shape.height_m = 1.4f;
  const Tube tube = makeTube(16, 24, shape);
  s.positions = tube.positions;
  s.normals = tube.normals;
  s.joints = tube.joints;
  s.weights = tube.weights;
  s.indices = tube.indices;
  auto m = s.renderer->createMesh(skinnedTubeMesh(tube));
  EXPECT_TRUE(m.isOk()) << m.status().message();
  s.mesh = m.isOk() ? *m : MeshHandle{};
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f, 0.7f, 0.0f);
  cam.distance_m = 2.8f;
  s.frame.view = cam.view();
  s.frame.projection = cam.projection(1.0f, 0.1f, 20.0f);
  s.frame.eye = cam.eye();
  s.frame.shadow_center = glm::vec3(0.0f, 0.7f, 0.0f);
  return s;
}

std::vector<glm::mat4> bend(float deg) { return bendAbout(0.7f, deg); }

TEST(PipelinedFrame, SubmitThenFinishGivesTheImageOfDrawFrame) {
  Scene a = makeScene(false), b = makeScene(false);
  ASSERT_TRUE(a.renderer && b.renderer);
  std::vector<glm::mat4> joints = bend(30.0f);
  DrawItem item;
  item.joint_matrices = joints;
  item.mesh = a.mesh;
  ASSERT_TRUE(a.renderer->drawFrame(a.frame, std::span<const DrawItem>(&item, 1)).isOk());
  const auto drawn = a.renderer->readback();
  item.mesh = b.mesh;
  EXPECT_FALSE(b.renderer->frameInFlight());
  ASSERT_TRUE(b.renderer->submitFrame(b.frame, std::span<const DrawItem>(&item, 1)).isOk());
  EXPECT_TRUE(b.renderer->frameInFlight());
  // The inputs are read during submitFrame only: changing them now must not change the frame.
  joints = bend(-50.0f);
  ASSERT_TRUE(b.renderer->finishFrame().isOk());
  EXPECT_FALSE(b.renderer->frameInFlight());
  EXPECT_TRUE(b.renderer->finishFrame().isOk());  // nothing in flight: a no-op
  const auto submitted = b.renderer->readback();
  ASSERT_TRUE(drawn.isOk() && submitted.isOk());
  const ImageDiff diff = compareImages(*drawn, *submitted);
  EXPECT_EQ(diff.mean_abs, 0.0);
  EXPECT_EQ(a.renderer->lastFrameStats().triangles, b.renderer->lastFrameStats().triangles);
  EXPECT_EQ(b.renderer->lastFrameStats().draws, 1u);
  // And the bent pose differs from the one written after the submit (the check can fail).
  ASSERT_TRUE(b.renderer->drawFrame(b.frame, std::span<const DrawItem>(&item, 1)).isOk());
  const auto other = b.renderer->readback();
  ASSERT_TRUE(other.isOk());
  EXPECT_GT(compareImages(*drawn, *other).mean_abs, 0.1);
}

TEST(PipelinedFrame, CallsThatNeedTheFrameFinishItFirst) {
  Scene s = makeScene(false);
  ASSERT_TRUE(s.renderer);
  const std::vector<glm::mat4> joints = bend(20.0f);
  DrawItem item;
  item.mesh = s.mesh;
  item.joint_matrices = joints;
  Renderer& r = *s.renderer;
  // readback of a frame still in flight waits for it.
  ASSERT_TRUE(r.submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
  const auto first = r.readback();
  EXPECT_FALSE(r.frameInFlight());
  ASSERT_TRUE(first.isOk());
  // updateMesh, createMesh and setLines while a frame is in flight.
  ASSERT_TRUE(r.submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
  std::vector<glm::vec3> moved = s.positions;
  for (glm::vec3& p : moved) p.x += 0.3f;
  MeshUpdate u;
  u.positions = moved;
  EXPECT_TRUE(r.updateMesh(s.mesh, u).isOk());
  EXPECT_FALSE(r.frameInFlight());
  ASSERT_TRUE(r.submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
  MeshDesc d;
  d.positions = s.positions;
  d.indices = s.indices;
  EXPECT_TRUE(r.createMesh(d).isOk());
  EXPECT_FALSE(r.frameInFlight());
  ASSERT_TRUE(r.submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
  LineStrip ring;
  ring.points = {glm::vec3(-0.2f, 0.7f, 0.0f), glm::vec3(0.2f, 0.7f, 0.0f), glm::vec3(0.0f, 0.9f, 0.0f)};
  EXPECT_TRUE(r.setLines(std::span<const LineStrip>(&ring, 1)).isOk());
  EXPECT_FALSE(r.frameInFlight());
  // Two submits in a row: the second finishes the first.
  ASSERT_TRUE(r.submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
  ASSERT_TRUE(r.submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
  const auto moved_image = r.readback();
  ASSERT_TRUE(moved_image.isOk());
  EXPECT_GT(compareImages(*first, *moved_image).mean_abs, 0.1);  // the update showed
  // A bad draw fails in submitFrame and leaves nothing in flight.
  DrawItem bad = item;
  bad.joint_matrices = {};
  EXPECT_FALSE(r.submitFrame(s.frame, std::span<const DrawItem>(&bad, 1)).isOk());
  EXPECT_FALSE(r.frameInFlight());
}

TEST(PipelinedFrame, ValidationLayerReportsNothingOverPipelinedFrames) {
  Scene s = makeScene(true);
  ASSERT_TRUE(s.renderer);
  ASSERT_TRUE(s.renderer->validationActive());
  DrawItem item;
  item.mesh = s.mesh;
  for (int i = 0; i < 6; ++i) {
    const std::vector<glm::mat4> joints = bend(10.0f * static_cast<float>(i));
    item.joint_matrices = joints;
    ASSERT_TRUE(s.renderer->submitFrame(s.frame, std::span<const DrawItem>(&item, 1)).isOk());
    if (i % 2) {
      ASSERT_TRUE(s.renderer->finishFrame().isOk());
    }
  }
  ASSERT_TRUE(s.renderer->readback().isOk());
  const std::vector<std::string> messages = s.renderer->validationMessages();
  EXPECT_TRUE(messages.empty()) << messages.size() << " validation messages, first: " << messages.front();
}

}  // namespace
}  // namespace figurine::engine
