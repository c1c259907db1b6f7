#include "avatar/measurement_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace figurine::avatar {
namespace {

using M = MeasurementId;

size_t ix(MeasurementId id) { return static_cast<size_t>(index(id)); }

std::string cm(double v) { return formatCm(v) + " cm"; }

std::string nameValue(MeasurementId id, double v) {
  return std::string(measurementName(id)) + " = " + cm(v);
}

// ---- measurement lines for eq. 3 ----------------------------------------------------------

struct Dir {
  double x, y, z;
};

// The angle table of eq. 3: the direction of every measurement line in the figurine's rest
// pose (an A-pose: arms 45° below horizontal, legs 5° apart), as the tilt from the vertical and
// the azimuth in the horizontal plane (0° = side to side, 90° = front to back). Girths use the
// normal of the tape's plane (the axis of the body part they wrap), widths and depths their
// caliper line, vertical measurements the body or limb axis.
struct LineAngles {
  MeasurementId id;
  double tilt_deg;
  double azimuth_deg;
};
constexpr LineAngles kLineAngles[kMeasurementCount] = {
    {M::kBodyHeight, 0, 0},       {M::kCervicaleHeight, 0, 0},   {M::kShoulderHeight, 0, 0},
    {M::kChestHeight, 0, 0},      {M::kWaistHeight, 0, 0},       {M::kIliacCrestHeight, 0, 0},
    {M::kHipHeight, 0, 0},        {M::kCrotchHeight, 0, 0},      {M::kKneeHeight, 0, 0},
    {M::kAnkleHeight, 0, 0},      {M::kArmLength, 45, 0},        {M::kUpperArmLength, 45, 0},
    {M::kForearmLength, 45, 0},   {M::kHandLength, 45, 0},       {M::kFootLength, 90, 90},
    {M::kNeckGirth, 0, 0},        {M::kShoulderGirth, 0, 0},     {M::kChestGirth, 0, 0},
    {M::kWaistGirth, 0, 0},       {M::kHipGirth, 0, 0},          {M::kUpperArmGirth, 45, 0},
    {M::kForearmGirth, 45, 0},    {M::kWristGirth, 45, 0},       {M::kHandGirth, 45, 0},
    {M::kThighGirth, 5, 0},       {M::kLowerThighGirth, 5, 0},   {M::kCalfGirth, 5, 0},
    {M::kAnkleGirth, 5, 0},       {M::kHeadGirth, 0, 0},         {M::kShoulderWidth, 90, 0},
    {M::kChestWidth, 90, 0},      {M::kWaistWidth, 90, 0},       {M::kHipWidth, 90, 0},
    {M::kChestDepth, 90, 90},     {M::kWaistDepth, 90, 90},      {M::kHipDepth, 90, 90},
};

constexpr bool lineAnglesInIndexOrder() {
  for (int i = 0; i < kMeasurementCount; ++i) {
    if (index(kLineAngles[i].id) != i) return false;
  }
  return true;
}
static_assert(lineAnglesInIndexOrder(), "kLineAngles must be in MeasurementId order");

Dir lineDirection(MeasurementId id) {
  const LineAngles& l = kLineAngles[index(id)];
  const double t = l.tilt_deg * std::numbers::pi / 180.0;
  const double az = l.azimuth_deg * std::numbers::pi / 180.0;
  return {std::sin(t) * std::cos(az), std::cos(t), std::sin(t) * std::sin(az)};
}

// ---- verification rules -------------------------------------------------------------------

struct OrderRule {
  MeasurementId lower;
  MeasurementId upper;
  double tolerance_cm;  // lower < upper + tolerance
};

// Orderings that every ANSUR II training subject satisfies (checked by a test). The vertical
// chain follows the landmarks down the body; omphalion and iliac crest heights cross over in
// most subjects, so each is ordered only against its neighbours above and below. Nine men have
// crotch_height up to 0.9 cm above trochanterion: hence the tolerance.
constexpr OrderRule kOrderRules[] = {
    {M::kCervicaleHeight, M::kBodyHeight, 0},
    {M::kShoulderHeight, M::kCervicaleHeight, 0},
    {M::kChestHeight, M::kShoulderHeight, 0},
    {M::kWaistHeight, M::kChestHeight, 0},
    {M::kIliacCrestHeight, M::kChestHeight, 0},
    {M::kHipHeight, M::kWaistHeight, 0},
    {M::kHipHeight, M::kIliacCrestHeight, 0},
    {M::kCrotchHeight, M::kHipHeight, kCrotchAboveHipToleranceCm},
    {M::kKneeHeight, M::kCrotchHeight, 0},
    {M::kAnkleHeight, M::kKneeHeight, 0},
    {M::kUpperArmLength, M::kArmLength, 0},
    {M::kForearmLength, M::kArmLength, 0},
    {M::kHandLength, M::kArmLength, 0},
    {M::kWristGirth, M::kForearmGirth, 0},
    {M::kWristGirth, M::kUpperArmGirth, 0},
    {M::kAnkleGirth, M::kCalfGirth, 0},
    {M::kCalfGirth, M::kThighGirth, 0},
    {M::kLowerThighGirth, M::kThighGirth, 0},
    {M::kNeckGirth, M::kChestGirth, 0},
    {M::kNeckGirth, M::kShoulderGirth, 0},
};

struct SectionRule {
  MeasurementId girth, width, depth;
};
constexpr SectionRule kSectionRules[] = {
    {M::kChestGirth, M::kChestWidth, M::kChestDepth},
    {M::kWaistGirth, M::kWaistWidth, M::kWaistDepth},
    {M::kHipGirth, M::kHipWidth, M::kHipDepth},
};

// Ramanujan's second approximation of the perimeter of an ellipse with full axes w and d.
double ellipsePerimeter(double w, double d) {
  const double a = w / 2.0;
  const double b = d / 2.0;
  if (a + b <= 0.0) return 0.0;
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return std::numbers::pi * (a + b) * (1.0 + 3.0 * h / (10.0 + std::sqrt(4.0 - 3.0 * h)));
}

// ---- small dense linear algebra for the Gaussian conditioning -----------------------------

// In-place Cholesky factor (lower) of an n×n SPD matrix; false when not positive definite.
bool cholesky(std::vector<double>& a, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a[static_cast<size_t>(j * n + j)];
    for (int k = 0; k < j; ++k) d -= a[static_cast<size_t>(j * n + k)] * a[static_cast<size_t>(j * n + k)];
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    a[static_cast<size_t>(j * n + j)] = d;
    for (int i = j + 1; i < n; ++i) {
      double s = a[static_cast<size_t>(i * n + j)];
      for (int k = 0; k < j; ++k) s -= a[static_cast<size_t>(i * n + k)] * a[static_cast<size_t>(j * n + k)];
      a[static_cast<size_t>(i * n + j)] = s / d;
    }
  }
  return true;
}

