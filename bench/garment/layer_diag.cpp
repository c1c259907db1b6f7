// Layering diagnosis: `layer_diag FIGURINE.glb INNER:SIZE OUTER:SIZE [EDGE_CM]` drapes INNER, then
// OUTER over it (garment::drape with `under`), and prints the layer check (garment::layerPenetration)
// and the outer vertices inside the inner garment's shell: height, signed distance to the inner
// surface, distance to the body, panel and pattern position. With TRACE (`... EDGE_CM TRACE`), the
// layered drape is run again and the deepest outer vertex is followed frame by frame (every TRACE
// frames): its signed distance to the inner surface and to the body, and its height.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "avatar/pool.hpp"
#include "cloth/constraints.hpp"
#include "garment_glue.hpp"

using namespace figurine;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fputs("usage: layer_diag FIGURINE.glb INNER:SIZE OUTER:SIZE [EDGE_CM [TRACE [SUBSTEPS [SEAM_BENDING]]]]\n", stderr);
    return 2;
  }
  auto pool = avatar::loadPool(argv[1]);
  if (!pool) { std::fprintf(stderr, "layer_diag: %s\n", pool.status().message().c_str()); return 2; }
  auto body = app::bodyFromFigurine(*pool, pool->base_member);
  if (!body) { std::fprintf(stderr, "layer_diag: %s\n", body.status().message().c_str()); return 2; }
  auto inner_rq = app::resolveGarment(argv[2]);
  auto outer_rq = app::resolveGarment(argv[3]);
  if (!inner_rq || !outer_rq) { std::fputs("layer_diag: bad garment\n", stderr); return 2; }
  garment::DrapeOptions o;
  o.edge_cm = argc > 4 ? static_cast<float>(std::atof(argv[4])) : 2.0f;
  o.threads = 2;
  if (argc > 6) o.substeps = std::atoi(argv[6]);
  if (argc > 7) o.seam_bending = std::atoi(argv[7]) != 0;
  auto inner = garment::drape(inner_rq->pattern, inner_rq->size, *body, o);
  if (!inner) { std::fprintf(stderr, "layer_diag: %s\n", inner.status().message().c_str()); return 1; }
  std::vector<garment::DrapedGarment> under;
  under.push_back(std::move(*inner));
  for (int pass = 0; pass < 2; ++pass) {
    auto outer = pass == 0 ? garment::drape(outer_rq->pattern, outer_rq->size, *body, o)
                           : garment::drape(outer_rq->pattern, outer_rq->size, *body, o, under);
    if (!outer) { std::fprintf(stderr, "layer_diag: %s\n", outer.status().message().c_str()); return 1; }
    const float th = under[0].thickness_mm * 1e-3f;
    const garment::LayerPenetration lp = garment::layerPenetration(*outer, under[0], th);
    const garment::FitReport fit = garment::measureFit(*outer, outer_rq->pattern, *body);
    std::printf("%s: %s over %s: %d frames (%s), collider %zu body + %zu shell triangles; %zu of %zu checked vertices "
                "inside, deepest %.1f mm\n",
                pass == 0 ? "body alone" : "layered", argv[3], argv[2], outer->frames, outer->settled ? "rest" : "limit",
                outer->collision_triangles, outer->under_triangles, lp.inside, lp.checked, lp.max_depth_mm);
    if (lp.inside > 0) {
      const std::uint32_t v = lp.deepest_vertex;
      const glm::vec3 x = outer->positions_m[v];
      std::printf("  deepest inside: v %u at (%.3f %.3f %.3f), panel %s (%.1f, %.1f) cm, strain %.3f\n", v, x.x, x.y, x.z,
                  outer_rq->pattern.panels[outer->mesh.panel[v]].name.c_str(), outer->mesh.points_cm[v].x,
                  outer->mesh.points_cm[v].y, outer->strain[v]);
    }
    for (const auto& r : fit.regions)
      std::printf("  %-9s girth %.1f body %.1f ease %.1f strain %.3f %s\n", r.region.c_str(), r.garment_girth_cm,
                  r.body_girth_cm, r.ease_cm, r.girth_strain, r.verdict.c_str());
    // The inside vertices, deepest first (at most 12).
    const garment::GarmentShell surf = garment::garmentShell(under[0], 0.0f);
    const std::vector<float> sd_body = garment::signedDistanceToBody(*body, outer->positions_m);
    struct Row { float d; std::size_t v; };
    std::vector<Row> rows;
    for (std::size_t v = 0; v < outer->positions_m.size(); ++v) {
      if (outer->weld[v] != v) continue;
      float best = 1e30f, d = 0.0f;
      const glm::vec3 p = outer->positions_m[v];
      for (std::size_t t = 0; t + 2 < surf.triangles.size(); t += 3) {
        const auto& P = surf.positions_m;
        const glm::vec3 a = P[surf.triangles[t]], b = P[surf.triangles[t + 1]], c = P[surf.triangles[t + 2]];
        const glm::vec3 q = cloth::closestPointOnTriangle(p, a, b, c);
        const float d2 = glm::dot(p - q, p - q);
        if (d2 < best) { best = d2; d = glm::dot(p - q, glm::cross(b - a, c - a)) < 0 ? -std::sqrt(d2) : std::sqrt(d2); }
      }
      if (d < th && std::sqrt(best) < 0.03f) rows.push_back({d, v});
    }
    std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.d < b.d; });
    if (pass == 1) {
      // Where the outer garment starts: its placed vertices over the inner surface and behind it.
      auto placed = garment::placePanels(outer_rq->pattern, outer_rq->size, outer->mesh, *body, o.clearance_cm);
      if (placed) {
        garment::DrapedGarment at_start = *outer;
        at_start.positions_m = *placed;
        const garment::LayerPenetration lp0 = garment::layerPenetration(at_start, under[0], th, 0.10f);
        std::printf("  placed: %zu of %zu outer vertices within 10 cm of the inner surface start inside it, deepest %.1f mm (v %u)\n",
                    lp0.inside, lp0.checked, lp0.max_depth_mm, lp0.deepest_vertex);
      }
    }
    if (pass == 1 && argc > 5 && lp.inside > 0) {
      // Follow the deepest vertex (and its weld partners) through a rerun of the same drape.
      const int every = std::max(1, std::atoi(argv[5]));
      const std::uint32_t dv = lp.deepest_vertex;
      const float th_m = th;
      auto dInner = [&](const glm::vec3& p) {
        float best = 1e30f, d = 0.0f;
        for (std::size_t t = 0; t + 2 < surf.triangles.size(); t += 3) {
          const auto& P = surf.positions_m;
          const glm::vec3 a = P[surf.triangles[t]], b = P[surf.triangles[t + 1]], c = P[surf.triangles[t + 2]];
          const glm::vec3 q = cloth::closestPointOnTriangle(p, a, b, c);
          const float d2 = glm::dot(p - q, p - q);
          if (d2 < best) { best = d2; d = glm::dot(p - q, glm::cross(b - a, c - a)) < 0 ? -std::sqrt(d2) : std::sqrt(d2); }
        }
        return d;
      };
      std::printf("  trace of v %u (inside = d_inner < %.1f mm):\n", dv, th_m * 1000.0f);
      garment::DrapeOptions ot = o;
      ot.observe = [&](int frame, std::span<const glm::vec3> x) {
        if (frame % every != 0 && frame != 1) return;
        const glm::vec3 p = x[dv];
        const float db = garment::signedDistanceToBody(*body, std::vector<glm::vec3>{p}, 0.2f)[0];
        std::printf("    frame %4d  y %.3f x %+.3f z %+.3f  d_inner %+7.1f mm  d_body %+6.1f mm\n", frame, p.y, p.x, p.z,
                    dInner(p) * 1000.0f, db * 1000.0f);
      };
      auto placed = garment::placePanels(outer_rq->pattern, outer_rq->size, outer->mesh, *body, o.clearance_cm);
      if (placed) std::printf("    placed     d_inner %+7.1f mm\n", dInner((*placed)[dv]) * 1000.0f);
      // The inner garment's welded vertices near where the traced vertex ends.
      const glm::vec3 end = outer->positions_m[dv];
      for (std::size_t v = 0; v < under[0].positions_m.size(); ++v) {
        const glm::vec3 q = under[0].positions_m[v];
        if (under[0].weld[v] != v || glm::length(q - end) > 0.04f) continue;
        std::printf("    inner v %5zu (%+.3f %.3f %+.3f) dist %.1f mm panel %s (%.1f, %.1f) cm\n", v, q.x, q.y, q.z,
                    glm::length(q - end) * 1000.0f, inner_rq->pattern.panels[under[0].mesh.panel[v]].name.c_str(),
                    under[0].mesh.points_cm[v].x, under[0].mesh.points_cm[v].y);
      }
      auto again = garment::drape(outer_rq->pattern, outer_rq->size, *body, ot, under);
      if (!again) std::fprintf(stderr, "layer_diag: rerun: %s\n", again.status().message().c_str());
    }
    for (std::size_t k = 0; k < rows.size() && k < 12; ++k) {
      const std::size_t v = rows[k].v;
      const glm::vec3 p = outer->positions_m[v];
      std::printf("    v %5zu y %.3f x %+.3f z %+.3f  d_inner %+.1f mm  d_body %+.1f mm  panel %s (%.1f, %.1f) cm\n", v, p.y,
                  p.x, p.z, rows[k].d * 1000.0f, sd_body[v] * 1000.0f,
                  outer_rq->pattern.panels[outer->mesh.panel[v]].name.c_str(), outer->mesh.points_cm[v].x,
                  outer->mesh.points_cm[v].y);
    }
  }
  return 0;
}
