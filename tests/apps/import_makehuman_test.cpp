// figurine import-makehuman: a successful import (when ../shared/data/makehuman exists) that
// pool-info can read, and failing runs (exit 2, one line, nothing on stdout, no output file).
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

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
