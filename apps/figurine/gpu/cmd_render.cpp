// figurine render: a glTF file or a scene file to PNG, offscreen (no window system needed).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "../args.hpp"
#include "../commands.hpp"
#include "render_options.hpp"
#include "scene.hpp"

namespace figurine::app {
namespace {

constexpr const char* kUsage =
    "usage: figurine render FILE.glb --out IMAGE.png [--view front|side|back|three-quarter]\n"
    "                       [--turntable N] [--width W] [--height H] [--wireframe] [--planes]\n"
    "                       [--morph NAME=WEIGHT]... [--device NAME] [--msaa 1|4] [--no-ground]\n"
    "                       [--clip NAME|FILE.bvh|FILE.glb[#ANIM] [--time S] [--in-place]]\n"
    "                       [--frames N [--fps F] [--frames-in-flight 1|2]] [--cpu-skinning]\n"
    "                       [--skinning auto|device|host] [--depth-out DEPTH.png]\n"
    "       figurine render --scene SCENE.json --out IMAGE.png [--width W] [--height H] [--device NAME]\n"
    "                       [--frames N [--fps F] [--frames-in-flight 1|2]] [--cpu-skinning]\n"
    "                       [--skinning auto|device|host] [--depth-out DEPTH.png]\n"
    "\n"
    "Renders offscreen (Vulkan; lavapipe when there is no GPU) and writes a PNG.\n"
    "  --view V         named camera view (default front); the figurine is framed automatically\n"
    "  --turntable N    one contact sheet with N views around the figurine (each W x H)\n"
    "  --width/--height image (or cell) size in pixels, 16-8192 (default 1280 x 720;\n"
    "                   turntable cells 400 x 600)\n"
    "  --wireframe      overlay the triangle edges\n"
    "  --planes         draw the rings of the cutting planes carried in the file's extras\n"
    "  --morph N=W      set morph target N to weight W (repeatable)\n"
    "  --device NAME    use the Vulkan device whose name contains NAME\n"
    "  --msaa 1|4       samples per pixel (default 4; 1 is ~3x cheaper on lavapipe)\n"
    "  --skinning K     where skinned and morphed meshes are deformed: auto (default: on the\n"
    "                   host when the device is a CPU rasteriser such as lavapipe, else on the\n"
    "                   GPU), device (vertex shaders) or host\n"
    "  --no-ground      no ground plane and shadow\n"
    "  --clip C         pose the figurine with a clip, skinned on the GPU: C is an animation in\n"
    "                   FILE itself, a generated clip (idle, walk, turn, arms_raised), a BVH file\n"
    "                   (CMU names, retargeted onto FILE's skeleton) or a .glb/.gltf file (its\n"
    "                   first animation, or FILE.glb#ANIM); it must fit FILE's skin joints\n"
    "  --time S         clip time in seconds, 0-1e6 (default 0; looping clips wrap)\n"
    "  --in-place       keep the root over its rest position (no root motion on the floor)\n"
    "  --frames N       write N frames, 1-10000, at clip times S + i/F: --out dir/walk.png gives\n"
    "                   dir/walk_0000.png, dir/walk_0001.png, ... (the camera frames all of them)\n"
    "  --fps F          frame rate of --frames, 0.01-1000 (default 30)\n"
    "  --frames-in-flight K  frames of --frames rendering at once: 2 (default) renders the next\n"
    "                   frame while one is written (twice the device memory), 1 one at a time;\n"
    "                   the images are the same (--cpu-skinning renders one at a time)\n"
    "  --cpu-skinning   skin on the CPU (LBS reference) and draw static meshes\n"
    "  --depth-out D    also write the depth buffer as an 8-bit greyscale PNG (W x H, sample 0 of\n"
    "                   each pixel): z = linear view distance along the camera axis, grey\n"
    "                   round(254 (z - near) / (far - near)) with near/far the smallest/largest z\n"
    "                   drawn (printed on stdout), so 0 = nearest (black); 255 = nothing drawn.\n"
    "                   Not with --turntable or --frames\n"
    "  --no-malloc-tuning  keep glibc malloc defaults (for benchmarking the lavapipe malloc fix)\n"
    "Environment: FIGURINE_VK_VALIDATION=1 enables the Khronos validation layer.\n";

}  // namespace

int cmdRender(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = "render";
  spec.value_options = {"out", "view", "turntable", "width", "height", "scene", "device", "msaa", "skinning",
                        "clip", "time", "frames", "fps", "depth-out", "frames-in-flight"};
  spec.multi_options = {"morph"};
  spec.flags = {"wireframe", "planes", "no-ground", "help", "no-malloc-tuning", "in-place", "cpu-skinning"};
  spec.max_positional = 1;
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, [] { std::fputs(kUsage, stdout); }, exit_code);
  if (!args) return exit_code;
  if (!args->has("no-malloc-tuning")) engine::applyMallocTuning();

