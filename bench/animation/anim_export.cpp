// anim_export: writes a pool figurine with a clip as an animated glTF (skin + animation) and,
// optionally, N posed frames of it skinned on the CPU (LBS) as static .glb files for rendering
// (tools for the contact sheets of bench/animation/contact_sheet.sh).
//   anim_export POOL.glb CLIP OUT_DIR [--frames N] [--seconds S]
// CLIP is a generated clip name (idle, walk, turn, arms_raised) or a .bvh file (retargeted).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "avatar/animation.hpp"
#include "avatar/animation_gltf.hpp"
#include "avatar/bvh.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/pool.hpp"
#include "avatar/retarget.hpp"
#include "avatar/skinning.hpp"
#include "core/gltf.hpp"

namespace fa = figurine::avatar;
namespace fs = std::filesystem;
namespace gl = figurine::core::gltf;

namespace {

int fail(int code, const std::string& m) {
  std::fprintf(stderr, "anim_export: %s\n", m.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4)
    return fail(2, "usage: anim_export POOL.glb CLIP|FILE.bvh OUT_DIR [--frames N] [--seconds S]");
  const fs::path pool_path = argv[1];
  const std::string clip_name = argv[2];
  const fs::path out = argv[3];
  int frames = 0;
  float seconds = 0.0f;
  for (int a = 4; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--frames" && a + 1 < argc) {
      frames = std::atoi(argv[++a]);
      if (frames < 1 || frames > 1000) return fail(2, "--frames must be within [1, 1000]");
    } else if (s == "--seconds" && a + 1 < argc) {
      seconds = std::strtof(argv[++a], nullptr);
      if (!(seconds > 0.0f) || seconds > 600.0f) return fail(2, "--seconds must be in (0, 600]");
    } else {
      return fail(2, "unknown argument '" + s + "'");
    }
  }
  auto pool = fa::loadPool(pool_path);
  if (!pool.isOk()) return fail(2, pool.status().message());
  auto doc = gl::load(pool_path);
  if (!doc.isOk()) return fail(2, doc.status().message());
  figurine::core::Result<fa::Clip> clip = figurine::core::Status::internal("unset");
  if (fs::path(clip_name).extension() == ".bvh") {
    auto bvh = fa::loadBvh(clip_name);
    if (!bvh.isOk()) return fail(2, bvh.status().message());
    fa::RetargetOptions o;
    o.duration_s = seconds;
    o.name = fs::path(clip_name).stem().string();
    clip = fa::retargetBvh(*bvh, pool->skeleton, fa::cmuBoneMap(), o);
  } else {
    clip = fa::makeGeneratedClip(clip_name);
  }
  if (!clip.isOk()) return fail(2, clip.status().message());
  std::error_code ec;
  fs::create_directories(out, ec);
  gl::Document animated = *doc;
  if (auto st = fa::appendClipToGltf(*clip, pool->skeleton, animated); !st.isOk())
    return fail(1, st.message());
  if (auto st = gl::save(animated, out / "animated.glb"); !st.isOk()) return fail(1, st.message());
  auto anim = fa::buildAnimation(*clip, pool->skeleton);
  if (!anim.isOk()) return fail(1, anim.status().message());
  const fa::Skeleton& sk = pool->skeleton;
  const std::size_t nb = sk.bones.size();
  std::vector<fa::Transform> pose(nb);
  std::vector<glm::mat4> model(nb), k(nb);
  int mesh_index = -1;
  for (std::size_t n = 0; n < doc->nodes.size(); ++n)
    if (doc->nodes[n].mesh >= 0) mesh_index = doc->nodes[n].mesh;
  if (mesh_index < 0) return fail(2, "the pool file has no mesh node");
  const float duration = seconds > 0.0f ? std::min(seconds, clip->duration_s) : clip->duration_s;
  for (int f = 0; f < frames; ++f) {
    const float t = duration * static_cast<float>(f) / static_cast<float>(frames);
    (void)fa::SamplingJob{&*anim, t, true, pose}.run();
    // Contact sheets show the motion in place: the root keeps its rest position on the floor
    // plane so that every cell frames the figurine the same way.
    pose[0].translation.x = anim->restPose()[0].translation.x;
    pose[0].translation.z = anim->restPose()[0].translation.z;
    (void)fa::LocalToModelJob{&sk, pose, model}.run();
    (void)fa::skinningMatrices(sk, model, k);
    gl::Document posed = *doc;
    figurine::core::Mesh& mesh = posed.meshes[mesh_index].mesh;
    std::vector<glm::vec3> p(mesh.positions.size()), nrm(mesh.normals.size());
    fa::SkinningJob job;
    job.joint_matrices = k;
    job.in_positions = mesh.positions;
    job.in_normals = mesh.normals;
    job.joints = mesh.joints;
    job.weights = mesh.weights;
    job.out_positions = p;
    job.out_normals = nrm;
    if (auto st = job.run(); !st.isOk()) return fail(1, st.message());
    mesh.positions = p;
    mesh.normals = nrm;
    // Member morph targets stay (weights 0: no effect) because pool readers expect them.
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03d.glb", f);
    if (auto st = gl::save(posed, out / name); !st.isOk()) return fail(1, st.message());
  }
  std::printf("%s: clip '%s' %.2f s, %d frames\n", out.string().c_str(), clip->name.c_str(),
              static_cast<double>(clip->duration_s), frames);
  return 0;
}
