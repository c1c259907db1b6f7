// Shadow filtering (RendererDesc::shadow_filter): kAuto takes four shadow taps only where a shadow
// texel covers more than 1.5 pixels, and the four-tap filter turns the texel staircase of a shadow
// edge into a ramp without moving the shadow (same total darkening within 5 %).
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"

namespace figurine::engine {
namespace {

// A 0.4 m cube standing on the ground, seen from above at an angle, lit from the side so its
// shadow lies on the ground beside it.
struct Scene {
  std::vector<glm::vec3> positions, normals;
  std::vector<std::uint32_t> indices;
  Scene() {
    const glm::vec3 c(0.0f, 0.2f, 0.0f);
    const glm::vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& f : n) {
      const glm::vec3 u = std::abs(f.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
      const glm::vec3 v = glm::cross(f, u);
      const auto base = static_cast<std::uint32_t>(positions.size());
      const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (const auto& st : s) {
        positions.push_back(c + 0.2f * (f + u * st[0] + v * st[1]));
        normals.push_back(f);
      }
      indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
  }
};

struct Render {
  Rgba8Image image;
  FrameStats stats;
};

Render render(int size, ShadowFilter filter) {
  RendererDesc desc;
  desc.width = desc.height = size;
  desc.shadow_map_size = 256;
  desc.shadow_filter = filter;
  auto created = Renderer::create(desc);
  if (!created) {
    ADD_FAILURE() << created.status().message();
    return {};
  }
  Renderer& r = **created;
  const Scene s;
  MeshDesc d;
  d.positions = s.positions;
  d.normals = s.normals;
  d.indices = s.indices;
  auto mesh = r.createMesh(d);
  EXPECT_TRUE(mesh.isOk()) << mesh.status().message();
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f, 0.1f, 0.0f);
  cam.pitch_deg = 50.0f;
  cam.yaw_deg = 20.0f;
  cam.distance_m = 2.2f;
  FrameDesc f;
  f.view = cam.view();
  f.projection = cam.projection(1.0f, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.lights = {Light{glm::vec3(1.0f, 0.9f, 0.2f), glm::vec3(1.0f), 2.0f}};
  f.shadow_center = glm::vec3(0.0f, 0.2f, 0.0f);
  f.shadow_radius_m = 1.0f;
  DrawItem item;
  item.mesh = *mesh;
  EXPECT_TRUE(r.drawFrame(f, std::span<const DrawItem>(&item, 1)).isOk());
  auto img = r.readback();
  EXPECT_TRUE(img.isOk());
  return {img.isOk() ? *img : Rgba8Image{}, r.lastFrameStats()};
}

TEST(ShadowFilter, AutoSoftensOnlyWhereATexelCoversSeveralPixels) {
  // 2 m / 256 texels = 7.8 mm per texel; at 2.2 m with a 30 degree field of view a 64 px image
  // has ~0.5 px per texel there, a 512 px image ~4.
  EXPECT_EQ(render(64, ShadowFilter::kAuto).stats.shadow_taps, 1u);
  EXPECT_EQ(render(512, ShadowFilter::kAuto).stats.shadow_taps, 4u);
  EXPECT_EQ(render(64, ShadowFilter::kSoft).stats.shadow_taps, 4u);
  EXPECT_EQ(render(512, ShadowFilter::kSharp).stats.shadow_taps, 1u);
}

TEST(ShadowFilter, SoftEdgesAreRampsAndTheShadowStaysInPlace) {
  const Render sharp = render(512, ShadowFilter::kSharp);
  const Render soft = render(512, ShadowFilter::kSoft);
  ASSERT_EQ(sharp.image.pixels.size(), soft.image.pixels.size());
  ASSERT_FALSE(sharp.image.pixels.empty());
  const int n = sharp.image.width;
  auto green = [n](const Rgba8Image& img, int x, int y) {
    return static_cast<double>(img.pixels[static_cast<size_t>((y * n + x) * 4 + 1)]);
  };
  // Squared-gradient energy over the pixels where the two images differ (the shadow edges; the
  // cube and the open ground are identical): a step of height h across one pixel costs h^2, the
  // same step spread over k pixels h^2 / k. The total darkening is the same for both.
  double sharp_energy = 0.0, soft_energy = 0.0, sharp_sum = 0.0, soft_sum = 0.0;
  int differing = 0;
  for (int y = 1; y + 1 < n; ++y) {
    for (int x = 1; x + 1 < n; ++x) {
      sharp_sum += green(sharp.image, x, y);
      soft_sum += green(soft.image, x, y);
      bool near_difference = false;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) near_difference |= green(sharp.image, x + dx, y + dy) != green(soft.image, x + dx, y + dy);
      }
      if (!near_difference) continue;
      ++differing;
      const auto energy = [&](const Rgba8Image& img) {
        const double gx = green(img, x + 1, y) - green(img, x, y), gy = green(img, x, y + 1) - green(img, x, y);
        return gx * gx + gy * gy;
      };
      sharp_energy += energy(sharp.image);
      soft_energy += energy(soft.image);
    }
  }
  std::printf("%d edge pixels, squared-gradient energy soft / sharp = %.3f, darkening %.0f vs %.0f\n", differing,
              soft_energy / std::max(sharp_energy, 1.0), 255.0 * (n - 2) * (n - 2) - soft_sum,
              255.0 * (n - 2) * (n - 2) - sharp_sum);
  ASSERT_GT(differing, 200) << "the filters should differ along the shadow's edges";
  EXPECT_LT(soft_energy, 0.7 * sharp_energy) << "soft " << soft_energy << " vs sharp " << sharp_energy;
  const double lit_sum = 255.0 * (n - 2) * (n - 2);
  EXPECT_NEAR(lit_sum - soft_sum, lit_sum - sharp_sum, 0.02 * (lit_sum - sharp_sum));
}

}  // namespace
}  // namespace figurine::engine
