#include "cloth/fabric.hpp"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace figurine::cloth {
namespace {

using core::StatusCode;

TEST(Fabric, GridCountsMassesAndRestLengths) {
  const int n = 5;
  auto f = Fabric::build(gridFabricDesc(n, n, 2.0f, 2.0f, 0.2f));
  ASSERT_TRUE(f.isOk()) << f.status().message();
  EXPECT_EQ(f->particleCount(), 25u);
  EXPECT_EQ(f->triangles().size(), 3u * 2 * (n - 1) * (n - 1));
  EXPECT_EQ(f->constraints(Phase::kStretch).size(), 2u * n * (n - 1));
  EXPECT_EQ(f->constraints(Phase::kShear).size(), 2u * (n - 1) * (n - 1));
  EXPECT_EQ(f->constraints(Phase::kBend).size(), 2u * n * (n - 2));
  EXPECT_NEAR(f->totalMass_kg(), 0.2f * 4.0f, 1e-5f);  // density × area
  float sum = 0.0f;
  for (float m : f->masses()) sum += m;
  EXPECT_NEAR(sum, f->totalMass_kg(), 1e-5f);
  for (const auto& c : f->constraints(Phase::kStretch)) EXPECT_NEAR(c.rest_length_m, 0.5f, 1e-6f);
  for (const auto& c : f->constraints(Phase::kShear))
    EXPECT_NEAR(c.rest_length_m, 0.5f * std::sqrt(2.0f), 1e-6f);
  for (const auto& c : f->constraints(Phase::kBend)) EXPECT_NEAR(c.rest_length_m, 1.0f, 1e-6f);
  EXPECT_NEAR(f->meanStretchLength_m(), 0.5f, 1e-6f);
  EXPECT_FLOAT_EQ(f->arealDensity_kg_m2(), 0.2f);
}

TEST(Fabric, ColoursShareNoParticle) {
  auto f = Fabric::build(gridFabricDesc(9, 7, 1.0f, 1.0f, 0.2f));
  ASSERT_TRUE(f.isOk());
  for (Phase p : {Phase::kStretch, Phase::kShear, Phase::kBend}) {
    const auto cs = f->constraints(p);
    const auto off = f->colourOffsets(p);
    ASSERT_GE(off.size(), 2u);
    EXPECT_EQ(off.back(), cs.size());
    for (std::size_t c = 0; c + 1 < off.size(); ++c) {
      std::set<std::uint32_t> used;
      for (std::uint32_t k = off[c]; k < off[c + 1]; ++k) {
        EXPECT_TRUE(used.insert(cs[k].i).second) << phaseName(p) << " colour " << c;
        EXPECT_TRUE(used.insert(cs[k].j).second) << phaseName(p) << " colour " << c;
      }
    }
  }
}

TEST(Fabric, DerivesStretchAndBendFromTriangles) {
  FabricDesc d;
  d.rest_positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  d.triangles = {0, 2, 1, 0, 3, 2};  // a square split along 0-2
  auto f = Fabric::build(d);
  ASSERT_TRUE(f.isOk()) << f.status().message();
  EXPECT_EQ(f->constraints(Phase::kStretch).size(), 5u);
  EXPECT_EQ(f->constraints(Phase::kShear).size(), 0u);
  ASSERT_EQ(f->constraints(Phase::kBend).size(), 1u);  // across the diagonal: 1-3
  const auto b = f->constraints(Phase::kBend)[0];
  EXPECT_EQ(std::min(b.i, b.j), 1u);
  EXPECT_EQ(std::max(b.i, b.j), 3u);
  EXPECT_NEAR(b.rest_length_m, std::sqrt(2.0f), 1e-6f);
  // Each corner gets a third of each of its triangles' mass: 0 and 2 are in both.
  EXPECT_NEAR(f->masses()[0], 0.2f / 3.0f, 1e-6f);
  EXPECT_NEAR(f->masses()[1], 0.1f / 3.0f, 1e-6f);
}

TEST(Fabric, StrainQueries) {
  auto f = Fabric::build(gridFabricDesc(3, 2, 2.0f, 1.0f, 0.2f));
  ASSERT_TRUE(f.isOk());
  std::vector<glm::vec3> x(f->restPositions().begin(), f->restPositions().end());
  for (float e : stretchStrain(*f, x)) EXPECT_NEAR(e, 0.0f, 1e-6f);
  x[2].x += 0.5f;  // edge 1-2 (rest 1 m) becomes 1.5 m
  const auto per_vertex = vertexStrain(*f, x);
  EXPECT_NEAR(per_vertex[2], 0.5f, 1e-5f);
  EXPECT_NEAR(per_vertex[1], 0.5f, 1e-5f);
  EXPECT_NEAR(per_vertex[3], 0.0f, 1e-5f);
}

// One test per reason a fabric is rejected; each message names the field.
FabricDesc square() {
  FabricDesc d;
  d.rest_positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  d.triangles = {0, 2, 1, 0, 3, 2};
  return d;
}

void expectRejected(const FabricDesc& d, const std::string& needle) {
  auto f = Fabric::build(d);
  ASSERT_FALSE(f.isOk());
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(f.status().message().find(needle), std::string::npos) << f.status().message();
}

TEST(FabricValidate, DefaultIsRejected) { expectRejected(FabricDesc{}, "rest_positions"); }

TEST(FabricValidate, NonFinitePosition) {
  auto d = square();
  d.rest_positions[2].y = std::nanf("");
  expectRejected(d, "rest_positions[2]");
}

TEST(FabricValidate, TriangleCountNotMultipleOfThree) {
  auto d = square();
  d.triangles.push_back(1);
  expectRejected(d, "triangles: 7 indices");
}

TEST(FabricValidate, IndexOutOfRange) {
  auto d = square();
  d.triangles[4] = 9;
  expectRejected(d, "triangles[4] = 9");
}

TEST(FabricValidate, DegenerateTriangle) {
  auto d = square();
  d.rest_positions[2] = {2, 0, 0};  // 0, 1, 2 collinear
  d.triangles = {0, 2, 1, 0, 3, 2};
  expectRejected(d, "triangle 0 has zero area");
}

TEST(FabricValidate, NonPositiveDensity) {
  auto d = square();
  d.areal_density_kg_m2 = 0.0f;
  expectRejected(d, "areal_density_kg_m2");
}

TEST(FabricValidate, UnreferencedParticle) {
  auto d = square();
  d.rest_positions.push_back({5, 5, 5});
  expectRejected(d, "particle 4 is in no triangle");
}

TEST(FabricValidate, BadExplicitPair) {
  auto d = square();
  d.pairs[static_cast<int>(Phase::kShear)].push_back({0, 7});
  expectRejected(d, "shear pair 0 (0, 7)");
  auto e = square();
  e.rest_positions.push_back({0, 0, 0});  // coincides with particle 0
  e.triangles.insert(e.triangles.end(), {4, 1, 2});
  e.pairs[static_cast<int>(Phase::kStretch)].push_back({0, 4});
  expectRejected(e, "rest length is 0");
}

TEST(FabricValidate, GridTooSmall) { expectRejected(gridFabricDesc(1, 5, 1, 1, 0.2f), "rest_positions"); }

}  // namespace
}  // namespace figurine::cloth
