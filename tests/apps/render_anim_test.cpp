// figurine render with animation clips as a user runs it: --clip (generated, BVH, glTF animation
// in the file or in another file), --time, --frames/--fps sequences, --in-place, scene-file
// "animation", GPU skinning checked against the CPU LBS reference (--cpu-skinning), and bad input
// (exit 2, one line on stderr, nothing on stdout, no PNG).
//
// Image metric (as the render goldens, tests/data/render/README.md): over the RGB channels of all
// pixels, the mean absolute difference and the share of pixels that differ by more than 24 in
// any channel.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include "core/gltf.hpp"
#include "run_cli.hpp"

#ifdef FIGURINE_HAVE_ENGINE
namespace figurine::test {
namespace {
namespace fs = std::filesystem;

const fs::path kPool = fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb";
const fs::path kMannequin = fs::path(FIGURINE_SOURCE_DIR) / "tests/data/render/mannequin.glb";

// CPU vs GPU skinning agreement: the GPU skins in float with the same LBS formula, so only
// float rounding (K_j v summed in another order) may move a vertex and flip an edge pixel. The
// tolerance is 20x tighter than the goldens' (measured in process: 0.0001 and 0 %,
// tests/engine/skinning_agreement_test.cpp).
constexpr double kAgreeMeanAbs = 0.05;    // 8-bit units per channel
constexpr double kAgreeBigShare = 0.0005; // share of pixels off by more than kBigDiff
constexpr int kBigDiff = 24;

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

struct Diff {
  double mean_abs = 0.0;
  double big_share = 0.0;
};

Diff diff(const Png& a, const Png& b) {
  Diff d;
  if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return {255.0, 1.0};
  const size_t pixels = a.rgba.size() / 4;
  size_t big = 0;
  double sum = 0.0;
  for (size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int v = std::abs(a.rgba[i * 4 + c] - b.rgba[i * 4 + c]);
      sum += v;
      worst = std::max(worst, v);
    }
    big += worst > kBigDiff;
  }
  d.mean_abs = sum / static_cast<double>(pixels * 3);
  d.big_share = static_cast<double>(big) / static_cast<double>(pixels);
  return d;
}

// Mean column of the pixels that differ from the top-left (background) pixel by more than 30.
double figureCentroidX(const Png& p) {
  double sum = 0.0, n = 0.0;
  for (int y = 0; y < p.height; ++y) {
    for (int x = 0; x < p.width; ++x) {
      const size_t i = (static_cast<size_t>(y) * p.width + x) * 4;
      int worst = 0;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(p.rgba[i + c] - p.rgba[c]));
      if (worst > 30) {
        sum += x;
        n += 1.0;
      }
    }
  }
  return n > 0 ? sum / n : -1.0;
}

CliResult render(const fs::path& in, const fs::path& out, std::vector<std::string> extra, int w = 160, int h = 256) {
  std::vector<std::string> args = {"render", in.string(), "--out", out.string(), "--width", std::to_string(w),
                                   "--height", std::to_string(h)};
  args.insert(args.end(), extra.begin(), extra.end());
  return runFigurine(args);
}

void expectExit2(const std::vector<std::string>& args, const std::string& needle, const fs::path& dir) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
  EXPECT_TRUE(fs::is_empty(dir)) << "files were written into " << dir;
}

#define REQUIRE_POOL() \
  if (!fs::exists(kPool)) GTEST_SKIP() << kPool << " is not in this checkout"

