// The procedural default pool (see pool_generator.hpp). A quad control cage of the whole body is
// built ring by ring at ANSUR II landmark heights (box modelling by code): a torso tube of 24
// vertices per ring with an arm opening on each side and a crotch split into two leg tubes of
// 14, a neck and head continuing the torso and closed by a grid cap, arm tubes of 12 ending in a
// flat hand with a thumb branch, and legs that sweep forward into a foot with heel and toes.
// Two Catmull-Clark steps make it smooth, watertight and 2-manifold; skin weights ride along in
// the same stencils. Each member (thin / average / thick) is then calibrated: the hull girth at
// every cutting plane (Grabbe 2003, eqs. 12-13) is measured and the cage ring at that plane is
// scaled by target / measured until they agree (fixed-point iteration).
#include "avatar/pool_generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <queue>
#include <string_view>

#include <glm/geometric.hpp>

#include "avatar/subdivision.hpp"
#include "pool_rules.hpp"

namespace figurine::avatar {
namespace {


constexpr double kPi = std::numbers::pi;
constexpr int kBones = 24;
enum BoneId {
  kPelvis, kSpine1, kSpine2, kSpine3, kNeck, kHead,
  kClavicleL, kUpperArmL, kLowerArmL, kHandL, kThumbL,
  kClavicleR, kUpperArmR, kLowerArmR, kHandR, kThumbR,
  kThighL, kCalfL, kFootL, kBallL, kThighR, kCalfR, kFootR, kBallR,
};
constexpr int side(int bone_l, bool right) { return right ? bone_l + (bone_l >= kThighL ? 4 : 5) : bone_l; }

/// Which ANSUR percentile a member's girths, breadths and depths follow.
enum class Build { kThin, kAverage, kThick };

/// How far thin and thick reach beyond the 2nd / 98th percentile, as a fraction of the distance
/// from the median. 0.5 lets the pools reach every size of the default size chart (women EU
/// 32-54 and XS-XXL, men 42-62 and XS-3XL) while the extreme members still look like people.
constexpr double kBeyond = 0.5;
/// Women's 3XL (bust 131-143 cm, EN 13402-3) lies far beyond ANSUR II's 98th percentile of the
/// chest (114 cm; a fit army population): the thick woman's trunk reaches further, so that the
/// chart's plus sizes are interpolated too (bust 139, waist 131, hips 132, thighs 81, upper arms 43 cm).
double beyondThick(Sex sex, std::string_view column) {
  if (sex != Sex::kFemale) return kBeyond;
  if (column == "chestcircumference") return 1.2;
  if (column == "waistcircumference") return 0.9;
  if (column == "buttockcircumference") return 0.75;
  if (column == "thighcircumference") return 0.7;
  if (column == "bicepscircumferenceflexed") return 0.65;
  return kBeyond;
}

/// An ANSUR figure in metres for `sex` and `build`. Thin and thick reach beyond the 2nd and
/// 98th percentiles (kBeyond, beyondThick) so that the pool covers them without extrapolating.
double ansur(Sex sex, std::string_view column, Build build = Build::kAverage) {
  const std::array<double, 3> p = rules::ansurPercentilesMm(sex, column);
  switch (build) {
    case Build::kThin: return 1e-3 * (p[0] - kBeyond * (p[1] - p[0]));
    case Build::kAverage: return 1e-3 * p[1];
    case Build::kThick: return 1e-3 * (p[2] + beyondThick(sex, column) * (p[2] - p[1]));
  }
  return 0.0;
}

using Weights = std::array<float, kBones>;
Weights one(int b) { Weights w{}; w[b] = 1.0f; return w; }
Weights mix(int a, int b, float t) { Weights w{}; w[a] += 1.0f - t; w[b] += t; return w; }
Weights blend(const Weights& a, const Weights& b, float t) {
  Weights w{};
  for (int i = 0; i < kBones; ++i) w[i] = a[i] * (1.0f - t) + b[i] * t;
  return w;
}

/// Cross-section of a ring: a superellipse with separate half-axes per quadrant plus radial
/// Gaussian bumps (bust, buttocks, nose...). Angle phi runs from axis a towards axis b.
struct Section {
  double a_pos = 0.05, a_neg = 0.05;  ///< half-extent along +a / -a (m)
  double b_pos = 0.05, b_neg = 0.05;  ///< along +b / -b
  double exponent = 2.0;              ///< 2 = ellipse, larger = boxier
  struct Bump { double phi_deg, width_deg, amount_m; };
  std::vector<Bump> bumps;

  glm::dvec2 at(double phi) const {
    const double c = std::cos(phi), s = std::sin(phi), e = 2.0 / exponent;
    double x = std::copysign(std::pow(std::abs(c), e), c) * (c >= 0 ? a_pos : a_neg);
    double y = std::copysign(std::pow(std::abs(s), e), s) * (s >= 0 ? b_pos : b_neg);
    double extra = 0.0;
    for (const Bump& bump : bumps) {
      double d = std::remainder(phi - bump.phi_deg * kPi / 180.0, 2.0 * kPi);
      double w = bump.width_deg * kPi / 180.0;
      extra += bump.amount_m * std::exp(-0.5 * d * d / (w * w));
    }
    return {x + extra * c, y + extra * s};
  }
};

/// A ring frame: centre, the two in-plane axes, and the scale applied by calibration.
struct Frame {
  glm::dvec3 center{0.0};
  glm::dvec3 a{0, 0, 1};
  glm::dvec3 b{1, 0, 0};
};

/// The control cage under construction.
struct Cage {
  std::vector<glm::dvec3> pos;
  std::vector<Weights> w;
  std::vector<std::array<std::uint32_t, 4>> quads;
  std::vector<char> used;

  std::uint32_t add(glm::dvec3 p, const Weights& weights) {
    pos.push_back(p);
    w.push_back(weights);
    return static_cast<std::uint32_t>(pos.size() - 1);
  }
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    quads.push_back({a, b, c, d});
  }
  void bridge(const std::vector<std::uint32_t>& r0, const std::vector<std::uint32_t>& r1) {
    const std::size_t n = r0.size();
    for (std::size_t j = 0; j < n; ++j) quad(r0[j], r0[(j + 1) % n], r1[(j + 1) % n], r1[j]);
  }
  /// Closes `ring` (2(a+b) vertices, starting at a grid corner) with an a x b grid of quads whose
  /// interior is a Coons patch of the boundary raised by `dome` at the centre.
  void cap(const std::vector<std::uint32_t>& ring, int na, int nb, glm::dvec3 dome,
           const Weights& weights) {
    std::vector<std::vector<std::uint32_t>> g(na + 1, std::vector<std::uint32_t>(nb + 1));
    std::size_t k = 0;
    for (int j = 0; j <= nb; ++j) g[0][j] = ring[k++];
    for (int i = 1; i <= na; ++i) g[i][nb] = ring[k++];
    for (int j = nb - 1; j >= 0; --j) g[na][j] = ring[k++];
    for (int i = na - 1; i >= 1; --i) g[i][0] = ring[k++];
    for (int i = 1; i < na; ++i)
      for (int j = 1; j < nb; ++j) {
        const double s = double(i) / na, t = double(j) / nb;
        auto P = [&](int ii, int jj) { return pos[g[ii][jj]]; };
        glm::dvec3 coons = (1 - s) * P(0, j) + s * P(na, j) + (1 - t) * P(i, 0) + t * P(i, nb) -
                           ((1 - s) * (1 - t) * P(0, 0) + (1 - s) * t * P(0, nb) +
                            s * (1 - t) * P(na, 0) + s * t * P(na, nb));
        g[i][j] = add(coons + dome * (std::sin(kPi * s) * std::sin(kPi * t)), weights);
      }
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < nb; ++j) quad(g[i][j], g[i][j + 1], g[i + 1][j + 1], g[i + 1][j]);
  }
};

/// Angles of `loop` around `frame` (unwrapped, so consecutive steps stay below pi).
std::vector<double> loopAngles(const Cage& cage, const std::vector<std::uint32_t>& loop,
                               const Frame& f) {
  std::vector<double> phi(loop.size());
  for (std::size_t j = 0; j < loop.size(); ++j) {
    glm::dvec3 d = cage.pos[loop[j]] - f.center;
    double x = std::atan2(glm::dot(d, f.b), glm::dot(d, f.a));
    if (j > 0) x = phi[j - 1] + std::remainder(x - phi[j - 1], 2.0 * kPi);
    phi[j] = x;
  }
  return phi;
}

/// A tube growing out of an existing loop of vertices: ring i takes its angles from the loop
/// at first and from an even spacing after `settle` rings, so the branch does not twist.
struct Tube {
  std::vector<std::uint32_t> last;
  std::vector<double> loop_phi;
  double phi0 = 0.0, dir = 1.0;
  int rings = 0;

  Tube(const Cage& cage, std::vector<std::uint32_t> loop, const Frame& f, double snap_deg,
       double snap_offset_deg) : last(std::move(loop)) {
    loop_phi = loopAngles(cage, last, f);
    const double n = double(last.size()), step = 2.0 * kPi / n;
    dir = loop_phi.back() > loop_phi.front() ? 1.0 : -1.0;
    double mean = 0.0;
    for (std::size_t j = 0; j < last.size(); ++j) mean += loop_phi[j] - dir * step * double(j);
    mean /= n;
    if (snap_deg > 0) {
      const double s = snap_deg * kPi / 180.0, o = snap_offset_deg * kPi / 180.0;
      mean = std::round((mean - o) / s) * s + o;
    }
    phi0 = mean;
  }
  /// Fixes the even spacing independently of the member's geometry, so that every member gets
  /// the same topology (which quad opens for the thumb, where caps start).
  void fix(double phi0_deg, double direction) {
    phi0 = phi0_deg * kPi / 180.0;
    dir = direction;
  }
  double angle(std::size_t j, int ring, int settle) const {
    const double step = 2.0 * kPi / double(last.size());
    const double uniform = phi0 + dir * step * double(j);
    const double t = std::min(1.0, double(ring) / settle);
    // Bring the loop angle into the same turn as the uniform one before blending.
    const double lp = uniform + std::remainder(loop_phi[j] - uniform, 2.0 * kPi);
    return lp * (1.0 - t) + uniform * t;
  }
  std::vector<std::uint32_t> grow(Cage& cage, const Frame& f, const Section& sec, double scale,
                                  const Weights& w, int settle = 2) {
    ++rings;
    std::vector<std::uint32_t> ring(last.size());
    for (std::size_t j = 0; j < last.size(); ++j) {
      glm::dvec2 o = sec.at(angle(j, rings, settle)) * scale;
      ring[j] = cage.add(f.center + o.x * f.a + o.y * f.b, w);
    }
    cage.bridge(last, ring);
    last = ring;
    return ring;
  }
  /// Index of the ring vertex whose angle is closest to `deg`.
  std::size_t nearest(double deg) const {
    std::size_t best = 0;
    double bd = 1e9;
    for (std::size_t j = 0; j < last.size(); ++j) {
      double d = std::abs(std::remainder(angle(j, 1000, 1) - deg * kPi / 180.0, 2.0 * kPi));
      if (d < bd) { bd = d; best = j; }
    }
    return best;
  }
};

