// figurine render as a user runs it: golden images of the committed test assets, turntable and
// scene files, and every kind of bad input (exit 2, one line on stderr, nothing on stdout, no PNG).
//
// Golden metric (tests/data/render/README.md): over the RGB channels of all pixels, the mean
// absolute difference must be <= 1.0 (8-bit units) and at most 0.5 % of the pixels may differ by
// more than 24 in any channel. FIGURINE_UPDATE_GOLDENS=1 rewrites the goldens from the current
// output instead of comparing (then inspect and commit them).
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "run_cli.hpp"

#ifdef FIGURINE_HAVE_ENGINE
namespace figurine::test {
namespace {
namespace fs = std::filesystem;

const fs::path kData = fs::path(FIGURINE_SOURCE_DIR) / "tests/data/render";

struct Png {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
};

Png readPng(const fs::path& p) {
  Png out;
  int comp = 0;
  stbi_uc* data = stbi_load(p.c_str(), &out.width, &out.height, &comp, 4);
  if (data) {
    out.rgba.assign(data, data + static_cast<size_t>(out.width) * out.height * 4);
    stbi_image_free(data);
  }
  return out;
}

void expectExit2(const std::vector<std::string>& args, const std::string& needle, const fs::path& out) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << out;
}

void compareWithGolden(const std::string& golden_name, const std::vector<std::string>& extra) {
  const fs::path dir = scratchDir("golden_" + golden_name);
  const fs::path out = dir / "out.png";
  std::vector<std::string> args = extra;
  args.insert(args.end(), {"--out", out.string()});
  const CliResult r = runFigurine(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path golden = kData / "golden" / (golden_name + ".png");
  if (const char* u = std::getenv("FIGURINE_UPDATE_GOLDENS"); u && std::string(u) == "1") {
    fs::create_directories(golden.parent_path());
    fs::copy_file(out, golden, fs::copy_options::overwrite_existing);
    std::printf("updated golden %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing (run with FIGURINE_UPDATE_GOLDENS=1)";
  const Png a = readPng(out), b = readPng(golden);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_FALSE(a.rgba.empty());
  double sum = 0.0;
  size_t big = 0;
  const size_t pixels = static_cast<size_t>(a.width) * a.height;
  for (size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(a.rgba[i * 4 + c] - b.rgba[i * 4 + c]);
      sum += d;
      worst = std::max(worst, d);
    }
    if (worst > 24) ++big;
  }
  const double mean = sum / (3.0 * pixels);
  EXPECT_LE(mean, 1.0) << golden_name << ": mean abs difference " << mean;
  EXPECT_LE(static_cast<double>(big), 0.005 * pixels) << golden_name << ": " << big << " pixels differ by > 24";
}

TEST(RenderCli, GoldenMannequinThreeQuarterWireframePlanes) {
  compareWithGolden("mannequin_three_quarter", {"render", (kData / "mannequin.glb").string(), "--width", "256",
                                                "--height", "256", "--view", "three-quarter", "--wireframe", "--planes"});
}

TEST(RenderCli, GoldenMannequinSideWithMorph) {
  compareWithGolden("mannequin_side_belly", {"render", (kData / "mannequin.glb").string(), "--width", "256",
                                             "--height", "256", "--view", "side", "--morph", "belly=1"});
}

TEST(RenderCli, GoldenDrapeTexturedFabric) {
  compareWithGolden("drape_front", {"render", (kData / "drape.glb").string(), "--width", "256", "--height", "256"});
}

TEST(RenderCli, MorphChangesTheImage) {
  const fs::path dir = scratchDir("render_morph");
  const std::string in = (kData / "mannequin.glb").string();
  ASSERT_EQ(runFigurine({"render", in, "--out", (dir / "a.png").string(), "--width", "128", "--height", "128",
                         "--view", "side"}).exit_code, 0);
  ASSERT_EQ(runFigurine({"render", in, "--out", (dir / "b.png").string(), "--width", "128", "--height", "128",
                         "--view", "side", "--morph", "belly=1"}).exit_code, 0);
  const Png a = readPng(dir / "a.png"), b = readPng(dir / "b.png");
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) differ += a.rgba[i] != b.rgba[i];
  EXPECT_GT(differ, 100u);
}

TEST(RenderCli, TurntableWritesOneContactSheet) {
  const fs::path dir = scratchDir("render_turntable");
  const fs::path out = dir / "sheet.png";
  const CliResult r = runFigurine({"render", (kData / "mannequin.glb").string(), "--out", out.string(), "--turntable",
                                   "5", "--width", "64", "--height", "96"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lineCount(r.out), 1);
  EXPECT_NE(r.out.find(out.string()), std::string::npos);
  const Png p = readPng(out);
  EXPECT_EQ(p.width, 3 * 64);  // ceil(sqrt(5)) = 3 columns, 2 rows
  EXPECT_EQ(p.height, 2 * 96);
}

TEST(RenderCli, SceneFileRendersTwoFigurinesWithRings) {
  const fs::path dir = scratchDir("render_scene");
  fs::copy_file(kData / "mannequin.glb", dir / "m.glb");
  fs::copy_file(kData / "drape.glb", dir / "d.glb");
  std::ofstream(dir / "scene.json") << R"({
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
  const fs::path out = dir / "scene.png";
  const CliResult r = runFigurine({"render", "--scene", (dir / "scene.json").string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Png p = readPng(out);
  EXPECT_EQ(p.width, 200);
  EXPECT_EQ(p.height, 120);
}

TEST(RenderCli, PoolFileShowsItsCuttingPlaneRings) {
  const fs::path pool = fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb";
  if (!fs::exists(pool)) GTEST_SKIP() << pool << " is not in this checkout";
  const fs::path dir = scratchDir("render_pool");
  ASSERT_EQ(runFigurine({"render", pool.string(), "--out", (dir / "a.png").string(), "--width", "96", "--height",
                         "160"}).exit_code, 0);
  const CliResult r = runFigurine({"render", pool.string(), "--out", (dir / "b.png").string(), "--width", "96",
                                   "--height", "160", "--planes"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Png a = readPng(dir / "a.png"), b = readPng(dir / "b.png");
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  // The rings are orange: count pixels that became clearly redder than blue.
  int orange = 0;
  for (size_t i = 0; i < b.rgba.size(); i += 4) {
    const bool was = a.rgba[i] > a.rgba[i + 2] + 90, now = b.rgba[i] > b.rgba[i + 2] + 90;
    orange += now && !was;
  }
  EXPECT_GT(orange, 40);
}

// --- bad input ---------------------------------------------------------------------------------

TEST(RenderCli, MissingFile) {
  const fs::path dir = scratchDir("render_missing");
  expectExit2({"render", (dir / "nope.glb").string(), "--out", (dir / "o.png").string()}, "no such file", dir / "o.png");
}

TEST(RenderCli, NotAGltf) {
  const fs::path dir = scratchDir("render_notgltf");
  std::ofstream(dir / "x.glb") << "this is not a model";
  expectExit2({"render", (dir / "x.glb").string(), "--out", (dir / "o.png").string()}, "not glTF", dir / "o.png");
}

TEST(RenderCli, CorruptBuffers) {
  const fs::path dir = scratchDir("render_corrupt");
  std::ifstream in(kData / "mannequin.glb", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes.resize(bytes.size() / 2);
  std::ofstream(dir / "cut.glb", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  expectExit2({"render", (dir / "cut.glb").string(), "--out", (dir / "o.png").string()}, "cut.glb", dir / "o.png");
}

TEST(RenderCli, UnknownView) {
  const fs::path dir = scratchDir("render_view");
  expectExit2({"render", (kData / "mannequin.glb").string(), "--out", (dir / "o.png").string(), "--view", "top"},
              "--view top", dir / "o.png");
}

TEST(RenderCli, UnknownSkinningMode) {
  const fs::path dir = scratchDir("render_skinning");
  expectExit2({"render", (kData / "mannequin.glb").string(), "--out", (dir / "o.png").string(), "--skinning", "gpu"},
              "--skinning gpu: must be auto, device or host", dir / "o.png");
}

TEST(RenderCli, UnknownMorphTarget) {
  const fs::path dir = scratchDir("render_morphname");
  expectExit2({"render", (kData / "mannequin.glb").string(), "--out", (dir / "o.png").string(), "--morph", "tail=1"},
              "tail", dir / "o.png");
  expectExit2({"render", (kData / "mannequin.glb").string(), "--out", (dir / "o.png").string(), "--morph", "belly"},
              "NAME=WEIGHT", dir / "o.png");
}

TEST(RenderCli, BadSizesAndOutputs) {
  const fs::path dir = scratchDir("render_sizes");
  const std::string in = (kData / "mannequin.glb").string();
  expectExit2({"render", in, "--out", (dir / "o.png").string(), "--width", "0"}, "--width", dir / "o.png");
  expectExit2({"render", in, "--out", (dir / "o.png").string(), "--turntable", "0"}, "--turntable", dir / "o.png");
  expectExit2({"render", in, "--out", (dir / "o.jpg").string()}, "must end in .png", dir / "o.jpg");
  expectExit2({"render", in}, "--out", dir / "o.png");
  expectExit2({"render", in, "--out", (dir / "missing_dir" / "o.png").string()}, "does not exist",
              dir / "missing_dir" / "o.png");
  expectExit2({"render", in, "--out", (dir / "o.png").string(), "--device", "no-such-gpu-xyz"}, "no-such-gpu-xyz",
              dir / "o.png");
}

TEST(RenderCli, MalformedSceneFiles) {
  const fs::path dir = scratchDir("render_badscene");
  const fs::path out = dir / "o.png";
  auto sceneCase = [&](const std::string& text, const std::string& needle) {
    std::ofstream(dir / "s.json") << text;
    expectExit2({"render", "--scene", (dir / "s.json").string(), "--out", out.string()}, needle, out);
  };
  fs::copy_file(kData / "mannequin.glb", dir / "m.glb");
  sceneCase("{ not json", "not valid JSON");
  sceneCase(R"({"figurines": [{"file": "m.glb"}], "colour": [1,0,0]})", "scene.colour: unknown key");
  sceneCase(R"({"figurines": [{"file": "m.glb", "scale": -1}]})", "figurines[0].scale");
  sceneCase(R"({"figurines": []})", "scene.figurines");
  sceneCase(R"({"figurines": [{"file": "m.glb"}], "camera": {"view": "top"}})", "scene.camera.view");
  sceneCase(R"({"figurines": [{"file": "m.glb"}], "lights": [{"direction": [0,0,0]}]})", "lights[0].direction");
  sceneCase(R"({"figurines": [{"file": "gone.glb"}]})", "gone.glb");
  expectExit2({"render", "--scene", (dir / "absent.json").string(), "--out", out.string()}, "absent.json", out);
  expectExit2({"render", (dir / "m.glb").string(), "--scene", (dir / "s.json").string(), "--out", out.string()},
              "not both", out);
}

}  // namespace
}  // namespace figurine::test
#endif  // FIGURINE_HAVE_ENGINE
