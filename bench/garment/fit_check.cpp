// Quality gate for drape settings: `fit_check FIGURINE.glb [--edge-cm CM] [--substeps N]
// [--self-collision on|off] [--seam-bending on|off] [--threads N] GARMENT...` where GARMENT is NAME:SIZE, or
// OUTER:SIZE/INNER:SIZE for a layered drape (INNER draped first, OUTER over it). Prints, per
// garment: frames, rest, wall s, ms per settled frame, deepest vertex inside the body (exact),
// inside the inner garment (garment::layerPenetration), and every region's girth strain, ease and
// verdict: what a change of the drape's speed settings must keep.
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "avatar/pool.hpp"
#include "cloth/fabric.hpp"
#include "garment_glue.hpp"

using namespace figurine;

namespace {

int usage() {
  std::fputs("usage: fit_check FIGURINE.glb [--edge-cm CM] [--substeps N] [--self-collision on|off]\n"
             "                 [--seam-bending on|off] [--threads N] NAME:SIZE[/INNER:SIZE]...\n",
             stderr);
  return 2;
}

// Drapes one NAME:SIZE over `under`; prints its row; false on failure.
bool drapeOne(const std::string& spec, const garment::Body& body, const garment::DrapeOptions& o,
              std::vector<garment::DrapedGarment>& under, garment::DrapedGarment& out) {
  auto rq = app::resolveGarment(spec);
  if (!rq) { std::fprintf(stderr, "fit_check: %s\n", rq.status().message().c_str()); return false; }
  auto g = garment::drape(rq->pattern, rq->size, body, o, under);
  if (!g) { std::printf("%-12s failed: %s\n", spec.c_str(), g.status().message().c_str()); return false; }
  const garment::FitReport fit = garment::measureFit(*g, rq->pattern, body);
  float under_mm = 0.0f;
  for (const garment::DrapedGarment& u : under)
    under_mm = std::max(under_mm, garment::layerPenetration(*g, u, u.thickness_mm * 1e-3f).max_depth_mm);
  std::printf("%-12s %6zu %5d %4s %6.2f %7.2f  body %.1f mm  under %.1f mm |", spec.c_str(), g->positions_m.size(),
              g->frames, g->settled ? "rest" : "lim", g->wall_s, g->ms_per_frame_draped, fit.max_penetration_mm,
              under_mm);
  for (const auto& r : fit.regions)
    std::printf(" %s %.3f/%.1f %s", r.region.c_str(), r.girth_strain, r.ease_cm, r.verdict.c_str());
  std::printf("\n");
  if (!g->anchors.empty() && std::getenv("FIT_CHECK_ANCHORS")) {
    // Fit-map strain at the pinned particles and over the whole garment (where orange shows).
    float a_sum = 0.0f, a_max = -1.0f, all_max = -1.0f;
    for (std::uint32_t a : g->anchors) { a_sum += g->fit_strain[a]; a_max = std::max(a_max, g->fit_strain[a]); }
    std::size_t above = 0;
    for (float f : g->fit_strain) { all_max = std::max(all_max, f); above += f > 0.04f; }
    std::vector<std::uint8_t> pinned(g->positions_m.size(), 0);
    for (std::uint32_t a : g->anchors) pinned[a] = 1;
    float lo = 1e9f, hi = -1e9f;
    for (const auto& c : g->fabric->constraints(cloth::Phase::kStretch))
      if (pinned[c.i] && pinned[c.j] && c.rest_length_m > 0.0f) {
        const float e = glm::length(g->positions_m[c.i] - g->positions_m[c.j]) / c.rest_length_m - 1.0f;
        lo = std::min(lo, e);
        hi = std::max(hi, e);
      }
    std::map<int, int> by_cm;  // height (cm, 5 cm bins) of the vertices above 4 %
    for (std::size_t v = 0; v < g->fit_strain.size(); ++v)
      if (g->fit_strain[v] > 0.04f) ++by_cm[static_cast<int>(std::floor(g->positions_m[v].y * 20.0f)) * 5];
    std::printf("    above 4 %% by height (cm):");
    for (const auto& [h, c] : by_cm) std::printf(" %d:%d", h, c);
    std::printf("\n");
    std::printf("    edges between pins: stretch %.3f .. %.3f\n", lo, hi);
    std::printf("    fit_strain: pinned mean %.3f max %.3f; all max %.3f, %zu of %zu vertices above 4 %%\n",
                a_sum / static_cast<float>(g->anchors.size()), a_max, all_max, above, g->fit_strain.size());
  }
  out = std::move(*g);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  garment::DrapeOptions o;
  o.threads = 2;
  std::vector<std::string> specs;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--edge-cm" && has) o.edge_cm = static_cast<float>(std::atof(argv[++i]));
    else if (a == "--substeps" && has) o.substeps = std::atoi(argv[++i]);
    else if (a == "--threads" && has) o.threads = std::atoi(argv[++i]);
    else if (a == "--seam-bending" && has) o.seam_bending = std::string(argv[++i]) == "on";
    else if (a == "--self-collision" && has) o.self_collision = std::string(argv[++i]) == "on";
    else if (a.rfind("--", 0) == 0) return usage();
    else specs.push_back(a);
  }
  if (const core::Status st = o.validate(); !st.isOk()) {
    std::fprintf(stderr, "fit_check: %s\n", st.message().c_str());
    return 2;
  }
  auto pool = avatar::loadPool(argv[1]);
  if (!pool) { std::fprintf(stderr, "fit_check: %s\n", pool.status().message().c_str()); return 2; }
  auto body = app::bodyFromFigurine(*pool, pool->base_member);
  if (!body) { std::fprintf(stderr, "fit_check: %s\n", body.status().message().c_str()); return 2; }
  std::printf("edge %.1f cm, %d substeps, self-collision %s, seam bending %s, %d threads\n", o.edge_cm,
              o.substeps, o.self_collision ? "on" : "off", o.seam_bending ? "on" : "off", o.threads);
  for (const std::string& s : specs) {
    std::vector<garment::DrapedGarment> under;
    const std::size_t slash = s.find('/');
    garment::DrapedGarment g;
    if (slash != std::string::npos) {
      std::vector<garment::DrapedGarment> none;
      if (!drapeOne(s.substr(slash + 1), *body, o, none, g)) continue;
      under.push_back(std::move(g));
    }
    drapeOne(s.substr(0, slash), *body, o, under, g);
  }
  return 0;
}