std::vector<std::uint32_t> rotated(const std::vector<std::uint32_t>& ring, std::size_t start) {
  std::vector<std::uint32_t> r(ring.size());
  for (std::size_t j = 0; j < ring.size(); ++j) r[j] = ring[(start + j) % ring.size()];
  return r;
}

/// Body dimensions of one member, metres.
struct Dims {
  Sex sex;
  Build build;
  double stature, crotch_y, knee_y, ankle_y, hip_joint_y, waist_y, chest_y, axilla_y, acromion_y,
      cervicale_y, suprasternale_y;
  double hip_w, hip_d, waist_w, waist_d, chest_w, chest_d, shoulder_w;
  double upper_arm_len, forearm_len, hand_len, hand_w, foot_len, foot_w;
  double head_w, head_l;
  double thigh_r, calf_r, ankle_r, knee_r, upper_arm_r, forearm_r, wrist_r, neck_r;
};

Dims makeDims(Sex sex, Build build) {
  Dims d{};
  d.sex = sex;
  d.build = build;
  auto h = [&](const char* c) { return ansur(sex, c); };
  auto g = [&](const char* c) { return ansur(sex, c, build); };
  d.stature = h("stature");
  d.crotch_y = h("crotchheight");
  d.knee_y = h("kneeheightmidpatella");
  d.ankle_y = h("lateralmalleolusheight") + 0.012;
  d.hip_joint_y = h("trochanterionheight");
  d.waist_y = h("waistheightomphalion");
  d.chest_y = h("chestheight");
  d.axilla_y = h("axillaheight");
  d.acromion_y = h("acromialheight");
  d.cervicale_y = h("cervicaleheight");
  d.suprasternale_y = h("suprasternaleheight");
  d.hip_w = g("hipbreadth");
  d.hip_d = g("buttockdepth");
  d.waist_w = g("waistbreadth");
  d.waist_d = g("waistdepth");
  d.chest_w = g("chestbreadth");
  d.chest_d = g("chestdepth");
  d.shoulder_w = h("biacromialbreadth");
  d.upper_arm_len = h("acromionradialelength") - 0.02;
  d.forearm_len = h("radialestylionlength");
  d.hand_len = h("handlength");
  d.hand_w = h("handbreadth");
  d.foot_len = h("footlength");
  d.foot_w = h("footbreadthhorizontal");
  d.head_w = h("headbreadth");
  d.head_l = h("headlength");
  const double tau = 2.0 * kPi;
  d.thigh_r = g("thighcircumference") / tau;
  d.knee_r = 0.5 * (g("lowerthighcircumference") + g("calfcircumference")) / tau;
  d.calf_r = g("calfcircumference") / tau;
  d.ankle_r = g("anklecircumference") / tau;
  d.upper_arm_r = g("bicepscircumferenceflexed") / tau;
  d.forearm_r = g("forearmcircumferenceflexed") / tau;
  d.wrist_r = g("wristcircumference") / tau;
  d.neck_r = g("neckcircumferencebase") / tau;
  return d;
}

/// The A-pose arm direction: 46 degrees below the horizontal, in the frontal plane.
constexpr double kArmDownDeg = 46.0;

Skeleton makeSkeleton(const Dims& d) {
  Skeleton s;
  s.bones.resize(kBones);
  const auto& names = humanoidBoneNames();
  for (int i = 0; i < kBones; ++i) s.bones[i].name = names[i];
  auto set = [&](int b, int parent, glm::dvec3 head, glm::dvec3 tail) {
    s.bones[b].parent = parent;
    s.bones[b].head_m = glm::vec3(head);
    s.bones[b].tail_m = glm::vec3(tail);
  };
  const glm::dvec3 p0(0, d.hip_joint_y, -0.01), p1(0, d.waist_y - 0.03, -0.02),
      p2(0, d.chest_y - 0.07, -0.02), p3(0, d.axilla_y - 0.01, -0.02),
      p4(0, d.cervicale_y - 0.015, -0.03), p5(0, d.stature - 0.16, -0.01), p6(0, d.stature, 0.0);
  set(kPelvis, -1, p0, p1);
  set(kSpine1, kPelvis, p1, p2);
  set(kSpine2, kSpine1, p2, p3);
  set(kSpine3, kSpine2, p3, p4);
  set(kNeck, kSpine3, p4, p5);
  set(kHead, kNeck, p5, p6);
  const double a = kArmDownDeg * kPi / 180.0;
  for (int r = 0; r < 2; ++r) {
    const double sx = r ? -1.0 : 1.0;
    const bool right = r == 1;
    const glm::dvec3 dir(sx * std::cos(a), -std::sin(a), 0.0);
    const glm::dvec3 shoulder(sx * (0.5 * d.shoulder_w - 0.035), d.acromion_y - 0.045, -0.01);
    const glm::dvec3 elbow = shoulder + dir * d.upper_arm_len;
    const glm::dvec3 wrist = elbow + dir * d.forearm_len;
    const glm::dvec3 hand_tip = wrist + dir * (0.55 * d.hand_len);
    // Thumb: from the carpometacarpal joint at the front of the palm, forward and down along
    // the hand and a little towards the palm; its tube reaches about 0.4 hand lengths.
    const glm::dvec3 thumb0 = wrist + dir * 0.03 + glm::dvec3(0, 0, 0.02);
    const glm::dvec3 top(sx * std::sin(a), std::cos(a), 0.0);
    const glm::dvec3 thumb_dir = glm::normalize(dir * 0.80 + glm::dvec3(0, 0, 0.52) - top * 0.22);
    set(side(kClavicleL, right), kSpine3, glm::dvec3(sx * 0.02, d.suprasternale_y + 0.01, 0.03),
        shoulder);
    set(side(kUpperArmL, right), side(kClavicleL, right), shoulder, elbow);
    set(side(kLowerArmL, right), side(kUpperArmL, right), elbow, wrist);
    set(side(kHandL, right), side(kLowerArmL, right), wrist, hand_tip);
    set(side(kThumbL, right), side(kHandL, right), thumb0, thumb0 + thumb_dir * (0.44 * d.hand_len));
    const glm::dvec3 hip(sx * 0.25 * d.hip_w, d.hip_joint_y, 0.0);
    const glm::dvec3 knee(sx * (0.25 * d.hip_w + 0.018), d.knee_y - 0.01, 0.005);
    const glm::dvec3 ankle(sx * (0.25 * d.hip_w + 0.035), d.ankle_y, -0.005);
    const glm::dvec3 ball = ankle + glm::dvec3(sx * 0.005, -ankle.y + 0.03, 0.72 * d.foot_len - 0.05);
    const glm::dvec3 toe = ankle + glm::dvec3(sx * 0.01, -ankle.y + 0.02, d.foot_len - 0.055);
    set(side(kThighL, right), kPelvis, hip, knee);
    set(side(kCalfL, right), side(kThighL, right), knee, ankle);
    set(side(kFootL, right), side(kCalfL, right), ankle, ball);
    set(side(kBallL, right), side(kFootL, right), ball, toe);
  }
  return s;
}

/// Cage rings that calibration scales, by name (the plane they carry).
struct RingScales {
  std::map<std::string, double> scale;
  double get(const std::string& k) const {
    auto it = scale.find(k);
    return it == scale.end() ? 1.0 : it->second;
  }
};

/// Landmark cage vertices recorded while building.
struct CageMarks {
  std::uint32_t crotch = 0, top = 0, waist_front = 0, chest_front = 0, cervicale = 0;
  std::uint32_t iliac_l = 0, hip_l = 0;
  std::array<std::uint32_t, 2> knee{}, acromion{}, elbow{}, wrist{}, hand_tip{}, heel{},
      toe{};
};

/// Piecewise-linear interpolation of calibration scales between anchor positions.
double interpAnchors(double x, const std::vector<std::pair<double, double>>& anchors) {
  if (anchors.empty()) return 1.0;
  if (x <= anchors.front().first) return anchors.front().second;
  if (x >= anchors.back().first) return anchors.back().second;
  for (std::size_t i = 0; i + 1 < anchors.size(); ++i) {
    const auto& [x0, s0] = anchors[i];
    const auto& [x1, s1] = anchors[i + 1];
    if (x >= x0 && x <= x1) return s0 + (s1 - s0) * (x - x0) / std::max(1e-9, x1 - x0);
  }
  return anchors.back().second;
}

double smooth01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// Torso skin weights by height: each spine bone owns the span from its head to its tail, with
/// a linear blend of +-3 cm across every joint.
Weights torsoWeights(const Skeleton& s, double y) {
  const int chain[] = {kPelvis, kSpine1, kSpine2, kSpine3, kNeck, kHead};
  Weights w{};
  int owner = 0;
  for (int i = 0; i < 6; ++i)
    if (y >= s.bones[chain[i]].head_m.y) owner = i;
  w[chain[owner]] = 1.0f;
  constexpr double kBlend = 0.03;
  if (owner < 5) {
    const double top = s.bones[chain[owner]].tail_m.y;
    if (y > top - kBlend) return mix(chain[owner], chain[owner + 1], float(0.5 * smooth01((y - top + kBlend) / kBlend)));
  }
  if (owner > 0) {
    const double bottom = s.bones[chain[owner]].head_m.y;
    if (y < bottom + kBlend)
      return mix(chain[owner - 1], chain[owner], float(0.5 + 0.5 * smooth01((y - bottom) / kBlend)));
  }
  return w;
}

glm::dvec3 d3(glm::vec3 v) { return glm::dvec3(v); }

/// Point on a bone line at height y (legs).
glm::dvec3 onBoneAtY(const Bone& b, double y) {
  glm::dvec3 h = d3(b.head_m), t = d3(b.tail_m);
  double u = (y - h.y) / (t.y - h.y);
  return h + u * (t - h);
}

constexpr int kTorsoN = 24;
constexpr int kHoleFirst = 7, kHoleLast = 11;  // torso rings that frame the arm openings

