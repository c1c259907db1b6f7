// figurine animate: a (dressed) figurine plays a clip; garments draped in the rest pose are
// simulated on the moving body; the result is an animated glTF, rendered PNG frames and/or a
// report of the frame checks and timings. Built with and without the engine (the ASan
// configuration has none): without it --frames is refused, everything else works.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "animate_render.hpp"
#include "animate_sim.hpp"
#include "args.hpp"
#include "commands.hpp"
#include "core/file_io.hpp"
#include "garment_glue.hpp"
#include "progress.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "animate";

void printHelp() {
  std::printf(
      "usage: figurine animate FIGURINE.glb --clip NAME|FILE.bvh [--garment NAME:SIZE]... --seconds S\n"
      "                        [--fps F] [--out ANIMATED.glb] [--frames DIR] [--report FILE.json]\n"
      "                        [--edge-cm CM] [--threads N] [--no-layers] [--view V] [--width W] [--height H]\n"
      "                        [--quiet]\n"
      "\n"
      "Plays a clip on a figurine (from `figurine build`, or a pool file). Garments are draped in the\n"
      "rest pose, then simulated by the cloth solver on the moving body: per frame the clip is sampled\n"
      "(blended in from the rest pose over 0.3 s when its first frame is far from it), the body is\n"
      "skinned on the CPU, the body collider follows it (interpolated between frames, swept within\n"
      "the solver's substeps) and the cloth steps at 60 Hz or finer. Garments are layered as in\n"
      "`figurine drape`: draped from the skin outwards by their layer (T-shirt over the skirt), each\n"
      "colliding with the body and with the garments under it as they move. Capsules round the\n"
      "forearms, hands and thumbs, moved with the skeleton, keep the cloth out of those limbs' cores.\n"
      "  --clip     a generated clip (idle, walk, turn, arms_raised) or a CMU motion-capture .bvh,\n"
      "             retargeted onto the figurine's skeleton\n"
      "  --garment  NAME a shipped garment (tshirt, skirt, shorts, dress) or a garment file; SIZE one of\n"
      "             its size labels (e.g. tshirt:38); repeatable\n"
      "  --seconds  length of the result, 0 < S <= 60; frames at t = k / fps, k = 0 .. round(S * fps)\n"
      "  --fps      frames per second, 1..120 (default 30)\n"
      "  --out      animated glTF binary: body skinned to the skeleton with the clip baked as one key\n"
      "             per frame; each garment skinned to the body as well and carrying the simulated\n"
      "             cloth as baked per-frame deformation: one morph target per frame (in bind space,\n"
      "             so skinning lands each vertex where the solver put it) switched by a STEP weights\n"
      "             channel. Baked, not skinned only: skinning alone cannot show cloth sliding, swinging\n"
      "             or folding; an engine without morph targets still shows the garments following the\n"
      "             body by their skin weights. (Our own renderer shows at most 256 morph targets.)\n"
      "  --frames   render every frame to DIR/frame_0000.png ... (camera fixed on the whole motion)\n"
      "  --report   JSON: clip, fps, frames, per garment the worst penetration (mm), vertices deeper than\n"
      "             the skin offset and vertices that tunnelled through the body (summed over frames),\n"
      "             the largest edge stretch ratio and whether it exploded; mean/max ms per frame stage\n"
      "  --edge-cm  garment mesh edge length, 0.5..20 (default 3)\n"
      "  --threads  cloth solver threads, 1..16 (default 2)\n"
      "  --no-layers  drape and simulate each garment on the body alone (garments may pass through\n"
      "             each other)\n"
      "  --view     camera of --frames: front, side, back, three-quarter (default front)\n"
      "  --width, --height  frame size in pixels, 64..4096 (default 640 x 720)\n"
      "  --quiet    no progress bar and no summary\n");
}

bool isInputError(const core::Status& s) {
  using core::StatusCode;
  return s.code() == StatusCode::kInvalidArgument || s.code() == StatusCode::kNotFound ||
         s.code() == StatusCode::kParseError || s.code() == StatusCode::kIoError ||
         s.code() == StatusCode::kOutOfRange || s.code() == StatusCode::kUnsupported;
}

}  // namespace

