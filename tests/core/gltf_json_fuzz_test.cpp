// Structure-aware fuzzing of the glTF loader: the JSON chunk of real .glb files (the committed
// render test assets: a skinned, morphing mannequin and a draped cloth) is mutated the way a
// damaged or hand-edited file would be (tests/common/json_mutator.hpp), the .glb is re-assembled
// with consistent chunk lengths so the mutation reaches the semantic checks, and load must either
// reject the file with a message or return a document whose every index and size is consistent.
// The same for .gltf text with an embedded base64 buffer. Runs under ASan+UBSan too. Fixed seeds.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../common/json_mutator.hpp"
#include "core/file_io.hpp"
#include "core/gltf.hpp"

namespace figurine::core::gltf {
namespace {
namespace fs = std::filesystem;

#if defined(__SANITIZE_ADDRESS__)
constexpr int kCasesPerFile = 500;
#else
constexpr int kCasesPerFile = 1500;
#endif

std::uint32_t readU32(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void putU32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  const std::size_t at = b.size();
  b.resize(at + 4);
  std::memcpy(b.data() + at, &v, 4);
}

struct Glb {
  std::string json;
  std::vector<std::uint8_t> bin;
};

Glb splitGlb(const std::vector<std::uint8_t>& bytes) {
  Glb g;
  const std::uint32_t json_len = readU32(bytes, 12);
  g.json.assign(reinterpret_cast<const char*>(bytes.data() + 20), json_len);
  const std::size_t bin_at = 20 + json_len;
  if (bin_at + 8 <= bytes.size()) {
    const std::uint32_t bin_len = readU32(bytes, bin_at);
    g.bin.assign(bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8),
                 bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + bin_len));
  }
  return g;
}

std::vector<std::uint8_t> joinGlb(std::string json, const std::vector<std::uint8_t>& bin) {
  while (json.size() % 4 != 0) json.push_back(' ');
  std::vector<std::uint8_t> out;
  putU32(out, 0x46546C67u);  // "glTF"
  putU32(out, 2u);
  putU32(out, static_cast<std::uint32_t>(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size())));
  putU32(out, static_cast<std::uint32_t>(json.size()));
  putU32(out, 0x4E4F534Au);  // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  if (!bin.empty()) {
    putU32(out, static_cast<std::uint32_t>(bin.size()));
    putU32(out, 0x004E4942u);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

// Every cross-reference of an accepted document is in range and every per-vertex array matches
// the vertex count: what the renderer, the pool reader and the animation importer rely on.
void expectConsistent(const Document& d, const std::string& label) {
  const int nodes = static_cast<int>(d.nodes.size());
  for (int root : d.scene_roots) ASSERT_TRUE(root >= 0 && root < nodes) << label;
  for (const Node& n : d.nodes) {
    ASSERT_TRUE(n.parent >= -1 && n.parent < nodes) << label;
    for (int c : n.children) ASSERT_TRUE(c >= 0 && c < nodes) << label;
    ASSERT_TRUE(n.mesh >= -1 && n.mesh < static_cast<int>(d.meshes.size())) << label;
    ASSERT_TRUE(n.skin >= -1 && n.skin < static_cast<int>(d.skins.size())) << label;
  }
  for (const MeshData& m : d.meshes) {
    ASSERT_TRUE(m.mesh.validate().isOk()) << label << ": " << m.mesh.validate().message();
    ASSERT_TRUE(m.material >= -1 && m.material < static_cast<int>(d.materials.size())) << label;
    for (const MorphTarget& t : m.targets) {
      ASSERT_EQ(t.position_deltas.size(), m.mesh.positions.size()) << label;
      ASSERT_TRUE(t.normal_deltas.empty() || t.normal_deltas.size() == m.mesh.positions.size()) << label;
    }
    ASSERT_TRUE(m.default_weights.empty() || m.default_weights.size() == m.targets.size()) << label;
  }
  for (const Material& mat : d.materials)
    ASSERT_TRUE(mat.base_color_image >= -1 && mat.base_color_image < static_cast<int>(d.images.size()))
        << label;
  for (const Skin& s : d.skins) {
    for (int j : s.joints) ASSERT_TRUE(j >= 0 && j < nodes) << label;
    ASSERT_EQ(s.inverse_bind.size(), s.joints.size()) << label;
    ASSERT_TRUE(s.skeleton >= -1 && s.skeleton < nodes) << label;
  }
  for (const Animation& a : d.animations) {
    for (const AnimChannel& c : a.channels) {
      ASSERT_TRUE(c.node >= 0 && c.node < nodes) << label;
      for (std::size_t k = 1; k < c.times_s.size(); ++k) ASSERT_LT(c.times_s[k - 1], c.times_s[k]) << label;
      if (c.times_s.empty()) continue;
      ASSERT_EQ(c.values.size() % c.times_s.size(), 0u) << label;
    }
  }
}

