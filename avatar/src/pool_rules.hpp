// Rules shared by the two pool sources, the procedural generator (pool_generator.cpp) and the
// MakeHuman importer (makehuman.cpp): ANSUR II figures and the geometric rules that place
// landmarks. Internal to the avatar module.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "avatar/measurement.hpp"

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

}  // namespace figurine::avatar::rules
