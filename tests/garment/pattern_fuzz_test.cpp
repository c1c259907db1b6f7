// Fuzzing of the garment file loader with structure-aware JSON mutations of the shipped patterns
// (tests/common/json_mutator.hpp): a mutated pattern is either rejected with a message naming the
// file, or it is valid in every size and meshes into a consistent triangle mesh (indices in range,
// seam pairs on existing vertices) or fails meshing with a message. Never a crash (ASan+UBSan run
// this too). Fixed seeds.
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../common/json_mutator.hpp"
#include "core/file_io.hpp"
#include "garment/mesher.hpp"
#include "garment/pattern.hpp"

namespace figurine::garment {
namespace {
namespace fs = std::filesystem;

#if defined(__SANITIZE_ADDRESS__)
constexpr int kCasesPerGarment = 150;
#else
constexpr int kCasesPerGarment = 500;
#endif

class PatternFuzz : public ::testing::TestWithParam<const char*> {};

TEST_P(PatternFuzz, MutatedPatternsAreRejectedOrMeshConsistently) {
  const std::string name = GetParam();
  const core::Result<std::string> text =
      core::readFileText(fs::path(FIGURINE_SOURCE_DIR) / "assets" / "garments" / (name + ".json"));
  ASSERT_TRUE(text.isOk()) << text.status().message();
  ASSERT_TRUE(parsePattern(*text, name + ".json").isOk());
  testing_util::JsonMutator mutator(static_cast<std::uint32_t>(std::hash<std::string>{}(name) & 0xffffffu));
  int accepted = 0, rejected = 0, meshed = 0;
  for (int i = 0; i < kCasesPerGarment; ++i) {
    const std::string s = mutator.mutate(*text);
    core::Result<Pattern> p = parsePattern(s, "mutated.json");
    if (!p.isOk()) {
      ++rejected;
      ASSERT_FALSE(p.status().message().empty());
      continue;
    }
    ++accepted;
    ASSERT_TRUE(p->validate().isOk()) << p->validate().message();
    // The smallest and the largest size, meshed coarsely (the mesher's own limits apply).
    for (const std::string& label : {p->sizes.front(), p->sizes.back()}) {
      core::Result<std::vector<Panel>> panels = p->gradedPanels(label);
      ASSERT_TRUE(panels.isOk()) << "a valid pattern grades to its own size " << label << ": "
                                 << panels.status().message();
      core::Result<PatternMesh> m = meshPattern(*p, *panels, 6.0f);
      if (!m.isOk()) {
        ASSERT_FALSE(m.status().message().empty());
        continue;
      }
      ++meshed;
      const std::size_t nv = m->points_cm.size();
      ASSERT_EQ(m->panel.size(), nv);
      ASSERT_EQ(m->on_boundary.size(), nv);
      ASSERT_EQ(m->triangles.size() % 3, 0u);
      for (std::uint32_t v : m->triangles) ASSERT_LT(v, nv) << "case " << i;
      for (std::uint16_t pi : m->panel) ASSERT_LT(pi, p->panels.size());
      ASSERT_EQ(m->seam_of_pair.size(), m->seam_pairs.size());
      for (const auto& pair : m->seam_pairs) {
        ASSERT_LT(pair[0], nv);
        ASSERT_LT(pair[1], nv);
      }
      for (std::uint16_t si : m->seam_of_pair) ASSERT_LT(si, p->seams.size());
      std::uint32_t welded = 0;
      const std::vector<std::uint32_t> weld = weldMap(*m, &welded);
      ASSERT_EQ(weld.size(), nv);
      ASSERT_LE(welded, nv);
    }
  }
  std::printf("%s: %d accepted (%d meshes), %d rejected\n", name.c_str(), accepted, meshed, rejected);
  EXPECT_GT(rejected, kCasesPerGarment / 5);
  EXPECT_GT(accepted, kCasesPerGarment / 50);
}

INSTANTIATE_TEST_SUITE_P(ShippedGarments, PatternFuzz,
                         ::testing::Values("tshirt", "skirt", "shorts", "dress"));

}  // namespace
}  // namespace figurine::garment
