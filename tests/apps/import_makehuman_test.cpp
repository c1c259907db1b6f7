// figurine import-makehuman: a successful import (when ../shared/data/makehuman exists) that
// pool-info can read, and failing runs (exit 2, one line, nothing on stdout, no output file).
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace figurine::test {
namespace {

namespace fs = std::filesystem;

fs::path makehumanDir() {
  const char* env = std::getenv("FIGURINE_SHARED_DATA");
  return (env && *env ? fs::path(env) : fs::path(FIGURINE_SHARED_DATA)) / "makehuman";
}

TEST(ImportMakehuman, WritesAPoolThatPoolInfoReads) {
  if (!fs::exists(makehumanDir() / "data" / "3dobjs" / "base.obj"))
    GTEST_SKIP() << "MakeHuman assets not found at " << makehumanDir();
  const fs::path out = scratchDir("import_mh") / "mh.glb";
  CliResult r = runFigurine({"import-makehuman", makehumanDir().string(), "--sex", "male", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  CliResult info = runFigurine({"pool-info", out.string(), "--json"});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("\"male\""), std::string::npos);
  // MakeHuman's universal weight targets do not move the head (checked in the data: the thick
  // target moves no vertex there) and it has no head measure target, so head_girth has no range
  // and pool-info says so; the hand and the trunk have one.
  const nlohmann::json j = nlohmann::json::parse(info.out);
  std::map<std::string, bool> fixed;
  for (const auto& p : j["planes"])
    for (const auto& m : p["measurements"]) {
      const bool f = m.value("fixed", false);
      EXPECT_EQ(f, m["max_cm"].get<double>() - m["min_cm"].get<double>() < 0.05) << m["name"];
      fixed[m["name"].get<std::string>()] = f;
    }
  EXPECT_TRUE(fixed.at("head_girth"));
  for (const char* g : {"waist_girth", "hip_girth", "hand_girth", "neck_girth", "wrist_girth"})
    EXPECT_FALSE(fixed.at(g)) << g;
  CliResult text = runFigurine({"pool-info", out.string()});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("no range (no member changes it"), std::string::npos);
  EXPECT_NE(text.out.find("head_girth (head)"), std::string::npos);
}

TEST(ImportMakehuman, BadInputExitsTwoWithoutOutput) {
  const fs::path dir = scratchDir("import_mh_bad");
  const fs::path out = dir / "never.glb";
  const std::vector<std::vector<std::string>> runs = {
      {"import-makehuman"},
      {"import-makehuman", (dir / "nothing").string(), "--sex", "female", "--out", out.string()},
      {"import-makehuman", makehumanDir().string(), "--out", out.string()},
      {"import-makehuman", makehumanDir().string(), "--sex", "robot", "--out", out.string()},
      {"import-makehuman", makehumanDir().string(), "--sex", "female"},
      {"import-makehuman", dir.string(), "--sex", "female", "--out", out.string()},
  };
  for (const auto& args : runs) {
    CliResult r = runFigurine(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty());
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
}  // namespace figurine::test
