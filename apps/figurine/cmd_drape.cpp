// figurine drape: garments (sewing patterns in a size) placed around a figurine, sewn and draped
// to rest by the cloth solver (garment module), written as a dressed glTF with a fit report.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "core/file_io.hpp"
#include "garment_glue.hpp"
#include "progress.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "drape";

void printHelp() {
  std::printf(
      "usage: figurine drape FIGURINE.glb --garment NAME:SIZE [--garment NAME:SIZE]...\n"
      "                      [--out DRESSED.glb] [--report FIT.json] [--render IMAGE.png [--fit-map]]\n"
      "                      [--edge-cm CM] [--threads N] [--quiet]\n"
      "\n"
      "Drapes garments on a figurine (from `figurine build`): each garment's panels in the size\n"
      "are meshed, wrapped around the body regions they belong to, sewn (seams shrink to zero and\n"
      "stay welded) and draped to rest by the cloth solver. Each garment is draped on the body\n"
      "alone (no layering: a T-shirt and a skirt overlap at the waist).\n"
      "Waistbands are pinned round the waist, shoulder seams onto the shoulders.\n"
      "  --garment  NAME a shipped garment (assets/garments: tshirt, skirt, shorts, dress) or a\n"
      "             garment file; SIZE one of its size labels (e.g. tshirt:38)\n"
      "  --out      dressed figurine .glb: mesh 'body' plus one skinned mesh per garment\n"
      "  --report   fit report JSON: [{garment, size, regions: [{region, garment_girth_cm,\n"
      "             body_girth_cm, ease_cm, max_strain, verdict}], max_penetration_mm}]\n"
      "  --render   render the dressed figurine to a PNG (engine builds only)\n"
      "  --fit-map  colour garments by their stretch round the body (blue 0 %%, green 2 %%, red >= 6 %%)\n"
      "  --edge-cm  cloth mesh edge length, 0.5..20 (default 2)\n"
      "  --threads  solver threads, 1..16 (default 2)\n"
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
  spec.flags = {"fit-map", "quiet", "help"};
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
  std::vector<garment::DrapedGarment> draped;
  std::vector<garment::FitReport> reports;
  ProgressBar bar("frames");
  for (const GarmentRequest& rq : requests) {
    const std::string label = rq.pattern.name + ":" + rq.size;
    if (!quiet) opt.progress = [&bar, &label](int frame, int total) { bar.update(label, frame, total); };
    auto g = garment::drape(rq.pattern, rq.size, *body, opt);
    if (!g) {
      bar.interrupt();
      return failUsage(kCommand, g.status().withContext(label));
    }
    reports.push_back(garment::measureFit(*g, rq.pattern, *body));
    if (!quiet)
      std::fprintf(stderr, "%s: %zu particles, %d frames (%s), %.2f s, %.2f ms/frame draped, max penetration %.1f mm\n",
                   label.c_str(), g->positions_m.size(), g->frames, g->settled ? "at rest" : "frame limit", g->wall_s,
                   g->ms_per_frame_draped, reports.back().max_penetration_mm);
    draped.push_back(std::move(*g));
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
