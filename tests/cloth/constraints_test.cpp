// Each constraint projection on hand-computed cases.
#include "cloth/constraints.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

constexpr float kTol = 1e-6f;

void expectVec(const glm::vec3& a, const glm::vec3& b, float tol = kTol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(ProjectDistance, RigidEqualMassesMeetHalfway) {
  glm::vec3 a(0, 0, 0), b(2, 0, 0);
  // C = 2 − 1 = 1, Δλ = −1/2; a moves +0.5 along n = (−1,0,0)... i.e. towards b.
  const float dl = projectDistance(a, 1.0f, b, 1.0f, 1.0f, 0.0f);
  EXPECT_NEAR(dl, -0.5f, kTol);
  expectVec(a, {0.5f, 0, 0});
  expectVec(b, {1.5f, 0, 0});
}

TEST(ProjectDistance, UnequalMassesSplitByInverseMass) {
  glm::vec3 a(0, 0, 0), b(0, 3, 0);
  // C = 3 − 1 = 2, w = 1 + 3: a moves 2·1/4 = 0.5, b moves 2·3/4 = 1.5.
  projectDistance(a, 1.0f, b, 3.0f, 1.0f, 0.0f);
  expectVec(a, {0, 0.5f, 0});
  expectVec(b, {0, 1.5f, 0});
}

TEST(ProjectDistance, CompressedPairIsPushedApart) {
  glm::vec3 a(0, 0, 0), b(0, 0, 0.5f);
  projectDistance(a, 1.0f, b, 1.0f, 1.0f, 0.0f);
  expectVec(a, {0, 0, -0.25f});
  expectVec(b, {0, 0, 0.75f});
}

TEST(ProjectDistance, ComplianceSoftensTheCorrection) {
  glm::vec3 a(0, 0, 0), b(2, 0, 0);
  // α̃ = w_i + w_j = 2: Δλ = −1 / 4, each particle moves 0.25 (half the rigid correction).
  projectDistance(a, 1.0f, b, 1.0f, 1.0f, 2.0f);
  expectVec(a, {0.25f, 0, 0});
  expectVec(b, {1.75f, 0, 0});
  // With an accumulated λ = −0.5 ([XPBD] eq. 18): Δλ = (−1 + 2·0.5) / 4 = 0.
  glm::vec3 c(0, 0, 0), d(2, 0, 0);
  EXPECT_NEAR(projectDistance(c, 1.0f, d, 1.0f, 1.0f, 2.0f, -0.5f), 0.0f, kTol);
}

TEST(ProjectDistance, PinnedEndStaysAndOtherTakesAll) {
  glm::vec3 a(0, 0, 0), b(2, 0, 0);
  projectDistance(a, 0.0f, b, 1.0f, 1.0f, 0.0f);
  expectVec(a, {0, 0, 0});
  expectVec(b, {1, 0, 0});
  glm::vec3 c(0, 0, 0), d(2, 0, 0);
  EXPECT_EQ(projectDistance(c, 0.0f, d, 0.0f, 1.0f, 0.0f), 0.0f);
  expectVec(d, {2, 0, 0});
}

TEST(ProjectDistance, CoincidentParticlesAreLeftFinite) {
  glm::vec3 a(1, 1, 1), b(1, 1, 1);
  projectDistance(a, 1.0f, b, 1.0f, 1.0f, 0.0f);
  expectVec(a, {1, 1, 1});
  expectVec(b, {1, 1, 1});
}

TEST(ProjectDistanceBatch, MatchesTheScalarProjection) {
  // Three independent constraints (no shared particle) with different masses and compliances.
  std::vector<glm::vec3> x = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 1, 3}, {5, 5, 5}, {5, 5, 5.2f}};
  std::vector<float> w = {1.0f, 2.0f, 0.0f, 1.0f, 4.0f, 4.0f};
  std::vector<std::uint32_t> ci = {0, 2, 4}, cj = {1, 3, 5};
  std::vector<float> rest = {1.0f, 2.0f, 0.5f}, alpha = {0.0f, 1.0f, 3.0f};
  std::vector<float> inv_den(3);
  for (int k = 0; k < 3; ++k) inv_den[k] = 1.0f / (w[ci[k]] + w[cj[k]] + alpha[k]);
  std::vector<glm::vec3> expected = x;
  for (int k = 0; k < 3; ++k)
    projectDistance(expected[ci[k]], w[ci[k]], expected[cj[k]], w[cj[k]], rest[k], alpha[k]);
  std::vector<float> tmp(12);
  projectDistanceBatch({ci.data(), cj.data(), rest.data(), inv_den.data(), 3}, x.data(), w.data(),
                       tmp.data());
  for (std::size_t k = 0; k < x.size(); ++k) expectVec(x[k], expected[k], 1e-5f);
}

