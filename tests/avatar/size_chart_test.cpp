// Size charts: the built-in default chart, label lookup and the errors for malformed charts.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "avatar/size_chart.hpp"
#include "core/file_io.hpp"

namespace figurine::avatar {
namespace {

using M = MeasurementId;
size_t ix(M id) { return static_cast<size_t>(index(id)); }

TEST(SizeChart, BuiltinHasEveryDefaultSize) {
  const SizeChart& c = SizeChart::builtin();
  for (int s = 32; s <= 54; s += 2) EXPECT_TRUE(c.find(Sex::kFemale, std::to_string(s))) << s;
  for (int s = 42; s <= 62; s += 2) EXPECT_TRUE(c.find(Sex::kMale, std::to_string(s))) << s;
  for (const char* l : {"XS", "S", "M", "L", "XL", "XXL", "3XL"}) {
    EXPECT_TRUE(c.find(Sex::kFemale, l)) << l;
    EXPECT_TRUE(c.find(Sex::kMale, l)) << l;
  }
  for (const SizeEntry& e : c.entries()) {
    for (M id : {M::kChestGirth, M::kWaistGirth, M::kHipGirth, M::kBodyHeight}) {
      EXPECT_TRUE(e.value_cm[ix(id)]) << e.label << " " << measurementName(id);
    }
  }
}

TEST(SizeChart, BuiltinFollowsThePublicFacts) {
  const SizeChart& c = SizeChart::builtin();
  // Women: size = bust / 2 - 6, 168 cm; men: size = chest / 2.
  auto w38 = c.find(Sex::kFemale, "38");
  ASSERT_TRUE(w38);
  EXPECT_EQ(*w38->value_cm[ix(M::kChestGirth)], 88.0);
  EXPECT_EQ(*w38->value_cm[ix(M::kBodyHeight)], 168.0);
  auto m50 = c.find(Sex::kMale, "50");
  ASSERT_TRUE(m50);
  EXPECT_EQ(*m50->value_cm[ix(M::kChestGirth)], 100.0);
  // Letters are ranges; the centre is used. EN 13402-3 women's M = 90-98.
  auto wm = c.find(Sex::kFemale, "m");
  ASSERT_TRUE(wm);
  ASSERT_TRUE(wm->range_cm[ix(M::kChestGirth)]);
  EXPECT_EQ((*wm->range_cm[ix(M::kChestGirth)])[0], 90.0);
  EXPECT_EQ(*wm->value_cm[ix(M::kChestGirth)], 94.0);
  // Girths grow with the size.
  double last = 0;
  for (int s = 32; s <= 54; s += 2) {
    const double w = *c.find(Sex::kFemale, std::to_string(s))->value_cm[ix(M::kHipGirth)];
    EXPECT_GT(w, last);
    last = w;
  }
}

TEST(SizeChart, LabelAliasesAndUnknownLabelListsSizes) {
  const SizeChart& c = SizeChart::builtin();
  EXPECT_EQ(c.find(Sex::kMale, "2xl")->label, "XXL");
  EXPECT_EQ(c.find(Sex::kMale, "XXXL")->label, "3XL");
  auto r = c.find(Sex::kFemale, "39");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("size '39'"), std::string::npos);
  EXPECT_NE(r.status().message().find("32, 34"), std::string::npos) << r.status().message();
  EXPECT_FALSE(c.find(Sex::kMale, "32"));
}

TEST(SizeChart, EmbeddedCopyEqualsTheAssetFile) {
  auto file = core::readFileText(std::filesystem::path(FIGURINE_SOURCE_DIR) /
                                 "assets/size_charts/default.json");
  ASSERT_TRUE(file) << file.status().message();
  EXPECT_TRUE(*file == defaultSizeChartJson());
  auto loaded = SizeChart::load(std::filesystem::path(FIGURINE_SOURCE_DIR) /
                                "assets/size_charts/default.json");
  ASSERT_TRUE(loaded) << loaded.status().message();
  EXPECT_EQ(loaded->entries().size(), SizeChart::builtin().entries().size());
}

TEST(SizeChart, RetailerChartWithRanges) {
  auto c = SizeChart::parse(R"({"name": "shop", "sizes": [
      {"sex": "female", "label": "M", "chest_girth": [90, 98], "waist_girth": [74, 82.5],
       "hip_girth": [94.5, 100.5], "source": "shop website"},
      {"sex": "male", "label": 48, "chest_girth": 96}]})", "shop.json");
  ASSERT_TRUE(c) << c.status().message();
  EXPECT_EQ(c->name(), "shop");
  auto m = c->find(Sex::kFemale, "M");
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(*m->value_cm[ix(M::kWaistGirth)], 78.25);
  EXPECT_FALSE(m->value_cm[ix(M::kBodyHeight)]);
  EXPECT_TRUE(c->find(Sex::kMale, "48"));
}

