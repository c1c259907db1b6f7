// bench_dressed_walk: one frame of the dressed walk, stage by stage, for the default female
// figurine (female pool base member) in the shipped T-shirt and skirt (size 38): clip sampling
// (+ blend + local-to-model + skinning matrices), CPU LBS of the body, body collider update,
// cloth step (both garments, 60 Hz cloth steps, 10 substeps, the pinch pass, waistband pins, limb
// capsules and layering as `figurine animate` runs them; body-point contacts per substep in one run), render (lavapipe, body skinned on the GPU, garment meshes
// updated in place) at three settings: 640 x 360 at 1x MSAA (an avatar view in a game or chat
// window), 1280 x 720 at 1x and 1280 x 720 at 4x; draw and readback apart. The figures are the
// frame loop of `figurine animate` itself (apps/figurine/animate_sim.cpp); the worst penetration
// and tunnelling of the clip come from garment::MotionCheck. Besides the stages one after the
// other (frame_ms: their sum with the 640 x 360 draw), the pipelined frame (pipe360_ms,
// pipe720_ms): the same loop with each frame submitted to the renderer without waiting, so it
// renders while the next frame is simulated, as a game runs it (simulateAndRender; the test
// instrument's time taken out). cpu_ms: process CPU per frame of the four simulation stages (on a
// loaded machine wall times include waits for a core; this does not). Items are frames. Run:
//   build-animd/bench/animation/bench_dressed_walk --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include "animate_render.hpp"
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
  rq.motion.body_point_contacts = state.range(2) != 0;
  rq.limb_capsules = rq.layers = state.range(3) != 0;
  rq.collision_proxy_edge_cm = static_cast<float>(state.range(4));
  rq.collision_subset = state.range(5) != 0;
  for (const char* g : {"tshirt:38", "skirt:38"}) {
    auto r = app::resolveGarment(g);
    if (!r) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    rq.garments.push_back(std::move(*r));
  }
  struct Setting {
    const char* name;
    int w, h, msaa;
  };
  const Setting settings[] = {{"r360p1x", 640, 360, 1}, {"r720p1x", 1280, 720, 1}, {"r720p4x", 1280, 720, 4}};
  for (auto _ : state) {
    for (const Setting& st : {settings[0], settings[1]}) {
      app::FrameRenderOptions fo;
      fo.width = st.w;
      fo.height = st.h;
      fo.msaa_samples = st.msaa;
      auto pipe = app::simulateAndRender(rq, fo);
      if (!pipe) {
        state.SkipWithError(pipe.status().message().c_str());
        return;
      }
      const std::string k = st.w == 640 ? "pipe360" : "pipe720";
      state.counters[k + "_ms"] = pipe->times.frame_ms;
      state.counters[k + "_max_ms"] = pipe->times.max_frame_ms;
      state.counters[k + "_wait_ms"] = pipe->times.wait_ms;
      state.counters[k + "_submit_ms"] = pipe->times.submit_ms;
    }
    auto an = app::simulateAnimation(rq);
    if (!an) {
      state.SkipWithError(an.status().message().c_str());
      return;
    }
    double game_render = 0.0;
    for (const Setting& st : settings) {
      app::FrameRenderOptions fo;
      fo.width = st.w;
      fo.height = st.h;
      fo.msaa_samples = st.msaa;
      fo.write_png = false;
      auto render = app::renderAnimationFrames(*an, {}, fo);
      if (!render) {
        state.SkipWithError(render.status().message().c_str());
        return;
      }
      state.counters[std::string(st.name) + "_draw_ms"] = render->draw_ms;
      state.counters[std::string(st.name) + "_readback_ms"] = render->readback_ms;
      if (&st == &settings[0]) game_render = render->draw_ms;
    }
    const double sim = an->sampling.mean_ms + an->skinning_cpu.mean_ms + an->collider.mean_ms + an->cloth.mean_ms;
    state.counters["sample_ms"] = an->sampling.mean_ms;
    state.counters["skin_ms"] = an->skinning_cpu.mean_ms;
    state.counters["collider_ms"] = an->collider.mean_ms;
    state.counters["cloth_ms"] = an->cloth.mean_ms;
    state.counters["cloth_max_ms"] = an->cloth.max_ms;
    state.counters["frame_ms"] = sim + game_render;  // with the 640 x 360 1x draw, no readback
    state.counters["vs_16ms"] = (sim + game_render) / 16.0;
    state.counters["frames"] = an->frames;
    state.counters["cpu_ms"] = an->frame_cpu.mean_ms;
    state.SetItemsProcessed(state.items_processed() + an->frames);
    for (const app::GarmentMotionFigures& f : an->figures) {
      const std::string k = f.garment;
      state.counters[k + "_pen_mm"] = f.max_penetration_mm;
      state.counters[k + "_deep_vf"] = f.penetrating_vertex_frames;
      state.counters[k + "_tunnel_vf"] = f.tunnelled_vertex_frames;
      state.counters[k + "_vf"] = f.vertex_frames;
      state.counters[k + "_edge"] = f.max_edge_ratio;
      state.counters[k + "_coll_tris"] = static_cast<double>(f.collider_triangles);
    }
  }
}
// Args: cloth edge (cm), solver threads, body-point contacts (0 off, 1 per substep), limb capsules
// and layering (1 on, as `figurine animate`; 0 off, the fifth session's frame loop), collision
// proxy edge (cm, 2 as `figurine animate`; 0 = exact triangles), the body part the garment can reach (1) or
// the whole skinned body (0, with proxy 0: the sixth session's loop).
// {5, 1, 0, 1, 2, 1} is the resolution a game would give an avatar's clothes (T-shirt ~350, skirt
// ~330 particles; `figurine animate`'s tests run it), {3, ...} the command's default.
BENCHMARK(DressedWalkFrame)
    ->Args({5, 1, 0, 1, 2, 1})
    ->Args({5, 1, 0, 1, 3, 1})
    ->Args({5, 1, 0, 1, 0, 1})
    ->Args({5, 1, 0, 1, 0, 0})
    ->Args({3, 1, 0, 1, 2, 1})
    ->Args({3, 1, 0, 1, 0, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
