// Tests of the individual figurine (Grabbe 2003 §4): accuracy of the imposed measurements,
// the input check (§4.2.5, eq. 20), the "Table 1" figures, smooth transitions, slider updates,
// invariants of the skinned output and the file round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <glm/geometric.hpp>

#include "avatar/figurine_builder.hpp"
#include "avatar/measurement_fit.hpp"
#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"
#include "core/mesh.hpp"

namespace figurine::avatar {
namespace {

using MI = MeasurementId;

constexpr double kAccuracyCm = 0.2;  // issue 5: every imposed measurement within 2 mm
constexpr double kHorizontalAccuracyCm = 0.1;  // imposed girths, widths, depths: within 1 mm

const Pool& femalePool() {
  static const Pool pool = [] {
    auto p = loadPool(std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
    EXPECT_TRUE(p.isOk()) << p.status().message();
    return p.isOk() ? std::move(p).value() : Pool{};
  }();
  return pool;
}
const Pool& malePool() {
  static const Pool pool = [] {
    auto p = loadPool(std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets/pools/male.glb");
    EXPECT_TRUE(p.isOk()) << p.status().message();
    return p.isOk() ? std::move(p).value() : Pool{};
  }();
  return pool;
}
const FigurineBuilder& builderFor(Sex sex) {
  static const FigurineBuilder f = std::move(FigurineBuilder::create(femalePool())).value();
  static const FigurineBuilder m = std::move(FigurineBuilder::create(malePool())).value();
  return sex == Sex::kFemale ? f : m;
}

/// A completed person: values and which of them the user entered.
struct Person {
  MeasurementValues value_cm{};
  std::array<bool, kMeasurementCount> required{};
};
Person personFrom(const FilledMeasurements& f) {
  Person p;
  p.value_cm = f.value_cm;
  for (int i = 0; i < kMeasurementCount; ++i)
    p.required[i] = f.source[i] == MeasurementSource::kEntered;
  return p;
}
Person sizePerson(Sex sex, const std::string& label) {
  FillInput in;
  in.sex = sex;
  in.size = SizeChart::builtin().find(sex, label).value().value_cm;
  return personFrom(fillMeasurements(in).value());
}

/// Worst error (cm) over the imposed measurements, and its name.
std::pair<double, std::string> worstImposed(const Figurine& f) {
  double worst = 0.0;
  std::string name;
  for (const MeasurementOutcome& o : f.outcomes) {
    if (!o.imposed || !o.measured_cm) continue;
    const double e = std::abs(*o.measured_cm - o.wanted_cm);
    if (e > worst) worst = e, name = measurementName(o.id);
  }
  return {worst, name};
}

TEST(FigurineBuilder, DefaultPersonMeetsEveryImposedMeasurement) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  const Person person = sizePerson(Sex::kFemale, "38");
  auto fig = b.build(person.value_cm, person.required);
  ASSERT_TRUE(fig.isOk()) << fig.status().message();
  int imposed = 0;
  for (const MeasurementOutcome& o : fig->outcomes) {
    if (!o.imposed) continue;
    ++imposed;
    ASSERT_TRUE(o.measured_cm) << measurementName(o.id);
    EXPECT_NEAR(*o.measured_cm, o.wanted_cm, kAccuracyCm) << measurementName(o.id);
  }
  EXPECT_GE(imposed, 28);
  std::printf("timings: total %.3f ms (solve %.3f, blend %.3f, skeleton %.3f, skin %.3f, measure %.3f, normals %.3f), %d passes\n",
              fig->timings.total_ms, fig->timings.solve_planes_ms, fig->timings.blend_ms,
              fig->timings.skeleton_ms, fig->timings.skin_ms, fig->timings.measure_ms,
              fig->timings.normals_ms, fig->timings.correction_passes);
}


TEST(FigurineBuilder, DefaultMalePersonMeetsEveryImposedMeasurement) {
  const Person person = sizePerson(Sex::kMale, "50");
  auto fig = builderFor(Sex::kMale).build(person.value_cm, person.required);
  ASSERT_TRUE(fig.isOk()) << fig.status().message();
  const auto [worst, name] = worstImposed(*fig);
  EXPECT_LT(worst, kAccuracyCm) << name;
}

TEST(FigurineBuilder, ReportsWhatItDoesNotImpose) {
  const Person person = sizePerson(Sex::kFemale, "38");
  auto fig = builderFor(Sex::kFemale).build(person.value_cm, person.required);
  ASSERT_TRUE(fig.isOk()) << fig.status().message();
  ASSERT_EQ(fig->outcomes.size(), static_cast<std::size_t>(kMeasurementCount));
  for (const MeasurementOutcome& o : fig->outcomes) {
    EXPECT_EQ(o.imposed, o.note.empty()) << measurementName(o.id);
    EXPECT_DOUBLE_EQ(o.wanted_cm, person.value_cm[index(o.id)]);
  }
  // The default pools carry no plane for these (a third measurement on a plane).
  for (MI id : {MI::kShoulderWidth, MI::kWaistWidth, MI::kChestDepth, MI::kHipDepth}) {
    EXPECT_FALSE(fig->outcomes[index(id)].imposed) << measurementName(id);
    EXPECT_FALSE(fig->outcomes[index(id)].measured_cm) << measurementName(id);
  }
  // iliac_crest_height is imposed (by the lumbar shear) unless the pool puts its landmark at the
  // omphalion's height in every member; then the note says so.
  {
    const MeasurementOutcome& o = fig->outcomes[index(MI::kIliacCrestHeight)];
    EXPECT_TRUE(o.measured_cm);
    if (!o.imposed) {
      EXPECT_NE(o.note.find("lies at the height of 'omphalion'"), std::string::npos) << o.note;
    }
  }
  // shoulder_height is imposed through the clavicle and neck lifts; the three arm lengths
  // through the elbow flexion.
  for (MI id : {MI::kShoulderHeight, MI::kArmLength, MI::kUpperArmLength, MI::kForearmLength})
    EXPECT_TRUE(fig->outcomes[index(id)].imposed) << measurementName(id) << ": " << fig->outcomes[index(id)].note;
  EXPECT_GE(fig->elbow_flexion_deg, 0.0);
  EXPECT_LE(fig->elbow_flexion_deg, 30.0);
}

// Issue 5 evidence: people of the ANSUR II training split, the mandatory set entered and the
// rest predicted (statistical model): every vertical measurement within 2 mm and every imposed
// girth, width and depth within 1 mm; a vertical that is not imposed must say why (its errors
// are printed as "not imposed: NAME"), and every person outside the pool is printed with
// the measurement that put them there.
TEST(FigurineBuilder, AnsurPeopleWithinTwoMillimetres) {
  const char* env = std::getenv("FIGURINE_SHARED_DATA");
  const std::string root = env && *env ? env : FIGURINE_SHARED_DATA;
  const std::filesystem::path folder = std::filesystem::path(root) / "anthropometry/ansur2";
  if (root.empty() || !std::filesystem::exists(folder / "ANSUR_II_FEMALE_train.csv"))
    GTEST_SKIP() << "ANSUR II training split not found under " << folder
                 << " (set FIGURINE_SHARED_DATA to the shared data folder)";
  auto subjects = readAnsurTraining(folder);
  ASSERT_TRUE(subjects.isOk()) << subjects.status().message();
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kPerSex = 25;  // ASan+UBSan runs ~20x slower: fewer people, same checks
#else
  constexpr int kPerSex = 150;
#endif
  std::mt19937 rng(20030521);
  struct Stat { double max_cm = 0, sum_cm = 0; int n = 0; std::string worst; };
  std::map<std::string, Stat> stats;  // "girth" / "width/depth" / "vertical"
  int built = 0, rejected = 0;
  std::map<std::string, int> reasons;
  // Elbow flexion that imposes arm_length, upper_arm_length and forearm_length together, and
  // the people for whom forearm_length had to be left off (by reason).
  double flex_min = 1e9, flex_max = -1e9, flex_sum = 0.0;
  std::map<std::string, int> forearm_off;
  for (Sex sex : {Sex::kFemale, Sex::kMale}) {
    std::vector<const Subject*> pool_of;
    for (const Subject& s : *subjects)
      if (s.sex == sex) pool_of.push_back(&s);
    std::shuffle(pool_of.begin(), pool_of.end(), rng);
    for (int k = 0; k < kPerSex && k < static_cast<int>(pool_of.size()); ++k) {
      const Subject& s = *pool_of[k];
      FillInput in;
      in.sex = sex;
      for (MI id : kMandatoryMeasurements) in.entered[index(id)] = s.value_cm[index(id)];
      auto filled = fillMeasurements(in);
      ASSERT_TRUE(filled.isOk()) << filled.status().message();
      const Person p = personFrom(*filled);
      auto fig = builderFor(sex).build(p.value_cm, p.required);
      if (!fig.isOk()) {
        ASSERT_EQ(fig.status().code(), core::StatusCode::kOutOfRange) << fig.status().message();
        ++rejected;
        ++reasons[fig.status().message().substr(0, fig.status().message().find(' '))];
        std::printf("outside the pool: %s subject %d: %s\n", sexName(sex), s.subject_id,
                    fig.status().message().c_str());
        continue;
      }
      ++built;
      flex_min = std::min(flex_min, fig->elbow_flexion_deg);
      flex_max = std::max(flex_max, fig->elbow_flexion_deg);
      flex_sum += fig->elbow_flexion_deg;
      if (!fig->outcomes[index(MI::kForearmLength)].imposed) ++forearm_off[fig->outcomes[index(MI::kForearmLength)].note];
      for (const MeasurementOutcome& o : fig->outcomes) {
        const bool vertical = isVertical(o.id);
        if (vertical) {
          ASSERT_TRUE(o.measured_cm) << measurementName(o.id);
          EXPECT_TRUE(o.imposed || !o.note.empty()) << measurementName(o.id);
        }
        if (!o.imposed && !(vertical && o.measured_cm)) continue;
        ASSERT_TRUE(o.measured_cm);
        const double e = std::abs(*o.measured_cm - o.wanted_cm);
        const MeasurementShape shape = measurementInfo(o.id).shape;
        const std::string kind = vertical ? (o.imposed ? "vertical" : std::string("not imposed: ") + measurementName(o.id))
                                 : shape == MeasurementShape::kGirth ? "girth" : "width/depth";
        Stat& st = stats[kind];
        if (e > st.max_cm) st.max_cm = e, st.worst = measurementName(o.id);
        st.sum_cm += e;
        ++st.n;
        if (!o.imposed) continue;
        EXPECT_LT(e, vertical ? kAccuracyCm : kHorizontalAccuracyCm)
            << "subject " << s.subject_id << " " << measurementName(o.id) << " wanted " << o.wanted_cm
            << " measured " << *o.measured_cm;
      }
    }
  }
  std::printf("built %d people, %d outside the pool's range:", built, rejected);
  for (const auto& [name, n] : reasons) std::printf(" %s x%d", name.c_str(), n);
  std::printf("\n%-24s %10s %10s  %s\n", "kind", "max mm", "mean mm", "worst");
  for (const auto& [kind, st] : stats)
    std::printf("%-24s %10.4f %10.4f  %s\n", kind.c_str(), st.max_cm * 10.0, st.sum_cm * 10.0 / std::max(1, st.n),
                st.worst.c_str());
  std::printf("elbow flexion: min %.2f, mean %.2f, max %.2f deg\n", flex_min, flex_sum / std::max(1, built), flex_max);
  int off = 0;
  for (const auto& [note, n] : forearm_off) {
    std::printf("forearm_length not imposed x%d: %s\n", n, note.c_str());
    off += n;
  }
  // The default pools span 2nd-98th percentile +-10 %: nearly everyone must be buildable.
  EXPECT_GE(built, (built + rejected) * 9 / 10);
  // The three arm lengths hold together for nearly everyone.
  EXPECT_LE(off, built / 20) << "forearm_length left off for " << off << " of " << built << " people";
}

TEST(FigurineBuilder, RejectsValuesOutsideThePool) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  Person p = sizePerson(Sex::kFemale, "38");
  const auto range = b.reachableRange(MI::kHipGirth);
  ASSERT_TRUE(range);
  p.value_cm[index(MI::kHipGirth)] = 160.0;
  auto fig = b.build(p.value_cm, p.required);
  ASSERT_FALSE(fig.isOk());
  EXPECT_EQ(fig.status().code(), core::StatusCode::kOutOfRange);
  char want[128];
  std::snprintf(want, sizeof want, "hip_girth = 160.0 cm: this pool reaches %.1f–%.1f cm", (*range)[0], (*range)[1]);
  EXPECT_EQ(fig.status().message(), want);
  // Below the range too.
  p.value_cm[index(MI::kHipGirth)] = (*range)[0] - 1.0;
  EXPECT_EQ(b.build(p.value_cm, p.required).status().code(), core::StatusCode::kOutOfRange);
}

TEST(FigurineBuilder, RejectsGirthOutsideEq20BoundsForItsWidth) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  Person p = sizePerson(Sex::kFemale, "38");
  const auto width = b.reachableRange(MI::kHipWidth);
  const auto girth = b.reachableRange(MI::kHipGirth);
  ASSERT_TRUE(width && girth);
  // The narrowest hips with the largest girth: within each range alone, not together.
  p.value_cm[index(MI::kHipWidth)] = (*width)[0] + 0.1;
  p.value_cm[index(MI::kHipGirth)] = (*girth)[1] - 0.1;
  p.required[index(MI::kHipWidth)] = true;
  auto fig = b.build(p.value_cm, p.required);
  ASSERT_FALSE(fig.isOk());
  EXPECT_EQ(fig.status().code(), core::StatusCode::kOutOfRange);
  EXPECT_NE(fig.status().message().find("hip_girth = "), std::string::npos) << fig.status().message();
  EXPECT_NE(fig.status().message().find("with hip_width = "), std::string::npos) << fig.status().message();
  EXPECT_NE(fig.status().message().find("eq. 20"), std::string::npos) << fig.status().message();
  // A predicted (not required) width is left off instead, and the girth is still met.
  p.required[index(MI::kHipWidth)] = false;
  auto relaxed = b.build(p.value_cm, p.required);
  ASSERT_TRUE(relaxed.isOk()) << relaxed.status().message();
  EXPECT_FALSE(relaxed->outcomes[index(MI::kHipWidth)].imposed);
  EXPECT_NEAR(*relaxed->outcomes[index(MI::kHipGirth)].measured_cm, p.value_cm[index(MI::kHipGirth)], kAccuracyCm);
}

TEST(FigurineBuilder, RejectsNonFiniteAndNonPositiveValues) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  for (double bad : {std::nan(""), -5.0, 0.0, double(INFINITY)}) {
    Person p = sizePerson(Sex::kFemale, "38");
    p.value_cm[index(MI::kWaistGirth)] = bad;
    auto fig = b.build(p.value_cm, p.required);
    ASSERT_FALSE(fig.isOk());
    EXPECT_EQ(fig.status().code(), core::StatusCode::kInvalidArgument);
    EXPECT_EQ(fig.status().message().rfind("waist_girth = ", 0), 0u) << fig.status().message();
  }
}