Cage buildCage(const Dims& d, const Skeleton& skel, const RingScales& sc, CageMarks& marks) {
  Cage cage;
  const bool female = d.sex == Sex::kFemale;
  const double S = d.stature;
  // ---- torso rings (bottom to top), angle 0 = front, 90 deg = the figurine's left (+X) ----
  struct TorsoRing {
    double y, hw, df, db, zc, exponent;
    std::vector<Section::Bump> bumps;
    double tilt = 0.0;   ///< the ring's height at angle phi is y + tilt cos(phi) (m)
    double head = -1.0;  ///< head weight of a neck/head ring (the rest on the neck); < 0: by height
  };
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  std::vector<TorsoRing> tr;
  const double y_hip = d.hip_joint_y, y_waist = d.waist_y, y_chest = d.chest_y;
  const double y_arm = d.axilla_y - 0.015, y_acr = d.acromion_y;
  const double glute = female ? 0.019 : 0.011;
  tr.push_back({d.crotch_y + 0.025, (female ? 0.50 : 0.47) * d.hip_w, 0.40 * d.hip_d, 0.52 * d.hip_d, 0.0, 2.0,
                {{145, 22, glute}, {215, 22, glute}}});
  tr.push_back({y_hip, 0.5 * d.hip_w, 0.42 * d.hip_d, 0.58 * d.hip_d, 0.0, female ? 2.3 : 2.1,
                {{140, 25, glute}, {220, 25, glute}}});
  tr.push_back({lerp(y_hip, y_waist, 0.5), 0.5 * lerp(d.hip_w, d.waist_w, female ? 0.40 : 0.55),
                lerp(0.42 * d.hip_d, 0.55 * d.waist_d, 0.5), lerp(0.55 * d.hip_d, 0.45 * d.waist_d, 0.6),
                0.0, 2.2, {{145, 30, 0.4 * glute}, {215, 30, 0.4 * glute}}});
  // The male trunk tapers from the latissimus at the armpit to a rounder, narrower waist (the
  // V of a men's mannequin); calibration keeps every girth, so only the shape changes.
  const double waist_w = female ? 0.5 : 0.43, waist_df = female ? 0.55 : 0.60, waist_db = female ? 0.45 : 0.50;
  tr.push_back({y_waist, waist_w * d.waist_w, waist_df * d.waist_d, waist_db * d.waist_d, 0.0, 2.1, {{180, 10, -0.004}}});
  const double nat_w = female ? 0.39 : 0.42;
  tr.push_back({lerp(y_waist, y_chest, 0.4), nat_w * d.waist_w, (female ? 0.50 : 0.53) * d.waist_d,
                (female ? 0.45 : 0.47) * d.waist_d, 0.0, 2.1, {{180, 10, -0.005}}});
  std::vector<Section::Bump> under_chest = {{180, 10, -0.004}};
  if (!female) under_chest = {{180, 10, -0.004}, {118, 22, 0.006}, {242, 22, 0.006}};
  tr.push_back({y_chest - 0.06, (female ? 0.47 : 0.50) * d.chest_w, female ? 0.38 * d.chest_d : 0.47 * d.chest_d,
                0.46 * d.chest_d, 0.0, 2.2, under_chest});
  // Female: the bust. Male: pectorals either side of a flat sternum, latissimus at the back.
  std::vector<Section::Bump> chest_bumps;
  if (female) chest_bumps = {{32, 20, 0.040}, {-32, 20, 0.040}};
  else chest_bumps = {{30, 20, 0.014}, {-30, 20, 0.014}, {0, 8, -0.004}, {118, 24, 0.012}, {242, 24, 0.012}};
  tr.push_back({y_chest, (female ? 0.5 : 0.54) * d.chest_w, female ? 0.42 * d.chest_d : 0.48 * d.chest_d,
                0.44 * d.chest_d, 0.0, 2.3, chest_bumps});
  // Arm openings between rings 7 (armpit) and 11 (acromion).
  std::vector<Section::Bump> upper_chest = female ? std::vector<Section::Bump>{{30, 22, 0.012}, {-30, 22, 0.012}}
                                                  : std::vector<Section::Bump>{{32, 24, 0.010}, {-32, 24, 0.010}};
  upper_chest.push_back({140, 20, female ? 0.006 : 0.010});
  upper_chest.push_back({220, 20, female ? 0.006 : 0.010});
  tr.push_back({y_arm, 0.5 * d.chest_w + (female ? 0.004 : 0.016), 0.46 * d.chest_d, 0.46 * d.chest_d, 0.0, 2.4, upper_chest});
  const double sw = 0.5 * d.shoulder_w;
  for (int i = 1; i <= 3; ++i) {
    const double t = i / 4.0;
    tr.push_back({lerp(y_arm, y_acr - 0.005, t), lerp(0.5 * d.chest_w + 0.006, sw, std::sqrt(t)),
                  lerp(0.44 * d.chest_d, 0.30 * d.chest_d, t), lerp(0.46 * d.chest_d, 0.34 * d.chest_d, t),
                  -0.005 * t, 2.5, {{140, 22, 0.006 * (1 - t)}, {220, 22, 0.006 * (1 - t)}}});
  }
  tr.push_back({y_acr + 0.008, sw - 0.012, 0.24 * d.chest_d, 0.30 * d.chest_d, -0.012, 2.6, {}});
  tr.push_back({lerp(y_acr, d.cervicale_y, 0.5), 0.5 * (0.45 * sw + 1.7 * d.neck_r),
                0.26 * d.chest_d, 0.30 * d.chest_d, -0.018, 2.4, {}});
  tr.push_back({d.cervicale_y - 0.012, 1.02 * d.neck_r, 0.98 * d.neck_r, 1.02 * d.neck_r, -0.022, 2.0, {}});
  const int kNeckRing = static_cast<int>(tr.size()) - 1;
  // Neck and head continue the torso tube (same 24 columns); the face points to +Z. The rings
  // above the neck base are tilted (front lower than back, y + tilt cos(phi)) so that the neck
  // runs into the head under the jaw in front and under the occiput behind, and the chin hangs
  // below the ear as it does: ANSUR II puts the tragion 127 / 131 mm (women / men, medians)
  // below the top of the head and the menton 113 / 123 mm below the sellion; the sellion is
  // taken 20 mm above the tragion (the Frankfurt plane through tragion and orbitale, the nasal
  // bridge about 2 cm above the orbitale; a design value). Figures below are the women's median
  // head in metres, scaled by the member's head breadth (x), length (z) and face height (y).
  const double hw = d.head_w, hl = d.head_l;
  const double y_sellion = S - ansur(d.sex, "tragiontopofhead") + 0.020;
  const double face_h = S - (y_sellion - ansur(d.sex, "mentonsellionlength"));  // top to menton
  const double kx = hw / 0.147, kz = hl / 0.190, kv = face_h / 0.220;
  struct HeadRing { double depth, tilt, side, front, back, zc, exponent, head; std::vector<Section::Bump> bumps; };
  const std::vector<HeadRing> head_rings = {
      // Throat and nape: the front stops just below the chin, the back rises to the skull.
      {0.211, -0.011, 0.050, 0.060, 0.052, -0.015, 2.0, 0.10, {}},
      // Under the jaw: forward under the chin, the jaw angles at the sides, the nape behind.
      {0.202, -0.024, 0.054, 0.086, 0.058, -0.010, 2.0, 0.45, {{90, 28, 0.003}, {270, 28, 0.003}, {50, 16, -0.006}, {-50, 16, -0.006}}},
      // Chin and jaw line (gonion at the sides), the underside of the occiput behind.
      {0.186, -0.026, 0.061, 0.094, 0.074, -0.005, 2.1, 0.85, {{0, 14, 0.004}, {50, 16, -0.007}, {-50, 16, -0.007}}},
      // Mouth.
      {0.165, -0.020, 0.066, 0.096, 0.086, 0.0, 2.1, 1.0, {}},
      // Base of the nose and the cheek bones (bizygomatic breadth 134 / 143 mm).
      {0.146, -0.014, 0.071, 0.097, 0.092, 0.0, 2.2, 1.0, {{38, 14, 0.003}, {-38, 14, 0.003}}},
      // Eyes.
      {0.1185, -0.0065, 0.073, 0.094, 0.095, 0.0, 2.2, 1.0, {}},
      // Brow.
      {0.095, -0.002, 0.073, 0.097, 0.095, 0.0, 2.2, 1.0, {}},
      // Forehead: the head girth (ANSUR: just above the brow ridges).
      {0.066, 0.0, 0.072, 0.093, 0.093, 0.0, 2.1, 1.0, {}},
      {0.040, 0.0, 0.066, 0.084, 0.082, -0.002, 2.1, 1.0, {}},
      {0.017, 0.0, 0.049, 0.056, 0.055, -0.004, 2.0, 1.0, {}},
  };
  const int kFirstHead = static_cast<int>(tr.size()) + 2;  // the throat rings scale with the neck
  for (const HeadRing& h : head_rings) {
    TorsoRing t{S - kv * h.depth, kx * h.side, kz * h.front, kz * h.back, kz * h.zc, h.exponent, h.bumps};
    t.tilt = kv * h.tilt;
    t.head = h.head;
    tr.push_back(t);
  }
  const int kHeadGirthRing = kFirstHead + 5;

  // Calibration scales along the torso (by height) and for the head.
  const std::vector<std::pair<double, double>> torso_anchors = {
      {tr[1].y, sc.get("hip")}, {tr[3].y, sc.get("waist")}, {tr[6].y, sc.get("chest")},
      {tr[kNeckRing].y, sc.get("neck")}};

  std::vector<std::vector<std::uint32_t>> rings(tr.size());
  for (std::size_t r = 0; r < tr.size(); ++r) {
    const TorsoRing& t = tr[r];
    Section sec{t.df, t.db, t.hw, t.hw, t.exponent, t.bumps};
    const double s = static_cast<int>(r) >= kFirstHead ? sc.get("head")
                     : static_cast<int>(r) > kNeckRing ? sc.get("neck")
                                                       : interpAnchors(t.y, torso_anchors);
    // The shoulder girth is calibrated through the breadth of the shoulder rings only (the arm
    // roots move with them); their depth follows the chest and neck, so the shoulders stay round.
    const int ri = static_cast<int>(r);
    if (ri > kHoleFirst && ri <= kHoleLast + 1) {
      const double k = ri == kHoleFirst + 1 || ri == kHoleLast + 1 ? 0.5 : 1.0;
      sec.b_pos = sec.b_neg = t.hw * (1.0 + k * (sc.get("shoulder") - 1.0));
    }
    // A heavy trunk below the armpit would grow into the hanging arm, which stays on its bone:
    // its flanks stop short of the arm's underside at that height (a heavy person's arm rests
    // against the flank instead of sinking into it).
    if (ri < kHoleFirst) {
      const Bone& ua = skel.bones[kUpperArmL];
      const double a = kArmDownDeg * kPi / 180.0;
      const double r_under = 0.95 * d.upper_arm_r * sc.get("upper_arm");
      const double t_arm = (ua.head_m.y - std::cos(a) * r_under - t.y) / std::sin(a);
      if (t_arm > 0.0) {
        const double x_under = ua.head_m.x + std::cos(a) * t_arm - std::sin(a) * r_under;
        // A local dent at the flank (the ring keeps its breadth in front of and behind the arm).
        const double excess = sec.at(0.5 * kPi).y - (x_under - 0.012) / s;
        if (excess > 0.0) {
          sec.bumps.push_back({90.0, 16.0, -excess});
          sec.bumps.push_back({270.0, 16.0, -excess});
        }
      }
    }
    Weights tw = t.head >= 0.0 ? mix(kNeck, kHead, float(t.head)) : torsoWeights(skel, t.y);
    if (!female && static_cast<int>(r) < kNeckRing) sec.exponent = std::min(sec.exponent, 2.2);
    for (int k = 0; k < kTorsoN; ++k) {
      const double phi = 2.0 * kPi * k / kTorsoN;
      glm::dvec2 o = sec.at(phi) * s;
      // The bottom ring rises towards the front and back so that the groin and gluteal folds
      // run diagonally into the crotch instead of a horizontal "shorts" line.
      const double y = r == 0 ? t.y - 0.015 + 0.035 * std::abs(std::cos(phi)) : t.y + t.tilt * std::cos(phi);
      Weights w = tw;
      const int col = k <= 12 ? k : 24 - k;  // mirrored column: 6 = side
      const bool right = k > 12;
      if (static_cast<int>(r) >= kHoleFirst && static_cast<int>(r) <= kHoleLast + 1 && col >= 4 && col <= 8) {
        const int arm = side(kUpperArmL, right), cla = side(kClavicleL, right);
        const bool loop = (col == 5 || col == 7 || (col == 6 && (r == kHoleFirst || r == kHoleLast))) &&
                          static_cast<int>(r) <= kHoleLast;
        if (loop) w = blend(tw, mix(cla, arm, 0.65f), 0.75f);
        else if (static_cast<int>(r) == kHoleLast + 1) w = blend(tw, one(cla), 0.5f);
        else w = blend(tw, one(cla), 0.3f);
      } else if (r == 0 && col >= 1 && col <= 11) {
        w = blend(tw, one(side(kThighL, right)), 0.35f);
      }
      rings[r].push_back(cage.add(glm::dvec3(o.y, y, t.zc + o.x), w));
    }
  }
  // Torso quads, leaving 2 x 4 quads open on each side for the arms.
  for (std::size_t r = 0; r + 1 < tr.size(); ++r) {
    for (int k = 0; k < kTorsoN; ++k) {
      const int col = k <= 12 ? k : 24 - k;
      const bool in_hole = static_cast<int>(r) >= kHoleFirst && static_cast<int>(r) < kHoleLast &&
                           ((k == 5 || k == 6) || (k == 17 || k == 18));
      (void)col;
      if (in_hole) continue;
      cage.quad(rings[r][k], rings[r][(k + 1) % kTorsoN], rings[r + 1][(k + 1) % kTorsoN], rings[r + 1][k]);
    }
  }
  // Head cap: a 6 x 6 grid with corners on the diagonals, domed up to the vertex (top of head).
  cage.cap(rotated(rings.back(), 3), 6, 6, glm::dvec3(0, 0.020, 0), one(kHead));
  marks.top = static_cast<std::uint32_t>(cage.pos.size() - 13);  // centre of the 5x5 interior
  marks.waist_front = rings[3][0];
  marks.chest_front = rings[6][0];
  marks.cervicale = rings[kNeckRing][12];
  marks.hip_l = rings[1][6];
  marks.iliac_l = rings[3][6];
  (void)kHeadGirthRing;

  // ---- crotch: one vertex between the legs splits the bottom ring into two leg loops ----
  const std::uint32_t crotch = cage.add(glm::dvec3(0, d.crotch_y - 0.004, -0.01),
                                        blend(one(kPelvis), mix(kThighL, kThighR, 0.5f), 0.5f));
  marks.crotch = crotch;

  const double arm_down = kArmDownDeg * kPi / 180.0;
  for (int r = 0; r < 2; ++r) {
    const bool right = r == 1;
    const double sx = right ? -1.0 : 1.0;
    const int ri = r;
    // ---------------- leg ----------------
    std::vector<std::uint32_t> loop;
    for (int j = 0; j <= 12; ++j) loop.push_back(rings[0][right ? (24 - j) % 24 : j]);
    loop.push_back(crotch);
    const Bone& thigh = skel.bones[side(kThighL, right)];
    const Bone& calf = skel.bones[side(kCalfL, right)];
    Frame lf;
    lf.a = {0, 0, 1};
    lf.b = {sx, 0, 0};
    lf.center = onBoneAtY(thigh, d.crotch_y);
    const double step14 = 360.0 / 14.0;
    Tube leg(cage, loop, lf, step14, 90.0);
    leg.fix(90.0 - 6.0 * step14, 1.0);  // vertex 6 lateral, 13 medial (the crotch)
    struct LegRing { double y, r, front, back, lat, med, exponent; std::vector<Section::Bump> bumps; Weights w; const char* key; };
    const int th = side(kThighL, right), ca = side(kCalfL, right), fo = side(kFootL, right), ba = side(kBallL, right);
    const double lt_r = (d.knee_r * 2 + 0.0) * 0.5;  // knee radius
    (void)lt_r;
    const double y_thigh = d.crotch_y - 0.025, y_lthigh = d.knee_y + 0.075, y_calf = d.knee_y - 0.13,
                 y_ankle = d.ankle_y + 0.045;
    std::vector<LegRing> lr = {
        {y_thigh, 1.0, 1.04, 1.22, 1.02, 0.90, 2.1, {}, mix(kPelvis, th, 0.8f), "thigh"},
        {lerp(y_thigh, y_lthigh, 0.45), 1.0, 1.02, 1.0, 1.0, 0.95, 2.0, {}, one(th), nullptr},
        {y_lthigh, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, {}, one(th), "lower_thigh"},
        {d.knee_y, 1.0, 1.0, 0.95, 1.0, 1.0, 2.1, {{0, 25, 0.006}}, mix(th, ca, 0.5f), nullptr},
        {d.knee_y - 0.065, 1.0, 0.95, 1.05, 1.0, 1.0, 2.0, {}, one(ca), nullptr},
        {y_calf, 1.0, 0.88, 1.16, 1.0, 1.0, 2.0, {{200, 30, 0.004}}, one(ca), "calf"},
        {lerp(y_calf, y_ankle, 0.55), 1.0, 0.9, 1.1, 1.0, 1.0, 2.0, {}, one(ca), nullptr},
        {y_ankle, 1.0, 0.95, 1.05, 1.0, 1.0, 2.0, {}, one(ca), "ankle"},
        {d.ankle_y, 1.0, 1.0, 1.05, 1.08, 1.05, 2.2, {{100, 18, 0.007}, {262, 18, 0.006}}, mix(ca, fo, 0.4f), nullptr},
    };
    const double r_lthigh = ansur(d.sex, "lowerthighcircumference", d.build) / (2 * kPi);
    const double radius[] = {d.thigh_r, lerp(d.thigh_r, r_lthigh, 0.5), r_lthigh,
                             0.97 * d.knee_r, 0.93 * d.calf_r, d.calf_r,
                             lerp(d.calf_r, d.ankle_r, 0.6), d.ankle_r, 1.12 * d.ankle_r};
    const std::vector<std::pair<double, double>> leg_anchors = {
        {y_ankle, sc.get("ankle")}, {y_calf, sc.get("calf")}, {y_lthigh, sc.get("lower_thigh")}, {y_thigh, sc.get("thigh")}};
    std::vector<std::uint32_t> ring;
    for (std::size_t i = 0; i < lr.size(); ++i) {
      const LegRing& L = lr[i];
      Frame f = lf;
      f.center = L.y > calf.head_m.y ? onBoneAtY(thigh, L.y) : onBoneAtY(calf, L.y);
      f.center.y = L.y;
      const double rr = radius[i];
      Section sec{rr * L.front, rr * L.back, rr * L.lat, rr * L.med, L.exponent, L.bumps};
      const double ls = interpAnchors(L.y, leg_anchors);
      // Heavy thighs would cross the midline: flatten their inner side where they touch.
      sec.b_neg = std::min(sec.b_neg, (std::abs(f.center.x) - 0.008) / ls);
      ring = leg.grow(cage, f, sec, ls, L.w);
      if (i == 3) marks.knee[ri] = ring[leg.nearest(0.0 + step14 * 0.5)];
    }
    // Foot: rings sweep from the ankle (axis down) to the toes (axis forward); the first swept
    // ring reaches back and down to make the heel, and its top reaches as far forward as the
    // ankle ring above it (a shorter top folds the skin into a crease at the front of the ankle).
    const glm::dvec3 ank = d3(calf.tail_m);
    const double fl = d.foot_len / 0.246, fw = d.foot_w / 0.093;
    const double s_ankle = sc.get("ankle");
    // Ring angles (beta = 90): 0 = the instep, 90 = lateral, 180 = the sole, 270 = medial. The
    // heel ring bulges back beyond the Achilles tendon, the mid-foot rings lift the sole on the
    // medial side (the arch), and the rings of the ball and toes turn about the vertical
    // (gamma) so that the big toe reaches furthest forward and the little toe side falls back.
    struct FootRing { double beta_deg, dy, dz, dx, top, bottom, lat, med, exponent, gamma_deg; std::vector<Section::Bump> bumps; Weights w; double s; };
    const double fs = std::sqrt(s_ankle);
    const std::vector<FootRing> fr = {
        {35, -0.024, -0.006, 0.0, 0.050, 0.078, 0.034, 0.034, 2.2, 0.0, {}, mix(ca, fo, 0.75f), fs},
        {68, -0.036, 0.040, 0.002, 0.031, 0.040, 0.039, 0.040, 2.4, 0.0, {{220, 22, -0.009}}, one(fo), 1.0},
        {90, -0.042, 0.092, 0.004, 0.027, 0.034, 0.042, 0.044, 2.6, 0.0, {{215, 22, -0.012}}, one(fo), 1.0},
        {90, -0.051, 0.150, 0.006, 0.017, 0.025, 0.047, 0.046, 2.8, 6.0, {{220, 20, -0.004}}, mix(fo, ba, 0.5f), 1.0},
        {90, -0.059, 0.194, 0.008, 0.010, 0.013, 0.040, 0.044, 2.3, 14.0, {}, one(ba), 1.0},
    };
    for (std::size_t i = 0; i < fr.size(); ++i) {
      const FootRing& F = fr[i];
      const double beta = F.beta_deg * kPi / 180.0, gamma = F.gamma_deg * kPi / 180.0;
      Frame f;
      f.center = ank + glm::dvec3(sx * F.dx * fw, F.dy, F.dz * fl);
      f.a = {0, std::sin(beta), std::cos(beta)};
      f.b = {sx * std::cos(gamma), 0, -std::sin(gamma)};
      Section sec{F.top, F.bottom, F.lat * fw, F.med * fw, F.exponent, F.bumps};
      ring = leg.grow(cage, f, sec, F.s, F.w, 1);
      if (i == 0) marks.heel[ri] = ring[leg.nearest(180.0)];
    }
    const std::size_t lat = leg.nearest(90.0);
    cage.cap(rotated(ring, (lat + 14 - 6) % 14), 2, 5, glm::dvec3(-sx * 0.003, 0.002, 0.013), one(ba));
    marks.toe[ri] = ring[leg.nearest(0.0 + step14 * 0.5)];

    // ---------------- arm ----------------
    std::vector<std::uint32_t> aloop;
    auto T = [&](int rr, int col) { return rings[rr][right ? (24 - col) % 24 : col]; };
    aloop = {T(7, 5), T(7, 6), T(7, 7), T(8, 7), T(9, 7), T(10, 7), T(11, 7), T(11, 6), T(11, 5),
             T(10, 5), T(9, 5), T(8, 5)};
    marks.acromion[ri] = T(11, 6);
    const Bone& ua = skel.bones[side(kUpperArmL, right)];
    const Bone& fa = skel.bones[side(kLowerArmL, right)];
    const Bone& hb = skel.bones[side(kHandL, right)];
    // Every member's arm lies on the shared arm bones (only the root ring follows the torso's
    // opening), so skinning bends each member about its own arm axis.
    const glm::dvec3 J = d3(ua.head_m), dir = glm::normalize(d3(ua.direction()));
    Frame af;
    af.center = J;
    af.a = {0, 0, 1};
    af.b = {sx * std::sin(arm_down), std::cos(arm_down), 0};  // the top of the arm
    Tube arm(cage, aloop, af, 30.0, 15.0);
    arm.fix(-45.0, -1.0);  // loop vertex 0 is the front of the armpit; the loop runs backwards
    const int uab = side(kUpperArmL, right), fab = side(kLowerArmL, right), hab = side(kHandL, right),
              thb = side(kThumbL, right), clb = side(kClavicleL, right);
    const double L1 = d.upper_arm_len, L2 = d.forearm_len;
    struct ArmRing { double t, r, front, back, top, under, exponent; std::vector<Section::Bump> bumps; Weights w; };
    const double ur = d.upper_arm_r, fr_ = d.forearm_r, wr = d.wrist_r;
    std::vector<ArmRing> ar = {
        {0.06, 1.06 * ur, 1.0, 1.0, 1.10, 0.88, 2.0, {}, mix(clb, uab, 0.85f)},
        {0.50 * L1, ur, 1.05, 1.0, 1.0, 0.95, 2.0, {}, one(uab)},
        {L1 - 0.045, 0.86 * ur, 1.0, 1.0, 1.0, 0.95, 2.0, {}, one(uab)},
        {L1, lerp(0.86 * ur, fr_, 0.5), 1.0, 1.05, 1.0, 1.0, 2.0, {{180, 25, 0.005}}, mix(uab, fab, 0.5f)},
        {L1 + 0.055, fr_, 1.0, 1.0, 1.05, 0.98, 2.0, {}, one(fab)},
        {L1 + 0.55 * L2, lerp(fr_, wr, 0.55), 1.1, 1.1, 0.88, 0.88, 2.0, {}, one(fab)},
        {L1 + L2, wr, 1.18, 1.18, 0.78, 0.78, 2.0, {}, mix(fab, hab, 0.5f)},
    };
    const std::vector<std::pair<double, double>> arm_anchors = {
        {0.5 * L1, sc.get("upper_arm")}, {L1 + 0.055, sc.get("forearm")}, {L1 + L2, sc.get("wrist")}};
    // The first ring leaves the torso opening along the arm, wherever the torso's size put it.
    glm::dvec3 hole_center(0.0);
    for (std::uint32_t v : aloop) hole_center += cage.pos[v] / double(aloop.size());
    for (std::size_t i = 0; i < ar.size(); ++i) {
      const ArmRing& A = ar[i];
      Frame f = af;
      f.center = J + dir * A.t;
      if (i == 0) f.center = glm::dvec3(hole_center.x + sx * 0.012, J.y, J.z) + dir * 0.055 + af.b * 0.008;
      Section sec{A.r * A.front, A.r * A.back, A.r * A.top, A.r * A.under, A.exponent, A.bumps};
      ring = arm.grow(cage, f, sec, interpAnchors(A.t, arm_anchors), A.w);
      if (i == 3) marks.elbow[ri] = ring[arm.nearest(180.0 + 15.0)];
      if (i == 6) marks.wrist[ri] = ring[arm.nearest(180.0 + 15.0)];
    }
    // Hand: a mitten (fingers joined), palm facing the thigh, thumb forward. The palm runs
    // straight to the knuckles (ANSUR II palm length, 108 / 116 mm), which ride as a ridge over
    // the back of the hand; the finger mass narrows and thins towards the tips and curls
    // towards the palm (a relaxed hand, 30 degrees over the fingers), so it reads as a hand at
    // rest and not as a paddle. Ring axes: a = +Z (the thumb side), b = the back of the hand.
    const glm::dvec3 W = d3(fa.tail_m);
    const double hwid = 0.5 * d.hand_w, hs = sc.get("hand"), hand_len = d.hand_len;
    const double palm = ansur(d.sex, "palmlength"), fingers = hand_len - palm;
    struct HandRing { double t, width, thick, exponent, curl_deg; std::vector<Section::Bump> bumps; Weights w; double s; };
    const double fs_ = std::sqrt(hs);
    const std::vector<HandRing> hand_rings = {
        {0.025, 0.90 * hwid, 0.0165, 2.5, 0.0, {}, one(hab), hs},
        {0.070, 1.00 * hwid, 0.0155, 2.7, 0.0, {}, one(hab), hs},
        {palm - 0.004, 0.98 * hwid, 0.0140, 2.6, 0.0, {{90, 25, 0.0030}}, one(hab), hs},
        {palm + 0.35 * fingers, 0.90 * hwid, 0.0118, 2.5, 14.0, {}, one(hab), fs_},
        {palm + 0.70 * fingers, 0.80 * hwid, 0.0100, 2.4, 30.0, {}, one(hab), fs_},
    };
    glm::dvec3 centre = W, tangent = dir, back = af.b;
    double t_prev = 0.0;
    for (std::size_t i = 0; i < hand_rings.size(); ++i) {
      const HandRing& H = hand_rings[i];
      // Curl about the ring's a axis: the path turns from the hand's axis towards the palm (-b).
      const double curl = H.curl_deg * kPi / 180.0;
      const glm::dvec3 t_now = dir * std::cos(curl) - af.b * std::sin(curl);
      centre += (H.t - t_prev) * glm::normalize(tangent + t_now);
      tangent = t_now;
      back = af.b * std::cos(curl) + dir * std::sin(curl);
      t_prev = H.t;
      Frame f = af;
      f.center = centre;
      f.b = back;
      Section sec{H.width, H.width, H.thick, H.thick, H.exponent, H.bumps};
      if (i == 1) {
        // The quad facing forward between the palm rings stays open for the thumb.
        std::vector<std::uint32_t> prev = arm.last;
        std::vector<std::uint32_t> next(prev.size());
        ++arm.rings;
        for (std::size_t j = 0; j < prev.size(); ++j) {
          glm::dvec2 o = sec.at(arm.angle(j, arm.rings, 2)) * H.s;
          next[j] = cage.add(f.center + o.x * f.a + o.y * f.b, H.w);
        }
        const std::size_t a0 = arm.nearest(-15.0 * arm.dir);  // the thumb quad spans a0..a0+1
        const std::size_t a1 = (a0 + 1) % prev.size();
        for (std::size_t j = 0; j < prev.size(); ++j) {
          if (j == a0) continue;
          const std::size_t k = (j + 1) % prev.size();
          cage.quad(prev[j], prev[k], next[k], next[j]);
        }
        // Thumb tube of 4 from the opening, along the thumb bone: about 0.4 of the hand long
        // beyond the palm's edge, standing clear of the fingers, thinning to a rounded tip.
        const Bone& tb = skel.bones[thb];
        std::vector<std::uint32_t> tloop = {prev[a0], prev[a1], next[a1], next[a0]};
        glm::dvec3 tc(0.0);
        for (std::uint32_t v : tloop) tc += cage.pos[v] / 4.0;
        const glm::dvec3 tdir = glm::normalize(d3(tb.direction()));
        Frame tf;
        tf.center = tc;
        tf.a = glm::normalize(glm::cross(tdir, af.b));
        tf.b = glm::normalize(glm::cross(tdir, tf.a));
        Tube thumb(cage, tloop, tf, 0.0, 0.0);
        const double tlen = glm::length(d3(tb.direction()));
        const double t_r[] = {0.0150, 0.0145, 0.0132, 0.0115};
        const double t_at[] = {0.32, 0.54, 0.74, 0.93};
        std::vector<std::uint32_t> tring;
        for (int k = 0; k < 4; ++k) {
          Frame g = tf;
          g.center = tc + tdir * (tlen * t_at[k]);
          Section ts{t_r[k], t_r[k], t_r[k] * 0.85, t_r[k] * 0.85, 2.0, {}};
          tring = thumb.grow(cage, g, ts, fs_, k == 0 ? mix(hab, thb, 0.6f) : one(thb), 1);
        }
        cage.cap(tring, 1, 1, glm::dvec3(0.0), one(thb));
        arm.last = next;
        continue;
      }
      ring = arm.grow(cage, f, sec, H.s, H.w);
    }
    marks.hand_tip[ri] = ring[arm.nearest(90.0)];
    const std::size_t g15 = arm.nearest(15.0 * arm.dir);
    cage.cap(rotated(ring, (g15 + 12 - 6) % 12), 1, 5, tangent * (0.30 * fingers) - back * 0.002, one(hab));
    (void)hb;
  }
  return cage;
}

