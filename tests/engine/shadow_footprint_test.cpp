// The ground's shadow lookup restricted to where a caster's shadow can fall (renderer.cpp
// casterRect / groundShadowBox, FrameStats::ground_shadow_pixels): the ground outside that screen
// box is drawn without the lookup, so the image must be the one where every ground pixel takes it.
// The reference is the same scene drawn with every mesh deformed on the device (a zero morph
// target under SkinningMode::kDevice), whose footprint is unknown on the host, so the whole ground
// takes the lookup there (the box of the whole map's footprint). Both a static mesh placed by its model matrix (bounds path) and a
// host-skinned tube (skinned-vertex path) cast onto the ground.
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "image_compare.hpp"
#include "test_tube.hpp"

namespace figurine::engine {
namespace {

constexpr int kWidth = 320, kHeight = 240;

// A vertical tube (rings x segments quads), height 1.2 m, radius 0.15 m, two joints blended over
// its middle.
Tube makeFootprintTube(int rings, int segments) { return makeTube(rings, segments, TubeShape{}); }

struct Render {
  Rgba8Image image;
  FrameStats stats;
  std::vector<std::string> validation;
  bool validation_active = false;
};

// A static tube moved and turned by its model matrix and a bent skinned tube, lit from low on
// the side so that both shadows fall far across the ground. `device_deformed`: both meshes get a
// zero morph target and are deformed on the device. `draw_meshes` false: the ground alone.
Render render(bool device_deformed, bool draw_meshes = true, bool validation = false) {
  const Tube tube = makeFootprintTube(24, 32);
  RendererDesc desc;
  desc.width = kWidth;
  desc.height = kHeight;
  desc.validation = validation;
  desc.skinning = device_deformed ? SkinningMode::kDevice : SkinningMode::kAuto;
  auto created = Renderer::create(desc);
  if (!created) {
    ADD_FAILURE() << created.status().message();
    return {};
  }
  Renderer& r = **created;
  MeshDesc d;
  d.positions = tube.positions;
  d.normals = tube.normals;
  d.indices = tube.indices;
  if (device_deformed) d.target_positions = {tube.zero};
  d.material.base_color = glm::vec4(0.3f, 0.5f, 0.8f, 1.0f);
  auto still = r.createMesh(d);
  EXPECT_TRUE(still.isOk()) << still.status().message();
  d.joints = tube.joints;
  d.weights = tube.weights;
  d.joint_count = 2;
  d.material.shading = ShadingModel::kSkin;
  d.material.base_color = glm::vec4(0.8f, 0.55f, 0.45f, 1.0f);
  auto bent = r.createMesh(d);
  EXPECT_TRUE(bent.isOk()) << bent.status().message();
  const glm::vec3 pivot(0.0f, 0.6f, 0.0f);
  const std::vector<glm::mat4> joints = {
      glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), pivot) *
                           glm::rotate(glm::mat4(1.0f), glm::radians(35.0f), glm::vec3(0, 0, 1)) *
                           glm::translate(glm::mat4(1.0f), -pivot)};
  const std::vector<float> no_morph = {0.0f};
  DrawItem items[2];
  items[0].mesh = *still;
  items[0].model = glm::translate(glm::mat4(1.0f), glm::vec3(0.7f, 0.0f, -0.4f)) *
                   glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(0, 1, 0)) *
                   glm::rotate(glm::mat4(1.0f), glm::radians(20.0f), glm::vec3(1, 0, 0));
  items[1].mesh = *bent;
  items[1].model = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f, 0.0f, 0.2f));
  items[1].joint_matrices = joints;
  if (device_deformed) items[0].morph_weights = items[1].morph_weights = no_morph;
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f, 0.4f, 0.0f);
  cam.pitch_deg = 40.0f;
  cam.distance_m = 4.5f;
  const float aspect = static_cast<float>(kWidth) / kHeight;
  FrameDesc f;
  f.view = cam.view();
  f.projection = cam.projection(aspect, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.lights = {Light{glm::vec3(0.9f, 0.45f, 0.3f), glm::vec3(1.0f), 2.0f}};
  f.shadow_center = glm::vec3(0.0f, 0.5f, 0.0f);
  f.shadow_radius_m = 1.6f;
  EXPECT_TRUE(r.drawFrame(f, std::span<const DrawItem>(items, draw_meshes ? 2 : 0)).isOk());
  auto img = r.readback();
  EXPECT_TRUE(img.isOk());
  return {img.isOk() ? *img : Rgba8Image{}, r.lastFrameStats(), r.validationMessages(), r.validationActive()};
}