TEST(FigurineBuilder, RejectsAnImpossibleSkeleton) {
  Person p = sizePerson(Sex::kFemale, "38");
  p.value_cm[index(MI::kHandLength)] = 60.0;  // three times the pool's hand
  auto fig = builderFor(Sex::kFemale).build(p.value_cm, p.required);
  ASSERT_FALSE(fig.isOk()) << "hand_length measured " << *fig->outcomes[index(MI::kHandLength)].measured_cm;
  EXPECT_EQ(fig.status().code(), core::StatusCode::kOutOfRange);
  EXPECT_NE(fig.status().message().find("hand"), std::string::npos) << fig.status().message();
}

TEST(FigurineBuilder, CreateRejectsAPoolWithOneMember) {
  Pool one = femalePool();
  one.members.resize(1);
  one.base_member = 0;
  auto b = FigurineBuilder::create(one);
  ASSERT_FALSE(b.isOk());
  EXPECT_NE(b.status().message().find("at least 2"), std::string::npos) << b.status().message();
  Pool broken = femalePool();
  broken.planes[0].near.clear();
  EXPECT_FALSE(FigurineBuilder::create(broken).isOk());
}

// The paper's Table 1: minimal, built and maximal figures at each plane, monotone in r.
TEST(FigurineBuilder, Table1FiguresAreMonotoneAndEncloseTheBuiltOnes) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  const Person p = sizePerson(Sex::kFemale, "38");
  auto fig = b.build(p.value_cm, p.required);
  ASSERT_TRUE(fig.isOk());
  const double rmax = static_cast<double>(b.memberChain().size() - 1);
  std::printf("%-14s %8s %8s %8s   (girth cm; chain %s)\n", "plane", "min", "built", "max",
              b.memberChain().front().c_str());
  for (const PlaneSolution& s : fig->planes) {
    auto lo = b.planeFiguresAt(s.plane, 0.0, 0.0);
    auto hi = b.planeFiguresAt(s.plane, rmax, rmax);
    auto built = b.planeFiguresAt(s.plane, s.r_u, s.r_v);
    ASSERT_TRUE(lo.isOk() && hi.isOk() && built.isOk());
    std::printf("%-14s %8.1f %8.1f %8.1f\n", s.plane.c_str(), lo->girth_m, built->girth_m, hi->girth_m);
    EXPECT_LE(lo->girth_m, built->girth_m + 0.5) << s.plane;  // 5 mm: correction margin at joints
    EXPECT_LE(built->girth_m, hi->girth_m + 0.5) << s.plane;
    double prev = -1.0;
    for (double r = 0.0; r <= rmax + 1e-9; r += 0.05) {
      const double g = b.planeFiguresAt(s.plane, r, r).value().girth_m;
      EXPECT_GE(g, prev - 1e-6) << s.plane << " at r = " << r;
      prev = g;
    }
  }
  EXPECT_FALSE(b.planeFiguresAt("no_such_plane", 0, 0).isOk());
}