void expectError(const std::string& json, const std::string& fragment) {
  auto c = SizeChart::parse(json, "c.json");
  ASSERT_FALSE(c) << json;
  EXPECT_NE(c.status().message().find(fragment), std::string::npos)
      << c.status().message() << "\n  expected: " << fragment;
  EXPECT_EQ(c.status().message().rfind("c.json: ", 0), 0u);
}

TEST(SizeChart, MalformedChartsNameTheKey) {
  expectError("{", "not valid JSON");
  expectError("[]", "must be a JSON object");
  expectError("{}", "missing key 'sizes'");
  expectError(R"({"sizes": []})", "sizes: must be a non-empty array");
  expectError(R"({"format": "other", "sizes": [1]})", "format");
  expectError(R"({"units": "inch", "sizes": [1]})", "units");
  expectError(R"({"sizes": [3]})", "sizes[0]: must be an object");
  expectError(R"({"sizes": [{"label": "M", "chest_girth": 90}]})", "sizes[0]: sex");
  expectError(R"({"sizes": [{"sex": "x", "label": "M", "chest_girth": 90}]})", "must be female or male");
  expectError(R"({"sizes": [{"sex": "male", "chest_girth": 90}]})", "missing key 'label'");
  expectError(R"({"sizes": [{"sex": "male", "label": true, "chest_girth": 90}]})", "label");
  expectError(R"({"sizes": [{"sex": "male", "label": "M"}]})", "gives no measurement");
  expectError(R"({"sizes": [{"sex": "male", "label": "M", "bust": 90}]})", "unknown measurement 'bust'");
  expectError(R"({"sizes": [{"sex": "male", "label": "M", "chest_girth": -90}]})", "chest_girth: -90");
  expectError(R"({"sizes": [{"sex": "male", "label": "M", "chest_girth": "90"}]})", "chest_girth");
  expectError(R"({"sizes": [{"sex": "male", "label": "M", "waist_girth": [80, 70]}]})",
              "(male M): waist_girth: [80,70]: min above max");
  expectError(R"({"sizes": [{"sex": "male", "label": "M", "waist_girth": [80]}]})", "waist_girth");
  expectError(R"({"sizes": [{"sex": "male", "label": "M", "chest_girth": 90},
                            {"sex": "male", "label": "m", "chest_girth": 92}]})", "appears twice");
}

// Random byte mutations of the default chart: every result is a chart or an error, never a crash
// (this test also runs under ASan + UBSan).
TEST(SizeChart, MutatedChartsNeverCrash) {
  const std::string base(defaultSizeChartJson());
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> pos(0, base.size() - 1);
  const char bytes[] = {'{', '}', '[', ']', ',', ':', '"', '-', '0', '9', 'e', ' ', '\\', '\0'};
  std::uniform_int_distribution<size_t> pick(0, sizeof bytes - 1);
  int parsed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string s = base;
    for (int k = 0; k < 1 + trial % 4; ++k) s[pos(rng)] = bytes[pick(rng)];
    if (trial % 10 == 0) s.resize(pos(rng));
    auto c = SizeChart::parse(s, "m.json");
    if (c) {
      ++parsed;
      for (const SizeEntry& e : c->entries()) EXPECT_FALSE(e.label.empty());
    } else {
      EXPECT_FALSE(c.status().message().empty());
    }
  }
  EXPECT_GT(parsed, 0);
}

TEST(SizeChart, MissingFileIsAnError) {
  auto c = SizeChart::load("/nonexistent/chart.json");
  ASSERT_FALSE(c);
  EXPECT_NE(c.status().message().find("/nonexistent/chart.json"), std::string::npos);
}

}  // namespace
}  // namespace figurine::avatar
