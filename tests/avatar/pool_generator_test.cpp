// The procedural default pool: topology, calibration against ANSUR II, coverage of the 2nd-98th
// percentiles, areas, landmarks, determinism and skin weights that bend well.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "avatar/mesh_ops.hpp"
#include "../common/committed_pool.hpp"
#include "avatar/pool.hpp"
#include "avatar/pool_generator.hpp"

namespace figurine::avatar {
namespace {

const Pool& pool(Sex sex) { return testing_util::committedPool(sex); }

class PoolGen : public ::testing::TestWithParam<Sex> {};

TEST_P(PoolGen, SizeAndMembers) {
  const Pool& p = pool(GetParam());
  ASSERT_TRUE(p.validate().isOk()) << p.validate().message();
  EXPECT_GE(p.mesh.vertexCount(), 15000u);
  EXPECT_LE(p.mesh.vertexCount(), 40000u);
  ASSERT_EQ(p.members.size(), 3u);
  EXPECT_EQ(p.members[0].name, "thin");
  EXPECT_EQ(p.members[p.base_member].name, "average");
  EXPECT_EQ(p.members[2].name, "thick");
  EXPECT_EQ(p.skeleton.bones.size(), humanoidBoneNames().size());
  for (const std::string& b : humanoidBoneNames()) EXPECT_GE(p.skeleton.find(b), 0) << b;
}

TEST_P(PoolGen, ClosedOrientedTwoManifold) {
  const Pool& p = pool(GetParam());
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  const auto& ix = p.mesh.indices;
  for (std::size_t t = 0; t < ix.size(); t += 3)
    for (int k = 0; k < 3; ++k) ++directed[{ix[t + k], ix[t + (k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    ASSERT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " used twice in one direction";
    ASSERT_TRUE(directed.count({e.second, e.first})) << "boundary edge " << e.first << "-" << e.second;
  }
  // Euler characteristic of a sphere: one closed surface of genus 0.
  const long v = long(p.mesh.vertexCount()), e = long(directed.size() / 2), f = long(p.mesh.triangleCount());
  EXPECT_EQ(v - e + f, 2);
  // Outward: the enclosed volume is positive (divergence theorem) and near a person's (~0.06 m^3).
  double vol = 0;
  for (std::size_t t = 0; t < ix.size(); t += 3)
    vol += glm::dot(p.mesh.positions[ix[t]], glm::cross(p.mesh.positions[ix[t + 1]], p.mesh.positions[ix[t + 2]])) / 6.0;
  EXPECT_GT(vol, 0.035);
  EXPECT_LT(vol, 0.12);
}

TEST_P(PoolGen, NoMemberIntersectsItself) {
  const Pool& p = pool(GetParam());
  for (const PoolMember& m : p.members) {
    const std::vector<TrianglePair> hits = findSelfIntersections(m.positions, p.mesh.indices);
    EXPECT_TRUE(hits.empty()) << m.name << ": " << hits.size() << " intersecting triangle pairs, first "
                              << (hits.empty() ? 0 : hits[0].a) << "/" << (hits.empty() ? 0 : hits[0].b);
  }
}

TEST(MeshOps, FindsTwoCrossingTriangles) {
  const std::vector<glm::vec3> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2f, 0.2f, -0.5f}, {0.2f, 0.2f, 0.5f}, {0.9f, 0.9f, 0}};
  const std::vector<std::uint32_t> crossing = {0, 1, 2, 3, 4, 5};
  EXPECT_EQ(findSelfIntersections(pos, crossing, 0.5f).size(), 1u);
  const std::vector<glm::vec3> apart = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  EXPECT_TRUE(findSelfIntersections(apart, crossing, 0.5f).empty());
}

TEST_P(PoolGen, SkinWeightsNormalisedAtMostFour) {
  const Pool& p = pool(GetParam());
  for (std::size_t i = 0; i < p.mesh.vertexCount(); ++i) {
    const glm::vec4 w = p.mesh.weights[i];
    ASSERT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-5f) << i;
    for (int k = 0; k < 4; ++k) ASSERT_GE(w[k], 0.0f);
  }
}

TEST_P(PoolGen, GirthsCalibratedAndPercentilesCovered) {
  const Sex sex = GetParam();
  const Pool& p = pool(sex);
  for (const GirthTarget& t : girthTargets(sex)) {
    const int pi = p.findPlane(t.plane);
    ASSERT_GE(pi, 0) << t.plane;
    const CuttingPlane& cp = p.planes[pi];
    const double thin = 100 * p.measurePlane(cp, p.members[0].positions).girth_m;
    const double avg = 100 * p.measurePlane(cp, p.members[1].positions).girth_m;
    const double thick = 100 * p.measurePlane(cp, p.members[2].positions).girth_m;
    // The average member sits at the ANSUR II median within 1 %.
    EXPECT_NEAR(avg, t.average_cm, 0.01 * t.average_cm) << t.plane;
    // Thin and thick reach beyond the 2nd and 98th percentiles (targets are 10 % beyond them).
    EXPECT_LT(thin, t.thin_cm + 0.5 * (t.average_cm - t.thin_cm) * 0.2 + 0.01 * t.thin_cm) << t.plane;
    EXPECT_GT(thick, t.thick_cm - 0.01 * t.thick_cm) << t.plane;
    EXPECT_LT(thin, avg) << t.plane;
    EXPECT_LT(avg, thick) << t.plane;
  }
}

TEST_P(PoolGen, VerticalMeasuresNearMedians) {
  const Pool& p = pool(GetParam());
  const bool f = GetParam() == Sex::kFemale;
  // ANSUR II training-split medians in cm (stature, crotch height, knee height).
  const std::map<std::string, double> medians = {
      {"body_height", f ? 162.5 : 175.5}, {"crotch_height", f ? 77.9 : 84.4},
      {"knee_height", f ? 44.7 : 48.7}, {"waist_height", f ? 97.7 : 105.4},
      {"shoulder_height", f ? 133.0 : 143.8}};
  int checked = 0;
  for (const VerticalMeasure& v : p.vertical) {
    auto it = medians.find(v.measurement);
    if (it == medians.end()) continue;
    ++checked;
    EXPECT_NEAR(100 * p.verticalValue(v, p.members[1].positions), it->second, 1.5) << v.measurement;
  }
  EXPECT_EQ(checked, 5);
  EXPECT_EQ(p.vertical.size(), 15u);
}

TEST_P(PoolGen, EveryVertexInOneAreaAndPlanesNearTheirBones) {
  const Pool& p = pool(GetParam());
  std::vector<int> count(p.areas.size(), 0);
  for (std::uint16_t a : p.vertex_area) ++count[a];
  for (std::size_t a = 0; a < p.areas.size(); ++a) EXPECT_GT(count[a], 0) << p.areas[a].name;
  for (const CuttingPlane& cp : p.planes) {
    EXPECT_GE(cp.near.size(), 16u) << cp.name;
    const PlaneFrame f = p.planeFrame(cp);
    for (std::uint32_t v : cp.near) ASSERT_LT(std::abs(f.signedDistance(p.mesh.positions[v])), 0.05f) << cp.name;
  }
}

// Linear blend skinning of `rest` with bone `b` (and its descendants) rotated by `angle_rad`
// about `axis` through the bone's head.
std::vector<glm::vec3> bend(const Pool& p, int b, glm::vec3 axis, float angle_rad) {
  std::vector<glm::mat4> m(p.skeleton.bones.size(), glm::mat4(1.0f));
  const glm::vec3 pivot = p.skeleton.bones[b].head_m;
  const glm::mat4 r = glm::translate(glm::mat4(1.0f), pivot) * glm::rotate(glm::mat4(1.0f), angle_rad, axis) *
                      glm::translate(glm::mat4(1.0f), -pivot);
  for (std::size_t i = 0; i < m.size(); ++i) {
    for (int c = int(i); c >= 0; c = p.skeleton.bones[c].parent)
      if (c == b) { m[i] = r; break; }
  }
  std::vector<glm::vec3> out(p.mesh.vertexCount());
  for (std::size_t v = 0; v < out.size(); ++v) {
    glm::vec4 acc(0.0f);
    for (int k = 0; k < 4; ++k)
      acc += p.mesh.weights[v][k] * (m[p.mesh.joints[v][k]] * glm::vec4(p.mesh.positions[v], 1.0f));
    out[v] = glm::vec3(acc);
  }
  return out;
}

bool inSubtree(const Pool& p, int bone, int root) {
  for (int c = bone; c >= 0; c = p.skeleton.bones[c].parent)
    if (c == root) return true;
  return false;
}

/// Girth at a joint: hull of the vertices near the plane through the joint whose normal is the
/// mean of the two bone directions.
double jointGirth(const Pool& p, const std::vector<glm::vec3>& pos, glm::vec3 joint, glm::vec3 normal,
                  const std::vector<int>& bones) {
  const PlaneFrame f = PlaneFrame::make(joint, normal, {0, 0, 1});
  std::vector<std::uint32_t> near;
  for (std::size_t v = 0; v < pos.size(); ++v) {
    int dom = 0;
    for (int k = 1; k < 4; ++k)
      if (p.mesh.weights[v][k] > p.mesh.weights[v][dom]) dom = k;
    if (std::find(bones.begin(), bones.end(), int(p.mesh.joints[v][dom])) == bones.end()) continue;
    if (std::abs(f.signedDistance(pos[v])) < 0.006f && glm::length(f.project(pos[v])) < 0.12f)
      near.push_back(std::uint32_t(v));
  }
  return measureHull(pos, near, f).girth_m;
}

struct BendCase { const char* parent; const char* child; glm::vec3 axis; float deg; };

TEST_P(PoolGen, JointsKeepSeventyPercentOfGirthAndDistantVerticesStay) {
  const Pool& p = pool(GetParam());
  const BendCase cases[] = {
      {"upperarm_l", "lowerarm_l", {0, 0, 1}, 90.0f},   // elbow bent (towards the body's top)
      {"upperarm_r", "lowerarm_r", {0, 0, -1}, 90.0f},
      {"thigh_l", "calf_l", {1, 0, 0}, -90.0f},         // knee bent backwards
      {"thigh_r", "calf_r", {1, 0, 0}, -90.0f},
      {"clavicle_l", "upperarm_l", {0, 0, 1}, 70.0f},   // arm raised to horizontal and beyond
      {"clavicle_r", "upperarm_r", {0, 0, -1}, 70.0f},
  };
  for (const BendCase& c : cases) {
    const int parent = p.skeleton.find(c.parent), child = p.skeleton.find(c.child);
    ASSERT_GE(child, 0);
    const float a = c.deg * std::numbers::pi_v<float> / 180.0f;
    const std::vector<glm::vec3> bent = bend(p, child, c.axis, a);
    const Bone& cb = p.skeleton.bones[child];
    const glm::vec3 joint = cb.head_m;
    const glm::vec3 d_child = glm::normalize(cb.direction());
    const glm::vec3 d_parent = glm::normalize(p.skeleton.bones[parent].direction());
    const glm::vec3 d_child_bent = glm::vec3(glm::rotate(glm::mat4(1.0f), a, c.axis) * glm::vec4(d_child, 0.0f));
    const double rest = jointGirth(p, p.mesh.positions, joint, glm::normalize(d_parent + d_child), {parent, child});
    const double now = jointGirth(p, bent, joint, glm::normalize(d_parent + d_child_bent), {parent, child});
    EXPECT_GT(rest, 0.05) << c.child;
    EXPECT_GE(now, 0.7 * rest) << c.child << ": rest " << rest << " m, bent " << now << " m";
    // Distant vertices (beyond 20 cm of the joint) not on the moving limb stay where they were.
    double worst = 0.0;
    for (std::size_t v = 0; v < bent.size(); ++v) {
      if (glm::length(p.mesh.positions[v] - joint) < 0.20f) continue;
      int dom = 0;
      for (int k = 1; k < 4; ++k)
        if (p.mesh.weights[v][k] > p.mesh.weights[v][dom]) dom = k;
      if (inSubtree(p, p.mesh.joints[v][dom], child)) continue;
      worst = std::max(worst, double(glm::length(bent[v] - p.mesh.positions[v])));
    }
    EXPECT_LT(worst, 0.001) << c.child << ": a distant vertex moved " << worst << " m";
  }
}

TEST_P(PoolGen, CylindricalUvChartsWithSeamsAtTheBackAndInside) {
  const Pool& p = pool(GetParam());
  ASSERT_EQ(p.mesh.uvs.size(), p.mesh.vertexCount());
  for (const glm::vec2& uv : p.mesh.uvs) {
    ASSERT_TRUE(std::isfinite(uv.x) && std::isfinite(uv.y));
    ASSERT_GE(uv.x, 0.0f);
    ASSERT_LE(uv.x, 1.0f);
    ASSERT_GE(uv.y, 0.0f);
    ASSERT_LE(uv.y, 1.0f);
  }
  // Only the row of triangles across each seam, where two charts meet and round the poles of the
  // cylinders (top of the head, finger tips, soles) spans a large part of a chart; everywhere
  // else neighbouring vertices get neighbouring UVs (measured: 2.8 % of the triangles).
  const auto& ix = p.mesh.indices;
  std::size_t wide = 0;
  for (std::size_t t = 0; t < ix.size(); t += 3) {
    float lo = 1, hi = 0;
    for (int k = 0; k < 3; ++k) lo = std::min(lo, p.mesh.uvs[ix[t + k]].x), hi = std::max(hi, p.mesh.uvs[ix[t + k]].x);
    if (hi - lo > 0.05f) ++wide;
  }
  EXPECT_LT(double(wide), 0.04 * double(p.mesh.triangleCount())) << wide << " triangles span > 0.05 in u";
  // The front of the trunk is in the middle of the trunk chart (u 0-0.475), its seam at the back.
  const int chest = p.findLandmark("chest_front");
  ASSERT_GE(chest, 0);
  EXPECT_NEAR(p.mesh.uvs[p.landmarks[chest].vertex].x, 0.2375f, 0.02f);
  const int cervicale = p.findLandmark("cervicale");
  ASSERT_GE(cervicale, 0);
  const float u_back = p.mesh.uvs[p.landmarks[cervicale].vertex].x;
  EXPECT_TRUE(u_back < 0.03f || u_back > 0.445f) << "cervicale (back of the neck) at u = " << u_back;
}

TEST_P(PoolGen, IliocristaleAndMalleolusLandmarksSitWhereAnsurMeasures) {
  const Pool& p = pool(GetParam());
  const bool f = GetParam() == Sex::kFemale;
  const auto y = [&](int lm, const PoolMember& m) { return double(m.positions[p.landmarks[lm].vertex].y); };
  const int ilio = p.findLandmark("iliocristale_l"), omph = p.findLandmark("omphalion");
  const int ankle_l = p.findLandmark("ankle_l"), ankle_r = p.findLandmark("ankle_r");
  ASSERT_GE(ilio, 0);
  ASSERT_GE(omph, 0);
  ASSERT_GE(ankle_l, 0);
  ASSERT_GE(ankle_r, 0);
  // ANSUR II training-split medians (mm): iliocristale 992 / 1061 lies above the omphalion
  // 977 / 1054 (women / men). The pool's vertex rows are about 2 cm apart there.
  const double want_above_cm = f ? 1.5 : 0.7;
  const PoolMember& avg = p.members[p.base_member];
  EXPECT_NEAR(100 * (y(ilio, avg) - y(omph, avg)), want_above_cm, 1.6);
  // Off the omphalion's height in every member, so that the two heights can be imposed apart.
  for (const PoolMember& m : p.members) EXPECT_GE(std::abs(y(ilio, m) - y(omph, m)), 0.005) << m.name;
  // On the figurine's left flank (+X), facing outwards; the malleoli on the outer side of each ankle.
  const glm::vec3 n_ilio = p.mesh.normals[p.landmarks[ilio].vertex];
  EXPECT_GT(p.mesh.positions[p.landmarks[ilio].vertex].x, 0.1f);
  EXPECT_GT(n_ilio.x, 0.9f);
  EXPECT_GT(p.mesh.normals[p.landmarks[ankle_l].vertex].x, 0.9f);
  EXPECT_LT(p.mesh.normals[p.landmarks[ankle_r].vertex].x, -0.9f);
  // Lateral malleolus height above the floor: medians 63 / 73 mm.
  EXPECT_NEAR(100 * y(ankle_l, avg), f ? 6.3 : 7.3, 0.4);
  EXPECT_NEAR(100 * y(ankle_r, avg), f ? 6.3 : 7.3, 0.4);
}

INSTANTIATE_TEST_SUITE_P(Sexes, PoolGen, ::testing::Values(Sex::kFemale, Sex::kMale),
                         [](const auto& tp) { return std::string(sexName(tp.param)); });

TEST(PoolGenerator, RejectsBadOptions) {
  PoolGeneratorOptions o;
  o.subdivision_levels = 0;
  core::Result<Pool> p = generateDefaultPool(o);
  ASSERT_FALSE(p.isOk());
  EXPECT_NE(p.status().message().find("subdivision_levels = 0"), std::string::npos);
  o.subdivision_levels = 2;
  o.calibration_iterations = -1;
  EXPECT_FALSE(generateDefaultPool(o).isOk());
}

}  // namespace
}  // namespace figurine::avatar
