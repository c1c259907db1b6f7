// The procedural default pool: a quad control cage of a whole human body driven by ANSUR II
// (training split) percentiles, Catmull-Clark subdivided twice, calibrated so that the girth at
// every cutting plane matches its target. Deterministic: the same options give the same bytes.
#pragma once

#include <string>
#include <vector>

#include "avatar/pool.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// Options of the generator; the defaults make the committed pools.
struct PoolGeneratorOptions {
  Sex sex = Sex::kFemale;
  int subdivision_levels = 2;    ///< 1..3; 2 gives ~25k vertices
  int calibration_iterations = 16;
};

/// Builds the female or male default pool (members thin, average, thick).
core::Result<Pool> generateDefaultPool(const PoolGeneratorOptions& options);

/// A girth target of the generator: the ANSUR II figure a plane is calibrated to, per member.
struct GirthTarget {
  std::string plane;
  std::string measurement;
  double thin_cm = 0, average_cm = 0, thick_cm = 0;
};
/// The targets used for `sex` (from ANSUR II training-split percentiles, see pool_generator.cpp).
std::vector<GirthTarget> girthTargets(Sex sex);

}  // namespace figurine::avatar
