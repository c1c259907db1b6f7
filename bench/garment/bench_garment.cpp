// Drape timing of the shipped garments: `bench_garment [FIGURINE.glb] [--threads N] [--edge-cm CM]
// [--size LABEL] [--garment NAME]...` prints one row per garment (default: all four, size 38):
// particles, frames to rest, wall time, process CPU time (all threads; the figure to trust on a
// loaded machine), ms per frame once draped, particles/s, body triangles in the collider, the
// penetration statistics (exact signed distances to the body), and the end motion: drift (the
// rest check: fastest particle over the last 10-frame window), flicker (fastest particle over the
// last frame) and the solver's last-substep velocity.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "avatar/pool.hpp"
#include "garment_glue.hpp"

using namespace figurine;

namespace {

const char* kUsage =
    "usage: bench_garment [FIGURINE.glb] [--threads N] [--edge-cm CM] [--size LABEL]\n"
    "                     [--garment NAME]... [--max-settle-frames N] [--sew-frames N]\n"
    "                     [--proxy-edge-cm CM]... [--substeps N]... [--repeat N]\n"
    "                     [--self-collision on|off]... [--seam-bending on|off]...\n"
    "Drapes shipped garments (default: tshirt, skirt, shorts, dress) in one size (default 38) on\n"
    "the figurine (default assets/pools/female.glb, its base member) and prints, per garment:\n"
    "particles, frames, whether it came to rest, wall and CPU seconds, ms per frame of the\n"
    "settle phase, particles/s, collider triangles, worst penetration (mm), % of vertices inside,\n"
    "and the end motion (m/s): drift over the last 10 frames (the rest check), frame-to-frame\n"
    "flicker, the solver's last-substep velocity. --sew-frames: frames of the sewing phase\n"
    "(default: garment::DrapeOptions::sew_frames). --proxy-edge-cm: the collision proxy's edge\n"
    "(garment::DrapeOptions::collision_proxy_edge_cm; 0 = the exact body subset); given several\n"
    "times, each garment is draped once per value, alternated in one run for a fair comparison.\n"
    "--substeps: solver substeps per frame (default: garment::DrapeOptions::substeps); given\n"
    "several times, alternated as --proxy-edge-cm. --repeat: run the whole alternation N times.\n"
    "ms/frame and cpu_ms/f: wall and process CPU (all threads) ms per frame of the settle phase\n"
    "(after sewing and anchoring: the garment on the body). --self-collision: cloth-cloth\n"
    "contact (garment::DrapeOptions::self_collision, default on); --seam-bending: bending across\n"
    "sewn seams (garment::DrapeOptions::seam_bending, default on); both repeatable, alternated.\n";

// Parses a number; false (and a message) when `text` is not entirely one.
bool parseNumber(const std::string& flag, const char* text, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(out >= lo && out <= hi)) {
    std::fprintf(stderr, "bench_garment: %s = '%s' must be a number in %g..%g\n", flag.c_str(), text, lo, hi);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string fig = std::string(FIGURINE_SOURCE_DIR) + "/assets/pools/female.glb";
  int threads = 2;
  float edge = 2.0f;
  int max_settle = -1;
  int sew_frames = -1;
  std::vector<int> substep_list;
  int repeat = 1;
  std::vector<int> self_list, bend_list;
  std::string size = "38";
  std::vector<std::string> names;
  std::vector<float> proxy_edges;
  bool fig_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    double v = 0.0;
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if ((a == "--threads" || a == "--edge-cm" || a == "--size" || a == "--garment" ||
                a == "--max-settle-frames" || a == "--sew-frames" || a == "--proxy-edge-cm" || a == "--substeps" || a == "--repeat" || a == "--self-collision" || a == "--seam-bending") && !has_value) {
      std::fprintf(stderr, "bench_garment: %s needs a value\n%s", a.c_str(), kUsage);
      return 2;
    } else if (a == "--threads") {
      if (!parseNumber(a, argv[++i], 1, 16, v)) return 2;
      threads = static_cast<int>(v);
    } else if (a == "--edge-cm") {
      if (!parseNumber(a, argv[++i], 0.5, 20, v)) return 2;
      edge = static_cast<float>(v);
    } else if (a == "--max-settle-frames") {
      if (!parseNumber(a, argv[++i], 0, 100000, v)) return 2;
      max_settle = static_cast<int>(v);
    } else if (a == "--sew-frames") {
      if (!parseNumber(a, argv[++i], 1, 10000, v)) return 2;
      sew_frames = static_cast<int>(v);
    } else if (a == "--substeps") {
      if (!parseNumber(a, argv[++i], 1, 256, v)) return 2;
      substep_list.push_back(static_cast<int>(v));
    } else if (a == "--self-collision" || a == "--seam-bending") {
      const std::string val = argv[++i];
      if (val != "on" && val != "off") {
        std::fprintf(stderr, "bench_garment: %s = '%s' must be on or off\n", a.c_str(), val.c_str());
        return 2;
      }
      (a == "--self-collision" ? self_list : bend_list).push_back(val == "on");
    } else if (a == "--repeat") {
      if (!parseNumber(a, argv[++i], 1, 100, v)) return 2;
      repeat = static_cast<int>(v);
    } else if (a == "--proxy-edge-cm") {
      if (!parseNumber(a, argv[++i], 0, 20, v)) return 2;
      if (v > 0 && v < 0.5) { std::fprintf(stderr, "bench_garment: --proxy-edge-cm = %g must be 0 or in 0.5..20\n", v); return 2; }
      proxy_edges.push_back(static_cast<float>(v));
    } else if (a == "--size") {
      size = argv[++i];
    } else if (a == "--garment") {
      names.push_back(argv[++i]);
    } else if (a.rfind("-", 0) == 0 || fig_given) {
      std::fprintf(stderr, "bench_garment: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    } else {
      fig = a;
      fig_given = true;
    }
  }
  if (names.empty()) names = {"tshirt", "skirt", "shorts", "dress"};
  if (proxy_edges.empty()) proxy_edges.push_back(garment::DrapeOptions{}.collision_proxy_edge_cm);
  if (self_list.empty()) self_list.push_back(garment::DrapeOptions{}.self_collision);
  if (bend_list.empty()) bend_list.push_back(garment::DrapeOptions{}.seam_bending);
  if (substep_list.empty()) substep_list.push_back(garment::DrapeOptions{}.substeps);
  auto pool = avatar::loadPool(fig);
  if (!pool) { std::fprintf(stderr, "bench_garment: %s\n", pool.status().message().c_str()); return 2; }
  auto body = app::bodyFromFigurine(*pool, pool->base_member);
  if (!body) { std::fprintf(stderr, "bench_garment: %s\n", body.status().message().c_str()); return 2; }
  std::printf("figurine %s (%zu body triangles), edge %.1f cm, %d threads\n", fig.c_str(),
              body->triangles.size() / 3, edge, threads);
  std::printf("%-8s %6s %4s %4s %4s %9s %7s %6s %8s %8s %10s %10s %12s %9s %10s %9s %9s %9s %9s %8s %8s\n", "garment", "proxy", "sub", "self", "bend", "particles", "frames",
              "rest", "wall_s", "cpu_s", "ms/frame", "cpu_ms/f", "particles/s", "coll_tris", "max_pen_mm", "inside_%",
              "drift_m_s", "flick_m_s", "v_solver", "gap_mm", "skin_mm");
  for (int rep = 0; rep < repeat; ++rep)
  for (const std::string& name : names)
  for (const int substeps : substep_list)
  for (const int self_collision : self_list)
  for (const int seam_bending : bend_list)
  for (const float proxy_edge : proxy_edges) {
    auto rq = app::resolveGarment(name + ":" + size);
    if (!rq) { std::fprintf(stderr, "bench_garment: %s\n", rq.status().message().c_str()); return 2; }
    garment::DrapeOptions o;
    o.edge_cm = edge;
    o.threads = threads;
    o.collision_proxy_edge_cm = proxy_edge;
    if (max_settle >= 0) o.max_settle_frames = max_settle;
    if (sew_frames > 0) o.sew_frames = sew_frames;
    o.substeps = substeps;
    o.self_collision = self_collision != 0;
    o.seam_bending = seam_bending != 0;
    // Process CPU at the start of the settle phase and after its last frame (progress is called
    // after every frame).
    const int settle_start = o.sew_frames + (o.anchor ? o.anchor_frames : 0);
    std::clock_t c_settle = 0, c_last = 0;
    o.progress = [&](int frame, int) {
      c_last = std::clock();
      if (frame == settle_start) c_settle = c_last;
    };
    const std::clock_t c0 = std::clock();
    auto g = garment::drape(rq->pattern, rq->size, *body, o);
    const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (!g) { std::printf("%-8s failed: %s\n", name.c_str(), g.status().message().c_str()); continue; }
    const auto sd = garment::signedDistanceToBody(*body, g->positions_m);
    float worst = 0.0f;
    int inside = 0;
    for (float s : sd) { worst = std::min(worst, s); inside += s < 0.0f; }
    const double cpu_ms_settle = g->settle_frames > 0 && c_settle > 0
                                     ? 1e3 * static_cast<double>(c_last - c_settle) / CLOCKS_PER_SEC / g->settle_frames
                                     : 0.0;
    const double pps = g->ms_per_frame_draped > 0 ? g->positions_m.size() / (g->ms_per_frame_draped * 1e-3) : 0.0;
    std::printf("%-8s %6.1f %4d %4s %4s %9zu %7d %6s %8.2f %8.2f %10.2f %10.2f %12.3g %9zu %10.1f %9.2f %9.4f %9.3f %9.3f %8.2f %8.2f\n", name.c_str(),
                proxy_edge, substeps, self_collision ? "on" : "off", seam_bending ? "on" : "off", g->positions_m.size(), g->frames, g->settled ? "yes" : "no", g->wall_s, cpu_s,
                g->ms_per_frame_draped, cpu_ms_settle, pps, g->collision_triangles, -worst * 1000.0f,
                100.0 * inside / static_cast<double>(sd.size()), g->final_drift_speed_m_s,
                g->final_frame_speed_m_s, g->final_max_speed_m_s, g->collision_proxy_mean_gap_mm,
                g->collision_skin_offset_mm);
  }
  return 0;
}
