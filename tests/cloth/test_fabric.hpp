// The cloth tests' fabrics: a grid of particles (cloth::gridFabricDesc), built and shared the way
// instances take it, with a test failure recorded if the build fails.
#pragma once

#include <memory>
#include <utility>

#include <gtest/gtest.h>

#include "cloth/fabric.hpp"

namespace figurine::cloth {

/// A cols x rows grid of w_m x d_m metres at `density` kg/m².
inline std::shared_ptr<const Fabric> gridFabric(int cols, int rows, float w_m, float d_m, float density = 0.2f) {
  auto f = Fabric::build(gridFabricDesc(cols, rows, w_m, d_m, density));
  EXPECT_TRUE(f.isOk()) << f.status().message();
  return std::make_shared<const Fabric>(std::move(f).value());
}

/// A square n x n grid of size_m x size_m metres.
inline std::shared_ptr<const Fabric> gridFabric(int n, float size_m, float density = 0.2f) {
  return gridFabric(n, n, size_m, size_m, density);
}

}  // namespace figurine::cloth
