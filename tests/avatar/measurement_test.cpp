// The measurement catalogue and the paper's method (Grabbe 2003 §3) on small hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "avatar/measurement.hpp"
#include "avatar/measurement_model.hpp"

namespace figurine::avatar {
namespace {

using M = MeasurementId;
constexpr double kTol = 1e-9;

size_t ix(M id) { return static_cast<size_t>(index(id)); }

TEST(MeasurementCatalogue, HasThirtySixUniqueNamesFifteenVertical) {
  std::set<std::string> names;
  std::set<std::string> columns;
  int vertical = 0;
  for (const MeasurementInfo& m : measurementCatalogue()) {
    names.insert(m.name);
    columns.insert(m.ansur_column);
    vertical += m.kind == MeasurementKind::kVertical;
    EXPECT_GT(std::string(m.definition).size(), 10u) << m.name;
  }
  EXPECT_EQ(names.size(), 36u);
  EXPECT_EQ(columns.size(), 36u);
  EXPECT_EQ(vertical, 15);
  EXPECT_STREQ(measurementInfo(M::kWaistHeight).ansur_column, "waistheightomphalion");
  EXPECT_STREQ(measurementInfo(M::kHipGirth).ansur_column, "buttockcircumference");
}

TEST(MeasurementCatalogue, NameLookupAndSuggestion) {
  EXPECT_EQ(findMeasurement("thigh_girth"), M::kThighGirth);
  EXPECT_FALSE(findMeasurement("thigh"));
  auto r = measurementByName("wasit_girth");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), core::StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("waist_girth"), std::string::npos);
  for (const MeasurementInfo& m : measurementCatalogue()) {
    EXPECT_EQ(findMeasurement(m.name), m.id);
  }
}

TEST(MeasurementCatalogue, MandatorySetSexAndAge) {
  EXPECT_TRUE(isMandatory(M::kArmLength));
  EXPECT_FALSE(isMandatory(M::kNeckGirth));
  EXPECT_EQ(*parseSex("Female"), Sex::kFemale);
  EXPECT_EQ(*parseSex("m"), Sex::kMale);
  EXPECT_FALSE(parseSex("other"));
  EXPECT_EQ(ageClassFor(std::nullopt), AgeClass::kAll);
  EXPECT_EQ(ageClassFor(17.0), AgeClass::k17to24);
  EXPECT_EQ(ageClassFor(34.9), AgeClass::k25to34);
  EXPECT_EQ(ageClassFor(35.0), AgeClass::k35to44);
  EXPECT_EQ(ageClassFor(80.0), AgeClass::k45to58);
  EXPECT_EQ(formatCm(118.0), "118");
  EXPECT_EQ(formatCm(92.46), "92.5");
}

TEST(PaperTable, ClassesNeverCrossTheVerticalHorizontalDivide) {
  const PaperTable& t = defaultMeasurementTables().paper;
  for (int j = 0; j < kMeasurementCount; ++j) {
    const M mj = measurementAt(j);
    EXPECT_TRUE(isMandatory(t.main[ix(mj)])) << measurementName(mj);
    EXPECT_EQ(isVertical(mj), isVertical(t.main[ix(mj)])) << measurementName(mj);
    for (int sx = 0; sx < 2; ++sx) {
      for (int c = 0; c < kAgeClassCount; ++c) {
        const double a = t.coefficient[static_cast<size_t>(sx)][static_cast<size_t>(c)][ix(mj)];
        EXPECT_GT(a, 0.0);
        if (isMandatory(mj)) {
          EXPECT_EQ(a, 1.0);
        }
      }
    }
  }
}

// A table with round coefficients for the female, all-ages class:
//   chest class: shoulder_girth 1.1, upper_arm_girth 0.3, shoulder_width 0.4, chest_width 0.3,
//   chest_depth 0.25;  body_height class: shoulder 0.8, waist 0.6, knee 0.3, ankle 0.05.
PaperTable roundTable() {
  PaperTable t = defaultMeasurementTables().paper;
  auto set = [&](M id, M main, double a) {
    t.main[ix(id)] = main;
    t.coefficient[0][0][ix(id)] = a;
  };
  set(M::kShoulderGirth, M::kChestGirth, 1.1);
  set(M::kUpperArmGirth, M::kChestGirth, 0.3);
  set(M::kShoulderWidth, M::kChestGirth, 0.4);
  set(M::kChestWidth, M::kChestGirth, 0.3);
  set(M::kChestDepth, M::kChestGirth, 0.25);
  set(M::kShoulderHeight, M::kBodyHeight, 0.8);
  set(M::kWaistHeight, M::kBodyHeight, 0.6);
  set(M::kKneeHeight, M::kBodyHeight, 0.3);
  set(M::kAnkleHeight, M::kBodyHeight, 0.05);
  return t;
}

