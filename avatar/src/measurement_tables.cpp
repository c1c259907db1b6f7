#include "avatar/measurement_tables.hpp"

namespace figurine::avatar {
namespace {

namespace generated {
#include "measurement_tables.inc"
}  // namespace generated

MeasurementTables buildDefault() {
  MeasurementTables t;
  for (int j = 0; j < kMeasurementCount; ++j) {
    t.paper.main[static_cast<size_t>(j)] = measurementAt(generated::kGenPaperMain[j]);
  }
  for (size_t sx = 0; sx < kSexCount; ++sx) {
    for (size_t c = 0; c < kAgeClassCount; ++c) {
      t.subject_count[sx][c] = generated::kGenSubjectCount[sx][c];
      for (size_t j = 0; j < kMeasurementCount; ++j) {
        t.paper.coefficient[sx][c][j] = generated::kGenPaperCoefficient[sx][c][j];
      }
    }
    for (size_t k = 0; k < StatModel::kDim; ++k) t.stat.mean[sx][k] = generated::kGenStatMean[sx][k];
    for (size_t k = 0; k < StatModel::kDim * StatModel::kDim; ++k) {
      t.stat.covariance[sx][k] = generated::kGenStatCovariance[sx][k];
    }
    for (size_t j = 0; j < kMeasurementCount; ++j) {
      t.percentiles.p001[sx][j] = generated::kGenPercentile001[sx][j];
      t.percentiles.p50[sx][j] = generated::kGenPercentile50[sx][j];
      t.percentiles.p999[sx][j] = generated::kGenPercentile999[sx][j];
    }
  }
  return t;
}

}  // namespace

const MeasurementTables& defaultMeasurementTables() {
  static const MeasurementTables tables = buildDefault();
  return tables;
}

std::array<double, 2> plausibleRange(const MeasurementTables& tables, Sex sex, MeasurementId id) {
  const size_t sx = static_cast<size_t>(sex);
  const size_t j = static_cast<size_t>(index(id));
  const bool vertical = isVertical(id);
  return {tables.percentiles.p001[sx][j] *
              (vertical ? kRangeMarginVerticalLow : kRangeMarginHorizontalLow),
          tables.percentiles.p999[sx][j] *
              (vertical ? kRangeMarginVerticalHigh : kRangeMarginHorizontalHigh)};
}

}  // namespace figurine::avatar