TEST(RenderAnimCli, ClipChangesThePoseAndTimeMatters) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_pose");
  ASSERT_EQ(render(kPool, dir / "rest.png", {}).exit_code, 0);
  const CliResult r = render(kPool, dir / "up.png", {"--clip", "arms_raised", "--time", "1.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
  ASSERT_EQ(render(kPool, dir / "w0.png", {"--clip", "walk", "--time", "0"}).exit_code, 0);
  ASSERT_EQ(render(kPool, dir / "w1.png", {"--clip", "walk", "--time", "0.55"}).exit_code, 0);
  const Png rest = readPng(dir / "rest.png"), up = readPng(dir / "up.png");
  EXPECT_GT(diff(rest, up).big_share, 0.03) << "raising the arms must change the image";
  EXPECT_GT(diff(readPng(dir / "w0.png"), readPng(dir / "w1.png")).big_share, 0.01) << "half a walk cycle apart";
  // Arms overhead make the figurine taller than wide in a different ratio: with automatic
  // framing, the silhouette's width in the top fifth of the image shrinks to the two arms.
  auto topWidth = [](const Png& p) {
    int lo = p.width, hi = -1;
    for (int y = 0; y < p.height / 5; ++y) {
      for (int x = 0; x < p.width; ++x) {
        const size_t i = (static_cast<size_t>(y) * p.width + x) * 4;
        if (std::abs(p.rgba[i] - p.rgba[0]) + std::abs(p.rgba[i + 2] - p.rgba[2]) > 40) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
    }
    return hi - lo;
  };
  EXPECT_GT(topWidth(up), 0) << "hands must reach the top fifth of the frame";
}

TEST(RenderAnimCli, GpuSkinningAgreesWithTheCpuReferenceAndTheCheckCanFail) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_agree");
  for (const char* t : {"0.37", "0.80"}) {
    ASSERT_EQ(render(kPool, dir / "gpu.png", {"--clip", "walk", "--time", t, "--view", "three-quarter", "--skinning", "device"}, 256, 256).exit_code, 0);
    const CliResult r = render(kPool, dir / "cpu.png", {"--clip", "walk", "--time", t, "--view", "three-quarter", "--cpu-skinning"}, 256, 256);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Diff d = diff(readPng(dir / "gpu.png"), readPng(dir / "cpu.png"));
    std::printf("walk t = %s s: GPU vs CPU skinning mean |diff| %.3f, %.3f %% pixels off by > %d\n", t, d.mean_abs,
                100.0 * d.big_share, kBigDiff);
    EXPECT_LE(d.mean_abs, kAgreeMeanAbs);
    EXPECT_LE(d.big_share, kAgreeBigShare);
  }
  // The same comparison detects a pose 1/30 s off (the legs move a few pixels): it can fail.
  ASSERT_EQ(render(kPool, dir / "cpu_off.png", {"--clip", "walk", "--time", "0.8333", "--view", "three-quarter", "--cpu-skinning"}, 256, 256).exit_code, 0);
  const Diff off = diff(readPng(dir / "gpu.png"), readPng(dir / "cpu_off.png"));
  std::printf("GPU at 0.80 s vs CPU at 0.8333 s: mean |diff| %.3f, %.3f %% pixels off\n", off.mean_abs, 100.0 * off.big_share);
  EXPECT_TRUE(off.mean_abs > kAgreeMeanAbs || off.big_share > kAgreeBigShare);
}

// A CPU-skinned frame sequence updates one mesh per instance in place (Renderer::updateMesh):
// every frame must still agree with the GPU-skinned frame of the same time.
TEST(RenderAnimCli, CpuSkinnedFrameSequenceAgreesWithTheGpuFrames) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_cpu_frames");
  const std::vector<std::string> common = {"--clip", "walk", "--frames", "3", "--fps", "3", "--view", "three-quarter"};
  std::vector<std::string> gpu = common;
  gpu.insert(gpu.end(), {"--skinning", "device"});  // the vertex shaders, not lavapipe's default host path
  ASSERT_EQ(render(kPool, dir / "gpu.png", gpu, 160, 160).exit_code, 0);
  std::vector<std::string> cpu = common;
  cpu.push_back("--cpu-skinning");
  const CliResult r = render(kPool, dir / "cpu.png", cpu, 160, 160);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"_0000.png", "_0001.png", "_0002.png"}) {
    const Diff d = diff(readPng(dir / (std::string("gpu") + f)), readPng(dir / (std::string("cpu") + f)));
    EXPECT_LE(d.mean_abs, kAgreeMeanAbs) << f;
    EXPECT_LE(d.big_share, kAgreeBigShare) << f;
  }
  // The frames differ from each other (the pose really moved between updates).
  const Diff moved = diff(readPng(dir / "cpu_0000.png"), readPng(dir / "cpu_0002.png"));
  EXPECT_GT(moved.mean_abs, kAgreeMeanAbs);
}

