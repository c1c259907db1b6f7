#include "core/gltf.hpp"

#include <cstdlib>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <random>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "core/file_io.hpp"

namespace figurine::core::gltf {
namespace {
namespace fs = std::filesystem;

constexpr float kTol = 1e-6f;

fs::path scratchDir() {
  fs::path dir = fs::temp_directory_path() /
                 ("figurine_gltf_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::uint8_t> tinyPng() {
  const std::uint8_t rgba[2 * 2 * 4] = {255, 0, 0, 255, 0, 255, 0, 255,
                                        0,   0, 255, 255, 255, 255, 255, 255};
  std::vector<std::uint8_t> out;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<std::uint8_t>*>(ctx);
        v->insert(v->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
      },
      &out, 2, 2, 4, rgba, 8);
  return out;
}

// A two-joint skinned quad strip (6 vertices, 4 triangles) with a morph target, a textured skin
// material, an animation and extras at every level that carries them.
Document sampleDocument(bool with_image = true) {
  Document doc;
  MeshData md;
  md.name = "strip";
  Mesh& m = md.mesh;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 2; ++col) {
      m.positions.emplace_back(0.1f * col, 0.5f * row, 0.0f);
      m.normals.emplace_back(0.0f, 0.0f, 1.0f);
      m.uvs.emplace_back(col, row * 0.5f);
      m.colors.emplace_back(0.2f * row, 0.5f, 1.0f - 0.3f * row, 1.0f);
      const float w1 = row / 2.0f;
      if (row == 0) {
        m.joints.emplace_back(0, 0, 0, 0);
        m.weights.emplace_back(1, 0, 0, 0);
      } else {
        m.joints.emplace_back(0, 1, 0, 0);
        m.weights.emplace_back(1.0f - w1, w1, 0, 0);
      }
    }
  }
  m.indices = {0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4};
  md.material = 0;
  MorphTarget t;
  t.name = "wide";
  for (size_t i = 0; i < m.positions.size(); ++i) {
    t.position_deltas.emplace_back(i % 2 ? 0.05f : -0.05f, 0.0f, 0.0f);
    t.normal_deltas.emplace_back(0.0f);
  }
  md.targets.push_back(t);
  md.default_weights = {0.25f};
  md.extras_json = R"({"planes":[{"name":"waist","height_m":0.5}]})";
  doc.meshes.push_back(md);

  Material mat;
  mat.name = "skin";
  mat.base_color = glm::vec4(0.8f, 0.6f, 0.5f, 1.0f);
  mat.roughness = 0.6f;
  mat.shading = Shading::kSkin;
  if (with_image) {
    mat.base_color_image = 0;
    doc.images.push_back({"tex", "image/png", tinyPng()});
  }
  doc.materials.push_back(mat);

  Node root;
  root.name = "root";
  root.children = {1, 3};
  root.translation = glm::vec3(0.0f, 0.1f, 0.0f);
  Node j0;
  j0.name = "hip";
  j0.parent = 0;
  j0.children = {2};
  Node j1;
  j1.name = "knee";
  j1.parent = 1;
  j1.translation = glm::vec3(0.0f, 0.5f, 0.0f);
  j1.rotation = glm::angleAxis(0.3f, glm::vec3(1, 0, 0));
  Node body;
  body.name = "body";
  body.parent = 0;
  body.mesh = 0;
  body.skin = 0;
  doc.nodes = {root, j0, j1, body};
  doc.scene_roots = {0};

  Skin skin;
  skin.name = "rig";
  skin.joints = {1, 2};
  skin.skeleton = 1;
  skin.inverse_bind = {glm::inverse(glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.1f, 0))),
                       glm::inverse(glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.6f, 0)))};
  doc.skins.push_back(skin);

  Animation anim;
  anim.name = "bend";
  AnimChannel ch;
  ch.node = 2;
  ch.path = AnimPath::kRotation;
  ch.times_s = {0.0f, 1.0f};
  ch.values = {0, 0, 0, 1, 0.2f, 0, 0, 0.9797959f};
  anim.channels.push_back(ch);
  AnimChannel w;
  w.node = 3;
  w.path = AnimPath::kWeights;
  w.interpolation = AnimInterpolation::kStep;
  w.times_s = {0.0f, 0.5f};
  w.values = {0.0f, 1.0f};
  anim.channels.push_back(w);
  doc.animations.push_back(anim);
  doc.extras_json = R"({"figurine_pool":{"version":1}})";
  return doc;
}

