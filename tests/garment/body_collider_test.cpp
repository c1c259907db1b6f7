// The body subset a garment collides with (garment/body_collider.hpp): validation, the compact
// mesh, conservativeness against an exact point-triangle distance, and selection over poses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "cloth/constraints.hpp"
#include "garment/body_collider.hpp"

namespace figurine::garment {
namespace {

// A UV sphere (radius 0.2 m at the origin), triangles counter-clockwise seen from outside.
struct Mesh {
  std::vector<glm::vec3> x;
  std::vector<std::uint32_t> t;
};
Mesh sphere(int rings = 24, int seg = 32, float r = 0.2f) {
  Mesh m;
  for (int i = 0; i <= rings; ++i)
    for (int s = 0; s < seg; ++s) {
      const float th = 3.14159265f * static_cast<float>(i) / rings, ph = 6.2831853f * static_cast<float>(s) / seg;
      m.x.emplace_back(r * std::sin(th) * std::cos(ph), r * std::cos(th), r * std::sin(th) * std::sin(ph));
    }
  for (int i = 0; i < rings; ++i)
    for (int s = 0; s < seg; ++s) {
      const auto a = static_cast<std::uint32_t>(i * seg + s), b = static_cast<std::uint32_t>(i * seg + (s + 1) % seg);
      const auto c = a + static_cast<std::uint32_t>(seg), d = b + static_cast<std::uint32_t>(seg);
      m.t.insert(m.t.end(), {a, c, b, b, c, d});
    }
  return m;
}

TEST(BodyCollider, RejectsBadInput) {
  const Mesh m = sphere();
  EXPECT_FALSE(BodySubsetSelector::create(m.x.size(), {}).isOk());
  const std::vector<std::uint32_t> two = {0, 1};
  EXPECT_FALSE(BodySubsetSelector::create(m.x.size(), two).isOk());
  const std::vector<std::uint32_t> out_of_range = {0, 1, static_cast<std::uint32_t>(m.x.size())};
  const auto bad = BodySubsetSelector::create(m.x.size(), out_of_range);
  ASSERT_FALSE(bad.isOk());
  EXPECT_NE(bad.status().message().find("must be below the vertex count"), std::string::npos);
  auto sel = BodySubsetSelector::create(m.x.size(), m.t);
  ASSERT_TRUE(sel.isOk());
  const std::vector<glm::vec3> pts = {{0.0f, 0.3f, 0.0f}};
  EXPECT_FALSE(sel->addPose(m.x, pts, 0.0f).isOk());                       // margin
  EXPECT_FALSE(sel->addPose(std::span(m.x).first(3), pts, 0.05f).isOk());  // position count
  std::vector<glm::vec3> nan = m.x;
  nan[5].y = std::nanf("");
  EXPECT_FALSE(sel->addPose(nan, pts, 0.05f).isOk());
  const std::vector<glm::vec3> bad_pts = {{0.0f, std::nanf(""), 0.0f}};
  EXPECT_FALSE(sel->addPose(m.x, bad_pts, 0.05f).isOk());
  EXPECT_EQ(sel->selectedCount(), 0u);
}

TEST(BodyCollider, KeepsEveryTriangleWithinTheMarginAndDropsFarOnes) {
  const Mesh m = sphere();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  std::vector<glm::vec3> pts;
  for (int k = 0; k < 40; ++k) pts.emplace_back(u(rng), 0.22f + 0.05f * std::abs(u(rng)), u(rng));
  const float margin = 0.04f;
  const auto sub = selectBodySubset(m.x, m.t, pts, margin);
  ASSERT_TRUE(sub.isOk());
  std::vector<std::uint8_t> kept(m.t.size() / 3, 0);
  for (std::uint32_t t : sub->body_triangles) kept[t] = 1;
  std::size_t within = 0, far = 0;
  for (std::size_t t = 0; t < kept.size(); ++t) {
    const glm::vec3 a = m.x[m.t[3 * t]], b = m.x[m.t[3 * t + 1]], c = m.x[m.t[3 * t + 2]];
    float d = 1e9f;
    for (const glm::vec3& p : pts) d = std::min(d, glm::length(p - cloth::closestPointOnTriangle(p, a, b, c)));
    const float size = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
    if (d <= margin) {
      ++within;
      EXPECT_TRUE(kept[t]) << "triangle " << t << " at " << d << " m was dropped";
    } else if (d > margin + 2.0f * size) {
      ++far;
      EXPECT_FALSE(kept[t]) << "triangle " << t << " at " << d << " m was kept";
    }
  }
  EXPECT_GT(within, 20u);
  EXPECT_GT(far, 200u);  // the lower half of the sphere is far from points above it
  // The compact mesh: each triangle's corners gathered are the body triangle's corners.
  std::vector<glm::vec3> x;
  sub->gather(m.x, x);
  ASSERT_EQ(sub->body_triangles.size(), sub->triangleCount());
  for (std::size_t k = 0; k < sub->triangleCount(); ++k)
    for (int e = 0; e < 3; ++e)
      EXPECT_EQ(x[sub->triangles[3 * k + e]], m.x[m.t[3 * sub->body_triangles[k] + e]]);
  for (std::size_t i = 1; i < sub->vertices.size(); ++i) EXPECT_LT(sub->vertices[i - 1], sub->vertices[i]);
}

TEST(BodyCollider, SeveralPosesKeepTheUnion) {
  const Mesh m = sphere();
  const std::vector<glm::vec3> above = {{0.0f, 0.25f, 0.0f}}, below = {{0.0f, -0.25f, 0.0f}};
  auto sel = BodySubsetSelector::create(m.x.size(), m.t);
  ASSERT_TRUE(sel.isOk());
  ASSERT_TRUE(sel->addPose(m.x, above, 0.06f).isOk());
  const std::size_t top = sel->selectedCount();
  EXPECT_GT(top, 0u);
  // A second pose: the same body moved up by 0.5 m brings its bottom near the point above.
  std::vector<glm::vec3> moved = m.x;
  for (glm::vec3& p : moved) p.y += 0.5f;
  ASSERT_TRUE(sel->addPose(moved, above, 0.06f).isOk());
  const std::size_t both = sel->selectedCount();
  EXPECT_GT(both, top);
  const auto only_bottom = selectBodySubset(m.x, m.t, below, 0.06f);
  ASSERT_TRUE(only_bottom.isOk());
  EXPECT_EQ(both, top + only_bottom->triangleCount());  // top and bottom caps do not overlap
}

}  // namespace
}  // namespace figurine::garment
