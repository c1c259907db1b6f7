// Engine-internal: morph targets and linear-blend skinning on the host, for devices where the
// "GPU" is the CPU (lavapipe). Same formula as shaders/common/skin.glsl, so both paths give the
// same image: p' = sum_k w_k J_k (p + sum_t m_t dp_t), n' = mat3(sum_k w_k J_k) (n + sum_t m_t dn_t)
// (glTF 2.0 §3.7.2.2 and §3.7.3, four influences).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/gtc/type_precision.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace figurine::engine {

/// A skinned vertex as the host path hands it to the device (vertex binding 1).
struct SkinnedVertex {
  glm::vec3 position;
  glm::vec3 normal;
};

/// One active morph target: its index and weight.
struct ActiveMorph {
  std::uint32_t target = 0;
  float weight = 0.0f;
};

/// The rest data of a mesh, read with a byte stride (the renderer's interleaved vertex records).
struct SkinSource {
  const std::uint8_t* base = nullptr;  ///< first vertex record
  std::size_t stride = 0;              ///< bytes from one record to the next
  std::size_t position_offset = 0, normal_offset = 0, joints_offset = 0, weights_offset = 0;
  std::size_t vertex_count = 0;
  bool skinned = false;                ///< joints/weights are used (else only morphs)
  /// Morph deltas `[t * vertex_count + v]`: positions of every target, then normals (xyz of vec4).
  const glm::vec4* morph = nullptr;
  std::uint32_t target_count = 0;
};

/// Skins vertices [begin, end) of `src` into `out[begin, end)`. `joints` holds every joint's
/// skinning matrix (joint indices were clamped below its size at mesh creation).
void skinVertices(const SkinSource& src, std::span<const glm::mat4> joints, std::span<const ActiveMorph> morphs,
                  std::size_t begin, std::size_t end, SkinnedVertex* out);

/// skinVertices over the whole mesh, split over up to `threads` threads (the caller is one of them;
/// small meshes stay on the caller).
void skinMesh(const SkinSource& src, std::span<const glm::mat4> joints, std::span<const ActiveMorph> morphs,
              int threads, SkinnedVertex* out);

}  // namespace figurine::engine
