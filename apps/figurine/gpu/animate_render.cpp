// Rendering the frames of a simulated animation offscreen. See animate_render.hpp.
#include "../animate_render.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>

#include <glm/geometric.hpp>

#include "core/mesh.hpp"
#include "engine/camera.hpp"
#include "engine/image.hpp"
#include "engine/renderer.hpp"

namespace figurine::app {

using core::Status;

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// The welded garment mesh (as writeDressedGltf builds it) at `particles` positions.
core::Mesh weldedMesh(const garment::DrapedGarment& g, const std::vector<std::uint32_t>& order,
                      std::span<const glm::vec3> particles) {
  std::vector<std::int64_t> remap(g.positions_m.size(), -1);
  for (std::size_t o = 0; o < order.size(); ++o) remap[order[o]] = static_cast<std::int64_t>(o);
  core::Mesh m;
  m.positions.reserve(order.size());
  for (std::uint32_t r : order) m.positions.push_back(particles[r]);
  for (std::size_t t = 0; t + 2 < g.mesh.triangles.size(); t += 3) {
    const auto a = static_cast<std::uint32_t>(remap[g.weld[g.mesh.triangles[t]]]);
    const auto b = static_cast<std::uint32_t>(remap[g.weld[g.mesh.triangles[t + 1]]]);
    const auto c = static_cast<std::uint32_t>(remap[g.weld[g.mesh.triangles[t + 2]]]);
    if (a != b && b != c && a != c) m.indices.insert(m.indices.end(), {a, b, c});
  }
  core::computeVertexNormals(m);
  return m;
}

// The renderer with the body (skinned on the GPU) and one mesh per garment at frame 0, and the
// frame's camera, lights and ground framing `box`.
struct AnimScene {
  std::unique_ptr<engine::Renderer> renderer;
  engine::MeshHandle body;
  std::vector<std::vector<std::uint32_t>> orders;  // per garment: weldedOutputParticles
  std::vector<engine::MeshHandle> garments;
  engine::FrameDesc frame;
};

core::Result<AnimScene> setUpScene(const AnimatedFigurine& an, const FrameRenderOptions& opt, const engine::Bounds& box) {
  const auto view = engine::parseView(opt.view);
  if (!view) return Status::invalidArgument("--view " + opt.view + ": not one of front, side, back, three-quarter");
  if (opt.msaa_samples != 1 && opt.msaa_samples != 4)
    return Status::invalidArgument("msaa_samples = " + std::to_string(opt.msaa_samples) + " must be 1 or 4");
  AnimScene sc;
  engine::RendererDesc rd;
  rd.width = opt.width;
  rd.height = opt.height;
  rd.msaa_samples = opt.msaa_samples;
  rd.device_name = opt.device;
  FIG_ASSIGN_OR_RETURN(sc.renderer, engine::Renderer::create(rd));
  const core::Mesh& bm = an.pool.mesh;
  const avatar::PoolMember& member = an.pool.members[static_cast<std::size_t>(an.pool.base_member)];
  engine::MeshDesc body;
  body.positions = member.positions;
  body.normals = member.normals;
  body.uvs = bm.uvs;
  body.joints = bm.joints;
  body.weights = bm.weights;
  body.indices = bm.indices;
  body.joint_count = static_cast<int>(an.pool.skeleton.bones.size());
  body.material.base_color = {0.80f, 0.62f, 0.52f, 1.0f};
  body.material.roughness = 0.6f;
  body.material.shading = engine::ShadingModel::kSkin;
  FIG_ASSIGN_OR_RETURN(sc.body, sc.renderer->createMesh(body));

  const float aspect = static_cast<float>(opt.width) / static_cast<float>(opt.height);
  engine::OrbitCamera cam;
  cam.setView(*view);
  cam.frame(box, aspect);
  engine::FrameDesc& f = sc.frame;
  const float radius = std::max(0.5f * glm::length(box.size()), 0.05f);
  f.ground_height_m = box.min.y;
  f.ground_center = box.center();
  f.ground_radius_m = std::max(2.5f, 3.0f * radius);
  f.view = cam.view();
  f.projection = cam.projection(aspect, std::max(0.01f, cam.distance_m - 2.0f * radius) * 0.5f,
                                cam.distance_m + 2.0f * f.ground_radius_m + 2.0f * radius);
  f.eye = cam.eye();
  f.shadow_center = box.center();
  f.shadow_radius_m = radius * 1.6f;
  f.lines = false;

  static const glm::vec4 kFabric[] = {{0.30f, 0.42f, 0.70f, 1.0f}, {0.62f, 0.20f, 0.22f, 1.0f},
                                      {0.25f, 0.55f, 0.35f, 1.0f}, {0.70f, 0.62f, 0.30f, 1.0f}};
  // One mesh per garment, created at the first frame and updated in place afterwards.
  for (std::size_t g = 0; g < an.draped.size(); ++g) {
    sc.orders.push_back(weldedOutputParticles(an.draped[g]));
    const core::Mesh m = weldedMesh(an.draped[g], sc.orders[g], an.garment_frames[g][0]);
    engine::MeshDesc gd;
    gd.positions = m.positions;
    gd.normals = m.normals;
    gd.indices = m.indices;
    gd.material.base_color = kFabric[g % 4];
    gd.material.roughness = 0.9f;
    gd.material.double_sided = true;
    gd.material.shading = engine::ShadingModel::kFabric;
    FIG_ASSIGN_OR_RETURN(const engine::MeshHandle h, sc.renderer->createMesh(gd));
    sc.garments.push_back(h);
  }
  return sc;
}

// Frame k's garment meshes into the renderer (waits for a frame in flight) and its draw list.
Status updateFrame(AnimScene& sc, const AnimatedFigurine& an, int k, std::vector<engine::DrawItem>& draws) {
  draws.clear();
  engine::DrawItem bd;
  bd.mesh = sc.body;
  bd.joint_matrices = an.skinning[static_cast<std::size_t>(k)];
  draws.push_back(bd);
  for (std::size_t g = 0; g < an.draped.size(); ++g) {
    if (k > 0) {
      const core::Mesh m = weldedMesh(an.draped[g], sc.orders[g], an.garment_frames[g][static_cast<std::size_t>(k)]);
      engine::MeshUpdate up;
      up.positions = m.positions;
      up.normals = m.normals;
      FIG_RETURN_IF_ERROR(sc.renderer->updateMesh(sc.garments[g], up));
    }
    engine::DrawItem di;
    di.mesh = sc.garments[g];
    draws.push_back(di);
  }
  return Status::ok();
}

}  // namespace

