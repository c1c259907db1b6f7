// Rendering the frames of a simulated animation offscreen. See animate_render.hpp.
#include "../animate_render.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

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

}  // namespace

core::Result<FrameRenderTimes> renderAnimationFrames(const AnimatedFigurine& an, const std::filesystem::path& dir,
                                                     const FrameRenderOptions& opt) {
  const auto view = engine::parseView(opt.view);
  if (!view) return Status::invalidArgument("--view " + opt.view + ": not one of front, side, back, three-quarter");
  if (opt.msaa_samples != 1 && opt.msaa_samples != 4)
    return Status::invalidArgument("msaa_samples = " + std::to_string(opt.msaa_samples) + " must be 1 or 4");
  engine::RendererDesc rd;
  rd.width = opt.width;
  rd.height = opt.height;
  rd.msaa_samples = opt.msaa_samples;
  rd.device_name = opt.device;
  FIG_ASSIGN_OR_RETURN(std::unique_ptr<engine::Renderer> renderer, engine::Renderer::create(rd));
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
  FIG_ASSIGN_OR_RETURN(const engine::MeshHandle body_handle, renderer->createMesh(body));

  const float aspect = static_cast<float>(opt.width) / static_cast<float>(opt.height);
  engine::Bounds box;
  box.add(an.body_min);
  box.add(an.body_max);
  engine::OrbitCamera cam;
  cam.setView(*view);
  cam.frame(box, aspect);
  engine::FrameDesc f;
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
  std::vector<std::vector<std::uint32_t>> orders;
  std::vector<engine::MeshHandle> garment_handles;
  for (std::size_t g = 0; g < an.draped.size(); ++g) {
    orders.push_back(weldedOutputParticles(an.draped[g]));
    const core::Mesh m = weldedMesh(an.draped[g], orders[g], an.garment_frames[g][0]);
    engine::MeshDesc gd;
    gd.positions = m.positions;
    gd.normals = m.normals;
    gd.indices = m.indices;
    gd.material.base_color = kFabric[g % 4];
    gd.material.roughness = 0.9f;
    gd.material.double_sided = true;
    gd.material.shading = engine::ShadingModel::kFabric;
    FIG_ASSIGN_OR_RETURN(const engine::MeshHandle h, renderer->createMesh(gd));
    garment_handles.push_back(h);
  }
  if (opt.write_png) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return Status::ioError(dir.string() + ": cannot create the frames folder: " + ec.message());
  }
  FrameRenderTimes times;
  std::vector<engine::DrawItem> draws;
  for (int k = 0; k < an.frames; ++k) {
    auto t0 = Clock::now();
    draws.clear();
    engine::DrawItem bd;
    bd.mesh = body_handle;
    bd.joint_matrices = an.skinning[static_cast<std::size_t>(k)];
    draws.push_back(bd);
    for (std::size_t g = 0; g < an.draped.size(); ++g) {
      if (k > 0) {
        const core::Mesh m = weldedMesh(an.draped[g], orders[g], an.garment_frames[g][static_cast<std::size_t>(k)]);
        engine::MeshUpdate up;
        up.positions = m.positions;
        up.normals = m.normals;
        FIG_RETURN_IF_ERROR(renderer->updateMesh(garment_handles[g], up));
      }
      engine::DrawItem di;
      di.mesh = garment_handles[g];
      draws.push_back(di);
    }
    FIG_RETURN_IF_ERROR(renderer->drawFrame(f, draws));
    times.draw_ms += msSince(t0);
    t0 = Clock::now();
    FIG_ASSIGN_OR_RETURN(const engine::Rgba8Image img, renderer->readback());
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

}  // namespace figurine::app
