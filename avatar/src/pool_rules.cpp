// Rules shared by the pool generator and the MakeHuman importer (see pool_rules.hpp).
#include "pool_rules.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace figurine::avatar::rules {
namespace {

// ANSUR II training split (Gordon et al. 2014; files ANSUR_II_{FEMALE,MALE}_train.csv):
// 2nd, 50th and 98th percentiles in millimetres (linear interpolation between order statistics).
// Generated once from the CSV files; the figures are facts from the public-domain survey.
struct AnsurRow { const char* column; double female[3]; double male[3]; };
constexpr AnsurRow kAnsur[] = {
    {"stature", {1498.3, 1625.0, 1765.5}, {1621.0, 1755.0, 1903.5}},
    {"crotchheight", {693.0, 779.0, 876.7}, {758.0, 844.0, 949.0}},
    {"kneeheightmidpatella", {396.0, 447.0, 505.0}, {434.0, 487.0, 550.5}},
    {"lateralmalleolusheight", {53.0, 63.0, 73.0}, {62.0, 73.0, 85.0}},
    {"iliocristaleheight", {899.0, 992.0, 1101.5}, {960.0, 1061.0, 1174.0}},
    {"waistheightomphalion", {880.0, 977.0, 1083.0}, {954.0, 1054.0, 1170.5}},
    {"chestheight", {1059.0, 1169.0, 1290.5}, {1179.0, 1289.0, 1413.5}},
    {"axillaheight", {1126.3, 1235.0, 1361.0}, {1209.0, 1328.0, 1457.0}},
    {"acromialheight", {1217.3, 1330.0, 1458.0}, {1313.0, 1438.0, 1577.5}},
    {"cervicaleheight", {1274.3, 1392.0, 1520.7}, {1388.5, 1517.0, 1654.0}},
    {"suprasternaleheight", {1213.3, 1325.0, 1453.0}, {1318.0, 1436.0, 1573.0}},
    {"trochanterionheight", {756.0, 843.0, 939.7}, {804.5, 898.0, 1011.5}},
    {"wristheight", {719.0, 793.0, 876.0}, {761.5, 847.0, 935.0}},
    {"neckcircumference", {296.0, 327.0, 371.7}, {351.5, 395.0, 458.0}},
    {"neckcircumferencebase", {334.0, 370.0, 413.0}, {387.0, 433.0, 492.0}},
    {"shouldercircumference", {929.0, 1025.0, 1143.0}, {1056.0, 1175.0, 1318.0}},
    {"chestcircumference", {798.3, 936.0, 1138.5}, {895.0, 1056.0, 1249.5}},
    {"waistcircumference", {679.0, 848.0, 1089.5}, {740.0, 938.0, 1178.5}},
    {"buttockcircumference", {874.3, 1015.0, 1181.7}, {875.0, 1016.0, 1188.5}},
    {"bicepscircumferenceflexed", {250.0, 303.0, 377.5}, {291.0, 357.0, 435.0}},
    {"forearmcircumferenceflexed", {228.3, 263.0, 306.0}, {267.0, 309.0, 358.0}},
    {"wristcircumference", {140.0, 154.0, 172.0}, {158.0, 176.0, 195.0}},
    {"thighcircumference", {508.0, 612.0, 728.0}, {507.0, 624.0, 755.0}},
    {"lowerthighcircumference", {335.3, 397.0, 483.5}, {347.0, 407.0, 479.0}},
    {"calfcircumference", {320.0, 371.0, 441.5}, {335.0, 392.0, 456.0}},
    {"anklecircumference", {188.0, 215.0, 248.0}, {202.0, 228.0, 261.0}},
    {"headcircumference", {525.0, 559.0, 606.0}, {543.0, 574.0, 608.0}},
    {"biacromialbreadth", {329.3, 365.0, 402.7}, {377.0, 415.0, 455.0}},
    {"bideltoidbreadth", {394.0, 449.0, 511.0}, {447.0, 509.0, 582.5}},
    {"chestbreadth", {234.3, 268.0, 309.0}, {254.0, 289.0, 329.5}},
    {"chestdepth", {197.3, 245.0, 306.0}, {202.5, 253.0, 308.0}},
    {"waistbreadth", {239.0, 296.0, 375.7}, {262.0, 325.0, 401.5}},
    {"waistdepth", {163.0, 208.0, 290.0}, {179.5, 234.0, 317.5}},
    {"hipbreadth", {300.0, 352.5, 412.0}, {300.0, 344.0, 401.0}},
    {"buttockdepth", {189.0, 230.0, 286.7}, {196.0, 246.0, 306.5}},
    {"headbreadth", {137.0, 147.0, 159.0}, {143.5, 154.0, 166.0}},
    {"headlength", {175.0, 190.0, 206.0}, {184.0, 200.0, 213.0}},
    {"footlength", {222.0, 246.0, 273.7}, {244.5, 271.0, 299.0}},
    {"footbreadthhorizontal", {84.0, 93.0, 103.0}, {92.0, 102.0, 113.5}},
    {"handlength", {162.0, 180.0, 204.0}, {174.0, 193.0, 215.0}},
    {"handbreadth", {71.0, 78.0, 87.0}, {80.0, 88.0, 98.0}},
    {"acromionradialelength", {276.0, 310.5, 347.0}, {300.0, 335.0, 373.0}},
    {"radialestylionlength", {212.0, 240.0, 275.0}, {239.0, 267.0, 302.0}},
    {"handcircumference", {169.0, 187.0, 205.0}, {192.0, 212.0, 234.0}},
    {"shoulderelbowlength", {298.0, 333.0, 369.0}, {327.0, 363.0, 402.0}},
    {"sleeveoutseam", {485.0, 542.0, 605.0}, {532.0, 592.0, 660.0}},
    // Face and extremity detail of the generated pools' shape (not calibrated girths).
    {"tragiontopofhead", {112.0, 127.0, 140.0}, {118.0, 131.0, 143.0}},
    {"mentonsellionlength", {101.0, 113.0, 126.0}, {109.0, 123.0, 137.0}},
    {"bizygomaticbreadth", {123.0, 134.0, 145.7}, {130.0, 143.0, 156.0}},
    {"palmlength", {98.0, 108.0, 123.0}, {104.0, 116.0, 131.0}},
    {"balloffootlength", {163.0, 182.0, 202.7}, {180.0, 200.0, 223.0}},
    {"heelbreadth", {58.0, 67.0, 79.0}, {63.0, 72.0, 85.0}},
    {"bimalleolarbreadth", {60.0, 67.0, 75.0}, {67.0, 75.0, 84.0}},
};

}  // namespace

