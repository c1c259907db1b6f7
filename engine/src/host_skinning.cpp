// Host morphs + linear-blend skinning (glTF 2.0 §3.7.2.2, §3.7.3), written to match
// shaders/common/skin.glsl term by term: the GPU path blends the four joint matrices with their
// weights (zero weights included: w * J is 0) and transforms p and n by the blend.
#include "host_skinning.hpp"

#include <algorithm>
#include <cstring>
#include <thread>

namespace figurine::engine {

void skinVertices(const SkinSource& src, std::span<const glm::mat4> joints, std::span<const ActiveMorph> morphs,
                  std::size_t begin, std::size_t end, SkinnedVertex* out) {
  const std::size_t vc = src.vertex_count;
  for (std::size_t v = begin; v < end; ++v) {
    const std::uint8_t* rec = src.base + v * src.stride;
    glm::vec3 p, n;
    std::memcpy(&p, rec + src.position_offset, sizeof p);
    std::memcpy(&n, rec + src.normal_offset, sizeof n);
    for (const ActiveMorph& m : morphs) {
      p += m.weight * glm::vec3(src.morph[m.target * vc + v]);
      n += m.weight * glm::vec3(src.morph[(src.target_count + m.target) * vc + v]);
    }
    if (src.skinned) {
      glm::u16vec4 j;
      glm::vec4 w;
      std::memcpy(&j, rec + src.joints_offset, sizeof j);
      std::memcpy(&w, rec + src.weights_offset, sizeof w);
      // Only the upper 3 rows matter for an affine blend; the fourth row is carried for
      // projective joint matrices, exactly as the shader's mat4 blend.
      glm::mat4 s = w.x * joints[j.x];
      if (w.y != 0.0f) s += w.y * joints[j.y];
      if (w.z != 0.0f) s += w.z * joints[j.z];
      if (w.w != 0.0f) s += w.w * joints[j.w];
      const glm::vec4 q = s * glm::vec4(p, 1.0f);
      p = glm::vec3(q);
      n = glm::mat3(s) * n;
    }
    out[v].position = p;
    out[v].normal = n;
  }
}

void skinMesh(const SkinSource& src, std::span<const glm::mat4> joints, std::span<const ActiveMorph> morphs,
              int threads, SkinnedVertex* out) {
  // A thread start costs tens of microseconds: below ~8k vertices one thread is faster.
  constexpr std::size_t kMinPerThread = 8192;
  const std::size_t n = src.vertex_count;
  const std::size_t parts = std::clamp<std::size_t>(n / kMinPerThread, 1, static_cast<std::size_t>(std::max(threads, 1)));
  if (parts == 1) {
    skinVertices(src, joints, morphs, 0, n, out);
    return;
  }
  std::thread helpers[7];
  const std::size_t used = std::min<std::size_t>(parts, 8);
  for (std::size_t t = 1; t < used; ++t) {
    helpers[t - 1] = std::thread(skinVertices, std::cref(src), joints, morphs, n * t / used, n * (t + 1) / used, out);
  }
  skinVertices(src, joints, morphs, 0, n / used, out);
  for (std::size_t t = 1; t < used; ++t) helpers[t - 1].join();
}

}  // namespace figurine::engine
