// The pool file (.glb): round trip, the committed default pools are exactly what the generator
// makes (regeneration test), Khronos validator with 0 errors, and rejection of malformed files.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../common/committed_pool.hpp"
#include "avatar/pool.hpp"
#include "avatar/pool_generator.hpp"
#include "core/file_io.hpp"
#include "core/gltf.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;

fs::path sourceDir() { return FIGURINE_SOURCE_DIR; }
fs::path scratch(const std::string& name) {
  fs::path d = fs::path(FIGURINE_BINARY_DIR) / "test_scratch" / "pool_io";
  fs::create_directories(d);
  return d / name;
}

const Pool& committed(Sex sex) { return testing_util::committedPool(sex); }

const Pool& generated(Sex sex) {
  static std::map<Sex, Pool> cache;
  auto it = cache.find(sex);
  if (it == cache.end()) {
    PoolGeneratorOptions o;
    o.sex = sex;
    core::Result<Pool> p = generateDefaultPool(o);
    EXPECT_TRUE(p.isOk()) << p.status().message();
    it = cache.emplace(sex, p.isOk() ? std::move(p).value() : Pool{}).first;
  }
  return it->second;
}

TEST(PoolFile, RoundTripKeepsEverything) {
  const Pool& p = committed(Sex::kFemale);
  const fs::path f = scratch("roundtrip.glb");
  ASSERT_TRUE(savePool(p, f).isOk());
  core::Result<Pool> q = loadPool(f);
  ASSERT_TRUE(q.isOk()) << q.status().message();
  EXPECT_EQ(q->sex, p.sex);
  ASSERT_EQ(q->members.size(), p.members.size());
  for (std::size_t m = 0; m < p.members.size(); ++m) {
    EXPECT_EQ(q->members[m].name, p.members[m].name);
    double worst = 0;
    for (std::size_t v = 0; v < p.mesh.vertexCount(); ++v)
      worst = std::max(worst, double(glm::length(q->members[m].positions[v] - p.members[m].positions[v])));
    EXPECT_LT(worst, 1e-6) << p.members[m].name;
  }
  EXPECT_EQ(q->mesh.indices, p.mesh.indices);
  EXPECT_EQ(q->vertex_area, p.vertex_area);
  ASSERT_EQ(q->planes.size(), p.planes.size());
  for (std::size_t i = 0; i < p.planes.size(); ++i) {
    EXPECT_EQ(q->planes[i].name, p.planes[i].name);
    EXPECT_EQ(q->planes[i].near, p.planes[i].near);
    EXPECT_EQ(q->planes[i].bone, p.planes[i].bone);
    EXPECT_FLOAT_EQ(q->planes[i].cut, p.planes[i].cut);
    EXPECT_EQ(q->planes[i].measurements.size(), p.planes[i].measurements.size());
  }
  EXPECT_EQ(q->areas.size(), p.areas.size());
  EXPECT_EQ(q->landmarks.size(), p.landmarks.size());
  EXPECT_EQ(q->vertical.size(), p.vertical.size());
  ASSERT_EQ(q->skeleton.bones.size(), p.skeleton.bones.size());
  for (std::size_t b = 0; b < p.skeleton.bones.size(); ++b) {
    EXPECT_EQ(q->skeleton.bones[b].name, p.skeleton.bones[b].name);
    EXPECT_EQ(q->skeleton.bones[b].parent, p.skeleton.bones[b].parent);
  }
}

class CommittedPool : public ::testing::TestWithParam<Sex> {};

TEST_P(CommittedPool, RegenerationReproducesTheCommittedFile) {
  const fs::path f = sourceDir() / "assets" / "pools" / (std::string(sexName(GetParam())) + ".glb");
  core::Result<std::vector<std::uint8_t>> committed = core::readFileBytes(f);
  ASSERT_TRUE(committed.isOk()) << committed.status().message();
  core::Result<std::vector<std::uint8_t>> now = encodePool(generated(GetParam()));
  ASSERT_TRUE(now.isOk()) << now.status().message();
  EXPECT_EQ(committed->size(), now->size());
  EXPECT_TRUE(*committed == *now)
      << f << " differs from the generator's output: regenerate it (see assets/README.md)";
  EXPECT_LT(committed->size(), 4u << 20) << "a pool should stay a few MB";
}

