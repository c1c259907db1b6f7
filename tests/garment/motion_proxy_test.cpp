// The moving collision proxy (garment/motion_proxy.hpp): attachments reproduce their points at
// rest, follow a rigidly moved surface rigidly and a stretched one with its surface, pick the
// triangle facing the point's way (the arm, not the torso across the armpit), and reject bad
// input; on a fine sphere the moving proxy is coarse, needs only the body vertices under it,
// stays conservative after a rigid motion and follows a non-uniform scaling without letting
// the surface out in front of it by more than the scaling moves it.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "cloth/constraints.hpp"
#include "garment/motion_proxy.hpp"
#include "test_sphere.hpp"

namespace figurine::garment {
namespace {

constexpr float kTolM = 1e-5f;  // float round-off over a few metres of arithmetic

using test_mesh::Mesh;
using test_mesh::signedDistance;
using test_mesh::sphere;

std::vector<glm::vec3> gather(const std::vector<glm::vec3>& x, std::span<const std::uint32_t> idx) {
  std::vector<glm::vec3> out;
  for (const std::uint32_t i : idx) out.push_back(x[i]);
  return out;
}

TEST(SurfaceAttachment, RejectsBadInput) {
  const std::vector<glm::vec3> x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<glm::vec3> p = {{0.2f, 0.2f, 0.1f}};
  EXPECT_FALSE(SurfaceAttachment::create(x, std::vector<std::uint32_t>{}, p).isOk());
  EXPECT_FALSE(SurfaceAttachment::create(x, std::vector<std::uint32_t>{0, 1}, p).isOk());
  auto out_of_range = SurfaceAttachment::create(x, std::vector<std::uint32_t>{0, 1, 3}, p);
  ASSERT_FALSE(out_of_range.isOk());
  EXPECT_NE(out_of_range.status().message().find("= 3"), std::string::npos) << out_of_range.status().message();
  const std::vector<glm::vec3> nan_point = {{NAN, 0, 0}};
  EXPECT_FALSE(SurfaceAttachment::create(x, std::vector<std::uint32_t>{0, 1, 2}, nan_point).isOk());
  const std::vector<glm::vec3> two_normals = {{0, 0, 1}, {0, 0, 1}};
  EXPECT_FALSE(SurfaceAttachment::create(x, std::vector<std::uint32_t>{0, 1, 2}, p, two_normals).isOk());
  auto a = SurfaceAttachment::create(x, std::vector<std::uint32_t>{0, 1, 2}, p);
  ASSERT_TRUE(a.isOk()) << a.status().message();
  std::vector<glm::vec3> out;
  const std::vector<glm::vec3> too_few = {{0, 0, 0}};
  EXPECT_FALSE(a->place(too_few, out).isOk());
}

TEST(SurfaceAttachment, ReproducesAtRestAndFollowsRigidAndStretchedMotion) {
  // Two triangles of a bent patch; points above, beside and below them.
  const std::vector<glm::vec3> x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.3f}};
  const std::vector<std::uint32_t> t = {0, 1, 2, 1, 3, 2};
  const std::vector<glm::vec3> p = {{0.2f, 0.2f, 0.01f}, {0.8f, 0.7f, 0.25f}, {1.3f, 0.5f, 0.05f}, {0.3f, -0.2f, -0.02f}};
  auto a = SurfaceAttachment::create(x, t, p);
  ASSERT_TRUE(a.isOk()) << a.status().message();
  std::vector<glm::vec3> out;
  ASSERT_TRUE(a->place(gather(x, a->bodyVertices()), out).isOk());
  ASSERT_EQ(out.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_LT(glm::length(out[i] - p[i]), kTolM) << i;

  // Rigid motion: rotation about a tilted axis and a translation.
  const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, -1.0f, 2.0f)), 1.1f,
                                  glm::normalize(glm::vec3(1.0f, 2.0f, -0.5f)));
  std::vector<glm::vec3> moved;
  for (const glm::vec3& v : x) moved.push_back(glm::vec3(m * glm::vec4(v, 1.0f)));
  ASSERT_TRUE(a->place(gather(moved, a->bodyVertices()), out).isOk());
  for (std::size_t i = 0; i < p.size(); ++i)
    EXPECT_LT(glm::length(out[i] - glm::vec3(m * glm::vec4(p[i], 1.0f))), kTolM) << i;

  // The surface stretched 2x along x: a point above the first triangle's interior stays above
  // the same surface point, at the same height along its normal.
  std::vector<glm::vec3> stretched;
  for (const glm::vec3& v : x) stretched.push_back({2.0f * v.x, v.y, v.z});
  ASSERT_TRUE(a->place(gather(stretched, a->bodyVertices()), out).isOk());
  EXPECT_LT(glm::length(out[0] - glm::vec3(0.4f, 0.2f, 0.01f)), kTolM);
}

