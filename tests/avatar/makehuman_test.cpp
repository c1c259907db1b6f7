// MakeHuman import from ../shared/data/makehuman (skipped with a message when absent): units,
// body-only vertices, members, skeleton, normalised weights, planes and a round trip.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "avatar/makehuman.hpp"

namespace figurine::avatar {
namespace {

namespace fs = std::filesystem;

fs::path makehumanDir() {
  const char* env = std::getenv("FIGURINE_SHARED_DATA");
  fs::path base = env && *env ? fs::path(env) : fs::path(FIGURINE_SHARED_DATA);
  return base / "makehuman";
}

#define REQUIRE_MAKEHUMAN()                                                                   \
  if (!fs::exists(makehumanDir() / "data" / "3dobjs" / "base.obj"))                           \
  GTEST_SKIP() << "MakeHuman assets not found at " << makehumanDir()                          \
               << " (set FIGURINE_SHARED_DATA to the reference data folder)"

class Makehuman : public ::testing::TestWithParam<Sex> {};

TEST_P(Makehuman, ImportsAValidPool) {
  REQUIRE_MAKEHUMAN();
  MakehumanImportOptions o;
  o.dir = makehumanDir();
  o.sex = GetParam();
  core::Result<Pool> p = importMakehuman(o);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_TRUE(p->validate().isOk());
  EXPECT_EQ(p->mesh.vertexCount(), 13380u);  // body only, helpers dropped
  EXPECT_GE(p->members.size(), 3u);
  EXPECT_EQ(p->members[p->base_member].name, "average");
  EXPECT_GE(p->skeleton.find("upperarm_l"), 0);
  EXPECT_EQ(p->skeleton.bones.size(), 53u);
  // Decimetres became metres: a standing adult of 1.5-1.9 m on the floor.
  float lo = 1e9f, hi = -1e9f;
  for (const glm::vec3& q : p->mesh.positions) {
    lo = std::min(lo, q.y);
    hi = std::max(hi, q.y);
  }
  EXPECT_NEAR(lo, 0.0f, 1e-5f);
  EXPECT_GT(hi - lo, 1.5f);
  EXPECT_LT(hi - lo, 1.95f);
  for (std::size_t i = 0; i < p->mesh.vertexCount(); ++i) {
    const glm::vec4 w = p->mesh.weights[i];
    ASSERT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-5f);
  }
  // Closed at the eye sockets: every directed edge once, each with its twin.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  const auto& ix = p->mesh.indices;
  for (std::size_t t = 0; t < ix.size(); t += 3)
    for (int k = 0; k < 3; ++k) ++directed[{ix[t + k], ix[t + (k + 1) % 3]}];
  std::size_t open_edges = 0, doubled = 0;
  for (const auto& [e, n] : directed) {
    if (n > 1) ++doubled;
    if (!directed.count({e.second, e.first})) ++open_edges;
  }
  EXPECT_EQ(open_edges, 0u) << "boundary edges left open";
  EXPECT_EQ(doubled, 0u) << "edges used twice in one direction";
  // Thin is smaller than thick at the girth planes that the weight targets (and, for the neck
  // and wrists, the measure targets) move.
  for (const char* name : {"waist", "hip", "thigh_l", "upper_arm_l", "neck", "wrist_l"}) {
    const int pi = p->findPlane(name);
    ASSERT_GE(pi, 0) << name;
    const double thin = p->measurePlane(p->planes[pi], p->members[p->findMember("thin")].positions).girth_m;
    const double avg = p->measurePlane(p->planes[pi], p->members[p->findMember("average")].positions).girth_m;
    const double thick = p->measurePlane(p->planes[pi], p->members[p->findMember("thick")].positions).girth_m;
    EXPECT_LT(thin, avg) << name;
    EXPECT_LT(avg, thick) << name;
    EXPECT_GT(avg, std::string(name) == "wrist_l" ? 0.10 : 0.15) << name;  // metres
  }
  // The iliocristale sits on the left flank above the omphalion (ANSUR II medians: 1.5 / 0.7 cm
  // for women / men) and at least 5 mm off its height; the lateral malleolus at ANSUR's ratio to
  // the knee height (a 2-6 % of stature height: 3-11 cm).
  const int ilio = p->findLandmark("iliocristale_l"), omph = p->findLandmark("omphalion");
  const int ankle = p->findLandmark("ankle_l");
  ASSERT_GE(ilio, 0);
  ASSERT_GE(omph, 0);
  ASSERT_GE(ankle, 0);
  const glm::vec3 pi = p->mesh.positions[p->landmarks[ilio].vertex];
  const float above = pi.y - p->mesh.positions[p->landmarks[omph].vertex].y;
  EXPECT_GE(above, 0.005f);
  EXPECT_LT(above, 0.04f);
  EXPECT_GT(pi.x, 0.1f);
  EXPECT_GT(p->mesh.normals[p->landmarks[ilio].vertex].x, 0.9f);
  const glm::vec3 pa = p->mesh.positions[p->landmarks[ankle].vertex];
  EXPECT_GT(pa.y, 0.03f);
  EXPECT_LT(pa.y, 0.11f);
  EXPECT_GT(p->mesh.normals[p->landmarks[ankle].vertex].x, 0.9f);
  const double height = p->verticalValue(p->vertical[0], p->members[1].positions);
  EXPECT_NEAR(height, hi - lo, 1e-4);
  // A round trip through the file format.
  const fs::path f = fs::path(FIGURINE_BINARY_DIR) / "test_scratch" / ("mh_" + std::string(sexName(GetParam())) + ".glb");
  fs::create_directories(f.parent_path());
  ASSERT_TRUE(savePool(*p, f).isOk());
  core::Result<Pool> q = loadPool(f);
  ASSERT_TRUE(q.isOk()) << q.status().message();
  EXPECT_EQ(q->members.size(), p->members.size());
}

INSTANTIATE_TEST_SUITE_P(Sexes, Makehuman, ::testing::Values(Sex::kFemale, Sex::kMale),
                         [](const auto& tp) { return std::string(sexName(tp.param)); });

TEST(MakehumanImport, MissingFolderIsNamed) {
  MakehumanImportOptions o;
  o.dir = "/nonexistent/makehuman";
  core::Result<Pool> p = importMakehuman(o);
  ASSERT_FALSE(p.isOk());
  EXPECT_NE(p.status().message().find("/nonexistent/makehuman"), std::string::npos);
}

}  // namespace
}  // namespace figurine::avatar
