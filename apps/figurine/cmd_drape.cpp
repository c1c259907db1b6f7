// figurine drape: garments (sewing patterns in a size) placed around a figurine, sewn and draped
// to rest by the cloth solver (garment module), written as a dressed glTF with a fit report.
#include <algorithm>
#include <cmath>
#include <span>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "core/file_io.hpp"
#include "garment/layering.hpp"
#include "garment_glue.hpp"
#include "progress.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "drape";

void printHelp() {
  std::printf(
      "usage: figurine drape FIGURINE.glb --garment NAME:SIZE [--garment NAME:SIZE]...\n"
      "                      [--out DRESSED.glb] [--report FIT.json] [--render IMAGE.png [--fit-map]]\n"
      "                      [--edge-cm CM] [--threads N] [--no-layers] [--quiet]\n"
      "\n"
      "Drapes garments on a figurine (from `figurine build`): each garment's panels in the size\n"
      "are meshed, wrapped around the body regions they belong to, sewn (seams shrink to zero and\n"
      "stay welded) and draped to rest by the cloth solver.\n"
      "Layering: garments are draped from the skin outwards by the \"layer\" of their garment file\n"
      "(shipped: skirt, shorts, dress 1; T-shirt 2, worn over the waistband), equal layers in the\n"
      "order given; each one collides with the body and with the garments draped before it (their\n"
      "surface offset by their fabric's thickness), so it lies over them. The report keeps the\n"
      "order given and adds under_penetration_mm to each garment draped after another: its deepest\n"
      "vertex inside the shell of one before it (exact closest-point test, 0 = none).\n"
      "Waistbands are pinned round the waist, shoulder seams onto the shoulders.\n"
      "  --garment  NAME a shipped garment (assets/garments: tshirt, skirt, shorts, dress) or a\n"
      "             garment file; SIZE one of its size labels (e.g. tshirt:38)\n"
      "  --out      dressed figurine .glb: mesh 'body' plus one skinned mesh per garment\n"
      "  --report   fit report JSON: [{garment, size, regions: [{region, garment_girth_cm,\n"
      "             body_girth_cm, ease_cm, max_strain, verdict}], max_penetration_mm}]\n"
      "  --render   render the dressed figurine to a PNG (engine builds only)\n"
      "  --fit-map  colour garments by their stretch round the body (mean of the edges round it at\n"
      "             each vertex), on the verdict's scale: blue = no stretch (slack), blending to\n"
      "             green at 2 %%, green up to 4 %% (fits), orange above 4 %% (the too_tight girth\n"
      "             strain) turning red at 8 %% and beyond\n"
      "  --edge-cm  cloth mesh edge length, 0.5..20 (default 2)\n"
      "  --threads  solver threads, 1..16 (default 2)\n"
      "  --no-layers  drape each garment on the body alone (garments may pass through each other)\n"
      "  --quiet    no progress bar and no summary\n"
      "Verdicts per ring: too_tight when the garment is stretched round the body by > 4 %% (girth\n"
      "strain) or the ease, draped or as cut (rest_ease_cm), is < 2 cm; loose when the ease\n"
      "exceeds the pattern's intended ease for the size by > 8 cm (no intended ease: > 16 cm at\n"
      "chest/waist/hip, > 10 cm at arm/thigh).\n");
}

}  // namespace

