// The compiled-in tables are exactly what tools/fit_measurements fits from the ANSUR II training
// files, and the fit itself behaves (classes, coefficients, covariance) on known data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "avatar/measurement_fit.hpp"
#include "avatar/size_chart.hpp"
#include "avatar/size_chart_fit.hpp"
#include "core/file_io.hpp"

namespace figurine::avatar {
namespace {

std::filesystem::path ansurFolder() {
  const char* env = std::getenv("FIGURINE_SHARED_DATA");
  return std::filesystem::path(env && *env ? env : FIGURINE_SHARED_DATA) / "anthropometry/ansur2";
}

TEST(MeasurementTables, RegeneratingFromTheSurveyGivesTheCommittedTable) {
  if (!std::filesystem::exists(ansurFolder() / "ANSUR_II_FEMALE_train.csv")) {
    GTEST_SKIP() << "ANSUR II data not found in " << ansurFolder()
                 << " (set FIGURINE_SHARED_DATA to the shared data folder)";
  }
  auto subjects = readAnsurTraining(ansurFolder());
  ASSERT_TRUE(subjects) << subjects.status().message();
  auto tables = fitMeasurementTables(*subjects);
  ASSERT_TRUE(tables) << tables.status().message();
  auto committed = core::readFileText(std::filesystem::path(FIGURINE_SOURCE_DIR) /
                                      "avatar/src/measurement_tables.inc");
  ASSERT_TRUE(committed) << committed.status().message();
  EXPECT_TRUE(*committed == formatMeasurementTables(*tables))
      << "avatar/src/measurement_tables.inc is stale: rerun tools/fit_measurements";
  // The default chart and its embedded copy are regenerated from the same fit.
  const std::string chart = generateDefaultSizeChartJson(*tables);
  auto chart_file = core::readFileText(std::filesystem::path(FIGURINE_SOURCE_DIR) /
                                       "assets/size_charts/default.json");
  ASSERT_TRUE(chart_file) << chart_file.status().message();
  EXPECT_TRUE(*chart_file == chart)
      << "assets/size_charts/default.json is stale: rerun tools/fit_measurements";
  auto embedded = core::readFileText(std::filesystem::path(FIGURINE_SOURCE_DIR) /
                                     "avatar/src/size_chart_default.inc");
  ASSERT_TRUE(embedded);
  EXPECT_TRUE(*embedded == embedSizeChartJson(chart));
  // The compiled-in copy matches the fresh fit (to the printed precision).
  const MeasurementTables& d = defaultMeasurementTables();
  for (size_t sx = 0; sx < 2; ++sx) {
    for (size_t j = 0; j < kMeasurementCount; ++j) {
      EXPECT_NEAR(d.paper.coefficient[sx][0][j], tables->paper.coefficient[sx][0][j], 1e-9);
      EXPECT_NEAR(d.percentiles.p50[sx][j], tables->percentiles.p50[sx][j], 1e-4);
    }
    EXPECT_EQ(d.subject_count[sx][0], tables->subject_count[sx][0]);
  }
}

// Synthetic subjects where m_j = 0.5 · chest_girth exactly (for the horizontal ones) and
// 0.25 · body_height (vertical): the fit must find those ratios.
std::vector<Subject> synthetic() {
  std::vector<Subject> out;
  for (int k = 0; k < 400; ++k) {
    Subject s;
    s.subject_id = k;
    s.sex = k % 2 ? Sex::kMale : Sex::kFemale;
    s.age_years = 17 + ((k / 2) * 5) % 42;
    const double height = 150 + (k * 13) % 40;
    const double chest = 80 + (k * 17) % 30;
    const double waist = 70 + (k * 11) % 30;
    const double hip = 90 + (k * 19) % 30;
    const double arm = 50 + (k * 23) % 15;
    for (int j = 0; j < kMeasurementCount; ++j) {
      s.value_cm[static_cast<size_t>(j)] = isVertical(measurementAt(j)) ? 0.25 * height : 0.5 * chest;
    }
    s.value_cm[static_cast<size_t>(index(MeasurementId::kBodyHeight))] = height;
    s.value_cm[static_cast<size_t>(index(MeasurementId::kChestGirth))] = chest;
    s.value_cm[static_cast<size_t>(index(MeasurementId::kWaistGirth))] = waist;
    s.value_cm[static_cast<size_t>(index(MeasurementId::kHipGirth))] = hip;
    s.value_cm[static_cast<size_t>(index(MeasurementId::kArmLength))] = arm;
    out.push_back(s);
  }
  return out;
}

TEST(MeasurementFit, FindsExactRatiosAndMains) {
  auto t = fitMeasurementTables(synthetic());
  ASSERT_TRUE(t) << t.status().message();
  EXPECT_EQ(t->paper.main[static_cast<size_t>(index(MeasurementId::kNeckGirth))], MeasurementId::kChestGirth);
  EXPECT_EQ(t->paper.main[static_cast<size_t>(index(MeasurementId::kKneeHeight))], MeasurementId::kBodyHeight);
  for (size_t c = 0; c < kAgeClassCount; ++c) {
    EXPECT_NEAR(t->paper.coefficient[1][c][static_cast<size_t>(index(MeasurementId::kNeckGirth))], 0.5, 1e-12);
    EXPECT_NEAR(t->paper.coefficient[0][c][static_cast<size_t>(index(MeasurementId::kFootLength))], 0.25, 1e-12);
  }
  // ln(neck) = ln(0.5) + ln(chest): equal variances, correlation 1.
  const size_t n = static_cast<size_t>(index(MeasurementId::kNeckGirth));
  const size_t c = static_cast<size_t>(index(MeasurementId::kChestGirth));
  const auto& cov = t->stat.covariance[0];
  EXPECT_NEAR(cov[n * StatModel::kDim + n], cov[c * StatModel::kDim + c], 1e-12);
  EXPECT_NEAR(cov[n * StatModel::kDim + c], cov[c * StatModel::kDim + c], 1e-12);
  EXPECT_NEAR(t->stat.mean[0][n], t->stat.mean[0][c] + std::log(0.5), 1e-12);
  // Deterministic output.
  EXPECT_EQ(formatMeasurementTables(*t), formatMeasurementTables(*fitMeasurementTables(synthetic())));
}

TEST(MeasurementFit, TooFewSubjectsInAClassIsAnError) {
  auto few = synthetic();
  few.resize(30);
  auto t = fitMeasurementTables(few);
  ASSERT_FALSE(t);
  EXPECT_NE(t.status().message().find("at least 10"), std::string::npos);
}

TEST(MeasurementFit, MalformedCsvNamesLineAndColumn) {
  const auto dir = std::filesystem::temp_directory_path() / "figurine_measurement_fit_test";
  std::filesystem::create_directories(dir);
  std::string header = "SubjectId";
  std::string row = "1";
  for (const MeasurementInfo& m : measurementCatalogue()) {
    header += std::string(",") + m.ansur_column;
    row += m.id == MeasurementId::kCalfGirth ? ",abc" : ",500";
  }
  header += ",Gender,Age\n";
  row += ",Female,30\n";
  ASSERT_TRUE(core::writeFileAtomic(dir / "bad.csv", header + row));
  auto r = readAnsurCsv(dir / "bad.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("bad.csv:2: calfcircumference = 'abc'"), std::string::npos)
      << r.status().message();
  ASSERT_TRUE(core::writeFileAtomic(dir / "nohead.csv", "SubjectId,stature\n1,1700\n"));
  auto h = readAnsurCsv(dir / "nohead.csv");
  ASSERT_FALSE(h);
  EXPECT_NE(h.status().message().find("no column"), std::string::npos);
  EXPECT_FALSE(readAnsurCsv(dir / "missing.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace figurine::avatar
