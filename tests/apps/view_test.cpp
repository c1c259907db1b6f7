// figurine view under a virtual X server: it opens a window, renders, takes a screenshot, quits.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <filesystem>

#include <gtest/gtest.h>

#include <stb/stb_image.h>

#include "run_cli.hpp"

#ifdef FIGURINE_HAVE_ENGINE
namespace figurine::test {
namespace {
namespace fs = std::filesystem;

bool haveXvfb() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

int runUnderXvfb(const std::string& args, const fs::path& log) {
  const std::string cmd = "xvfb-run -a -s '-screen 0 1280x720x24' " + std::string(FIGURINE_BIN) + " view " + args +
                          " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(ViewCli, TakesAScreenshotAndQuitsUnderXvfb) {
  if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb xauth): cannot open a window";
  const fs::path dir = scratchDir("view_shot");
  const fs::path shot = dir / "shot.png";
  const fs::path model = fs::path(FIGURINE_SOURCE_DIR) / "tests/data/render/mannequin.glb";
  const int rc = runUnderXvfb(model.string() + " --screenshot " + shot.string() +
                                  " --quit-after-frames 3 --width 320 --height 240 --wireframe --planes",
                              dir / "log.txt");
  std::ifstream log(dir / "log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  ASSERT_EQ(rc, 0) << text;
  int w = 0, h = 0, comp = 0;
  ASSERT_TRUE(stbi_info(shot.c_str(), &w, &h, &comp)) << shot;
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 240);
  // Not blank: the figurine differs from the background at the centre column.
  stbi_uc* px = stbi_load(shot.c_str(), &w, &h, &comp, 4);
  ASSERT_NE(px, nullptr);
  const stbi_uc* corner = px;
  int differ = 0;
  for (int y = 0; y < h; ++y) {
    const stbi_uc* p = px + (static_cast<size_t>(y) * w + w / 2) * 4;
    differ += std::abs(p[0] - corner[0]) + std::abs(p[1] - corner[1]) + std::abs(p[2] - corner[2]) > 30;
  }
  stbi_image_free(px);
  EXPECT_GT(differ, h / 4);
}

TEST(ViewCli, BadInputFailsBeforeOpeningAWindow) {
  const fs::path dir = scratchDir("view_bad");
  const CliResult r = runFigurine({"view", (dir / "missing.glb").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
  const CliResult v = runFigurine({"view", (fs::path(FIGURINE_SOURCE_DIR) / "tests/data/render/mannequin.glb").string(),
                                   "--view", "top"});
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_EQ(lineCount(v.err), 1) << v.err;
}

}  // namespace
}  // namespace figurine::test
#endif  // FIGURINE_HAVE_ENGINE