/// Drops unused cage vertices and makes every quad face outward (consistent orientation by a
/// breadth-first walk over shared edges, then the sign of the enclosed volume).
void finishCage(Cage& cage, std::vector<std::uint32_t>& remap) {
  const std::size_t n = cage.pos.size();
  std::vector<char> used(n, 0);
  for (const auto& q : cage.quads)
    for (std::uint32_t v : q) used[v] = 1;
  remap.assign(n, UINT32_MAX);
  std::vector<glm::dvec3> pos;
  std::vector<Weights> w;
  for (std::size_t i = 0; i < n; ++i)
    if (used[i]) {
      remap[i] = static_cast<std::uint32_t>(pos.size());
      pos.push_back(cage.pos[i]);
      w.push_back(cage.w[i]);
    }
  for (auto& q : cage.quads)
    for (auto& v : q) v = remap[v];
  cage.pos = std::move(pos);
  cage.w = std::move(w);

  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edge_faces;
  for (std::size_t f = 0; f < cage.quads.size(); ++f)
    for (int k = 0; k < 4; ++k) {
      std::uint32_t a = cage.quads[f][k], b = cage.quads[f][(k + 1) % 4];
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  auto hasDirected = [&](std::size_t f, std::uint32_t a, std::uint32_t b) {
    for (int k = 0; k < 4; ++k)
      if (cage.quads[f][k] == a && cage.quads[f][(k + 1) % 4] == b) return true;
    return false;
  };
  std::vector<char> done(cage.quads.size(), 0);
  for (std::size_t seed = 0; seed < cage.quads.size(); ++seed) {
    if (done[seed]) continue;
    done[seed] = 1;
    std::queue<std::size_t> todo;
    todo.push(seed);
    while (!todo.empty()) {
      const std::size_t f = todo.front();
      todo.pop();
      for (int k = 0; k < 4; ++k) {
        std::uint32_t a = cage.quads[f][k], b = cage.quads[f][(k + 1) % 4];
        for (std::size_t g : edge_faces[{std::min(a, b), std::max(a, b)}]) {
          if (g == f || done[g]) continue;
          if (hasDirected(g, a, b)) std::swap(cage.quads[g][1], cage.quads[g][3]);
          done[g] = 1;
          todo.push(g);
        }
      }
    }
  }
  double volume = 0.0;
  for (const auto& q : cage.quads) {
    volume += glm::dot(cage.pos[q[0]], glm::cross(cage.pos[q[1]], cage.pos[q[2]]));
    volume += glm::dot(cage.pos[q[0]], glm::cross(cage.pos[q[2]], cage.pos[q[3]]));
  }
  if (volume < 0)
    for (auto& q : cage.quads) std::swap(q[1], q[3]);
}

constexpr int kStride = 3 + kBones;

core::Result<QuadMesh> subdivide(const Cage& cage, int levels) {
  QuadMesh m;
  m.stride = kStride;
  m.quads = cage.quads;
  m.attributes.reserve(cage.pos.size() * kStride);
  for (std::size_t i = 0; i < cage.pos.size(); ++i) {
    for (int c = 0; c < 3; ++c) m.attributes.push_back(float(cage.pos[i][c]));
    for (int b = 0; b < kBones; ++b) m.attributes.push_back(cage.w[i][b]);
  }
  for (int l = 0; l < levels; ++l) {
    FIG_ASSIGN_OR_RETURN(m, catmullClark(m));
  }
  return m;
}

std::vector<glm::vec3> positionsOf(const QuadMesh& m) {
  std::vector<glm::vec3> p(m.vertexCount());
  for (std::size_t i = 0; i < p.size(); ++i)
    p[i] = {m.attributes[i * kStride], m.attributes[i * kStride + 1], m.attributes[i * kStride + 2]};
  return p;
}

/// Dominant bone of every vertex.
std::vector<int> dominantBones(const QuadMesh& m) {
  std::vector<int> d(m.vertexCount());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float* w = &m.attributes[i * kStride + 3];
    d[i] = static_cast<int>(std::max_element(w, w + kBones) - w);
  }
  return d;
}