int cmdAnimate(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = {"clip", "seconds", "fps", "out", "frames", "report", "edge-cm", "threads", "view", "width", "height"};
  spec.multi_options = {"garment"};
  spec.flags = {"quiet", "help", "no-layers"};
  spec.min_positional = 1;
  spec.max_positional = 1;
  spec.positional_name = "FIGURINE.glb";
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  if (!args->has("clip")) return failUsage(kCommand, core::Status::invalidArgument("missing --clip NAME|FILE.bvh"));
  if (!args->has("seconds")) return failUsage(kCommand, core::Status::invalidArgument("missing --seconds S"));
  if (!args->has("out") && !args->has("frames") && !args->has("report"))
    return failUsage(kCommand, core::Status::invalidArgument("nothing to write: give --out, --frames or --report"));
  auto seconds = args->number("seconds", 1e-3, 60.0);
  if (!seconds) return failUsage(kCommand, seconds.status());
  auto fps = args->number("fps", 1.0, 120.0);
  if (!fps) return failUsage(kCommand, fps.status());
  auto edge = args->number("edge-cm", 0.5, 20.0);
  if (!edge) return failUsage(kCommand, edge.status());
  auto threads = args->integer("threads", 1, 16);
  if (!threads) return failUsage(kCommand, threads.status());
  auto width = args->integer("width", 64, 4096);
  if (!width) return failUsage(kCommand, width.status());
  auto height = args->integer("height", 64, 4096);
  if (!height) return failUsage(kCommand, height.status());
  FrameRenderOptions fro;
  fro.width = static_cast<int>(width->value_or(640));
  fro.height = static_cast<int>(height->value_or(720));
  if (auto v = args->value("view")) {
    if (*v != "front" && *v != "side" && *v != "back" && *v != "three-quarter")
      return failUsage(kCommand, core::Status::invalidArgument("--view " + *v + ": not one of front, side, back, three-quarter"));
    fro.view = *v;
  }
  if (auto d = args->value("frames")) {
    std::error_code ec;
    if (std::filesystem::exists(*d, ec) && !std::filesystem::is_directory(*d, ec))
      return failUsage(kCommand, core::Status::invalidArgument("--frames " + *d + ": exists and is not a folder"));
#ifndef FIGURINE_HAVE_ENGINE
    return failUsage(kCommand, core::Status::unsupported("--frames " + *d + ": this build has no renderer (FIGURINE_BUILD_ENGINE=OFF)"));
#endif
  }
  for (const char* o : {"out", "report"}) {
    if (auto p = args->value(o)) {
      if (core::Status s = core::checkOutputPath(*p); !s) return failUsage(kCommand, s.withContext(std::string("--") + o));
    }
  }
  const bool quiet = args->has("quiet");

  AnimateRequest rq;
  rq.figurine = args->positional()[0];
  rq.clip = *args->value("clip");
  rq.seconds = static_cast<float>(**seconds);
  rq.fps = static_cast<float>(fps->value_or(30.0));
  rq.edge_cm = static_cast<float>(edge->value_or(3.0));
  rq.threads = static_cast<int>(threads->value_or(2));
  rq.layers = !args->has("no-layers");
  for (const std::string& s : args->values("garment")) {
    auto r = resolveGarment(s);
    if (!r) return failUsage(kCommand, r.status());
    rq.garments.push_back(std::move(*r));
  }
  ProgressBar bar("frames");
  if (!quiet) {
    rq.progress = [&bar](const std::string& stage, int done, int total) { bar.update(stage, done, total); };
  }
  auto an = simulateAnimation(rq);
  if (!an) {
    bar.interrupt();
    if (isInputError(an.status())) return failUsage(kCommand, an.status());
    std::fprintf(stderr, "figurine %s: %s\n", kCommand, an.status().message().c_str());
    return 1;
  }
  double render_ms = 0.0;
#ifdef FIGURINE_HAVE_ENGINE
  if (auto d = args->value("frames")) {
    if (!quiet) fro.progress = [&bar](int done, int total) { bar.update("render frames", done, total); };
    auto r = renderAnimationFrames(*an, *d, fro);
    if (!r) {
      bar.interrupt();
      std::fprintf(stderr, "figurine %s: %s\n", kCommand, r.status().message().c_str());
      return 1;
    }
    render_ms = r->total();
  }
#endif
  if (auto o = args->value("out")) {
    const core::Status s = writeAnimatedGltf(*an, *o);
    if (!s) {
      std::fprintf(stderr, "figurine %s: %s\n", kCommand, s.message().c_str());
      return 1;
    }
  }
  if (auto rep = args->value("report")) {
    const core::Status s = core::writeFileAtomic(*rep, animationReportJson(*an, render_ms));
    if (!s) {
      std::fprintf(stderr, "figurine %s: %s\n", kCommand, s.message().c_str());
      return 1;
    }
  }
  if (!quiet) {
    std::fprintf(stderr, "%s: %d frames at %.0f fps%s; per frame: sampling %.3f ms, skinning %.3f ms, collider %.3f ms, cloth %.2f ms",
                 an->clip_name.c_str(), an->frames, static_cast<double>(an->fps), an->blended_in ? " (blended in from rest)" : "",
                 an->sampling.mean_ms, an->skinning_cpu.mean_ms, an->collider.mean_ms, an->cloth.mean_ms);
    if (args->has("frames")) std::fprintf(stderr, ", render %.1f ms", render_ms);
    std::fprintf(stderr, "\n");
    for (const GarmentMotionFigures& f : an->figures)
      std::fprintf(stderr, "%s:%s: max penetration %.1f mm (skin offset %.1f), %d vertex-frames deeper, %d tunnelled, max stretch %.3f%s\n",
                   f.garment.c_str(), f.size.c_str(), static_cast<double>(f.max_penetration_mm),
                   static_cast<double>(f.skin_offset_mm), f.penetrating_vertex_frames, f.tunnelled_vertex_frames,
                   static_cast<double>(f.max_edge_ratio), f.exploded ? ", EXPLODED" : "");
  }
  return 0;
}

}  // namespace figurine::app