struct Tally {
  int accepted = 0;
  int rejected = 0;
};

void fuzzGlb(const fs::path& file, std::uint32_t seed, Tally& tally) {
  const Result<std::vector<std::uint8_t>> bytes = readFileBytes(file);
  ASSERT_TRUE(bytes.isOk()) << bytes.status().message();
  const Glb glb = splitGlb(*bytes);
  ASSERT_FALSE(glb.json.empty());
  // The re-assembled unmutated file loads: the harness itself is sound.
  ASSERT_TRUE(loadFromMemory(joinGlb(glb.json, glb.bin)).isOk());
  testing_util::JsonMutator mutator(seed);
  for (int i = 0; i < kCasesPerFile; ++i) {
    const std::string json = mutator.mutate(glb.json);
    const Result<Document> doc = loadFromMemory(joinGlb(json, glb.bin));
    if (!doc.isOk()) {
      ++tally.rejected;
      ASSERT_FALSE(doc.status().message().empty());
      continue;
    }
    ++tally.accepted;
    expectConsistent(*doc, file.filename().string() + " case " + std::to_string(i));
    if (::testing::Test::HasFatalFailure()) {
      ADD_FAILURE() << "mutated JSON was:\n" << json.substr(0, 4000);
      return;
    }
  }
}

TEST(GltfFuzz, MutatedGlbJsonIsRejectedOrConsistent) {
  const fs::path data = fs::path(FIGURINE_SOURCE_DIR) / "tests" / "data" / "render";
  Tally tally;
  fuzzGlb(data / "mannequin.glb", 7250u, tally);
  fuzzGlb(data / "drape.glb", 979u, tally);
  std::printf("accepted %d, rejected %d mutated .glb files\n", tally.accepted, tally.rejected);
  // Both outcomes must occur: the mutations reach the checks, and benign ones still load.
  EXPECT_GT(tally.rejected, kCasesPerFile / 5);
  EXPECT_GT(tally.accepted, kCasesPerFile / 20);
}

TEST(GltfFuzz, MutatedGltfTextIsRejectedOrConsistent) {
  const fs::path dir = fs::temp_directory_path() / ("figurine_gltf_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Result<Document> doc = load(fs::path(FIGURINE_SOURCE_DIR) / "tests" / "data" / "render" / "drape.glb");
  ASSERT_TRUE(doc.isOk()) << doc.status().message();
  ASSERT_TRUE(save(*doc, dir / "drape.gltf").isOk());
  const Result<std::string> text = readFileText(dir / "drape.gltf");
  ASSERT_TRUE(text.isOk());
  fs::remove_all(dir);
  testing_util::JsonMutator mutator(2003u);
  Tally tally;
  for (int i = 0; i < kCasesPerFile / 2; ++i) {
    const std::string json = mutator.mutate(*text);
    const Result<Document> d = loadFromMemory(std::vector<std::uint8_t>(json.begin(), json.end()));
    if (!d.isOk()) {
      ++tally.rejected;
      ASSERT_FALSE(d.status().message().empty());
      continue;
    }
    ++tally.accepted;
    expectConsistent(*d, "drape.gltf case " + std::to_string(i));
    if (HasFatalFailure()) return;
  }
  std::printf("accepted %d, rejected %d mutated .gltf files\n", tally.accepted, tally.rejected);
  EXPECT_GT(tally.rejected, kCasesPerFile / 20);
  EXPECT_GT(tally.accepted, kCasesPerFile / 40);
}

}  // namespace
}  // namespace figurine::core::gltf
