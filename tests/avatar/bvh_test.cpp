// BVH parser: the hand-written fixtures in tests/data/bvh, the shipped CMU files (skipped with a
// message without ../shared/data), malformed files and random mutations (never a crash).
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "avatar/bvh.hpp"
#include "core/file_io.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;

fs::path fixture(const std::string& name) {
  return fs::path(FIGURINE_SOURCE_DIR) / "tests/data/bvh" / name;
}

std::string sharedData() {
  if (const char* e = std::getenv("FIGURINE_SHARED_DATA"); e != nullptr && *e != '\0') return e;
  return FIGURINE_SHARED_DATA;
}

TEST(Bvh, ParsesTheSmallFixture) {
  auto m = loadBvh(fixture("valid_small.bvh"));
  ASSERT_TRUE(m.isOk()) << m.status().message();
  ASSERT_EQ(m->joints.size(), 3u);
  EXPECT_EQ(m->joints[0].name, "Hips");
  EXPECT_EQ(m->joints[1].parent, 0);
  EXPECT_EQ(m->joints[2].name, "Leg");
  EXPECT_EQ(m->channel_count, 12);
  EXPECT_EQ(m->joints[1].first_channel, 6);
  EXPECT_EQ(m->joints[2].first_channel, 9);
  EXPECT_EQ(m->joints[1].channels[0], BvhChannel::kXrotation);
  EXPECT_TRUE(m->joints[2].has_end_site);
  EXPECT_FLOAT_EQ(m->joints[2].end_site.y, -8.0f);
  EXPECT_EQ(m->frame_count, 3);
  EXPECT_FLOAT_EQ(m->frame_time_s, 0.5f);
  // "+10.5", "-4e-1" and ".5" are numbers.
  EXPECT_FLOAT_EQ(m->value(2, 1), 10.5f);
  EXPECT_FLOAT_EQ(m->value(2, 2), -0.4f);
  EXPECT_FLOAT_EQ(m->value(2, 11), 0.5f);
  EXPECT_FLOAT_EQ(m->localTranslation(0, 1).z, 2.0f);
  EXPECT_FLOAT_EQ(m->localTranslation(1, 1).y, 5.0f);  // offset, no position channels
}

TEST(Bvh, RotationChannelsApplyInFileOrder) {
  auto m = loadBvh(fixture("valid_small.bvh"));
  ASSERT_TRUE(m.isOk());
  // Frame 1: Hips Zrotation 90 only -> +x goes to +y.
  glm::vec3 v = m->localRotation(0, 1) * glm::vec3(1, 0, 0);
  EXPECT_NEAR(v.y, 1.0f, 1e-5f);
  // Frame 2: Hips "Zrotation Yrotation Xrotation" = (0, 90, 0) -> Ry(90); Chest "X Z Y" =
  // (0, 30, 0) -> Rz(30); Leg "Z X Y" = (0, 0, 0.5) -> Ry(0.5).
  v = m->localRotation(0, 2) * glm::vec3(1, 0, 0);
  EXPECT_NEAR(v.z, -1.0f, 1e-5f);
  v = m->localRotation(1, 2) * glm::vec3(1, 0, 0);
  EXPECT_NEAR(v.y, std::sin(glm::radians(30.0f)), 1e-5f);
  // Order matters: Rz(90) then Rx(45) applied as Rz * Rx (frame 1 of the Chest is X=45 only).
  const glm::quat q = m->localRotation(1, 1);
  const glm::quat ex = glm::angleAxis(glm::radians(45.0f), glm::vec3(1, 0, 0));
  EXPECT_NEAR(std::fabs(glm::dot(q, ex)), 1.0f, 1e-5f);
}

struct BadCase {
  const char* file;
  const char* needle;
};

class BvhMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(BvhMalformed, IsRejectedWithAClearMessage) {
  const BadCase c = GetParam();
  auto m = loadBvh(fixture(c.file));
  ASSERT_FALSE(m.isOk()) << c.file;
  EXPECT_EQ(m.status().code(), core::StatusCode::kParseError) << m.status().message();
  EXPECT_NE(m.status().message().find(c.needle), std::string::npos) << m.status().message();
  EXPECT_NE(m.status().message().find(c.file), std::string::npos) << m.status().message();
  EXPECT_NE(m.status().message().find("line "), std::string::npos) << m.status().message();
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BvhMalformed,
    ::testing::Values(BadCase{"missing_motion.bvh", "missing MOTION"},
                      BadCase{"bad_channel_count.bvh", "declares 3 channels but item 3"},
                      BadCase{"channel_count_range.bvh", "must be between 0 and 6"},
                      BadCase{"unknown_channel.bvh", "'Wrotation'"},
                      BadCase{"non_number.bvh", "'two' is not a finite number"},
                      BadCase{"nan_value.bvh", "'nan' is not a finite number"},
                      BadCase{"wrong_frame_count.bvh", "Frames = 4 but the file has 3"},
                      BadCase{"short_frame.bvh", "has 11 values"},
                      BadCase{"zero_frame_time.bvh", "must be above 0"},
                      BadCase{"unbalanced.bvh", "missing '}'"},
                      BadCase{"duplicate_joint.bvh", "used twice"}),
    [](const ::testing::TestParamInfo<BadCase>& p) {
      std::string n = p.param.file;
      for (char& c : n)
        if (c == '.') c = '_';
      return n;
    });

