// Renderer mesh lifetime and depth readback: updateMesh (positions, normals, colours in place),
// destroyMesh (handles, slot reuse, no growth), readbackDepth at 1x and 4x MSAA, all clean under
// the validation layer.
#include <cmath>
#include <cstdlib>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"

namespace figurine::engine {
namespace {

constexpr int kSize = 96;
constexpr float kHalf = 0.5f;          ///< box half size (m)
constexpr float kDistance = 5.0f;      ///< camera distance from the origin (m)
constexpr float kNear = 0.1f, kFar = 20.0f;
constexpr float kDepthTolerance = 1e-4f;  ///< window depth; a 32-bit float depth buffer

// An axis-aligned box of half size h at c (24 vertices, flat normals, outward CCW faces).
struct Box {
  std::vector<glm::vec3> positions, normals;
  std::vector<std::uint32_t> indices;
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
      b.positions.push_back(c + h * (f + u * st[0] + v * st[1]));
      b.normals.push_back(f);
    }
    b.indices.insert(b.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return b;
}

FrameDesc frontCamera() {
  OrbitCamera cam;
  cam.target = glm::vec3(0.0f);
  cam.pitch_deg = 0.0f;
  cam.distance_m = kDistance;
  FrameDesc f;
  f.view = cam.view();
  f.projection = cam.projection(1.0f, kNear, kFar);
  f.eye = cam.eye();
  f.ground = false;
  f.background = glm::vec3(0.0f, 0.0f, 1.0f);
  return f;
}

std::unique_ptr<Renderer> makeRenderer(int msaa = 4, bool validation = false) {
  RendererDesc desc;
  desc.width = kSize;
  desc.height = kSize;
  desc.msaa_samples = msaa;
  desc.validation = validation;
  auto r = Renderer::create(desc);
  EXPECT_TRUE(r.isOk()) << r.status().message();
  return r.isOk() ? std::move(r).value() : nullptr;
}

core::Result<MeshHandle> createBox(Renderer& r, const Box& box) {
  MeshDesc d;
  d.positions = box.positions;
  d.normals = box.normals;
  d.indices = box.indices;
  d.material.base_color = glm::vec4(1.0f);
  return r.createMesh(d);
}

// Centroid (pixels) and count of the pixels that are not the pure blue background.
struct Blob {
  double x = 0, y = 0;
  int count = 0;
};

Blob blob(const Rgba8Image& img) {
  Blob b;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = &img.pixels[static_cast<size_t>((y * img.width + x) * 4)];
      if (p[0] + p[1] + 255 - p[2] > 24) {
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

Rgba8Image drawOne(Renderer& r, const FrameDesc& f, MeshHandle mesh) {
  DrawItem item;
  item.mesh = mesh;
  const core::Status s = r.drawFrame(f, std::span<const DrawItem>(&item, 1));
  EXPECT_TRUE(s.isOk()) << s.message();
  auto img = r.readback();
  EXPECT_TRUE(img.isOk()) << img.status().message();
  return img.isOk() ? *img : Rgba8Image{};
}

// The window depth glm's perspectiveRH_ZO gives a point at view distance z: the expected value.
float windowDepth(const FrameDesc& f, glm::vec3 world) {
  const glm::vec4 clip = f.projection * f.view * glm::vec4(world, 1.0f);
  return clip.z / clip.w;
}

// --- updateMesh --------------------------------------------------------------------------------

TEST(MeshUpdate, NewPositionsMoveTheObjectAndRerenderTheShadow) {
  auto r = makeRenderer();
  ASSERT_TRUE(r);
  Box box = makeBox({0, 0, 0}, kHalf);
  auto mesh = createBox(*r, box);
  ASSERT_TRUE(mesh.isOk()) << mesh.status().message();
  FrameDesc f = frontCamera();
  const Blob before = blob(drawOne(*r, f, *mesh));
  ASSERT_GT(before.count, 100);
  EXPECT_NEAR(before.x, kSize / 2.0, 1.5);
  // Same draw again: the shadow map is reused.
  drawOne(*r, f, *mesh);
  EXPECT_FALSE(r->lastFrameStats().shadow_pass);

  // 0.4 m: the whole front face stays in the image and the -x side face stays turned away.
  const glm::vec3 shift(0.4f, 0.0f, 0.0f);
  std::vector<glm::vec3> moved = box.positions;
  for (glm::vec3& p : moved) p += shift;
  MeshUpdate u;
  u.positions = moved;
  ASSERT_TRUE(r->updateMesh(*mesh, u).isOk());
  const Blob after = blob(drawOne(*r, f, *mesh));
  // The draw (handle, model) is unchanged but the geometry is not: the shadow map is redrawn.
  EXPECT_TRUE(r->lastFrameStats().shadow_pass);
  // Pinhole: 0.4 m at 4.5 m with a 30-degree vertical field of view over 96 pixels.
  const double px_per_m = (kSize / 2.0) / std::tan(glm::radians(15.0)) / (kDistance - kHalf);
  EXPECT_NEAR(after.x - before.x, shift.x * px_per_m, 1.0);
  EXPECT_NEAR(after.y, before.y, 1.0);
  EXPECT_NEAR(after.count, before.count, before.count * 0.1);
}

TEST(MeshUpdate, ColoursCanBeAddedAndNormalsChangeTheShading) {
  auto r = makeRenderer();
  ASSERT_TRUE(r);
  Box box = makeBox({0, 0, 0}, kHalf);
  auto mesh = createBox(*r, box);
  ASSERT_TRUE(mesh.isOk());
  FrameDesc f = frontCamera();
  const Rgba8Image white = drawOne(*r, f, *mesh);
  const size_t centre = static_cast<size_t>((kSize / 2 * kSize + kSize / 2) * 4);
  // A white material: the front face is grey-white (all channels alike).
  EXPECT_NEAR(white.pixels[centre + 0], white.pixels[centre + 1], 20);

  std::vector<glm::vec4> green(box.positions.size(), glm::vec4(0.05f, 1.0f, 0.05f, 1.0f));
  MeshUpdate u;
  u.colors = green;
  ASSERT_TRUE(r->updateMesh(*mesh, u).isOk());
  const Rgba8Image tinted = drawOne(*r, f, *mesh);
  EXPECT_GT(tinted.pixels[centre + 1], tinted.pixels[centre + 0] + 60);

  // Normals turned away from the camera and every light: the face goes dark.
  std::vector<glm::vec3> away(box.positions.size(), glm::vec3(0.0f, 0.0f, -1.0f));
  MeshUpdate n;
  n.normals = away;
  ASSERT_TRUE(r->updateMesh(*mesh, n).isOk());
  const Rgba8Image dark = drawOne(*r, f, *mesh);
  EXPECT_LT(dark.pixels[centre + 1] + 40, tinted.pixels[centre + 1]);
}

TEST(MeshUpdate, RejectsBadUpdatesAndChangesNothing) {
  auto r = makeRenderer();
  ASSERT_TRUE(r);
  Box box = makeBox({0, 0, 0}, kHalf);
  auto mesh = createBox(*r, box);
  ASSERT_TRUE(mesh.isOk());
  FrameDesc f = frontCamera();
  const Rgba8Image before = drawOne(*r, f, *mesh);

  std::vector<glm::vec3> short_positions(3, glm::vec3(5.0f));
  MeshUpdate u;
  u.positions = short_positions;
  core::Status s = r->updateMesh(*mesh, u);
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("positions has 3 entries"), std::string::npos) << s.message();

  std::vector<glm::vec3> bad = box.positions;
  for (glm::vec3& p : bad) p.x += 0.5f;  // would move the box if it were applied
  bad[7].y = std::nanf("");
  u.positions = bad;
  s = r->updateMesh(*mesh, u);
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("not finite"), std::string::npos) << s.message();

  std::vector<glm::vec4> colours(box.positions.size() + 1, glm::vec4(1.0f));
  MeshUpdate c;
  c.colors = colours;
  EXPECT_FALSE(r->updateMesh(*mesh, c).isOk());
  EXPECT_FALSE(r->updateMesh(MeshHandle{0}, MeshUpdate{}).isOk());
  EXPECT_FALSE(r->updateMesh(MeshHandle{mesh->id + 7}, MeshUpdate{}).isOk());

  const Rgba8Image after = drawOne(*r, f, *mesh);
  EXPECT_EQ(before.pixels, after.pixels);
}

// --- destroyMesh -------------------------------------------------------------------------------

TEST(MeshDestroy, HandlesBecomeInvalidAndSlotsAreReused) {
  auto r = makeRenderer(1);
  ASSERT_TRUE(r);
  Box box = makeBox({0, 0, 0}, kHalf);
  auto a = createBox(*r, box);
  auto b = createBox(*r, box);
  ASSERT_TRUE(a.isOk() && b.isOk());
  EXPECT_EQ(r->meshCount(), 2u);
  ASSERT_TRUE(r->destroyMesh(*a).isOk());
  EXPECT_EQ(r->meshCount(), 1u);
  core::Status again = r->destroyMesh(*a);
  ASSERT_FALSE(again.isOk());
  EXPECT_NE(again.message().find("not a live mesh"), std::string::npos) << again.message();
  DrawItem item;
  item.mesh = *a;
  core::Status drawn = r->drawFrame(frontCamera(), std::span<const DrawItem>(&item, 1));
  ASSERT_FALSE(drawn.isOk());
  EXPECT_NE(drawn.message().find("not a live mesh"), std::string::npos) << drawn.message();

  // The freed slot is reused under a new handle; the old one stays invalid.
  auto c = createBox(*r, box);
  ASSERT_TRUE(c.isOk());
  EXPECT_NE(c->id, a->id);
  EXPECT_EQ(r->meshCount(), 2u);
  item.mesh = *a;
  EXPECT_FALSE(r->drawFrame(frontCamera(), std::span<const DrawItem>(&item, 1)).isOk());
  EXPECT_FALSE(r->updateMesh(*a, MeshUpdate{}).isOk());
  // The survivors still draw.
  const Blob seen = blob(drawOne(*r, frontCamera(), *c));
  EXPECT_GT(seen.count, 100);
  EXPECT_GT(blob(drawOne(*r, frontCamera(), *b)).count, 100);
}

TEST(MeshDestroy, CreateAndDestroyPerFrameDoesNotRunOutOfMeshes) {
  // What `render --cpu-skinning --frames` does per frame: more cycles than the 4096 meshes a
  // renderer may hold at once.
  auto r = makeRenderer(1);
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->resize(8, 8).isOk());
  Box box = makeBox({0, 0, 0}, kHalf);
  for (int i = 0; i < 4200; ++i) {
    auto m = createBox(*r, box);
    ASSERT_TRUE(m.isOk()) << "cycle " << i << ": " << m.status().message();
    ASSERT_TRUE(r->destroyMesh(*m).isOk()) << "cycle " << i;
  }
  EXPECT_EQ(r->meshCount(), 0u);
}

// --- readbackDepth -----------------------------------------------------------------------------

void checkDepth(int msaa) {
  auto r = makeRenderer(msaa);
  ASSERT_TRUE(r);
  Box box = makeBox({0, 0, 0}, kHalf);
  auto mesh = createBox(*r, box);
  ASSERT_TRUE(mesh.isOk());
  FrameDesc f = frontCamera();
  EXPECT_FALSE(r->readbackDepth().isOk());  // nothing rendered with depth yet
  f.readback_depth = true;
  const Rgba8Image img = drawOne(*r, f, *mesh);
  auto depth = r->readbackDepth();
  ASSERT_TRUE(depth.isOk()) << depth.status().message();
  ASSERT_EQ(depth->width, kSize);
  ASSERT_EQ(depth->height, kSize);
  ASSERT_EQ(depth->depth.size(), static_cast<size_t>(kSize * kSize));
  // The front face (z = +0.5, facing the camera at z = 5) fills the centre; corners are empty.
  const float front = windowDepth(f, glm::vec3(0.0f, 0.0f, kHalf));
  EXPECT_NEAR(depth->at(kSize / 2, kSize / 2), front, kDepthTolerance);
  EXPECT_EQ(depth->at(0, 0), 1.0f);
  EXPECT_EQ(depth->at(kSize - 1, kSize - 1), 1.0f);
  // Depth and colour agree on coverage: every pixel with depth < 1 is off the background, and
  // the front face's depth is the same all over it (a plane facing the camera).
  int covered = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const float d = depth->at(x, y);
      ASSERT_GE(d, 0.0f);
      ASSERT_LE(d, 1.0f);
      if (d < 1.0f) {
        ++covered;
        const std::uint8_t* p = &img.pixels[static_cast<size_t>((y * kSize + x) * 4)];
        EXPECT_GT(p[0] + p[1] + 255 - p[2], 24) << "pixel " << x << ", " << y;
      }
    }
  }
  EXPECT_GT(covered, 100);
  EXPECT_NEAR(depth->at(kSize / 2 - 5, kSize / 2 + 5), front, kDepthTolerance);
  // Moving the box 1 m closer lowers the depth as the projection says.
  std::vector<glm::vec3> closer = box.positions;
  for (glm::vec3& p : closer) p.z += 1.0f;
  MeshUpdate u;
  u.positions = closer;
  ASSERT_TRUE(r->updateMesh(*mesh, u).isOk());
  drawOne(*r, f, *mesh);
  auto near_depth = r->readbackDepth();
  ASSERT_TRUE(near_depth.isOk());
  EXPECT_NEAR(near_depth->at(kSize / 2, kSize / 2), windowDepth(f, glm::vec3(0.0f, 0.0f, kHalf + 1.0f)),
              kDepthTolerance);
  // A frame without readback_depth leaves the last depth image; a resize drops it.
  f.readback_depth = false;
  drawOne(*r, f, *mesh);
  EXPECT_TRUE(r->readbackDepth().isOk());
  ASSERT_TRUE(r->resize(kSize / 2, kSize / 2).isOk());
  EXPECT_FALSE(r->readbackDepth().isOk());
  f.readback_depth = true;
  drawOne(*r, f, *mesh);
  auto small = r->readbackDepth();
  ASSERT_TRUE(small.isOk());
  EXPECT_EQ(small->width, kSize / 2);
  EXPECT_EQ(small->depth.size(), static_cast<size_t>(kSize * kSize / 4));
}

