#include "render_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include <stb/stb_image_write.h>

#include "core/file_io.hpp"

namespace figurine::app {

using core::Result;
using core::Status;

Result<RenderJob> parseRenderJob(const Args& args, const std::string& command) {
  RenderJob job;
  const bool render = command == "render";
  const auto scene_file = args.value("scene");
  if (scene_file && !args.positional().empty()) {
    return Status::invalidArgument("give either FILE.glb or --scene SCENE.json, not both");
  }
  if (!scene_file && args.positional().empty()) {
    return Status::invalidArgument(render ? "missing FILE.glb (or --scene SCENE.json)" : "missing FILE.glb");
  }
  if (scene_file) {
    for (const char* opt : {"view", "turntable", "morph", "wireframe", "planes", "no-ground", "clip", "time", "in-place"}) {
      if (args.has(opt)) {
        return Status::invalidArgument(std::string("--") + opt + " cannot be combined with --scene (set it in the scene file)");
      }
    }
    FIG_ASSIGN_OR_RETURN(job.scene, parseSceneFile(*scene_file));
  } else {
    SceneFigurine fig;
    fig.file = args.positional()[0];
    for (const std::string& m : args.values("morph")) FIG_RETURN_IF_ERROR(parseMorphArg(m, fig.morph));
    job.scene.figurines.push_back(fig);
    if (auto v = args.value("view")) {
      auto view = engine::parseView(*v);
      if (!view) return Status::invalidArgument("--view " + *v + ": must be front, side, back or three-quarter");
      job.scene.camera.view = *view;
    }
    if (auto clip = args.value("clip")) {
      if (clip->empty()) return Status::invalidArgument("--clip: must name a clip or a .bvh / .glb file");
      SceneAnimation a;
      a.clip = *clip;
      FIG_ASSIGN_OR_RETURN(auto t, args.number("time", 0.0, 1e6));
      if (t) a.time_s = static_cast<float>(*t);
      a.in_place = args.has("in-place");
      job.scene.figurines[0].animation = a;
    } else {
      for (const char* opt : {"time", "in-place"}) {
        if (args.has(opt)) return Status::invalidArgument(std::string("--") + opt + " needs --clip NAME|FILE.bvh|FILE.glb");
      }
    }
    job.scene.wireframe = args.has("wireframe");
    job.scene.planes = args.has("planes");
    job.scene.ground = !args.has("no-ground");
  }
  FIG_ASSIGN_OR_RETURN(auto turntable, args.integer("turntable", 1, 64));
  job.turntable = turntable ? static_cast<int>(*turntable) : 0;
  if (job.turntable) {
    job.width = 400;
    job.height = 600;
  }
  if (job.scene.width) job.width = *job.scene.width;
  if (job.scene.height) job.height = *job.scene.height;
  FIG_ASSIGN_OR_RETURN(auto w, args.integer("width", 16, 8192));
  FIG_ASSIGN_OR_RETURN(auto h, args.integer("height", 16, 8192));
  if (w) job.width = static_cast<int>(*w);
  if (h) job.height = static_cast<int>(*h);
  if (job.turntable) {
    const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(job.turntable))));
    const int rows = (job.turntable + cols - 1) / cols;
    if (static_cast<long>(cols) * job.width > 16384 || static_cast<long>(rows) * job.height > 16384) {
      return Status::outOfRange("--turntable " + std::to_string(job.turntable) + " at " + std::to_string(job.width) +
                                " x " + std::to_string(job.height) + " per view: the sheet would exceed 16384 pixels per side");
    }
  }
  job.scene.cpu_skinning = args.has("cpu-skinning");
  FIG_ASSIGN_OR_RETURN(auto frames, args.integer("frames", 1, 10000));
  FIG_ASSIGN_OR_RETURN(auto fps, args.number("fps", 0.01, 1000.0));
  if (fps && !frames) return Status::invalidArgument("--fps needs --frames N");
  if (frames) {
    bool animated = false;
    for (const SceneFigurine& f : job.scene.figurines) animated = animated || f.animation.has_value();
    if (!animated) {
      return Status::invalidArgument("--frames " + std::to_string(*frames) +
                                     ": nothing moves (give --clip, or an animation in the scene file)");
    }
    if (job.turntable) return Status::invalidArgument("--frames cannot be combined with --turntable");
    if (job.scene.planes) return Status::invalidArgument("--frames cannot be combined with --planes (rings are measured on one pose)");
    job.frames = static_cast<int>(*frames);
    if (fps) job.fps = static_cast<float>(*fps);
  }
  FIG_ASSIGN_OR_RETURN(auto in_flight, args.integer("frames-in-flight", 1, 2));
  if (in_flight) {
    if (!frames) return Status::invalidArgument("--frames-in-flight needs --frames N");
    job.frames_in_flight = static_cast<int>(*in_flight);
  }
  if (auto d = args.value("device")) job.device = *d;
  if (auto m = args.value("msaa")) {
    if (*m != "1" && *m != "4") return Status::invalidArgument("--msaa " + *m + ": must be 1 or 4");
    job.msaa = *m == "1" ? 1 : 4;
  }
  if (auto k = args.value("skinning")) {
    if (*k == "auto") {
      job.skinning = engine::SkinningMode::kAuto;
    } else if (*k == "device") {
      job.skinning = engine::SkinningMode::kDevice;
    } else if (*k == "host") {
      job.skinning = engine::SkinningMode::kHost;
    } else {
      return Status::invalidArgument("--skinning " + *k + ": must be auto, device or host");
    }
  }
  // A writable PNG path.
  auto checkPng = [](const std::string& flag, const std::string& value) -> Status {
    const std::filesystem::path path = value;
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".png") return Status::invalidArgument(flag + value + ": must end in .png");
    // A missing folder, a name too long, a folder in the way or no permission: fail before
    // rendering (the message reads "--out PATH: folder DIR does not exist").
    if (Status s = core::checkOutputPath(path); !s) return Status(s.code(), flag + s.message());
    return Status::ok();
  };
  const auto out = args.value(render ? "out" : "screenshot");
  if (render && !out) return Status::invalidArgument("missing --out IMAGE.png");
  if (out) {
    FIG_RETURN_IF_ERROR(checkPng(render ? "--out " : "--screenshot ", *out));
    job.out = *out;
  }
  if (auto depth = args.value("depth-out")) {
    if (job.turntable) {
      return Status::invalidArgument("--depth-out cannot be combined with --turntable (one depth image per render)");
    }
    if (job.frames) {
      return Status::invalidArgument("--depth-out cannot be combined with --frames (one depth image per render)");
    }
    FIG_RETURN_IF_ERROR(checkPng("--depth-out ", *depth));
    job.depth_out = *depth;
    std::error_code e1, e2;
    const std::filesystem::path c1 = std::filesystem::weakly_canonical(job.depth_out, e1);
    const std::filesystem::path c2 = std::filesystem::weakly_canonical(job.out, e2);
    if ((!e1 && !e2 && c1 == c2) || job.depth_out.lexically_normal() == job.out.lexically_normal()) {
      return Status::invalidArgument("--depth-out " + *depth + ": must differ from --out " + job.out.string());
    }
  }
  return job;
}