// Solves L Lᵀ x = b in place.
void choleskySolve(const std::vector<double>& l, int n, std::vector<double>& b) {
  for (int i = 0; i < n; ++i) {
    double s = b[static_cast<size_t>(i)];
    for (int k = 0; k < i; ++k) s -= l[static_cast<size_t>(i * n + k)] * b[static_cast<size_t>(k)];
    b[static_cast<size_t>(i)] = s / l[static_cast<size_t>(i * n + i)];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[static_cast<size_t>(i)];
    for (int k = i + 1; k < n; ++k) s -= l[static_cast<size_t>(k * n + i)] * b[static_cast<size_t>(k)];
    b[static_cast<size_t>(i)] = s / l[static_cast<size_t>(i * n + i)];
  }
}

// The members of the equivalence class D(main) (Grabbe 2003 eq. 2) other than main.
std::vector<MeasurementId> subordinates(const PaperTable& table, MeasurementId main) {
  std::vector<MeasurementId> out;
  for (int j = 0; j < kMeasurementCount; ++j) {
    const MeasurementId mj = measurementAt(j);
    if (mj != main && table.main[static_cast<size_t>(j)] == main) out.push_back(mj);
  }
  return out;
}

std::vector<MeasurementId> classMains(const PaperTable& table) {
  std::vector<MeasurementId> out;
  for (int j = 0; j < kMeasurementCount; ++j) {
    const MeasurementId mj = measurementAt(j);
    if (table.main[static_cast<size_t>(j)] == mj) out.push_back(mj);
  }
  return out;
}