TEST(ShadowFootprint, GroundOutsideTheCastersFootprintSkipsTheLookupWithTheSameImage) {
  const Render split = render(false);
  const Render whole = render(true);
  const std::uint64_t pixels = static_cast<std::uint64_t>(kWidth) * kHeight;
  std::printf("ground shadow lookup on %llu of %llu pixels (%.1f %%)\n",
              static_cast<unsigned long long>(split.stats.ground_shadow_pixels),
              static_cast<unsigned long long>(pixels), 100.0 * static_cast<double>(split.stats.ground_shadow_pixels) / static_cast<double>(pixels));
  EXPECT_GT(split.stats.host_skinned_vertices, 0u);  // the skinned tube took the host path
  EXPECT_GT(split.stats.ground_shadow_pixels, 0u);
  EXPECT_LT(split.stats.ground_shadow_pixels, pixels * 3 / 4);
  // Deformed on the device: the footprint is unknown on the host, so the box is the whole map's.
  EXPECT_GT(whole.stats.ground_shadow_pixels, split.stats.ground_shadow_pixels * 5 / 4);
  EXPECT_EQ(whole.stats.host_skinned_vertices, 0u);
  // The shadows are there (the ground under the lights' shadow is darker than the lit ground) and
  // the split image is the reference's.
  const ImageDiff diff = compareImages(split.image, whole.image);
  std::printf("split vs whole-ground lookup: mean |diff| %.5f, share > %d: %.5f %%\n", diff.mean_abs, kImageBigDiff,
              100.0 * diff.big_share);
  EXPECT_LE(diff.mean_abs, 0.001);
  EXPECT_EQ(diff.big_share, 0.0);
}

TEST(ShadowFootprint, TheShadowsAreOnTheGround) {
  // Without the meshes' shadows the ground would be lit everywhere: the frame with the meshes must
  // be darker on many ground pixels away from the meshes themselves (a box that missed a shadow
  // would leave them lit, and the comparison above would then differ too).
  const Render with = render(false);
  const Render ground = render(false, false);
  EXPECT_EQ(ground.stats.ground_shadow_pixels, 0u);  // nothing casts
  ASSERT_EQ(with.image.pixels.size(), ground.image.pixels.size());
  int darker = 0;
  for (size_t i = 0; i < with.image.pixels.size(); i += 4) {
    const int a = with.image.pixels[i] + with.image.pixels[i + 1] + with.image.pixels[i + 2];
    const int b = ground.image.pixels[i] + ground.image.pixels[i + 1] + ground.image.pixels[i + 2];
    // Shadowed ground is grey, darker than the lit ground but with the ground's hue (not a mesh).
    const int hue = std::abs(with.image.pixels[i] - with.image.pixels[i + 2]);
    darker += a + 60 < b && hue < 20;
  }
  std::printf("shadowed ground pixels: %d\n", darker);
  EXPECT_GT(darker, kWidth * kHeight / 100);
}

TEST(ShadowFootprint, ValidationLayerReportsNothing) {
  const Render r = render(false, true, true);
  ASSERT_TRUE(r.validation_active);
  EXPECT_TRUE(r.validation.empty()) << r.validation.size() << " validation messages, first: " << r.validation.front();
}

}  // namespace
}  // namespace figurine::engine