/// Largest angle (degrees) between the normals of the two triangles of each edge.
std::map<std::pair<std::uint32_t, std::uint32_t>, double> edgeAngles(const std::vector<std::uint32_t>& idx,
                                                                     const std::vector<glm::vec3>& pos) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, glm::vec3> first;
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> angle;
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const glm::vec3 n = glm::normalize(glm::cross(pos[idx[t + 1]] - pos[idx[t]], pos[idx[t + 2]] - pos[idx[t]]));
    for (int e = 0; e < 3; ++e) {
      std::uint32_t a = idx[t + e], c = idx[t + (e + 1) % 3];
      if (a > c) std::swap(a, c);
      auto it = first.find({a, c});
      if (it == first.end()) {
        first[{a, c}] = n;
      } else {
        angle[{a, c}] = glm::degrees(std::acos(std::clamp(glm::dot(n, it->second), -1.0f, 1.0f)));
      }
    }
  }
  return angle;
}

// §4.2.6: transitions between areas stay smooth. Every edge's dihedral angle on the built figurine
// stays within kSmoothDeg of the largest it has on any pool member.
TEST(FigurineBuilder, TransitionsAreSmooth) {
  // Measured on the default female pool: 8.8-11.9 degrees at most (8.5-11.8 with the
  // length-by-scale form of E_ul), at the shoulder/neck and chest/shoulder rings and the waist
  // sides. Before the eq. 21 weights went through the smootherstep (FigurineBuilder::create),
  // r had a kink at every plane: 28.8-34.2 degrees at the hip ring (the crease across the thighs
  // at crotch height, 24 degrees over the base member at the front; the gluteal cleft at the
  // back). The bound is the aim of 15 degrees, which the linear blend misses there.
  constexpr double kSmoothDeg = 15.0;
  constexpr double kSmoothScaleDeg = 15.0;
  const Pool& pool = femalePool();
  FigurineBuilderOptions by_scale;
  by_scale.length_by_scale = true;
  const FigurineBuilder scale_builder = std::move(FigurineBuilder::create(pool, by_scale)).value();
  std::vector<std::map<std::pair<std::uint32_t, std::uint32_t>, double>> member_angles;
  for (const PoolMember& m : pool.members) member_angles.push_back(edgeAngles(pool.mesh.indices, m.positions));
  for (const char* size : {"34", "38", "46"})
    for (const bool scale : {false, true}) {
    const Person p = sizePerson(Sex::kFemale, size);
    auto fig = (scale ? scale_builder : builderFor(Sex::kFemale)).build(p.value_cm, p.required);
    ASSERT_TRUE(fig.isOk()) << fig.status().message();
    const auto built = edgeAngles(fig->pool.mesh.indices, fig->pool.mesh.positions);
    double worst = -1e9;
    std::pair<std::uint32_t, std::uint32_t> worst_edge{0, 0};
    for (const auto& [edge, a] : built) {
      double ref = 0.0;
      for (const auto& ma : member_angles) ref = std::max(ref, ma.at(edge));
      if (a - ref > worst) worst = a - ref, worst_edge = edge;
    }
    const glm::vec3 at = fig->pool.mesh.positions[worst_edge.first];
    std::printf("size %s%s: largest dihedral increase over the members %.2f deg (edge %u-%u, areas %s/%s, at %.3f %.3f %.3f m)\n",
                size, scale ? " (length by scale)" : "", worst, worst_edge.first, worst_edge.second,
                pool.areas[pool.vertex_area[worst_edge.first]].name.c_str(),
                pool.areas[pool.vertex_area[worst_edge.second]].name.c_str(), at.x, at.y, at.z);
    EXPECT_LT(worst, scale ? kSmoothScaleDeg : kSmoothDeg) << "size " << size << (scale ? " by scale" : "");
    if (scale) {
      const auto [err, name] = worstImposed(*fig);
      EXPECT_LT(err, kAccuracyCm) << "length by scale, size " << size << ": " << name;
    }
  }
}

