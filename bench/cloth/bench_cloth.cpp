// bench_cloth: our cloth solver against Bullet soft bodies, same scenes, same run (issue 6).
//   bench_cloth --json [--scene NAME] [--solver S] [--frames N] [--two-threads]   scene table (JSON)
//   bench_cloth --json --rotations K [--scene NAME]   our solver only, each scene dropped K times
//               with its start grid turned by 0, 0.01, ..., 0.01·(K−1) rad about the vertical axis
//               (one row each, key rotation_rad): the spread of frames to rest
//   bench_cloth [Google Benchmark flags]                               per-frame timings, items/s
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "scenes.hpp"

namespace fb = figurine::bench;

namespace {

nlohmann::json toJson(const fb::SceneResult& r) {
  nlohmann::json j;
  j["scene"] = r.scene;
  j["solver"] = r.solver;
  j["particles"] = r.particles;
  j["threads"] = r.threads;
  j["rotation_rad"] = r.rotation_rad;
  j["ms_per_frame"] = r.ms_per_frame;
  j["ms_per_frame_p95"] = r.ms_per_frame_p95;
  j["cpu_ms_per_frame"] = r.cpu_ms_per_frame;
  j["active_frames"] = r.active_frames;
  j["cpu_ms_per_active_frame"] = r.cpu_ms_per_active_frame;
  j["ms_per_1k_particles"] = r.ms_per_frame * 1000.0 / r.particles;
  j["max_edge_ratio"] = r.max_edge_ratio;
  j["max_edge_ratio_frame"] = r.max_edge_ratio_frame;
  j["max_edge_ratio_particle"] = r.max_edge_ratio_particle;
  j["last_frame_max_edge_ratio"] = r.last_frame_max_edge_ratio;
  j["final_mean_y_m"] = r.final_mean_y_m;
  j["mean_strain"] = r.mean_strain;
  j["penetrating"] = r.penetrating ? nlohmann::json(*r.penetrating) : nlohmann::json(nullptr);
  j["max_penetration_mm"] =
      r.max_penetration_mm ? nlohmann::json(*r.max_penetration_mm) : nlohmann::json(nullptr);
  j["frames_to_rest"] = r.frames_to_rest ? nlohmann::json(*r.frames_to_rest) : nlohmann::json(nullptr);
  j["failed"] = r.failed;
  return j;
}

int runJson(int argc, char** argv) {
  std::string only;
  int frames = fb::kFrames;
  bool with_two = false;
  int rotations = 0;
  std::string solver;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--json") continue;
    if (arg == "--scene" && a + 1 < argc) {
      only = argv[++a];
    } else if (arg == "--frames" && a + 1 < argc) {
      frames = std::atoi(argv[++a]);
      if (frames < 1 || frames > 100000) {
        std::cerr << "bench_cloth: --frames " << argv[a] << ": must be within [1, 100000]\n";
        return 2;
      }
    } else if (arg == "--solver" && a + 1 < argc) {
      solver = argv[++a];
      if (solver != "figurine" && solver != "bullet") {
        std::cerr << "bench_cloth: --solver " << solver << ": must be figurine or bullet\n";
        return 2;
      }
    } else if (arg == "--rotations" && a + 1 < argc) {
      rotations = std::atoi(argv[++a]);
      if (rotations < 1 || rotations > 1000) {
        std::cerr << "bench_cloth: --rotations " << argv[a] << ": must be within [1, 1000]\n";
        return 2;
      }
    } else if (arg == "--two-threads") {
      with_two = true;
    } else {
      std::cerr << "bench_cloth: unknown argument '" << arg
                << "' (use --json [--scene NAME] [--solver figurine|bullet] [--frames N] [--two-threads] [--rotations K])\n";
      return 2;
    }
  }
  nlohmann::json out = nlohmann::json::array();
  bool found = false;
  for (const auto& scene : fb::allScenes()) {
    if (!only.empty() && scene.name != only) continue;
    found = true;
    if (rotations > 0) {
      for (int k = 0; k < rotations; ++k) {
        auto turned = scene;
        turned.rotation_rad = 0.01f * static_cast<float>(k);
        auto run = fb::makeFigurineRun(turned, 1);
        out.push_back(toJson(fb::measure(turned, "figurine", *run, frames)));
      }
      continue;
    }
    if (solver != "bullet") {
      auto run = fb::makeFigurineRun(scene, 1);
      out.push_back(toJson(fb::measure(scene, "figurine", *run, frames)));
    }
    if (with_two && solver != "bullet") {
      auto run = fb::makeFigurineRun(scene, 2);
      auto r = fb::measure(scene, "figurine", *run, frames);
      r.threads = 2;
      out.push_back(toJson(r));
    }
    if (solver != "figurine" && !scene.body_mesh) {
      auto run = fb::makeBulletRun(scene);
      out.push_back(toJson(fb::measure(scene, "bullet", *run, frames)));
    }
  }
  if (!found) {
    std::cerr << "bench_cloth: --scene " << only << ": no such scene (drape64, drape128, hang64, hang128, drape64_mesh, drape64_skinned, drape128_skinned)\n";
    return 2;
  }
  std::cout << out.dump(1) << "\n";
  std::cerr << "bullet settings: " << fb::bulletSettings() << "\n";
  return 0;
}

// Google Benchmark: time per frame of a drape in progress (the first 60 frames are run untimed,
// so the cloth is on the sphere), items = particles stepped. Sleeping is off here: a resting
// cloth would otherwise fall asleep within the timed loop and every later frame would cost
// nothing (the --json table shows sleeping's effect instead).
void stepBench(benchmark::State& state, const std::string& solver, int scene_index, int threads) {
  const auto scene = fb::allScenes()[static_cast<std::size_t>(scene_index)];
  auto run = solver == "bullet" ? fb::makeBulletRun(scene)
                                 : fb::makeFigurineRun(scene, threads, /*allow_sleep=*/false);
  for (int f = 0; f < 60; ++f) run->stepFrame();
  for (auto _ : state) {
    run->stepFrame();
    benchmark::DoNotOptimize(run->positions().data());
  }
  state.SetItemsProcessed(state.iterations() * scene.n * scene.n);
}

}  // namespace

int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a)
    if (std::strcmp(argv[a], "--json") == 0) return runJson(argc, argv);
  const char* names[] = {"drape64", "drape128", "hang64", "hang128"};
  for (int s = 0; s < 4; ++s) {
    for (int t = 1; t <= 2; ++t)
      benchmark::RegisterBenchmark(("figurine/" + std::string(names[s]) + "/threads:" + std::to_string(t)).c_str(),
                                   [s, t](benchmark::State& st) { stepBench(st, "figurine", s, t); })
          ->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("bullet/" + std::string(names[s])).c_str(),
                                 [s](benchmark::State& st) { stepBench(st, "bullet", s, 1); })
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
