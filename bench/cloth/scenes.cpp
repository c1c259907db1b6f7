#include "scenes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cstdlib>

#include <glm/geometric.hpp>

#include "cloth/fabric.hpp"
#include "cloth/instance.hpp"
#include "cloth/solver.hpp"

namespace figurine::bench {

std::vector<SceneSpec> allScenes() {
  return {{"drape64", SceneKind::kDrape, 64},
          {"drape128", SceneKind::kDrape, 128},
          {"hang64", SceneKind::kHang, 64},
          {"hang128", SceneKind::kHang, 128},
          {"drape64_mesh", SceneKind::kDrape, 64, true, false},
          {"drape64_skinned", SceneKind::kDrape, 64, true, true},
          {"drape128_skinned", SceneKind::kDrape, 128, true, true}};
}

void sphereBodyMesh(float radius_m, int stacks, int slices, std::vector<glm::vec3>& positions,
                    std::vector<unsigned>& indices) {
  positions.clear();
  indices.clear();
  const float pi = 3.14159265358979f;
  positions.emplace_back(0.0f, radius_m, 0.0f);  // north pole
  for (int st = 1; st < stacks; ++st) {
    const float theta = pi * static_cast<float>(st) / static_cast<float>(stacks);
    for (int sl = 0; sl < slices; ++sl) {
      const float phi = 2.0f * pi * static_cast<float>(sl) / static_cast<float>(slices);
      positions.emplace_back(radius_m * std::sin(theta) * std::cos(phi), radius_m * std::cos(theta),
                             radius_m * std::sin(theta) * std::sin(phi));
    }
  }
  positions.emplace_back(0.0f, -radius_m, 0.0f);  // south pole
  const unsigned south = static_cast<unsigned>(positions.size() - 1);
  auto ring = [&](int st, int sl) {
    return static_cast<unsigned>(1 + (st - 1) * slices + (sl % slices));
  };
  // Counter-clockwise seen from outside: with phi growing from +X towards +Z, (pole, next, this).
  for (int sl = 0; sl < slices; ++sl) indices.insert(indices.end(), {0u, ring(1, sl + 1), ring(1, sl)});
  for (int st = 1; st + 1 < stacks; ++st)
    for (int sl = 0; sl < slices; ++sl) {
      const unsigned a = ring(st, sl), b = ring(st, sl + 1), c = ring(st + 1, sl), d = ring(st + 1, sl + 1);
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  for (int sl = 0; sl < slices; ++sl)
    indices.insert(indices.end(), {south, ring(stacks - 1, sl), ring(stacks - 1, sl + 1)});
}

float startHeight_m(const SceneSpec& scene) {
  return scene.kind == SceneKind::kDrape ? kSphereRadius_m + kDropGap_m : 0.0f;
}

std::vector<glm::vec3> initialGrid(const SceneSpec& scene) {
  std::vector<glm::vec3> p;
  const int n = scene.n;
  const float y = startHeight_m(scene);
  const float cr = std::cos(scene.rotation_rad), sr = std::sin(scene.rotation_rad);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const float px = kClothSize_m * (static_cast<float>(c) / (n - 1) - 0.5f);
      const float pz = kClothSize_m * (static_cast<float>(r) / (n - 1) - 0.5f);
      if (scene.rotation_rad == 0.0f)
        p.emplace_back(px, y, pz);
      else
        p.emplace_back(cr * px + sr * pz, y, -sr * px + cr * pz);
    }
  return p;
}

std::vector<unsigned> hangPins(const SceneSpec& scene) {
  return {0u, static_cast<unsigned>(scene.n - 1)};
}

// CPU time of the whole process (all threads), less disturbed than wall time on a shared machine.
double processCpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

SceneResult measure(const SceneSpec& scene, const std::string& solver, ClothRun& run, int frames) {
  SceneResult r;
  r.scene = scene.name;
  r.solver = solver;
  r.rotation_rad = scene.rotation_rad;
  const int n = scene.n;
  r.particles = n * n;
  // Structural edges of the grid and their rest lengths (the grid spacing).
  const float rest = kClothSize_m / static_cast<float>(n - 1);
  const bool sphere = scene.kind == SceneKind::kDrape;
  std::vector<double> ms;
  ms.reserve(frames);
  std::vector<glm::vec3> prev(run.positions().begin(), run.positions().end());
  double strain_sum = 0.0, cpu_sum = 0.0, active_cpu_sum = 0.0;
  const bool trace = std::getenv("FIGURINE_BENCH_TRACE") != nullptr;
  const int trace_p = std::getenv("FIGURINE_BENCH_TRACE_P") ? std::atoi(std::getenv("FIGURINE_BENCH_TRACE_P")) : -1;
  int last_moving = -1;  // last frame whose max speed was at or above the rest threshold
  bool contact = false;
  int pen_count = 0;
  double pen_depth = 0.0;
  for (int f = 0; f < frames; ++f) {
    const double c0 = processCpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = run.stepFrame();
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu_frame = processCpu_ms() - c0;
    cpu_sum += cpu_frame;
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    const auto x = run.positions();
    bool finite = ok;
    double vmax = 0.0;
    int fastest = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      if (!std::isfinite(x[k].x) || !std::isfinite(x[k].y) || !std::isfinite(x[k].z)) finite = false;
      const double sp = static_cast<double>(glm::length(x[k] - prev[k])) / kFrame_s;
      if (sp > vmax) { vmax = sp; fastest = static_cast<int>(k); }
    }
    if (!finite) {
      r.failed = true;
      break;
    }
    if (!(vmax < kRestSpeed_m_s)) last_moving = f;
    if (vmax > 0.0) {
      ++r.active_frames;
      active_cpu_sum += cpu_frame;
    }
    double frame_sum = 0.0, frame_max = 0.0;
    glm::vec3 worst(0.0f);
    int worst_a = 0;
    int edges = 0;
    auto edge = [&](int a, int b) {
      const double ratio = glm::length(x[a] - x[b]) / rest;
      if (ratio > r.max_edge_ratio) {
        r.max_edge_ratio = ratio;
        r.max_edge_ratio_frame = f;
        r.max_edge_ratio_particle = a;
      }
      if (ratio > frame_max) { frame_max = ratio; worst = x[a]; worst_a = a; }
      frame_sum += std::abs(ratio - 1.0);
      ++edges;
    };
    for (int row = 0; row < n; ++row)
      for (int c = 0; c < n; ++c) {
        if (c + 1 < n) edge(row * n + c, row * n + c + 1);
        if (row + 1 < n) edge(row * n + c, (row + 1) * n + c);
      }
    strain_sum += frame_sum / edges;
    r.last_frame_max_edge_ratio = frame_max;
    double y_sum = 0.0;
    for (const auto& p : x) y_sum += p.y;
    r.final_mean_y_m = y_sum / static_cast<double>(x.size());
    if (trace_p >= 0 && trace_p < static_cast<int>(x.size()))
      std::fprintf(stderr, "p%d frame %d (%.5f %.5f %.5f) |x| %.5f speed %.4f\n", trace_p, f, x[trace_p].x,
                   x[trace_p].y, x[trace_p].z, glm::length(x[trace_p]),
                   glm::length(x[trace_p] - prev[trace_p]) / kFrame_s);
    if (trace) {
      // How much of the cloth still moves: particles at or above the rest speed, and the
      // boundary (first/last row or column) among them.
      int moving = 0, moving_edge = 0;
      for (std::size_t k = 0; k < x.size(); ++k) {
        if (!(static_cast<double>(glm::length(x[k] - prev[k])) / kFrame_s >= kRestSpeed_m_s)) continue;
        ++moving;
        const int row = static_cast<int>(k) / n, col = static_cast<int>(k) % n;
        if (row == 0 || col == 0 || row == n - 1 || col == n - 1) ++moving_edge;
      }
      std::fprintf(stderr, "moving %d boundary %d ", moving, moving_edge);
    }
    if (trace) std::fprintf(stderr, "%s %s frame %d fastest %d (%.2f %.2f %.2f) vmax %.3f max_ratio %.4f at %d (%.3f %.3f %.3f) r=%.3f\n", scene.name.c_str(),
                            solver.c_str(), f, fastest, x[fastest].x, x[fastest].y, x[fastest].z, vmax, frame_max, worst_a, worst.x, worst.y, worst.z, glm::length(worst));
    if (sphere) {
      // Exact test against the analytic sphere, independent of either solver's skin offset.
      int inside = 0;
      double deepest = 0.0;
      for (const auto& p : x) {
        const double d = glm::length(p);
        if (d < kSphereRadius_m + 0.01) contact = true;
        if (d < kSphereRadius_m) {
          ++inside;
          deepest = std::max(deepest, kSphereRadius_m - d);
        }
      }
      if (contact) {
        pen_count = std::max(pen_count, inside);
        pen_depth = std::max(pen_depth, deepest * 1000.0);
      }
    }
    prev.assign(x.begin(), x.end());
  }
  const int done = static_cast<int>(ms.size());
  double sum = 0.0;
  for (double m : ms) sum += m;
  r.ms_per_frame = done ? sum / done : 0.0;
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  if (!sorted.empty())
    r.ms_per_frame_p95 = sorted[std::min<std::size_t>(sorted.size() - 1, (sorted.size() * 95) / 100)];
  r.cpu_ms_per_frame = done ? cpu_sum / done : 0.0;
  r.cpu_ms_per_active_frame = r.active_frames ? active_cpu_sum / r.active_frames : 0.0;
  r.mean_strain = done ? strain_sum / done : 0.0;
  if (sphere) {
    r.penetrating = pen_count;
    r.max_penetration_mm = pen_depth;
  }
  if (!r.failed && last_moving < frames - 1) r.frames_to_rest = last_moving + 1;
  return r;
}

