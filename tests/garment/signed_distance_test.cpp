// Inside/outside signs of the exact distance checks (garment::layerPenetration,
// garment::signedDistanceToBody) beside a crease: a steep roof whose two faces turn by 143°.
// A point just outside the ridge has its closest point on the ridge, at the same distance from
// both faces; signed by the normal of whichever face was found first, a point leaning towards
// the other face came out inside (by that face's plane). The angle-weighted pseudonormal
// (Bærentzen & Aanæs 2005) of the ridge edge is the sum of both face normals and signs it
// outside.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "garment/drape.hpp"

namespace figurine::garment {
namespace {

constexpr float kPi = 3.14159265f;
constexpr float kHalfWidth_m = 0.1f;  // eaves at z = ±0.1 m
constexpr float kDrop_m = 0.3f;       // eaves 0.3 m below the ridge (faces' normals 143° apart)
constexpr float kGap_m = 0.005f;      // how far the test points lie from the ridge

// The roof: ridge along x at y = 0 from x = -0.1 to 0.1 m, two faces of two triangles each,
// counter-clockwise seen from outside (normals (0, 1, ∓3)/√10).
std::vector<glm::vec3> roofPositions() {
  return {{-0.1f, 0.0f, 0.0f},     {0.1f, 0.0f, 0.0f},                  // ridge r0, r1
          {-0.1f, -kDrop_m, -kHalfWidth_m}, {0.1f, -kDrop_m, -kHalfWidth_m},  // eave a0, a1
          {-0.1f, -kDrop_m, kHalfWidth_m},  {0.1f, -kDrop_m, kHalfWidth_m}};  // eave b0, b1
}
const std::vector<std::uint32_t> kRoofTriangles = {0, 1, 3, 0, 3, 2, 0, 4, 5, 0, 5, 1};

// A "garment" of the given positions (one flat panel, no seams; triangles may be empty).
DrapedGarment garmentOf(const std::vector<glm::vec3>& x, const std::vector<std::uint32_t>& triangles) {
  DrapedGarment g;
  g.positions_m = x;
  g.mesh.triangles = triangles;
  for (std::uint32_t v = 0; v < x.size(); ++v) {
    g.mesh.points_cm.emplace_back(x[v].x * 100.0f, x[v].z * 100.0f);
    g.mesh.panel.push_back(0);
    g.mesh.on_boundary.push_back(1);
    g.weld.push_back(v);
  }
  g.welded_count = static_cast<std::uint32_t>(x.size());
  return g;
}

// Points kGap_m off the ridge, in directions inside the ridge's normal cone (between the two
// face normals, ±71.6° from +y), leaning to either face, along the middle of the ridge.
std::vector<glm::vec3> pointsOutsideTheRidge() {
  std::vector<glm::vec3> out;
  for (float x : {-0.05f, -0.02f, 0.0f, 0.03f, 0.06f})
    for (float deg : {-65.0f, -50.0f, -30.0f, 30.0f, 50.0f, 65.0f}) {
      const float a = deg * kPi / 180.0f;
      out.push_back(glm::vec3(x, 0.0f, 0.0f) + kGap_m * glm::vec3(0.0f, std::cos(a), std::sin(a)));
    }
  return out;
}

TEST(SignedDistance, LayerCheckSignsPointsBesideACreaseByThePseudonormal) {
  const DrapedGarment roof = garmentOf(roofPositions(), kRoofTriangles);
  const std::vector<glm::vec3> outside = pointsOutsideTheRidge();
  // Their closest point really is the ridge: each lies beyond both faces' planes' feet.
  const glm::vec3 na = glm::normalize(glm::vec3(0.0f, 1.0f, -kDrop_m / kHalfWidth_m));
  const glm::vec3 nb = glm::normalize(glm::vec3(0.0f, 1.0f, kDrop_m / kHalfWidth_m));
  ASSERT_LT(glm::dot(na, nb), 0.0f) << "the crease must turn by more than 90° for one normal to fail";
  // One normal signs some of them inside (which ones depends on the face found first).
  int behind_one_face = 0;
  for (const glm::vec3& p : outside) behind_one_face += glm::dot(p, na) < 0.0f || glm::dot(p, nb) < 0.0f;
  ASSERT_EQ(behind_one_face, static_cast<int>(outside.size()));

  const DrapedGarment outer = garmentOf(outside, {});
  const LayerPenetration lp = layerPenetration(outer, roof, 0.001f);
  EXPECT_EQ(lp.checked, outside.size());
  EXPECT_EQ(lp.inside, 0u) << "points " << kGap_m * 1000 << " mm outside the ridge counted inside, deepest "
                           << lp.max_depth_mm << " mm (vertex " << lp.deepest_vertex << ")";

  // Control: points under the ridge, inside the roof, are inside.
  std::vector<glm::vec3> under;
  for (float x : {-0.04f, 0.0f, 0.04f}) under.emplace_back(x, -0.02f, 0.0f);
  const LayerPenetration in = layerPenetration(garmentOf(under, {}), roof, 0.001f);
  EXPECT_EQ(in.inside, under.size());
  EXPECT_GT(in.max_depth_mm, 1.0f);
}

TEST(SignedDistance, BodyDistanceBesideACreaseIsPositiveOutside) {
  Body body;
  body.positions_m = roofPositions();
  body.triangles = kRoofTriangles;
  const std::vector<glm::vec3> outside = pointsOutsideTheRidge();
  const std::vector<float> d = signedDistanceToBody(body, outside);
  ASSERT_EQ(d.size(), outside.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    EXPECT_NEAR(d[i], kGap_m, 1e-5f) << "point " << i << " (" << outside[i].x << ", " << outside[i].y << ", "
                                     << outside[i].z << ")";
  // Inside under the ridge: negative, by the distance to the nearer face.
  const std::vector<float> in = signedDistanceToBody(body, {glm::vec3(0.0f, -0.02f, 0.0f)});
  EXPECT_LT(in[0], 0.0f);
}

}  // namespace
}  // namespace figurine::garment