core::Status adaptHorizontal(const std::array<double, kMeasurementCount>& a, MeasurementId main,
                             const std::vector<MeasurementId>& subs, PaperState& s) {
  std::vector<MeasurementId> fixed_subs;
  for (MeasurementId j : subs) {
    if (s.fixed[ix(j)]) fixed_subs.push_back(j);
  }
  if (s.fixed[ix(main)] && fixed_subs.size() > 1) {
    std::string names;
    for (size_t k = 0; k < fixed_subs.size(); ++k) {
      names += (k ? (k + 1 == fixed_subs.size() ? " and " : ", ") : "") +
               std::string(measurementName(fixed_subs[k]));
    }
    return core::Status::invalidArgument(
        names + " are entered together with " + measurementName(main) +
        ": the paper's method (Grabbe 2003 §3.3) allows at most one fixed measurement besides " +
        "the main one in a class; enter fewer or use --method stat");
  }
  if (!s.fixed[ix(main)] && !fixed_subs.empty()) {
    // Case 2: the modifiable main becomes the geometric mean of w(m_k)/a_ik over the fixed k.
    double log_sum = 0.0;
    for (MeasurementId k : fixed_subs) log_sum += std::log(s.value_cm[ix(k)] / a[ix(k)]);
    s.value_cm[ix(main)] = std::exp(log_sum / static_cast<double>(fixed_subs.size()));
    s.source[ix(main)] = s.known[ix(main)] ? MeasurementSource::kAdapted
                                           : MeasurementSource::kPredicted;
    s.known[ix(main)] = true;
  }
  const double w_main = s.value_cm[ix(main)];
  const bool case3 = s.fixed[ix(main)] && fixed_subs.size() == 1;
  for (MeasurementId j : subs) {
    if (s.fixed[ix(j)]) continue;
    double w = a[ix(j)] * w_main;  // eq. 1 (cases 1 and 2)
    bool adapted = false;
    if (case3) {
      const MeasurementId k = fixed_subs.front();
      w = paperEq3(a[ix(j)], w_main, a[ix(k)], s.value_cm[ix(k)],
                   measurementLineAngleDeg(j, k));
      adapted = std::fabs(w - a[ix(j)] * w_main) > 1e-9 * w_main;
    }
    s.value_cm[ix(j)] = w;
    s.known[ix(j)] = true;
    s.source[ix(j)] = adapted ? MeasurementSource::kAdapted : MeasurementSource::kPredicted;
  }
  return core::Status::ok();
}

