// figurine view: an interactive window (GLFW + Vulkan swapchain) around a glTF file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "../args.hpp"
#include "../commands.hpp"
#include "engine/window.hpp"
#include "render_options.hpp"
#include "scene.hpp"

namespace figurine::app {
namespace {

constexpr const char* kUsage =
    "usage: figurine view FILE.glb [--view front|side|back|three-quarter] [--wireframe] [--planes]\n"
    "                     [--morph NAME=WEIGHT]... [--width W] [--height H] [--device NAME]\n"
    "                     [--msaa 1|4] [--no-ground] [--no-vsync] [--screenshot FILE.png] [--quit-after-frames N]\n"
    "                     [--clip NAME|FILE.bvh|FILE.glb[#ANIM] [--time S] [--in-place]]\n"
    "                     [--skinning auto|device|host]\n"
    "\n"
    "--clip plays a clip from --time S on (as in `figurine render --help`), skinned on the GPU; the\n"
    "camera follows the figurine's root motion. Space pauses and resumes.\n"
    "Mouse: left drag orbits, right/middle drag pans, wheel zooms.\n"
    "Keys: 1 front, 2 side, 3 back, 4 three-quarter, F frame, W wireframe, P planes, G ground,\n"
    "      C screenshot (to --screenshot FILE or figurine_view_N.png), Q / Esc quit.\n"
    "--quit-after-frames N renders N frames, writes --screenshot (if given) and exits (for tests;\n"
    "runs under xvfb-run -a -s \"-screen 0 1280x720x24\").\n";

}  // namespace

int cmdView(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = "view";
  spec.value_options = {"view", "width", "height", "device", "screenshot", "quit-after-frames", "msaa", "skinning", "clip", "time"};
  spec.multi_options = {"morph"};
  spec.flags = {"wireframe", "planes", "no-ground", "no-vsync", "help", "in-place"};
  spec.max_positional = 1;
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, [] { std::fputs(kUsage, stdout); }, exit_code);
  if (!args) return exit_code;
  engine::applyMallocTuning();
  auto job = parseRenderJob(*args, "view");
  if (!job) return failUsage("view", job.status());
  auto quit_after = args->integer("quit-after-frames", 1, 1000000);
  if (!quit_after) return failUsage("view", quit_after.status());
  auto scene = Scene::load(job->scene);
  if (!scene) return failUsage("view", scene.status());
  for (const std::string& w : scene->warnings()) std::fprintf(stderr, "figurine view: note: %s\n", w.c_str());

  engine::Window::Desc wd;
  wd.title = "figurine view - " + job->scene.figurines[0].file.filename().string();
  wd.width = job->width;
  wd.height = job->height;
  auto window = engine::Window::create(wd);
  if (!window) {
    std::fprintf(stderr, "figurine view: %s\n", window.status().message().c_str());
    return 1;
  }
  engine::RendererDesc desc;
  desc.device_name = job->device;
  desc.msaa_samples = job->msaa;
  desc.skinning = job->skinning;
  desc.vsync = !args->has("no-vsync");
  const char* val = std::getenv("FIGURINE_VK_VALIDATION");
  desc.validation = val && *val && std::string(val) != "0";
  auto renderer = engine::Renderer::create(desc, window->get());
  if (!renderer) {
    if (renderer.status().code() == core::StatusCode::kNotFound) return failUsage("view", renderer.status());
    std::fprintf(stderr, "figurine view: %s\n", renderer.status().message().c_str());
    return 1;
  }
  engine::Renderer& r = **renderer;
  engine::Window& win = **window;
  if (auto s = scene->upload(r); !s) {
    std::fprintf(stderr, "figurine view: %s\n", s.message().c_str());
    return 1;
  }

