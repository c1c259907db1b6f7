// Catmull-Clark subdivision and the closed-manifold check on a cube (hand-computed counts).
#include <gtest/gtest.h>

#include "avatar/subdivision.hpp"

namespace figurine::avatar {
namespace {

QuadMesh cube() {
  QuadMesh m;
  m.stride = 4;  // xyz + one extra attribute
  for (int i = 0; i < 8; ++i) {
    m.attributes.push_back(float(i & 1));
    m.attributes.push_back(float((i >> 1) & 1));
    m.attributes.push_back(float((i >> 2) & 1));
    m.attributes.push_back(1.0f);
  }
  m.quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return m;
}

TEST(Subdivision, CubeCountsAndManifold) {
  QuadMesh m = cube();
  ASSERT_TRUE(checkClosedManifold(m.vertexCount(), m.quads).isOk());
  core::Result<QuadMesh> s = catmullClark(m);
  ASSERT_TRUE(s.isOk()) << s.status().message();
  EXPECT_EQ(s->vertexCount(), 8u + 12u + 6u);  // V + E + F
  EXPECT_EQ(s->quads.size(), 24u);
  EXPECT_TRUE(checkClosedManifold(s->vertexCount(), s->quads).isOk());
}

TEST(Subdivision, StencilsAreAffine) {
  // A constant attribute stays constant; the centroid of a symmetric cube is kept.
  core::Result<QuadMesh> s = catmullClark(cube());
  ASSERT_TRUE(s.isOk());
  double cx = 0;
  for (std::size_t i = 0; i < s->vertexCount(); ++i) {
    EXPECT_FLOAT_EQ(s->attributes[i * 4 + 3], 1.0f);
    cx += s->attributes[i * 4];
  }
  EXPECT_NEAR(cx / s->vertexCount(), 0.5, 1e-6);
  // Corner 0 at the origin, valence 3: F = mean of the face centres = (1/3, 1/3, 1/3),
  // R = mean of the edge midpoints = (1/6, 1/6, 1/6); (F + 2R + 0 P) / 3 = 2/9 per axis.
  EXPECT_NEAR(s->attributes[0], 2.0 / 9.0, 1e-6);
}

TEST(Subdivision, RejectsOpenAndBadMeshes) {
  QuadMesh m = cube();
  m.quads.pop_back();
  EXPECT_FALSE(catmullClark(m).isOk());
  QuadMesh bad = cube();
  bad.quads[0][0] = 42;
  EXPECT_FALSE(catmullClark(bad).isOk());
  QuadMesh flipped = cube();
  std::swap(flipped.quads[0][1], flipped.quads[0][3]);
  EXPECT_FALSE(checkClosedManifold(flipped.vertexCount(), flipped.quads).isOk());
  QuadMesh stride = cube();
  stride.attributes.pop_back();
  EXPECT_FALSE(catmullClark(stride).isOk());
}

}  // namespace
}  // namespace figurine::avatar
