// figurine render --depth-out as a user runs it: an 8-bit greyscale PNG of the image's size whose
// drawn pixels match the colour image's silhouette, nearer = darker (0 = nearest drawn, 255 =
// nothing drawn), with --scene too; bad combinations exit 2 with one line and write no file.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <stb/stb_image.h>  // implementation in render_test.cpp

#include "run_cli.hpp"

#ifdef FIGURINE_HAVE_ENGINE
namespace figurine::test {
namespace {
namespace fs = std::filesystem;

const fs::path kMannequin = fs::path(FIGURINE_SOURCE_DIR) / "tests/data/render/mannequin.glb";

struct Image {
  int width = 0, height = 0, channels = 0;  ///< channels as stored in the file
  std::vector<std::uint8_t> data;           ///< `want` channels per pixel
  int at(int x, int y, int c, int want) const { return data[(static_cast<size_t>(y) * width + x) * want + c]; }
};

Image load(const fs::path& p, int want) {
  Image out;
  stbi_uc* px = stbi_load(p.c_str(), &out.width, &out.height, &out.channels, want);
  if (px) {
    out.data.assign(px, px + static_cast<size_t>(out.width) * out.height * want);
    stbi_image_free(px);
  }
  return out;
}

// Whether the colour pixel differs from the background colour `bg` by more than `tol` in a channel.
bool differs(const Image& rgba, int x, int y, const int bg[3], int tol) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(rgba.at(x, y, c, 4) - bg[c]) > tol) return true;
  }
  return false;
}

TEST(RenderDepthCli, GreyDepthMatchesTheSilhouetteAndIsDarkerWhereNearer) {
  const fs::path dir = scratchDir("render_depth");
  const fs::path out = dir / "c.png", depth = dir / "d.png";
  const CliResult r = runFigurine({"render", kMannequin.string(), "--out", out.string(), "--depth-out", depth.string(),
                                   "--width", "160", "--height", "120", "--no-ground", "--msaa", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(depth.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("255 = nothing drawn"), std::string::npos) << r.out;
  const Image d = load(depth, 1), c = load(out, 4);
  ASSERT_FALSE(d.data.empty()) << depth << ": not a readable PNG";
  ASSERT_FALSE(c.data.empty());
  EXPECT_EQ(d.channels, 1) << "the depth PNG must be greyscale";
  EXPECT_EQ(d.width, 160);
  EXPECT_EQ(d.height, 120);
  EXPECT_EQ(c.width, d.width);
  EXPECT_EQ(c.height, d.height);
  // Corners show the background: nothing drawn.
  EXPECT_EQ(d.at(0, 0, 0, 1), 255);
  EXPECT_EQ(d.at(d.width - 1, d.height - 1, 0, 1), 255);
  // The figurine's pixels are drawn, i.e. nearer (darker) than the background. (The scene test
  // below uses the default 4x MSAA.)
  const int bg[3] = {c.at(0, 0, 0, 4), c.at(0, 0, 1, 4), c.at(0, 0, 2, 4)};
  long figure = 0, mismatched = 0;
  int lo = 255, hi = 0;
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const int g = d.at(x, y, 0, 1);
      const bool drawn = g < 255;
      if (drawn) {
        ++figure;
        lo = std::min(lo, g);
        hi = std::max(hi, g);
      }
      // At --msaa 1 a pixel is either the figurine's or the background's, in both images.
      if (drawn != differs(c, x, y, bg, 3)) ++mismatched;
    }
  }
  EXPECT_GT(figure, d.width * d.height / 50) << "the figurine must cover some pixels";
  EXPECT_LE(mismatched, figure / 100) << mismatched << " pixels where depth and colour disagree on the silhouette";
  // Normalised to the drawn range: the nearest drawn pixel is 0, the farthest 254.
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 254);
  EXPECT_LT(d.at(d.width / 2, d.height / 2, 0, 1), 255) << "the image centre is on the figurine";
}

