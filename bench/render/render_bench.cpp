// Offscreen frames per second at 1280 x 720 (shadow map, ground, skin shading, readback):
//   Skinned100k  a 100k-triangle mesh skinned on the GPU by 24 animated joints, 4x and 1x MSAA
//   Static1M     a 1M-triangle static mesh, 4x MSAA
// each with glibc's default malloc settings and with engine::applyMallocTuning(), in ONE process:
// the default-malloc runs are registered (and therefore run) first, the tuned ones after, since
// mallopt() cannot be undone. Items per second = triangles per second; fps is a counter; the
// tuned/default ratio is printed at the end. Run the whole binary (no --benchmark_filter), or keep
// the order: Default before Tuned.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <algorithm>
#include <map>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/camera.hpp"
#include "engine/renderer.hpp"

namespace {

using namespace figurine;

constexpr int kWidth = 1280, kHeight = 720;
constexpr int kJoints = 24;

// A standing "figure-sized" capsule grid: `rows` x `cols` quads around a vertical axis, 1.7 m
// tall, joints spaced along the height with linear blend between the two nearest.
struct Grid {
  std::vector<glm::vec3> positions, normals;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> indices;
};

Grid makeGrid(int rows, int cols) {
  Grid g;
  for (int r = 0; r <= rows; ++r) {
    const float t = static_cast<float>(r) / rows;
    const float y = 1.7f * t;
    const float radius = 0.12f + 0.1f * std::sin(3.14159f * t) + 0.02f * std::sin(20.0f * t);
    const float jf = t * (kJoints - 1);
    const int j0 = std::min(static_cast<int>(jf), kJoints - 2);
    const float w1 = jf - j0;
    for (int c = 0; c < cols; ++c) {
      const float a = 6.2831853f * c / cols;
      g.positions.emplace_back(radius * std::cos(a), y, radius * std::sin(a));
      g.normals.emplace_back(std::cos(a), 0.0f, std::sin(a));
      g.joints.emplace_back(j0, j0 + 1, 0, 0);
      g.weights.emplace_back(1.0f - w1, w1, 0, 0);
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::uint32_t a = static_cast<std::uint32_t>(r * cols + c);
      const std::uint32_t b = static_cast<std::uint32_t>(r * cols + (c + 1) % cols);
      const std::uint32_t d = a + static_cast<std::uint32_t>(cols), e = b + static_cast<std::uint32_t>(cols);
      g.indices.insert(g.indices.end(), {a, b, d, b, e, d});
    }
  }
  return g;
}

std::map<std::string, double> g_fps;

void runFrames(benchmark::State& state, bool tuned, bool skinned, int msaa) {
  if (tuned) engine::applyMallocTuning();
  engine::RendererDesc desc;
  desc.width = kWidth;
  desc.height = kHeight;
  desc.msaa_samples = msaa;
  // Experiment knobs (unset for the reported runs): shadow map size and ground plane on/off, to
  // see where a frame's time goes.
  if (const char* v = std::getenv("FIGURINE_BENCH_SHADOW_MAP")) desc.shadow_map_size = std::atoi(v);
  auto renderer = engine::Renderer::create(desc);
  if (!renderer) {
    state.SkipWithError(renderer.status().message().c_str());
    return;
  }
  // 100k triangles = 50k quads (250 x 200); 1M = 500k quads (1000 x 500).
  const Grid g = skinned ? makeGrid(250, 200) : makeGrid(1000, 500);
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
  auto mesh = (*renderer)->createMesh(md);
  if (!mesh) {
    state.SkipWithError(mesh.status().message().c_str());
    return;
  }
  engine::OrbitCamera cam;
  engine::Bounds b;
  b.add(glm::vec3(-0.3f, 0.0f, -0.3f));
  b.add(glm::vec3(0.3f, 1.7f, 0.3f));
  cam.setView(engine::View::kThreeQuarter);
  const float aspect = static_cast<float>(kWidth) / kHeight;
  cam.frame(b, aspect);
  engine::FrameDesc frame;
  frame.view = cam.view();
  frame.projection = cam.projection(aspect, 0.1f, 20.0f);
  frame.eye = cam.eye();
  frame.shadow_center = b.center();
  frame.shadow_radius_m = 1.2f;
  if (std::getenv("FIGURINE_BENCH_NO_GROUND")) frame.ground = false;
  std::vector<glm::mat4> joints(kJoints, glm::mat4(1.0f));
  engine::DrawItem item;
  item.mesh = *mesh;
  if (skinned) item.joint_matrices = joints;
  int frame_index = 0;
  // Process CPU time (all lavapipe threads): less sensitive than wall time to the other jobs
  // sharing this 2-core machine.
  auto processCpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double cpu0 = processCpu();
  for (auto _ : state) {
    if (skinned) {
      // A sway: every joint bends a little about z, accumulating up the chain (per-frame CPU work
      // is 24 matrices; the skinning itself runs in the vertex shader).
      glm::mat4 parent(1.0f);
      for (int j = 0; j < kJoints; ++j) {
        const float y = 1.7f * j / (kJoints - 1);
        const float angle = 0.02f * std::sin(0.1f * frame_index + 0.3f * j);
        const glm::mat4 local = glm::translate(glm::mat4(1.0f), glm::vec3(0, y, 0)) *
                                glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0, 0, 1)) *
                                glm::translate(glm::mat4(1.0f), glm::vec3(0, -y, 0));
        parent = parent * local;
        joints[static_cast<size_t>(j)] = parent;
      }
    }
    const core::Status s = (*renderer)->drawFrame(frame, std::span<const engine::DrawItem>(&item, 1));
    if (!s) {
      state.SkipWithError(s.message().c_str());
      return;
    }
    auto img = (*renderer)->readback();
    benchmark::DoNotOptimize(img);
    ++frame_index;
  }
  state.counters["cpu_ms/frame"] = 1e3 * (processCpu() - cpu0) / static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(g.indices.size() / 3));
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(g.indices.size() / 3);
  state.SetLabel((*renderer)->device().name);
}