/// UV unwrap: one cylindrical chart per body part (trunk with neck and head, each arm with its
/// hand, each leg with its foot), u = angle around the part's axis, v = position along it, laid
/// out side by side in [0, 1]^2 at about the same texel density (one unit = 2 m). The seams
/// run where they hide: down the middle of the back, along the underside of the arms (towards
/// the trunk in the A-pose) and along the inside of the legs. The mesh is not split at the seams
/// (one UV per vertex keeps every member, near set and landmark on the same vertex indices), so
/// the single row of triangles across each seam spans its chart's whole width; see
/// assets/README.md.
std::vector<glm::vec2> cylindricalUvs(const Skeleton& s, const std::vector<glm::vec3>& pos,
                                      const std::vector<int>& dom) {
  constexpr double kMetresPerUnit = 2.0;
  struct Chart { glm::dvec3 origin, axis, ref, side; double length, u0, u1, v0, v1; };
  // `ref` is the middle of the chart (u = 0.5); the seam is on the opposite side.
  auto chartFor = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 ref, double u0, double v0, double circumference_m) {
    Chart c;
    c.origin = a;
    c.length = glm::length(b - a);
    c.axis = (b - a) / c.length;
    c.ref = glm::normalize(ref - glm::dot(ref, c.axis) * c.axis);
    c.side = glm::cross(c.ref, c.axis);  // u grows to the figurine's left seen from the front
    c.u0 = u0;
    c.u1 = u0 + circumference_m / kMetresPerUnit;
    c.v0 = v0;
    c.v1 = v0 + c.length / kMetresPerUnit;
    return c;
  };
  const auto B = [&](int b) { return s.bones[b]; };
  const double top = B(kHead).tail_m.y + 0.01, bottom = B(kThighL).head_m.y - 0.12;
  std::vector<Chart> charts;
  // Trunk, neck and head: vertical axis, the front in the middle, the seam down the back.
  charts.push_back(chartFor({0, top, -0.01}, {0, bottom, -0.01}, {0, 0, 1}, 0.0, 0.5, 0.95));
  for (int r = 0; r < 2; ++r) {
    const bool right = r == 1;
    const double sx = right ? -1.0 : 1.0;
    // Arm and hand: from the shoulder to the finger tips, the top of the arm in the middle.
    const glm::dvec3 sh = d3(B(side(kUpperArmL, right)).head_m), tip = d3(B(side(kHandL, right)).tail_m);
    const glm::dvec3 arm_dir = glm::normalize(tip - sh);
    const glm::dvec3 arm_top = glm::cross(glm::cross(arm_dir, glm::dvec3(0, 1, 0)), arm_dir);
    charts.push_back(chartFor(sh, tip + 0.03 * arm_dir, arm_top, 0.5 + 0.2 * r, 0.5, 0.34));
    // Leg and foot: hip to floor, the outer side in the middle, the seam along the inner side.
    const glm::dvec3 hip = d3(B(side(kThighL, right)).head_m), ankle = d3(B(side(kCalfL, right)).tail_m);
    const glm::dvec3 floor = ankle + (ankle - hip) * (ankle.y / (hip.y - ankle.y));
    charts.push_back(chartFor(hip + glm::dvec3(0, 0.06, 0), floor, {sx, 0, 0}, 0.34 * r, 0.0, 0.62));
  }
  auto chartOf = [&](int b) {
    switch (b) {
      case kUpperArmL: case kLowerArmL: case kHandL: case kThumbL: return 1;
      case kThighL: case kCalfL: case kFootL: case kBallL: return 2;
      case kUpperArmR: case kLowerArmR: case kHandR: case kThumbR: return 3;
      case kThighR: case kCalfR: case kFootR: case kBallR: return 4;
      default: return 0;
    }
  };
  std::vector<glm::vec2> uv(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const Chart& c = charts[chartOf(dom[i])];
    const glm::dvec3 d = glm::dvec3(pos[i]) - c.origin;
    const double along = std::clamp(glm::dot(d, c.axis) / c.length, 0.0, 1.0);  // 0 at the top end
    const double phi = std::atan2(glm::dot(d, c.side), glm::dot(d, c.ref));
    const double u = 0.5 + 0.5 * phi / kPi;
    // glTF's v runs downwards: the top end of each chart gets the smaller v.
    uv[i] = glm::vec2(float(c.u0 + u * (c.u1 - c.u0)), float(1.0 - c.v1 + along * (c.v1 - c.v0)));
  }
  return uv;
}