TEST(DepthReadback, SingleSample) { checkDepth(1); }
TEST(DepthReadback, FourTimesMsaaGivesSampleZero) { checkDepth(4); }

TEST(DepthReadback, DepthFramesMatchColourFramesPixelForPixel) {
  // The depth-resolving pass at 4x has its own pipelines: the image must not change.
  auto r = makeRenderer(4);
  ASSERT_TRUE(r);
  Box box = makeBox({0, 0, 0}, kHalf);
  auto mesh = createBox(*r, box);
  ASSERT_TRUE(mesh.isOk());
  FrameDesc f = frontCamera();
  f.ground = true;
  f.ground_height_m = -kHalf;
  DrawItem item;
  item.mesh = *mesh;
  item.wireframe = true;
  LineStrip ring;
  ring.points = {{-1, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, -1}};
  ASSERT_TRUE(r->setLines(std::span<const LineStrip>(&ring, 1)).isOk());
  ASSERT_TRUE(r->drawFrame(f, std::span<const DrawItem>(&item, 1)).isOk());
  auto plain = r->readback();
  f.readback_depth = true;
  ASSERT_TRUE(r->drawFrame(f, std::span<const DrawItem>(&item, 1)).isOk());
  auto with_depth = r->readback();
  ASSERT_TRUE(plain.isOk() && with_depth.isOk());
  EXPECT_EQ(plain->pixels, with_depth->pixels);
}

