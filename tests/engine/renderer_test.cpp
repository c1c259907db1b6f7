// Offscreen renderer tests on whatever Vulkan device is present (lavapipe on the CI machine):
// object placement, GPU skinning and morph targets, MSAA, validation cleanliness, input errors.
#include "engine/renderer.hpp"

#include <cmath>
#include <cstdlib>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "engine/camera.hpp"

namespace figurine::engine {
namespace {

constexpr int kSize = 128;

// An axis-aligned box of half size h centred at c (24 vertices, flat normals), 2 joints: the
// vertices with y > c.y follow joint 1, the others joint 0.
struct Box {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> indices;
  std::vector<glm::vec3> lift;  // morph target: everything up by 0.3
};

Box makeBox(glm::vec3 c, float h) {
  Box b;
  const glm::vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& f : n) {
    const glm::vec3 u = std::abs(f.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 v = glm::cross(f, u);
    const std::uint32_t base = static_cast<std::uint32_t>(b.positions.size());
    const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& st : s) {
      const glm::vec3 p = c + h * (f + u * st[0] + v * st[1]);
      b.positions.push_back(p);
      b.normals.push_back(f);
      b.joints.emplace_back(p.y > c.y ? 1 : 0, 0, 0, 0);
      b.weights.emplace_back(1, 0, 0, 0);
      b.lift.emplace_back(0, 0.3f, 0);
    }
    // Counter-clockwise seen from outside: (u x v) = f.
    b.indices.insert(b.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return b;
}

std::unique_ptr<Renderer> makeRenderer(RendererDesc desc = {}) {
  if (desc.width == 0) desc.width = kSize;
  if (desc.height == 0) desc.height = kSize;
  auto r = Renderer::create(desc);
  EXPECT_TRUE(r.isOk()) << r.status().message();
  return r.isOk() ? std::move(r).value() : nullptr;
}

FrameDesc frontCamera(glm::vec3 target = {0, 0, 0}, float distance = 5.0f) {
  OrbitCamera cam;
  cam.target = target;
  cam.pitch_deg = 0.0f;
  cam.distance_m = distance;
  FrameDesc f;
  f.view = cam.view();
  f.projection = cam.projection(1.0f, 0.1f, 20.0f);
  f.eye = cam.eye();
  f.ground = false;
  f.background = glm::vec3(0.0f, 0.0f, 1.0f);
  return f;
}

// Centroid (x, y in pixels) of the pixels that differ from the background, and their count.
struct Blob {
  double x = 0, y = 0;
  int count = 0;
};

Blob blob(const Rgba8Image& img, std::uint8_t bg_r, std::uint8_t bg_g, std::uint8_t bg_b) {
  Blob b;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = &img.pixels[static_cast<size_t>((y * img.width + x) * 4)];
      if (std::abs(p[0] - bg_r) + std::abs(p[1] - bg_g) + std::abs(p[2] - bg_b) > 24) {
        b.x += x;
        b.y += y;
        ++b.count;
      }
    }
  }
  if (b.count) {
    b.x /= b.count;
    b.y /= b.count;
  }
  return b;
}

struct Fixture {
  std::unique_ptr<Renderer> renderer;
  Box box = makeBox({0, 0, 0}, 0.5f);
  MeshHandle mesh;

  explicit Fixture(RendererDesc desc = {}, bool skinned = true) {
    renderer = makeRenderer(desc);
    if (!renderer) return;
    MeshDesc d;
    d.positions = box.positions;
    d.normals = box.normals;
    d.indices = box.indices;
    if (skinned) {
      d.joints = box.joints;
      d.weights = box.weights;
      d.joint_count = 2;
    }
    d.target_positions = {box.lift};
    d.material.base_color = glm::vec4(1.0f, 0.2f, 0.1f, 1.0f);
    auto m = renderer->createMesh(d);
    EXPECT_TRUE(m.isOk()) << m.status().message();
    if (m) mesh = *m;
  }

  Rgba8Image draw(const FrameDesc& f, std::vector<glm::mat4> joints, std::vector<float> morph = {0.0f}) {
    DrawItem item;
    item.mesh = mesh;
    item.joint_matrices = joints;
    item.morph_weights = morph;
    const core::Status s = renderer->drawFrame(f, std::span<const DrawItem>(&item, 1));
    EXPECT_TRUE(s.isOk()) << s.message();
    auto img = renderer->readback();
    EXPECT_TRUE(img.isOk()) << img.status().message();
    return img.isOk() ? *img : Rgba8Image{};
  }
};

// Pixels per metre on the box's front face (z = 0.5) seen from 5 m: f / depth (pinhole model).
const double kPixelsPerMetreAtFront = (kSize / 2.0) / std::tan(glm::radians(15.0)) / 4.5;

const std::vector<glm::mat4> kIdentityJoints = {glm::mat4(1.0f), glm::mat4(1.0f)};

TEST(Renderer, ReportsTheDevice) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  EXPECT_FALSE(fx.renderer->device().name.empty());
  EXPECT_EQ(fx.renderer->extent(), glm::ivec2(kSize, kSize));
  auto devices = listDevices();
  ASSERT_TRUE(devices.isOk());
  EXPECT_FALSE(devices->empty());
}

