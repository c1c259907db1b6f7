// CPU vs GPU skinning agreement, in process: the female pool figurine posed by the generated walk
// clip, skinned on the CPU by the avatar LBS job (avatar/skinning.hpp, the reference) and drawn
// as a static mesh, against the same mesh drawn skinned on the GPU through DrawItem::
// joint_matrices. Both evaluate v' = sum_i w_i K_i v in float on the same vertices, so the images
// must agree far inside the render-golden tolerance: mean |diff| <= 0.05 per 8-bit channel and at
// most 0.05 % of the pixels off by more than 24 (measured on lavapipe, Mesa 22.3.6: 0.0001 and
// 0 %); a deliberately wrong joint matrix (the left calf turned 6 degrees about the knee,
// measured 0.12 and 0.17 %) must be detected by the same comparison. The renderer
// API reads back colour only, so depth is compared through the image (silhouette and shading).
//
// The test needs figurine::avatar, which test_engine links only when tests/CMakeLists.txt says
// so; without it the test skips with that message (the command-line variant of this check,
// tests/apps/render_anim_test.cpp, runs in every engine build).
#include <gtest/gtest.h>

#if __has_include("avatar/skinning.hpp")
#include <cmath>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "avatar/animation.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/pool.hpp"
#include "avatar/skinning.hpp"
#include "engine/camera.hpp"
#include "engine/renderer.hpp"
#include "image_compare.hpp"

namespace figurine::engine {
namespace {

namespace fs = std::filesystem;
constexpr int kSize = 256;
constexpr double kMeanAbsTolerance = 0.05;
constexpr double kBigShareTolerance = 0.0005;

class SkinningAgreement : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path path = fs::path(FIGURINE_SOURCE_DIR) / "assets/pools/female.glb";
    if (!fs::exists(path)) GTEST_SKIP() << path << " is not in this checkout";
    auto pool = avatar::loadPool(path);
    ASSERT_TRUE(pool.isOk()) << pool.status().message();
    m_pool = std::move(pool).value();
    auto clip = avatar::makeGeneratedClip("walk");
    ASSERT_TRUE(clip.isOk()) << clip.status().message();
    auto anim = avatar::buildAnimation(*clip, m_pool.skeleton);
    ASSERT_TRUE(anim.isOk()) << anim.status().message();
    const size_t nb = m_pool.skeleton.bones.size();
    std::vector<avatar::Transform> local(nb);
    std::vector<glm::mat4> model(nb);
    m_k.resize(nb);
    ASSERT_TRUE((avatar::SamplingJob{&*anim, 0.37f, true, local}.run()).isOk());
    ASSERT_TRUE((avatar::LocalToModelJob{&m_pool.skeleton, local, model}.run()).isOk());
    ASSERT_TRUE(avatar::skinningMatrices(m_pool.skeleton, model, m_k).isOk());

    RendererDesc desc;
    desc.width = desc.height = kSize;
    // The GPU path (vertex shaders), not the host skinning lavapipe would get by default
    // (SkinningMode::kAuto): tests/engine/host_skinning_test.cpp compares the two.
    desc.skinning = SkinningMode::kDevice;
    auto r = Renderer::create(desc);
    ASSERT_TRUE(r.isOk()) << r.status().message();
    m_renderer = std::move(r).value();

    const core::Mesh& mesh = m_pool.mesh;
    MeshDesc skinned;
    skinned.positions = mesh.positions;
    skinned.normals = mesh.normals;
    skinned.indices = mesh.indices;
    skinned.joints = mesh.joints;
    skinned.weights = mesh.weights;
    skinned.joint_count = static_cast<int>(nb);
    skinned.material.shading = ShadingModel::kSkin;
    auto h = m_renderer->createMesh(skinned);
    ASSERT_TRUE(h.isOk()) << h.status().message();
    m_skinned = *h;