TEST(FigurineBuilder, OutputKeepsTopologyWeightsAndBoneDirections) {
  const Pool& pool = femalePool();
  const Person p = sizePerson(Sex::kFemale, "44");
  auto fig = builderFor(Sex::kFemale).build(p.value_cm, p.required);
  ASSERT_TRUE(fig.isOk());
  const Pool& out = fig->pool;
  EXPECT_TRUE(out.validate().isOk()) << out.validate().message();
  ASSERT_EQ(out.members.size(), 1u);
  EXPECT_EQ(out.members[0].name, "individual");
  EXPECT_EQ(out.mesh.indices, pool.mesh.indices);
  EXPECT_EQ(out.mesh.joints, pool.mesh.joints);
  EXPECT_EQ(out.mesh.weights, pool.mesh.weights);
  EXPECT_EQ(out.mesh.positions, out.members[0].positions);
  ASSERT_EQ(out.skeleton.bones.size(), pool.skeleton.bones.size());
  // Bones keep their directions (scaled along themselves only), except the forearms and what
  // hangs on them: turned by the elbow flexion, the forearm itself by exactly that angle.
  auto below = [&](std::size_t b, const char* name) {
    for (int a = static_cast<int>(b); a >= 0; a = pool.skeleton.bones[a].parent)
      if (pool.skeleton.bones[a].name.rfind(name, 0) == 0) return true;
    return false;
  };
  const double flex = fig->elbow_flexion_deg;
  for (std::size_t b = 0; b < out.skeleton.bones.size(); ++b) {
    const glm::vec3 d0 = glm::normalize(pool.skeleton.bones[b].direction());
    const glm::vec3 d1 = glm::normalize(out.skeleton.bones[b].direction());
    const double turn = glm::degrees(std::acos(std::clamp(double(glm::dot(d0, d1)), -1.0, 1.0)));
    if (below(b, "lowerarm_")) {
      EXPECT_LE(turn, std::abs(flex) + 0.05) << pool.skeleton.bones[b].name;
      if (pool.skeleton.bones[b].name.rfind("lowerarm_", 0) == 0) {
        EXPECT_NEAR(turn, std::abs(flex), 0.5) << pool.skeleton.bones[b].name;
        EXPECT_GT(d1.z - d0.z, flex > 0 ? 0.0f : -1.0f) << "flexion turns the forearm forward";
      }
    } else {
      EXPECT_GT(glm::dot(d0, d1), 0.9999f) << pool.skeleton.bones[b].name;
    }
    EXPECT_NEAR(glm::length(out.skeleton.bones[b].direction()),
                fig->bone_scale[b] * glm::length(pool.skeleton.bones[b].direction()), 1e-5);
  }
  float floor_y = 1e9f;
  for (const glm::vec3& q : out.mesh.positions) floor_y = std::min(floor_y, q.y);
  EXPECT_NEAR(floor_y, 0.0f, 1e-6f);
  for (const glm::vec3& n : out.mesh.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-3f);
}