TEST(Renderer, ImageIsNotBlankAndShowsTheObjectAtTheCentre) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  const Rgba8Image img = fx.draw(frontCamera(), kIdentityJoints);
  ASSERT_EQ(img.width, kSize);
  // Background is pure blue (sRGB of linear 0,0,1 is 0,0,255); the corners show it.
  const std::uint8_t* corner = &img.pixels[0];
  EXPECT_EQ(corner[0], 0);
  EXPECT_EQ(corner[2], 255);
  const Blob b = blob(img, 0, 0, 255);
  // The 1 m front face at 4.5 m with a 30 degree field of view: 1 / (2 * 4.5 * tan 15°) of the
  // image side, i.e. about 53 px square.
  const double side = kPixelsPerMetreAtFront;
  EXPECT_NEAR(b.count, side * side, side * side * 0.1);
  EXPECT_NEAR(b.x, kSize / 2.0 - 0.5, 2.0);
  EXPECT_NEAR(b.y, kSize / 2.0 - 0.5, 2.0);
  // The object is red-dominated where lit.
  const std::uint8_t* c = &img.pixels[static_cast<size_t>((kSize / 2 * kSize + kSize / 2) * 4)];
  EXPECT_GT(c[0], c[2]);
}

TEST(Renderer, ObjectToTheRightAppearsOnTheRight) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  // Skinning both joints by +0.6 m in x moves the whole box right (camera looks down -Z).
  const glm::mat4 t = glm::translate(glm::mat4(1.0f), glm::vec3(0.6f, 0, 0));
  const Blob b = blob(fx.draw(frontCamera(), {t, t}), 0, 0, 255);
  EXPECT_GT(b.x, kSize * 0.62);
  EXPECT_NEAR(b.y, kSize / 2.0 - 0.5, 2.0);
}

TEST(Renderer, GpuSkinningMovesOnlyTheInfluencedVertices) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  const Blob rest = blob(fx.draw(frontCamera(), kIdentityJoints), 0, 0, 255);
  // Joint 1 (the top half) up by 0.5 m: the box stretches upwards (image y decreases), and
  // the bottom edge stays.
  const glm::mat4 up = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.5f, 0));
  const Blob stretched = blob(fx.draw(frontCamera(), {glm::mat4(1.0f), up}), 0, 0, 255);
  EXPECT_GT(stretched.count, rest.count * 1.3);
  EXPECT_LT(stretched.y, rest.y - 3.0);
}

TEST(Renderer, MorphWeightsApplyOnTheGpu) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  const Blob rest = blob(fx.draw(frontCamera(), kIdentityJoints, {0.0f}), 0, 0, 255);
  const Blob lifted = blob(fx.draw(frontCamera(), kIdentityJoints, {1.0f}), 0, 0, 255);
  const Blob half = blob(fx.draw(frontCamera(), kIdentityJoints, {0.5f}), 0, 0, 255);
  // 0.3 m up on the front face; half of it at weight 0.5.
  EXPECT_NEAR(rest.y - lifted.y, 0.3 * kPixelsPerMetreAtFront, 1.5);
  EXPECT_NEAR(rest.y - half.y, 0.15 * kPixelsPerMetreAtFront, 1.5);
  EXPECT_NEAR(rest.count, lifted.count, rest.count * 0.05);
}

TEST(Renderer, MsaaProducesIntermediateEdgeColours) {
  // Unlit black object on blue: every pixel is pure black or pure blue without MSAA; with 4x MSAA
  // the slanted edges resolve to blends.
  auto countMixed = [](const Rgba8Image& img) {
    int mixed = 0;
    for (size_t i = 0; i < img.pixels.size(); i += 4) {
      if (img.pixels[i + 2] > 8 && img.pixels[i + 2] < 247) ++mixed;
    }
    return mixed;
  };
  RendererDesc one;
  one.msaa_samples = 1;
  Fixture aliased(one);
  Fixture smooth;
  ASSERT_TRUE(aliased.renderer && smooth.renderer);
  FrameDesc f = frontCamera();
  Light off;
  off.intensity = 0.0f;
  f.lights = {off};
  f.ambient = glm::vec3(0.0f);
  const glm::mat4 rot = glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(0, 0, 1));
  const int a = countMixed(aliased.draw(f, {rot, rot}));
  const int s = countMixed(smooth.draw(f, {rot, rot}));
  EXPECT_EQ(a, 0);
  // Four slanted edges of about 53 px each: well over a hundred partially covered pixels.
  EXPECT_GT(s, 100);
}