namespace {

class FigurineRun final : public ClothRun {
 public:
  FigurineRun(const SceneSpec& scene, int threads, bool allow_sleep) {
    auto fabric = cloth::Fabric::build(cloth::gridFabricDesc(scene.n, scene.n, kClothSize_m,
                                                              kClothSize_m, kDensity_kg_m2));
    m_fabric = std::make_shared<const cloth::Fabric>(std::move(fabric).value());
    const auto start = initialGrid(scene);
    m_instance.emplace(std::move(cloth::Instance::create(m_fabric, start)).value());
    if (scene.kind == SceneKind::kDrape && scene.body_mesh) {
      // 144 × 144: 41,184 triangles, as many as the skinned default figurine.
      std::vector<unsigned> idx;
      sphereBodyMesh(kSphereRadius_m, 144, 144, m_body_rest, idx);
      m_body = m_body_rest;
      const std::vector<std::uint32_t> tris(idx.begin(), idx.end());
      if (!m_instance->setBodyMesh(m_body, tris).isOk()) std::abort();
      m_update_body = true;
      m_body_moves = scene.body_moves;
    } else if (scene.kind == SceneKind::kDrape) {
      const cloth::Sphere sphere{glm::vec3(0.0f), kSphereRadius_m};
      (void)m_instance->setSpheres(std::span(&sphere, 1));
    } else {
      const auto pins = hangPins(scene);
      std::vector<std::uint32_t> p(pins.begin(), pins.end());
      (void)m_instance->setPinned(p);
    }
    // Tuning knobs for experiments (not used by the reported runs unless set).
    cloth::SimParams prm = m_instance->params();
    if (const char* e = std::getenv("FIGURINE_BENCH_SUBSTEPS")) prm.substeps = std::atoi(e);
    if (const char* e = std::getenv("FIGURINE_BENCH_SELF")) prm.self_collision = std::atoi(e) != 0;
    if (const char* e = std::getenv("FIGURINE_BENCH_DAMPING")) prm.damping_per_s = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_BEND")) prm.bend_compliance = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_SHEAR")) prm.shear_compliance = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_FRICTION")) prm.static_friction = prm.dynamic_friction = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_DRAG")) prm.drag_coefficient = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_REST_DAMPING")) prm.rest_damping_per_s = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_REST_SPEED")) prm.rest_speed_m_s = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_SLEEP_SPEED")) prm.sleep_speed_m_s = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_STRAIN_LIMIT")) prm.strain_limit_iterations = std::atoi(e);
    if (const char* e = std::getenv("FIGURINE_BENCH_MAX_STRETCH")) prm.max_stretch = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_HOLD_SPEED")) prm.hold_speed_m_s = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_HOLD_SUBSTEPS")) prm.hold_substeps = std::atoi(e);
    if (const char* e = std::getenv("FIGURINE_BENCH_HOLD_RELEASE")) prm.hold_release_m_s2 = std::strtof(e, nullptr);
    if (const char* e = std::getenv("FIGURINE_BENCH_SLEEP_STEPS")) prm.sleep_steps = std::atoi(e);
    if (!allow_sleep) prm.sleep_speed_m_s = 0.0f;
    if (!m_instance->setParams(prm).isOk()) std::abort();
    m_solver.emplace(std::move(cloth::Solver::create({threads})).value());
  }
  bool stepFrame() override {
    // A skinned body arrives anew every frame (same topology, new positions).
    if (m_body_moves) {
      // Breathing: radius 0.5 + 0.0025 (1 − cos 2π f t) m, f = 0.5 Hz (never below 0.5 m, so the
      // exact inside test against r = 0.5 m stays valid).
      ++m_frame;
      const float t = static_cast<float>(m_frame) * kFrame_s;
      const float r = kSphereRadius_m + 0.0025f * (1.0f - std::cos(2.0f * 3.14159265f * 0.5f * t));
      for (std::size_t k = 0; k < m_body.size(); ++k) m_body[k] = m_body_rest[k] * (r / kSphereRadius_m);
    }
    if (m_update_body && !m_instance->updateBodyPositions(m_body).isOk()) return false;
    return m_solver->step(*m_instance, kFrame_s).isOk();
  }
  std::span<const glm::vec3> positions() override { return m_instance->positions(); }

 private:
  std::shared_ptr<const cloth::Fabric> m_fabric;
  std::optional<cloth::Instance> m_instance;
  std::optional<cloth::Solver> m_solver;
  std::vector<glm::vec3> m_body, m_body_rest;
  bool m_update_body = false, m_body_moves = false;
  int m_frame = 0;
};

}  // namespace

std::unique_ptr<ClothRun> makeFigurineRun(const SceneSpec& scene, int threads, bool allow_sleep) {
  return std::make_unique<FigurineRun>(scene, threads, allow_sleep);
}

}  // namespace figurine::bench
