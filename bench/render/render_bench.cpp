// Offscreen frames per second at 1280 x 720 (shadow map, ground, skin shading, readback):
//   Skinned100k  a 100k-triangle mesh skinned on the GPU by 24 animated joints, 4x and 1x MSAA
//   Static1M     a 1M-triangle static mesh, 4x MSAA
// each with glibc's default malloc settings and with engine::applyMallocTuning(), in ONE process:
// the default-malloc runs are registered (and therefore run) first, the tuned ones after, since
// mallopt() cannot be undone. Items per second = triangles per second; fps is a counter; the
// tuned/default ratio is printed at the end. Run the whole binary (no --benchmark_filter), or keep
// the order: Default before Tuned. The skinned cases use the renderer's default skinning (on the
// host for lavapipe, RendererDesc::skinning); *_DeviceSkinning repeats them with the skinning in
// the vertex shaders, and the host/device ratio is printed too. *_CallerWork8ms_* add 8 ms of caller
// CPU per frame (standing for the application's pose and cloth work) before drawFrame
// (Sequential) or between submitFrame and finishFrame (Pipelined), and print the ratio.
// *_TwoInFlight render with RendererDesc::frames_in_flight = 2 (each frame submitted, then the
// previous one finished and read back: one frame of latency); the two/one ratios are printed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <algorithm>
#include <map>
#include <string>

#include "render_scene.hpp"

namespace {

using namespace figurine;

std::map<std::string, double> g_fps, g_cpu_ms;

void runFrames(benchmark::State& state, bool tuned, bool skinned, int msaa,
               engine::SkinningMode skinning = engine::SkinningMode::kAuto, double caller_work_ms = 0.0,
               bool pipelined = false, int frames_in_flight = 0) {
  if (tuned) engine::applyMallocTuning();
  // Experiment knobs (unset for the reported runs): shadow map size and ground plane on/off, to
  // see where a frame's time goes (bench_render_probe splits the time by thread).
  int shadow_map = 0;
  if (const char* v = std::getenv("FIGURINE_BENCH_SHADOW_MAP")) shadow_map = std::atoi(v);
  bench::RenderScene scene;
  scene.skinning = skinning;
  scene.caller_work_ms = caller_work_ms;
  scene.pipelined = pipelined;
  scene.frames_in_flight = frames_in_flight;
  if (const core::Status s = scene.init(msaa, skinned, shadow_map); !s) {
    state.SkipWithError(s.message().c_str());
    return;
  }
  if (std::getenv("FIGURINE_BENCH_NO_GROUND")) scene.frame.ground = false;
  // Warm-up outside the timed loop: pipelines are created on first use and memory is touched.
  for (int i = 0; i < 3; ++i) {
    if (const core::Status s = scene.step(); !s) {
      state.SkipWithError(s.message().c_str());
      return;
    }
  }
  // Process CPU time (all lavapipe threads): less sensitive than wall time to the other jobs
  // sharing this 2-core machine.
  auto processCpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double cpu0 = processCpu();
  for (auto _ : state) {
    if (const core::Status s = scene.step(); !s) {
      state.SkipWithError(s.message().c_str());
      return;
    }
    benchmark::DoNotOptimize(scene.last_pixel);
  }
  state.counters["cpu_ms/frame"] = 1e3 * (processCpu() - cpu0) / static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(scene.triangles));
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(scene.triangles);
  state.SetLabel(scene.renderer->device().name);
}

// Registration order is run order: every default-malloc run before the first tuned one.
void BM_Skinned100k_Msaa4_MallocDefault(benchmark::State& s) { runFrames(s, false, true, 4); }
void BM_Skinned100k_Msaa1_MallocDefault(benchmark::State& s) { runFrames(s, false, true, 1); }
void BM_Static1M_Msaa4_MallocDefault(benchmark::State& s) { runFrames(s, false, false, 4); }
void BM_Skinned100k_Msaa1_TwoInFlight_MallocDefault(benchmark::State& s) {
  runFrames(s, false, true, 1, engine::SkinningMode::kAuto, 0.0, false, 2);
}
void BM_Skinned100k_Msaa4_MallocTuned(benchmark::State& s) { runFrames(s, true, true, 4); }
void BM_Skinned100k_Msaa1_MallocTuned(benchmark::State& s) { runFrames(s, true, true, 1); }
void BM_Static1M_Msaa4_MallocTuned(benchmark::State& s) { runFrames(s, true, false, 4); }
void BM_Skinned100k_Msaa4_DeviceSkinning_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 4, engine::SkinningMode::kDevice);
}
void BM_Skinned100k_Msaa1_DeviceSkinning_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 1, engine::SkinningMode::kDevice);
}
void BM_Skinned100k_Msaa1_CallerWork8ms_Sequential_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 1, engine::SkinningMode::kAuto, 8.0, false);
}
void BM_Skinned100k_Msaa1_CallerWork8ms_Pipelined_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 1, engine::SkinningMode::kAuto, 8.0, true);
}
void BM_Skinned100k_Msaa1_TwoInFlight_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 1, engine::SkinningMode::kAuto, 0.0, false, 2);
}
void BM_Skinned100k_Msaa4_TwoInFlight_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 4, engine::SkinningMode::kAuto, 0.0, false, 2);
}
void BM_Static1M_Msaa4_TwoInFlight_MallocTuned(benchmark::State& s) {
  runFrames(s, true, false, 4, engine::SkinningMode::kAuto, 0.0, false, 2);
}
void BM_Skinned100k_Msaa1_CallerWork8ms_TwoInFlight_MallocTuned(benchmark::State& s) {
  runFrames(s, true, true, 1, engine::SkinningMode::kAuto, 8.0, false, 2);
}

