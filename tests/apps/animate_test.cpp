// figurine animate: every bad input fails with exit 2, one stderr line, nothing on stdout and no
// output; the shipped T-shirt and skirt on the default female figurine stay on through the walk,
// the turn and arms_raised (the command's frame checks: no vertex deeper inside the skinned body
// than the skin offset, none through a limb, no explosion); the animated glTF has the documented
// shape and passes the Khronos validator. The bad-input test and a short dressed walk also run
// without the engine (the ASan configuration), where the command exists but renders nothing.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/gltf.hpp"
#include "run_cli.hpp"

namespace {

namespace fs = std::filesystem;
using namespace figurine::test;


// The default female figurine: the female pool's base member (the average woman the pool is
// calibrated to; a pool file is a figurine file).
const std::string& defaultFemale() {
  static const std::string path = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";
  return path;
}

std::string readText(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void expectUsageError(const std::vector<std::string>& args, const std::string& fragment, const fs::path& out) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << "expected '" << fragment << "' in: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << out;
}

// Whether this build's figurine has the animate command (apps/figurine/main.cpp registers it).
bool animateAvailable() { return runFigurine({"animate", "--help"}).exit_code == 0; }

TEST(AnimateCli, RejectsBadInput) {
  if (!animateAvailable()) GTEST_SKIP() << "this build's figurine does not register `animate` (apps/figurine/main.cpp)";
  const fs::path dir = scratchDir("animate_bad");
  const fs::path out = dir / "a.glb";
  const std::string fig = defaultFemale();
  const std::string o = out.string();
  expectUsageError({"animate", fig, "--seconds", "1", "--out", o}, "--clip", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--out", o}, "--seconds", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1"}, "nothing to write", out);
  expectUsageError({"animate", fig, "--clip", "dance", "--seconds", "1", "--out", o}, "dance", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "0", "--out", o}, "seconds", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "61", "--out", o}, "seconds", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "abc", "--out", o}, "seconds", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--fps", "0", "--out", o}, "fps", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "0.01", "--fps", "30", "--out", o}, "no frame", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--garment", "tshirt", "--out", o}, "NAME:SIZE", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--garment", "kilt:38", "--out", o}, "kilt", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--garment", "tshirt:99", "--out", o}, "99", out);
  expectUsageError({"animate", (dir / "missing.glb").string(), "--clip", "walk", "--seconds", "1", "--out", o},
                   "missing.glb", out);
  expectUsageError({"animate", fig, "--clip", (dir / "none.bvh").string(), "--seconds", "1", "--out", o}, "none.bvh", out);
  std::ofstream(dir / "bad.bvh") << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 2 Xposition\n}\n";
  expectUsageError({"animate", fig, "--clip", (dir / "bad.bvh").string(), "--seconds", "1", "--out", o}, "bad.bvh", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--frames", (dir / "f").string(), "--view", "top"},
                   "--view", dir / "f");
  std::ofstream(dir / "file.txt") << "x";
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--frames", (dir / "file.txt").string()},
                   "not a folder", out);
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--out", (dir / "no" / "a.glb").string()},
                   "does not exist", dir / "no");
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--out", o, "--bogus"}, "bogus", out);
#ifndef FIGURINE_HAVE_ENGINE
  expectUsageError({"animate", fig, "--clip", "walk", "--seconds", "1", "--frames", (dir / "f").string()}, "no renderer",
                   dir / "f");
#endif
}

