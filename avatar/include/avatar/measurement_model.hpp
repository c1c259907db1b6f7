// Completing a person's 36 measurements from a few entered ones and/or a clothing size:
// the paper's method (Grabbe 2003 §3: eq. 1 coefficients, equivalence classes, the §3.3
// adaptation cases and the verification) and a statistical method (a Gaussian on log-values per
// sex, conditioned on whatever is known, with a standard deviation for every prediction).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avatar/measurement.hpp"
#include "avatar/measurement_tables.hpp"

namespace figurine::avatar {

/// Where a completed value comes from.
enum class MeasurementSource : std::uint8_t {
  kEntered,    ///< given by the user; never changed (χ = 1 in Grabbe 2003 §3.3)
  kSize,       ///< taken from the size chart; may be adapted when the user fixes others
  kPredicted,  ///< computed: eq. 1 (paper) or the conditional median (stat)
  kAdapted,    ///< changed by the §3.3 adaptation or clamped to a verification rule
};

/// "entered", "size", "predicted", "adapted".
const char* sourceName(MeasurementSource source);

/// How the missing measurements are computed.
enum class FillMethod : std::uint8_t {
  kPaper,  ///< Grabbe 2003 §3: eq. 1 + adaptation (needs each class anchored; see fill)
  kStat,   ///< conditional Gaussian on log-values per sex (StatModel)
};

/// The default method, chosen by 5-fold cross-validated accuracy (bench/README.md, "Measurement
/// model accuracy"): the statistical method has the lower median error in every setting.
inline constexpr FillMethod kDefaultFillMethod = FillMethod::kStat;

/// Whether the statistical method conditions on the age (when one is given). Chosen by the
/// same cross-validation (see bench/README.md).
inline constexpr bool kStatConditionsOnAge = true;

/// "paper" / "stat".
const char* fillMethodName(FillMethod method);
/// Parses "paper" / "stat"; kInvalidArgument naming the value otherwise.
core::Result<FillMethod> parseFillMethod(std::string_view text);

/// What is known about a person.
struct FillInput {
  Sex sex = Sex::kFemale;
  /// Age in years, 17–120 (above 58, the last survey class is used); nullopt: all ages pooled.
  std::optional<double> age_years;
  /// Entered (fixed) values in cm, by measurement index.
  std::array<std::optional<double>, kMeasurementCount> entered{};
  /// Values from a size chart in cm (modifiable), by measurement index. Entered values win.
  std::array<std::optional<double>, kMeasurementCount> size{};
  FillMethod method = kDefaultFillMethod;

  /// Checks finiteness, positivity, the age and the plausible range of every given value;
  /// the message names the measurement, the value and the rule.
  core::Status validate(const MeasurementTables& tables = defaultMeasurementTables()) const;
};

/// A complete person.
struct FilledMeasurements {
  Sex sex = Sex::kFemale;
  std::optional<double> age_years;
  AgeClass age_class = AgeClass::kAll;
  FillMethod method = kDefaultFillMethod;
  std::array<double, kMeasurementCount> value_cm{};
  std::array<MeasurementSource, kMeasurementCount> source{};
  /// Standard deviation (cm) of each predicted value under the statistical model; nullopt for
  /// entered and size values and for the paper method.
  std::array<std::optional<double>, kMeasurementCount> sd_cm{};
  /// Things the user should know (a clamped prediction, an age outside the survey, ...).
  std::vector<std::string> notes;