TEST(RenderAnimCli, FramesWriteANumberedSequenceWithOneCamera) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_frames");
  const CliResult r = render(kPool, dir / "walk.png", {"--clip", "walk", "--frames", "3", "--fps", "4", "--view", "side", "--no-ground"}, 200, 160);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lineCount(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("walk_0000.png"), std::string::npos) << r.out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"walk_0000.png", "walk_0001.png", "walk_0002.png"}));
  const Png a = readPng(dir / "walk_0000.png"), c = readPng(dir / "walk_0002.png");
  EXPECT_EQ(a.width, 200);
  EXPECT_EQ(a.height, 160);
  // Root motion: 0.5 s of walking forward (+Z) moves the figurine across the side view; the
  // camera frames all frames once, so the figurine travels through the image.
  const double travel = std::abs(figureCentroidX(c) - figureCentroidX(a)) / a.width;
  EXPECT_GT(travel, 0.08) << "root motion must move the figurine";
  // --in-place keeps it over its rest position.
  const fs::path dir2 = scratchDir("ranim_frames_inplace");
  ASSERT_EQ(render(kPool, dir2 / "w.png", {"--clip", "walk", "--frames", "3", "--fps", "4", "--view", "side", "--no-ground", "--in-place"}, 200, 160).exit_code, 0);
  const double still = std::abs(figureCentroidX(readPng(dir2 / "w_0002.png")) - figureCentroidX(readPng(dir2 / "w_0000.png"))) / a.width;
  EXPECT_LT(still, 0.04);
  EXPECT_LT(still, travel / 2);
}

// Two frames in flight (the default of --frames) hand each frame to its own file in order: the
// sequence is the one rendered a frame at a time, pixel for pixel, and its frames differ.
TEST(RenderAnimCli, FramesInFlightGiveTheSameSequence) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_in_flight");
  const std::vector<std::string> common = {"--clip", "walk", "--frames", "4", "--fps", "6", "--view", "side", "--msaa", "1"};
  for (const char* k : {"1", "2"}) {
    std::vector<std::string> a = common;
    a.insert(a.end(), {"--frames-in-flight", k});
    const CliResult r = render(kPool, dir / (std::string("k") + k + ".png"), a, 160, 128);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (const char* f : {"_0000.png", "_0001.png", "_0002.png", "_0003.png"}) {
    const Png one = readPng(dir / (std::string("k1") + f)), two = readPng(dir / (std::string("k2") + f));
    ASSERT_EQ(one.width, two.width) << f;
    EXPECT_TRUE(one.rgba == two.rgba) << f << ": the frame differs between one and two frames in flight";
  }
  // Consecutive frames differ, so a frame written under its neighbour's name, or twice, would be
  // caught above.
  const char* names[] = {"k2_0000.png", "k2_0001.png", "k2_0002.png", "k2_0003.png"};
  for (int i = 0; i + 1 < 4; ++i) {
    EXPECT_GT(diff(readPng(dir / names[i]), readPng(dir / names[i + 1])).mean_abs, 0.0) << names[i];
  }
}

// An animated glTF made here from the pool: one rotation channel raising the left upper arm.
void writeAnimatedPool(const fs::path& out, const std::string& name) {
  auto doc = core::gltf::load(kPool);
  ASSERT_TRUE(doc.isOk()) << doc.status().message();
  int arm = -1;
  for (size_t n = 0; n < doc->nodes.size(); ++n) {
    if (doc->nodes[n].name == "upperarm_l") arm = static_cast<int>(n);
  }
  ASSERT_GE(arm, 0);
  core::gltf::Animation a;
  a.name = name;
  core::gltf::AnimChannel ch;
  ch.node = arm;
  ch.path = core::gltf::AnimPath::kRotation;
  ch.times_s = {0.0f, 1.0f};
  const float s = std::sin(0.5f * 1.2f), c = std::cos(0.5f * 1.2f);  // 1.2 rad about +Z (raise left)
  ch.values = {0, 0, 0, 1, 0, 0, s, c};
  a.channels.push_back(ch);
  doc->animations.push_back(a);
  ASSERT_TRUE(core::gltf::save(*doc, out).isOk());
}