void adaptVertical(const std::array<double, kMeasurementCount>& a, MeasurementId main,
                   const std::vector<MeasurementId>& subs, PaperState& s) {
  std::vector<MeasurementId> fixed_subs;
  for (MeasurementId j : subs) {
    if (s.fixed[ix(j)]) fixed_subs.push_back(j);
  }
  if (!s.fixed[ix(main)] && !fixed_subs.empty()) {
    // The main from the longest fixed subordinate: w(m_i) = w(m_k) / a_ik.
    MeasurementId longest = fixed_subs.front();
    for (MeasurementId k : fixed_subs) {
      if (s.value_cm[ix(k)] > s.value_cm[ix(longest)]) longest = k;
    }
    s.value_cm[ix(main)] = s.value_cm[ix(longest)] / a[ix(longest)];
    s.source[ix(main)] = s.known[ix(main)] ? MeasurementSource::kAdapted
                                           : MeasurementSource::kPredicted;
    s.known[ix(main)] = true;
  }
  // Anchors: the sentinel (a = 0, w = 0), the main (a = 1) and every fixed subordinate, sorted
  // by coefficient (stable, so equal coefficients keep catalogue order).
  struct Anchor {
    double a, w;
    bool sentinel_or_main;
  };
  std::vector<Anchor> anchors{{0.0, 0.0, true}, {1.0, s.value_cm[ix(main)], true}};
  for (MeasurementId k : fixed_subs) anchors.push_back({a[ix(k)], s.value_cm[ix(k)], false});
  std::stable_sort(anchors.begin(), anchors.end(),
                   [](const Anchor& x, const Anchor& y) { return x.a < y.a; });
  for (MeasurementId j : subs) {
    if (s.fixed[ix(j)]) continue;
    const double aj = a[ix(j)];
    size_t u = 0;
    while (u < anchors.size() && anchors[u].a < aj) ++u;
    double w;
    bool pure = false;
    if (u == anchors.size()) {
      // Above every anchor (only with a coefficient above 1): eq. 1 relative to the top one.
      const Anchor& top = anchors.back();
      w = top.a > 0.0 ? top.w * aj / top.a : 0.0;
    } else if (u == 0 || anchors[u].a == aj) {
      w = anchors[u].w * (anchors[u].a > 0.0 ? aj / anchors[u].a : 0.0);
      pure = anchors[u].sentinel_or_main;
    } else {
      // Eqs. 4–6: t = (a_j − a_l)/(a_u − a_l), w(m_j) = w(m_l) + t (w(m_u) − w(m_l)).
      const Anchor& lo = anchors[u - 1];
      const Anchor& hi = anchors[u];
      const double t = (aj - lo.a) / (hi.a - lo.a);
      w = lo.w + t * (hi.w - lo.w);
      pure = lo.sentinel_or_main && hi.sentinel_or_main;
    }
    s.value_cm[ix(j)] = w;
    s.known[ix(j)] = true;
    s.source[ix(j)] = pure ? MeasurementSource::kPredicted : MeasurementSource::kAdapted;
  }
}

// Clamps the modifiable values of `values` until no rule is broken. Returns an error when a
// rule is broken by values that may not change (`fixed`).
core::Status clampToRules(Sex sex, const MeasurementTables& tables,
                          std::array<double, kMeasurementCount>& v,
                          const std::array<bool, kMeasurementCount>& fixed,
                          std::array<MeasurementSource, kMeasurementCount>& source,
                          std::vector<std::string>& notes) {
  constexpr double kMarginCm = 0.2;  // clamped values end this far inside the rule
  auto note = [&](MeasurementId id, double before, const std::string& why) {
    source[ix(id)] = MeasurementSource::kAdapted;
    notes.push_back(std::string(measurementName(id)) + " predicted " + cm(before) +
                    ", clamped to " + cm(v[ix(id)]) + " (" + why + ")");
  };
  for (int pass = 0; pass < 8; ++pass) {
    bool changed = false;
    for (int j = 0; j < kMeasurementCount; ++j) {
      const MeasurementId id = measurementAt(j);
      if (fixed[ix(id)]) continue;
      const auto [lo, hi] = plausibleRange(tables, sex, id);
      const double before = v[ix(id)];
      if (before < lo || before > hi) {
        v[ix(id)] = std::clamp(before, lo, hi);
        note(id, before, "plausible range " + formatCm(lo) + "–" + cm(hi));
        changed = true;
      }
    }
    for (const OrderRule& r : kOrderRules) {
      const double limit = v[ix(r.upper)] + r.tolerance_cm;
      if (v[ix(r.lower)] < limit) continue;
      const std::string why = std::string(measurementName(r.lower)) + " must be below " +
                              measurementName(r.upper);
      if (!fixed[ix(r.lower)]) {
        const double before = v[ix(r.lower)];
        v[ix(r.lower)] = limit - kMarginCm;
        note(r.lower, before, why);
      } else if (!fixed[ix(r.upper)]) {
        const double before = v[ix(r.upper)];
        v[ix(r.upper)] = v[ix(r.lower)] - r.tolerance_cm + kMarginCm;
        note(r.upper, before, why);
      } else {
        continue;  // both fixed: reported by the final verification
      }
      changed = true;
    }
    for (const SectionRule& r : kSectionRules) {
      for (MeasurementId part : {r.width, r.depth}) {
        if (v[ix(part)] <= v[ix(r.girth)] / 2.0) continue;
        const std::string why = std::string(measurementName(part)) + " must be at most " +
                                measurementName(r.girth) + " / 2";
        if (!fixed[ix(part)]) {
          const double before = v[ix(part)];
          v[ix(part)] = v[ix(r.girth)] / 2.0 - kMarginCm;
          note(part, before, why);
        } else if (!fixed[ix(r.girth)]) {
          const double before = v[ix(r.girth)];
          v[ix(r.girth)] = 2.0 * v[ix(part)] + kMarginCm;
          note(r.girth, before, why);
        } else {
          continue;
        }
        changed = true;
      }
      const double e = ellipsePerimeter(v[ix(r.width)], v[ix(r.depth)]);
      const double g = v[ix(r.girth)];
      if (g >= kEllipseGirthMin * e && g <= kEllipseGirthMax * e) continue;
      const double target = std::clamp(g, kEllipseGirthMin * e, kEllipseGirthMax * e);
      const std::string why = "ellipse bound of " + std::string(measurementName(r.girth));
      if (!fixed[ix(r.girth)]) {
        v[ix(r.girth)] = target * (g < target ? 1.001 : 0.999);
        note(r.girth, g, why);
      } else {
        // Scale the modifiable width/depth so that the ellipse fits the fixed girth.
        const double f = g < target ? (g / (kEllipseGirthMin * e)) * 0.999
                                    : (g / (kEllipseGirthMax * e)) * 1.001;
        bool any = false;
        for (MeasurementId part : {r.width, r.depth}) {
          if (fixed[ix(part)]) continue;
          const double before = v[ix(part)];
          v[ix(part)] *= f;
          note(part, before, why);
          any = true;
        }
        if (!any) continue;
      }
      changed = true;
    }
    if (!changed) break;
  }
  return verifyMeasurements(sex, v, tables);
}

}  // namespace

