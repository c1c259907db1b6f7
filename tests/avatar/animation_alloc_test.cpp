// The per-frame jobs (sampling, blending, local-to-model, skinning matrices, skinning) allocate
// nothing: counted through a replaced global operator new that only counts inside the window.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include <gtest/gtest.h>

#include "avatar/animation.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/pool.hpp"
#include "avatar/skinning.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// Every unaligned form is replaced so that allocation and release always pair malloc with free
// (the library's nothrow new, e.g. std::stable_sort's buffer, must not reach a sanitizer's new).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return ::operator new(n, t);
}
// One out-of-line release for every delete form: when GCC inlines a replaced delete that calls
// free() next to a `new` expression it warns (-Wmismatched-new-delete), not knowing that the
// replaced new above allocates with malloc.
[[gnu::noinline]] static void releaseCounted(void* p) noexcept { std::free(p); }
void operator delete(void* p) noexcept { releaseCounted(p); }
void operator delete(void* p, std::size_t) noexcept { releaseCounted(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { releaseCounted(p); }
void operator delete[](void* p) noexcept { releaseCounted(p); }
void operator delete[](void* p, std::size_t) noexcept { releaseCounted(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { releaseCounted(p); }

namespace figurine::avatar {
namespace {

TEST(AnimationJobs, AllocateNothingPerFrame) {
  auto pool = loadPool(std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb");
  ASSERT_TRUE(pool.isOk()) << pool.status().message();
  auto walk = buildAnimation(*makeGeneratedClip("walk"), pool->skeleton);
  auto idle = buildAnimation(*makeGeneratedClip("idle"), pool->skeleton);
  ASSERT_TRUE(walk.isOk() && idle.isOk());
  const std::size_t nb = pool->skeleton.bones.size(), nv = pool->mesh.vertexCount();
  std::vector<Transform> a(nb), b(nb), pose(nb);
  std::vector<glm::mat4> model(nb), k(nb);
  std::vector<DualQuat> dq(nb);
  std::vector<glm::vec3> p(nv), n(nv);
  g_allocations = 0;
  g_counting = true;
  bool ok = true;
  for (int frame = 0; frame < 10; ++frame) {
    const float t = 0.1f * static_cast<float>(frame);
    ok &= SamplingJob{&*walk, t, true, a}.run().isOk();
    ok &= SamplingJob{&*idle, t, true, b}.run().isOk();
    ok &= BlendingJob{a, b, 0.3f, pose}.run().isOk();
    ok &= LocalToModelJob{&pool->skeleton, pose, model}.run().isOk();
    ok &= skinningMatrices(pool->skeleton, model, k).isOk();
    ok &= toDualQuats(k, dq).isOk();
    SkinningJob job;
    job.joint_matrices = k;
    job.joint_dual_quats = dq;
    job.in_positions = pool->mesh.positions;
    job.in_normals = pool->mesh.normals;
    job.joints = pool->mesh.joints;
    job.weights = pool->mesh.weights;
    job.out_positions = p;
    job.out_normals = n;
    ok &= job.run().isOk();
    job.method = SkinningMethod::kDualQuaternion;
    ok &= job.run().isOk();
  }
  g_counting = false;
  EXPECT_TRUE(ok);
  EXPECT_EQ(g_allocations.load(), 0);
  // Control: the counter does see an allocation.
  g_allocations = 0;
  g_counting = true;
  std::vector<int>* probe = new std::vector<int>(3);
  g_counting = false;
  delete probe;
  EXPECT_EQ(g_allocations.load(), 2);
}

}  // namespace
}  // namespace figurine::avatar