core::Result<FrameRenderTimes> renderAnimationFrames(const AnimatedFigurine& an, const std::filesystem::path& dir,
                                                     const FrameRenderOptions& opt) {
  engine::Bounds box;
  box.add(an.body_min);
  box.add(an.body_max);
  FIG_ASSIGN_OR_RETURN(AnimScene sc, setUpScene(an, opt, box));
  if (opt.write_png) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return Status::ioError(dir.string() + ": cannot create the frames folder: " + ec.message());
  }
  FrameRenderTimes times;
  std::vector<engine::DrawItem> draws;
  for (int k = 0; k < an.frames; ++k) {
    auto t0 = Clock::now();
    FIG_RETURN_IF_ERROR(updateFrame(sc, an, k, draws));
    FIG_RETURN_IF_ERROR(sc.renderer->drawFrame(sc.frame, draws));
    times.draw_ms += msSince(t0);
    t0 = Clock::now();
    FIG_ASSIGN_OR_RETURN(const engine::Rgba8Image img, sc.renderer->readback());
    times.readback_ms += msSince(t0);
    if (opt.write_png) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", k);
      FIG_RETURN_IF_ERROR(engine::writePng(img, dir / name));
    }
    if (opt.progress) opt.progress(k + 1, an.frames);
  }
  times.draw_ms /= an.frames;
  times.readback_ms /= an.frames;
  return times;
}

core::Result<PipelinedAnimation> simulateAndRender(const AnimateRequest& request, const FrameRenderOptions& opt) {
  AnimateRequest rq = request;
  std::optional<AnimScene> scene;
  std::vector<engine::DrawItem> draws;
  PipelinedTimes times;
  Clock::time_point last{};
  int timed = 0;
  rq.on_frame = [&](int k, const AnimatedFigurine& an) -> Status {
    if (k == 0) {
      engine::Bounds box;
      glm::vec3 lo(1e30f), hi(-1e30f);
      for (const glm::vec3& p : an.rest_body.positions_m) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      box.add(lo - glm::vec3(0.5f, 0.0f, 0.5f));
      box.add(hi + glm::vec3(0.5f));  // up too: raised arms
      FIG_ASSIGN_OR_RETURN(AnimScene sc, setUpScene(an, opt, box));
      scene.emplace(std::move(sc));
    }
    auto t0 = Clock::now();
    FIG_RETURN_IF_ERROR(updateFrame(*scene, an, k, draws));  // waits for frame k - 1
    auto t1 = Clock::now();
    engine::FrameDesc f = scene->frame;
    f.readback = false;
    FIG_RETURN_IF_ERROR(scene->renderer->submitFrame(f, draws));
    auto t2 = Clock::now();
    if (k > 0) {
      const double period = std::chrono::duration<double, std::milli>(t2 - last).count() - an.last_instrument_ms;
      times.frame_ms += period;
      times.max_frame_ms = std::max(times.max_frame_ms, period);
      times.wait_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
      times.submit_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
      ++timed;
    }
    last = t2;
    return Status::ok();
  };
  auto an = simulateAnimation(rq);
  if (!an) return an.status();
  if (scene) FIG_RETURN_IF_ERROR(scene->renderer->finishFrame());
  if (timed > 0) {
    times.frame_ms /= timed;
    times.wait_ms /= timed;
    times.submit_ms /= timed;
  }
  return PipelinedAnimation{std::move(*an), times};
}

}  // namespace figurine::app
