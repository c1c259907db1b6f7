#include "core/mesh.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace figurine::core {
namespace {

Mesh triangle() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.indices = {0, 1, 2};
  return m;
}

TEST(Mesh, ValidTriangleValidates) { EXPECT_TRUE(triangle().validate().isOk()); }

TEST(Mesh, RejectsOutOfRangeIndex) {
  Mesh m = triangle();
  m.indices[2] = 7;
  Status s = m.validate();
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("= 7"), std::string::npos);
}

TEST(Mesh, RejectsNonFinitePosition) {
  Mesh m = triangle();
  m.positions[1].y = std::nanf("");
  EXPECT_FALSE(m.validate().isOk());
}

TEST(Mesh, RejectsUnnormalisedWeights) {
  Mesh m = triangle();
  m.joints.assign(3, glm::u16vec4(0));
  m.weights.assign(3, glm::vec4(0.5f, 0.2f, 0, 0));
  EXPECT_FALSE(m.validate().isOk());
  m.weights.assign(3, glm::vec4(0.5f, 0.5f, 0, 0));
  EXPECT_TRUE(m.validate().isOk());
}

TEST(Mesh, NormalsPointOutOfCounterClockwiseFace) {
  Mesh m = triangle();
  computeVertexNormals(m);
  for (const auto& n : m.normals) {
    EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  }
}

}  // namespace
}  // namespace figurine::core