TEST(RenderAnimCli, GltfAnimationInTheFileOrInAnotherFile) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_gltf");
  writeAnimatedPool(dir / "anim.glb", "wave");
  fs::create_directories(dir / "img");
  ASSERT_EQ(render(dir / "anim.glb", dir / "img" / "rest.png", {}).exit_code, 0);
  const CliResult own = render(dir / "anim.glb", dir / "img" / "own.png", {"--clip", "wave", "--time", "1"});
  ASSERT_EQ(own.exit_code, 0) << own.err;
  const CliResult other = render(kPool, dir / "img" / "other.png", {"--clip", (dir / "anim.glb").string() + "#wave", "--time", "1"});
  ASSERT_EQ(other.exit_code, 0) << other.err;
  const CliResult first = render(kPool, dir / "img" / "first.png", {"--clip", (dir / "anim.glb").string(), "--time", "1"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const Png rest = readPng(dir / "img" / "rest.png"), a = readPng(dir / "img" / "own.png");
  EXPECT_GT(diff(rest, a).big_share, 0.01) << "the raised arm must show";
  EXPECT_LE(diff(a, readPng(dir / "img" / "other.png")).mean_abs, 0.01) << "same clip, same figurine";
  EXPECT_LE(diff(a, readPng(dir / "img" / "first.png")).mean_abs, 0.01);
  const fs::path bad = dir / "bad";
  fs::create_directories(bad);
  expectExit2({"render", kPool.string(), "--out", (bad / "o.png").string(), "--clip", (dir / "anim.glb").string() + "#nope"},
              "has no animation 'nope' (it has wave)", bad);
}

// Morph-weight channels of a glTF animation in the file (as `figurine animate` bakes cloth): a
// STEP channel switching the mannequin's "belly" target on at 1 s.
TEST(RenderAnimCli, MorphWeightChannelsPlay) {
  const fs::path dir = scratchDir("ranim_weights");
  auto doc = core::gltf::load(kMannequin);
  ASSERT_TRUE(doc.isOk()) << doc.status().message();
  int body = -1;
  for (size_t n = 0; n < doc->nodes.size(); ++n) {
    if (doc->nodes[n].mesh >= 0) body = static_cast<int>(n);
  }
  ASSERT_GE(body, 0);
  const auto& targets = doc->meshes[static_cast<size_t>(doc->nodes[static_cast<size_t>(body)].mesh)].targets;
  ASSERT_EQ(targets.size(), 1u);
  ASSERT_EQ(targets[0].name, "belly");
  core::gltf::Animation a;
  a.name = "grow";
  core::gltf::AnimChannel ch;
  ch.node = body;
  ch.path = core::gltf::AnimPath::kWeights;
  ch.interpolation = core::gltf::AnimInterpolation::kStep;
  ch.times_s = {0.0f, 1.0f};
  ch.values = {0.0f, 1.0f};
  a.channels.push_back(ch);
  doc->animations.push_back(a);
  ASSERT_TRUE(core::gltf::save(*doc, dir / "grow.glb").isOk());
  fs::create_directories(dir / "img");
  ASSERT_EQ(render(kMannequin, dir / "img" / "plain.png", {}).exit_code, 0);
  ASSERT_EQ(render(kMannequin, dir / "img" / "belly.png", {"--morph", "belly=1"}).exit_code, 0);
  const CliResult r = render(dir / "grow.glb", dir / "img" / "t1.png", {"--clip", "grow", "--time", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(render(dir / "grow.glb", dir / "img" / "t05.png", {"--clip", "grow", "--time", "0.5"}).exit_code, 0);
  const Png plain = readPng(dir / "img" / "plain.png"), belly = readPng(dir / "img" / "belly.png");
  ASSERT_GT(diff(plain, belly).big_share, 0.002) << "the morph target must show";
  EXPECT_LE(diff(readPng(dir / "img" / "t1.png"), belly).mean_abs, 0.01);
  EXPECT_LE(diff(readPng(dir / "img" / "t05.png"), plain).mean_abs, 0.01) << "STEP holds the first key";
  // --morph overrides the channel.
  ASSERT_EQ(render(dir / "grow.glb", dir / "img" / "o.png", {"--clip", "grow", "--time", "1", "--morph", "belly=0"}).exit_code, 0);
  EXPECT_LE(diff(readPng(dir / "img" / "o.png"), plain).mean_abs, 0.01);
}

TEST(RenderAnimCli, RetargetedBvhFromTheSharedData) {
  REQUIRE_POOL();
  const char* shared = std::getenv("FIGURINE_SHARED_DATA");
  const fs::path bvh = fs::path(shared ? shared : FIGURINE_SHARED_DATA) / "mocap/cmu-via-makehuman-history/12_03.bvh";
  if (!fs::exists(bvh)) GTEST_SKIP() << bvh << " is absent (set FIGURINE_SHARED_DATA to ../shared/data)";
  const fs::path dir = scratchDir("ranim_bvh");
  ASSERT_EQ(render(kPool, dir / "a.png", {"--clip", bvh.string(), "--time", "2"}).exit_code, 0);
  const CliResult r = render(kPool, dir / "b.png", {"--clip", bvh.string(), "--time", "2.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(diff(readPng(dir / "a.png"), readPng(dir / "b.png")).big_share, 0.005);
}

TEST(RenderAnimCli, SceneFileAnimationMatchesTheCommandLine) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_scene");
  std::ofstream(dir / "scene.json") << R"({"figurines": [{"file": ")" << kPool.string()
                                    << R"(", "animation": {"clip": "arms_raised", "time": 1.5}}], "width": 160, "height": 256})";
  fs::create_directories(dir / "img");
  const CliResult r = runFigurine({"render", "--scene", (dir / "scene.json").string(), "--out", (dir / "img" / "s.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(render(kPool, dir / "img" / "c.png", {"--clip", "arms_raised", "--time", "1.5"}).exit_code, 0);
  EXPECT_LE(diff(readPng(dir / "img" / "s.png"), readPng(dir / "img" / "c.png")).mean_abs, 0.01);
  // --frames animates a scene too.
  const CliResult f = runFigurine({"render", "--scene", (dir / "scene.json").string(), "--out",
                                   (dir / "img" / "seq.png").string(), "--frames", "2"});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_TRUE(fs::exists(dir / "img" / "seq_0001.png"));

  const fs::path bad = dir / "bad";
  fs::create_directories(bad);
  auto sceneCase = [&](const std::string& anim, const std::string& needle) {
    std::ofstream(dir / "s.json") << R"({"figurines": [{"file": ")" << kPool.string() << R"(", "animation": )" << anim << "}]}";
    expectExit2({"render", "--scene", (dir / "s.json").string(), "--out", (bad / "o.png").string()}, needle, bad);
  };
  sceneCase(R"({"clip": "walk", "speed": 2})", "figurines[0].animation.speed: unknown key");
  sceneCase(R"({"time": 1})", "figurines[0].animation.clip");
  sceneCase(R"({"clip": "walk", "time": -1})", "figurines[0].animation.time");
  sceneCase(R"({"clip": "walk", "loop": "yes"})", "figurines[0].animation.loop");
  sceneCase(R"({"clip": "moonwalk"})", "figurines[0].animation.clip moonwalk");
  sceneCase(R"("walk")", "figurines[0].animation must be a JSON object");
  expectExit2({"render", "--scene", (dir / "scene.json").string(), "--out", (bad / "o.png").string(), "--clip", "walk"},
              "--clip cannot be combined with --scene", bad);
}

TEST(RenderAnimCli, BadAnimationInput) {
  REQUIRE_POOL();
  const fs::path dir = scratchDir("ranim_bad");
  const std::string in = kPool.string(), out = (dir / "o.png").string();
  auto bad = [&](std::vector<std::string> extra, const std::string& needle) {
    std::vector<std::string> args = {"render", in, "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    expectExit2(args, needle, dir);
  };
  bad({"--clip", "moonwalk"}, "--clip moonwalk: not an animation of");
  bad({"--clip", "moonwalk"}, "walk");  // the message lists what exists
  bad({"--clip", (dir / "none.bvh").string()}, "none.bvh");
  bad({"--clip", ""}, "--clip");
  bad({"--clip", "walk", "--time", "-1"}, "--time");
  bad({"--clip", "walk", "--time", "soon"}, "--time");
  bad({"--clip", "walk", "--time", "nan"}, "--time");
  bad({"--time", "1"}, "--time needs --clip");
  bad({"--in-place"}, "--in-place needs --clip");
  bad({"--frames", "4"}, "nothing moves");
  bad({"--clip", "walk", "--frames", "0"}, "--frames");
  bad({"--clip", "walk", "--frames", "10001"}, "--frames");
  bad({"--clip", "walk", "--frames", "2.5"}, "--frames");
  bad({"--clip", "walk", "--frames", "4", "--fps", "0"}, "--fps");
  bad({"--clip", "walk", "--fps", "24"}, "--fps needs --frames");
  bad({"--clip", "walk", "--frames", "4", "--turntable", "4"}, "--turntable");
  bad({"--clip", "walk", "--frames", "4", "--planes"}, "--planes");
  bad({"--clip", "walk", "--frames-in-flight", "2"}, "--frames-in-flight needs --frames");
  bad({"--clip", "walk", "--frames", "4", "--frames-in-flight", "3"}, "--frames-in-flight");
  bad({"--clip", "walk", "--frames", "4", "--frames-in-flight", "two"}, "--frames-in-flight");
  // A malformed BVH is a clear error, too.
  std::ofstream(dir.parent_path() / "ranim_bad_broken.bvh") << "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 7 Xposition\n}\n";
  bad({"--clip", (dir.parent_path() / "ranim_bad_broken.bvh").string()}, "ranim_bad_broken.bvh");
  // A clip that does not fit the skeleton: the mannequin's joints are not the humanoid bones.
  expectExit2({"render", kMannequin.string(), "--out", out, "--clip", "walk"}, "does not fit the skeleton of", dir);
}

// figurine view --clip plays the clip (1/30 s per frame with --quit-after-frames): the screenshot
// after 1 frame (time 0) and after 10 frames (0.3 s into the walk) differ; a bad clip fails
// before any window opens.
TEST(RenderAnimCli, ViewPlaysAClip) {
  REQUIRE_POOL();
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "xvfb-run is not installed (Debian: xvfb xauth): cannot open a window";
  }
  const fs::path dir = scratchDir("ranim_view");
  auto view = [&](int frames, const fs::path& shot) {
    const std::string cmd = "xvfb-run -a -s '-screen 0 1280x720x24' " + std::string(FIGURINE_BIN) + " view " +
                            kPool.string() + " --clip walk --in-place --width 160 --height 256 --quit-after-frames " +
                            std::to_string(frames) + " --screenshot " + shot.string() + " > " +
                            (dir / "log.txt").string() + " 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(view(1, dir / "a.png"), 0);
  ASSERT_EQ(view(10, dir / "b.png"), 0);
  EXPECT_GT(diff(readPng(dir / "a.png"), readPng(dir / "b.png")).big_share, 0.005);
  const CliResult r = runFigurine({"view", kPool.string(), "--clip", "moonwalk"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--clip moonwalk"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace figurine::test
#endif  // FIGURINE_HAVE_ENGINE
