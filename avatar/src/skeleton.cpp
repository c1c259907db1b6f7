#include "avatar/skeleton.hpp"

#include <cmath>
#include <set>

#include <glm/geometric.hpp>

namespace figurine::avatar {

int Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == name) return static_cast<int>(i);
  return -1;
}

core::Status Skeleton::validate() const {
  if (bones.empty()) return core::Status::invalidArgument("skeleton: no bones");
  std::set<std::string> names;
  for (std::size_t i = 0; i < bones.size(); ++i) {
    const Bone& b = bones[i];
    const std::string where = "bone " + std::to_string(i) + " '" + b.name + "'";
    if (b.name.empty()) return core::Status::invalidArgument(where + ": name must not be empty");
    if (!names.insert(b.name).second)
      return core::Status::invalidArgument(where + ": name must be unique");
    if (b.parent >= static_cast<int>(i) || b.parent < -1)
      return core::Status::invalidArgument(where + ": parent = " + std::to_string(b.parent) +
                                           " must be -1 or an earlier bone");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(b.head_m[k]) || !std::isfinite(b.tail_m[k]))
        return core::Status::invalidArgument(where + ": head and tail must be finite");
    if (glm::length(b.direction()) < 1e-5f)
      return core::Status::invalidArgument(where + ": length must be above 0.01 mm");
  }
  return core::Status::ok();
}

const std::vector<std::string>& humanoidBoneNames() {
  static const std::vector<std::string> kNames = {
      "pelvis",     "spine_01",   "spine_02",  "spine_03",   "neck_01",    "head",
      "clavicle_l", "upperarm_l", "lowerarm_l", "hand_l",    "thumb_01_l", "clavicle_r",
      "upperarm_r", "lowerarm_r", "hand_r",    "thumb_01_r", "thigh_l",    "calf_l",
      "foot_l",     "ball_l",     "thigh_r",   "calf_r",     "foot_r",     "ball_r"};
  return kNames;
}

}  // namespace figurine::avatar
