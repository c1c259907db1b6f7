// The skeleton of a figurine: a tree of bones with rest head and tail positions in metres.
// Bone names follow the Unreal Engine mannequin convention, which most game engines and
// retargeting tools recognise: pelvis, spine_01..03, neck_01, head, and per side (suffix _l/_r,
// the figurine's own left/right) clavicle, upperarm, lowerarm, hand, thumb_01, thigh, calf, foot,
// ball (the toes).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/status.hpp"

namespace figurine::avatar {

/// One bone: a segment from head (the joint it rotates about) to tail, in metres.
/// Its direction vector v_r(s_i) = tail - head has the bone length as its norm (Grabbe 2003, §4.1).
struct Bone {
  std::string name;
  int parent = -1;        ///< index into Skeleton::bones, -1 for the root; parents come first
  glm::vec3 head_m{0.0f};
  glm::vec3 tail_m{0.0f};

  glm::vec3 direction() const { return tail_m - head_m; }
};

/// A tree of bones in rest pose (parents before children).
struct Skeleton {
  std::vector<Bone> bones;

  /// Index of the bone called `name`, or -1.
  int find(std::string_view name) const;
  /// Checks names (unique, non-empty), parent order, finiteness and non-zero lengths.
  core::Status validate() const;
};

/// The standard humanoid bone names of a Figurine pool, in file order.
const std::vector<std::string>& humanoidBoneNames();

}  // namespace figurine::avatar
