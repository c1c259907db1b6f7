// figurine build and figurine measure as a user runs them: the default person, the .glb (Khronos
// validator, 0 errors), the report contract, build-then-measure agreement, and every failing run
// (exit 2, one line on stderr, nothing on stdout, no output file).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "run_cli.hpp"

namespace figurine::test {
namespace {

namespace fs = std::filesystem;

std::string poolPath(const std::string& sex) {
  return (fs::path(FIGURINE_SOURCE_DIR) / "assets" / "pools" / (sex + ".glb")).string();
}

nlohmann::json readJson(const fs::path& p) {
  auto text = core::readFileText(p);
  EXPECT_TRUE(text.isOk()) << p;
  return nlohmann::json::parse(text.isOk() ? text.value() : std::string("{}"));
}

void expectBadInput(const CliResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << what << ": " << r.err;
  EXPECT_TRUE(r.out.empty()) << what << ": " << r.out;
  EXPECT_EQ(lineCount(r.err), 1) << what << ": " << r.err;
  EXPECT_EQ(r.err.rfind("figurine build: ", 0), 0u) << what << ": " << r.err;
}

TEST(BuildCli, DefaultPersonWritesFigurineAndReport) {
  const fs::path dir = scratchDir("build_default");
  const fs::path glb = dir / "figurine.glb", rep = dir / "report.json";
  CliResult r = runFigurine({"build", "--out", glb.string(), "--report", rep.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(glb));
  ASSERT_TRUE(fs::exists(rep));
  EXPECT_NE(r.out.find("size 38"), std::string::npos) << r.out;
  const nlohmann::json j = readJson(rep);
  for (const char* key : {"person", "pool", "vertices", "triangles", "measurements", "planes", "bones",
                          "elbow_flexion_deg", "eq7", "timings_ms"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GE(j["elbow_flexion_deg"].get<double>(), -10.0);
  EXPECT_LE(j["elbow_flexion_deg"].get<double>(), 30.0);
  ASSERT_EQ(j["measurements"].size(), 36u);
  int imposed = 0;
  for (const auto& m : j["measurements"]) {
    for (const char* key : {"name", "wanted_cm", "measured_cm", "error_cm", "imposed", "source"})
      EXPECT_TRUE(m.contains(key)) << key;
    if (!m["imposed"].get<bool>()) {
      EXPECT_TRUE(m.contains("note")) << m["name"];
      continue;
    }
    ++imposed;
    EXPECT_LT(std::abs(m["error_cm"].get<double>()), 0.2) << m["name"];
    EXPECT_NEAR(m["measured_cm"].get<double>() - m["wanted_cm"].get<double>(), m["error_cm"].get<double>(), 2e-3);
  }
  EXPECT_GE(imposed, 28);
  for (const char* key : {"solve_planes", "blend", "skeleton", "skin", "measure", "normals", "total"})
    EXPECT_GE(j["timings_ms"][key].get<double>(), 0.0) << key;
}

TEST(BuildCli, MeasureAgreesWithTheReport) {
  const fs::path dir = scratchDir("build_measure");
  const fs::path glb = dir / "f.glb", rep = dir / "r.json";
  CliResult b = runFigurine({"build", "--sex", "male", "--size", "54", "--set", "waist_girth=99",
                             "--out", glb.string(), "--report", rep.string(), "--quiet"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_TRUE(b.out.empty()) << "--quiet: " << b.out;
  CliResult m = runFigurine({"measure", glb.string(), "--json"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const nlohmann::json measured = nlohmann::json::parse(m.out);
  EXPECT_EQ(measured["member"], "individual");
  std::map<std::string, double> values;
  for (const auto& x : measured["measurements"]) values[x["name"]] = x["value_cm"];
  const nlohmann::json report = readJson(rep);
  int compared = 0;
  for (const auto& x : report["measurements"]) {
    if (x["measured_cm"].is_null()) {
      EXPECT_EQ(values.count(x["name"]), 0u) << x["name"];
      continue;
    }
    ASSERT_EQ(values.count(x["name"]), 1u) << x["name"];
    EXPECT_NEAR(values[x["name"]], x["measured_cm"].get<double>(), 2e-3) << x["name"];
    ++compared;
  }
  EXPECT_GE(compared, 30);
  for (const auto& x : report["measurements"])
    if (x["name"] == "waist_girth") {
      EXPECT_EQ(x["source"], "entered");
      EXPECT_NEAR(x["measured_cm"].get<double>(), 99.0, 0.02);
    }
}

TEST(BuildCli, FigurinePassesTheKhronosValidator) {
  const fs::path tool = fs::path(FIGURINE_SOURCE_DIR) / "tools" / "node" / "validate_gltf.js";
  if (!fs::exists(fs::path(FIGURINE_SOURCE_DIR) / "tools" / "node" / "node_modules"))
    GTEST_SKIP() << "tools/node/node_modules missing: run the README set-up (npm install) to validate";
  if (std::system("node --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "node is not installed";
  const fs::path dir = scratchDir("build_validator");
  const fs::path glb = dir / "f.glb";
  ASSERT_EQ(runFigurine({"build", "--size", "44", "--out", glb.string(), "--quiet"}).exit_code, 0);
  const std::string cmd = "node '" + tool.string() + "' '" + glb.string() + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  pclose(pipe);
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["errors"].get<int>(), 0) << out;
}

TEST(BuildCli, MeasuresPoolMembers) {
  CliResult r = runFigurine({"measure", poolPath("female"), "--member", "thick", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["member"], "thick");
  std::set<std::string> names;
  for (const auto& m : j["measurements"]) {
    names.insert(m["name"]);
    EXPECT_GT(m["value_cm"].get<double>(), 0.0);
  }
  for (const char* n : {"body_height", "hip_girth", "hip_width", "waist_depth", "calf_girth", "arm_length"})
    EXPECT_EQ(names.count(n), 1u) << n;
  CliResult text = runFigurine({"measure", poolPath("female")});
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("member average"), std::string::npos) << text.out;
}

TEST(BuildCli, BadInputIsOneLineAndNoFile) {
  const fs::path dir = scratchDir("build_bad");
  const fs::path glb = dir / "f.glb", rep = dir / "r.json";
  const std::string out = glb.string();
  {
    CliResult r = runFigurine({"build", "--set", "hip_girth=160", "--out", out, "--report", rep.string()});
    expectBadInput(r, "hip_girth = 160");
    EXPECT_NE(r.err.find("hip_girth = 160.0 cm: this pool reaches "), std::string::npos) << r.err;
  }
  expectBadInput(runFigurine({"build"}), "no --out");
  expectBadInput(runFigurine({"build", "--out", out, "--set", "hip_girth=abc"}), "not a number");
  expectBadInput(runFigurine({"build", "--out", out, "--set", "no_such=3"}), "unknown measurement");
  expectBadInput(runFigurine({"build", "--out", out, "--size", "99"}), "unknown size");
  expectBadInput(runFigurine({"build", "--out", out, "--sex", "other"}), "bad sex");
  expectBadInput(runFigurine({"build", "--out", out, "--pool", (dir / "missing.glb").string()}), "missing pool");
  expectBadInput(runFigurine({"build", "--out", out, "--pool", poolPath("male")}), "pool of the other sex");
  expectBadInput(runFigurine({"build", "--out", out, "--set", "hand_length=60"}), "impossible skeleton");
  expectBadInput(runFigurine({"build", "--out", out, "--bogus"}), "unknown option");
  ASSERT_TRUE(core::writeFileAtomic(dir / "junk.glb", std::string("not a glb")).isOk());
  expectBadInput(runFigurine({"build", "--out", out, "--pool", (dir / "junk.glb").string()}), "junk pool");
  {
    // A figurine is a single-member pool: it cannot be interpolated.
    ASSERT_EQ(runFigurine({"build", "--out", (dir / "one.glb").string(), "--quiet"}).exit_code, 0);
    CliResult r = runFigurine({"build", "--out", out, "--pool", (dir / "one.glb").string()});
    expectBadInput(r, "single-member pool");
    EXPECT_NE(r.err.find("at least 2"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(glb));
  EXPECT_FALSE(fs::exists(rep));
  // An unwritable report leaves no figurine behind either.
  CliResult r = runFigurine({"build", "--out", out, "--report", (dir / "no_dir" / "r.json").string()});
  expectBadInput(r, "unwritable report");
  EXPECT_FALSE(fs::exists(glb));
}

TEST(BuildCli, MeasureBadInput) {
  const fs::path dir = scratchDir("measure_bad");
  auto check = [](const CliResult& r, const std::string& what) {
    EXPECT_EQ(r.exit_code, 2) << what;
    EXPECT_TRUE(r.out.empty()) << what;
    EXPECT_EQ(lineCount(r.err), 1) << what << ": " << r.err;
    EXPECT_EQ(r.err.rfind("figurine measure: ", 0), 0u) << r.err;
  };
  check(runFigurine({"measure"}), "no file");
  check(runFigurine({"measure", (dir / "missing.glb").string()}), "missing file");
  check(runFigurine({"measure", poolPath("female"), "--member", "nobody"}), "unknown member");
  check(runFigurine({"measure", poolPath("female"), "--frobnicate"}), "unknown option");
  ASSERT_TRUE(core::writeFileAtomic(dir / "junk.glb", std::string("glTF junk")).isOk());
  check(runFigurine({"measure", (dir / "junk.glb").string()}), "junk file");
}

TEST(BuildCli, HelpPrintsUsage) {
  for (const char* cmd : {"build", "measure"}) {
    CliResult r = runFigurine({cmd, "--help"});
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_EQ(r.out.rfind(std::string("usage: figurine ") + cmd, 0), 0u) << r.out;
  }
}

}  // namespace
}  // namespace figurine::test