/// A plane of the default pool before near sets are known.
struct PlaneSpec {
  std::string name;
  int bone;
  glm::dvec3 point;          ///< a point the plane passes through (rest pose)
  glm::vec3 tag;
  std::vector<PlaneMeasurement> measurements;
  std::vector<int> allowed;  ///< bones whose vertices may be near
  double radius;             ///< near vertices lie within this distance of the origin (m)
  const char* key;           ///< calibration key (= girth target)
  const char* column;        ///< ANSUR girth column
  /// Bones whose vertices count only up to `cap_m` along the bone from its head (the shoulder
  /// plane takes the deltoid cap of each upper arm, not the A-pose arm beyond it).
  std::vector<int> capped = {};
  double cap_m = 0.0;
};

std::vector<PlaneSpec> planeSpecs(const Dims& d, const Skeleton& s) {
  auto onBone = [&](int b, double y) {
    const Bone& bone = s.bones[b];
    return onBoneAtY(bone, y);
  };
  auto M = [](MeasurementId id, PlaneQuantity q) { return PlaneMeasurement{measurementName(id), q}; };
  using MI = MeasurementId;
  using Q = PlaneQuantity;
  const glm::vec3 X(1, 0, 0), Z(0, 0, 1);
  std::vector<PlaneSpec> p;
  // At the level of the deltoids' greatest protrusion, 3 cm below the acromion (ANSUR II
  // shoulder circumference, Gordon et al. 2014), where the shoulders are thin front to back.
  const double y_shoulder = d.acromion_y - 0.030;
  p.push_back({"hip", kPelvis, {0, d.hip_joint_y, 0}, X, {M(MI::kHipGirth, Q::kGirth), M(MI::kHipWidth, Q::kWidth)},
               {kPelvis, kSpine1, kThighL, kThighR}, 0.30, "hip", "buttockcircumference"});
  p.push_back({"waist", kSpine1, {0, d.waist_y, 0}, X, {M(MI::kWaistGirth, Q::kGirth), M(MI::kWaistDepth, Q::kDepth)},
               {kPelvis, kSpine1, kSpine2}, 0.30, "waist", "waistcircumference"});
  p.push_back({"chest", kSpine2, {0, d.chest_y, 0}, X, {M(MI::kChestGirth, Q::kGirth), M(MI::kChestWidth, Q::kWidth)},
               {kSpine1, kSpine2, kSpine3, kClavicleL, kClavicleR}, 0.30, "chest", "chestcircumference"});
  // ANSUR's shoulder circumference goes round the deltoids with the arms hanging. In the A-pose
  // a horizontal plane also cuts the arm shaft further out, so only the deltoid cap of each
  // upper arm (its top 30 %) is near; otherwise calibration crushes the torso to make up for it.
  p.push_back({"shoulder", kSpine3, {0, y_shoulder, 0}, X, {M(MI::kShoulderGirth, Q::kGirth)},
               {kSpine2, kSpine3, kClavicleL, kClavicleR, kUpperArmL, kUpperArmR}, 0.32, "shoulder",
               "shouldercircumference", {kUpperArmL, kUpperArmR}, 0.30 * d.upper_arm_len});
  p.push_back({"neck", kNeck, {0, d.cervicale_y - 0.012, 0}, X, {M(MI::kNeckGirth, Q::kGirth)},
               {kSpine3, kNeck, kHead}, 0.15, "neck", "neckcircumferencebase"});
  p.push_back({"head", kHead, {0, d.stature - 0.066, 0}, X, {M(MI::kHeadGirth, Q::kGirth)}, {kHead, kNeck}, 0.2,
               "head", "headcircumference"});
  for (int r = 0; r < 2; ++r) {
    const bool right = r == 1;
    const std::string sfx = right ? "_r" : "_l";
    const int ua = side(kUpperArmL, right), fa = side(kLowerArmL, right), ha = side(kHandL, right),
              th = side(kThighL, right), ca = side(kCalfL, right), fo = side(kFootL, right),
              cl = side(kClavicleL, right);
    const Bone& U = s.bones[ua];
    const glm::dvec3 J = d3(U.head_m), dir = glm::normalize(d3(U.direction()));
    const double L1 = d.upper_arm_len, L2 = d.forearm_len;
    p.push_back({"upper_arm" + sfx, ua, J + dir * (0.5 * L1), Z, {M(MI::kUpperArmGirth, Q::kGirth)},
                 {ua, cl}, 0.12, "upper_arm", "bicepscircumferenceflexed"});
    p.push_back({"forearm" + sfx, fa, J + dir * (L1 + 0.055), Z, {M(MI::kForearmGirth, Q::kGirth)},
                 {ua, fa}, 0.12, "forearm", "forearmcircumferenceflexed"});
    p.push_back({"wrist" + sfx, fa, J + dir * (L1 + L2 - 0.004), Z, {M(MI::kWristGirth, Q::kGirth)},
                 {fa, ha}, 0.10, "wrist", "wristcircumference"});
    p.push_back({"hand" + sfx, ha, J + dir * (L1 + L2 + 0.085), Z, {M(MI::kHandGirth, Q::kGirth)},
                 {ha}, 0.10, "hand", "handcircumference"});
    const double y_thigh = d.crotch_y - 0.025, y_lthigh = d.knee_y + 0.075, y_calf = d.knee_y - 0.13,
                 y_ankle = d.ankle_y + 0.045;
    p.push_back({"thigh" + sfx, th, onBone(th, y_thigh), Z, {M(MI::kThighGirth, Q::kGirth)},
                 {th, kPelvis}, 0.15, "thigh", "thighcircumference"});
    p.push_back({"lower_thigh" + sfx, th, onBone(th, y_lthigh), Z, {M(MI::kLowerThighGirth, Q::kGirth)},
                 {th, ca}, 0.12, "lower_thigh", "lowerthighcircumference"});
    p.push_back({"calf" + sfx, ca, onBone(ca, y_calf), Z, {M(MI::kCalfGirth, Q::kGirth)}, {ca, th}, 0.12, "calf",
                 "calfcircumference"});
    p.push_back({"ankle" + sfx, ca, onBone(ca, y_ankle), Z, {M(MI::kAnkleGirth, Q::kGirth)}, {ca, fo}, 0.10,
                 "ankle", "anklecircumference"});
  }
  return p;
}