std::array<double, 3> ansurPercentilesMm(Sex sex, std::string_view column) {
  for (const AnsurRow& r : kAnsur) {
    if (column != r.column) continue;
    const double* p = sex == Sex::kFemale ? r.female : r.male;
    return {p[0], p[1], p[2]};
  }
  return {0.0, 0.0, 0.0};
}

double ansurMedianM(Sex sex, std::string_view column) { return 1e-3 * ansurPercentilesMm(sex, column)[1]; }

std::uint32_t lateralVertexNear(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                const std::vector<int>& dominant_bone, const std::vector<int>& bones, Side side,
                                double y, const std::function<bool(std::size_t)>& accept) {
  std::uint32_t best = 0;
  double best_score = 1e30;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (std::find(bones.begin(), bones.end(), dominant_bone[i]) == bones.end()) continue;
    const float sign = side == Side::kLeft ? 1.0f : -1.0f;
    if (sign * positions[i].x <= 0.0f || sign * normals[i].x < 0.9f) continue;  // cos 25 deg
    if (accept && !accept(i)) continue;
    // Height first; a tenth of a millimetre per 10 cm of breadth breaks ties towards the outside.
    const double score = std::abs(double(positions[i].y) - y) - 1e-3 * double(sign * positions[i].x);
    if (score < best_score) {
      best_score = score;
      best = static_cast<std::uint32_t>(i);
    }
  }
  return best;
}