TEST(Renderer, ShadowDarkensTheGroundUnderTheObject) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  OrbitCamera cam;
  cam.target = glm::vec3(0, 0, 0);
  cam.pitch_deg = 89.0f;  // looking straight down
  cam.distance_m = 4.0f;
  FrameDesc f;
  f.view = glm::lookAt(glm::vec3(0, 4, 0.001f), glm::vec3(0), glm::vec3(0, 0, -1));
  f.projection = cam.projection(1.0f, 0.1f, 20.0f);
  f.eye = glm::vec3(0, 4, 0);
  f.ground = true;
  f.ground_height_m = -1.0f;
  f.ground_radius_m = 3.0f;
  f.shadow_center = glm::vec3(0);
  f.shadow_radius_m = 2.0f;
  Light sun;
  sun.direction = glm::vec3(1, 1, 0);  // from +x: the shadow falls towards -x
  f.lights = {sun};
  const glm::mat4 away = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 0));
  const Rgba8Image img = fx.draw(f, {away, away});
  auto lum = [&](int x, int y) {
    const std::uint8_t* p = &img.pixels[static_cast<size_t>((y * img.width + x) * 4)];
    return p[0] + p[1] + p[2];
  };
  // Box spans about the middle third; its shadow lies on the -x side (left in this view), the
  // lit ground on the +x side.
  const int y = kSize / 2;
  EXPECT_LT(lum(kSize / 8, y) + 60, lum(kSize - kSize / 8, y));
}

TEST(Renderer, ShadowMapIsReusedWhileNothingItShowsChanges) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  FrameDesc f = frontCamera();
  f.ground = true;
  f.ground_height_m = -0.5f;
  const Rgba8Image first = fx.draw(f, kIdentityJoints);
  EXPECT_TRUE(fx.renderer->lastFrameStats().shadow_pass);
  // The same light and draws: the map is reused and the image is identical.
  const Rgba8Image again = fx.draw(f, kIdentityJoints);
  EXPECT_FALSE(fx.renderer->lastFrameStats().shadow_pass);
  EXPECT_EQ(first.pixels, again.pixels);
  // A camera move alone does not change the shadow map either.
  FrameDesc moved = f;
  moved.view = glm::translate(f.view, glm::vec3(0.1f, 0, 0));
  fx.draw(moved, kIdentityJoints);
  EXPECT_FALSE(fx.renderer->lastFrameStats().shadow_pass);
  // A joint, a morph weight or the light does.
  const glm::mat4 up = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.2f, 0));
  fx.draw(f, {glm::mat4(1.0f), up});
  EXPECT_TRUE(fx.renderer->lastFrameStats().shadow_pass);
  fx.draw(f, {glm::mat4(1.0f), up}, {0.5f});
  EXPECT_TRUE(fx.renderer->lastFrameStats().shadow_pass);
  FrameDesc lit = f;
  Light side;
  side.direction = glm::vec3(1, 1, 0);
  lit.lights = {side};
  fx.draw(lit, {glm::mat4(1.0f), up}, {0.5f});
  EXPECT_TRUE(fx.renderer->lastFrameStats().shadow_pass);
  // Back to the first frame: re-rendered, and the image matches the first one exactly.
  const Rgba8Image back = fx.draw(f, kIdentityJoints);
  EXPECT_TRUE(fx.renderer->lastFrameStats().shadow_pass);
  EXPECT_EQ(first.pixels, back.pixels);
}

TEST(Renderer, StudioFillLightsTheSideFacingAwayFromTheKeyLight) {
  // The key light comes from the front (+z); seen from behind, only ambient and the studio fill
  // and rim light the box. With them the back face is clearly brighter than without.
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f);
  cam.yaw_deg = 180.0f;
  cam.pitch_deg = 0.0f;
  cam.distance_m = 5.0f;
  FrameDesc f = frontCamera();
  f.view = cam.view();
  f.eye = cam.eye();
  Light key;
  key.direction = glm::vec3(0, 0.3f, 1);
  f.lights = {key};
  auto centre = [&](const Rgba8Image& img) {
    const std::uint8_t* p = &img.pixels[static_cast<size_t>((kSize / 2 * kSize + kSize / 2) * 4)];
    return p[0] + p[1] + p[2];
  };
  const int lit = centre(fx.draw(f, kIdentityJoints));
  f.camera_fill = 0.0f;
  f.rim = 0.0f;
  const int dark = centre(fx.draw(f, kIdentityJoints));
  EXPECT_GT(lit, dark * 3 / 2) << "back face with studio terms " << lit << ", without " << dark;
  EXPECT_GT(lit, 120) << "the back face must be readable";
}