TEST(FigurineBuilder, FileRoundTripMeasuresTheSame) {
  const Person p = sizePerson(Sex::kFemale, "36");
  auto fig = builderFor(Sex::kFemale).build(p.value_cm, p.required);
  ASSERT_TRUE(fig.isOk());
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "figurine_builder_roundtrip.glb";
  ASSERT_TRUE(savePool(fig->pool, path).isOk());
  auto back = loadPool(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(back.isOk()) << back.status().message();
  const auto a = measureFigurine(fig->pool, 0);
  const auto b = measureFigurine(*back, 0);
  for (int i = 0; i < kMeasurementCount; ++i) {
    ASSERT_EQ(a[i].has_value(), b[i].has_value());
    if (a[i]) {
      EXPECT_NEAR(*a[i], *b[i], 1e-3) << measurementName(measurementAt(i));
    }
  }
}

TEST(FigurineBuilder, Eq7TableReproducesThePoolBones) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  const Pool& pool = femalePool();
  const auto base = measureFigurine(pool, pool.base_member);
  ASSERT_FALSE(b.boneLengthTable().empty());
  for (const BoneLengthRule& r : b.boneLengthTable()) {
    const int bone = pool.skeleton.find(r.bone);
    ASSERT_GE(bone, 0) << r.bone;
    if (r.terms.empty()) continue;
    double len_cm = 0.0;
    for (const BoneLengthTerm& t : r.terms)
      len_cm += t.a * (*base[index(t.upper)] - (t.lower ? *base[index(*t.lower)] : 0.0));
    EXPECT_NEAR(len_cm, 100.0 * glm::length(pool.skeleton.bones[bone].direction()), 1e-3) << r.bone;
  }
}

