// The benchmark scene shared by bench_render and bench_render_probe: a standing "figure-sized"
// capsule grid at 1280 x 720 seen from three-quarter view, skin shading, ground with shadow,
// readback. Skinned: 100k triangles bent by 24 joints animated every frame; static: 1M triangles.
#pragma once

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"

namespace figurine::bench {

inline constexpr int kWidth = 1280, kHeight = 720;
inline constexpr int kJoints = 24;

/// `rows` x `cols` quads around a vertical axis, 1.7 m tall, joints spaced along the height with
/// a linear blend between the two nearest.
struct Grid {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> indices;
};

/// tile_rows > 0: triangles in tiles of tile_rows x tile_cols quads (an experiment on vertex reuse).
inline Grid makeGrid(int rows, int cols, int tile_rows = 0, int tile_cols = 0) {
  Grid g;
  for (int r = 0; r <= rows; ++r) {
    const float t = static_cast<float>(r) / rows;
    const float y = 1.7f * t;
    const float radius = 0.12f + 0.1f * std::sin(3.14159f * t) + 0.02f * std::sin(20.0f * t);
    const float jf = t * (kJoints - 1);
    const int j0 = std::min(static_cast<int>(jf), kJoints - 2);
    const float w1 = jf - static_cast<float>(j0);
    for (int c = 0; c < cols; ++c) {
      const float a = 6.2831853f * static_cast<float>(c) / static_cast<float>(cols);
      g.positions.emplace_back(radius * std::cos(a), y, radius * std::sin(a));
      g.normals.emplace_back(std::cos(a), 0.0f, std::sin(a));
      g.joints.emplace_back(j0, j0 + 1, 0, 0);
      g.weights.emplace_back(1.0f - w1, w1, 0, 0);
    }
  }
  const int tr = tile_rows > 0 ? tile_rows : rows, tc = tile_rows > 0 ? tile_cols : cols;
  for (int r0 = 0; r0 < rows; r0 += tr)
  for (int c0 = 0; c0 < cols; c0 += tc)
  for (int r = r0; r < std::min(rows, r0 + tr); ++r) {
    for (int c = c0; c < std::min(cols, c0 + tc); ++c) {
      const std::uint32_t a = static_cast<std::uint32_t>(r * cols + c);
      const std::uint32_t b = static_cast<std::uint32_t>(r * cols + (c + 1) % cols);
      const std::uint32_t d = a + static_cast<std::uint32_t>(cols), e = b + static_cast<std::uint32_t>(cols);
      g.indices.insert(g.indices.end(), {a, b, d, b, e, d});
    }
  }
  return g;
}

/// One renderer, one mesh, one frame description; step() animates the joints and renders.
struct RenderScene {
  std::unique_ptr<engine::Renderer> renderer;
  engine::MeshHandle mesh;
  engine::FrameDesc frame;
  engine::DrawItem item;
  std::vector<glm::mat4> joints;
  std::uint64_t triangles = 0;
  bool skinned = true;
  bool draw_mesh = true;  ///< false: an empty frame (clears, ground, resolve, readback)
  int frame_index = 0;
  engine::SkinningMode skinning = engine::SkinningMode::kAuto;  ///< set before init()
  int skinning_threads = 2;                                     ///< set before init()
  int shadow_caster_cells = 0;  ///< RendererDesc::shadow_caster_cells; set before init()
  /// Caller CPU work per frame (ms, a busy loop standing for the application's own work: pose,
  /// cloth), done before drawFrame, or with `pipelined` between submitFrame and finishFrame, where
  /// it overlaps the rendering.
  double caller_work_ms = 0.0;
  bool pipelined = false;
  /// RendererDesc::frames_in_flight (set before init()). With 2, step() submits this frame and then
  /// finishes (and reads back) the previous one, which rendered meanwhile: one frame of latency.
  int frames_in_flight = 0;
  bool disable_ground_cache = false;  ///< RendererDesc::disable_ground_cache; set before init()

