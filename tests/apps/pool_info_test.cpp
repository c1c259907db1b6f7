// figurine pool-info on the committed default pools: the JSON keys of issue 4, ranges that
// match the ANSUR II coverage, and the failing runs (exit 2, one line, nothing on stdout).
#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "run_cli.hpp"

namespace figurine::test {
namespace {

std::string poolPath(const std::string& sex) {
  return (std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets" / "pools" / (sex + ".glb")).string();
}

TEST(PoolInfo, JsonHasTheDocumentedKeys) {
  for (const std::string sex : {"female", "male"}) {
    CliResult r = runFigurine({"pool-info", poolPath(sex), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    std::set<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"sex", "members", "vertices", "triangles", "bones", "planes"}));
    EXPECT_EQ(j["sex"], sex);
    EXPECT_EQ(j["members"], nlohmann::json({"thin", "average", "thick"}));
    EXPECT_GE(j["vertices"].get<int>(), 15000);
    EXPECT_GT(j["triangles"].get<int>(), j["vertices"].get<int>());
    EXPECT_EQ(j["bones"].size(), 24u);
    std::set<std::string> carried;
    for (const auto& p : j["planes"]) {
      std::set<std::string> pk;
      for (auto it = p.begin(); it != p.end(); ++it) pk.insert(it.key());
      EXPECT_EQ(pk, (std::set<std::string>{"name", "bone", "cut", "measurements"}));
      EXPECT_GE(p["cut"].get<double>(), 0.0);
      EXPECT_LE(p["cut"].get<double>(), 1.0);
      for (const auto& m : p["measurements"]) {
        EXPECT_LT(m["min_cm"].get<double>(), m["max_cm"].get<double>()) << m["name"];
        EXPECT_FALSE(m.contains("fixed")) << m["name"] << ": every default-pool measurement has a range";
        carried.insert(m["name"]);
      }
    }
    for (const char* g : {"neck_girth", "shoulder_girth", "chest_girth", "waist_girth", "hip_girth",
                          "upper_arm_girth", "forearm_girth", "wrist_girth", "thigh_girth",
                          "lower_thigh_girth", "calf_girth", "ankle_girth", "head_girth"})
      EXPECT_TRUE(carried.count(g)) << g;
  }
}

TEST(PoolInfo, WaistRangeCoversTheSurvey) {
  // ANSUR II training split, women: waist circumference 2nd/98th percentile 67.9 / 109.0 cm.
  CliResult r = runFigurine({"pool-info", poolPath("female"), "--json"});
  ASSERT_EQ(r.exit_code, 0);
  nlohmann::json j = nlohmann::json::parse(r.out);
  bool found = false;
  for (const auto& p : j["planes"])
    for (const auto& m : p["measurements"])
      if (m["name"] == "waist_girth") {
        found = true;
        EXPECT_LE(m["min_cm"].get<double>(), 67.9);
        EXPECT_GE(m["max_cm"].get<double>(), 109.0);
      }
  EXPECT_TRUE(found);
}

TEST(PoolInfo, TextTableListsPlanesAndVerticals) {
  CliResult r = runFigurine({"pool-info", poolPath("male")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("hip_girth"), std::string::npos);
  EXPECT_NE(r.out.find("E_ul"), std::string::npos);
  EXPECT_NE(r.out.find("body_height"), std::string::npos);
}

TEST(PoolInfo, BadInputExitsTwoWithOneLine) {
  const auto dir = scratchDir("pool_info_bad");
  const std::string garbage = (dir / "garbage.glb").string();
  ASSERT_TRUE(core::writeFileAtomic(garbage, std::string("not a glb")).isOk());
  const std::vector<std::vector<std::string>> runs = {
      {"pool-info"},
      {"pool-info", (dir / "missing.glb").string()},
      {"pool-info", garbage},
      {"pool-info", poolPath("female"), "--frobnicate"},
      {"pool-info", poolPath("female"), poolPath("male")},
  };
  for (const auto& args : runs) {
    CliResult r = runFigurine(args);
    EXPECT_EQ(r.exit_code, 2) << args.back();
    EXPECT_TRUE(r.out.empty()) << args.back();
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
  }
}

TEST(PoolInfo, HelpExitsZero) {
  CliResult r = runFigurine({"pool-info", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
}

}  // namespace
}  // namespace figurine::test