void expectSameDocument(const Document& a, const Document& b) {
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t i = 0; i < a.meshes.size(); ++i) {
    const Mesh& ma = a.meshes[i].mesh;
    const Mesh& mb = b.meshes[i].mesh;
    EXPECT_EQ(a.meshes[i].name, b.meshes[i].name);
    ASSERT_EQ(ma.positions.size(), mb.positions.size());
    for (size_t v = 0; v < ma.positions.size(); ++v) {
      EXPECT_NEAR(glm::distance(ma.positions[v], mb.positions[v]), 0.0f, kTol);
      EXPECT_NEAR(glm::distance(ma.normals[v], mb.normals[v]), 0.0f, kTol);
      EXPECT_NEAR(glm::distance(ma.uvs[v], mb.uvs[v]), 0.0f, kTol);
      EXPECT_NEAR(glm::distance(ma.colors[v], mb.colors[v]), 0.0f, kTol);
      EXPECT_EQ(ma.joints[v], mb.joints[v]);
      EXPECT_NEAR(glm::distance(ma.weights[v], mb.weights[v]), 0.0f, kTol);
    }
    EXPECT_EQ(ma.indices, mb.indices);
    EXPECT_EQ(a.meshes[i].material, b.meshes[i].material);
    ASSERT_EQ(a.meshes[i].targets.size(), b.meshes[i].targets.size());
    for (size_t t = 0; t < a.meshes[i].targets.size(); ++t) {
      EXPECT_EQ(a.meshes[i].targets[t].name, b.meshes[i].targets[t].name);
      ASSERT_EQ(a.meshes[i].targets[t].position_deltas.size(),
                b.meshes[i].targets[t].position_deltas.size());
      for (size_t v = 0; v < a.meshes[i].targets[t].position_deltas.size(); ++v) {
        EXPECT_NEAR(glm::distance(a.meshes[i].targets[t].position_deltas[v],
                                  b.meshes[i].targets[t].position_deltas[v]),
                    0.0f, kTol);
      }
      EXPECT_EQ(a.meshes[i].targets[t].normal_deltas.size(),
                b.meshes[i].targets[t].normal_deltas.size());
    }
    EXPECT_EQ(a.meshes[i].default_weights, b.meshes[i].default_weights);
    EXPECT_EQ(nlohmann::json::parse(a.meshes[i].extras_json),
              nlohmann::json::parse(b.meshes[i].extras_json));
  }
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].name, b.nodes[i].name);
    EXPECT_EQ(a.nodes[i].parent, b.nodes[i].parent);
    EXPECT_EQ(a.nodes[i].children, b.nodes[i].children);
    EXPECT_EQ(a.nodes[i].mesh, b.nodes[i].mesh);
    EXPECT_EQ(a.nodes[i].skin, b.nodes[i].skin);
    EXPECT_NEAR(glm::distance(a.nodes[i].translation, b.nodes[i].translation), 0.0f, kTol);
    EXPECT_NEAR(std::abs(glm::dot(a.nodes[i].rotation, b.nodes[i].rotation)), 1.0f, kTol);
  }
  EXPECT_EQ(a.scene_roots, b.scene_roots);
  ASSERT_EQ(a.skins.size(), b.skins.size());
  for (size_t i = 0; i < a.skins.size(); ++i) {
    EXPECT_EQ(a.skins[i].joints, b.skins[i].joints);
    EXPECT_EQ(a.skins[i].skeleton, b.skins[i].skeleton);
    ASSERT_EQ(a.skins[i].inverse_bind.size(), b.skins[i].inverse_bind.size());
    for (size_t j = 0; j < a.skins[i].inverse_bind.size(); ++j) {
      for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(glm::distance(a.skins[i].inverse_bind[j][c], b.skins[i].inverse_bind[j][c]),
                    0.0f, kTol);
      }
    }
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i) {
    EXPECT_EQ(a.materials[i].name, b.materials[i].name);
    EXPECT_NEAR(glm::distance(a.materials[i].base_color, b.materials[i].base_color), 0.0f, kTol);
    EXPECT_EQ(a.materials[i].base_color_image, b.materials[i].base_color_image);
    EXPECT_NEAR(a.materials[i].roughness, b.materials[i].roughness, kTol);
    EXPECT_EQ(a.materials[i].shading, b.materials[i].shading);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].mime_type, b.images[i].mime_type);
    EXPECT_EQ(a.images[i].encoded, b.images[i].encoded);
  }
  ASSERT_EQ(a.animations.size(), b.animations.size());
  for (size_t i = 0; i < a.animations.size(); ++i) {
    ASSERT_EQ(a.animations[i].channels.size(), b.animations[i].channels.size());
    for (size_t c = 0; c < a.animations[i].channels.size(); ++c) {
      const AnimChannel& ca = a.animations[i].channels[c];
      const AnimChannel& cb = b.animations[i].channels[c];
      EXPECT_EQ(ca.node, cb.node);
      EXPECT_EQ(ca.path, cb.path);
      EXPECT_EQ(ca.interpolation, cb.interpolation);
      EXPECT_EQ(ca.times_s, cb.times_s);
      EXPECT_EQ(ca.values, cb.values);
    }
  }
  EXPECT_EQ(nlohmann::json::parse(a.extras_json), nlohmann::json::parse(b.extras_json));
}

