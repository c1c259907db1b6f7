// Fuzzing of the avatar loaders with structure-aware JSON mutations (tests/common/json_mutator.hpp):
// the pool file's `extras` (planes, areas, landmarks, members) and the size-chart JSON. A mutated
// file is either rejected with a message or yields data whose invariants hold - and an accepted
// pool must then be usable: a figurine builder is created from it and builds a person, or fails
// with a message. Never a crash (ASan+UBSan run these too). Fixed seeds.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../common/json_mutator.hpp"
#include "avatar/figurine_builder.hpp"
#include "avatar/measurement_model.hpp"
#include "avatar/pool.hpp"
#include "avatar/size_chart.hpp"
#include "core/file_io.hpp"
#include "core/gltf.hpp"

namespace figurine::avatar {
namespace {
namespace fs = std::filesystem;

#if defined(__SANITIZE_ADDRESS__)
constexpr int kPoolCases = 16;
constexpr int kChartCases = 600;
#else
constexpr int kPoolCases = 60;
constexpr int kChartCases = 2000;
#endif

fs::path scratchDir() {
  const fs::path d = (fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path()) / ("figurine_loader_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// The committed female pool as a glTF document (its extras are what is mutated).
const core::gltf::Document& poolDocument() {
  static const core::gltf::Document doc = [] {
    core::Result<core::gltf::Document> d =
        core::gltf::load(fs::path(FIGURINE_SOURCE_DIR) / "assets" / "pools" / "female.glb");
    EXPECT_TRUE(d.isOk()) << d.status().message();
    return d.isOk() ? std::move(d).value() : core::gltf::Document{};
  }();
  return doc;
}

TEST(PoolFuzz, MutatedExtrasAreRejectedOrGiveAUsablePool) {
  const core::gltf::Document& good = poolDocument();
  ASSERT_FALSE(good.extras_json.empty());
  const fs::path file = scratchDir() / "mutated_pool.glb";
  // The unmutated document loads: the harness is sound.
  ASSERT_TRUE(core::gltf::save(good, file).isOk());
  ASSERT_TRUE(loadPool(file).isOk());

  FillInput in;
  in.sex = Sex::kFemale;
  in.size = SizeChart::builtin().find(Sex::kFemale, "38").value().value_cm;
  const FilledMeasurements person = fillMeasurements(in).value();
  {
    core::Result<Pool> p = loadPool(file);
    core::Result<FigurineBuilder> b = FigurineBuilder::create(*p);
    ASSERT_TRUE(b.isOk()) << b.status().message();
    core::Result<Figurine> f = b->build(person.value_cm);
    ASSERT_TRUE(f.isOk()) << f.status().message();
  }

  testing_util::JsonMutator mutator(1979u);
  int accepted = 0, rejected = 0, not_json = 0, built = 0;
  for (int i = 0; i < kPoolCases; ++i) {
    // Mutations that break the JSON syntax are cheap to reject and covered by the glTF fuzz test:
    // draw again (a few times) so that most cases reach the pool's own checks.
    std::string extras = mutator.mutate(good.extras_json);
    for (int retry = 0; retry < 8 && !nlohmann::json::accept(extras); ++retry)
      extras = mutator.mutate(good.extras_json);
    core::gltf::Document d = good;
    d.extras_json = std::move(extras);
    if (!core::gltf::save(d, file).isOk()) {  // save() refuses extras that are not JSON
      ++not_json;
      continue;
    }
    core::Result<Pool> pool = loadPool(file);
    if (!pool.isOk()) {
      ++rejected;
      ASSERT_FALSE(pool.status().message().empty());
      continue;
    }
    ++accepted;
    ASSERT_TRUE(pool->validate().isOk()) << "case " << i << ": " << pool->validate().message();
    core::Result<FigurineBuilder> builder = FigurineBuilder::create(*pool);
    if (!builder.isOk()) {
      ASSERT_FALSE(builder.status().message().empty());
      continue;
    }
    core::Result<Figurine> fig = builder->build(person.value_cm);
    if (fig.isOk()) {
      ++built;
    } else {
      ASSERT_FALSE(fig.status().message().empty());
    }
  }
  fs::remove(file);
  std::printf("pool extras: %d accepted (%d built), %d rejected, %d not JSON\n", accepted, built, rejected,
              not_json);
  EXPECT_GT(rejected, kPoolCases / 5);
  EXPECT_GT(accepted, 0);
}

TEST(SizeChartFuzz, MutatedChartsAreRejectedOrConsistent) {
  const core::Result<std::string> text =
      core::readFileText(fs::path(FIGURINE_SOURCE_DIR) / "assets" / "size_charts" / "default.json");
  ASSERT_TRUE(text.isOk()) << text.status().message();
  ASSERT_TRUE(SizeChart::parse(*text, "default.json").isOk());
  testing_util::JsonMutator mutator(40u);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < kChartCases; ++i) {
    const std::string s = mutator.mutate(*text);
    core::Result<SizeChart> chart = SizeChart::parse(s, "mutated.json");
    if (!chart.isOk()) {
      ++rejected;
      ASSERT_FALSE(chart.status().message().empty());
      ASSERT_NE(chart.status().message().find("mutated.json"), std::string::npos)
          << "the error must name the file: " << chart.status().message();
      continue;
    }
    ++accepted;
    // Every size of an accepted chart has finite, positive values and ordered ranges, and is found
    // by its label.
    for (const SizeEntry& e : chart->entries()) {
      ASSERT_TRUE(chart->find(e.sex, e.label).isOk()) << e.label << " in case " << i;
      for (int m = 0; m < kMeasurementCount; ++m) {
        if (e.value_cm[m]) {
          ASSERT_TRUE(std::isfinite(*e.value_cm[m]) && *e.value_cm[m] > 0.0) << e.label;
        }
        if (e.range_cm[m]) {
          ASSERT_LE((*e.range_cm[m])[0], (*e.range_cm[m])[1]) << e.label;
        }
      }
    }
  }
  std::printf("size charts: %d accepted, %d rejected\n", accepted, rejected);
  EXPECT_GT(rejected, kChartCases / 5);
  EXPECT_GT(accepted, kChartCases / 50);
}

}  // namespace
}  // namespace figurine::avatar
