// The coarse collision proxy of a body (garment/body_proxy.hpp): validation, a flat patch stays
// flat, and on a fine sphere the proxy is much coarser, keeps its edges near the target, faces
// outward, and every point of the original surface lies behind it (checked against the proxy's
// triangles by brute force, independent of the proxy's own sample search).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "cloth/constraints.hpp"
#include "garment/body_proxy.hpp"
#include "test_sphere.hpp"

namespace figurine::garment {
namespace {

using test_mesh::Mesh;
using test_mesh::signedDistance;
using test_mesh::sphere;

TEST(BodyProxy, RejectsBadInput) {
  const Mesh m = sphere(8, 8, 0.2f);
  EXPECT_FALSE(buildBodyProxy(m.x, {}).isOk());
  const std::vector<std::uint32_t> two = {0, 1};
  EXPECT_FALSE(buildBodyProxy(m.x, two).isOk());
  const std::vector<std::uint32_t> out = {0, 1, static_cast<std::uint32_t>(m.x.size())};
  const auto r = buildBodyProxy(m.x, out);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(r.status().message().find("must be below the vertex count"), std::string::npos);
  std::vector<glm::vec3> nan = m.x;
  nan[3].z = std::nanf("");
  EXPECT_FALSE(buildBodyProxy(nan, m.t).isOk());
  BodyProxyOptions o;
  o.target_edge_m = 0.0f;
  EXPECT_FALSE(buildBodyProxy(m.x, m.t, o).isOk());
  o = {};
  o.max_plane_error_m = -1.0f;
  EXPECT_FALSE(buildBodyProxy(m.x, m.t, o).isOk());
  o = {};
  o.push_rounds = 0;
  const auto bad = buildBodyProxy(m.x, m.t, o);
  ASSERT_FALSE(bad.isOk());
  EXPECT_NE(bad.status().message().find("push_rounds = 0"), std::string::npos);
}

TEST(BodyProxy, FlatPatchStaysFlatWithItsOutline) {
  // A 20 x 20 cm grid of 1 cm squares in the plane y = 0, facing +y.
  Mesh m;
  const int n = 20;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m.x.emplace_back(0.01f * j, 0.0f, 0.01f * i);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const auto a = static_cast<std::uint32_t>(i * (n + 1) + j);
      const auto b = a + 1, c = a + static_cast<std::uint32_t>(n + 1), d = c + 1;
      m.t.insert(m.t.end(), {a, c, b, b, c, d});
    }
  BodyProxyOptions o;
  o.target_edge_m = 0.04f;
  const auto p = buildBodyProxy(m.x, m.t, o);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_LT(p->triangleCount(), m.t.size() / 3 / 2);
  for (const glm::vec3& x : p->positions_m) EXPECT_NEAR(x.y, 0.0f, 1e-6f);
  for (std::size_t t = 0; t < p->triangles.size(); t += 3) {
    const auto& X = p->positions_m;
    const glm::vec3 nrm = glm::cross(X[p->triangles[t + 1]] - X[p->triangles[t]], X[p->triangles[t + 2]] - X[p->triangles[t]]);
    EXPECT_GT(nrm.y, 0.0f) << "triangle " << t / 3 << " flipped";
  }
  // Same area: the outline (boundary) is kept.
  double area = 0.0;
  for (std::size_t t = 0; t < p->triangles.size(); t += 3) {
    const auto& X = p->positions_m;
    area += 0.5 * glm::length(glm::cross(X[p->triangles[t + 1]] - X[p->triangles[t]], X[p->triangles[t + 2]] - X[p->triangles[t]]));
  }
  EXPECT_NEAR(area, 0.04, 1e-6);
  EXPECT_NEAR(p->mean_gap_m, 0.0f, 1e-6f);
}

TEST(BodyProxy, SphereProxyIsCoarseOutwardAndConservative) {
  const float r = 0.2f;
  const Mesh m = sphere(64, 96, r);  // ~1 cm edges
  BodyProxyOptions o;
  o.target_edge_m = 0.03f;
  const auto p = buildBodyProxy(m.x, m.t, o);
  ASSERT_TRUE(p.isOk()) << p.status().message();
  const auto& X = p->positions_m;
  const auto& T = p->triangles;
  EXPECT_LT(p->triangleCount(), m.t.size() / 3 / 3) << "proxy not coarser";
  float longest = 0.0f;
  for (std::size_t t = 0; t < T.size(); t += 3) {
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, glm::length(X[T[t + static_cast<std::size_t>(k)]] - X[T[t + static_cast<std::size_t>((k + 1) % 3)]]));
    const glm::vec3 c = (X[T[t]] + X[T[t + 1]] + X[T[t + 2]]) / 3.0f;
    const glm::vec3 nrm = glm::cross(X[T[t + 1]] - X[T[t]], X[T[t + 2]] - X[T[t]]);
    EXPECT_GT(glm::dot(nrm, c), 0.0f) << "triangle " << t / 3 << " faces inward";
  }
  // Edges at most the target, grown by the outward push (radius ratio).
  EXPECT_LE(longest, o.target_edge_m * 1.05f);
  // Every original vertex (on the true sphere) and random points on the original triangles lie
  // behind the proxy, up to float rounding.
  constexpr float kRound_m = 1e-5f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  float worst = -1.0f;
  for (std::size_t v = 0; v < m.x.size(); v += 3) worst = std::max(worst, signedDistance(X, T, m.x[v]));
  for (int k = 0; k < 2000; ++k) {
    const std::size_t t = 3 * static_cast<std::size_t>(u(rng) * static_cast<float>(m.t.size() / 3 - 1));
    float a = u(rng), b = u(rng);
    if (a + b > 1.0f) { a = 1.0f - a; b = 1.0f - b; }
    const glm::vec3 q = m.x[m.t[t]] + a * (m.x[m.t[t + 1]] - m.x[m.t[t]]) + b * (m.x[m.t[t + 2]] - m.x[m.t[t]]);
    worst = std::max(worst, signedDistance(X, T, q));
  }
  EXPECT_LE(worst, kRound_m);
  EXPECT_LE(p->max_outside_m, kRound_m);
  // The proxy stays close: a 3 cm chord on a 20 cm sphere has a sagitta of 0.56 mm.
  EXPECT_GT(p->mean_gap_m, 0.0f);
  EXPECT_LT(p->mean_gap_m, 0.002f);
  EXPECT_LT(p->max_gap_m, 0.005f);
}

}  // namespace
}  // namespace figurine::garment