TEST(Gltf, RoundTripsGlbAndGltf) {
  const fs::path dir = scratchDir();
  const Document doc = sampleDocument();
  for (const char* name : {"a.glb", "a.gltf"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(save(doc, dir / name).isOk());
    auto back = load(dir / name);
    ASSERT_TRUE(back.isOk()) << back.status().message();
    expectSameDocument(doc, *back);
    EXPECT_TRUE(back->warnings.empty());
    // Saving what was loaded gives the same bytes (stable output).
    ASSERT_TRUE(save(*back, dir / (std::string("b") + name)).isOk());
    EXPECT_EQ(*readFileBytes(dir / name), *readFileBytes(dir / (std::string("b") + name)));
  }
}

TEST(Gltf, SavedFilesPassTheKhronosValidator) {
  const fs::path node_modules = fs::path(FIGURINE_SOURCE_DIR) / "tools/node/node_modules/gltf-validator";
  if (std::system("node --version >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "node is not installed: cannot run the Khronos glTF validator";
  }
  if (!fs::exists(node_modules)) {
    GTEST_SKIP() << node_modules << " is missing (run tools/dev.sh build to install it)";
  }
  const fs::path dir = scratchDir();
  for (const char* name : {"v.glb", "v.gltf"}) {
    ASSERT_TRUE(save(sampleDocument(), dir / name).isOk());
    const std::string cmd = "node " + (fs::path(FIGURINE_SOURCE_DIR) / "tools/node/validate_gltf.js").string() +
                            " " + (dir / name).string() + " > " + (dir / "report.txt").string();
    const int rc = std::system(cmd.c_str());
    EXPECT_EQ(rc, 0) << name << ": " << readFileText(dir / "report.txt").value();
    const std::string report = readFileText(dir / "report.txt").value();
    EXPECT_NE(report.find("\"errors\":0"), std::string::npos) << report;
  }
}

TEST(Gltf, WorldMatrixAppliesTheParentChain) {
  const Document doc = sampleDocument();
  const glm::mat4 w = worldMatrix(doc, 2);
  const glm::mat4 expected = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.1f, 0)) *
                             glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.5f, 0)) *
                             glm::mat4_cast(doc.nodes[2].rotation);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(glm::distance(w[c], expected[c]), 0.0f, kTol);
  EXPECT_EQ(worldMatrix(doc, 99), glm::mat4(1.0f));
  const glm::vec4 origin = w * glm::vec4(0, 0, 0, 1);
  EXPECT_NEAR(origin.y, 0.6f, kTol);
}

TEST(Gltf, NodeMatrixIsDecomposedToTrs) {
  const std::string text = R"({"asset":{"version":"2.0"},"nodes":[{"matrix":
    [2,0,0,0, 0,0,3,0, 0,-4,0,0, 1,2,3,1]}],"scenes":[{"nodes":[0]}],"scene":0})";
  auto doc = loadFromMemory(std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_TRUE(doc.isOk()) << doc.status().message();
  const Node& n = doc->nodes[0];
  EXPECT_NEAR(glm::distance(n.translation, glm::vec3(1, 2, 3)), 0.0f, kTol);
  EXPECT_NEAR(glm::distance(n.scale, glm::vec3(2, 3, 4)), 0.0f, 1e-5f);
  const glm::vec3 y = glm::mat3_cast(n.rotation) * glm::vec3(0, 1, 0);
  EXPECT_NEAR(glm::distance(y, glm::vec3(0, 0, 1)), 0.0f, 1e-5f);
}

TEST(Gltf, SkinWithoutInverseBindMatricesGetsIdentities) {
  Document doc = sampleDocument(false);
  doc.skins[0].inverse_bind.clear();
  const fs::path dir = scratchDir();
  ASSERT_TRUE(save(doc, dir / "s.glb").isOk());
  auto back = load(dir / "s.glb");
  ASSERT_TRUE(back.isOk()) << back.status().message();
  ASSERT_EQ(back->skins[0].inverse_bind.size(), 2u);
  EXPECT_EQ(back->skins[0].inverse_bind[1], glm::mat4(1.0f));
}