TEST(SurfaceAttachment, PicksTheTriangleFacingThePointsWay) {
  // A thin slab: the top face (normal +z) at z = 0.01, the bottom face (normal -z) at z = 0.
  const std::vector<glm::vec3> x = {{0, 0, 0.01f}, {1, 0, 0.01f}, {0, 1, 0.01f}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<std::uint32_t> t = {0, 1, 2, 3, 5, 4};
  const std::vector<glm::vec3> p = {{0.2f, 0.2f, 0.008f}};  // nearer the top face
  const std::vector<glm::vec3> down = {{0, 0, -1}};
  auto nearest = SurfaceAttachment::create(x, t, p);
  auto facing = SurfaceAttachment::create(x, t, p, down);
  ASSERT_TRUE(nearest.isOk() && facing.isOk());
  // Move the bottom face down by 5 cm: only the point attached to it follows.
  std::vector<glm::vec3> moved = x;
  for (int i = 3; i < 6; ++i) moved[static_cast<std::size_t>(i)].z -= 0.05f;
  std::vector<glm::vec3> a, b;
  ASSERT_TRUE(nearest->place(gather(moved, nearest->bodyVertices()), a).isOk());
  ASSERT_TRUE(facing->place(gather(moved, facing->bodyVertices()), b).isOk());
  EXPECT_NEAR(a[0].z, 0.008f, kTolM);
  EXPECT_NEAR(b[0].z, 0.008f - 0.05f, kTolM);
}

TEST(MovingBodyProxy, IsCoarseConservativeAndFollowsTheBody) {
  const Mesh s = sphere(48, 96, 0.1f);
  // The upper half of the sphere only: a subset, with the boundary of an open mesh.
  std::vector<std::uint32_t> upper;
  for (std::size_t k = 0; k + 2 < s.t.size(); k += 3) {
    const glm::vec3 c = (s.x[s.t[k]] + s.x[s.t[k + 1]] + s.x[s.t[k + 2]]) / 3.0f;
    if (c.y > 0.0f) upper.insert(upper.end(), {s.t[k], s.t[k + 1], s.t[k + 2]});
  }
  MovingProxyOptions o;
  o.proxy.target_edge_m = 0.03f;
  auto mp = MovingBodyProxy::create(s.x, upper, o);
  ASSERT_TRUE(mp.isOk()) << mp.status().message();
  EXPECT_LT(mp->triangles().size(), upper.size() / 4);
  EXPECT_LT(mp->bodyVertices().size(), s.x.size() / 2);  // only vertices under the proxy
  EXPECT_GE(mp->meanGapM(), 0.0f);
  std::vector<glm::vec3> px;
  ASSERT_TRUE(mp->place(gather(s.x, mp->bodyVertices()), px).isOk());
  for (std::size_t i = 0; i < px.size(); ++i) EXPECT_LT(glm::length(px[i] - mp->restPositions()[i]), kTolM);

  // Rigid motion: the proxy moves with the body and every surface point of the subset stays
  // behind it.
  const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0.2f, -0.3f)), 0.7f,
                                  glm::normalize(glm::vec3(0.2f, 1.0f, 0.4f)));
  std::vector<glm::vec3> moved;
  for (const glm::vec3& v : s.x) moved.push_back(glm::vec3(m * glm::vec4(v, 1.0f)));
  ASSERT_TRUE(mp->place(gather(moved, mp->bodyVertices()), px).isOk());
  float worst = -1.0f;
  for (const std::uint32_t v : upper) worst = std::max(worst, signedDistance(px, mp->triangles(), moved[v]));
  EXPECT_LT(worst, 1e-4f) << "a body point lies in front of the moved proxy";

  // Squashed to 80 % along y: the proxy follows the surface (the rest proxy would leave the
  // squashed top 2 cm behind it); the surface lies no farther from it than at rest plus 1 mm.
  float rest_gap = 0.0f;
  for (const std::uint32_t v : upper)
    rest_gap = std::max(rest_gap, std::fabs(signedDistance(mp->restPositions(), mp->triangles(), s.x[v])));
  std::vector<glm::vec3> squashed;
  for (const glm::vec3& v : s.x) squashed.push_back({v.x, 0.8f * v.y, v.z});
  ASSERT_TRUE(mp->place(gather(squashed, mp->bodyVertices()), px).isOk());
  float gap = 0.0f;
  for (const std::uint32_t v : upper) gap = std::max(gap, std::fabs(signedDistance(px, mp->triangles(), squashed[v])));
  EXPECT_LT(gap, rest_gap + 0.001f) << "rest gap " << rest_gap;
}

}  // namespace
}  // namespace figurine::garment