  /// msaa 1 or 4; skinned: 100k skinned triangles, else 1M static (100k with `small_static`);
  /// shadow_map 0 = default size; tile_rows/cols > 0: tiled triangle order (experiment).
  core::Status init(int msaa, bool is_skinned, int shadow_map, int tile_rows = 0, int tile_cols = 0,
                    bool small_static = false) {
    skinned = is_skinned;
    engine::RendererDesc desc;
    desc.width = kWidth;
    desc.height = kHeight;
    desc.msaa_samples = msaa;
    if (shadow_map > 0) desc.shadow_map_size = shadow_map;
    desc.skinning = skinning;
    desc.skinning_threads = skinning_threads;
    desc.shadow_caster_cells = shadow_caster_cells;
    desc.frames_in_flight = frames_in_flight;
    desc.disable_ground_cache = disable_ground_cache;
    auto r = engine::Renderer::create(desc);
    if (!r) return r.status();
    renderer = std::move(r).value();
    // 100k triangles = 50k quads (250 x 200); 1M = 500k quads (1000 x 500).
    const Grid g = skinned || small_static ? makeGrid(250, 200, tile_rows, tile_cols)
                                           : makeGrid(1000, 500, tile_rows, tile_cols);
    triangles = g.indices.size() / 3;
    engine::MeshDesc md;
    md.positions = g.positions;
    md.normals = g.normals;
    md.indices = g.indices;
    if (skinned) {
      md.joints = g.joints;
      md.weights = g.weights;
      md.joint_count = kJoints;
    }
    md.material.shading = engine::ShadingModel::kSkin;
    md.material.base_color = glm::vec4(0.7f, 0.5f, 0.4f, 1.0f);
    auto m = renderer->createMesh(md);
    if (!m) return m.status();
    mesh = *m;
    engine::OrbitCamera cam;
    engine::Bounds b;
    b.add(glm::vec3(-0.3f, 0.0f, -0.3f));
    b.add(glm::vec3(0.3f, 1.7f, 0.3f));
    cam.setView(engine::View::kThreeQuarter);
    const float aspect = static_cast<float>(kWidth) / kHeight;
    cam.frame(b, aspect);
    frame.view = cam.view();
    frame.projection = cam.projection(aspect, 0.1f, 20.0f);
    frame.eye = cam.eye();
    frame.shadow_center = b.center();
    frame.shadow_radius_m = 1.2f;
    joints.assign(kJoints, glm::mat4(1.0f));
    item.mesh = mesh;
    if (skinned) item.joint_matrices = joints;
    return core::Status::ok();
  }

  /// A sway (every joint bends a little about z, accumulating up the chain: 24 matrices of CPU
  /// work; the skinning itself runs on the device), one frame, and its readback when enabled.
  core::Status step() {
    if (skinned) {
      glm::mat4 parent(1.0f);
      for (int j = 0; j < kJoints; ++j) {
        const float y = 1.7f * static_cast<float>(j) / (kJoints - 1);
        const float angle = 0.02f * std::sin(0.1f * static_cast<float>(frame_index) + 0.3f * static_cast<float>(j));
        const glm::mat4 local = glm::translate(glm::mat4(1.0f), glm::vec3(0, y, 0)) *
                                glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0, 0, 1)) *
                                glm::translate(glm::mat4(1.0f), glm::vec3(0, -y, 0));
        parent = parent * local;
        joints[static_cast<size_t>(j)] = parent;
      }
    }
    ++frame_index;
    const std::span<const engine::DrawItem> draws(&item, draw_mesh ? 1 : 0);
    if (frames_in_flight == 2) {
      FIG_RETURN_IF_ERROR(renderer->submitFrame(frame, draws));
      callerWork();
      if (frame_index == 1) return core::Status::ok();  // nothing older to finish yet
      auto img = renderer->finishOldestFrame();
      if (!img) return img.status();
      last_pixel = img->pixels.empty() ? 0 : img->pixels[img->pixels.size() / 2];
      return core::Status::ok();
    }
    if (pipelined) {
      FIG_RETURN_IF_ERROR(renderer->submitFrame(frame, draws));
      callerWork();
      FIG_RETURN_IF_ERROR(renderer->finishFrame());
    } else {
      callerWork();
      FIG_RETURN_IF_ERROR(renderer->drawFrame(frame, draws));
    }
    if (frame.readback) {
      auto img = renderer->readback();
      if (!img) return img.status();
      last_pixel = img->pixels.empty() ? 0 : img->pixels[img->pixels.size() / 2];
    }
    return core::Status::ok();
  }
  std::uint8_t last_pixel = 0;

  /// Spins for caller_work_ms of this thread's CPU time.
  void callerWork() const {
    if (caller_work_ms <= 0.0) return;
    auto cpu = [] {
      timespec ts{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    const double until = cpu() + 1e-3 * caller_work_ms;
    volatile double sink = 0.0;
    while (cpu() < until) {
      for (int i = 0; i < 1000; ++i) sink = sink + 1.0;
    }
  }
};

}  // namespace figurine::bench
