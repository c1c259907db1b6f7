#include "avatar/measurement.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <vector>

namespace figurine::avatar {
namespace {

using K = MeasurementKind;
using S = MeasurementShape;
using M = MeasurementId;

// Definitions paraphrase the ANSUR II measurer's handbook (Gordon et al. 2014) and ISO 7250-1;
// subjects stand erect, heels together, weight evenly distributed, unless said otherwise.
constexpr std::array<MeasurementInfo, kMeasurementCount> kCatalogue = {{
    {M::kBodyHeight, "body_height", "stature", K::kVertical, S::kHeight,
     "floor to the top of the head (vertex), standing"},
    {M::kCervicaleHeight, "cervicale_height", "cervicaleheight", K::kVertical, S::kHeight,
     "floor to cervicale (tip of the 7th cervical vertebra)"},
    {M::kShoulderHeight, "shoulder_height", "acromialheight", K::kVertical, S::kHeight,
     "floor to acromion (lateral tip of the shoulder blade), right side"},
    {M::kChestHeight, "chest_height", "chestheight", K::kVertical, S::kHeight,
     "floor to the chest point (nipple / bust point level)"},
    {M::kWaistHeight, "waist_height", "waistheightomphalion", K::kVertical, S::kHeight,
     "floor to omphalion (centre of the navel)"},
    {M::kIliacCrestHeight, "iliac_crest_height", "iliocristaleheight", K::kVertical, S::kHeight,
     "floor to iliocristale (highest point of the iliac crest), right side"},
    {M::kHipHeight, "hip_height", "trochanterionheight", K::kVertical, S::kHeight,
     "floor to trochanterion (top of the greater trochanter of the femur)"},
    {M::kCrotchHeight, "crotch_height", "crotchheight", K::kVertical, S::kHeight,
     "floor to the crotch (lowest point of the pubic region), legs slightly apart"},
    {M::kKneeHeight, "knee_height", "kneeheightmidpatella", K::kVertical, S::kHeight,
     "floor to the midpoint of the kneecap (mid-patella)"},
    {M::kAnkleHeight, "ankle_height", "lateralmalleolusheight", K::kVertical, S::kHeight,
     "floor to the lateral malleolus (outer ankle bone)"},
    {M::kArmLength, "arm_length", "sleeveoutseam", K::kVertical, S::kLength,
     "acromion over the elbow to the wrist (sleeve outseam), arm hanging"},
    {M::kUpperArmLength, "upper_arm_length", "acromionradialelength", K::kVertical, S::kLength,
     "acromion to radiale (head of the radius at the elbow)"},
    {M::kForearmLength, "forearm_length", "radialestylionlength", K::kVertical, S::kLength,
     "radiale to stylion (tip of the radius styloid at the wrist)"},
    {M::kHandLength, "hand_length", "handlength", K::kVertical, S::kLength,
     "wrist crease (stylion line) to the tip of the middle finger"},
    {M::kFootLength, "foot_length", "footlength", K::kVertical, S::kLength,
     "back of the heel to the tip of the longest toe, standing"},
    {M::kNeckGirth, "neck_girth", "neckcircumferencebase", K::kHorizontal, S::kGirth,
     "girth at the base of the neck, over cervicale and the top of the collar bones"},
    {M::kShoulderGirth, "shoulder_girth", "shouldercircumference", K::kHorizontal, S::kGirth,
     "horizontal girth over the deltoid muscles at their widest, arms hanging"},
    {M::kChestGirth, "chest_girth", "chestcircumference", K::kHorizontal, S::kGirth,
     "horizontal girth at the nipples (women: bust girth at the bust points)"},
    {M::kWaistGirth, "waist_girth", "waistcircumference", K::kHorizontal, S::kGirth,
     "horizontal girth at the omphalion (navel) level, normal breathing"},
    {M::kHipGirth, "hip_girth", "buttockcircumference", K::kHorizontal, S::kGirth,
     "horizontal girth at the maximum protrusion of the buttocks"},
    {M::kUpperArmGirth, "upper_arm_girth", "bicepscircumferenceflexed", K::kHorizontal,
     S::kGirth, "girth over the biceps at its maximum, elbow flexed 90 degrees and fist clenched"},
    {M::kForearmGirth, "forearm_girth", "forearmcircumferenceflexed", K::kHorizontal, S::kGirth,
     "maximum girth of the forearm, elbow flexed and fist clenched"},
    {M::kWristGirth, "wrist_girth", "wristcircumference", K::kHorizontal, S::kGirth,
     "girth of the wrist at the stylion (styloid process of the radius)"},
    {M::kHandGirth, "hand_girth", "handcircumference", K::kHorizontal, S::kGirth,
     "girth of the hand over the knuckles (metacarpals II-V), fingers together"},
    {M::kThighGirth, "thigh_girth", "thighcircumference", K::kHorizontal, S::kGirth,
     "girth of the thigh just below the lowest point of the buttock (gluteal furrow)"},
    {M::kLowerThighGirth, "lower_thigh_girth", "lowerthighcircumference", K::kHorizontal,
     S::kGirth, "girth of the thigh just above the kneecap"},
    {M::kCalfGirth, "calf_girth", "calfcircumference", K::kHorizontal, S::kGirth,
     "maximum horizontal girth of the calf"},
    {M::kAnkleGirth, "ankle_girth", "anklecircumference", K::kHorizontal, S::kGirth,
     "minimum girth of the leg just above the ankle bones"},
    {M::kHeadGirth, "head_girth", "headcircumference", K::kHorizontal, S::kGirth,
     "maximum girth of the head above the brow ridges (glabella) and over opisthocranion"},
    {M::kShoulderWidth, "shoulder_width", "biacromialbreadth", K::kHorizontal, S::kWidth,
     "distance between the two acromion points"},
    {M::kChestWidth, "chest_width", "chestbreadth", K::kHorizontal, S::kWidth,
     "breadth of the chest at the nipple (bust point) level, below the armpits"},
    {M::kWaistWidth, "waist_width", "waistbreadth", K::kHorizontal, S::kWidth,
     "breadth of the torso at the omphalion level"},
    {M::kHipWidth, "hip_width", "hipbreadth", K::kHorizontal, S::kWidth,
     "maximum breadth of the hips (at the trochanters), standing"},
    {M::kChestDepth, "chest_depth", "chestdepth", K::kHorizontal, S::kDepth,
     "front-to-back depth of the chest at the nipple (bust point) level"},
    {M::kWaistDepth, "waist_depth", "waistdepth", K::kHorizontal, S::kDepth,
     "front-to-back depth of the torso at the omphalion level"},
    {M::kHipDepth, "hip_depth", "buttockdepth", K::kHorizontal, S::kDepth,
     "front-to-back depth at the maximum protrusion of the buttocks"},
}};

constexpr bool catalogueInIndexOrder() {
  for (int i = 0; i < kMeasurementCount; ++i) {
    if (index(kCatalogue[static_cast<size_t>(i)].id) != i) return false;
  }
  return true;
}
static_assert(catalogueInIndexOrder(), "catalogue entries must be in MeasurementId order");

// Levenshtein distance, for "did you mean" suggestions on unknown names.
size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

std::span<const MeasurementInfo, kMeasurementCount> measurementCatalogue() { return kCatalogue; }

const MeasurementInfo& measurementInfo(MeasurementId id) {
  return kCatalogue[static_cast<size_t>(index(id))];
}

const char* measurementName(MeasurementId id) { return measurementInfo(id).name; }

bool isVertical(MeasurementId id) { return measurementInfo(id).kind == MeasurementKind::kVertical; }

std::optional<MeasurementId> findMeasurement(std::string_view name) {
  for (const MeasurementInfo& m : kCatalogue) {
    if (name == m.name) return m.id;
  }
  return std::nullopt;
}

core::Result<MeasurementId> measurementByName(std::string_view name) {
  if (auto id = findMeasurement(name)) return *id;
  const MeasurementInfo* best = nullptr;
  size_t best_d = 1000;
  for (const MeasurementInfo& m : kCatalogue) {
    const size_t d = editDistance(lower(name), m.name);
    if (d < best_d) {
      best_d = d;
      best = &m;
    }
  }
  std::string msg = "unknown measurement '" + std::string(name) + "'";
  if (best && best_d <= 4) msg += " (did you mean " + std::string(best->name) + "?)";
  msg += "; see the 36 names in 'figurine fill --help'";
  return core::Status::notFound(msg);
}

bool isMandatory(MeasurementId id) {
  return std::find(kMandatoryMeasurements.begin(), kMandatoryMeasurements.end(), id) !=
         kMandatoryMeasurements.end();
}

const char* sexName(Sex sex) { return sex == Sex::kFemale ? "female" : "male"; }

core::Result<Sex> parseSex(std::string_view text) {
  const std::string t = lower(text);
  if (t == "female" || t == "f" || t == "woman" || t == "women") return Sex::kFemale;
  if (t == "male" || t == "m" || t == "man" || t == "men") return Sex::kMale;
  return core::Status::invalidArgument("sex = '" + std::string(text) +
                                       "': must be female or male");
}

AgeClass ageClassFor(std::optional<double> age_years) {
  if (!age_years) return AgeClass::kAll;
  const double a = *age_years;
  if (a < 25.0) return AgeClass::k17to24;
  if (a < 35.0) return AgeClass::k25to34;
  if (a < 45.0) return AgeClass::k35to44;
  return AgeClass::k45to58;
}

const char* ageClassName(AgeClass age_class) {
  switch (age_class) {
    case AgeClass::kAll: return "all";
    case AgeClass::k17to24: return "17-24";
    case AgeClass::k25to34: return "25-34";
    case AgeClass::k35to44: return "35-44";
    case AgeClass::k45to58: return "45-58";
  }
  return "?";
}

std::string formatCm(double value_cm) {
  char buf[64];
  const double r = std::round(value_cm * 10.0) / 10.0;
  if (std::fabs(r - std::round(r)) < 1e-9) {
    std::snprintf(buf, sizeof buf, "%.0f", r);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f", r);
  }
  return buf;
}

}  // namespace figurine::avatar
