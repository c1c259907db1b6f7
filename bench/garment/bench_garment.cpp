// Drape timing of the shipped garments: `bench_garment [FIGURINE.glb] [--threads N] [--edge-cm CM]
// [--size LABEL]` prints one row per garment (default size 38): particles, frames to rest, wall
// time, process CPU time (all threads; the figure to trust on a loaded machine), ms per frame once
// draped, particles/s, and the penetration statistics (exact signed distances to the body).
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <string>

#include "avatar/pool.hpp"
#include "garment_glue.hpp"

using namespace figurine;

int main(int argc, char** argv) {
  std::string fig = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";
  int threads = 2;
  float edge = 2.0f;
  std::string size = "38";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a == "--edge-cm" && i + 1 < argc) edge = static_cast<float>(std::atof(argv[++i]));
    else if (a == "--size" && i + 1 < argc) size = argv[++i];
    else fig = a;
  }
  auto pool = avatar::loadPool(fig);
  if (!pool) { std::fprintf(stderr, "%s\n", pool.status().message().c_str()); return 2; }
  auto body = app::bodyFromFigurine(*pool, pool->base_member);
  if (!body) { std::fprintf(stderr, "%s\n", body.status().message().c_str()); return 2; }
  std::printf("figurine %s (%zu body triangles), edge %.1f cm, %d threads\n", fig.c_str(),
              body->triangles.size() / 3, edge, threads);
  std::printf("%-8s %9s %7s %6s %8s %8s %10s %12s %10s %10s %9s\n", "garment", "particles", "frames", "rest",
              "wall_s", "cpu_s", "ms/frame", "particles/s", "max_pen_mm", "inside_%", "v_end_m_s");
  for (const char* name : {"tshirt", "skirt", "shorts", "dress"}) {
    auto rq = app::resolveGarment(std::string(name) + ":" + size);
    if (!rq) { std::fprintf(stderr, "%s\n", rq.status().message().c_str()); return 2; }
    garment::DrapeOptions o;
    o.edge_cm = edge;
    o.threads = threads;
    const std::clock_t c0 = std::clock();
    auto g = garment::drape(rq->pattern, rq->size, *body, o);
    const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (!g) { std::printf("%-8s failed: %s\n", name, g.status().message().c_str()); continue; }
    const auto sd = garment::signedDistanceToBody(*body, g->positions_m);
    float worst = 0.0f;
    int inside = 0;
    for (float s : sd) { worst = std::min(worst, s); inside += s < 0.0f; }
    const double pps = g->ms_per_frame_draped > 0 ? g->positions_m.size() / (g->ms_per_frame_draped * 1e-3) : 0.0;
    std::printf("%-8s %9zu %7d %6s %8.2f %8.2f %10.2f %12.3g %10.1f %10.2f %9.3f\n", name, g->positions_m.size(), g->frames,
                g->settled ? "yes" : "no", g->wall_s, cpu_s, g->ms_per_frame_draped, pps, -worst * 1000.0f,
                100.0 * inside / static_cast<double>(sd.size()), g->final_max_speed_m_s);
  }
  return 0;
}