  glm::ivec2 ext = r.extent();
  float aspect = static_cast<float>(ext.x) / static_cast<float>(std::max(ext.y, 1));
  engine::OrbitCamera cam = scene->camera(aspect);
  bool wireframe = job->scene.wireframe;
  bool ground = job->scene.ground;
  long frames = 0;
  int shots = 0;
  auto t0 = std::chrono::steady_clock::now();
  long fps_frames = 0;
  // Clip playback: wall-clock time, or 1/30 s per frame with --quit-after-frames (reproducible).
  const bool animated = scene->animated();
  bool paused = false;
  double clip_s = 0.0;
  auto last_tick = std::chrono::steady_clock::now();
  glm::vec3 followed = scene->bounds().center();
  while (!win.shouldClose()) {
    const engine::WindowInput in = win.pollEvents();
    bool screenshot = false;
    const auto now = std::chrono::steady_clock::now();
    if (animated && !paused) {
      if (frames > 0) clip_s += *quit_after ? 1.0 / 30.0 : std::chrono::duration<double>(now - last_tick).count();
      if (auto s = scene->pose(static_cast<float>(clip_s)); !s) {
        std::fprintf(stderr, "figurine view: %s\n", s.message().c_str());
        return 1;
      }
      // Follow the root motion on the floor plane.
      const glm::vec3 c = scene->bounds().center();
      cam.target += glm::vec3(c.x - followed.x, 0.0f, c.z - followed.z);
      followed = c;
    }
    last_tick = now;
    for (int key : in.keys) {
      switch (key) {
        case ' ': paused = !paused; break;
        case '1': cam.setView(engine::View::kFront); cam.frame(scene->bounds(), aspect); break;
        case '2': cam.setView(engine::View::kSide); cam.frame(scene->bounds(), aspect); break;
        case '3': cam.setView(engine::View::kBack); cam.frame(scene->bounds(), aspect); break;
        case '4': cam.setView(engine::View::kThreeQuarter); cam.frame(scene->bounds(), aspect); break;
        case 'F': cam.frame(scene->bounds(), aspect); break;
        case 'W': wireframe = !wireframe; break;
        case 'G': ground = !ground; break;
        case 'P':
          scene->spec().planes = !scene->spec().planes;
          if (auto s = scene->upload(r); !s) std::fprintf(stderr, "figurine view: %s\n", s.message().c_str());
          break;
        case 'C': screenshot = true; break;
        case 'Q':
        case 27: win.requestClose(); break;
        default: break;
      }
    }
    cam.yaw_deg -= static_cast<float>(in.drag_dx) * 0.3f;
    cam.pitch_deg = std::clamp(cam.pitch_deg + static_cast<float>(in.drag_dy) * 0.3f, -85.0f, 85.0f);
    cam.distance_m = std::clamp(cam.distance_m * std::pow(0.9f, static_cast<float>(in.scroll)), 0.1f, 100.0f);
    if (in.pan_dx != 0 || in.pan_dy != 0) {
      const glm::vec3 fwd = glm::normalize(cam.target - cam.eye());
      const glm::vec3 right = glm::normalize(glm::cross(fwd, glm::vec3(0, 1, 0)));
      const glm::vec3 up = glm::cross(right, fwd);
      const float k = cam.distance_m * 0.0015f;
      cam.target += (-right * static_cast<float>(in.pan_dx) + up * static_cast<float>(in.pan_dy)) * k;
    }
    int fw = 0, fh = 0;
    win.framebufferSize(fw, fh);
    if (fw == 0 || fh == 0) {
      win.waitEvents();
      continue;
    }
    aspect = static_cast<float>(fw) / static_cast<float>(fh);
    const bool last = *quit_after && frames + 1 >= **quit_after;
    engine::FrameDesc frame = scene->frame(cam, aspect);
    frame.ground = ground;
    frame.readback = screenshot || (last && !job->out.empty());
    const auto draws = scene->draws(wireframe);
    if (auto s = r.drawFrame(frame, draws); !s) {
      std::fprintf(stderr, "figurine view: %s\n", s.message().c_str());
      return 1;
    }
    ++frames;
    ++fps_frames;
    if (frame.readback) {
      std::filesystem::path path = job->out;
      if (path.empty() || (screenshot && !last && shots > 0)) {
        path = "figurine_view_" + std::to_string(shots) + ".png";
      }
      ++shots;
      auto img = r.readback();
      const core::Status s = img ? engine::writePng(*img, path) : img.status();
      if (!s) {
        std::fprintf(stderr, "figurine view: %s\n", s.message().c_str());
        return 1;
      }
      std::printf("wrote %s (%d x %d)\n", path.string().c_str(), img->width, img->height);
    }
    if (last) break;
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt > 1.0) {
      char title[256];
      std::snprintf(title, sizeof title, "%s - %.1f fps", wd.title.c_str(), fps_frames / dt);
      win.setTitle(title);
      t0 = std::chrono::steady_clock::now();
      fps_frames = 0;
    }
  }
  for (const std::string& m : r.validationMessages()) std::fprintf(stderr, "figurine view: validation: %s\n", m.c_str());
  return 0;
}

}  // namespace figurine::app
