// Rules shared by the two pool sources, the procedural generator (pool_generator.cpp) and the
// MakeHuman importer (makehuman.cpp): ANSUR II figures and the geometric rules that place
// landmarks. Internal to the avatar module.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "avatar/measurement.hpp"
#include "avatar/pool.hpp"

namespace figurine::avatar::rules {

/// ANSUR II training-split 2nd, 50th and 98th percentiles of `column` for `sex`, millimetres
/// (Gordon et al. 2014). All zero for a column the table does not hold.
std::array<double, 3> ansurPercentilesMm(Sex sex, std::string_view column);
/// The median of `column` in metres (0 when the table does not hold it).
double ansurMedianM(Sex sex, std::string_view column);

/// Which side of the figurine: its own left is +X.
enum class Side { kLeft, kRight };

/// The vertex whose dominant bone is one of `bones`, on the outer face of the figurine's `side`
/// (x > 0 for the left, and its normal within about 25 degrees of pointing away from the
/// midline) whose height is closest to `y` (metres); ties go to the more lateral vertex.
/// `accept` (optional) filters the candidates. Returns 0 when no vertex qualifies.
std::uint32_t lateralVertexNear(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                const std::vector<int>& dominant_bone, const std::vector<int>& bones, Side side,
                                double y, const std::function<bool(std::size_t)>& accept);

/// Which part of the body a vertex belongs to, for its area (see assignVertexAreas).
enum class Limb { kTrunk, kArm, kLeg };

/// Appends the body areas b_i (Grabbe 2003 §4.2.1.3) of a humanoid pool with the standard planes
/// (hip, waist, chest, shoulder, neck, head; per side upper_arm, forearm, wrist, hand, thigh,
/// lower_thigh, calf, ankle): along each chain, the span between two consecutive planes. Bones are
/// looked up by their humanoid names (humanoidBoneNames); `hand_with_thumb` adds thumb_01 to the
/// hand areas. Fails naming the first bone or plane the pool lacks.
core::Status addStandardAreas(Pool& pool, bool hand_with_thumb);

/// Eq. 10: assigns every vertex of `positions` to exactly one of the standard areas, by the side
/// of the chain's planes it lies on. `classify(i)` says which limb vertex i belongs to and on
/// which side (the trunk's side is unused). Needs addStandardAreas first.
void assignVertexAreas(Pool& pool, const std::vector<glm::vec3>& positions,
                       const std::function<std::pair<Limb, Side>(std::size_t)>& classify);

}  // namespace figurine::avatar::rules
