// Where a frame's time goes: renders the bench's skinned 100k (or static 1M) capsule for N frames
// in one configuration and prints wall and CPU milliseconds per frame, the CPU split by thread
// (the calling thread, lavapipe's queue thread, its llvmpipe rasteriser threads) and the machine
// load. One configuration per process, so the malloc setting is clean:
//   bench_render_probe [--frames N] [--msaa 1|4] [--static | --static-100k] [--no-ground] [--no-readback]
//                      [--no-mesh] [--tiled] [--malloc-tuning] [--shadow-map N] [--update-mesh]
//                      [--skinning auto|device|host] [--skinning-threads N] [--save FILE.png]
//                      [--shadow-caster-cells N]   (RendererDesc::shadow_caster_cells; -1 = full caster)
//                      [--caller-work-ms X] [--pipelined] [--frames-in-flight 1|2] [--no-ground-cache]
// --frames-in-flight 2: RendererDesc::frames_in_flight = 2; each frame is submitted, then the
// previous one is finished and read back (finishOldestFrame), so one renders while the next bins.
// --caller-work-ms: X ms of caller CPU per frame (a busy loop standing for the application's pose
// and cloth work) before drawFrame; with --pipelined between submitFrame and finishFrame instead,
// where it overlaps the rendering.
// --save: one more frame after the timed ones, written as a PNG (to compare two paths' images).
// --skinning: where the skinned mesh is deformed (RendererDesc::skinning; auto = host on lavapipe).
// --update-mesh: before every frame, Renderer::updateMesh replaces all positions and normals (what
// CPU skinning does per frame; the values are unchanged, so the image is too) and the caller's
// time for it is printed separately.
#include <dirent.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "render_scene.hpp"

namespace {

using namespace figurine;

// CPU seconds per thread name class, read from /proc/self/task/*/stat (utime + stime).
std::map<std::string, double> threadCpu() {
  std::map<std::string, double> out;
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  const pid_t self = getpid();
  DIR* dir = opendir("/proc/self/task");
  if (!dir) return out;
  while (dirent* e = readdir(dir)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream f(std::string("/proc/self/task/") + e->d_name + "/stat");
    std::string line;
    std::getline(f, line);
    const size_t open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::string name = line.substr(open + 1, close - open - 1);
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14) utime = std::atof(field.c_str());
      if (i == 15) stime = std::atof(field.c_str());
    }
    std::string cls = std::atoi(e->d_name) == self ? "caller" : name;
    if (cls.rfind("llvmpipe", 0) == 0) cls = "llvmpipe workers";
    else if (cls != "caller") cls = "other (" + name + ")";
    out[cls] += (utime + stime) / tick;
  }
  closedir(dir);
  return out;
}

