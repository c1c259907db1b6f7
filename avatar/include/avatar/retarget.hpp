// Retargeting BVH motion capture onto our skeletons.
//
// Method (world-orientation transfer with rest-pose alignment; the approach of Monzani et al.
// 2000, "Using an intermediate skeleton and inverse kinematics for motion retargeting", §3,
// reduced to orientations): for every mapped bone b <- BVH joint j,
//   A_b      = the shortest rotation taking our rest bone direction (tail - head) onto the BVH
//              rest direction of j (from j to its tip joint, all channels zero: the BVH T-pose);
//   W_b(t)   = G_j(t) * A_b, with G_j(t) the world rotation of j in frame t (product of the
//              local rotations down the BVH chain);
//   q_b(t)   = W_parent(b)(t)^-1 * W_b(t), the local rotation our rest-relative pose needs.
// So the world direction of every mapped bone equals the BVH bone's, whatever the two rest poses
// are (our A-pose vs the CMU T-pose), and an unmapped bone simply follows its parent. Bones are
// only rotated: their lengths stay those of the target skeleton. Root motion: the BVH root
// position is scaled by legLengthM(target) / (BVH thigh + shin length), made relative to the
// first frame on the floor plane (x, z) and to our pelvis rest height, and stored as the root's
// translation offset with reference_leg_length_m = legLengthM(target).
//
// Twist alignment. A_b only aligns directions; the shortest rotations of a bone and of its parent
// differ in roll, so in the BVH rest pose the local rotation A_parent^-1 A_b holds a twist about
// the bone's own axis (measured on CMU 12_03: about 10 deg on the upper arms, 17 deg on the feet,
// 8 deg on the clavicles) that shows as skin twisted against its parent in every frame. With
// RetargetOptions::align_twist, A_b is replaced (parents first) by A_b T_b^-1, where T_b is the
// twist about our rest bone direction d_b in the swing-twist decomposition q = S T of the rest
// local rotation (swingTwist below): directions are unchanged (T_b fixes d_b), and the BVH rest
// pose maps to local rotations that are pure swings.
#pragma once

#include <string>
#include <vector>

#include "avatar/animation.hpp"
#include "avatar/bvh.hpp"
#include "avatar/skeleton.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// One entry of a bone map: our bone <- a BVH joint, whose rest direction points at `bvh_tip`.
struct BoneMapEntry {
  std::string bone;      ///< our bone name (humanoidBoneNames)
  std::string bvh;       ///< BVH joint whose world rotation drives the bone
  /// BVH joint at the end of that bone. Empty: the first child, descending through children at
  /// zero distance, else the End Site. "-": no rest alignment (A_b = identity; used for the
  /// root, whose up and forward axes agree in both skeletons: Y up, +Z forward, +X left).
  std::string bvh_tip;
};

/// A bone map plus the BVH joints that measure the source leg (hip, knee, ankle).
struct BoneMap {
  std::string name;
  std::vector<BoneMapEntry> entries;
  std::string root_bvh;                 ///< BVH joint whose position is the root motion ("Hips")
  std::string bvh_hip, bvh_knee, bvh_ankle;  ///< for the source leg length
};

/// The map from MakeHuman's cmu_mb skeleton (CMU BVH conversion names) to our humanoid bones:
///   pelvis<-Hips (no alignment); spine_01<-LowerBack (tip Spine); spine_02<-Spine; spine_03<-Spine1 (a zero-length
///   joint at the neck base in cmu_mb; tip Neck1);
///   neck_01<-Neck1 (tip Head); head<-Head; clavicle<-Left/RightShoulder (tip Left/RightArm);
///   upperarm<-Left/RightArm; lowerarm<-Left/RightForeArm; hand<-Left/RightHand (tip the
///   finger joint); thumb_01<-L/RThumb; thigh<-Left/RightUpLeg; calf<-Left/RightLeg;
///   foot<-Left/RightFoot; ball<-Left/RightToeBase. Neck, L/RHipJoint and the finger-base joints
///   are intermediate and only contribute through the world rotations.
const BoneMap& cmuBoneMap();

/// Options of retargetBvh.
struct RetargetOptions {
  float start_s = 0.0f;     ///< first source time used
  float duration_s = 0.0f;  ///< 0 = to the end of the file
  /// Output key rate; 0 = the source frame rate (120 fps for CMU). Lower rates resample by
  /// slerp between source frames.
  float fps = 30.0f;
  bool root_motion = true;  ///< false: keep the pelvis at its rest position (in place)
  /// Remove the rest-pose twist of the alignment (see "Twist alignment" above).
  bool align_twist = true;
  std::string name = "mocap";
};

/// Swing-twist decomposition of a rotation about `axis` (non-zero, any length): q = swing * twist
/// with twist a rotation about `axis` and swing a rotation about an axis perpendicular to it
/// (twist = the normalised projection of q's vector part onto the axis, with q's scalar part;
/// Dobrowolski 2015, "Swing-twist decomposition in Clifford algebra", arXiv:1506.05481, eq. 4).
/// When q turns `axis` by 180 degrees the twist is undefined and the identity is returned.
struct SwingTwist {
  glm::quat swing{1.0f, 0.0f, 0.0f, 0.0f};
  glm::quat twist{1.0f, 0.0f, 0.0f, 0.0f};
  float twist_rad = 0.0f;  ///< signed twist angle about `axis`, (-pi, pi]
};
SwingTwist swingTwist(const glm::quat& q, const glm::vec3& axis);

/// Retargets `motion` onto `target` with `map`. Fails when a map joint is missing in the BVH,
/// a map bone is missing in the target, the source leg has zero length, or the time range is
/// empty. The clip has linear rotation tracks for every mapped bone and a translation track for
/// the root.
core::Result<Clip> retargetBvh(const BvhMotion& motion, const Skeleton& target,
                               const BoneMap& map = cmuBoneMap(), const RetargetOptions& options = {});

}  // namespace figurine::avatar