int cmdDrape(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = {"out", "report", "render", "edge-cm", "threads"};
  spec.multi_options = {"garment"};
  spec.flags = {"fit-map", "quiet", "help", "no-layers"};
  spec.min_positional = 1;
  spec.max_positional = 1;
  spec.positional_name = "FIGURINE.glb";
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  const std::vector<std::string> specs = args->values("garment");
  if (specs.empty())
    return failUsage(kCommand, core::Status::invalidArgument("missing --garment NAME:SIZE"));
  if (!args->has("out") && !args->has("report") && !args->has("render"))
    return failUsage(kCommand, core::Status::invalidArgument("nothing to write: give --out, --report or --render"));
  if (args->has("fit-map") && !args->has("render") && !args->has("out"))
    return failUsage(kCommand, core::Status::invalidArgument("--fit-map needs --render or --out"));
#ifndef FIGURINE_HAVE_ENGINE
  if (args->has("render"))
    return failUsage(kCommand, core::Status::unsupported("--render needs a build with the engine"));
#endif
  auto edge = args->number("edge-cm", 0.5, 20.0);
  if (!edge) return failUsage(kCommand, edge.status());
  auto threads = args->integer("threads", 1, 16);
  if (!threads) return failUsage(kCommand, threads.status());
  const bool quiet = args->has("quiet");
  // Every output is checked before the simulation: a bad path fails at once, and never after
  // another output was written.
  for (const char* o : {"out", "report", "render"}) {
    if (auto path = args->value(o)) {
      if (core::Status s = core::checkOutputPath(*path); !s) return failUsage(kCommand, s.withContext(std::string("--") + o));
    }
  }

  std::vector<GarmentRequest> requests;
  for (const std::string& s : specs) {
    auto r = resolveGarment(s);
    if (!r) return failUsage(kCommand, r.status());
    requests.push_back(std::move(*r));
  }
  const std::filesystem::path fig_path = args->positional()[0];
  auto pool = avatar::loadPool(fig_path);
  if (!pool) return failUsage(kCommand, pool.status());
  auto body = bodyFromFigurine(*pool, pool->base_member);
  if (!body) return failUsage(kCommand, body.status().withContext(fig_path.string()));

  garment::DrapeOptions opt;
  opt.edge_cm = static_cast<float>(edge->value_or(2.0));
  opt.threads = static_cast<int>(threads->value_or(2));
  // Drape order: by layer from the skin outwards, equal layers in the order given; outputs keep
  // the order given.
  const std::vector<std::size_t> order =
      garment::layerOrder(requests, [](const GarmentRequest& r) { return r.pattern.layer; });
  const bool layers = !args->has("no-layers");
  std::vector<garment::DrapedGarment> in_order;  // drape order
  std::vector<garment::FitReport> reports_in_order;
  ProgressBar bar("frames");
  for (const std::size_t k : order) {
    const GarmentRequest& rq = requests[k];
    const std::string label = rq.pattern.name + ":" + rq.size;
    if (!quiet) opt.progress = [&bar, &label](int frame, int total) { bar.update(label, frame, total); };
    const std::span<const garment::DrapedGarment> under =
        layers ? std::span<const garment::DrapedGarment>(in_order) : std::span<const garment::DrapedGarment>();
    auto g = garment::drape(rq.pattern, rq.size, *body, opt, under);
    if (!g) {
      bar.interrupt();
      return failUsage(kCommand, g.status().withContext(label));
    }
    garment::FitReport rep = garment::measureFit(*g, rq.pattern, *body);
    // Measured against every garment draped before this one, layered or not (--no-layers shows
    // how far unlayered garments pass through each other).
    for (const garment::DrapedGarment& u : in_order) {
      rep.layered = true;
      const garment::LayerPenetration lp = garment::layerPenetration(*g, u, u.thickness_mm * 1e-3f);
      rep.under_penetration_mm = std::max(rep.under_penetration_mm, lp.max_depth_mm);
    }
    if (!quiet) {
      std::fprintf(stderr, "%s: %zu particles, %d frames (%s), %.2f s, %.2f ms/frame draped, max penetration %.1f mm",
                   label.c_str(), g->positions_m.size(), g->frames, g->settled ? "at rest" : "frame limit", g->wall_s,
                   g->ms_per_frame_draped, rep.max_penetration_mm);
      if (rep.layered) std::fprintf(stderr, ", over %zu garment(s), %.1f mm inside them", in_order.size(), rep.under_penetration_mm);
      std::fprintf(stderr, "\n");
    }
    reports_in_order.push_back(std::move(rep));
    in_order.push_back(std::move(*g));
  }
  std::vector<garment::DrapedGarment> draped(requests.size());
  std::vector<garment::FitReport> reports(requests.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    draped[order[i]] = std::move(in_order[i]);
    reports[order[i]] = std::move(reports_in_order[i]);
  }
  if (auto out = args->value("out")) {
    const core::Status s = writeDressedGltf(fig_path, draped, args->has("fit-map"), *out);
    if (!s) return failUsage(kCommand, s);
  }
  if (auto rep = args->value("report")) {
    const core::Status s = core::writeFileAtomic(*rep, garment::fitReportJson(reports));
    if (!s) return failUsage(kCommand, s);
  }
#ifdef FIGURINE_HAVE_ENGINE
  if (auto img = args->value("render")) {
    // The renderer reads files: the dressed figurine goes to a temporary .glb beside the image.
    std::filesystem::path tmp = core::tempPathFor(*img);
    tmp += ".glb";
    const core::Status s = writeDressedGltf(fig_path, draped, args->has("fit-map"), tmp);
    if (!s) return failUsage(kCommand, s);
    const std::string tmp_s = tmp.string();
    const char* rargv[] = {"figurine", "render", tmp_s.c_str(), "--out", img->c_str()};
    const int rc = cmdRender(5, rargv);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    if (rc != 0) return rc;
  }
#endif
  return 0;
}

}  // namespace figurine::app