// --- rejection ---------------------------------------------------------------------------------

TEST(Gltf, MissingFileIsNotFound) {
  auto r = load(scratchDir() / "nope.glb");
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("nope.glb"), std::string::npos);
}

TEST(Gltf, NonGltfIsAParseError) {
  const std::string text = "solid cube\nfacet normal 0 0 1\n";
  auto r = loadFromMemory(std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kParseError);
  EXPECT_NE(r.status().message().find("not glTF"), std::string::npos);
  EXPECT_FALSE(loadFromMemory({}).isOk());
  const std::string json_text = R"({"hello": 1})";
  EXPECT_FALSE(loadFromMemory(std::vector<std::uint8_t>(json_text.begin(), json_text.end())).isOk());
}

TEST(Gltf, TruncatedGlbIsRejected) {
  const fs::path dir = scratchDir();
  ASSERT_TRUE(save(sampleDocument(), dir / "t.glb").isOk());
  std::vector<std::uint8_t> bytes = *readFileBytes(dir / "t.glb");
  for (size_t keep : {size_t{3}, size_t{12}, size_t{20}, bytes.size() / 2, bytes.size() - 4}) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(keep));
    auto r = loadFromMemory(cut);
    EXPECT_FALSE(r.isOk()) << "kept " << keep << " bytes";
  }
}

// A minimal JSON glTF with one triangle whose buffer is given as a data URI of `byte_length`
// bytes; `accessor` and `indices` are spliced in so each test breaks one rule.
std::vector<std::uint8_t> triangleGltf(const std::string& pos_accessor, const std::string& indices,
                                       int buffer_bytes = 48) {
  // 36 bytes of positions (3 x vec3), 6 bytes of ushort indices, 6 bytes padding.
  std::string b64;
  {
    std::vector<std::uint8_t> raw(static_cast<size_t>(buffer_bytes), 0);
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::memcpy(raw.data(), pos, std::min<size_t>(36, raw.size()));
    const std::uint16_t idx[3] = {0, 1, 2};
    if (raw.size() >= 42) std::memcpy(raw.data() + 36, idx, 6);
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < raw.size(); i += 3) {
      const unsigned v = (raw[i] << 16) | ((i + 1 < raw.size() ? raw[i + 1] : 0) << 8) |
                         (i + 2 < raw.size() ? raw[i + 2] : 0);
      b64 += k[(v >> 18) & 63];
      b64 += k[(v >> 12) & 63];
      b64 += i + 1 < raw.size() ? k[(v >> 6) & 63] : '=';
      b64 += i + 2 < raw.size() ? k[v & 63] : '=';
    }
  }
  const std::string text =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":)" + std::to_string(buffer_bytes) +
      R"(,"uri":"data:application/octet-stream;base64,)" + b64 +
      R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},
        {"buffer":0,"byteOffset":36,"byteLength":6}],
      "accessors":[)" + pos_accessor + "," + indices + R"(],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
      "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  return std::vector<std::uint8_t>(text.begin(), text.end());
}

const std::string kGoodPos =
    R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})";
const std::string kGoodIdx = R"({"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"})";

TEST(Gltf, HandWrittenTriangleLoads) {
  auto r = loadFromMemory(triangleGltf(kGoodPos, kGoodIdx));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  ASSERT_EQ(r->meshes.size(), 1u);
  EXPECT_EQ(r->meshes[0].mesh.indices, (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(r->meshes[0].mesh.positions[1], glm::vec3(1, 0, 0));
}

TEST(Gltf, SeveralPrimitivesAreSplitIntoMeshesWithChildNodes) {
  std::vector<std::uint8_t> bytes = triangleGltf(kGoodPos, kGoodIdx);
  std::string text(bytes.begin(), bytes.end());
  const std::string one = R"({"attributes":{"POSITION":0},"indices":1})";
  text.replace(text.find(one), one.size(), one + "," + one);
  text.replace(text.find(R"("meshes":[{)"), 11, R"("meshes":[{"name":"body",)");
  text.replace(text.find(R"("nodes":[{"mesh":0}])"), 20, R"("nodes":[{"name":"n","mesh":0,"translation":[1,0,0]}])");
  auto r = loadFromMemory(std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  ASSERT_EQ(r->meshes.size(), 2u);
  EXPECT_EQ(r->meshes[0].name, "body");
  EXPECT_EQ(r->meshes[1].name, "body#1");
  ASSERT_EQ(r->nodes.size(), 2u);
  EXPECT_EQ(r->nodes[0].mesh, 0);
  EXPECT_EQ(r->nodes[1].mesh, 1);
  EXPECT_EQ(r->nodes[1].parent, 0);
  EXPECT_EQ(r->nodes[0].children, std::vector<int>{1});
  // The child draws where its parent does.
  EXPECT_EQ(worldMatrix(*r, 1), worldMatrix(*r, 0));
  EXPECT_FALSE(r->warnings.empty());
}

TEST(Gltf, AccessorBeyondItsBufferViewIsRejected) {
  const std::string pos =
      R"({"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})";
  auto r = loadFromMemory(triangleGltf(pos, kGoodIdx));
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("accessor 0"), std::string::npos) << r.status().message();
}