std::filesystem::path frameFileName(const std::filesystem::path& out, int index) {
  char num[16];
  std::snprintf(num, sizeof num, "_%04d", index);
  return out.parent_path() / (out.stem().string() + num + out.extension().string());
}

int sequenceFramesInFlight(const RenderJob& job) {
  return job.frames > 1 && !job.scene.cpu_skinning ? job.frames_in_flight : 1;
}

Status renderSequence(engine::Renderer& renderer, Scene& scene, const RenderJob& job,
                      const std::function<Status(int, const engine::Rgba8Image&)>& sink) {
  FIG_RETURN_IF_ERROR(renderer.resize(job.width, job.height));
  // One camera for the whole sequence: frame the union of every pose.
  engine::Bounds all;
  for (int i = 0; i < job.frames; ++i) {
    FIG_RETURN_IF_ERROR(scene.pose(static_cast<float>(i) / job.fps));
    all.add(scene.bounds());
  }
  scene.setFraming(all);
  const float aspect = static_cast<float>(job.width) / static_cast<float>(job.height);
  const engine::OrbitCamera cam = scene.camera(aspect);
  const engine::FrameDesc frame = scene.frame(cam, aspect);
  // Frame i is posed and submitted, then frame i - 1 (still rendering with two in flight) is
  // finished and handed to the sink: its PNG is written while frame i renders. With one in
  // flight submitting finishes the previous frame, so each frame is finished right after it is
  // submitted. CPU skinning updates the meshes each frame, which finishes every frame in flight,
  // so it renders one at a time. The renderer must have been created with
  // RendererDesc::frames_in_flight = sequenceFramesInFlight(job) (cmd_render).
  const bool stream = sequenceFramesInFlight(job) == 2;
  for (int i = 0; i < job.frames; ++i) {
    FIG_RETURN_IF_ERROR(scene.pose(static_cast<float>(i) / job.fps));
    if (i == 0 || scene.spec().cpu_skinning) FIG_RETURN_IF_ERROR(scene.upload(renderer));
    const std::vector<engine::DrawItem> draws = scene.draws(scene.spec().wireframe);
    FIG_RETURN_IF_ERROR(renderer.submitFrame(frame, draws));
    if (stream && i == 0) continue;
    FIG_ASSIGN_OR_RETURN(engine::Rgba8Image img, renderer.finishOldestFrame());
    FIG_RETURN_IF_ERROR(sink(stream ? i - 1 : i, img));
  }
  if (stream) {
    FIG_ASSIGN_OR_RETURN(engine::Rgba8Image img, renderer.finishOldestFrame());
    FIG_RETURN_IF_ERROR(sink(job.frames - 1, img));
  }
  return Status::ok();
}