TEST(Renderer, ValidationLayerReportsNothingForAFullFrame) {
  RendererDesc desc;
  desc.validation = true;
  auto created = Renderer::create(desc);
  if (!created && created.status().message().find("VK_LAYER_KHRONOS_validation") != std::string::npos) {
    GTEST_SKIP() << created.status().message();
  }
  ASSERT_TRUE(created.isOk()) << created.status().message();
  Renderer& r = **created;
  ASSERT_TRUE(r.validationActive());
  ASSERT_TRUE(r.resize(96, 64).isOk());
  Box box = makeBox({0, 0, 0}, 0.5f);
  Rgba8Image tex{2, 2, std::vector<std::uint8_t>(16, 200)};
  std::vector<glm::vec2> uvs(box.positions.size(), glm::vec2(0.5f));
  std::vector<glm::vec4> colors(box.positions.size(), glm::vec4(1, 0.5f, 0.5f, 1));
  MeshDesc d;
  d.positions = box.positions;
  d.normals = box.normals;
  d.uvs = uvs;
  d.colors = colors;
  d.indices = box.indices;
  d.joints = box.joints;
  d.weights = box.weights;
  d.joint_count = 2;
  d.target_positions = {box.lift};
  d.target_normals = {box.lift};
  d.material.texture = &tex;
  d.material.shading = ShadingModel::kSkin;
  auto skinned = r.createMesh(d);
  ASSERT_TRUE(skinned.isOk()) << skinned.status().message();
  MeshDesc s;
  s.positions = box.positions;
  s.normals = box.normals;
  s.indices = box.indices;
  s.material.shading = ShadingModel::kFabric;
  s.material.double_sided = true;
  auto plain = r.createMesh(s);
  ASSERT_TRUE(plain.isOk());
  LineStrip ring;
  ring.points = {{-1, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, -1}};
  ASSERT_TRUE(r.setLines(std::span<const LineStrip>(&ring, 1)).isOk());
  const float w = 0.5f;
  DrawItem items[2];
  items[0].mesh = *skinned;
  items[0].joint_matrices = kIdentityJoints;
  items[0].morph_weights = std::span<const float>(&w, 1);
  items[0].wireframe = true;
  items[1].mesh = *plain;
  items[1].model = glm::translate(glm::mat4(1.0f), glm::vec3(1.2f, 0, 0));
  FrameDesc f = frontCamera({0, 0, 0}, 5.0f);
  f.ground = true;
  f.ground_height_m = -0.5f;
  for (int frame = 0; frame < 3; ++frame) {
    ASSERT_TRUE(r.drawFrame(f, items).isOk());
    f.readback = frame != 1;
  }
  ASSERT_TRUE(r.resize(64, 64).isOk());
  ASSERT_TRUE(r.drawFrame(f, items).isOk());
  ASSERT_TRUE(r.readback().isOk());
  const std::vector<std::string> messages = r.validationMessages();
  EXPECT_TRUE(messages.empty()) << messages.size() << " validation messages, first: " << messages.front();
  // The sink is live: a message sent through the messenger is collected.
  r.emitDebugMessage("figurine self-test");
  ASSERT_EQ(r.validationMessages().size(), messages.size() + 1);
  EXPECT_EQ(r.validationMessages().back(), "figurine self-test");
}

// --- input errors ------------------------------------------------------------------------------

TEST(Renderer, RejectsBadMeshesAndDraws) {
  Fixture fx;
  ASSERT_TRUE(fx.renderer);
  Renderer& r = *fx.renderer;
  Box box = makeBox({0, 0, 0}, 0.5f);
  MeshDesc d;
  d.positions = box.positions;
  std::vector<std::uint32_t> bad = {0, 1, 99};
  d.indices = bad;
  auto m = r.createMesh(d);
  ASSERT_FALSE(m.isOk());
  EXPECT_NE(m.status().message().find("99"), std::string::npos);
  d.indices = box.indices;
  std::vector<glm::vec3> short_normals(3);
  d.normals = short_normals;
  EXPECT_FALSE(r.createMesh(d).isOk());
  d.normals = {};
  d.joints = box.joints;
  d.weights = box.weights;
  d.joint_count = 1;  // vertices use joint 1
  EXPECT_FALSE(r.createMesh(d).isOk());

  DrawItem item;
  item.mesh = fx.mesh;
  item.joint_matrices = std::span<const glm::mat4>(kIdentityJoints.data(), 1);  // needs 2
  core::Status s = r.drawFrame(frontCamera(), std::span<const DrawItem>(&item, 1));
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("joint matrices"), std::string::npos);
  item.mesh = MeshHandle{42};
  EXPECT_FALSE(r.drawFrame(frontCamera(), std::span<const DrawItem>(&item, 1)).isOk());
  EXPECT_FALSE(r.resize(0, 10).isOk());
}

