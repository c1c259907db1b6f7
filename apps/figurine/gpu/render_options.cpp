#include "render_options.hpp"

#include <cmath>
#include <cstdio>
#include <system_error>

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
  if (auto d = args.value("device")) job.device = *d;
  if (auto m = args.value("msaa")) {
    if (*m != "1" && *m != "4") return Status::invalidArgument("--msaa " + *m + ": must be 1 or 4");
    job.msaa = *m == "1" ? 1 : 4;
  }
  const auto out = args.value(render ? "out" : "screenshot");
  if (render && !out) return Status::invalidArgument("missing --out IMAGE.png");
  if (out) {
    job.out = *out;
    std::string ext = job.out.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string flag = render ? "--out " : "--screenshot ";
    if (ext != ".png") return Status::invalidArgument(flag + *out + ": must end in .png");
    const std::filesystem::path dir = job.out.has_parent_path() ? job.out.parent_path() : ".";
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      return Status::notFound(flag + *out + ": folder " + dir.string() + " does not exist");
    }
  }
  return job;
}

std::filesystem::path frameFileName(const std::filesystem::path& out, int index) {
  char num[16];
  std::snprintf(num, sizeof num, "_%04d", index);
  return out.parent_path() / (out.stem().string() + num + out.extension().string());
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
  for (int i = 0; i < job.frames; ++i) {
    FIG_RETURN_IF_ERROR(scene.pose(static_cast<float>(i) / job.fps));
    if (i == 0 || scene.spec().cpu_skinning) FIG_RETURN_IF_ERROR(scene.upload(renderer));
    const std::vector<engine::DrawItem> draws = scene.draws(scene.spec().wireframe);
    FIG_RETURN_IF_ERROR(renderer.drawFrame(frame, draws));
    FIG_ASSIGN_OR_RETURN(engine::Rgba8Image img, renderer.readback());
    FIG_RETURN_IF_ERROR(sink(i, img));
  }
  return Status::ok();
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