Result<ImageWithDepth> renderImageWithDepth(engine::Renderer& renderer, Scene& scene, const RenderJob& job) {
  if (job.turntable) return Status::invalidArgument("--depth-out cannot be combined with --turntable");
  FIG_RETURN_IF_ERROR(renderer.resize(job.width, job.height));
  FIG_RETURN_IF_ERROR(scene.upload(renderer));
  const float aspect = static_cast<float>(job.width) / static_cast<float>(job.height);
  const std::vector<engine::DrawItem> draws = scene.draws(scene.spec().wireframe);
  const engine::OrbitCamera cam = scene.camera(aspect);
  engine::FrameDesc frame = scene.frame(cam, aspect);
  frame.readback_depth = true;
  FIG_RETURN_IF_ERROR(renderer.drawFrame(frame, draws));
  ImageWithDepth out;
  FIG_ASSIGN_OR_RETURN(out.image, renderer.readback());
  FIG_ASSIGN_OR_RETURN(out.depth, renderer.readbackDepth());
  out.projection = frame.projection;
  return out;
}

Result<DepthGray> depthToGray(const engine::DepthImage& depth, const glm::mat4& p) {
  if (depth.width <= 0 || depth.height <= 0 ||
      depth.depth.size() != static_cast<size_t>(depth.width) * static_cast<size_t>(depth.height)) {
    return Status::invalidArgument("depth image " + std::to_string(depth.width) + " x " +
                                   std::to_string(depth.height) + " has no or inconsistent values");
  }
  // A perspective projection in Vulkan clip space (glm column-major p[column][row]) has
  // clip.z = p[2][2] z_e + p[3][2] and clip.w = -z_e, so window depth d = clip.z / clip.w gives the
  // view distance z = -z_e = p[3][2] / (d + p[2][2]); for glm::perspectiveRH_ZO(fov, a, n, f) this
  // is z = n f / (f - d (f - n)) (engine/README.md, "Mesh lifetime and depth readback").
  if (p[2][3] != -1.0f || p[3][3] != 0.0f || !(p[3][2] < 0.0f)) {
    return Status::invalidArgument("depth: the camera projection is not a perspective (Vulkan depth 0..1) matrix");
  }
  const double a = p[2][2], b = p[3][2];
  DepthGray g;
  g.width = depth.width;
  g.height = depth.height;
  std::vector<double> z(depth.depth.size(), -1.0);
  double lo = std::numeric_limits<double>::max(), hi = 0.0;
  for (size_t i = 0; i < depth.depth.size(); ++i) {
    const double d = depth.depth[i];
    if (!(d >= 0.0 && d < 1.0)) continue;  // 1 = cleared (nothing drawn); NaN is treated alike
    const double zi = b / (d + a);
    if (!std::isfinite(zi) || zi <= 0.0) continue;
    z[i] = zi;
    lo = std::min(lo, zi);
    hi = std::max(hi, zi);
    ++g.drawn;
  }
  if (g.drawn == 0) lo = hi = 0.0;
  g.near_m = lo;
  g.far_m = hi;
  g.gray.resize(z.size());
  const double span = hi - lo;
  for (size_t i = 0; i < z.size(); ++i) {
    if (z[i] < 0.0) {
      g.gray[i] = 255;
    } else {
      const double t = span > 0.0 ? (z[i] - lo) / span : 0.0;
      g.gray[i] = static_cast<std::uint8_t>(std::clamp(std::lround(254.0 * t), 0L, 254L));
    }
  }
  return g;
}

