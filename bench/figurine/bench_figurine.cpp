// Individual figurine benchmarks: the builder precomputation (once per pool), a full build
// (measurements → finished skinned mesh) of the default person, and slider updates (one
// measurement changed), single thread, with the stage timings as counters (ms per build).
// Peer: Grabbe 2003 reports about 1 s for 10,000 vertices on a 1 GHz machine (10k vertices/s);
// `vs_paper` is our vertices/s over that.
// Run: build-NAME/bench/figurine/bench_figurine [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include "avatar/figurine_builder.hpp"
#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"

namespace {

using namespace figurine::avatar;

constexpr double kPaperVerticesPerSecond = 10000.0;  // Grabbe 2003 §5: ~1 s per 10k vertices

const Pool& pool() {
  static const Pool p = [] {
    auto r = loadPool(std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
    if (!r) {
      std::fprintf(stderr, "%s\n", r.status().message().c_str());
      std::exit(1);
    }
    return std::move(r).value();
  }();
  return p;
}
const FigurineBuilder& builder() {
  static const FigurineBuilder b = std::move(FigurineBuilder::create(pool())).value();
  return b;
}
struct Person {
  MeasurementValues value{};
  std::array<bool, kMeasurementCount> required{};
};
Person defaultPerson() {
  FillInput in;
  in.size = SizeChart::builtin().find(Sex::kFemale, "38").value().value_cm;
  Person p;
  p.value = fillMeasurements(in).value().value_cm;
  return p;
}

void addStageCounters(benchmark::State& state, const FigurineTimings& sum, double n) {
  using benchmark::Counter;
  state.counters["solve_ms"] = Counter(sum.solve_planes_ms / n);
  state.counters["blend_ms"] = Counter(sum.blend_ms / n);
  state.counters["skeleton_ms"] = Counter(sum.skeleton_ms / n);
  state.counters["skin_ms"] = Counter(sum.skin_ms / n);
  state.counters["measure_ms"] = Counter(sum.measure_ms / n);
  state.counters["normals_ms"] = Counter(sum.normals_ms / n);
  state.counters["passes"] = Counter(double(sum.correction_passes) / n);
}
void accumulate(FigurineTimings& sum, const FigurineTimings& t) {
  sum.solve_planes_ms += t.solve_planes_ms, sum.blend_ms += t.blend_ms, sum.skeleton_ms += t.skeleton_ms;
  sum.skin_ms += t.skin_ms, sum.measure_ms += t.measure_ms, sum.normals_ms += t.normals_ms;
  sum.correction_passes += t.correction_passes;
}

void BM_CreateBuilder(benchmark::State& state) {
  for (auto _ : state) {
    auto b = FigurineBuilder::create(pool());
    benchmark::DoNotOptimize(b);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(pool().mesh.vertexCount()));
}
BENCHMARK(BM_CreateBuilder)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_FullBuild(benchmark::State& state) {
  const Person p = defaultPerson();
  FigurineTimings sum;
  double n = 0;
  for (auto _ : state) {
    auto fig = builder().build(p.value, p.required);
    if (!fig) {
      state.SkipWithError(fig.status().message().c_str());
      return;
    }
    accumulate(sum, fig->timings);
    ++n;
    benchmark::DoNotOptimize(fig);
  }
  const double nv = static_cast<double>(pool().mesh.vertexCount());
  state.SetItemsProcessed(state.iterations() * static_cast<long>(nv));
  addStageCounters(state, sum, n);
  state.counters["vs_paper"] = benchmark::Counter(nv / kPaperVerticesPerSecond * n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FullBuild)->Unit(benchmark::kMillisecond);

// A slider: alternates one measurement between two values on one figurine. `whole_mesh`: the
// previous update (every vertex re-skinned, every normal recomputed), the peer of the same run.
void sliderBench(benchmark::State& state, MeasurementId id, double delta_cm, bool whole_mesh = false) {
  const Person p = defaultPerson();
  auto fig = builder().build(p.value, p.required);
  if (!fig) {
    state.SkipWithError(fig.status().message().c_str());
    return;
  }
  const double base = p.value[index(id)];
  FigurineTimings sum;
  double n = 0;
  bool up = true;
  for (auto _ : state) {
    FigurineUpdateOptions options;
    options.whole_mesh = whole_mesh;
    const auto s = builder().update(*fig, id, up ? base + delta_cm : base, options);
    if (!s) {
      state.SkipWithError(s.message().c_str());
      return;
    }
    up = !up;
    accumulate(sum, fig->timings);
    ++n;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(pool().mesh.vertexCount()));
  addStageCounters(state, sum, n);
}
void BM_SliderWaistGirth(benchmark::State& s) { sliderBench(s, MeasurementId::kWaistGirth, 1.0); }
void BM_SliderWaistGirth_WholeMesh(benchmark::State& s) { sliderBench(s, MeasurementId::kWaistGirth, 1.0, true); }
void BM_SliderCalfGirth(benchmark::State& s) { sliderBench(s, MeasurementId::kCalfGirth, 1.0); }
void BM_SliderCalfGirth_WholeMesh(benchmark::State& s) { sliderBench(s, MeasurementId::kCalfGirth, 1.0, true); }
void BM_SliderUpperArmGirth(benchmark::State& s) { sliderBench(s, MeasurementId::kUpperArmGirth, 1.0); }
void BM_SliderUpperArmGirth_WholeMesh(benchmark::State& s) { sliderBench(s, MeasurementId::kUpperArmGirth, 1.0, true); }
void BM_SliderBodyHeight(benchmark::State& s) { sliderBench(s, MeasurementId::kBodyHeight, 1.0); }
void BM_SliderBodyHeight_WholeMesh(benchmark::State& s) { sliderBench(s, MeasurementId::kBodyHeight, 1.0, true); }
BENCHMARK(BM_SliderWaistGirth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderWaistGirth_WholeMesh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderCalfGirth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderCalfGirth_WholeMesh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderUpperArmGirth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderUpperArmGirth_WholeMesh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderBodyHeight)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliderBodyHeight_WholeMesh)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