// Registration order is run order: every default-malloc run before the first tuned one.
void BM_Skinned100k_Msaa4_MallocDefault(benchmark::State& s) { runFrames(s, false, true, 4); }
void BM_Skinned100k_Msaa1_MallocDefault(benchmark::State& s) { runFrames(s, false, true, 1); }
void BM_Static1M_Msaa4_MallocDefault(benchmark::State& s) { runFrames(s, false, false, 4); }
void BM_Skinned100k_Msaa4_MallocTuned(benchmark::State& s) { runFrames(s, true, true, 4); }
void BM_Skinned100k_Msaa1_MallocTuned(benchmark::State& s) { runFrames(s, true, true, 1); }
void BM_Static1M_Msaa4_MallocTuned(benchmark::State& s) { runFrames(s, true, false, 4); }

BENCHMARK(BM_Skinned100k_Msaa4_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Static1M_Msaa4_MallocDefault)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa4_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Skinned100k_Msaa1_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Static1M_Msaa4_MallocTuned)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// Collects fps per benchmark to print the tuned / default ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      auto it = r.counters.find("fps");
      if (it != r.counters.end()) g_fps[r.benchmark_name()] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  for (const char* name : {"BM_Skinned100k_Msaa4", "BM_Skinned100k_Msaa1", "BM_Static1M_Msaa4"}) {
    const auto d = g_fps.find(std::string(name) + "_MallocDefault/min_time:2.000/real_time");
    const auto t = g_fps.find(std::string(name) + "_MallocTuned/min_time:2.000/real_time");
    if (d != g_fps.end() && t != g_fps.end() && d->second > 0) {
      std::printf("%s: %.1f fps default malloc, %.1f fps tuned, ratio tuned/default %.2f\n", name, d->second,
                  t->second, t->second / d->second);
    }
  }
  benchmark::Shutdown();
  return 0;
}