// A short, coarse dressed walk (cheap enough for the sanitizer build): exit 0, a report with
// both garments, finite figures, no explosion.
TEST(AnimateCli, ShortDressedWalkReports) {
  if (!animateAvailable()) GTEST_SKIP() << "this build's figurine does not register `animate` (apps/figurine/main.cpp)";
  const fs::path dir = scratchDir("animate_short");
  const fs::path rep = dir / "report.json";
  const CliResult r = runFigurine({"animate", defaultFemale(), "--clip", "walk", "--garment", "tshirt:38", "--garment",
                                   "skirt:38", "--seconds", "0.3", "--fps", "10", "--edge-cm", "8", "--threads", "1",
                                   "--report", rep.string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const nlohmann::json j = nlohmann::json::parse(readText(rep));
  EXPECT_EQ(j["frames"].get<int>(), 4);  // round(0.3 * 10) + 1
  ASSERT_EQ(j["garments"].size(), 2u);
  for (const auto& g : j["garments"]) {
    EXPECT_FALSE(g["exploded"].get<bool>()) << g.dump();
    EXPECT_GT(g["vertex_frames"].get<int>(), 0) << g.dump();
    EXPECT_GE(g["max_penetration_mm"].get<double>(), 0.0) << g.dump();
  }
}

#ifdef FIGURINE_HAVE_ENGINE



struct Played {
  nlohmann::json report;
  fs::path glb;
};

Played play(const std::string& name, const std::string& clip, const std::string& seconds) {
  const fs::path dir = scratchDir("animate_" + name);
  Played p;
  p.glb = dir / "a.glb";
  const fs::path rep = dir / "report.json";
  const CliResult r = runFigurine({"animate", defaultFemale(), "--clip", clip, "--garment", "tshirt:38", "--garment",
                                   "skirt:38", "--seconds", seconds, "--fps", "15", "--edge-cm", "5", "--out",
                                   p.glb.string(), "--report", rep.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("animate"), std::string::npos) << r.err;  // the progress bar
  if (r.exit_code == 0) p.report = nlohmann::json::parse(readText(rep));
  return p;
}

// The contract of issue 8: no garment vertex deeper inside the skinned body than the skin offset,
// none through a limb, no explosion. `tunnel_fraction` > 0 tolerates that share of vertex-frames
// (named where used, with the reason). MotionCheck flags a garment "exploded" above an edge ratio
// of 3.0; `max_edge_ratio` above 3 (named where used) bounds the stretch instead of that flag.
void expectGarmentsStayOn(const nlohmann::json& report, double tunnel_fraction = 0.0, double max_edge_ratio = 2.5) {
  ASSERT_TRUE(report.contains("garments")) << report.dump(2);
  ASSERT_EQ(report["garments"].size(), 2u);
  for (const auto& g : report["garments"]) {
    SCOPED_TRACE(g.dump());
    if (max_edge_ratio <= 3.0) {
      EXPECT_FALSE(g["exploded"].get<bool>());
    }
    EXPECT_LT(g["max_edge_ratio"].get<double>(), max_edge_ratio);
    const double frames = g["vertex_frames"].get<double>();
    ASSERT_GT(frames, 0.0);
    EXPECT_LE(g["tunnelled_vertex_frames"].get<double>(), tunnel_fraction * frames);
    if (tunnel_fraction == 0.0) {
      EXPECT_EQ(g["penetrating_vertex_frames"].get<int>(), 0);
      EXPECT_LE(g["max_penetration_mm"].get<double>(), g["skin_offset_mm"].get<double>() + 1e-3);
    } else {
      EXPECT_LE(g["penetrating_vertex_frames"].get<double>(), tunnel_fraction * frames);
    }
  }
}

TEST(AnimateCli, DressedWalkStaysOnAndExportsAPlayableGltf) {
  const Played p = play("walk", "walk", "1.1");
  // The full contract, strict: no vertex beyond the skin offset, none tunnelled, no explosion.
  // With the walk's arms carried 8 degrees from the vertical (until the seventh session) the hands
  // brushed the hips (2 mm inside at two frames) and the skirt failed this with 52 of 5,610
  // vertex-frames tunnelled, the T-shirt with 12; the walk now carries them at 13 degrees
  // (avatar/src/clips_generated.cpp, walkPose), 42 mm or more clear of the hips.
  expectGarmentsStayOn(p.report);
  EXPECT_EQ(p.report["clip"], "walk");
  EXPECT_EQ(p.report["frames"].get<int>(), 18);  // round(1.1 * 15) + 1
  for (const char* stage : {"sampling", "skinning", "collider", "cloth"})
    EXPECT_TRUE(p.report["timings_ms"].contains(stage)) << stage;

  auto doc = figurine::core::gltf::load(p.glb);
  ASSERT_TRUE(doc.isOk()) << doc.status().message();
  ASSERT_EQ(doc->animations.size(), 1u);
  const auto& anim = doc->animations[0];
  int weight_channels = 0, rotation_channels = 0;
  for (const auto& ch : anim.channels) {
    if (ch.path == figurine::core::gltf::AnimPath::kWeights) {
      ++weight_channels;
      EXPECT_EQ(ch.interpolation, figurine::core::gltf::AnimInterpolation::kStep);
      EXPECT_EQ(ch.times_s.size(), 18u);
      EXPECT_EQ(ch.values.size(), 18u * 18u);
    }
    if (ch.path == figurine::core::gltf::AnimPath::kRotation) ++rotation_channels;
  }
  EXPECT_EQ(weight_channels, 2);
  EXPECT_GT(rotation_channels, 10);
  int garments = 0;
  for (const auto& m : doc->meshes) {
    if (m.name != "tshirt" && m.name != "skirt") continue;
    ++garments;
    ASSERT_EQ(m.targets.size(), 18u) << m.name;
    EXPECT_FALSE(m.mesh.joints.empty()) << m.name << " is skinned to the body";
    // The cloth moves relative to the skinned garment: later frames carry non-zero deltas.
    float largest = 0.0f;
    for (const auto& d : m.targets.back().position_deltas) largest = std::max(largest, std::abs(d.x) + std::abs(d.y) + std::abs(d.z));
    EXPECT_GT(largest, 1e-3f) << m.name;
  }
  EXPECT_EQ(garments, 2);

  const fs::path tool = fs::path(FIGURINE_SOURCE_DIR) / "tools" / "node" / "validate_gltf.js";
  if (!fs::exists(fs::path(FIGURINE_SOURCE_DIR) / "tools" / "node" / "node_modules"))
    GTEST_SKIP() << "tools/node/node_modules missing: run the README set-up (npm install) to validate";
  if (std::system("node --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "node is not installed";
  const std::string cmd = "node '" + tool.string() + "' '" + p.glb.string() + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  pclose(pipe);
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["errors"].get<int>(), 0) << out;
}

// The full contract. The T-shirt cloth the upper arm presses onto the torso at spine_02 (2-7 of
// ~10,400 vertex-frames 3.2-3.8 mm deep in the fourth session) is solved against both surfaces by
// GarmentMotion's pinch pass (MotionOptions::resolve_pinches).
TEST(AnimateCli, DressedTurnStaysOn) { expectGarmentsStayOn(play("turn", "turn", "2").report); }

// Raising the arms: the full contract. The armpit, where skinning folds the body into itself,
// had 1 of 5,865 T-shirt vertex-frames across (tolerated at 0.1 % until the pinch pass; 0 of
// 7,981 since).
TEST(AnimateCli, DressedArmsRaisedStaysOn) { expectGarmentsStayOn(play("arms_raised", "arms_raised", "1.5").report); }

TEST(AnimateCli, RendersFrames) {
  const fs::path dir = scratchDir("animate_frames");
  const CliResult r = runFigurine({"animate", defaultFemale(), "--clip", "idle", "--seconds", "0.2", "--fps", "10",
                                   "--frames", (dir / "frames").string(), "--width", "96", "--height", "128", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png"})
    EXPECT_TRUE(fs::exists(dir / "frames" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_0003.png"));
}

#else

TEST(AnimateCli, NeedsTheEngine) {
  GTEST_SKIP() << "the dressed walk/turn/arms_raised contract tests and --frames need the engine build "
                  "(FIGURINE_BUILD_ENGINE=ON); too slow under the sanitizers";
}

#endif

}  // namespace
