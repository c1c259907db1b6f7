// Verification rules (Grabbe 2003 §3.3, end): each rule has a case that triggers it, and the
// survey itself passes every rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "avatar/measurement_fit.hpp"
#include "avatar/measurement_model.hpp"

namespace figurine::avatar {
namespace {

using M = MeasurementId;
size_t ix(M id) { return static_cast<size_t>(index(id)); }

// The survey medians for women: a person who passes every rule.
std::array<double, kMeasurementCount> medianWoman() {
  return defaultMeasurementTables().percentiles.p50[0];
}

std::string firstViolation(const std::array<double, kMeasurementCount>& v, Sex sex = Sex::kFemale) {
  const core::Status st = verifyMeasurements(sex, v);
  return st ? std::string() : st.message();
}

TEST(MeasurementVerification, MedianPersonPasses) {
  EXPECT_EQ(firstViolation(medianWoman()), "");
  EXPECT_EQ(firstViolation(defaultMeasurementTables().percentiles.p50[1], Sex::kMale), "");
}

TEST(MeasurementVerification, VerticalOrderNamesBothValues) {
  auto v = medianWoman();
  v[ix(M::kChestHeight)] = 118;
  v[ix(M::kWaistHeight)] = 120;
  EXPECT_EQ(firstViolation(v), "waist_height = 120 cm must be below chest_height = 118 cm");
}

TEST(MeasurementVerification, EveryOrderRuleTriggers) {
  const std::pair<M, M> pairs[] = {
      {M::kCervicaleHeight, M::kBodyHeight}, {M::kShoulderHeight, M::kCervicaleHeight},
      {M::kChestHeight, M::kShoulderHeight}, {M::kWaistHeight, M::kChestHeight},
      {M::kIliacCrestHeight, M::kChestHeight}, {M::kHipHeight, M::kWaistHeight},
      {M::kHipHeight, M::kIliacCrestHeight}, {M::kKneeHeight, M::kCrotchHeight},
      {M::kAnkleHeight, M::kKneeHeight}, {M::kUpperArmLength, M::kArmLength},
      {M::kForearmLength, M::kArmLength}, {M::kHandLength, M::kArmLength},
      {M::kWristGirth, M::kForearmGirth}, {M::kWristGirth, M::kUpperArmGirth},
      {M::kAnkleGirth, M::kCalfGirth}, {M::kCalfGirth, M::kThighGirth},
      {M::kLowerThighGirth, M::kThighGirth}, {M::kNeckGirth, M::kChestGirth},
      {M::kNeckGirth, M::kShoulderGirth}};
  for (auto [lower, upper] : pairs) {
    auto v = medianWoman();
    v[ix(lower)] = v[ix(upper)];  // equal is already a violation (strictly below)
    bool found = false;
    for (const Violation& viol : findViolations(Sex::kFemale, v)) {
      if (viol.involved.size() == 2 && viol.involved[0] == lower && viol.involved[1] == upper) {
        found = true;
        EXPECT_NE(viol.message.find(std::string(measurementName(lower)) + " = "), std::string::npos);
        EXPECT_NE(viol.message.find("must be below " + std::string(measurementName(upper))),
                  std::string::npos) << viol.message;
      }
    }
    EXPECT_TRUE(found) << measurementName(lower) << " vs " << measurementName(upper);
  }
}

TEST(MeasurementVerification, CrotchAboveHipHasATolerance) {
  auto v = medianWoman();
  v[ix(M::kCrotchHeight)] = v[ix(M::kHipHeight)] + 1.0;  // within 1.5 cm: allowed
  EXPECT_EQ(firstViolation(v), "");
  v[ix(M::kCrotchHeight)] = v[ix(M::kHipHeight)] + 2.0;
  EXPECT_NE(firstViolation(v).find("crotch_height"), std::string::npos);
  EXPECT_NE(firstViolation(v).find("+ 1.5 cm"), std::string::npos);
}

TEST(MeasurementVerification, WidthAndDepthAtMostHalfTheGirth) {
  for (M part : {M::kChestWidth, M::kWaistDepth, M::kHipWidth}) {
    auto v = medianWoman();
    const M girth = part == M::kChestWidth ? M::kChestGirth
                    : part == M::kWaistDepth ? M::kWaistGirth : M::kHipGirth;
    v[ix(part)] = v[ix(girth)] / 2.0 + 1.0;
    bool found = false;
    for (const Violation& viol : findViolations(Sex::kFemale, v)) {
      if (viol.message.find(std::string(measurementName(part)) + " = ") == 0 &&
          viol.message.find("must be at most " + std::string(measurementName(girth)) + " / 2") !=
              std::string::npos) {
        found = true;
      }
    }
    EXPECT_TRUE(found) << measurementName(part);
  }
}

TEST(MeasurementVerification, GirthMustFitTheEllipseOfWidthAndDepth) {
  auto v = medianWoman();
  v[ix(M::kWaistGirth)] = 0.8 * 3.14159 * (v[ix(M::kWaistWidth)] + v[ix(M::kWaistDepth)]) / 2.0;
  EXPECT_NE(firstViolation(v).find("ellipse perimeter"), std::string::npos) << firstViolation(v);
  v = medianWoman();
  v[ix(M::kHipWidth)] = 20;
  v[ix(M::kHipDepth)] = 15;
  bool found = false;
  for (const Violation& viol : findViolations(Sex::kFemale, v)) {
    found = found || viol.message.rfind("hip_girth = ", 0) == 0;
  }
  EXPECT_TRUE(found);
}

TEST(MeasurementVerification, PlausibleRangePerSex) {
  auto v = medianWoman();
  v[ix(M::kHeadGirth)] = 120;
  EXPECT_NE(firstViolation(v).find("head_girth = 120 cm: outside the plausible range for women"),
            std::string::npos) << firstViolation(v);
  v = medianWoman();
  v[ix(M::kFootLength)] = 12;
  EXPECT_NE(firstViolation(v).find("foot_length = 12 cm"), std::string::npos);
  const auto [lo, hi] = plausibleRange(defaultMeasurementTables(), Sex::kMale, M::kBodyHeight);
  EXPECT_NEAR(lo, defaultMeasurementTables().percentiles.p001[1][0] * 0.85, 1e-9);
  EXPECT_NEAR(hi, defaultMeasurementTables().percentiles.p999[1][0] * 1.15, 1e-9);
}

TEST(MeasurementVerification, NonFiniteIsRejected) {
  auto v = medianWoman();
  v[ix(M::kCalfGirth)] = std::nan("");
  EXPECT_FALSE(verifyMeasurements(Sex::kFemale, v));
}

std::filesystem::path ansurFolder() {
  const char* env = std::getenv("FIGURINE_SHARED_DATA");
  return std::filesystem::path(env && *env ? env : FIGURINE_SHARED_DATA) / "anthropometry/ansur2";
}

TEST(MeasurementVerification, EverySurveySubjectPassesEveryRule) {
  if (!std::filesystem::exists(ansurFolder() / "ANSUR_II_MALE_train.csv")) {
    GTEST_SKIP() << "ANSUR II data not found in " << ansurFolder()
                 << " (set FIGURINE_SHARED_DATA to the shared data folder)";
  }
  auto subjects = readAnsurTraining(ansurFolder());
  ASSERT_TRUE(subjects) << subjects.status().message();
  ASSERT_EQ(subjects->size(), 1614u + 3277u);
  int failures = 0;
  for (const Subject& s : *subjects) {
    const core::Status st = verifyMeasurements(s.sex, s.value_cm);
    if (!st && ++failures <= 5) ADD_FAILURE() << "subject " << s.subject_id << ": " << st.message();
  }
  EXPECT_EQ(failures, 0);
}

}  // namespace
}  // namespace figurine::avatar
