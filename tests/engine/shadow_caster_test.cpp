// Simplified shadow casters (RendererDesc::shadow_caster_cells, vertex clustering): a mesh above
// 8192 triangles casts fewer triangles, small meshes and a negative cell count cast all of them,
// and the image with the simplified caster agrees with the full caster's within a tolerance far
// inside the render goldens' (mean |diff| <= 0.25 per 8-bit channel, at most 0.05 % of the pixels
// off by more than 24; measured on lavapipe, Mesa 22.3.6: 0.0026 and 0.003 %), with the caster
// skinned like the mesh on both skinning paths: a bent pose's shadow must not match the straight
// pose's.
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

constexpr int kSize = 256;
constexpr double kMeanAbsTolerance = 0.25;
constexpr double kBigShareTolerance = 0.0005;

// A dense vertical tube (1.6 m, rings x segments quads) with two joints blended over its middle.
Tube makeCasterTube(int rings, int segments) {
  TubeShape shape;
  shape.height_m = 1.6f;
  shape.radius_m = 0.12f;
  shape.wave_m = 0.04f;
  shape.wave_freq = 9.0f;
  return makeTube(rings, segments, shape);
}

std::vector<glm::mat4> pose(float bend_deg) {
  const glm::vec3 pivot(0.0f, 0.8f, 0.0f);
  return {glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), pivot) *
                               glm::rotate(glm::mat4(1.0f), glm::radians(bend_deg), glm::vec3(0, 0, 1)) *
                               glm::translate(glm::mat4(1.0f), -pivot)};
}

struct Render {
  Rgba8Image image;
  FrameStats stats;
};

// Seen from the front and above, lit from the side: the tube's shadow lies across the ground.
Render render(const Tube& tube, int cells, SkinningMode skinning, float bend_deg, bool validation = false) {
  RendererDesc desc;
  desc.width = desc.height = kSize;
  desc.validation = validation;
  desc.shadow_caster_cells = cells;
  desc.skinning = skinning;
  auto created = Renderer::create(desc);
  if (!created) {
    ADD_FAILURE() << created.status().message();
    return {};
  }
  Renderer& r = **created;
  MeshDesc d = skinnedTubeMesh(tube);
  d.material.base_color = glm::vec4(0.8f, 0.55f, 0.45f, 1.0f);
  auto mesh = r.createMesh(d);
  EXPECT_TRUE(mesh.isOk()) << mesh.status().message();
  OrbitCamera cam;
  cam.target = glm::vec3(0.4f, 0.5f, 0.0f);
  cam.pitch_deg = 35.0f;
  cam.distance_m = 3.6f;
  FrameDesc f;
  f.view = cam.view();
  f.projection = cam.projection(1.0f, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.lights = {Light{glm::vec3(-0.8f, 0.7f, 0.3f), glm::vec3(1.0f), 2.0f}};
  f.shadow_center = glm::vec3(0.5f, 0.5f, 0.0f);
  f.shadow_radius_m = 1.4f;
  const std::vector<glm::mat4> joints = pose(bend_deg);
  DrawItem item;
  item.mesh = *mesh;
  item.joint_matrices = joints;
  EXPECT_TRUE(r.drawFrame(f, std::span<const DrawItem>(&item, 1)).isOk());
  auto img = r.readback();
  EXPECT_TRUE(img.isOk());
  if (validation) {
    const std::vector<std::string> messages = r.validationMessages();
    EXPECT_TRUE(messages.empty()) << messages.size() << " validation messages, first: " << messages.front();
  }
  return {img.isOk() ? *img : Rgba8Image{}, r.lastFrameStats()};
}

TEST(ShadowCaster, LargeMeshesCastFewerTrianglesSmallOnesAll) {
  const Tube big = makeCasterTube(160, 96);    // 30,720 triangles
  const Tube small = makeCasterTube(40, 48);   // 3,840 triangles
  const Render simplified = render(big, 0, SkinningMode::kAuto, 0.0f);
  EXPECT_EQ(simplified.stats.triangles, 30720u);
  EXPECT_LT(simplified.stats.shadow_triangles, simplified.stats.triangles * 9 / 10);
  EXPECT_GT(simplified.stats.shadow_triangles, 0u);
  std::printf("shadow caster: %llu of %llu triangles\n",
              static_cast<unsigned long long>(simplified.stats.shadow_triangles),
              static_cast<unsigned long long>(simplified.stats.triangles));
  EXPECT_EQ(render(big, -1, SkinningMode::kAuto, 0.0f).stats.shadow_triangles, 30720u);
  EXPECT_EQ(render(small, 0, SkinningMode::kAuto, 0.0f).stats.shadow_triangles, 3840u);
}

TEST(ShadowCaster, SimplifiedShadowAgreesWithTheFullOneOnBothSkinningPaths) {
  const Tube tube = makeCasterTube(160, 96);
  for (const SkinningMode mode : {SkinningMode::kDevice, SkinningMode::kHost}) {
    const Render full = render(tube, -1, mode, 40.0f);
    const Render simplified = render(tube, 0, mode, 40.0f);
    ASSERT_LT(simplified.stats.shadow_triangles, full.stats.shadow_triangles);
    const ImageDiff diff = compareImages(full.image, simplified.image);
    std::printf("%s skinning: simplified vs full caster mean |diff| %.4f, share > %d: %.4f %%\n",
                mode == SkinningMode::kHost ? "host" : "device", diff.mean_abs, kImageBigDiff, 100.0 * diff.big_share);
    EXPECT_LE(diff.mean_abs, kMeanAbsTolerance);
    EXPECT_LE(diff.big_share, kBigShareTolerance);
    // The caster follows the pose: the straight tube's image (its shadow and body) does not pass.
    const ImageDiff other = compareImages(full.image, render(tube, 0, mode, 0.0f).image);
    EXPECT_TRUE(other.mean_abs > kMeanAbsTolerance || other.big_share > kBigShareTolerance);
  }
}

TEST(ShadowCaster, ValidationLayerReportsNothingForASimplifiedCaster) {
  RendererDesc probe;
  probe.width = probe.height = 16;
  probe.validation = true;
  auto created = Renderer::create(probe);
  if (!created && created.status().message().find("VK_LAYER_KHRONOS_validation") != std::string::npos) {
    GTEST_SKIP() << created.status().message();
  }
  ASSERT_TRUE(created.isOk()) << created.status().message();
  const Tube tube = makeCasterTube(160, 96);
  for (const SkinningMode mode : {SkinningMode::kDevice, SkinningMode::kHost}) {
    EXPECT_LT(render(tube, 0, mode, 20.0f, true).stats.shadow_triangles, 30720u);
  }
}

}  // namespace
}  // namespace figurine::engine
