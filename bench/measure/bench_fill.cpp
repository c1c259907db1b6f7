// Throughput of figurine fill's computation (fillMeasurements) for both methods, given the
// mandatory set and given a size only. Items = completed persons.
#include <benchmark/benchmark.h>

#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"

namespace fa = figurine::avatar;

namespace {

fa::FillInput mandatoryInput(fa::FillMethod method) {
  fa::FillInput in;
  in.method = method;
  const auto& p50 = fa::defaultMeasurementTables().percentiles.p50[0];
  for (fa::MeasurementId id : fa::kMandatoryMeasurements) {
    in.entered[static_cast<size_t>(fa::index(id))] = p50[static_cast<size_t>(fa::index(id))];
  }
  return in;
}

fa::FillInput sizeInput(fa::FillMethod method) {
  fa::FillInput in;
  in.method = method;
  in.size = fa::SizeChart::builtin().find(fa::Sex::kFemale, "38")->value_cm;
  return in;
}

void run(benchmark::State& state, const fa::FillInput& in) {
  for (auto _ : state) {
    auto f = fa::fillMeasurements(in);
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_PaperMandatory(benchmark::State& s) { run(s, mandatoryInput(fa::FillMethod::kPaper)); }
void BM_StatMandatory(benchmark::State& s) { run(s, mandatoryInput(fa::FillMethod::kStat)); }
void BM_PaperSize(benchmark::State& s) { run(s, sizeInput(fa::FillMethod::kPaper)); }
void BM_StatSize(benchmark::State& s) { run(s, sizeInput(fa::FillMethod::kStat)); }

}  // namespace

BENCHMARK(BM_PaperMandatory);
BENCHMARK(BM_StatMandatory);
BENCHMARK(BM_PaperSize);
BENCHMARK(BM_StatSize);
BENCHMARK_MAIN();