TEST_P(CommittedPool, LoadsAndValidates) {
  const fs::path f = sourceDir() / "assets" / "pools" / (std::string(sexName(GetParam())) + ".glb");
  core::Result<Pool> p = loadPool(f);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_EQ(p->sex, GetParam());
  EXPECT_EQ(p->members.size(), 3u);
}

TEST_P(CommittedPool, KhronosValidatorReportsNoErrors) {
  const fs::path tool = sourceDir() / "tools" / "node" / "validate_gltf.js";
  if (!fs::exists(sourceDir() / "tools" / "node" / "node_modules"))
    GTEST_SKIP() << "tools/node/node_modules missing: run the README set-up (npm install) to validate";
  if (std::system("node --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "node is not installed";
  const fs::path f = sourceDir() / "assets" / "pools" / (std::string(sexName(GetParam())) + ".glb");
  const std::string cmd = "node '" + tool.string() + "' '" + f.string() + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int rc = pclose(pipe);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("\"errors\":0"), std::string::npos) << out;
}

INSTANTIATE_TEST_SUITE_P(Sexes, CommittedPool, ::testing::Values(Sex::kFemale, Sex::kMale),
                         [](const auto& tp) { return std::string(sexName(tp.param)); });

// Writes `doc` and expects loadPool to fail with a message containing `needle`.
void expectRejected(const core::gltf::Document& doc, const std::string& name, const std::string& needle) {
  const fs::path f = scratch(name + ".glb");
  ASSERT_TRUE(core::gltf::save(doc, f).isOk());
  core::Result<Pool> p = loadPool(f);
  ASSERT_FALSE(p.isOk()) << name;
  EXPECT_NE(p.status().message().find(needle), std::string::npos) << name << ": " << p.status().message();
}

TEST(PoolFile, RejectsMalformedFiles) {
  EXPECT_FALSE(loadPool(scratch("does_not_exist.glb")).isOk());
  {
    const fs::path f = scratch("garbage.glb");
    ASSERT_TRUE(core::writeFileAtomic(f, std::string("glTF not really")).isOk());
    EXPECT_FALSE(loadPool(f).isOk());
  }
  const fs::path good = scratch("good.glb");
  ASSERT_TRUE(savePool(committed(Sex::kFemale), good).isOk());
  core::Result<core::gltf::Document> doc = core::gltf::load(good);
  ASSERT_TRUE(doc.isOk());
  {
    core::gltf::Document d = *doc;
    d.extras_json.clear();
    expectRejected(d, "no_extras", "not a Figurine pool");
  }
  auto edit = [&](const std::string& from, const std::string& to, const std::string& name,
                  const std::string& needle) {
    core::gltf::Document d = *doc;
    const std::size_t at = d.extras_json.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    d.extras_json.replace(at, from.size(), to);
    expectRejected(d, name, needle);
  };
  edit("\"version\":1", "\"version\":7", "version", "version must be 1");
  edit("\"sex\":\"female\"", "\"sex\":\"robot\"", "sex", "sex = 'robot'");
  edit("\"bone\":\"pelvis\"", "\"bone\":\"tail\"", "bone", "bone = 'tail' is not a bone");
  edit("\"base_member\":\"average\"", "\"base_member\":\"huge\"", "base", "base_member = 'huge'");
  edit("\"members\":[\"thin\"", "\"members\":[\"slim\"", "member", "no morph target named 'slim'");
  edit("\"near\":[", "\"near\":[99999999,", "near", "near vertex 99999999");
  {
    core::gltf::Document d = *doc;
    d.meshes[0].targets.pop_back();
    d.meshes[0].default_weights.pop_back();
    expectRejected(d, "target", "no morph target named 'thick'");
  }
}

TEST(PoolValidate, NamesTheBrokenField) {
  Pool p = committed(Sex::kMale);
  p.planes[0].cut = 1.5f;
  EXPECT_NE(p.validate().message().find("cut = 1.5"), std::string::npos);
  p = committed(Sex::kMale);
  p.vertex_area.pop_back();
  EXPECT_NE(p.validate().message().find("vertex_area"), std::string::npos);
  p = committed(Sex::kMale);
  p.members[2].positions.pop_back();
  EXPECT_NE(p.validate().message().find("'thick'"), std::string::npos);
  p = committed(Sex::kMale);
  p.areas[0].planes = {0, 1, 2};
  EXPECT_NE(p.validate().message().find("must have one or two"), std::string::npos);
  EXPECT_FALSE(Pool{}.validate().isOk());
}

}  // namespace
}  // namespace figurine::avatar