TEST(Renderer, UnknownDeviceNameIsNotFound) {
  RendererDesc desc;
  desc.device_name = "no-such-gpu-xyz";
  auto r = Renderer::create(desc);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("no-such-gpu-xyz"), std::string::npos);
}

// --- camera ------------------------------------------------------------------------------------

TEST(OrbitCamera, NamedViewsLookFromTheExpectedSide) {
  OrbitCamera cam;
  cam.target = glm::vec3(0, 1, 0);
  cam.distance_m = 2.0f;
  cam.setView(View::kFront);
  EXPECT_GT(cam.eye().z, 1.9f * std::cos(glm::radians(cam.pitch_deg)) - 1e-3f);
  cam.setView(View::kBack);
  EXPECT_LT(cam.eye().z, -1.9f);
  cam.setView(View::kSide);
  EXPECT_GT(cam.eye().x, 1.9f);
  cam.setView(View::kThreeQuarter);
  EXPECT_GT(cam.eye().x, 0.5f);
  EXPECT_GT(cam.eye().z, 0.5f);
  EXPECT_EQ(parseView("three-quarter"), View::kThreeQuarter);
  EXPECT_FALSE(parseView("top").has_value());
}

TEST(OrbitCamera, FramingKeepsEveryCornerInsideTheFrustum) {
  Bounds b;
  b.add(glm::vec3(-0.3f, 0.0f, -0.15f));
  b.add(glm::vec3(0.3f, 1.8f, 0.15f));
  for (View v : {View::kFront, View::kSide, View::kBack, View::kThreeQuarter}) {
    for (float aspect : {0.5f, 1.0f, 16.0f / 9.0f}) {
      OrbitCamera cam;
      cam.setView(v);
      cam.frame(b, aspect, 0.05f);
      const glm::mat4 vp = cam.projection(aspect, 0.1f, 50.0f) * cam.view();
      float extent = 0.0f;
      for (int i = 0; i < 8; ++i) {
        const glm::vec3 c((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
        const glm::vec4 clip = vp * glm::vec4(c, 1.0f);
        const float x = clip.x / clip.w, y = clip.y / clip.w;
        EXPECT_LE(std::abs(x), 1.0f + 1e-4f) << viewName(v) << " aspect " << aspect;
        EXPECT_LE(std::abs(y), 1.0f + 1e-4f) << viewName(v) << " aspect " << aspect;
        extent = std::max({extent, std::abs(x), std::abs(y)});
      }
      // And it is tight: some corner reaches the margin.
      EXPECT_GT(extent, 0.9f) << viewName(v) << " aspect " << aspect;
    }
  }
}

TEST(Image, ContactSheetPlacesCellsRowMajor) {
  Rgba8Image a{2, 1, {1, 1, 1, 1, 2, 2, 2, 2}};
  Rgba8Image b{2, 1, {3, 3, 3, 3, 4, 4, 4, 4}};
  Rgba8Image c{2, 1, {5, 5, 5, 5, 6, 6, 6, 6}};
  const Rgba8Image cells[3] = {a, b, c};
  const Rgba8Image sheet = contactSheet(cells, 2, 0x09090909u);
  ASSERT_EQ(sheet.width, 4);
  ASSERT_EQ(sheet.height, 2);
  EXPECT_EQ(sheet.pixels[4 * 2], 3);   // row 0, x 2: b
  EXPECT_EQ(sheet.pixels[4 * 5], 6);   // row 1, x 1: c
  EXPECT_EQ(sheet.pixels[4 * 7], 9);   // row 1, x 3: fill
}

TEST(Image, DecodeRejectsGarbage) {
  const std::vector<std::uint8_t> junk = {1, 2, 3, 4, 5};
  EXPECT_FALSE(decodeImage(junk, "junk").isOk());
  EXPECT_FALSE(decodeImage({}, "empty").isOk());
}

}  // namespace
}  // namespace figurine::engine