TEST(ProjectTether, OnlyActsBeyondItsLength) {
  glm::vec3 x(0, -0.5f, 0);
  EXPECT_FALSE(projectTether(x, glm::vec3(0), 1.0f));
  expectVec(x, {0, -0.5f, 0});
  glm::vec3 y(0, -3.0f, 4.0f);  // |y| = 5
  EXPECT_TRUE(projectTether(y, glm::vec3(0), 2.5f));
  expectVec(y, {0, -1.5f, 2.0f});
}

TEST(ProjectAttachment, RigidReachesTargetCompliantGoesHalfway) {
  glm::vec3 x(0, 0, 0);
  projectAttachment(x, 2.0f, glm::vec3(1, 2, 3), 0.0f);
  expectVec(x, {1, 2, 3});
  glm::vec3 y(0, 0, 0);
  projectAttachment(y, 2.0f, glm::vec3(1, 2, 3), 2.0f);
  expectVec(y, {0.5f, 1.0f, 1.5f});
  glm::vec3 pinned(0, 0, 0);
  projectAttachment(pinned, 0.0f, glm::vec3(1, 2, 3), 0.0f);
  expectVec(pinned, {0, 0, 0});
}

TEST(FrictionCorrection, StaticRemovesDynamicShortens) {
  // |Δx_t| = 0.01 < μ_s·d = 0.5·0.1: static, the whole tangential motion is removed.
  expectVec(frictionCorrection({0.01f, 0, 0}, 0.1f, 0.5f, 0.4f), {-0.01f, 0, 0});
  // |Δx_t| = 0.1 > μ_s·d = 0.05: dynamic, shortened by μ_k·d = 0.04.
  expectVec(frictionCorrection({0, 0, 0.1f}, 0.1f, 0.5f, 0.4f), {0, 0, -0.04f});
  expectVec(frictionCorrection({0, 0, 0}, 0.1f, 0.5f, 0.4f), {0, 0, 0});
}

TEST(ProjectSphere, PushesToSurfacePlusOffset) {
  glm::vec3 x(0, 0.4f, 0);
  const Contact c = projectSphere(x, glm::vec3(0), 0.5f, 0.003f);
  expectVec(x, {0, 0.503f, 0});
  EXPECT_NEAR(c.depth_m, 0.103f, kTol);
  expectVec(c.normal, {0, 1, 0});
  glm::vec3 out(0, 0.6f, 0);
  EXPECT_EQ(projectSphere(out, glm::vec3(0), 0.5f, 0.003f).depth_m, 0.0f);
  expectVec(out, {0, 0.6f, 0});
  glm::vec3 centre(0, 0, 0);  // at the centre: any direction, but outside and finite
  projectSphere(centre, glm::vec3(0), 0.5f, 0.0f);
  EXPECT_NEAR(glm::length(centre), 0.5f, kTol);
}

TEST(ProjectCapsule, PushesRadiallyFromTheSegment) {
  glm::vec3 x(0.05f, 0.5f, 0);
  projectCapsule(x, glm::vec3(0, 0, 0), glm::vec3(0, 1, 0), 0.1f, 0.0f);
  expectVec(x, {0.1f, 0.5f, 0});
  glm::vec3 cap(0, 1.05f, 0);  // beyond the end: the hemispherical cap
  projectCapsule(cap, glm::vec3(0, 0, 0), glm::vec3(0, 1, 0), 0.1f, 0.0f);
  expectVec(cap, {0, 1.1f, 0});
}

TEST(ClosestPointOnTriangle, EachVoronoiRegion) {
  const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  expectVec(closestPointOnTriangle({-1, -1, 0}, a, b, c), a);
  expectVec(closestPointOnTriangle({2, -0.5f, 0}, a, b, c), b);
  expectVec(closestPointOnTriangle({-0.5f, 3, 0}, a, b, c), c);
  expectVec(closestPointOnTriangle({0.5f, -1, 0}, a, b, c), {0.5f, 0, 0});
  expectVec(closestPointOnTriangle({-1, 0.5f, 0}, a, b, c), {0, 0.5f, 0});
  expectVec(closestPointOnTriangle({1, 1, 0}, a, b, c), {0.5f, 0.5f, 0});
  expectVec(closestPointOnTriangle({0.2f, 0.3f, 5}, a, b, c), {0.2f, 0.3f, 0});
}

