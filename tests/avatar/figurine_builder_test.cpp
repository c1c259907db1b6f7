// Tests of the individual figurine (Grabbe 2003 §4): accuracy of the imposed measurements,
// the input check (§4.2.5, eq. 20), the "Table 1" figures, smooth transitions, slider updates,
// invariants of the skinned output and the file round trip.
#include <gtest/gtest.h>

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
#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"

namespace figurine::avatar {
namespace {

using MI = MeasurementId;

constexpr double kAccuracyCm = 0.2;  // issue 5: every imposed measurement within 2 mm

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

/// A completed person: values and which of them the user gave (entered or from the size).
struct Person {
  MeasurementValues value_cm{};
  std::array<bool, kMeasurementCount> required{};
};
Person personFrom(const FilledMeasurements& f) {
  Person p;
  p.value_cm = f.value_cm;
  for (int i = 0; i < kMeasurementCount; ++i)
    p.required[i] = f.source[i] == MeasurementSource::kEntered || f.source[i] == MeasurementSource::kSize;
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
    std::printf("%-20s want %7.2f got %7.2f %s %s\n", measurementName(o.id), o.wanted_cm,
                o.measured_cm ? *o.measured_cm : -1.0, o.imposed ? "imposed" : "free", o.note.c_str());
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

}  // namespace
}  // namespace figurine::avatar