// Every class main known and modifiable (as from a size), nothing fixed.
PaperState sizeState() {
  PaperState s;
  auto give = [&](M id, double v) {
    s.value_cm[ix(id)] = v;
    s.known[ix(id)] = true;
    s.source[ix(id)] = MeasurementSource::kSize;
  };
  give(M::kBodyHeight, 170);
  give(M::kChestGirth, 100);
  give(M::kWaistGirth, 80);
  give(M::kHipGirth, 100);
  give(M::kArmLength, 60);
  return s;
}

void fix(PaperState& s, M id, double v) {
  s.value_cm[ix(id)] = v;
  s.known[ix(id)] = true;
  s.fixed[ix(id)] = true;
  s.source[ix(id)] = MeasurementSource::kEntered;
}

TEST(PaperMethod, HorizontalCase1Eq1FromTheMain) {
  PaperState s = sizeState();
  fix(s, M::kChestGirth, 100);
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderGirth)], 110.0, kTol);
  EXPECT_NEAR(s.value_cm[ix(M::kChestWidth)], 30.0, kTol);
  EXPECT_NEAR(s.value_cm[ix(M::kChestDepth)], 25.0, kTol);
  EXPECT_EQ(s.source[ix(M::kChestDepth)], MeasurementSource::kPredicted);
  EXPECT_EQ(s.value_cm[ix(M::kChestGirth)], 100.0);
}

TEST(PaperMethod, HorizontalCase2MainIsGeometricMeanOfFixedSubordinates) {
  PaperState s = sizeState();  // chest_girth 100 from the size: modifiable
  fix(s, M::kChestWidth, 33);  // 33 / 0.3 = 110
  fix(s, M::kChestDepth, 24);  // 24 / 0.25 = 96
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  const double main = std::sqrt(110.0 * 96.0);
  EXPECT_NEAR(s.value_cm[ix(M::kChestGirth)], main, kTol);
  EXPECT_EQ(s.source[ix(M::kChestGirth)], MeasurementSource::kAdapted);
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderGirth)], 1.1 * main, kTol);  // eq. 1 from the new main
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderWidth)], 0.4 * main, kTol);
  EXPECT_EQ(s.value_cm[ix(M::kChestWidth)], 33.0);
  EXPECT_EQ(s.value_cm[ix(M::kChestDepth)], 24.0);
}

TEST(PaperMethod, HorizontalCase2AlsoAnchorsAnUnknownMain) {
  PaperState s = sizeState();
  s.known[ix(M::kChestGirth)] = false;
  fix(s, M::kChestWidth, 33);
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  EXPECT_NEAR(s.value_cm[ix(M::kChestGirth)], 110.0, kTol);
  EXPECT_EQ(s.source[ix(M::kChestGirth)], MeasurementSource::kPredicted);
}

TEST(PaperMethod, HorizontalCase3Eq3WeightsByTheAngleBetweenLines) {
  PaperState s = sizeState();
  fix(s, M::kChestGirth, 100);
  fix(s, M::kChestWidth, 33);  // 10 % above eq. 1 (30)
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  // shoulder_width is a width like chest_width: α = 0°, the full 10 %.
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderWidth)], 40.0 * 1.1, kTol);
  EXPECT_EQ(s.source[ix(M::kShoulderWidth)], MeasurementSource::kAdapted);
  // chest_depth and shoulder_girth are at 90°: unchanged (eq. 1).
  EXPECT_NEAR(s.value_cm[ix(M::kChestDepth)], 25.0, kTol);
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderGirth)], 110.0, kTol);
  EXPECT_EQ(s.source[ix(M::kChestDepth)], MeasurementSource::kPredicted);
}