TEST(FigurineBuilder, SliderUpdateMatchesAFullBuild) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  const Person p = sizePerson(Sex::kFemale, "38");
  auto fig = b.build(p.value_cm, p.required);
  ASSERT_TRUE(fig.isOk());
  struct Change { MI id; double value_cm; };
  for (const Change c : {Change{MI::kWaistGirth, 84.0}, Change{MI::kThighGirth, 63.0},
                         Change{MI::kBodyHeight, 172.0}, Change{MI::kHipWidth, 36.0}}) {
    ASSERT_TRUE(b.update(*fig, c.id, c.value_cm).isOk()) << measurementName(c.id);
    EXPECT_NEAR(*fig->outcomes[index(c.id)].measured_cm, c.value_cm, kAccuracyCm) << measurementName(c.id);
    const auto [worst, name] = worstImposed(*fig);
    EXPECT_LT(worst, kAccuracyCm) << "after " << measurementName(c.id) << ": " << name;
  }
  MeasurementValues again = fig->wanted_cm;
  auto full = b.build(again, p.required);
  ASSERT_TRUE(full.isOk());
  double max_d = 0.0;
  for (std::size_t i = 0; i < full->pool.mesh.positions.size(); ++i)
    max_d = std::max(max_d, double(glm::length(full->pool.mesh.positions[i] - fig->pool.mesh.positions[i])));
  EXPECT_LT(max_d, 0.002) << "updated and rebuilt figurines differ by " << max_d * 1000 << " mm";
}