// Floor triangle in the XZ plane, front (+Y) by counter-clockwise order seen from above.
const glm::vec3 kA(-1, 0, -1), kB(-1, 0, 3), kC(3, 0, -1);

TEST(ProjectTriangle, ProximityPushesToOffsetAlongNormal) {
  glm::vec3 x(0, 0.001f, 0);
  const Contact c = projectTriangle(x, glm::vec3(0, 0.002f, 0), kA, kB, kC, 0.003f, 0.05f);
  expectVec(x, {0, 0.003f, 0});
  EXPECT_NEAR(c.depth_m, 0.002f, kTol);
  expectVec(c.normal, {0, 1, 0});
  glm::vec3 behind(0, -0.02f, 0);  // slightly behind (inside the body): pushed out
  projectTriangle(behind, behind, kA, kB, kC, 0.003f, 0.05f);
  expectVec(behind, {0, 0.003f, 0});
}

TEST(ProjectTriangle, FastCrossingEndsInFront) {
  // From 1 cm above to 2 m below in one substep (hundreds of m/s): the swept test catches it.
  glm::vec3 x(0.1f, -2.0f, 0.2f);
  const Contact c = projectTriangle(x, glm::vec3(0.1f, 0.01f, 0.2f), kA, kB, kC, 0.003f, 0.05f);
  EXPECT_GT(c.depth_m, 0.0f);
  EXPECT_NEAR(x.y, 0.003f, kTol);
}

TEST(ProjectTriangle, IgnoresFarBehindOutsideAndAbove) {
  glm::vec3 deep(0, -0.2f, 0);  // started behind too: inside the body beyond max depth
  EXPECT_EQ(projectTriangle(deep, deep, kA, kB, kC, 0.003f, 0.05f).depth_m, 0.0f);
  glm::vec3 beside(5, 0.001f, 5);  // beside the triangle
  EXPECT_EQ(projectTriangle(beside, beside, kA, kB, kC, 0.003f, 0.05f).depth_m, 0.0f);
  glm::vec3 above(0, 0.5f, 0);
  EXPECT_EQ(projectTriangle(above, above, kA, kB, kC, 0.003f, 0.05f).depth_m, 0.0f);
  glm::vec3 miss(5, -1, 5);  // crosses the plane outside the triangle
  EXPECT_EQ(projectTriangle(miss, glm::vec3(5, 1, 5), kA, kB, kC, 0.003f, 0.05f).depth_m, 0.0f);
}

TEST(ProjectTriangle, ConvexEdgeLeavesNoGapInTheSkinOffset) {
  // Two triangles meeting at the edge x = 0 (along z) with a 10° convex bend: the left one in
  // the plane y = 0, the right one tilted down. A particle 2 mm above the edge, 0.2 mm to the
  // left of the right triangle's edge plane and 0.1 mm right of the left one's, has its foot
  // outside both triangles by less than its height; it is within the 3 mm skin offset of both
  // planes and must be pushed out by one of them (before, it fell through the offset unopposed).
  const float t = 10.0f * 3.14159265f / 180.0f;
  const glm::vec3 a(0, 0, -1), b(0, 0, 1);
  const glm::vec3 left(-1, 0, 0), right(std::cos(t), -std::sin(t), 0);
  const TriangleFrame fl = makeTriangleFrame(b, a, left);   // front +Y
  const TriangleFrame fr = makeTriangleFrame(a, b, right);  // front up and to the right
  ASSERT_GT(fl.n.y, 0.99f);
  ASSERT_GT(fr.n.y, 0.98f);
  ASSERT_GT(fr.n.x, 0.1f);
  glm::vec3 x(0.0001f, 0.002f, 0.0f);
  ASSERT_LT(glm::dot(x - fl.a, fl.e_ab), 0.0f);  // outside the left triangle
  ASSERT_FALSE(footInsideTriangle(fl, x));
  const Contact c = projectTriangle(x, x, fl, 0.003f, 0.05f);
  EXPECT_NEAR(c.depth_m, 0.001f, kTol);
  EXPECT_NEAR(x.y, 0.003f, kTol);
  // Far outside (more than its height): still ignored.
  glm::vec3 beside(0.01f, 0.002f, 0.0f);
  EXPECT_EQ(projectTriangle(beside, beside, fl, 0.003f, 0.05f).depth_m, 0.0f);
  // Behind the plane the tolerance stays tight (the neighbour owns that particle).
  glm::vec3 behind(0.0001f, -0.002f, 0.0f);
  EXPECT_EQ(projectTriangle(behind, behind, fl, 0.003f, 0.05f).depth_m, 0.0f);
}

}  // namespace
}  // namespace figurine::cloth
