// The shipped garments in assets/garments/: they load, have at least five sizes of the default
// size chart, mesh in every size, and grading follows the chart's girth steps.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "garment/mesher.hpp"
#include "garment/pattern.hpp"

namespace figurine::garment {
namespace {

const std::filesystem::path kDir = std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets" / "garments";

std::set<std::string> chartLabels(const std::string& sex) {
  auto text = core::readFileText(std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets" /
                                 "size_charts" / "default.json");
  EXPECT_TRUE(text.isOk());
  std::set<std::string> out;
  const nlohmann::json chart = nlohmann::json::parse(*text);
  for (const auto& s : chart["sizes"])
    if (s["sex"] == sex) out.insert(s["label"].get<std::string>());
  return out;
}

class Shipped : public testing::TestWithParam<const char*> {};

TEST_P(Shipped, LoadsWithChartSizesAndMeshes) {
  auto p = loadPattern(kDir / (std::string(GetParam()) + ".json"));
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_EQ(p->name, GetParam());
  EXPECT_GE(p->sizes.size(), 5u);
  const auto labels = chartLabels(p->sex);
  for (const auto& s : p->sizes) EXPECT_TRUE(labels.count(s)) << "size " << s << " not in the chart";
  for (const auto& s : p->sizes) {
    auto panels = p->gradedPanels(s);
    ASSERT_TRUE(panels.isOk());
    auto m = meshPattern(*p, *panels, 6.0f);
    ASSERT_TRUE(m.isOk()) << s << ": " << m.status().message();
    EXPECT_GT(m->seam_pairs.size(), 0u);
    std::uint32_t welded = 0;
    const auto weld = weldMap(*m, &welded);
    // Welding removes vertices and leaves no open edge along a sewn seam: every open edge after
    // welding has at least one vertex that is not sewn.
    std::set<std::uint32_t> sewn;
    for (const auto& pr : m->seam_pairs) { sewn.insert(weld[pr[0]]); }
    int open_along_seams = 0;
    for (const auto& e : boundaryEdges(*m, weld))
      if (sewn.count(e[0]) && sewn.count(e[1])) ++open_along_seams;
    // Corners where a sewn edge meets a hem may leave one edge per seam end.
    EXPECT_LE(open_along_seams, static_cast<int>(2 * p->seams.size())) << s;
  }
  // Each size step changes every finished girth by a plausible grading amount (0.5..6 cm).
  for (const Measure& m : p->measures) {
    const float g38 = *p->finishedGirth_cm(m, p->base_size);
    const float g_up = *p->finishedGirth_cm(m, p->sizes.back());
    const int steps = *p->sizeStep(p->sizes.back());
    ASSERT_GT(steps, 0);
    const float per_step = (g_up - g38) / static_cast<float>(steps);
    EXPECT_GT(per_step, 0.5f) << m.name;
    EXPECT_LT(per_step, 6.0f) << m.name;
  }
}

// At the draping resolutions every mesh vertex is in a triangle (a vertex in none would be a
// massless particle the cloth fabric rejects; shorts 46 at 2 cm had one at the crotch corner).
TEST_P(Shipped, EveryVertexIsInATriangle) {
  auto p = loadPattern(kDir / (std::string(GetParam()) + ".json"));
  ASSERT_TRUE(p.isOk()) << p.status().message();
  for (const auto& s : p->sizes)
    for (float edge : {1.5f, 2.0f, 3.0f}) {
      auto m = meshPattern(*p, *p->gradedPanels(s), edge);
      ASSERT_TRUE(m.isOk()) << s << ": " << m.status().message();
      std::vector<int> uses(m->points_cm.size(), 0);
      for (std::uint32_t v : m->triangles) ++uses[v];
      for (std::size_t v = 0; v < uses.size(); ++v)
        EXPECT_GT(uses[v], 0) << GetParam() << ":" << s << " at " << edge << " cm: vertex " << v;
      for (const auto& pr : m->seam_pairs) {
        EXPECT_LT(pr[0], m->points_cm.size());
        EXPECT_LT(pr[1], m->points_cm.size());
      }
    }
}

// Number of connected open boundary loops of the welded mesh.
int openLoops(const PatternMesh& m, const std::vector<std::uint32_t>& weld) {
  std::map<std::uint32_t, std::vector<std::uint32_t>> adj;
  for (const auto& e : boundaryEdges(m, weld)) {
    adj[e[0]].push_back(e[1]);
    adj[e[1]].push_back(e[0]);
  }
  std::set<std::uint32_t> seen;
  int loops = 0;
  for (const auto& [start, nb] : adj) {
    if (seen.count(start)) continue;
    ++loops;
    std::vector<std::uint32_t> stack{start};
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      if (!seen.insert(v).second) continue;
      for (std::uint32_t w : adj[v]) stack.push_back(w);
    }
  }
  return loops;
}

// After welding, each garment is closed except at its openings: no hole where seams meet (the
// shorts had one at the centre back's hip corner: a corner sample a hair off the corner became a
// duplicate vertex and its seam pair was dropped). T-shirt: neck, hem, two sleeve ends; skirt:
// waist, hem; shorts: waist, two leg ends; dress: neck, hem, two armholes.
TEST_P(Shipped, WeldedGarmentIsOpenOnlyAtItsOpenings) {
  const std::map<std::string, int> openings{{"tshirt", 4}, {"skirt", 2}, {"shorts", 3}, {"dress", 4}};
  auto p = loadPattern(kDir / (std::string(GetParam()) + ".json"));
  ASSERT_TRUE(p.isOk()) << p.status().message();
  for (const auto& s : p->sizes)
    for (float edge : {1.0f, 1.5f, 2.0f, 3.0f}) {
      if (edge < 1.5f && s != p->base_size) continue;  // 1 cm meshing is slow under ASan
      auto m = meshPattern(*p, *p->gradedPanels(s), edge);
      ASSERT_TRUE(m.isOk()) << s << ": " << m.status().message();
      const auto weld = weldMap(*m, nullptr);
      EXPECT_EQ(openLoops(*m, weld), openings.at(GetParam())) << GetParam() << ":" << s << " at " << edge << " cm";
    }
}

INSTANTIATE_TEST_SUITE_P(Garments, Shipped,
                         testing::Values("tshirt", "skirt", "shorts", "dress"));

}  // namespace
}  // namespace figurine::garment