// An update re-skins only the vertices that moved and recomputes only their normals: the result
// must be what a full pass over the mesh gives (normals of the positions, the member copy, the
// floor at y = 0).
TEST(FigurineBuilder, SliderUpdateKeepsNormalsMemberAndFloorConsistent) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  const Person p = sizePerson(Sex::kFemale, "38");
  auto fig = b.build(p.value_cm, p.required);
  ASSERT_TRUE(fig.isOk());
  struct Change { MI id; double value_cm; };
  for (const Change c : {Change{MI::kCalfGirth, 38.0}, Change{MI::kUpperArmGirth, 30.0},
                         Change{MI::kWaistGirth, 82.0}, Change{MI::kAnkleGirth, 22.5},
                         Change{MI::kKneeHeight, 48.0}}) {
    ASSERT_TRUE(b.update(*fig, c.id, c.value_cm).isOk()) << measurementName(c.id);
    core::Mesh check = fig->pool.mesh;
    core::computeVertexNormals(check);
    double worst = 0.0;
    for (std::size_t i = 0; i < check.normals.size(); ++i)
      worst = std::max(worst, double(glm::length(check.normals[i] - fig->pool.mesh.normals[i])));
    EXPECT_LT(worst, 1e-5) << "normals after " << measurementName(c.id);
    EXPECT_EQ(fig->pool.members[0].positions, fig->pool.mesh.positions) << measurementName(c.id);
    EXPECT_EQ(fig->pool.members[0].normals, fig->pool.mesh.normals) << measurementName(c.id);
    float floor_y = 1e9f;
    for (const glm::vec3& q : fig->pool.mesh.positions) floor_y = std::min(floor_y, q.y);
    EXPECT_NEAR(floor_y, 0.0f, 1e-6f) << measurementName(c.id);
    const auto [err, name] = worstImposed(*fig);
    EXPECT_LT(err, kAccuracyCm) << "after " << measurementName(c.id) << ": " << name;
    // The report re-measures only the planes that moved: it must still be what measure gives
    // (within 1 µm: the frames of unmeasured planes follow bones that moved by less than the
    // re-skin tolerance).
    const auto measured = measureFigurine(fig->pool, 0);
    for (const MeasurementOutcome& o : fig->outcomes) {
      ASSERT_EQ(o.measured_cm.has_value(), measured[index(o.id)].has_value()) << measurementName(o.id);
      if (o.measured_cm) {
        EXPECT_NEAR(*o.measured_cm, *measured[index(o.id)], 1e-4) << measurementName(o.id);
      }
    }
  }
}

TEST(FigurineBuilder, FailedUpdateLeavesTheFigurineUnchanged) {
  const FigurineBuilder& b = builderFor(Sex::kFemale);
  const Person p = sizePerson(Sex::kFemale, "38");
  auto fig = b.build(p.value_cm, p.required);
  ASSERT_TRUE(fig.isOk());
  const std::vector<glm::vec3> before = fig->pool.mesh.positions;
  const core::Status s = b.update(*fig, MI::kHipGirth, 300.0);
  EXPECT_EQ(s.code(), core::StatusCode::kOutOfRange);
  EXPECT_EQ(fig->pool.mesh.positions, before);
  EXPECT_DOUBLE_EQ(fig->wanted_cm[index(MI::kHipGirth)], p.value_cm[index(MI::kHipGirth)]);
  EXPECT_EQ(b.update(*fig, MI::kHipGirth, std::nan("")).code(), core::StatusCode::kInvalidArgument);
  Figurine empty;
  EXPECT_FALSE(b.update(empty, MI::kHipGirth, 100.0).isOk());
}

}  // namespace
}  // namespace figurine::avatar