TEST(Bvh, RejectsEmptyAndOtherText) {
  EXPECT_FALSE(parseBvh("").isOk());
  EXPECT_FALSE(parseBvh("HIERARCHY").isOk());
  EXPECT_FALSE(parseBvh("ply\nformat ascii 1.0\n").isOk());
  EXPECT_FALSE(parseBvh("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 0\n"
                        "Frame Time: 0.1\n")
                   .isOk());
  auto missing = loadBvh(fixture("does_not_exist.bvh"));
  ASSERT_FALSE(missing.isOk());
  EXPECT_EQ(missing.status().code(), core::StatusCode::kNotFound);
}

TEST(Bvh, AcceptsAByteOrderMarkAndCrlf) {
  auto text = core::readFileText(fixture("valid_small.bvh"));
  ASSERT_TRUE(text.isOk());
  std::string crlf = "\xEF\xBB\xBF";
  for (char c : *text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  auto m = parseBvh(crlf);
  ASSERT_TRUE(m.isOk()) << m.status().message();
  EXPECT_EQ(m->frame_count, 3);
  EXPECT_FLOAT_EQ(m->value(2, 11), 0.5f);
}

TEST(Bvh, LimitsBoundMemory) {
  auto text = core::readFileText(fixture("valid_small.bvh"));
  ASSERT_TRUE(text.isOk());
  BvhLimits tight;
  tight.max_values = 20;  // 3 frames x 12 channels = 36
  auto m = parseBvh(*text, tight);
  ASSERT_FALSE(m.isOk());
  EXPECT_NE(m.status().message().find("exceeds the limit"), std::string::npos);
  tight = {};
  tight.max_joints = 2;
  EXPECT_FALSE(parseBvh(*text, tight).isOk());
}

// Random byte and token mutations of the valid fixture: each is either parsed into a consistent
// motion or rejected with a parse error; never a crash (ASan/UBSan run this too).
TEST(Bvh, FuzzedMutationsNeverCrash) {
  auto text = core::readFileText(fixture("valid_small.bvh"));
  ASSERT_TRUE(text.isOk());
  std::mt19937 rng(20261212u);
  const std::string alphabet = "0123456789.-+eE {}\n\tMOTIONFrames:JOINTEnd SiteCHANNELS nan";
  int accepted = 0, rejected = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string s = *text;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t pos = rng() % s.size();
      switch (rng() % 5) {
        case 0: s[pos] = alphabet[rng() % alphabet.size()]; break;
        case 1: s.erase(pos, 1 + rng() % 8); break;
        case 2: s.insert(pos, 1, alphabet[rng() % alphabet.size()]); break;
        case 3: s.resize(pos); break;                         // truncation
        case 4: s.insert(pos, s.substr(rng() % s.size(), 12)); break;  // duplication
      }
    }
    auto m = parseBvh(s);
    if (m.isOk()) {
      ++accepted;
      ASSERT_EQ(m->frames.size(),
                static_cast<std::size_t>(m->frame_count) * static_cast<std::size_t>(m->channel_count));
      for (std::size_t j = 0; j < m->joints.size(); ++j)
        ASSERT_LT(m->joints[j].parent, static_cast<int>(j));
    } else {
      ++rejected;
      ASSERT_EQ(m.status().code(), core::StatusCode::kParseError) << m.status().message();
      ASSERT_FALSE(m.status().message().empty());
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(accepted, 0);
}

TEST(Bvh, ParsesTheShippedCmuFiles) {
  const fs::path root = fs::path(sharedData()) / "mocap";
  if (sharedData().empty() || !fs::exists(root))
    GTEST_SKIP() << "shared data not found (FIGURINE_SHARED_DATA = '" << sharedData()
                 << "'): CMU BVH files under mocap/ are needed for this test";
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().extension() != ".bvh") continue;
    ++files;
    auto m = loadBvh(e.path());
    ASSERT_TRUE(m.isOk()) << m.status().message();
    EXPECT_EQ(m->joints[0].name, "Hips") << e.path();
    EXPECT_EQ(m->joints.size(), 31u) << e.path();  // cmu_mb joints
    EXPECT_EQ(m->channel_count, 6 + 30 * 3) << e.path();
    EXPECT_NEAR(m->frame_time_s, 1.0f / 120.0f, 1e-5f) << e.path();
    for (const char* j : {"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftArm", "RightForeArm", "Head"})
      EXPECT_GE(m->find(j), 0) << j << " in " << e.path();
    // Hip height of a standing adult: 17-20 units of 1/0.45 inch = 0.96-1.13 m.
    const float hip_m = m->value(0, 1) * kCmuBvhUnitM;
    EXPECT_GT(hip_m, 0.8f) << e.path();
    EXPECT_LT(hip_m, 1.2f) << e.path();
  }
  EXPECT_GE(files, 2);
}

}  // namespace
}  // namespace figurine::avatar
