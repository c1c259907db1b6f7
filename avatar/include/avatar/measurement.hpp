// The measurement catalogue: the 36 body measurements of a figurine (Grabbe 2003, §3), their
// identifiers, definitions (landmarks as in ISO 7250-1 and the ANSUR II measurer's handbook,
// Gordon et al. 2014), the ANSUR II column each one is fitted from, and whether it is vertical
// (taken along a bone) or horizontal (a girth, width or depth). Every value is in cm.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/status.hpp"

namespace figurine::avatar {

/// Number of measurements in the catalogue.
inline constexpr int kMeasurementCount = 36;

/// One measurement of the catalogue; the value is its index (0..35) into every per-measurement
/// array of the avatar module. Vertical ones first (0..14), then horizontal (15..35).
enum class MeasurementId : std::uint8_t {
  // vertical (15)
  kBodyHeight,
  kCervicaleHeight,
  kShoulderHeight,
  kChestHeight,
  kWaistHeight,
  kIliacCrestHeight,
  kHipHeight,
  kCrotchHeight,
  kKneeHeight,
  kAnkleHeight,
  kArmLength,
  kUpperArmLength,
  kForearmLength,
  kHandLength,
  kFootLength,
  // horizontal (21): girths
  kNeckGirth,
  kShoulderGirth,
  kChestGirth,
  kWaistGirth,
  kHipGirth,
  kUpperArmGirth,
  kForearmGirth,
  kWristGirth,
  kHandGirth,
  kThighGirth,
  kLowerThighGirth,
  kCalfGirth,
  kAnkleGirth,
  kHeadGirth,
  // widths
  kShoulderWidth,
  kChestWidth,
  kWaistWidth,
  kHipWidth,
  // depths
  kChestDepth,
  kWaistDepth,
  kHipDepth,
};

/// The index of `id` into per-measurement arrays (0..35).
constexpr int index(MeasurementId id) { return static_cast<int>(id); }
/// The measurement with index `i` (0..35; larger values are a bug of the caller).
constexpr MeasurementId measurementAt(int i) { return static_cast<MeasurementId>(i); }

/// Vertical measurements are taken along a bone (heights, lengths); horizontal ones around or
/// across the body (girths, widths, depths). Grabbe 2003 never maps one kind onto the other.
enum class MeasurementKind : std::uint8_t { kVertical, kHorizontal };

/// Finer shape of a measurement line.
enum class MeasurementShape : std::uint8_t {
  kHeight,  ///< vertical distance from the floor to a landmark, standing
  kLength,  ///< distance between two landmarks along a limb or foot
  kGirth,   ///< closed tape loop around a body part
  kWidth,   ///< caliper breadth, side to side
  kDepth,   ///< caliper depth, front to back
};

/// Static description of one measurement.
struct MeasurementInfo {
  MeasurementId id;
  const char* name;          ///< identifier used in every interface, e.g. "waist_girth"
  const char* ansur_column;  ///< ANSUR II column it is fitted from, e.g. "waistcircumference"
  MeasurementKind kind;
  MeasurementShape shape;
  const char* definition;    ///< one line: landmarks and posture
};

/// All 36 measurements in index order.
std::span<const MeasurementInfo, kMeasurementCount> measurementCatalogue();

/// The description of `id`.
const MeasurementInfo& measurementInfo(MeasurementId id);

/// The identifier of `id` ("body_height").
const char* measurementName(MeasurementId id);

/// True for the vertical measurements.
bool isVertical(MeasurementId id);

/// The measurement called `name` (exact identifier), or nullopt.
std::optional<MeasurementId> findMeasurement(std::string_view name);

/// The measurement called `name`; kNotFound naming it (and the closest identifiers) otherwise.
core::Result<MeasurementId> measurementByName(std::string_view name);

/// The mandatory set M_m of Grabbe 2003 §3: the main measurements of the equivalence classes.
inline constexpr std::array<MeasurementId, 5> kMandatoryMeasurements = {
    MeasurementId::kBodyHeight, MeasurementId::kChestGirth, MeasurementId::kWaistGirth,
    MeasurementId::kHipGirth, MeasurementId::kArmLength};

/// True when `id` belongs to the mandatory set M_m.
bool isMandatory(MeasurementId id);

/// Sex of the person; the survey and every fitted table are split by it. Defined here once for
/// the whole avatar module (pool, skeleton, ... include this header rather than redefine it).
enum class Sex : std::uint8_t { kFemale, kMale };

/// "female" / "male".
const char* sexName(Sex sex);

/// Parses "female"/"male" (also "f"/"m", "woman"/"man", any case); kInvalidArgument otherwise.
core::Result<Sex> parseSex(std::string_view text);

/// Age classes of the fitted tables. kAll pools every age of the survey (used when no age is
/// given). Ages outside the survey (17–58): above 58 use k45to58 (with a note from the fill
/// functions); below 17 is rejected (children have other proportions).
enum class AgeClass : std::uint8_t { kAll, k17to24, k25to34, k35to44, k45to58 };

/// Number of AgeClass values (including kAll).
inline constexpr int kAgeClassCount = 5;

/// Youngest and oldest age in the survey (years).
inline constexpr double kSurveyMinAge = 17.0;
inline constexpr double kSurveyMaxAge = 58.0;
/// Oldest age the fill functions accept (older people use the oldest class).
inline constexpr double kMaxAcceptedAge = 120.0;

/// The class of `age_years` (17 ≤ age; above 58 maps to k45to58). nullopt → kAll.
AgeClass ageClassFor(std::optional<double> age_years);

/// "all", "17-24", "25-34", "35-44", "45-58".
const char* ageClassName(AgeClass age_class);

/// Formats a value in cm for messages: one decimal, trailing ".0" dropped ("118", "92.5").
std::string formatCm(double value_cm);

}  // namespace figurine::avatar
