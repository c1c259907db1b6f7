// Fuzzing `figurine render --scene` with structure-aware mutations of a full scene file
// (tests/common/json_mutator.hpp): every run either renders (exit 0, a PNG) or refuses the scene
// with exit 2, exactly one line on stderr, nothing on stdout and no PNG - never a crash, a hang
// or a partial file. Tiny images (--width/--height override the scene's) keep accepted cases
// cheap. Fixed seed.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "../common/json_mutator.hpp"
#include "run_cli.hpp"

namespace figurine::test {
namespace {
namespace fs = std::filesystem;

#ifndef FIGURINE_HAVE_ENGINE
TEST(SceneFuzz, NeedsTheEngine) {
  GTEST_SKIP() << "built without the engine (FIGURINE_BUILD_ENGINE=OFF): render --scene is not available";
}
#else

constexpr int kCases = 120;

const char* const kScene = R"({
  "figurines": [
    {"file": "m.glb", "translation": [-0.4, 0, 0], "yaw_deg": 20, "morph": {"belly": 0.5}},
    {"file": "d.glb", "translation": [0.6, 0, 0], "scale": 0.8}
  ],
  "camera": {"view": "three-quarter", "fov_deg": 35},
  "lights": [{"direction": [0.3, 1, 0.5], "color": [1, 0.95, 0.9], "intensity": 2.2}],
  "ambient": [0.2, 0.22, 0.25],
  "background": [0.1, 0.1, 0.12],
  "planes": true,
  "cutting_planes": [{"name": "knee", "origin": [0, 0.5, 0], "normal": [0, 1, 0]}],
  "rings": [{"points": [[-1, 0.01, -1], [1, 0.01, -1], [1, 0.01, 1], [-1, 0.01, 1]], "color": [0, 1, 0]}],
  "width": 200, "height": 120
})";

TEST(SceneFuzz, MutatedScenesRenderOrFailCleanly) {
  const fs::path dir = scratchDir("scene_fuzz");
  const fs::path data = fs::path(FIGURINE_SOURCE_DIR) / "tests" / "data" / "render";
  fs::copy_file(data / "mannequin.glb", dir / "m.glb");
  fs::copy_file(data / "drape.glb", dir / "d.glb");
  const fs::path scene = dir / "s.json", out = dir / "s.png";
  const std::vector<std::string> args = {"render", "--scene", scene.string(), "--out", out.string(),
                                         "--width", "32", "--height", "32", "--msaa", "1"};
  // The unmutated scene renders: the harness is sound.
  std::ofstream(scene) << kScene;
  {
    const CliResult r = runFigurine(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(out));
    fs::remove(out);
  }
  testing_util::JsonMutator mutator(2026u);
  int rendered = 0, refused = 0;
  for (int i = 0; i < kCases; ++i) {
    const std::string text = mutator.mutate(kScene);
    std::ofstream(scene, std::ios::trunc) << text;
    const CliResult r = runFigurine(args);
    if (r.exit_code == 0) {
      ++rendered;
      ASSERT_TRUE(fs::exists(out)) << "exit 0 without a PNG for:\n" << text;
      fs::remove(out);
      continue;
    }
    ++refused;
    ASSERT_EQ(r.exit_code, 2) << "not a clean refusal (crash?) for:\n" << text << "\nstderr: " << r.err;
    ASSERT_EQ(lineCount(r.err), 1) << r.err << "\nfor:\n" << text;
    ASSERT_TRUE(r.out.empty()) << r.out;
    ASSERT_FALSE(fs::exists(out)) << "a refused scene left a PNG:\n" << text;
  }
  std::printf("scenes: %d rendered, %d refused\n", rendered, refused);
  EXPECT_GT(refused, kCases / 5);
  EXPECT_GT(rendered, 0);
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace figurine::test