// --- synchronisation ---------------------------------------------------------------------------

TEST(MeshUpdate, ValidationLayerReportsNothingForUpdatesDestroysAndDepth) {
  for (int msaa : {1, 4}) {
    RendererDesc desc;
    desc.width = 64;
    desc.height = 48;
    desc.msaa_samples = msaa;
    desc.validation = true;
    auto created = Renderer::create(desc);
    if (!created && created.status().message().find("VK_LAYER_KHRONOS_validation") != std::string::npos) {
      GTEST_SKIP() << created.status().message();
    }
    ASSERT_TRUE(created.isOk()) << created.status().message();
    Renderer& r = **created;
    ASSERT_TRUE(r.validationActive());
    Box box = makeBox({0, 0, 0}, kHalf);
    auto a = createBox(r, box);
    auto b = createBox(r, box);
    ASSERT_TRUE(a.isOk() && b.isOk());
    FrameDesc f = frontCamera();
    f.ground = true;
    f.ground_height_m = -kHalf;
    std::vector<glm::vec3> moved = box.positions;
    std::vector<glm::vec4> colours(box.positions.size(), glm::vec4(0.2f, 0.8f, 0.3f, 1.0f));
    for (int frame = 0; frame < 4; ++frame) {
      for (glm::vec3& p : moved) p.x += 0.05f;
      MeshUpdate u;
      u.positions = moved;
      if (frame == 1) u.colors = colours;
      ASSERT_TRUE(r.updateMesh(*a, u).isOk());
      f.readback_depth = frame % 2 == 0;
      DrawItem items[2];
      items[0].mesh = *a;
      items[1].mesh = *b;
      items[1].model = glm::translate(glm::mat4(1.0f), glm::vec3(-1.2f, 0, 0));
      items[1].wireframe = true;
      ASSERT_TRUE(r.drawFrame(f, items).isOk());
      ASSERT_TRUE(r.readback().isOk());
    }
    ASSERT_TRUE(r.readbackDepth().isOk());
    ASSERT_TRUE(r.destroyMesh(*b).isOk());
    auto c = createBox(r, box);
    ASSERT_TRUE(c.isOk());
    DrawItem item;
    item.mesh = *c;
    f.readback_depth = true;
    ASSERT_TRUE(r.drawFrame(f, std::span<const DrawItem>(&item, 1)).isOk());
    ASSERT_TRUE(r.destroyMesh(*a).isOk());
    ASSERT_TRUE(r.destroyMesh(*c).isOk());
    const std::vector<std::string> messages = r.validationMessages();
    EXPECT_TRUE(messages.empty()) << "msaa " << msaa << ": " << messages.size()
                                  << " validation messages, first: " << messages.front();
  }
}

}  // namespace
}  // namespace figurine::engine
