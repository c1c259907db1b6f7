// The statistical method: Gaussian conditioning on a hand-computed case, invariants of the fill
// (entered values exact, sd shrinks with knowledge, never against the verification rules), and
// the fill driver for both methods.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"

namespace figurine::avatar {
namespace {

using M = MeasurementId;
size_t ix(M id) { return static_cast<size_t>(index(id)); }
constexpr int D = StatModel::kDim;

// Independent log-values with variance 0.01, except ln body_height and ln cervicale_height
// with covariance 0.008.
StatModel toyModel() {
  StatModel m;
  for (size_t sx = 0; sx < 2; ++sx) {
    for (int j = 0; j < D; ++j) {
      m.mean[sx][static_cast<size_t>(j)] = j == StatModel::kAgeIndex ? 30.0 : std::log(50.0);
      m.covariance[sx][static_cast<size_t>(j * D + j)] = j == StatModel::kAgeIndex ? 100.0 : 0.01;
    }
    m.mean[sx][ix(M::kBodyHeight)] = std::log(170.0);
    m.mean[sx][ix(M::kCervicaleHeight)] = std::log(145.0);
    m.covariance[sx][ix(M::kBodyHeight) * D + ix(M::kCervicaleHeight)] = 0.008;
    m.covariance[sx][ix(M::kCervicaleHeight) * D + ix(M::kBodyHeight)] = 0.008;
  }
  return m;
}

TEST(StatModel, ConditioningMatchesTheHandComputedGaussian) {
  std::array<std::optional<double>, kMeasurementCount> known{};
  known[ix(M::kBodyHeight)] = 170.0 * std::exp(0.1);
  auto p = predictStat(toyModel(), Sex::kFemale, known, std::nullopt);
  ASSERT_TRUE(p) << p.status().message();
  // μ = ln 145 + (0.008 / 0.01) · 0.1;  σ² = 0.01 − 0.008² / 0.01 = 0.0036.
  const double mu = std::log(145.0) + 0.08;
  const double var = 0.0036;
  EXPECT_NEAR(p->value_cm[ix(M::kCervicaleHeight)], std::exp(mu), 1e-9);
  EXPECT_NEAR(p->sd_cm[ix(M::kCervicaleHeight)], std::exp(mu + var / 2) * std::sqrt(std::expm1(var)), 1e-9);
  // Uncorrelated measurements stay at the prior median with the prior sd.
  EXPECT_NEAR(p->value_cm[ix(M::kNeckGirth)], 50.0, 1e-9);
  EXPECT_NEAR(p->sd_cm[ix(M::kNeckGirth)], 50.0 * std::exp(0.005) * std::sqrt(std::expm1(0.01)), 1e-9);
  EXPECT_EQ(p->value_cm[ix(M::kBodyHeight)], 170.0 * std::exp(0.1));
  EXPECT_EQ(p->sd_cm[ix(M::kBodyHeight)], 0.0);
}

TEST(StatModel, NothingKnownGivesThePriorMedian) {
  auto p = predictStat(toyModel(), Sex::kMale, {}, std::nullopt);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->value_cm[ix(M::kBodyHeight)], 170.0, 1e-9);
}

TEST(StatModel, SdShrinksAsMoreIsKnown) {
  const StatModel& model = defaultMeasurementTables().stat;
  std::array<std::optional<double>, kMeasurementCount> known{};
  auto p0 = predictStat(model, Sex::kFemale, known, std::nullopt);
  known[ix(M::kBodyHeight)] = 168;
  auto p1 = predictStat(model, Sex::kFemale, known, std::nullopt);
  known[ix(M::kHipGirth)] = 99;
  auto p2 = predictStat(model, Sex::kFemale, known, 30.0);
  ASSERT_TRUE(p0 && p1 && p2);
  for (M id : {M::kCrotchHeight, M::kThighGirth, M::kHipWidth}) {
    EXPECT_LE(p1->sd_cm[ix(id)], p0->sd_cm[ix(id)] + 1e-12) << measurementName(id);
    EXPECT_LE(p2->sd_cm[ix(id)], p1->sd_cm[ix(id)] + 1e-12) << measurementName(id);
  }
  EXPECT_LT(p1->sd_cm[ix(M::kCrotchHeight)], 0.6 * p0->sd_cm[ix(M::kCrotchHeight)]);
}

FillInput sizeInput(Sex sex, const char* label, FillMethod method) {
  FillInput in;
  in.sex = sex;
  in.method = method;
  in.size = SizeChart::builtin().find(sex, label)->value_cm;
  return in;
}

TEST(FillMeasurements, DefaultPersonBothMethods) {
  for (FillMethod method : {FillMethod::kPaper, FillMethod::kStat}) {
    auto f = fillMeasurements(sizeInput(Sex::kFemale, "38", method));
    ASSERT_TRUE(f) << f.status().message();
    EXPECT_EQ(f->value(M::kChestGirth), 88.0);
    EXPECT_EQ(f->source[ix(M::kChestGirth)], MeasurementSource::kSize);
    EXPECT_EQ(f->source[ix(M::kNeckGirth)], MeasurementSource::kPredicted);
    EXPECT_TRUE(verifyMeasurements(Sex::kFemale, f->value_cm));
    EXPECT_EQ(f->sd_cm[ix(M::kNeckGirth)].has_value(), method == FillMethod::kStat);
    EXPECT_FALSE(f->sd_cm[ix(M::kChestGirth)]);
    EXPECT_GT(f->value(M::kArmLength), 45.0);
  }
}

// With the five mandatory measurements entered and nothing else, the paper method is eq. 1 with
// the compiled-in coefficients of the person's sex and age class.
TEST(FillMeasurements, PaperFromTheMandatorySetIsEq1) {
  FillInput in;
  in.sex = Sex::kMale;
  in.age_years = 40;
  in.method = FillMethod::kPaper;
  const auto& p50 = defaultMeasurementTables().percentiles.p50[1];
  for (M id : kMandatoryMeasurements) in.entered[ix(id)] = p50[ix(id)];
  auto f = fillMeasurements(in);
  ASSERT_TRUE(f) << f.status().message();
  EXPECT_EQ(f->age_class, AgeClass::k35to44);
  const PaperTable& t = defaultMeasurementTables().paper;
  for (int j = 0; j < kMeasurementCount; ++j) {
    const M id = measurementAt(j);
    if (isMandatory(id)) {
      EXPECT_EQ(f->source[ix(id)], MeasurementSource::kEntered);
      continue;
    }
    const double a = t.coefficient[1][static_cast<size_t>(AgeClass::k35to44)][ix(id)];
    EXPECT_NEAR(f->value(id), a * p50[ix(t.main[ix(id)])], 1e-9) << measurementName(id);
    EXPECT_EQ(f->source[ix(id)], MeasurementSource::kPredicted);
  }
  EXPECT_TRUE(f->notes.empty());
}

TEST(FillMeasurements, EnteredValuesWinOverTheSize) {
  for (FillMethod method : {FillMethod::kPaper, FillMethod::kStat}) {
    FillInput in = sizeInput(Sex::kFemale, "38", method);
    in.entered[ix(M::kWaistGirth)] = 70.0;
    in.entered[ix(M::kBodyHeight)] = 175.0;
    auto f = fillMeasurements(in);
    ASSERT_TRUE(f) << f.status().message();
    EXPECT_EQ(f->value(M::kWaistGirth), 70.0);
    EXPECT_EQ(f->value(M::kBodyHeight), 175.0);
    EXPECT_EQ(f->source[ix(M::kWaistGirth)], MeasurementSource::kEntered);
    EXPECT_EQ(f->value(M::kHipGirth), 99.0);
  }
}

TEST(FillMeasurements, PaperCase2AdaptsTheSizeMain) {
  FillInput in = sizeInput(Sex::kFemale, "38", FillMethod::kPaper);
  const M width = M::kWaistWidth;
  ASSERT_EQ(defaultMeasurementTables().paper.main[ix(width)], M::kWaistGirth);
  in.entered[ix(width)] = 30.0;
  auto f = fillMeasurements(in);
  ASSERT_TRUE(f) << f.status().message();
  const double a = defaultMeasurementTables().paper.coefficient[0][0][ix(width)];
  EXPECT_NEAR(f->value(M::kWaistGirth), 30.0 / a, 1e-9);
  EXPECT_EQ(f->source[ix(M::kWaistGirth)], MeasurementSource::kAdapted);
}

TEST(FillMeasurements, PaperForbiddenCaseIsAnError) {
  FillInput in = sizeInput(Sex::kFemale, "38", FillMethod::kPaper);
  in.entered[ix(M::kWaistGirth)] = 80.0;
  in.entered[ix(M::kWaistWidth)] = 28.0;
  in.entered[ix(M::kWaistDepth)] = 20.0;
  auto f = fillMeasurements(in);
  ASSERT_FALSE(f);
  EXPECT_NE(f.status().message().find("waist_width and waist_depth"), std::string::npos);
  in.method = FillMethod::kStat;  // any subset is fine for the statistical method
  EXPECT_TRUE(fillMeasurements(in));
}

TEST(FillMeasurements, ContradictoryEntriesAreAnError) {
  FillInput in;
  in.entered[ix(M::kWaistHeight)] = 120.0;
  in.entered[ix(M::kChestHeight)] = 118.0;
  for (FillMethod method : {FillMethod::kPaper, FillMethod::kStat}) {
    in.method = method;
    auto f = fillMeasurements(in);
    ASSERT_FALSE(f);
    EXPECT_NE(f.status().message().find("waist_height = 120 cm must be below chest_height = 118 cm"),
              std::string::npos) << f.status().message();
  }
}

TEST(FillMeasurements, InputValidation) {
  FillInput in;
  in.entered[ix(M::kWaistGirth)] = -3;
  EXPECT_NE(fillMeasurements(in).status().message().find("waist_girth = -3 cm: must be positive"),
            std::string::npos);
  in.entered[ix(M::kWaistGirth)] = 400;
  EXPECT_NE(fillMeasurements(in).status().message().find("outside the plausible range"),
            std::string::npos);
  in.entered[ix(M::kWaistGirth)] = std::nan("");
  EXPECT_FALSE(fillMeasurements(in));
  in.entered[ix(M::kWaistGirth)] = 80;
  in.age_years = 12;
  EXPECT_NE(fillMeasurements(in).status().message().find("age = 12"), std::string::npos);
  in.age_years = 70;  // above the survey: the oldest class, with a note
  auto f = fillMeasurements(in);
  ASSERT_TRUE(f) << f.status().message();
  EXPECT_EQ(f->age_class, AgeClass::k45to58);
  ASSERT_FALSE(f->notes.empty());
}

// Random subsets of a plausible person's measurements, with random scale noise: the
// statistical fill keeps entered values exact and never breaks a verification rule.
TEST(FillMeasurements, StatNeverContradictsTheRules) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> noise(0.93, 1.07);
  std::bernoulli_distribution pick(0.15);
  int ok = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Sex sex = trial % 2 ? Sex::kMale : Sex::kFemale;
    FillInput in;
    in.sex = sex;
    in.method = FillMethod::kStat;
    if (trial % 3 == 0) in.age_years = 20 + trial % 40;
    for (int j = 0; j < kMeasurementCount; ++j) {
      if (pick(rng)) {
        in.entered[static_cast<size_t>(j)] =
            defaultMeasurementTables().percentiles.p50[static_cast<size_t>(sex)][static_cast<size_t>(j)] * noise(rng);
      }
    }
    auto f = fillMeasurements(in);
    if (!f) continue;  // contradictory random entries are allowed to fail, with a message
    EXPECT_FALSE(f.status().message().size());
    ++ok;
    EXPECT_TRUE(verifyMeasurements(sex, f->value_cm)) << verifyMeasurements(sex, f->value_cm).message();
    for (int j = 0; j < kMeasurementCount; ++j) {
      if (in.entered[static_cast<size_t>(j)]) {
        EXPECT_EQ(f->value_cm[static_cast<size_t>(j)], *in.entered[static_cast<size_t>(j)]);
      }
    }
  }
  EXPECT_GT(ok, 200);
}

}  // namespace
}  // namespace figurine::avatar
