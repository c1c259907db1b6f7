// bench_animation: per-frame animation costs on the default female figurine (assets/pools).
//   bench_animation [Google Benchmark flags]
// Items per second are bones (sampling, blending, local-to-model), vertices (skinning) or bytes
// (BVH parsing). Peers in the same run: LBS by blended matrix vs by blended points, DQS vs LBS,
// one thread vs two threads over vertex halves.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <thread>

#include "avatar/animation.hpp"
#include "avatar/bvh.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/pool.hpp"
#include "avatar/retarget.hpp"
#include "avatar/skinning.hpp"
#include "core/file_io.hpp"

namespace fa = figurine::avatar;
namespace fs = std::filesystem;

namespace {

struct Scene {
  fa::Pool pool;
  fa::Animation walk, idle;
  std::vector<fa::Transform> pose_a, pose_b, pose;
  std::vector<glm::mat4> model, skin;
  std::vector<fa::DualQuat> dq;
  std::vector<glm::vec3> out_p, out_n;
};

Scene& scene() {
  static Scene s = [] {
    Scene r;
    auto p = fa::loadPool(fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
    if (!p.isOk()) {
      std::fprintf(stderr, "bench_animation: %s\n", p.status().message().c_str());
      std::exit(1);
    }
    r.pool = std::move(p).value();
    r.walk = std::move(fa::buildAnimation(*fa::makeGeneratedClip("walk"), r.pool.skeleton)).value();
    r.idle = std::move(fa::buildAnimation(*fa::makeGeneratedClip("idle"), r.pool.skeleton)).value();
    const std::size_t nb = r.pool.skeleton.bones.size();
    r.pose_a.resize(nb);
    r.pose_b.resize(nb);
    r.pose.resize(nb);
    r.model.resize(nb);
    r.skin.resize(nb);
    r.dq.resize(nb);
    r.out_p.resize(r.pool.mesh.vertexCount());
    r.out_n.resize(r.pool.mesh.vertexCount());
    (void)fa::SamplingJob{&r.walk, 0.37f, true, r.pose}.run();
    (void)fa::LocalToModelJob{&r.pool.skeleton, r.pose, r.model}.run();
    (void)fa::skinningMatrices(r.pool.skeleton, r.model, r.skin);
    (void)fa::toDualQuats(r.skin, r.dq);
    return r;
  }();
  return s;
}

void BM_SampleWalk(benchmark::State& st) {
  Scene& s = scene();
  float t = 0.0f;
  for (auto _ : st) {
    fa::SamplingJob job{&s.walk, t, true, s.pose};
    if (!job.run().isOk()) st.SkipWithError("sampling failed");
    t += 1.0f / 60.0f;
    benchmark::DoNotOptimize(s.pose.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(s.pose.size()));
}
BENCHMARK(BM_SampleWalk);

void BM_SampleBlendIdleWalk(benchmark::State& st) {
  Scene& s = scene();
  float t = 0.0f;
  for (auto _ : st) {
    (void)fa::SamplingJob{&s.idle, t, true, s.pose_a}.run();
    (void)fa::SamplingJob{&s.walk, t, true, s.pose_b}.run();
    (void)fa::BlendingJob{s.pose_a, s.pose_b, 0.4f, s.pose}.run();
    t += 1.0f / 60.0f;
    benchmark::DoNotOptimize(s.pose.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(s.pose.size()));
}
BENCHMARK(BM_SampleBlendIdleWalk);

void BM_LocalToModelAndSkinMatrices(benchmark::State& st) {
  Scene& s = scene();
  for (auto _ : st) {
    (void)fa::LocalToModelJob{&s.pool.skeleton, s.pose, s.model}.run();
    (void)fa::skinningMatrices(s.pool.skeleton, s.model, s.skin);
    benchmark::DoNotOptimize(s.skin.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(s.pose.size()));
}
BENCHMARK(BM_LocalToModelAndSkinMatrices);

// Skins vertices [begin, end) of the pool mesh with positions and normals.
void skinRange(Scene& s, fa::SkinningMethod m, std::size_t begin, std::size_t end) {
  const auto& mesh = s.pool.mesh;
  fa::SkinningJob job;
  job.method = m;
  job.joint_matrices = s.skin;
  job.joint_dual_quats = s.dq;
  const std::size_t n = end - begin;
  job.in_positions = std::span(mesh.positions).subspan(begin, n);
  job.in_normals = std::span(mesh.normals).subspan(begin, n);
  job.joints = std::span(mesh.joints).subspan(begin, n);
  job.weights = std::span(mesh.weights).subspan(begin, n);
  job.out_positions = std::span(s.out_p).subspan(begin, n);
  job.out_normals = std::span(s.out_n).subspan(begin, n);
  (void)job.run();
}

void BM_SkinLbs(benchmark::State& st) {
  Scene& s = scene();
  for (auto _ : st) {
    skinRange(s, fa::SkinningMethod::kLinear, 0, s.out_p.size());
    benchmark::DoNotOptimize(s.out_p.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(s.out_p.size()));
  st.counters["vertices"] = static_cast<double>(s.out_p.size());
}
BENCHMARK(BM_SkinLbs);

// Peer: LBS by blending the four transformed points (and normals) instead of the matrices.
void BM_SkinLbsBlendPoints(benchmark::State& st) {
  Scene& s = scene();
  const auto& mesh = s.pool.mesh;
  for (auto _ : st) {
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      glm::vec3 p(0.0f), nn(0.0f);
      for (int k = 0; k < 4; ++k) {
        const float w = mesh.weights[v][k];
        if (w == 0.0f) continue;
        const glm::mat4& m = s.skin[mesh.joints[v][k]];
        p += w * glm::vec3(m * glm::vec4(mesh.positions[v], 1.0f));
        nn += w * (glm::mat3(m) * mesh.normals[v]);
      }
      s.out_p[v] = p;
      s.out_n[v] = glm::normalize(nn);
    }
    benchmark::DoNotOptimize(s.out_p.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(s.out_p.size()));
}
BENCHMARK(BM_SkinLbsBlendPoints);

void BM_SkinDqs(benchmark::State& st) {
  Scene& s = scene();
  for (auto _ : st) {
    (void)fa::toDualQuats(s.skin, s.dq);
    skinRange(s, fa::SkinningMethod::kDualQuaternion, 0, s.out_p.size());
    benchmark::DoNotOptimize(s.out_p.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(s.out_p.size()));
}
BENCHMARK(BM_SkinDqs);

// Two jobs over the two halves of the vertex array (a thread per half; spawn cost included).
void BM_SkinLbsTwoThreads(benchmark::State& st) {
  Scene& s = scene();
  const std::size_t n = s.out_p.size(), half = n / 2;
  for (auto _ : st) {
    std::thread other([&] { skinRange(s, fa::SkinningMethod::kLinear, half, n); });
    skinRange(s, fa::SkinningMethod::kLinear, 0, half);
    other.join();
    benchmark::DoNotOptimize(s.out_p.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(n));
}
BENCHMARK(BM_SkinLbsTwoThreads)->UseRealTime();

std::string cmuFile() {
  std::string root = FIGURINE_SHARED_DATA;
  if (const char* e = std::getenv("FIGURINE_SHARED_DATA"); e != nullptr && *e) root = e;
  return root + "/mocap/cmu-via-debian-assimp-testmodels/01_01.bvh";
}

void BM_ParseCmuBvh(benchmark::State& st) {
  auto text = figurine::core::readFileText(cmuFile());
  if (!text.isOk()) {
    st.SkipWithError(("no shared data: " + text.status().message()).c_str());
    return;
  }
  for (auto _ : st) {
    auto m = fa::parseBvh(*text);
    if (!m.isOk()) st.SkipWithError(m.status().message().c_str());
    benchmark::DoNotOptimize(m);
  }
  st.SetBytesProcessed(st.iterations() * static_cast<long>(text->size()));
}
BENCHMARK(BM_ParseCmuBvh)->Unit(benchmark::kMillisecond);

void BM_RetargetCmuBvh(benchmark::State& st) {
  auto m = fa::loadBvh(cmuFile());
  if (!m.isOk()) {
    st.SkipWithError(("no shared data: " + m.status().message()).c_str());
    return;
  }
  Scene& s = scene();
  for (auto _ : st) {
    auto c = fa::retargetBvh(*m, s.pool.skeleton);
    if (!c.isOk()) st.SkipWithError(c.status().message().c_str());
    benchmark::DoNotOptimize(c);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(m->frame_count));
}
BENCHMARK(BM_RetargetCmuBvh)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
