#include "avatar/skinning.hpp"

#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace figurine::avatar {
namespace {

bool finiteMat(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

}  // namespace

core::Status skinningMatrices(const Skeleton& skeleton, std::span<const glm::mat4> model,
                              std::span<glm::mat4> out) {
  const std::size_t n = skeleton.bones.size();
  if (model.size() != n || out.size() != n)
    return core::Status::invalidArgument("skinning matrices: " + std::to_string(model.size()) +
                                         " model matrices and " + std::to_string(out.size()) +
                                         " outputs for " + std::to_string(n) + " bones");
  for (std::size_t i = 0; i < n; ++i)
    out[i] = glm::translate(model[i], -skeleton.bones[i].head_m);
  return core::Status::ok();
}

core::Status toDualQuats(std::span<const glm::mat4> matrices, std::span<DualQuat> out) {
  if (matrices.size() != out.size())
    return core::Status::invalidArgument("dual quaternions: " + std::to_string(matrices.size()) +
                                         " matrices for " + std::to_string(out.size()) +
                                         " outputs");
  for (std::size_t i = 0; i < matrices.size(); ++i)
    if (!finiteMat(matrices[i]))
      return core::Status::invalidArgument("dual quaternions: matrix " + std::to_string(i) +
                                           " is not finite");
  for (std::size_t i = 0; i < matrices.size(); ++i) {
    const glm::mat4& m = matrices[i];
    // Remove scale column by column so quat_cast sees a rotation.
    glm::mat3 r(glm::normalize(glm::vec3(m[0])), glm::normalize(glm::vec3(m[1])),
                glm::normalize(glm::vec3(m[2])));
    const glm::quat qr = glm::normalize(glm::quat_cast(r));
    const glm::vec3 t(m[3]);
    // q_d = 0.5 (0, t) q_r (Kavan 2008, eq. 1).
    const glm::quat qd = 0.5f * (glm::quat(0.0f, t.x, t.y, t.z) * qr);
    out[i] = DualQuat{qr, qd};
  }
  return core::Status::ok();
}

core::Status SkinningJob::run() const {
  const std::size_t n = in_positions.size();
  if (joints.size() != n || weights.size() != n || out_positions.size() != n)
    return core::Status::invalidArgument(
        "skinning: " + std::to_string(n) + " positions need as many joints (" +
        std::to_string(joints.size()) + "), weights (" + std::to_string(weights.size()) +
        ") and outputs (" + std::to_string(out_positions.size()) + ")");
  if (in_normals.size() != out_normals.size() || (!in_normals.empty() && in_normals.size() != n))
    return core::Status::invalidArgument("skinning: normals in (" +
                                         std::to_string(in_normals.size()) + ") and out (" +
                                         std::to_string(out_normals.size()) +
                                         ") must both be empty or one per position");
  const std::size_t joint_count =
      method == SkinningMethod::kLinear ? joint_matrices.size() : joint_dual_quats.size();
  if (joint_count == 0)
    return core::Status::invalidArgument(std::string("skinning: no joint ") +
                                         (method == SkinningMethod::kLinear ? "matrices"
                                                                            : "dual quaternions"));
  for (std::size_t v = 0; v < n; ++v)
    for (int k = 0; k < 4; ++k)
      if (weights[v][k] != 0.0f && joints[v][k] >= joint_count)
        return core::Status::invalidArgument("skinning: vertex " + std::to_string(v) +
                                             " joint " + std::to_string(joints[v][k]) +
                                             " must be below the joint count " +
                                             std::to_string(joint_count));
  const bool with_normals = !in_normals.empty();
  if (method == SkinningMethod::kLinear) {
    for (std::size_t v = 0; v < n; ++v) {
      // LBS: blend the matrices, then transform once (same result as blending the points).
      glm::mat4 m(0.0f);
      for (int k = 0; k < 4; ++k) {
        const float w = weights[v][k];
        if (w != 0.0f) m += w * joint_matrices[joints[v][k]];
      }
      out_positions[v] = glm::vec3(m * glm::vec4(in_positions[v], 1.0f));
      if (with_normals) {
        // Rigid joints with uniform scale: the upper 3x3 maps normals up to length.
        const glm::vec3 nn = glm::mat3(m) * in_normals[v];
        const float len = glm::length(nn);
        out_normals[v] = len > 1e-20f ? nn / len : in_normals[v];
      }
    }
    return core::Status::ok();
  }
  for (std::size_t v = 0; v < n; ++v) {
    // Dual-quaternion linear blending (Kavan 2008, §4): flip influences onto the hemisphere of
    // the first one, sum, normalise by the real part's norm.
    glm::quat br(0, 0, 0, 0), bd(0, 0, 0, 0);
    glm::quat pivot(1, 0, 0, 0);
    bool have_pivot = false;
    for (int k = 0; k < 4; ++k) {
      const float w = weights[v][k];
      if (w == 0.0f) continue;
      const DualQuat& dq = joint_dual_quats[joints[v][k]];
      if (!have_pivot) {
        pivot = dq.real;
        have_pivot = true;
      }
      const float s = glm::dot(pivot, dq.real) < 0.0f ? -w : w;
      br += s * dq.real;
      bd += s * dq.dual;
    }
    const float len = glm::length(br);
    if (!have_pivot || len < 1e-12f) {
      out_positions[v] = in_positions[v];
      if (with_normals) out_normals[v] = in_normals[v];
      continue;
    }
    br = br / len;
    bd = bd / len;
    // Translation t = 2 q_d q_r* (Kavan 2008, eq. 1 inverted).
    const glm::quat tq = 2.0f * (bd * glm::conjugate(br));
    out_positions[v] = br * in_positions[v] + glm::vec3(tq.x, tq.y, tq.z);
    if (with_normals) out_normals[v] = glm::normalize(br * in_normals[v]);
  }
  return core::Status::ok();
}

}  // namespace figurine::avatar
