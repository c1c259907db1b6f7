// Shape diagnosis of one draped garment: `garment_diag FIGURINE.glb NAME:SIZE [EDGE_CM]` prints the
// body regions and rings the placer uses, the open boundary loops of the welded garment (count,
// length, lowest/highest point: a hole shows as an extra short loop), where the garment's top
// edge sits against the waist ring, the deepest vertices inside the body (exact signed distance)
// and the fastest-moving particles at the end (where a drape does not come to rest), with their
// drift over each rest window. Env: THREADS (default 1), SELF=0|1 (self-collision), SETTLE (frames).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "avatar/pool.hpp"
#include "garment_glue.hpp"

using namespace figurine;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fputs("usage: garment_diag FIGURINE.glb NAME:SIZE [EDGE_CM [ANCHOR_FRAMES [SEW_FRAMES]]]\n", stderr);
    return 2;
  }
  auto pool = avatar::loadPool(argv[1]);
  if (!pool) { std::fprintf(stderr, "garment_diag: %s\n", pool.status().message().c_str()); return 2; }
  auto body = app::bodyFromFigurine(*pool, pool->base_member);
  if (!body) { std::fprintf(stderr, "garment_diag: %s\n", body.status().message().c_str()); return 2; }
  auto rq = app::resolveGarment(argv[2]);
  if (!rq) { std::fprintf(stderr, "garment_diag: %s\n", rq.status().message().c_str()); return 2; }
  for (const auto& r : body->regions)
    std::printf("region %-10s anchor (%.3f %.3f %.3f) axis (%.2f %.2f %.2f) radius %.3f\n", r.name.c_str(),
                r.anchor_m.x, r.anchor_m.y, r.anchor_m.z, r.axis.x, r.axis.y, r.axis.z, r.radius_m);
  for (const auto& r : body->rings)
    std::printf("ring   %-10s centre (%.3f %.3f %.3f) girth %.1f cm\n", r.name.c_str(), r.center_m.x, r.center_m.y,
                r.center_m.z, r.girth_m * 100);
  garment::DrapeOptions o;
  o.edge_cm = argc > 3 ? static_cast<float>(std::atof(argv[3])) : 2.0f;
  o.threads = std::getenv("THREADS") ? std::atoi(std::getenv("THREADS")) : 1;
  if (std::getenv("SELF")) o.self_collision = std::atoi(std::getenv("SELF")) != 0;
  if (std::getenv("SETTLE")) o.max_settle_frames = std::atoi(std::getenv("SETTLE"));
  if (argc > 4) o.anchor_frames = std::atoi(argv[4]);
  if (argc > 5) o.sew_frames = std::atoi(argv[5]);
  // Rest trace: every particle's drift over each rest window (the drape's own rest measure) from
  // the end of anchoring; printed below for the particles that drift most in the last window.
  std::vector<std::vector<glm::vec3>> windows;  // positions at each window's end
  const int settle_start = o.sew_frames + o.anchor_frames;
  o.observe = [&](int frame, std::span<const glm::vec3> x) {
    if (frame >= settle_start && (frame - settle_start) % o.rest_frames == 0) windows.emplace_back(x.begin(), x.end());
  };
  auto g = garment::drape(rq->pattern, rq->size, *body, o);
  if (!g) {
    std::fprintf(stderr, "garment_diag: %s\n", g.status().message().c_str());
    if (argc > 6) {  // where is particle argv[6]?
      auto mesh = garment::meshPattern(rq->pattern, *rq->pattern.gradedPanels(rq->size), o.edge_cm);
      const auto v = static_cast<std::size_t>(std::atoi(argv[6]));
      if (mesh && v < mesh->points_cm.size())
        std::printf("particle %zu: panel %s pattern (%.2f %.2f) cm, boundary %d\n", v,
                    rq->pattern.panels[mesh->panel[v]].name.c_str(), mesh->points_cm[v].x, mesh->points_cm[v].y,
                    mesh->on_boundary[v]);
    }
    return 2;
  }
  std::printf("%s:%s %zu particles, %d frames, settled %d, drift %.4f m/s, anchors %zu\n", g->garment.c_str(),
              g->size.c_str(), g->positions_m.size(), g->frames, g->settled ? 1 : 0, g->final_drift_speed_m_s,
              g->anchors.size());
  // Boundary loops of the welded mesh.
  const auto edges = garment::boundaryEdges(g->mesh, g->weld);
  std::map<std::uint32_t, std::vector<std::uint32_t>> adj;
  for (const auto& e : edges) { adj[e[0]].push_back(e[1]); adj[e[1]].push_back(e[0]); }
  std::map<std::uint32_t, bool> seen;
  for (const auto& [start, nb] : adj) {
    if (seen[start]) continue;
    std::vector<std::uint32_t> stack{start}, members;
    float len = 0.0f, lo = 1e9f, hi = -1e9f;
    int count = 0;
    glm::vec3 c(0.0f);
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      if (seen[v]) continue;
      seen[v] = true;
      members.push_back(v);
      ++count;
      c += g->positions_m[v];
      lo = std::min(lo, g->positions_m[v].y);
      hi = std::max(hi, g->positions_m[v].y);
      for (std::uint32_t w : adj[v]) {
        if (v < w) len += glm::length(g->positions_m[v] - g->positions_m[w]);
        if (!seen[w]) stack.push_back(w);
      }
    }
    c /= static_cast<float>(count);
    std::printf("open loop: %d vertices, length %.1f cm, y %.3f..%.3f, centre (%.3f %.3f %.3f)\n", count, len * 100,
                lo, hi, c.x, c.y, c.z);
    if (count < 12)
      for (std::uint32_t v : members)
        for (std::size_t u = 0; u < g->weld.size(); ++u)
          if (g->weld[u] == v)
            std::printf("  vertex %zu: panel %s pattern (%.2f %.2f) cm at (%.3f %.3f %.3f)\n", u,
                        rq->pattern.panels[g->mesh.panel[u]].name.c_str(), g->mesh.points_cm[u].x,
                        g->mesh.points_cm[u].y, g->positions_m[u].x, g->positions_m[u].y, g->positions_m[u].z);
  }
  float top = -1e9f;
  for (const auto& p : g->positions_m) top = std::max(top, p.y);
  std::printf("garment top y %.3f\n", top);
  const auto sd = garment::signedDistanceToBody(*body, g->positions_m);
  std::vector<std::uint32_t> order(sd.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return sd[a] < sd[b]; });
  for (std::size_t k = 0; k < 5 && k < order.size(); ++k) {
    const auto v = order[k];
    std::printf("deepest %u: %.1f mm at (%.3f %.3f %.3f), panel %s\n", v, sd[v] * 1000, g->positions_m[v].x,
                g->positions_m[v].y, g->positions_m[v].z, rq->pattern.panels[g->mesh.panel[v]].name.c_str());
  }
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return g->final_speed_m_s[a] > g->final_speed_m_s[b]; });
  for (std::size_t k = 0; k < 5 && k < order.size(); ++k) {
    const auto v = order[k];
    std::printf("fastest %u: %.3f m/s at (%.3f %.3f %.3f), panel %s, pattern (%.1f %.1f) cm, body distance %.1f mm\n", v,
                g->final_speed_m_s[v], g->positions_m[v].x, g->positions_m[v].y, g->positions_m[v].z,
                rq->pattern.panels[g->mesh.panel[v]].name.c_str(), g->mesh.points_cm[v].x, g->mesh.points_cm[v].y,
                sd[v] * 1000);
  }
  if (windows.size() >= 2) {
    const float win_s = o.dt_s * static_cast<float>(o.rest_frames);
    auto drift = [&](std::size_t w, std::uint32_t v) { return glm::length(windows[w][v] - windows[w - 1][v]) / win_s; };
    const std::size_t last = windows.size() - 1;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return drift(last, a) > drift(last, b); });
    std::printf("rest windows: %zu; fastest drift per window (m/s):", last);
    for (std::size_t w = 1; w <= last; ++w) {
      float m = 0.0f;
      for (std::size_t v = 0; v < g->positions_m.size(); ++v) m = std::max(m, drift(w, static_cast<std::uint32_t>(v)));
      std::printf(" %.3f", m);
    }
    std::printf("\n");
    for (std::size_t k = 0; k < 6 && k < order.size(); ++k) {
      const auto v = order[k];
      std::printf("drifting %u: panel %s pattern (%.1f %.1f) cm, body distance %.1f mm, drift per window:", v,
                  rq->pattern.panels[g->mesh.panel[v]].name.c_str(), g->mesh.points_cm[v].x, g->mesh.points_cm[v].y,
                  sd[v] * 1000);
      for (std::size_t w = std::max<std::size_t>(1, last > 11 ? last - 11 : 1); w <= last; ++w) std::printf(" %.3f", drift(w, v));
      std::printf("\n   at:");
      for (std::size_t w = std::max<std::size_t>(1, last > 5 ? last - 5 : 1); w <= last; ++w)
        std::printf(" (%.3f %.3f %.3f)", windows[w][v].x, windows[w][v].y, windows[w][v].z);
      std::printf("\n");
    }
  }
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return g->strain[a] > g->strain[b]; });
  for (std::size_t k = 0; k < 8 && k < order.size(); ++k) {
    const auto v = order[k];
    std::printf("strained %u: %.3f at (%.3f %.3f %.3f), panel %s, pattern (%.1f %.1f) cm, body distance %.1f mm\n", v,
                g->strain[v], g->positions_m[v].x, g->positions_m[v].y, g->positions_m[v].z,
                rq->pattern.panels[g->mesh.panel[v]].name.c_str(), g->mesh.points_cm[v].x, g->mesh.points_cm[v].y,
                sd[v] * 1000);
  }
  for (std::size_t k = 0; k < 8 && k < order.size(); k += 2) {
    const auto v = order[k];
    for (const auto& c : g->fabric->constraints(figurine::cloth::Phase::kStretch))
      if (c.i == v || c.j == v) {
        const auto other = c.i == v ? c.j : c.i;
        std::printf("  edge %u-%u rest %.2f mm now %.2f mm, other end pattern (%.2f %.2f) panel %s\n", v, other,
                    c.rest_length_m * 1000, glm::length(g->positions_m[v] - g->positions_m[other]) * 1000,
                    g->mesh.points_cm[other].x, g->mesh.points_cm[other].y,
                    rq->pattern.panels[g->mesh.panel[other]].name.c_str());
      }
  }
  // Where the fit map (DrapedGarment::fit_strain) is hottest: welded vertices above the 4 %
  // too-tight strain (orange), and the eight largest.
  {
    std::vector<std::uint32_t> reps;
    for (std::uint32_t v = 0; v < g->weld.size(); ++v)
      if (g->weld[v] == v) reps.push_back(v);
    std::sort(reps.begin(), reps.end(), [&](auto a, auto b) { return g->fit_strain[a] > g->fit_strain[b]; });
    std::size_t orange = 0;
    for (std::uint32_t v : reps) orange += g->fit_strain[v] > 0.04f;
    std::printf("fit map: %zu of %zu welded vertices above 4 %%\n", orange, reps.size());
    const std::size_t show = std::getenv("FITMAP_ALL") ? orange : 8;
    for (std::size_t k = 0; k < show && k < reps.size(); ++k) {
      const auto v = reps[k];
      std::printf("fit map %u: %+.1f %% panel %s pattern (%.1f %.1f) cm at (%.3f %.3f %.3f)\n", v, g->fit_strain[v] * 100,
                  rq->pattern.panels[g->mesh.panel[v]].name.c_str(), g->mesh.points_cm[v].x, g->mesh.points_cm[v].y,
                  g->positions_m[v].x, g->positions_m[v].y, g->positions_m[v].z);
    }
  }
  // Each seam: its rest length on side a (pattern), its draped length, and its most stretched
  // segment (where a seam is pulled tight or a junction is held open).
  for (std::size_t sidx = 0; sidx < rq->pattern.seams.size(); ++sidx) {
    std::vector<std::uint32_t> side_a;
    for (std::size_t k = 0; k < g->mesh.seam_pairs.size(); ++k)
      if (g->mesh.seam_of_pair[k] == sidx) side_a.push_back(g->mesh.seam_pairs[k][0]);
    float rest = 0.0f, now = 0.0f, worst = -1.0f;
    std::uint32_t worst_v = 0;
    for (std::size_t k = 0; k + 1 < side_a.size(); ++k) {
      const float r = glm::length(g->mesh.points_cm[side_a[k + 1]] - g->mesh.points_cm[side_a[k]]) * 0.01f;
      const float d = glm::length(g->positions_m[side_a[k + 1]] - g->positions_m[side_a[k]]);
      rest += r;
      now += d;
      if (r > 0.0f && d / r - 1.0f > worst) { worst = d / r - 1.0f; worst_v = side_a[k]; }
    }
    if (side_a.size() > 1)
      std::printf("seam %-20s rest %.1f cm draped %.1f cm (%+.1f %%), worst segment %+.0f %% at pattern (%.1f %.1f) of %s\n",
                  rq->pattern.seams[sidx].name.c_str(), rest * 100, now * 100, (now / rest - 1.0f) * 100, worst * 100,
                  g->mesh.points_cm[worst_v].x, g->mesh.points_cm[worst_v].y,
                  rq->pattern.panels[g->mesh.panel[worst_v]].name.c_str());
  }
  const auto fit = garment::measureFit(*g, rq->pattern, *body);
  std::fputs(garment::fitReportJson({fit}).c_str(), stdout);
  return 0;
}