core::Status addStandardAreas(Pool& pool, bool hand_with_thumb) {
  core::Status status = core::Status::ok();
  auto bone = [&](const std::string& n) {
    const int b = pool.skeleton.find(n);
    if (b < 0 && status) status = core::Status::invalidArgument("bone '" + n + "' missing: the standard body areas need it");
    return b;
  };
  auto add = [&](const std::string& name, std::vector<std::string> bones, std::vector<std::string> planes) {
    BodyArea a;
    a.name = name;
    for (const std::string& b : bones) a.bones.push_back(bone(b));
    for (const std::string& p : planes) {
      const int k = pool.findPlane(p);
      if (k < 0 && status) status = core::Status::invalidArgument("plane '" + p + "' missing: area '" + name + "' needs it");
      a.planes.push_back(k);
    }
    pool.areas.push_back(std::move(a));
  };
  add("hip_waist", {"pelvis", "spine_01"}, {"hip", "waist"});
  add("waist_chest", {"spine_01", "spine_02"}, {"waist", "chest"});
  add("chest_shoulder", {"spine_02", "spine_03"}, {"chest", "shoulder"});
  add("shoulder_neck", {"spine_03", "clavicle_l", "clavicle_r"}, {"shoulder", "neck"});
  add("neck_head", {"neck_01", "head"}, {"neck", "head"});
  add("head_top", {"head"}, {"head"});
  for (const std::string x : {"_l", "_r"}) {
    add("shoulder_arm" + x, {"clavicle" + x, "upperarm" + x}, {"shoulder", "upper_arm" + x});
    add("upper_arm" + x, {"upperarm" + x, "lowerarm" + x}, {"upper_arm" + x, "forearm" + x});
    add("forearm" + x, {"lowerarm" + x}, {"forearm" + x, "wrist" + x});
    add("wrist_hand" + x, {"lowerarm" + x, "hand" + x}, {"wrist" + x, "hand" + x});
    if (hand_with_thumb) add("hand" + x, {"hand" + x, "thumb_01" + x}, {"hand" + x});
    else add("hand" + x, {"hand" + x}, {"hand" + x});
    add("hip_thigh" + x, {"pelvis", "thigh" + x}, {"hip", "thigh" + x});
    add("thigh" + x, {"thigh" + x}, {"thigh" + x, "lower_thigh" + x});
    add("knee" + x, {"thigh" + x, "calf" + x}, {"lower_thigh" + x, "calf" + x});
    add("calf" + x, {"calf" + x}, {"calf" + x, "ankle" + x});
    add("foot" + x, {"calf" + x, "foot" + x, "ball" + x}, {"ankle" + x});
  }
  return status;
}

void assignVertexAreas(Pool& pool, const std::vector<glm::vec3>& positions,
                       const std::function<std::pair<Limb, Side>(std::size_t)>& classify) {
  auto area = [&](const std::string& n) {
    for (std::size_t a = 0; a < pool.areas.size(); ++a)
      if (pool.areas[a].name == n) return static_cast<std::uint16_t>(a);
    return std::uint16_t(0);
  };
  // Plane frames once; leg planes' normals point down the leg (the bone direction), arm planes'
  // towards the hand, trunk planes' upwards, so "below" a plane is a negative distance.
  std::vector<PlaneFrame> frames;
  frames.reserve(pool.planes.size());
  for (const CuttingPlane& cp : pool.planes) frames.push_back(pool.planeFrame(cp));
  auto dist = [&](const std::string& plane, glm::vec3 p) { return frames[pool.findPlane(plane)].signedDistance(p); };
  pool.vertex_area.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3 p = positions[i];
    const auto [limb, side] = classify(i);
    const std::string x = side == Side::kLeft ? "_l" : "_r";
    std::string a;
    if (limb == Limb::kArm) {
      if (dist("upper_arm" + x, p) < 0) a = "shoulder_arm" + x;
      else if (dist("forearm" + x, p) < 0) a = "upper_arm" + x;
      else if (dist("wrist" + x, p) < 0) a = "forearm" + x;
      else if (dist("hand" + x, p) < 0) a = "wrist_hand" + x;
      else a = "hand" + x;
    } else if (limb == Limb::kLeg) {
      if (dist("thigh" + x, p) < 0) a = "hip_thigh" + x;
      else if (dist("lower_thigh" + x, p) < 0) a = "thigh" + x;
      else if (dist("calf" + x, p) < 0) a = "knee" + x;
      else if (dist("ankle" + x, p) < 0) a = "calf" + x;
      else a = "foot" + x;
    } else {
      if (dist("waist", p) < 0) a = "hip_waist";
      else if (dist("chest", p) < 0) a = "waist_chest";
      else if (dist("shoulder", p) < 0) a = "chest_shoulder";
      else if (dist("neck", p) < 0) a = "shoulder_neck";
      else if (dist("head", p) < 0) a = "neck_head";
      else a = "head_top";
    }
    pool.vertex_area[i] = area(a);
  }
}

}  // namespace figurine::avatar::rules