BENCHMARK(BM_Skinned100k_Msaa4_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Static1M_Msaa4_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_TwoInFlight_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa4_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Static1M_Msaa4_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa4_DeviceSkinning_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_DeviceSkinning_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_CallerWork8ms_Sequential_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_CallerWork8ms_Pipelined_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_TwoInFlight_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa4_TwoInFlight_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Static1M_Msaa4_TwoInFlight_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_CallerWork8ms_TwoInFlight_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// Collects fps per benchmark to print the tuned / default ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      auto it = r.counters.find("fps");
      if (it != r.counters.end()) g_fps[r.benchmark_name()] = it->second.value;
      auto cpu = r.counters.find("cpu_ms/frame");
      if (cpu != r.counters.end()) g_cpu_ms[r.benchmark_name()] = cpu->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  for (const char* name : {"BM_Skinned100k_Msaa4", "BM_Skinned100k_Msaa1", "BM_Static1M_Msaa4"}) {
    const auto d = g_fps.find(std::string(name) + "_MallocDefault/min_time:2.000/real_time");
    const auto t = g_fps.find(std::string(name) + "_MallocTuned/min_time:2.000/real_time");
    if (d != g_fps.end() && t != g_fps.end() && d->second > 0) {
      std::printf("%s: %.1f fps default malloc, %.1f fps tuned, ratio tuned/default %.2f\n", name, d->second,
                  t->second, t->second / d->second);
    }
  }
  for (const char* name : {"BM_Skinned100k_Msaa4", "BM_Skinned100k_Msaa1"}) {
    const auto h = g_fps.find(std::string(name) + "_MallocTuned/min_time:2.000/real_time");
    const auto d = g_fps.find(std::string(name) + "_DeviceSkinning_MallocTuned/min_time:2.000/real_time");
    if (h != g_fps.end() && d != g_fps.end() && d->second > 0) {
      const double hc = g_cpu_ms[h->first], dc = g_cpu_ms[d->first];
      std::printf("%s tuned malloc: host skinning %.1f fps (%.1f cpu ms/frame), device skinning %.1f fps (%.1f), "
                  "host/device fps %.2f, cpu %.2f\n",
                  name, h->second, hc, d->second, dc, h->second / d->second, dc > 0 ? hc / dc : 0.0);
    }
  }
  {
    const auto q = g_fps.find("BM_Skinned100k_Msaa1_CallerWork8ms_Sequential_MallocTuned/min_time:2.000/real_time");
    const auto p = g_fps.find("BM_Skinned100k_Msaa1_CallerWork8ms_Pipelined_MallocTuned/min_time:2.000/real_time");
    if (q != g_fps.end() && p != g_fps.end() && q->second > 0) {
      std::printf("BM_Skinned100k_Msaa1 with 8 ms caller work: sequential %.1f fps, pipelined %.1f fps, ratio %.2f\n",
                  q->second, p->second, p->second / q->second);
    }
  }
  auto fps = [](const std::string& n) {
    const auto it = g_fps.find(n + "/min_time:2.000/real_time");
    return it == g_fps.end() ? 0.0 : it->second;
  };
  auto cpu = [](const std::string& n) {
    const auto it = g_cpu_ms.find(n + "/min_time:2.000/real_time");
    return it == g_cpu_ms.end() ? 0.0 : it->second;
  };
  for (const char* name : {"BM_Skinned100k_Msaa1_%s_MallocDefault", "BM_Skinned100k_Msaa1_%s_MallocTuned",
                           "BM_Skinned100k_Msaa4_%s_MallocTuned", "BM_Static1M_Msaa4_%s_MallocTuned",
                           "BM_Skinned100k_Msaa1_CallerWork8ms_%s_MallocTuned"}) {
    char one[160], two[160];
    std::snprintf(one, sizeof one, name, "X");
    std::string a = one, b;
    a.erase(a.find("_X"), 2);  // one frame in flight: the same name without the infix
    if (a.find("CallerWork8ms") != std::string::npos) a.insert(a.find("_MallocTuned"), "_Sequential");
    std::snprintf(two, sizeof two, name, "TwoInFlight");
    b = two;
    if (fps(a) > 0 && fps(b) > 0) {
      std::printf("%s: one frame in flight %.1f fps (%.1f cpu ms/frame), two %.1f fps (%.1f), ratio two/one %.2f\n",
                  b.c_str(), fps(a), cpu(a), fps(b), cpu(b), fps(b) / fps(a));
    }
  }
  {
    const double d = fps("BM_Skinned100k_Msaa1_TwoInFlight_MallocDefault"), t = fps("BM_Skinned100k_Msaa1_TwoInFlight_MallocTuned");
    if (d > 0 && t > 0) std::printf("BM_Skinned100k_Msaa1_TwoInFlight: ratio tuned/default malloc %.2f\n", t / d);
  }
  benchmark::Shutdown();
  return 0;
}