  auto job = parseRenderJob(*args, "render");
  if (!job) return failUsage("render", job.status());
  auto scene = Scene::load(job->scene);
  if (!scene) return failUsage("render", scene.status());
  if (job->scene.planes && scene->ringCount() == 0) {
    return failUsage("render", core::Status::invalidArgument(
                                   "--planes: " + job->scene.figurines[0].file.string() +
                                   " carries no cutting planes or rings (extras figurine_planes / "
                                   "figurine_rings) and the scene gives none"));
  }
  for (const std::string& w : scene->warnings()) std::fprintf(stderr, "figurine render: note: %s\n", w.c_str());

  engine::RendererDesc desc;
  desc.width = job->width;
  desc.height = job->height;
  desc.device_name = job->device;
  desc.msaa_samples = job->msaa;
  desc.skinning = job->skinning;
  if (job->frames > 0) desc.frames_in_flight = sequenceFramesInFlight(*job);
  const char* val = std::getenv("FIGURINE_VK_VALIDATION");
  desc.validation = val && *val && std::string(val) != "0";
  auto renderer = engine::Renderer::create(desc);
  if (!renderer) {
    // A bad --device is bad input; a missing driver is a failure of the machine.
    if (renderer.status().code() == core::StatusCode::kNotFound) return failUsage("render", renderer.status());
    std::fprintf(stderr, "figurine render: %s\n", renderer.status().message().c_str());
    return 1;
  }
  // Content the renderer cannot take (too many joints, an undecodable texture) is bad input;
  // a device or I/O failure is a failure while running.
  auto fail = [](const core::Status& st) {
    const core::StatusCode code = st.code();
    if (code != core::StatusCode::kDeviceError && code != core::StatusCode::kIoError &&
        code != core::StatusCode::kInternal) {
      return failUsage("render", st);
    }
    std::fprintf(stderr, "figurine render: %s\n", st.message().c_str());
    return 1;
  };
  if (job->frames > 0) {
    int written = 0;
    glm::ivec2 size{0};
    const core::Status st = renderSequence(**renderer, *scene, *job, [&](int i, const engine::Rgba8Image& img) {
      size = {img.width, img.height};
      FIG_RETURN_IF_ERROR(engine::writePng(img, frameFileName(job->out, i)));
      ++written;
      return core::Status::ok();
    });
    if (!st) {
      // Frames already written stay (each is complete); say how far it got.
      if (written > 0) std::fprintf(stderr, "figurine render: after %d of %d frames: %s\n", written, job->frames, st.message().c_str());
      return written > 0 ? 1 : fail(st);
    }
    std::printf("wrote %s ... %s (%d frames at %g fps, %d x %d, %s)\n", frameFileName(job->out, 0).string().c_str(),
                frameFileName(job->out, job->frames - 1).filename().string().c_str(), job->frames,
                static_cast<double>(job->fps), size.x, size.y, (*renderer)->device().name.c_str());
    return 0;
  }
  if (!job->depth_out.empty()) {
    auto both = renderImageWithDepth(**renderer, *scene, *job);
    if (!both) return fail(both.status());
    auto gray = depthToGray(both->depth, both->projection);
    if (!gray) return fail(gray.status());
    if (desc.validation) {
      for (const std::string& m : (*renderer)->validationMessages()) {
        std::fprintf(stderr, "figurine render: validation: %s\n", m.c_str());
      }
    }
    // Depth first, then the image; a failed image write removes the depth file, so a failure
    // leaves neither.
    if (const core::Status st = writeDepthPng(*gray, job->depth_out); !st) {
      std::fprintf(stderr, "figurine render: %s\n", st.message().c_str());
      return 1;
    }
    if (const core::Status st = engine::writePng(both->image, job->out); !st) {
      std::error_code ec;
      std::filesystem::remove(job->depth_out, ec);
      std::fprintf(stderr, "figurine render: %s\n", st.message().c_str());
      return 1;
    }
    std::printf("wrote %s (%d x %d, %s)\n", job->out.string().c_str(), both->image.width, both->image.height,
                (*renderer)->device().name.c_str());
    std::printf("wrote %s (depth, 8-bit grey: 0 = %.4f m ... 254 = %.4f m view distance, 255 = nothing drawn; "
                "%ld of %d pixels drawn)\n",
                job->depth_out.string().c_str(), gray->near_m, gray->far_m, gray->drawn, gray->width * gray->height);
    return 0;
  }
  auto image = renderImage(**renderer, *scene, *job);
  if (!image) return fail(image.status());
  if (desc.validation) {
    for (const std::string& m : (*renderer)->validationMessages()) {
      std::fprintf(stderr, "figurine render: validation: %s\n", m.c_str());
    }
  }
  const core::Status written = engine::writePng(*image, job->out);
  if (!written) {
    std::fprintf(stderr, "figurine render: %s\n", written.message().c_str());
    return 1;
  }
  std::printf("wrote %s (%d x %d, %s)\n", job->out.string().c_str(), image->width, image->height,
              (*renderer)->device().name.c_str());
  return 0;
}

}  // namespace figurine::app