  double value(MeasurementId id) const { return value_cm[static_cast<size_t>(index(id))]; }
};

/// Completes all 36 measurements. Paper method: every class main that is neither known (entered
/// or size) nor implied by a fixed member of its class (case 2) is first predicted by the
/// statistical model (the paper has no rule for a missing mandatory measurement; a note says
/// so), then §3.3 adapts each class and any verification failure is an error. Stat method: the
/// Gaussian is conditioned on every entered and size value (and the age); a prediction that
/// breaks a verification rule is clamped to it (source kAdapted, with a note); entered values
/// that break a rule together are an error.
core::Result<FilledMeasurements> fillMeasurements(
    const FillInput& input, const MeasurementTables& tables = defaultMeasurementTables());

// ---- The paper's method, step by step (Grabbe 2003 §3.3), exposed for tests ----------------

/// Input and output of the adaptation: values, whether each is known beforehand, and the
/// fixed flag χ (fixed values are never changed).
struct PaperState {
  std::array<double, kMeasurementCount> value_cm{};
  std::array<bool, kMeasurementCount> known{};
  std::array<bool, kMeasurementCount> fixed{};
  std::array<MeasurementSource, kMeasurementCount> source{};
};

/// Runs §3.3 on every equivalence class D(m_i) (eq. 2) of `table`. Horizontal classes:
/// case 1 (no fixed subordinate) eq. 1; case 2 (main modifiable, k ≥ 1 subordinates fixed) the
/// main becomes the geometric mean of w(m_k)/a_ik, the rest eq. 1; case 3 (main and exactly one
/// subordinate m_k fixed) the others by eq. 3; main and more than one subordinate fixed is an
/// error naming them. Vertical classes: a modifiable main is set from the longest fixed
/// subordinate (w(m_i) = w(m_k)/a_ik); with the sentinel (a = 0, w = 0) and the main (a = 1)
/// the fixed members are sorted by coefficient and every modifiable one is interpolated
/// between its enclosing fixed neighbours (eqs. 4–6). A class whose main is unknown and has no
/// fixed member is an error.
core::Status adaptPaper(const PaperTable& table, Sex sex, AgeClass age_class, PaperState& state);

/// Angle α (degrees, 0–90) between the measurement lines of `a` and `b` used by eq. 3: the
/// tape-plane normal for girths (torso and head: vertical; arms: the A-pose arm axis, 45° from
/// vertical; legs: 5° from vertical), side-to-side for widths, front-to-back for depths, the
/// limb or body axis for vertical measurements.
double measurementLineAngleDeg(MeasurementId a, MeasurementId b);

/// Eq. 3 (our reading of Grabbe 2003 §3.3 case 3): with the main m_i and one subordinate m_k
/// fixed, the relative deviation r = w(m_k)/(a_ik w(m_i)) − 1 of m_k from eq. 1 is passed on to
/// every other subordinate m_j weighted by the cosine of the angle between their measurement
/// lines: w(m_j) = a_ij w(m_i) (1 + cos α_jk · r).
double paperEq3(double a_ij, double w_main, double a_ik, double w_k, double alpha_deg);

// ---- Verification (Grabbe 2003 §3.3, end) ----------------------------------------------------

/// Tolerances of the verification rules (derived from the ANSUR II training data, where no
/// subject breaks any rule; see measurement_model.cpp).
inline constexpr double kCrotchAboveHipToleranceCm = 1.5;  ///< crotch_height ≤ hip_height + 1.5
inline constexpr double kEllipseGirthMin = 0.90;  ///< girth ≥ 0.90 × ellipse perimeter(W, D)
inline constexpr double kEllipseGirthMax = 1.50;  ///< girth ≤ 1.50 × ellipse perimeter(W, D)

/// One broken rule.
struct Violation {
  std::string message;  ///< e.g. "waist_height = 120 cm must be below shoulder_height = 118 cm"
  std::vector<MeasurementId> involved;
};

/// Every rule that `value_cm` breaks for `sex`: the ordering rules, the width/depth-girth
/// bounds, the ellipse bound and the plausible ranges (plausibleRange).
std::vector<Violation> findViolations(Sex sex,
                                      const std::array<double, kMeasurementCount>& value_cm,
                                      const MeasurementTables& tables = defaultMeasurementTables());

/// OK, or kInvalidArgument with the first violation's message.
core::Status verifyMeasurements(Sex sex, const std::array<double, kMeasurementCount>& value_cm,
                                const MeasurementTables& tables = defaultMeasurementTables());

// ---- The statistical model -------------------------------------------------------------------

/// Conditional median (cm) and standard deviation (cm) of every measurement given `known`
/// (cm; nullopt = unknown) and optionally the age, under `model` for `sex`. Known values are
/// returned exactly with sd 0. Gaussian conditioning on log-values (Schur complement).
struct StatPrediction {
  std::array<double, kMeasurementCount> value_cm{};
  std::array<double, kMeasurementCount> sd_cm{};
};
core::Result<StatPrediction> predictStat(const StatModel& model, Sex sex,
                                         const std::array<std::optional<double>, kMeasurementCount>& known,
                                         std::optional<double> age_years);

}  // namespace figurine::avatar
