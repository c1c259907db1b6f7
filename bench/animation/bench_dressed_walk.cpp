// bench_dressed_walk: one frame of the dressed walk, stage by stage, for the default female
// figurine (female pool base member) in the shipped T-shirt and skirt (size 38, 3 cm cloth edge):
// clip sampling (+ blend + local-to-model + skinning matrices), CPU LBS of the body, body collider
// update, cloth step (both garments, 60 Hz cloth steps, 10 substeps), render (lavapipe, 640 x 720,
// 4x MSAA, readback). The figures are the frame loop of `figurine animate` itself
// (apps/figurine/gpu/animate_sim.cpp); the worst penetration and tunnelling of the clip come from
// garment::MotionCheck. Items are frames. Run:
//   build-animd-bench/bench/animation/bench_dressed_walk --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include "animate_sim.hpp"

namespace {

using namespace figurine;

void DressedWalkFrame(benchmark::State& state) {
  app::AnimateRequest rq;
  rq.figurine = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";
  rq.clip = "walk";
  rq.seconds = 1.1f;  // one cycle
  rq.fps = 30.0f;
  rq.edge_cm = static_cast<float>(state.range(0));
  rq.threads = static_cast<int>(state.range(1));
  for (const char* g : {"tshirt:38", "skirt:38"}) {
    auto r = app::resolveGarment(g);
    if (!r) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    rq.garments.push_back(std::move(*r));
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "bench_dressed_walk_frames";
  for (auto _ : state) {
    auto an = app::simulateAnimation(rq);
    if (!an) {
      state.SkipWithError(an.status().message().c_str());
      return;
    }
    app::FrameRenderOptions fo;
    auto render = app::renderAnimationFrames(*an, dir, fo);
    if (!render) {
      state.SkipWithError(render.status().message().c_str());
      return;
    }
    const double frame = an->sampling.mean_ms + an->skinning_cpu.mean_ms + an->collider.mean_ms + an->cloth.mean_ms + *render;
    state.counters["sample_ms"] = an->sampling.mean_ms;
    state.counters["skin_ms"] = an->skinning_cpu.mean_ms;
    state.counters["collider_ms"] = an->collider.mean_ms;
    state.counters["cloth_ms"] = an->cloth.mean_ms;
    state.counters["cloth_max_ms"] = an->cloth.max_ms;
    state.counters["render_ms"] = *render;
    state.counters["frame_ms"] = frame;
    state.counters["vs_16ms"] = frame / 16.0;
    state.counters["frames"] = an->frames;
    state.SetItemsProcessed(state.items_processed() + an->frames);
    for (const app::GarmentMotionFigures& f : an->figures) {
      const std::string k = f.garment;
      state.counters[k + "_pen_mm"] = f.max_penetration_mm;
      state.counters[k + "_deep_vf"] = f.penetrating_vertex_frames;
      state.counters[k + "_tunnel_vf"] = f.tunnelled_vertex_frames;
      state.counters[k + "_vf"] = f.vertex_frames;
      state.counters[k + "_edge"] = f.max_edge_ratio;
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}
// Args: cloth edge (cm), solver threads.
BENCHMARK(DressedWalkFrame)->Args({3, 1})->Args({3, 2})->Args({5, 2})->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