const char* sourceName(MeasurementSource source) {
  switch (source) {
    case MeasurementSource::kEntered: return "entered";
    case MeasurementSource::kSize: return "size";
    case MeasurementSource::kPredicted: return "predicted";
    case MeasurementSource::kAdapted: return "adapted";
  }
  return "?";
}

const char* fillMethodName(FillMethod method) {
  return method == FillMethod::kPaper ? "paper" : "stat";
}

core::Result<FillMethod> parseFillMethod(std::string_view text) {
  if (text == "paper") return FillMethod::kPaper;
  if (text == "stat") return FillMethod::kStat;
  return core::Status::invalidArgument("method = '" + std::string(text) +
                                       "': must be paper or stat");
}

core::Status FillInput::validate(const MeasurementTables& tables) const {
  if (sex != Sex::kFemale && sex != Sex::kMale) {
    return core::Status::invalidArgument("sex: not female or male");
  }
  if (age_years) {
    const double a = *age_years;
    if (!std::isfinite(a)) return core::Status::invalidArgument("age: not a finite number");
    if (a < kSurveyMinAge || a > kMaxAcceptedAge) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "age = %g years: must be within %g–%g (adults; the survey "
                    "covers %g–%g)", a, kSurveyMinAge, kMaxAcceptedAge, kSurveyMinAge,
                    kSurveyMaxAge);
      return core::Status::outOfRange(buf);
    }
  }
  for (int pass = 0; pass < 2; ++pass) {
    const auto& values = pass == 0 ? entered : size;
    for (int j = 0; j < kMeasurementCount; ++j) {
      if (!values[static_cast<size_t>(j)]) continue;
      const MeasurementId id = measurementAt(j);
      const double v = *values[static_cast<size_t>(j)];
      const std::string what = std::string(measurementName(id)) + (pass ? " (from the size)" : "");
      if (!std::isfinite(v)) return core::Status::invalidArgument(what + ": not a finite number");
      if (v <= 0.0) {
        return core::Status::outOfRange(what + " = " + cm(v) + ": must be positive");
      }
      const auto [lo, hi] = plausibleRange(tables, sex, id);
      if (v < lo || v > hi) {
        return core::Status::outOfRange(
            what + " = " + cm(v) + ": outside the plausible range for " +
            (sex == Sex::kFemale ? "women" : "men") + ", " + formatCm(lo) + "–" + cm(hi) +
            " (ANSUR II 0.1–99.9 percentile widened by " +
            (isVertical(id) ? "15 %" : "20 % below and 30 % above") + ")");
      }
    }
  }
  return core::Status::ok();
}