TEST(PaperMethod, HorizontalCase3ArmGirthAtFortyFiveDegrees) {
  EXPECT_NEAR(measurementLineAngleDeg(M::kUpperArmGirth, M::kShoulderGirth), 45.0, 1e-9);
  EXPECT_NEAR(measurementLineAngleDeg(M::kChestWidth, M::kChestDepth), 90.0, 1e-9);
  EXPECT_NEAR(measurementLineAngleDeg(M::kWaistGirth, M::kHipGirth), 0.0, 1e-9);
  PaperState s = sizeState();
  fix(s, M::kChestGirth, 100);
  fix(s, M::kShoulderGirth, 121);  // 10 % above eq. 1 (110)
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  EXPECT_NEAR(s.value_cm[ix(M::kUpperArmGirth)], 30.0 * (1.0 + 0.1 * std::sqrt(0.5)), 1e-9);
  EXPECT_NEAR(paperEq3(0.3, 100, 1.1, 121, 45.0), 30.0 * (1.0 + 0.1 * std::sqrt(0.5)), 1e-9);
}

TEST(PaperMethod, MainAndTwoFixedSubordinatesIsAnErrorNamingThem) {
  PaperState s = sizeState();
  fix(s, M::kChestGirth, 100);
  fix(s, M::kChestWidth, 33);
  fix(s, M::kChestDepth, 24);
  const core::Status st = adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.code(), core::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("chest_width and chest_depth"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("chest_girth"), std::string::npos);
}

TEST(PaperMethod, VerticalWithoutFixedSubordinatesIsEq1) {
  PaperState s = sizeState();
  fix(s, M::kBodyHeight, 170);
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderHeight)], 136.0, kTol);
  EXPECT_NEAR(s.value_cm[ix(M::kAnkleHeight)], 8.5, kTol);
  EXPECT_EQ(s.source[ix(M::kShoulderHeight)], MeasurementSource::kPredicted);
}

TEST(PaperMethod, VerticalInterpolatesBetweenFixedNeighboursAndSentinel) {
  PaperState s = sizeState();
  fix(s, M::kBodyHeight, 170);
  fix(s, M::kWaistHeight, 110);  // a = 0.6 (eq. 1 would give 102)
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  // knee (0.3) between the sentinel (0, 0) and waist (0.6, 110): t = 0.5 → 55 (eqs. 4–6).
  EXPECT_NEAR(s.value_cm[ix(M::kKneeHeight)], 55.0, kTol);
  // shoulder (0.8) between waist (0.6, 110) and the main (1, 170): t = 0.5 → 140.
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderHeight)], 140.0, kTol);
  EXPECT_NEAR(s.value_cm[ix(M::kAnkleHeight)], 110.0 * 0.05 / 0.6, kTol);
  EXPECT_EQ(s.source[ix(M::kKneeHeight)], MeasurementSource::kAdapted);
}

TEST(PaperMethod, VerticalModifiableMainFromTheLongestFixedSubordinate) {
  PaperState s = sizeState();  // body_height 170 from the size
  fix(s, M::kWaistHeight, 110);
  fix(s, M::kKneeHeight, 50);
  ASSERT_TRUE(adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s));
  const double main = 110.0 / 0.6;
  EXPECT_NEAR(s.value_cm[ix(M::kBodyHeight)], main, kTol);
  EXPECT_EQ(s.source[ix(M::kBodyHeight)], MeasurementSource::kAdapted);
  EXPECT_NEAR(s.value_cm[ix(M::kShoulderHeight)], 110.0 + 0.5 * (main - 110.0), kTol);
  EXPECT_NEAR(s.value_cm[ix(M::kAnkleHeight)], 50.0 * 0.05 / 0.3, kTol);  // sentinel–knee
  EXPECT_EQ(s.value_cm[ix(M::kKneeHeight)], 50.0);
}

TEST(PaperMethod, UnanchoredClassIsAnError) {
  PaperState s = sizeState();
  s.known[ix(M::kArmLength)] = false;
  const core::Status st = adaptPaper(roundTable(), Sex::kFemale, AgeClass::kAll, s);
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("arm_length"), std::string::npos);
}

}  // namespace
}  // namespace figurine::avatar
