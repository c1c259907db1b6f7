// Convex hull, perimeter and extent (Grabbe 2003, eqs. 12-14) on hand-computed cases.
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "avatar/hull.hpp"

namespace figurine::avatar {
namespace {

constexpr double kTol = 1e-5;

TEST(Hull, SquareWithInteriorAndCollinearPoints) {
  std::vector<glm::vec2> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5f, 0.5f}, {0.5f, 0}, {0, 0.25f}, {1, 1}};
  std::vector<glm::vec2> h = convexHull(pts);
  EXPECT_EQ(h.size(), 4u);
  EXPECT_NEAR(polygonPerimeter(h), 4.0, kTol);
  EXPECT_NEAR(extentAlong(h, {1, 0}), 1.0, kTol);
  const float s = std::sqrt(0.5f);
  EXPECT_NEAR(extentAlong(h, {s, s}), std::sqrt(2.0), kTol);
}

TEST(Hull, CircleApproachesTwoPiR) {
  std::vector<glm::vec2> pts;
  const double r = 0.15;
  for (int i = 0; i < 720; ++i) {
    const double a = 2 * std::numbers::pi * i / 720;
    pts.push_back({float(r * std::cos(a)), float(r * std::sin(a))});
    pts.push_back({float(0.5 * r * std::cos(a)), float(0.5 * r * std::sin(a))});  // inside
  }
  EXPECT_NEAR(polygonPerimeter(convexHull(pts)), 2 * std::numbers::pi * r, 1e-4);
}

TEST(Hull, DegenerateInputs) {
  EXPECT_TRUE(convexHull(std::vector<glm::vec2>{}).empty());
  EXPECT_EQ(convexHull(std::vector<glm::vec2>{{1, 1}, {1, 1}}).size(), 1u);
  EXPECT_NEAR(polygonPerimeter(std::vector<glm::vec2>{{0, 0}, {2, 0}}), 4.0, kTol);
}

TEST(Hull, ConcaveShapeIsBridgedLikeATape) {
  // Two "buttocks": a W-shaped outline; the tape spans the dip, so the hull ignores it.
  std::vector<glm::vec2> pts = {{-2, 0}, {-1, 1}, {0, 0.2f}, {1, 1}, {2, 0}, {0, -1}};
  std::vector<glm::vec2> h = convexHull(pts);
  EXPECT_EQ(h.size(), 5u);
}

TEST(PlaneFrame, OrthonormalBasisFollowsTag) {
  PlaneFrame f = PlaneFrame::make({0, 1, 0}, {0, 2, 0}, {1, 0.5f, 0});
  EXPECT_NEAR(glm::length(f.normal), 1.0, kTol);
  EXPECT_NEAR(glm::dot(f.normal, f.u), 0.0, kTol);
  EXPECT_NEAR(glm::dot(f.u, f.v), 0.0, kTol);
  EXPECT_NEAR(f.u.x, 1.0, kTol);
  EXPECT_NEAR(f.signedDistance({3, 1.5f, 0}), 0.5, kTol);
  glm::vec2 p = f.project({0.25f, 7, 0});
  EXPECT_NEAR(p.x, 0.25, kTol);
  // A tag along the normal still gives a valid frame.
  PlaneFrame g = PlaneFrame::make({0, 0, 0}, {0, 1, 0}, {0, 3, 0});
  EXPECT_NEAR(glm::dot(g.normal, g.u), 0.0, kTol);
}

TEST(MeasureHull, WidthAndDepthOfARectangleSection) {
  std::vector<glm::vec3> pos = {{-0.2f, 1, -0.1f}, {0.2f, 1, -0.1f}, {0.2f, 1, 0.1f}, {-0.2f, 1, 0.1f},
                                {5, 5, 5}};
  std::vector<std::uint32_t> near = {0, 1, 2, 3, 99};  // 99 is out of range and ignored
  PlaneFrame f = PlaneFrame::make({0, 1, 0}, {0, 1, 0}, {1, 0, 0});
  HullFigures h = measureHull(pos, near, f);
  EXPECT_NEAR(h.girth_m, 1.2, kTol);
  EXPECT_NEAR(h.width_m, 0.4, kTol);
  EXPECT_NEAR(h.depth_m, 0.2, kTol);
}

}  // namespace
}  // namespace figurine::avatar
