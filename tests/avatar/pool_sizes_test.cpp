// The committed default pools reach every size of the default size chart: filling a person from
// each chart size (statistical method, as `figurine build --size` does) and building the
// figurine from the pool must succeed, with every plane girth of the person inside the members'
// range (Grabbe 2003 §4.2.5: the pool is interpolated, never extrapolated).
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "avatar/figurine_builder.hpp"
#include "avatar/measurement_model.hpp"
#include "../common/committed_pool.hpp"
#include "avatar/pool.hpp"
#include "avatar/size_chart.hpp"

namespace figurine::avatar {
namespace {

const Pool& committedPool(Sex sex) { return testing_util::committedPool(sex); }

class PoolSizes : public ::testing::TestWithParam<Sex> {};

TEST_P(PoolSizes, EveryChartSizeBuilds) {
  const Sex sex = GetParam();
  core::Result<FigurineBuilder> builder = FigurineBuilder::create(committedPool(sex));
  ASSERT_TRUE(builder.isOk()) << builder.status().message();
  const SizeChart& chart = SizeChart::builtin();
  const std::vector<std::string> labels = chart.labels(sex);
  ASSERT_GE(labels.size(), 8u) << "the default chart lists fewer sizes than expected";
  for (const std::string& label : labels) {
    core::Result<SizeEntry> entry = chart.find(sex, label);
    ASSERT_TRUE(entry.isOk()) << entry.status().message();
    FillInput input;
    input.sex = sex;
    input.size = entry->value_cm;
    core::Result<FilledMeasurements> person = fillMeasurements(input);
    ASSERT_TRUE(person.isOk()) << label << ": " << person.status().message();
    // Nothing is entered by hand: widths and depths may be left off (as `figurine build` does).
    const std::array<bool, kMeasurementCount> required{};
    core::Result<Figurine> fig = builder->build(person->value_cm, required);
    EXPECT_TRUE(fig.isOk()) << sexName(sex) << " size " << label << ": " << fig.status().message();
    if (!fig.isOk()) continue;
    // Every girth carried by a plane is imposed, i.e. the pool reached it.
    for (const MeasurementOutcome& o : fig->outcomes) {
      const std::string name = measurementName(o.id);
      if (name.size() < 6 || name.compare(name.size() - 6, 6, "_girth") != 0) continue;
      if (!builder->reachableRange(o.id)) continue;
      EXPECT_TRUE(o.imposed) << sexName(sex) << " size " << label << ": " << name << " not imposed (" << o.note
                             << ")";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sexes, PoolSizes, ::testing::Values(Sex::kFemale, Sex::kMale),
                         [](const auto& tp) { return std::string(sexName(tp.param)); });

}  // namespace
}  // namespace figurine::avatar
