// figurine drape: bad input fails with exit 2, one stderr line, nothing on stdout and no file;
// a coarse drape of the skirt on the female pool's base member writes the dressed glTF and a fit
// report of the documented shape.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace {

using namespace figurine::test;

const std::string kFigurine = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";

void expectUsageError(const std::vector<std::string>& args, const std::string& fragment,
                      const std::filesystem::path& must_not_exist) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(must_not_exist));
}

TEST(DrapeCli, RejectsBadInput) {
  const auto dir = scratchDir("drape_bad");
  const auto out = dir / "dressed.glb";
  expectUsageError({"drape", kFigurine, "--out", out.string()}, "--garment", out);
  expectUsageError({"drape", kFigurine, "--garment", "tshirt", "--out", out.string()}, "NAME:SIZE", out);
  expectUsageError({"drape", kFigurine, "--garment", "kilt:38", "--out", out.string()}, "kilt", out);
  expectUsageError({"drape", kFigurine, "--garment", "tshirt:99", "--out", out.string()}, "size '99'", out);
  expectUsageError({"drape", (dir / "missing.glb").string(), "--garment", "skirt:38", "--out", out.string()},
                   "missing.glb", out);
  expectUsageError({"drape", kFigurine, "--garment", "skirt:38", "--edge-cm", "0", "--out", out.string()},
                   "edge-cm", out);
  std::ofstream(dir / "bad.json") << "{\"format\": \"figurine-garment\", \"version\": 1}";
  expectUsageError({"drape", kFigurine, "--garment", (dir / "bad.json").string() + ":38", "--out", out.string()},
                   "bad.json", out);
}

TEST(DrapeCli, SkirtOnTheFemaleFigurine) {
  const auto dir = scratchDir("drape_skirt");
  const auto out = dir / "dressed.glb";
  const auto rep = dir / "fit.json";
  const CliResult r = runFigurine({"drape", kFigurine, "--garment", "skirt:38", "--edge-cm", "5",
                                   "--out", out.string(), "--report", rep.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("frames"), std::string::npos);  // the progress bar
  ASSERT_TRUE(std::filesystem::exists(out));
  std::ifstream f(rep);
  std::stringstream ss;
  ss << f.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(ss.str());
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["garment"], "skirt");
  EXPECT_EQ(j[0]["size"], "38");
  ASSERT_TRUE(j[0]["regions"].is_array());
  EXPECT_FALSE(j[0]["regions"].empty());
  for (const auto& reg : j[0]["regions"]) {
    for (const char* k : {"region", "garment_girth_cm", "body_girth_cm", "ease_cm", "max_strain", "verdict"})
      EXPECT_TRUE(reg.contains(k)) << k;
    const std::string v = reg["verdict"];
    EXPECT_TRUE(v == "too_tight" || v == "fits" || v == "loose") << v;
  }
  EXPECT_TRUE(j[0].contains("max_penetration_mm"));
}

}  // namespace