/// Near set (Grabbe 2003, eq. 12): vertices of the allowed bones within a slab around the plane,
/// the slab widened until the projected points surround the origin in all 16 sectors.
std::vector<std::uint32_t> nearSet(const std::vector<glm::vec3>& pos, const std::vector<int>& dom,
                                   const PlaneSpec& spec, const PlaneFrame& frame, const Skeleton& skel) {
  std::vector<std::uint32_t> near;
  auto beyondCap = [&](std::size_t i) {
    if (std::find(spec.capped.begin(), spec.capped.end(), dom[i]) == spec.capped.end()) return false;
    const Bone& b = skel.bones[dom[i]];
    const glm::dvec3 dir = glm::normalize(d3(b.direction()));
    return glm::dot(glm::dvec3(pos[i]) - d3(b.head_m), dir) > spec.cap_m;
  };
  for (double slab = 0.003; slab < 0.05; slab *= 1.4) {
    near.clear();
    glm::dvec2 centroid(0.0);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (std::find(spec.allowed.begin(), spec.allowed.end(), dom[i]) == spec.allowed.end()) continue;
      if (beyondCap(i)) continue;
      const float dist = frame.signedDistance(pos[i]);
      if (std::abs(dist) > slab) continue;
      const glm::vec2 q = frame.project(pos[i]);
      if (glm::length(q) > spec.radius) continue;
      near.push_back(static_cast<std::uint32_t>(i));
      centroid += glm::dvec2(q);
    }
    if (near.empty()) continue;
    centroid /= double(near.size());
    std::array<int, 16> sectors{};
    for (std::uint32_t i : near) {
      const glm::dvec2 q = glm::dvec2(frame.project(pos[i])) - centroid;
      const double a = std::atan2(q.y, q.x) + kPi;
      ++sectors[std::min(15, static_cast<int>(a / (2 * kPi) * 16))];
    }
    if (std::all_of(sectors.begin(), sectors.end(), [](int c) { return c > 0; })) break;
  }
  return near;
}

PlaneFrame frameFor(const Skeleton& s, const PlaneSpec& p, float* cut_out) {
  const Bone& b = s.bones[p.bone];
  const glm::dvec3 h = d3(b.head_m), dir = d3(b.direction());
  double cut = glm::dot(p.point - h, dir) / glm::dot(dir, dir);
  cut = std::clamp(cut, 0.0, 1.0);
  if (cut_out) *cut_out = float(cut);
  return PlaneFrame::make(glm::vec3(h + cut * dir), glm::vec3(dir), p.tag);
}

/// One calibrated member: the subdivided mesh and the residual girth errors.
struct MemberBuild {
  QuadMesh mesh;
  CageMarks marks;
  std::vector<std::uint32_t> remap;
};

/// Area-weighted vertex normals of a quad mesh (sum of the quads' diagonal cross products).
std::vector<glm::dvec3> quadNormals(const QuadMesh& m) {
  std::vector<glm::dvec3> n(m.vertexCount(), glm::dvec3(0.0));
  auto P = [&](std::uint32_t v) {
    return glm::dvec3(m.attributes[v * kStride], m.attributes[v * kStride + 1], m.attributes[v * kStride + 2]);
  };
  for (const auto& q : m.quads) {
    const glm::dvec3 c = glm::cross(P(q[2]) - P(q[0]), P(q[3]) - P(q[1]));
    for (std::uint32_t v : q) n[v] += c;
  }
  for (glm::dvec3& v : n) {
    const double l = glm::length(v);
    if (l > 0) v /= l;
  }
  return n;
}

/// An elliptical Gaussian exp(-(dx^2 / 2 sx^2 + dy^2 / 2 sy^2)).
double gauss2(double dx, double dy, double sx, double sy) {
  return std::exp(-0.5 * (dx * dx / (sx * sx) + dy * dy / (sy * sy)));
}

/// Relief of the face in front of the subdivided head (metres along +Z, the face direction), as
/// a function of the lateral offset x and the height ys above the sellion, for the women's
/// median face (callers scale x and ys). The features a store mannequin carries, soft: brow
/// ridge over two eye sockets, a nose from the bridge to a rounded tip with its wings, lips,
/// the hollow under the lower lip and the chin. Proportions after ANSUR II medians (menton-
/// sellion 113 mm, interpupillary breadth 61.5 mm for women) and the usual facial thirds (tip
/// of the nose ~40 %, mouth ~62 % of the sellion-menton distance down); a design, not data.
double faceRelief(double x, double ys) {
  const double ax = std::abs(x);
  double h = 0.0;
  // Brow ridge and glabella: a band over the eyes, strongest between them.
  h += 0.0035 * gauss2(x, ys - 0.008, 0.030, 0.006);
  // Eye sockets, centred on the pupils (half the interpupillary breadth out).
  h -= 0.0075 * gauss2(ax - 0.031, ys + 0.012, 0.012, 0.009);
  // Nose: a ridge growing from the bridge (3 mm) to the tip (21 mm at ys = -0.045), widening
  // towards the tip, rounded under the tip to the subnasale.
  {
    const double tip = -0.045;
    double height, width;
    if (ys >= tip) {
      const double t = std::clamp(-ys / -tip, 0.0, 1.0);
      height = (0.003 + 0.018 * std::pow(t, 1.6)) * smooth01((0.016 - ys) / 0.014);
      width = 0.0055 + 0.0045 * t;
    } else {
      height = 0.021 * std::exp(-0.5 * std::pow((ys - tip) / 0.0055, 2.0));
      width = 0.010;
    }
    h += height * std::exp(-0.5 * x * x / (width * width));
    // The wings of the nose either side of the tip.
    h += 0.0050 * gauss2(ax - 0.013, ys - (tip - 0.003), 0.0055, 0.0060);
  }
  // Lips (upper and lower) and the hollow between the lower lip and the chin.
  h += 0.0035 * gauss2(x, ys + 0.063, 0.015, 0.0045);
  h += 0.0035 * gauss2(x, ys + 0.075, 0.013, 0.0050);
  h -= 0.0025 * gauss2(x, ys + 0.087, 0.014, 0.0045);
  // Chin.
  h += 0.0040 * gauss2(x, ys + 0.101, 0.013, 0.0070);
  return h;
}

/// Applies the face relief to the head of a subdivided member: every vertex that faces forward
/// (normal z >= 0.3, blended in to 0.7) and belongs to the head moves along +Z by the relief at
/// its place. A height field over the face, so it cannot fold the surface.
void sculptFace(QuadMesh& m, const Dims& d) {
  const double S = d.stature;
  const double y_sellion = S - ansur(d.sex, "tragiontopofhead") + 0.020;
  const double face_h = S - (y_sellion - ansur(d.sex, "mentonsellionlength"));
  const double kx = d.head_w / 0.147, kv = face_h / 0.220;
  const std::vector<glm::dvec3> n = quadNormals(m);
  for (std::size_t i = 0; i < n.size(); ++i) {
    float* a = &m.attributes[i * kStride];
    const double head = a[3 + kHead] + 0.5 * a[3 + kNeck];
    if (head <= 0.05 || a[2] <= 0.0f) continue;
    const double mask = smooth01((n[i].z - 0.3) / 0.4) * std::min(1.0, head);
    if (mask <= 0.0) continue;
    a[2] += float(mask * kx * faceRelief(a[0] / kx, (a[1] - y_sellion) / kv));
  }
}

/// The medial longitudinal arch: lifts the sole under the middle of each foot on its inner side,
/// up to 11 mm at 45 % of the foot length from the heel (a Gaussian of 15 % of the length)
/// fading out towards the outer edge, where the foot rests on the floor. Only vertices that
/// face down move, and only upwards along Y: a height field over the sole, so it cannot fold.
void sculptArches(QuadMesh& m, const Dims& d, const Skeleton& s) {
  const std::vector<glm::dvec3> n = quadNormals(m);
  for (std::size_t i = 0; i < n.size(); ++i) {
    float* a = &m.attributes[i * kStride];
    for (const bool right : {false, true}) {
      const double w = a[3 + side(kFootL, right)] + a[3 + side(kBallL, right)];
      if (w < 0.5 || n[i].y > -0.3) continue;
      const double sx = right ? -1.0 : 1.0;
      const glm::dvec3 ank = d3(s.bones[side(kCalfL, right)].tail_m);
      const double u = (a[2] - (ank.z - 0.035)) / d.foot_len;
      const double along = std::exp(-0.5 * std::pow((u - 0.45) / 0.15, 2.0));
      const double medial = smooth01((sx * (ank.x - a[0]) + 0.005) / 0.030);
      const double mask = smooth01((-n[i].y - 0.3) / 0.4) * std::min(1.0, 2.0 * (w - 0.5));
      a[1] += float(0.011 * along * medial * mask);
    }
  }
}

/// Calibrates one member. With `fixed_near` (one set per plane spec, from the average member)
/// the girths are measured exactly as the finished pool measures them.
core::Result<MemberBuild> buildMember(const Dims& d, const Skeleton& s, int levels, int iterations,
                                      const std::vector<std::vector<std::uint32_t>>* fixed_near) {
  const std::vector<PlaneSpec> specs = planeSpecs(d, s);
  RingScales sc;
  MemberBuild out;
  for (int it = 0; it <= iterations; ++it) {
    CageMarks marks;
    Cage cage = buildCage(d, s, sc, marks);
    finishCage(cage, out.remap);
    FIG_ASSIGN_OR_RETURN(QuadMesh m, subdivide(cage, levels));
    sculptFace(m, d);
    sculptArches(m, d, s);
    out.mesh = std::move(m);
    out.marks = marks;
    if (it == iterations) break;
    const std::vector<glm::vec3> pos = positionsOf(out.mesh);
    const std::vector<int> dom = dominantBones(out.mesh);
    for (std::size_t pi = 0; pi < specs.size(); ++pi) {
      const PlaneSpec& p = specs[pi];
      if (p.name.size() > 2 && p.name.compare(p.name.size() - 2, 2, "_r") == 0) continue;
      const PlaneFrame f = frameFor(s, p, nullptr);
      const std::vector<std::uint32_t> near = fixed_near ? (*fixed_near)[pi] : nearSet(pos, dom, p, f, s);
      const double girth = measureHull(pos, near, f).girth_m;
      const double target = ansur(d.sex, p.column, d.build);
      if (girth > 1e-4) sc.scale[p.key] = sc.get(p.key) * std::clamp(target / girth, 0.7, 1.4);
    }
  }
  return out;
}

}  // namespace