Status writeDepthPng(const DepthGray& g, const std::filesystem::path& path) {
  if (g.width <= 0 || g.height <= 0 || g.gray.size() != static_cast<size_t>(g.width) * static_cast<size_t>(g.height)) {
    return Status::invalidArgument(path.string() + ": depth image has no or inconsistent pixels");
  }
  std::vector<std::uint8_t> bytes;
  const int ok = stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* sink = static_cast<std::vector<std::uint8_t>*>(ctx);
        const auto* q = static_cast<const std::uint8_t*>(data);
        sink->insert(sink->end(), q, q + size);
      },
      &bytes, g.width, g.height, 1, g.gray.data(), g.width);
  if (!ok) return Status::ioError(path.string() + ": PNG encoding failed");
  return core::writeFileAtomic(path, bytes);
}

Result<engine::Rgba8Image> renderImage(engine::Renderer& renderer, Scene& scene, const RenderJob& job) {
  FIG_RETURN_IF_ERROR(renderer.resize(job.width, job.height));
  FIG_RETURN_IF_ERROR(scene.upload(renderer));
  const float aspect = static_cast<float>(job.width) / static_cast<float>(job.height);
  const std::vector<engine::DrawItem> draws = scene.draws(scene.spec().wireframe);
  if (!job.turntable) {
    const engine::OrbitCamera cam = scene.camera(aspect);
    FIG_RETURN_IF_ERROR(renderer.drawFrame(scene.frame(cam, aspect), draws));
    return renderer.readback();
  }
  std::vector<engine::Rgba8Image> cells;
  engine::OrbitCamera cam = scene.camera(aspect);
  const float yaw0 = cam.yaw_deg;
  for (int i = 0; i < job.turntable; ++i) {
    cam.yaw_deg = yaw0 + 360.0f * static_cast<float>(i) / static_cast<float>(job.turntable);
    cam.frame(scene.bounds(), aspect);
    FIG_RETURN_IF_ERROR(renderer.drawFrame(scene.frame(cam, aspect), draws));
    FIG_ASSIGN_OR_RETURN(engine::Rgba8Image img, renderer.readback());
    cells.push_back(std::move(img));
  }
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(job.turntable))));
  return engine::contactSheet(cells, cols, 0xC8CCD2FFu);
}

}  // namespace figurine::app
