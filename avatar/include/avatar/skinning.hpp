// CPU skinning: linear blend skinning (the reference the GPU path is checked against) and
// optional dual-quaternion skinning, as allocation-free jobs over spans. A caller splits a mesh
// into vertex ranges (sub-spans) to run them on several threads.
#pragma once

#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_precision.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "avatar/skeleton.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// A unit dual quaternion q_r + eps q_d for a rigid transform (rotation q_r, translation t with
/// q_d = 0.5 (0, t) q_r; Kavan et al. 2008, "Geometric skinning with approximate dual quaternion
/// blending", §3).
struct DualQuat {
  glm::quat real{1.0f, 0.0f, 0.0f, 0.0f};
  glm::quat dual{0.0f, 0.0f, 0.0f, 0.0f};
};

/// Skinning matrices K_j = M_j * B_j^-1 for our skeletons, whose bind matrix is T(head_j) (pool
/// inverse bind matrices are T(-head_j), see pool_io.cpp). Spans: one entry per bone.
core::Status skinningMatrices(const Skeleton& skeleton, std::span<const glm::mat4> model,
                              std::span<glm::mat4> out);

/// Converts rigid skinning matrices to dual quaternions (scale and shear are dropped: DQS
/// represents rotation + translation only). Fails on a non-finite matrix.
core::Status toDualQuats(std::span<const glm::mat4> matrices, std::span<DualQuat> out);

/// Which blending the SkinningJob applies.
enum class SkinningMethod {
  kLinear,          ///< LBS: v' = sum_i w_i K_i v (Magnenat-Thalmann 1988; the reference)
  kDualQuaternion,  ///< DLB: normalised sum_i w_i dq_i with hemisphere alignment (Kavan 2008)
};

/// Skins positions (and normals, if given) of one vertex range. Weights are used as stored
/// (core::Mesh::validate guarantees they sum to 1); joint indices must be below the number of
/// joint transforms. run() checks every size and index before writing anything.
struct SkinningJob {
  SkinningMethod method = SkinningMethod::kLinear;
  std::span<const glm::mat4> joint_matrices;   ///< kLinear: K_j per joint
  std::span<const DualQuat> joint_dual_quats;  ///< kDualQuaternion: dq_j per joint
  std::span<const glm::vec3> in_positions;
  std::span<const glm::vec3> in_normals;       ///< empty, or one per position
  std::span<const glm::u16vec4> joints;        ///< one per position
  std::span<const glm::vec4> weights;          ///< one per position
  std::span<glm::vec3> out_positions;          ///< one per position; may not alias inputs
  std::span<glm::vec3> out_normals;            ///< empty iff in_normals is empty; re-normalised
  core::Status run() const;
};

}  // namespace figurine::avatar