TEST(RenderDepthCli, SceneFileNearerFigurineIsDarker) {
  const fs::path dir = scratchDir("render_depth_scene");
  fs::copy_file(kMannequin, dir / "m.glb");
  // The front camera looks along -z from +z: the left figurine (z = +0.8) is nearer.
  std::ofstream(dir / "scene.json") << R"({
    "figurines": [
      {"file": "m.glb", "translation": [-0.5, 0, 0.8]},
      {"file": "m.glb", "translation": [0.5, 0, -0.8]}
    ],
    "camera": {"view": "front"},
    "ground": false,
    "width": 200, "height": 120
  })";
  const fs::path out = dir / "s.png", depth = dir / "sd.png";
  const CliResult r = runFigurine({"render", "--scene", (dir / "scene.json").string(), "--out", out.string(),
                                   "--depth-out", depth.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image d = load(depth, 1);
  ASSERT_EQ(d.width, 200);
  ASSERT_EQ(d.height, 120);
  // Mean grey of the drawn pixels in each half of the image.
  double sum[2] = {0, 0};
  long n[2] = {0, 0};
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const int g = d.at(x, y, 0, 1);
      if (g == 255) continue;
      const int half = x < d.width / 2 ? 0 : 1;
      sum[half] += g;
      ++n[half];
    }
  }
  ASSERT_GT(n[0], 0);
  ASSERT_GT(n[1], 0);
  EXPECT_LT(sum[0] / n[0] + 100.0, sum[1] / n[1]) << "the nearer (left) figurine must be much darker";
}

void expectExit2NoFiles(std::vector<std::string> args, const std::string& needle, const std::vector<fs::path>& files) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
  for (const fs::path& f : files) EXPECT_FALSE(fs::exists(f)) << f;
}

TEST(RenderDepthCli, BadCombinationsExit2WithOneLineAndNoFiles) {
  const fs::path dir = scratchDir("render_depth_bad");
  const fs::path out = dir / "c.png", depth = dir / "d.png";
  const std::vector<fs::path> files = {out, depth, dir / "c_0000.png"};
  const std::string m = kMannequin.string();
  expectExit2NoFiles({"render", m, "--out", out.string(), "--depth-out", depth.string(), "--turntable", "4"},
                     "--depth-out cannot be combined with --turntable", files);
  expectExit2NoFiles({"render", m, "--out", out.string(), "--depth-out", depth.string(), "--clip", "walk", "--frames", "2"},
                     "--depth-out cannot be combined with --frames", files);
  expectExit2NoFiles({"render", m, "--out", out.string(), "--depth-out", (dir / "d.jpg").string()},
                     "must end in .png", files);
  expectExit2NoFiles({"render", m, "--out", out.string(), "--depth-out", (dir / "none" / "d.png").string()},
                     "does not exist", files);
  expectExit2NoFiles({"render", m, "--out", out.string(), "--depth-out", (dir / "." / "c.png").string()},
                     "must differ from --out", files);
  expectExit2NoFiles({"render", m, "--out", out.string(), "--depth-out"}, "depth-out", files);
  expectExit2NoFiles({"view", m, "--depth-out", depth.string()}, "depth-out", files);
  // Bad input found after parsing (a missing model) writes neither file either.
  expectExit2NoFiles({"render", (dir / "gone.glb").string(), "--out", out.string(), "--depth-out", depth.string()},
                     "gone.glb", files);
}

TEST(RenderDepthCli, HelpDocumentsTheMapping) {
  const CliResult r = runFigurine({"render", "--help"});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--depth-out"), std::string::npos);
  EXPECT_NE(r.out.find("255 = nothing drawn"), std::string::npos);
}

}  // namespace
}  // namespace figurine::test
#else
TEST(RenderDepthCli, NeedsTheEngine) { GTEST_SKIP() << "built with FIGURINE_BUILD_ENGINE=OFF: figurine render is not built"; }
#endif