double measurementLineAngleDeg(MeasurementId a, MeasurementId b) {
  const Dir da = lineDirection(a);
  const Dir db = lineDirection(b);
  const double c = std::clamp(std::fabs(da.x * db.x + da.y * db.y + da.z * db.z), 0.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

double paperEq3(double a_ij, double w_main, double a_ik, double w_k, double alpha_deg) {
  const double r = w_k / (a_ik * w_main) - 1.0;
  return a_ij * w_main * (1.0 + std::cos(alpha_deg * std::numbers::pi / 180.0) * r);
}

core::Status adaptPaper(const PaperTable& table, Sex sex, AgeClass age_class, PaperState& state) {
  const auto& a = table.coefficient[static_cast<size_t>(sex)][static_cast<size_t>(age_class)];
  for (MeasurementId main : classMains(table)) {
    const std::vector<MeasurementId> subs = subordinates(table, main);
    bool any_fixed = state.fixed[ix(main)];
    for (MeasurementId j : subs) any_fixed = any_fixed || state.fixed[ix(j)];
    if (!state.known[ix(main)] && !any_fixed) {
      return core::Status::invalidArgument(
          std::string("the paper's method needs ") + measurementName(main) +
          " or a measurement of its class: enter one or give a size");
    }
    for (MeasurementId j : subs) {
      if (!(a[ix(j)] > 0.0) || !std::isfinite(a[ix(j)])) {
        return core::Status::internal(std::string("coefficient of ") + measurementName(j) +
                                      " is not positive");
      }
    }
    if (isVertical(main)) {
      adaptVertical(a, main, subs, state);
    } else {
      FIG_RETURN_IF_ERROR(adaptHorizontal(a, main, subs, state));
    }
  }
  return core::Status::ok();
}

std::vector<Violation> findViolations(Sex sex,
                                      const std::array<double, kMeasurementCount>& v,
                                      const MeasurementTables& tables) {
  std::vector<Violation> out;
  for (const OrderRule& r : kOrderRules) {
    if (v[ix(r.lower)] < v[ix(r.upper)] + r.tolerance_cm) continue;
    std::string msg = nameValue(r.lower, v[ix(r.lower)]) + " must be below " +
                      nameValue(r.upper, v[ix(r.upper)]);
    if (r.tolerance_cm > 0) msg += " + " + cm(r.tolerance_cm);
    out.push_back({msg, {r.lower, r.upper}});
  }
  for (const SectionRule& r : kSectionRules) {
    for (MeasurementId part : {r.width, r.depth}) {
      if (v[ix(part)] <= v[ix(r.girth)] / 2.0) continue;
      out.push_back({nameValue(part, v[ix(part)]) + " must be at most " +
                         measurementName(r.girth) + " / 2 = " + cm(v[ix(r.girth)] / 2.0),
                     {part, r.girth}});
    }
    const double e = ellipsePerimeter(v[ix(r.width)], v[ix(r.depth)]);
    const double g = v[ix(r.girth)];
    if (g < kEllipseGirthMin * e || g > kEllipseGirthMax * e) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.2f–%.2f", kEllipseGirthMin, kEllipseGirthMax);
      out.push_back({nameValue(r.girth, g) + " must be " + buf + " × the ellipse perimeter " +
                         cm(e) + " of " + nameValue(r.width, v[ix(r.width)]) + " and " +
                         nameValue(r.depth, v[ix(r.depth)]),
                     {r.girth, r.width, r.depth}});
    }
  }
  for (int j = 0; j < kMeasurementCount; ++j) {
    const MeasurementId id = measurementAt(j);
    const auto [lo, hi] = plausibleRange(tables, sex, id);
    if (v[ix(id)] >= lo && v[ix(id)] <= hi) continue;
    out.push_back({nameValue(id, v[ix(id)]) + ": outside the plausible range for " +
                       (sex == Sex::kFemale ? "women" : "men") + ", " + formatCm(lo) + "–" +
                       cm(hi),
                   {id}});
  }
  return out;
}

core::Status verifyMeasurements(Sex sex, const std::array<double, kMeasurementCount>& v,
                                const MeasurementTables& tables) {
  for (double x : v) {
    if (!std::isfinite(x)) return core::Status::numerical("a measurement is not finite");
  }
  const std::vector<Violation> found = findViolations(sex, v, tables);
  if (found.empty()) return core::Status::ok();
  return core::Status::invalidArgument(found.front().message);
}

core::Result<StatPrediction> predictStat(
    const StatModel& model, Sex sex,
    const std::array<std::optional<double>, kMeasurementCount>& known,
    std::optional<double> age_years) {
  constexpr int D = StatModel::kDim;
  const auto& mean = model.mean[static_cast<size_t>(sex)];
  const auto& cov = model.covariance[static_cast<size_t>(sex)];
  std::vector<int> k_idx;
  std::vector<int> u_idx;
  std::vector<double> x_k;
  for (int j = 0; j < kMeasurementCount; ++j) {
    if (known[static_cast<size_t>(j)]) {
      if (!(*known[static_cast<size_t>(j)] > 0.0)) {
        return core::Status::invalidArgument(std::string(measurementName(measurementAt(j))) +
                                             ": must be positive");
      }
      k_idx.push_back(j);
      x_k.push_back(std::log(*known[static_cast<size_t>(j)]));
    } else {
      u_idx.push_back(j);
    }
  }
  if (age_years) {
    k_idx.push_back(StatModel::kAgeIndex);
    x_k.push_back(std::clamp(*age_years, kSurveyMinAge, kSurveyMaxAge));
  }
  const int nk = static_cast<int>(k_idx.size());
  const int nu = static_cast<int>(u_idx.size());
  auto c = [&](int r, int q) { return cov[static_cast<size_t>(r * D + q)]; };
  StatPrediction out;
  for (int j = 0; j < kMeasurementCount; ++j) {
    if (known[static_cast<size_t>(j)]) out.value_cm[static_cast<size_t>(j)] = *known[static_cast<size_t>(j)];
  }
  std::vector<double> l(static_cast<size_t>(nk * nk));
  for (int r = 0; r < nk; ++r) {
    for (int q = 0; q < nk; ++q) l[static_cast<size_t>(r * nk + q)] = c(k_idx[static_cast<size_t>(r)], k_idx[static_cast<size_t>(q)]);
  }
  if (nk > 0 && !cholesky(l, nk)) {
    return core::Status::numerical("statistical model: covariance of the known measurements is "
                                   "not positive definite");
  }
  // μ_U|K = μ_U + Σ_UK Σ_KK⁻¹ (x_K − μ_K);  Σ_U|K = Σ_UU − Σ_UK Σ_KK⁻¹ Σ_KU (Schur complement).
  std::vector<double> resid(static_cast<size_t>(nk));
  for (int r = 0; r < nk; ++r) resid[static_cast<size_t>(r)] = x_k[static_cast<size_t>(r)] - mean[static_cast<size_t>(k_idx[static_cast<size_t>(r)])];
  if (nk > 0) choleskySolve(l, nk, resid);
  std::vector<double> col(static_cast<size_t>(nk));
  for (int u = 0; u < nu; ++u) {
    const int j = u_idx[static_cast<size_t>(u)];
    double mu = mean[static_cast<size_t>(j)];
    for (int r = 0; r < nk; ++r) mu += c(j, k_idx[static_cast<size_t>(r)]) * resid[static_cast<size_t>(r)];
    double var = c(j, j);
    if (nk > 0) {
      for (int r = 0; r < nk; ++r) col[static_cast<size_t>(r)] = c(k_idx[static_cast<size_t>(r)], j);
      std::vector<double> sol = col;
      choleskySolve(l, nk, sol);
      for (int r = 0; r < nk; ++r) var -= col[static_cast<size_t>(r)] * sol[static_cast<size_t>(r)];
    }
    var = std::max(var, 0.0);
    // Median of the log-normal, and its standard deviation exp(μ + σ²/2)·sqrt(exp(σ²) − 1).
    out.value_cm[static_cast<size_t>(j)] = std::exp(mu);
    out.sd_cm[static_cast<size_t>(j)] = std::exp(mu + var / 2.0) * std::sqrt(std::expm1(var));
  }
  return out;
}

core::Result<FilledMeasurements> fillMeasurements(const FillInput& input,
                                                  const MeasurementTables& tables) {
  FIG_RETURN_IF_ERROR(input.validate(tables));
  FilledMeasurements out;
  out.sex = input.sex;
  out.age_years = input.age_years;
  out.age_class = ageClassFor(input.age_years);
  out.method = input.method;
  if (input.age_years && *input.age_years > kSurveyMaxAge) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "age %g is above the survey's 17–58: the 45–58 tables are used",
                  *input.age_years);
    out.notes.push_back(buf);
  }
  std::array<std::optional<double>, kMeasurementCount> known{};
  std::array<bool, kMeasurementCount> fixed{};
  for (size_t j = 0; j < kMeasurementCount; ++j) {
    if (input.entered[j]) {
      known[j] = input.entered[j];
      fixed[j] = true;
      out.source[j] = MeasurementSource::kEntered;
    } else if (input.size[j]) {
      known[j] = input.size[j];
      out.source[j] = MeasurementSource::kSize;
    }
  }
  const std::optional<double> stat_age = kStatConditionsOnAge ? input.age_years : std::nullopt;
  if (input.method == FillMethod::kStat) {
    FIG_ASSIGN_OR_RETURN(StatPrediction p, predictStat(tables.stat, input.sex, known, stat_age));
    for (size_t j = 0; j < kMeasurementCount; ++j) {
      out.value_cm[j] = p.value_cm[j];
      if (!known[j]) {
        out.source[j] = MeasurementSource::kPredicted;
        out.sd_cm[j] = p.sd_cm[j];
      }
    }
    // Entered values must agree among themselves before anything is clamped.
    {
      std::array<bool, kMeasurementCount> entered_only{};
      for (size_t j = 0; j < kMeasurementCount; ++j) entered_only[j] = fixed[j];
      for (const Violation& viol : findViolations(input.sex, out.value_cm, tables)) {
        bool all_fixed = true;
        for (MeasurementId id : viol.involved) all_fixed = all_fixed && entered_only[ix(id)];
        if (all_fixed) return core::Status::invalidArgument(viol.message);
      }
    }
    FIG_RETURN_IF_ERROR(clampToRules(input.sex, tables, out.value_cm, fixed, out.source, out.notes));
    return out;
  }

  // Paper method.
  PaperState st;
  for (size_t j = 0; j < kMeasurementCount; ++j) {
    st.known[j] = known[j].has_value();
    st.value_cm[j] = known[j].value_or(0.0);
    st.fixed[j] = fixed[j];
    st.source[j] = out.source[j];
  }
  std::optional<StatPrediction> stat;
  for (MeasurementId main : classMains(tables.paper)) {
    if (st.known[ix(main)]) continue;
    bool any_fixed = false;
    for (MeasurementId j : subordinates(tables.paper, main)) any_fixed = any_fixed || st.fixed[ix(j)];
    if (any_fixed) continue;
    if (!stat) {
      FIG_ASSIGN_OR_RETURN(StatPrediction p, predictStat(tables.stat, input.sex, known, stat_age));
      stat = p;
    }
    st.value_cm[ix(main)] = stat->value_cm[ix(main)];
    st.known[ix(main)] = true;
    st.source[ix(main)] = MeasurementSource::kPredicted;
    out.notes.push_back(std::string(measurementName(main)) + " was not given: predicted by the " +
                        "statistical model (the paper has no rule for a missing mandatory " +
                        "measurement)");
  }
  FIG_RETURN_IF_ERROR(adaptPaper(tables.paper, input.sex, out.age_class, st));
  out.value_cm = st.value_cm;
  out.source = st.source;
  if (auto v = verifyMeasurements(input.sex, out.value_cm, tables); !v) {
    return core::Status::invalidArgument(v.message() + " (paper method; --method stat clamps "
                                         "predictions to the rules)");
  }
  return out;
}

}  // namespace figurine::avatar