    // The reference: LBS on the CPU (avatar SkinningJob), uploaded as a static mesh.
    m_cpu_pos.resize(mesh.positions.size());
    m_cpu_nrm.resize(mesh.normals.size());
    avatar::SkinningJob job;
    job.joint_matrices = m_k;
    job.in_positions = mesh.positions;
    job.in_normals = mesh.normals;
    job.joints = mesh.joints;
    job.weights = mesh.weights;
    job.out_positions = m_cpu_pos;
    job.out_normals = m_cpu_nrm;
    ASSERT_TRUE(job.run().isOk());
    MeshDesc fixed = skinned;
    fixed.positions = m_cpu_pos;
    fixed.normals = m_cpu_nrm;
    fixed.joints = {};
    fixed.weights = {};
    fixed.joint_count = 0;
    auto hs = m_renderer->createMesh(fixed);
    ASSERT_TRUE(hs.isOk()) << hs.status().message();
    m_static = *hs;

    Bounds b;
    for (const glm::vec3& p : m_cpu_pos) b.add(p);
    OrbitCamera cam;
    cam.setView(View::kThreeQuarter);
    cam.frame(b, 1.0f);
    m_frame.view = cam.view();
    m_frame.projection = cam.projection(1.0f, 0.1f, 20.0f);
    m_frame.eye = cam.eye();
    m_frame.ground_height_m = b.min.y;
    m_frame.shadow_center = b.center();
  }

  Rgba8Image draw(MeshHandle mesh, std::span<const glm::mat4> joints) {
    DrawItem item;
    item.mesh = mesh;
    item.joint_matrices = joints;
    EXPECT_TRUE(m_renderer->drawFrame(m_frame, std::span<const DrawItem>(&item, 1)).isOk());
    auto img = m_renderer->readback();
    EXPECT_TRUE(img.isOk());
    return img.isOk() ? *img : Rgba8Image{};
  }

  avatar::Pool m_pool;
  std::vector<glm::mat4> m_k;
  std::vector<glm::vec3> m_cpu_pos, m_cpu_nrm;
  std::unique_ptr<Renderer> m_renderer;
  MeshHandle m_skinned, m_static;
  FrameDesc m_frame;
};

TEST_F(SkinningAgreement, GpuLbsMatchesTheCpuJob) {
  const Rgba8Image cpu = draw(m_static, {});
  const Rgba8Image gpu = draw(m_skinned, m_k);
  const ImageDiff d = compareImages(cpu, gpu);
  std::printf("walk t = 0.37 s, %d x %d: mean |diff| %.4f, %.4f %% pixels off by > %d\n", kSize, kSize, d.mean_abs,
              100.0 * d.big_share, kImageBigDiff);
  EXPECT_LE(d.mean_abs, kMeanAbsTolerance);
  EXPECT_LE(d.big_share, kBigShareTolerance);
}

TEST_F(SkinningAgreement, AWrongJointMatrixIsDetected) {
  const int calf = m_pool.skeleton.find("calf_l");
  ASSERT_GE(calf, 0);
  std::vector<glm::mat4> wrong = m_k;
  const glm::vec3 knee = glm::vec3(m_k[static_cast<size_t>(calf)] * glm::vec4(m_pool.skeleton.bones[static_cast<size_t>(calf)].head_m, 1.0f));
  wrong[static_cast<size_t>(calf)] = glm::translate(glm::mat4(1.0f), knee) *
                                     glm::rotate(glm::mat4(1.0f), glm::radians(6.0f), glm::vec3(1, 0, 0)) *
                                     glm::translate(glm::mat4(1.0f), -knee) * m_k[static_cast<size_t>(calf)];
  const ImageDiff d = compareImages(draw(m_static, {}), draw(m_skinned, wrong));
  std::printf("calf_l turned 6 deg: mean |diff| %.4f, %.4f %% pixels off\n", d.mean_abs, 100.0 * d.big_share);
  EXPECT_TRUE(d.mean_abs > kMeanAbsTolerance || d.big_share > kBigShareTolerance);
}

}  // namespace
}  // namespace figurine::engine

#else

TEST(SkinningAgreement, NeedsTheAvatarModule) {
  GTEST_SKIP() << "test_engine is not linked with figurine::avatar (add it to figurine_add_module_tests(engine ...) in "
                  "tests/CMakeLists.txt); tests/apps/render_anim_test.cpp checks CPU vs GPU skinning through the CLI";
}

#endif