TEST(Gltf, IndexOutOfRangeIsRejected) {
  // The index view covers 0,1,2 but count 3 with byteOffset 2 reads 1,2 and padding... so use an
  // accessor on the positions' view reinterpreted as indices: values far above the vertex count.
  const std::string idx = R"({"bufferView":0,"byteOffset":12,"componentType":5125,"count":3,"type":"SCALAR"})";
  auto r = loadFromMemory(triangleGltf(kGoodPos, idx));
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("not below the vertex count"), std::string::npos)
      << r.status().message();
}

TEST(Gltf, AccessorIndexOutOfRangeIsRejected) {
  std::vector<std::uint8_t> bytes = triangleGltf(kGoodPos, kGoodIdx);
  std::string text(bytes.begin(), bytes.end());
  text.replace(text.find("\"indices\":1"), 11, "\"indices\":7");
  auto r = loadFromMemory(std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_FALSE(r.isOk());
}

TEST(Gltf, ShortBufferIsRejected) {
  // The buffer declares 48 bytes but the views need 42: fine; with 30 bytes they exceed it.
  auto r = loadFromMemory(triangleGltf(kGoodPos, kGoodIdx, 30));
  EXPECT_FALSE(r.isOk());
}

TEST(Gltf, NonTriangleModeIsUnsupported) {
  std::vector<std::uint8_t> bytes = triangleGltf(kGoodPos, kGoodIdx);
  std::string text(bytes.begin(), bytes.end());
  text.replace(text.find("\"indices\":1}"), 12, "\"indices\":1,\"mode\":1}");
  auto r = loadFromMemory(std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupported);
}

TEST(Gltf, SaveRejectsInconsistentDocumentsAndWritesNothing) {
  const fs::path dir = scratchDir();
  Document bad = sampleDocument(false);
  bad.meshes[0].mesh.indices.push_back(99);
  bad.meshes[0].mesh.indices.push_back(0);
  bad.meshes[0].mesh.indices.push_back(1);
  Status s = save(bad, dir / "bad.glb");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(dir / "bad.glb"));

  Document bad_target = sampleDocument(false);
  bad_target.meshes[0].targets[0].position_deltas.pop_back();
  EXPECT_FALSE(save(bad_target, dir / "bad.glb").isOk());
  Document bad_skin = sampleDocument(false);
  bad_skin.skins[0].joints.push_back(42);
  EXPECT_FALSE(save(bad_skin, dir / "bad.glb").isOk());
  Document bad_extras = sampleDocument(false);
  bad_extras.extras_json = "{not json";
  EXPECT_FALSE(save(bad_extras, dir / "bad.glb").isOk());
  EXPECT_FALSE(save(sampleDocument(false), dir / "bad.obj").isOk());
  EXPECT_FALSE(fs::exists(dir / "bad.glb"));
}

// Random byte flips and truncations of a valid .glb: load() may accept or reject, never crash
// (run under ASan+UBSan too). Fixed seed.
TEST(Gltf, CorruptedGlbNeverCrashes) {
  const fs::path dir = scratchDir();
  ASSERT_TRUE(save(sampleDocument(), dir / "f.glb").isOk());
  const std::vector<std::uint8_t> good = *readFileBytes(dir / "f.glb");
  std::mt19937 rng(20030101u);
  int rejected = 0;
  constexpr int kCases = 400;
  for (int i = 0; i < kCases; ++i) {
    std::vector<std::uint8_t> bytes = good;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int f = 0; f < flips; ++f) {
      bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    }
    if (i % 4 == 0) bytes.resize(rng() % bytes.size());
    auto r = loadFromMemory(bytes);
    if (!r.isOk()) {
      ++rejected;
      EXPECT_FALSE(r.status().message().empty());
    } else {
      for (const MeshData& m : r->meshes) EXPECT_TRUE(m.mesh.validate().isOk());
    }
  }
  EXPECT_GT(rejected, kCases / 10);  // the corruption is real: many cases must be caught
}

}  // namespace
}  // namespace figurine::core::gltf