double now(clockid_t c) {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 60, msaa = 1, shadow = 0;
  engine::SkinningMode skinning = engine::SkinningMode::kAuto;
  int skinning_threads = 2, caster_cells = 0;
  std::string save;
  double scene_work_ms = 0.0;
  bool pipelined = false;
  int in_flight = 0;
  bool no_ground_cache = false;
  bool is_static = false, ground = true, readback = true, tuned = false, mesh = true, tiled = false, small = false,
       update = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::atoi(argv[++i]) : 0; };
    if (a == "--frames") frames = std::max(1, next());
    else if (a == "--msaa") msaa = next();
    else if (a == "--shadow-map") shadow = next();
    else if (a == "--static") is_static = true;
    else if (a == "--static-100k") is_static = small = true;
    else if (a == "--no-ground") ground = false;
    else if (a == "--no-readback") readback = false;
    else if (a == "--no-mesh") mesh = false;
    else if (a == "--tiled") tiled = true;
    else if (a == "--malloc-tuning") tuned = true;
    else if (a == "--update-mesh") update = true;
    else if (a == "--skinning-threads") skinning_threads = next();
    else if (a == "--shadow-caster-cells") caster_cells = next();
    else if (a == "--save" && i + 1 < argc) save = argv[++i];
    else if (a == "--caller-work-ms" && i + 1 < argc) scene_work_ms = std::atof(argv[++i]);
    else if (a == "--pipelined") pipelined = true;
    else if (a == "--frames-in-flight") in_flight = next();
    else if (a == "--no-ground-cache") no_ground_cache = true;
    else if (a == "--skinning" && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m == "auto") skinning = engine::SkinningMode::kAuto;
      else if (m == "device") skinning = engine::SkinningMode::kDevice;
      else if (m == "host") skinning = engine::SkinningMode::kHost;
      else {
        std::fprintf(stderr, "bench_render_probe: --skinning %s: must be auto, device or host\n", m.c_str());
        return 2;
      }
    }
    else {
      std::fprintf(stderr, "bench_render_probe: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (tuned) engine::applyMallocTuning();
  bench::RenderScene scene;
  scene.skinning = skinning;
  scene.skinning_threads = skinning_threads;
  scene.shadow_caster_cells = caster_cells;
  scene.caller_work_ms = scene_work_ms;
  scene.pipelined = pipelined;
  scene.frames_in_flight = in_flight;
  scene.disable_ground_cache = no_ground_cache;
  const core::Status s = scene.init(msaa, !is_static, shadow, tiled ? 8 : 0, tiled ? 16 : 0, small);
  if (!s) {
    std::fprintf(stderr, "bench_render_probe: %s\n", s.message().c_str());
    return 1;
  }
  scene.frame.ground = ground;
  scene.frame.readback = readback;
  scene.draw_mesh = mesh;
  for (int i = 0; i < 5; ++i) {  // warm-up: shader variants, first-touch of memory
    if (!scene.step()) return 1;
  }
  const bench::Grid grid = update ? (is_static && !small ? bench::makeGrid(1000, 500) : bench::makeGrid(250, 200))
                                  : bench::Grid{};
  engine::MeshUpdate mesh_update;
  mesh_update.positions = grid.positions;
  mesh_update.normals = grid.normals;
  double update_s = 0.0;
  const auto cpu0 = threadCpu();
  const double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
  for (int i = 0; i < frames; ++i) {
    if (update) {
      const double t0 = now(CLOCK_THREAD_CPUTIME_ID);
      if (const core::Status us = scene.renderer->updateMesh(scene.mesh, mesh_update); !us) {
        std::fprintf(stderr, "bench_render_probe: %s\n", us.message().c_str());
        return 1;
      }
      update_s += now(CLOCK_THREAD_CPUTIME_ID) - t0;
    }
    const core::Status fs = scene.step();
    if (!fs) {
      std::fprintf(stderr, "bench_render_probe: %s\n", fs.message().c_str());
      return 1;
    }
  }
  const double wall = (now(CLOCK_MONOTONIC) - w0) / frames, cpu = (now(CLOCK_PROCESS_CPUTIME_ID) - c0) / frames;
  const auto cpu1 = threadCpu();
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  if (scene_work_ms > 0.0 || pipelined) {
    std::printf("caller work %.1f ms/frame, %s\n", scene_work_ms, pipelined ? "pipelined (submitFrame, work, finishFrame)" : "sequential (work, drawFrame)");
  }
  std::printf("%s %s msaa %d%s%s%s%s%s%s: %.1f fps, wall %.2f ms/frame, cpu %.2f ms/frame, load %.2f\n",
              is_static ? "static" : "skinned", is_static && !small ? "1M" : "100k", msaa,
              scene.renderer->hostSkinning() ? " host-skinning" : "", ground ? "" : " no-ground",
              readback ? "" : " no-readback", mesh ? "" : " no-mesh", tuned ? " malloc-tuned" : "",
              in_flight == 2 ? " 2-in-flight" : "", 1.0 / wall, 1e3 * wall, 1e3 * cpu,
              load[0]);
  if (!save.empty()) {
    scene.frame.readback = true;
    if (!scene.step() || !engine::writePng(*scene.renderer->readback(), save)) {
      std::fprintf(stderr, "bench_render_probe: could not save %s\n", save.c_str());
      return 1;
    }
  }
  std::printf("  triangles %llu, shadow pass triangles %llu, ground shadow-lookup pixels %llu of %d, ground %s\n",
              static_cast<unsigned long long>(scene.renderer->lastFrameStats().triangles),
              static_cast<unsigned long long>(scene.renderer->lastFrameStats().shadow_triangles),
              static_cast<unsigned long long>(scene.renderer->lastFrameStats().ground_shadow_pixels),
              bench::kWidth * bench::kHeight, scene.renderer->lastFrameStats().ground_cached ? "cached" : "shaded");
  if (update) {
    std::printf("  updateMesh (%zu vertices)  %7.3f ms/frame (caller CPU)\n", grid.positions.size(),
                1e3 * update_s / frames);
  }
  for (const auto& [name, t] : cpu1) {
    const auto it = cpu0.find(name);
    const double d = t - (it == cpu0.end() ? 0.0 : it->second);
    std::printf("  %-24s %7.2f ms/frame\n", name.c_str(), 1e3 * d / frames);
  }
  return 0;
}