std::vector<GirthTarget> girthTargets(Sex sex) {
  std::vector<GirthTarget> t;
  const Dims d = makeDims(sex, Build::kAverage);
  const Skeleton s = makeSkeleton(d);
  for (const PlaneSpec& p : planeSpecs(d, s))
    t.push_back({p.name, p.measurements[0].name, 100 * ansur(sex, p.column, Build::kThin),
                 100 * ansur(sex, p.column, Build::kAverage), 100 * ansur(sex, p.column, Build::kThick)});
  return t;
}

core::Result<Pool> generateDefaultPool(const PoolGeneratorOptions& options) {
  if (options.subdivision_levels < 1 || options.subdivision_levels > 3)
    return core::Status::invalidArgument("subdivision_levels = " +
                                         std::to_string(options.subdivision_levels) +
                                         " must be in 1..3");
  if (options.calibration_iterations < 0 || options.calibration_iterations > 50)
    return core::Status::invalidArgument("calibration_iterations = " +
                                         std::to_string(options.calibration_iterations) +
                                         " must be in 0..50");
  Pool pool;
  pool.sex = options.sex;
  const Dims avg = makeDims(options.sex, Build::kAverage);
  pool.skeleton = makeSkeleton(avg);
  const Skeleton& s = pool.skeleton;
  const Build builds[] = {Build::kThin, Build::kAverage, Build::kThick};
  const char* names[] = {"thin", "average", "thick"};
  std::vector<MemberBuild> mb(3);
  FIG_ASSIGN_OR_RETURN(mb[1], buildMember(avg, s, options.subdivision_levels,
                                          options.calibration_iterations, nullptr));
  std::vector<std::vector<std::uint32_t>> near_sets;
  {
    const std::vector<glm::vec3> pos = positionsOf(mb[1].mesh);
    const std::vector<int> dom = dominantBones(mb[1].mesh);
    for (const PlaneSpec& sp : planeSpecs(avg, s))
      near_sets.push_back(nearSet(pos, dom, sp, frameFor(s, sp, nullptr), s));
  }
  for (int m : {0, 2}) {
    FIG_ASSIGN_OR_RETURN(mb[m], buildMember(makeDims(options.sex, builds[m]), s, options.subdivision_levels,
                                            options.calibration_iterations, &near_sets));
  }
  pool.base_member = 1;
  const QuadMesh& base = mb[1].mesh;
  const std::size_t nv = base.vertexCount();
  for (const MemberBuild& m : mb)
    if (m.mesh.vertexCount() != nv || m.mesh.quads != base.quads)
      return core::Status::internal("pool members do not share their topology");

  // Shared topology, UVs (planar front projection; the mannequin is untextured) and weights.
  core::Mesh& mesh = pool.mesh;
  mesh.indices.reserve(base.quads.size() * 6);
  for (const auto& q : base.quads)
    for (std::uint32_t v : {q[0], q[1], q[2], q[0], q[2], q[3]}) mesh.indices.push_back(v);
  mesh.joints.resize(nv);
  mesh.weights.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const float* w = &base.attributes[i * kStride + 3];
    std::array<int, kBones> order;
    for (int b = 0; b < kBones; ++b) order[b] = b;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return w[a] > w[b]; });
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) sum += std::max(0.0f, w[order[k]]);
    for (int k = 0; k < 4; ++k) {
      const float wk = std::max(0.0f, w[order[k]]) / sum;
      mesh.joints[i][k] = wk > 0.0f ? static_cast<std::uint16_t>(order[k]) : 0;
      mesh.weights[i][k] = wk;
    }
  }
  for (std::size_t m = 0; m < mb.size(); ++m) {
    PoolMember member;
    member.name = names[m];
    member.positions = positionsOf(mb[m].mesh);
    core::Mesh tmp;
    tmp.positions = member.positions;
    tmp.indices = mesh.indices;
    core::computeVertexNormals(tmp);
    member.normals = std::move(tmp.normals);
    pool.members.push_back(std::move(member));
  }
  // Stand every member on the floor (y = 0) with the same offset so they stay aligned.
  float floor_y = pool.members[1].positions[0].y;
  for (const glm::vec3& p : pool.members[1].positions) floor_y = std::min(floor_y, p.y);
  for (PoolMember& m : pool.members)
    for (glm::vec3& p : m.positions) p.y -= floor_y;
  for (Bone& b : pool.skeleton.bones) {
    b.head_m.y -= floor_y;
    b.tail_m.y -= floor_y;
  }
  mesh.positions = pool.members[1].positions;
  mesh.normals = pool.members[1].normals;
  mesh.uvs = cylindricalUvs(pool.skeleton, mesh.positions, dominantBones(base));

  // Planes with near sets from the average member.
  const std::vector<glm::vec3>& P = mesh.positions;
  const std::vector<int> dom = dominantBones(base);
  std::vector<PlaneSpec> specs = planeSpecs(avg, s);
  for (PlaneSpec& sp : specs) sp.point.y -= floor_y;
  for (std::size_t pi = 0; pi < specs.size(); ++pi) {
    const PlaneSpec& sp = specs[pi];
    CuttingPlane cp;
    cp.name = sp.name;
    cp.bone = sp.bone;
    cp.tag = sp.tag;
    frameFor(pool.skeleton, sp, &cp.cut);
    cp.near = near_sets[pi];
    cp.measurements = sp.measurements;
    pool.planes.push_back(std::move(cp));
  }

  // Body areas (eq. 10): along each chain, the span between two consecutive planes.
  FIG_RETURN_IF_ERROR(rules::addStandardAreas(pool, /*hand_with_thumb=*/true));
  const PlaneFrame hip_frame = pool.planeFrame(pool.planes[pool.findPlane("hip")]);
  rules::assignVertexAreas(pool, P, [&](std::size_t i) {
    const int b = dom[i];
    const rules::Side sd = P[i].x < 0 ? rules::Side::kRight : rules::Side::kLeft;
    const bool arm = b == kUpperArmL || b == kLowerArmL || b == kHandL || b == kThumbL ||
                     b == kUpperArmR || b == kLowerArmR || b == kHandR || b == kThumbR;
    const bool leg = b == kThighL || b == kCalfL || b == kFootL || b == kBallL || b == kThighR ||
                     b == kCalfR || b == kFootR || b == kBallR;
    if (arm) return std::pair{rules::Limb::kArm, sd};
    if (leg || (b == kPelvis && hip_frame.signedDistance(P[i]) < 0)) return std::pair{rules::Limb::kLeg, sd};
    return std::pair{rules::Limb::kTrunk, sd};
  });

  // Landmarks: cage vertices keep their index through subdivision (vertex points come first).
  const CageMarks& mk = mb[1].marks;
  const std::vector<std::uint32_t>& rm = mb[1].remap;
  auto lm = [&](const std::string& name, std::uint32_t cage_vertex) {
    pool.landmarks.push_back({name, rm[cage_vertex]});
    return static_cast<int>(pool.landmarks.size() - 1);
  };
  auto lmv = [&](const std::string& name, std::uint32_t v) {
    pool.landmarks.push_back({name, v});
    return static_cast<int>(pool.landmarks.size() - 1);
  };
  auto extreme = [&](auto&& filter, glm::vec3 dir) {
    std::uint32_t best = 0;
    float bd = -1e9f;
    for (std::size_t i = 0; i < nv; ++i)
      if (filter(i) && glm::dot(P[i], dir) > bd) {
        bd = glm::dot(P[i], dir);
        best = static_cast<std::uint32_t>(i);
      }
    return best;
  };
  lmv("top_of_head", extreme([](std::size_t) { return true; }, {0, 1, 0}));
  lm("cervicale", mk.cervicale);
  lm("acromion_l", mk.acromion[0]);
  lm("acromion_r", mk.acromion[1]);
  lm("chest_front", mk.chest_front);
  lm("omphalion", mk.waist_front);
  lm("iliac_crest_l", mk.iliac_l);
  lm("trochanter_l", mk.hip_l);
  lm("crotch", mk.crotch);
  lm("knee_l", mk.knee[0]);
  lm("knee_r", mk.knee[1]);
  // Lateral malleolus (ANSUR II 'lateralmalleolusheight': floor to the outer ankle bone): the
  // lateral-facing vertex of each lower leg whose height above the sole is closest to the
  // survey's median (the ankle ring of the cage sits 1.2 cm higher to leave the foot room).
  {
    const double y_mall = ansur(options.sex, "lateralmalleolusheight");
    lmv("ankle_l", rules::lateralVertexNear(P, mesh.normals, dom, {kCalfL, kFootL}, rules::Side::kLeft, y_mall, nullptr));
    lmv("ankle_r", rules::lateralVertexNear(P, mesh.normals, dom, {kCalfR, kFootR}, rules::Side::kRight, y_mall, nullptr));
  }
  lm("elbow_l", mk.elbow[0]);
  lm("elbow_r", mk.elbow[1]);
  lm("wrist_l", mk.wrist[0]);
  lm("wrist_r", mk.wrist[1]);
  const glm::vec3 hand_dir = glm::normalize(s.bones[kHandL].direction());
  lmv("hand_tip_l", extreme([&](std::size_t i) { return dom[i] == kHandL; }, hand_dir));
  lmv("heel_l", extreme([&](std::size_t i) { return dom[i] == kFootL; }, {0, -0.3f, -1}));
  lmv("toe_tip_l", extreme([&](std::size_t i) { return dom[i] == kBallL; }, {0, 0, 1}));
  // Iliocristale (ANSUR II: the highest point of the iliac crest, at the side of the body; Gordon
  // et al. 2014) lies above the omphalion: by 15 +- 19 mm for women and 5 +- 21 mm for men in the
  // training split. It gets its own vertex on the left flank: the lateral-facing trunk vertex
  // whose height is closest to the survey's median in the cage frame (the frame of the waist
  // ring) and at least 5 mm off the omphalion's height, so that a builder can impose the two
  // heights separately. `iliac_crest_l` (on the waist ring, what iliac_crest_height measures
  // for now) stays until the builder imposes the height at this landmark.
  {
    const double y_iliac = ansur(options.sex, "iliocristaleheight") - floor_y;
    const float y_omph = P[rm[mk.waist_front]].y;
    lmv("iliocristale_l", rules::lateralVertexNear(P, mesh.normals, dom, {kPelvis, kSpine1, kSpine2}, rules::Side::kLeft, y_iliac,
                                     [&](std::size_t i) { return std::abs(P[i].y - y_omph) >= 0.005f; }));
  }
  FIG_RETURN_IF_ERROR(addStandardVerticalMeasures(pool));
  pool.description = std::string("Figurine default ") + sexName(options.sex) +
                     " pool: procedural Catmull-Clark body, proportions from ANSUR II training "
                     "split percentiles (2nd/50th/98th, thin/thick at least 50 % beyond)";
  FIG_RETURN_IF_ERROR(pool.validate());
  return pool;
}

}  // namespace figurine::avatar
