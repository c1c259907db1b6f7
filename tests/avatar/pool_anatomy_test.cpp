// The default pools' anatomy, the shape a person recognises at a glance (issue 4): a face with
// a nose, eye sockets, a chin that hangs below the ears in front of the throat; a thumb that
// stands apart from the fingers; feet with a heel, an arch and toes thinner than the instep.
// Each check is a relation between parts of the committed average (and extreme) members, so a
// body that flattens one of them fails.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "../common/committed_pool.hpp"
#include "avatar/pool.hpp"

namespace figurine::avatar {
namespace {

const Pool& pool(Sex sex) { return testing_util::committedPool(sex); }

/// Dominant joint of every vertex of the pool's mesh.
std::vector<int> dominantJoints(const Pool& p) {
  std::vector<int> d(p.mesh.vertexCount());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const glm::vec4 w = p.mesh.weights[i];
    int k = 0;
    for (int j = 1; j < 4; ++j)
      if (w[j] > w[k]) k = j;
    d[i] = p.mesh.joints[i][k];
  }
  return d;
}

/// Weight of joint `joint` at vertex `i` (0 when it is not among the vertex's four).
float thumbWeight(const Pool& p, std::size_t i, int joint) {
  float w = 0.0f;
  for (int k = 0; k < 4; ++k)
    if (p.mesh.joints[i][k] == joint) w += p.mesh.weights[i][k];
  return w;
}

constexpr float kLow = -std::numeric_limits<float>::infinity();

/// Largest z of the vertices of `bones` within the box |x - x0| <= dx, |y - y0| <= dy (the
/// front of a surface seen from +Z); -inf when the box is empty.
float frontZ(const std::vector<glm::vec3>& pos, const std::vector<int>& dom, const std::vector<int>& bones,
             float x0, float dx, float y0, float dy) {
  float z = kLow;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (std::find(bones.begin(), bones.end(), dom[i]) == bones.end()) continue;
    if (std::abs(pos[i].x - x0) > dx || std::abs(pos[i].y - y0) > dy) continue;
    z = std::max(z, pos[i].z);
  }
  return z;
}

class PoolAnatomy : public ::testing::TestWithParam<Sex> {};

TEST_P(PoolAnatomy, FaceHasNoseEyeSocketsAndChin) {
  const Pool& p = pool(GetParam());
  ASSERT_EQ(p.members.size(), 3u);
  const std::vector<int> dom = dominantJoints(p);
  const int head = p.skeleton.find("head"), neck = p.skeleton.find("neck_01");
  ASSERT_GE(head, 0);
  ASSERT_GE(neck, 0);
  const int top = p.findLandmark("top_of_head");
  ASSERT_GE(top, 0);
  for (const PoolMember& m : p.members) {
    const std::vector<glm::vec3>& P = m.positions;
    const float S = P[p.landmarks[top].vertex].y;
    // Nose tip: the most forward midline point of the face (between 10 and 20 cm below the top).
    float tip_z = kLow, tip_y = 0;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (dom[i] == head && std::abs(P[i].x) < 0.004f && P[i].y < S - 0.10f && P[i].y > S - 0.20f && P[i].z > tip_z) {
        tip_z = P[i].z;
        tip_y = P[i].y;
      }
    ASSERT_GT(tip_z, 0.0f) << m.name;
    // The nose stands at least 15 mm in front of the cheeks at its height (4-5 cm off the midline).
    const float cheek_z = frontZ(P, dom, {head}, 0.045f, 0.005f, tip_y, 0.005f);
    EXPECT_GT(tip_z - cheek_z, 0.015f) << m.name << ": nose " << tip_z << " cheek " << cheek_z;
    // An eye socket: 3 cm off the midline, the face dips between the brow and the cheek bone.
    const float eye_y = tip_y + 0.035f;
    const float eye_z = frontZ(P, dom, {head}, 0.031f, 0.004f, eye_y, 0.004f);
    const float brow_z = frontZ(P, dom, {head}, 0.031f, 0.004f, eye_y + 0.022f, 0.004f);
    EXPECT_LT(eye_z, brow_z - 0.002f) << m.name << ": eye socket " << eye_z << " brow " << brow_z;
    // The chin (menton region, 5-8 cm below the nose tip) is ahead of the throat by >= 2.5 cm,
    // and its lowest point lies more than 4 cm below the nose tip.
    const float chin_z = frontZ(P, dom, {head, neck}, 0.0f, 0.006f, tip_y - 0.065f, 0.015f);
    const float throat_z = frontZ(P, dom, {neck}, 0.0f, 0.006f, tip_y - 0.100f, 0.005f);
    EXPECT_GT(chin_z - throat_z, 0.025f) << m.name << ": chin " << chin_z << " throat " << throat_z;
    float menton_y = S;
    for (std::size_t i = 0; i < P.size(); ++i)
      if ((dom[i] == head || dom[i] == neck) && std::abs(P[i].x) < 0.004f && P[i].z > chin_z - 0.015f &&
          P[i].y < tip_y)
        menton_y = std::min(menton_y, P[i].y);
    EXPECT_GT(tip_y - menton_y, 0.04f) << m.name;
    // The back of the neck runs up under the skull: behind the head the neck's vertices reach
    // higher than in front (the neck is not a cylinder under an egg).
    float nape_top = kLow, throat_top = kLow;
    for (std::size_t i = 0; i < P.size(); ++i) {
      if (dom[i] != neck || std::abs(P[i].x) > 0.006f) continue;
      if (P[i].z < -0.02f) nape_top = std::max(nape_top, P[i].y);
      if (P[i].z > 0.02f) throat_top = std::max(throat_top, P[i].y);
    }
    EXPECT_GT(nape_top - throat_top, 0.02f) << m.name;
  }
}

TEST_P(PoolAnatomy, ThumbStandsApartAndIsLong) {
  const Pool& p = pool(GetParam());
  const std::vector<int> dom = dominantJoints(p);
  for (const char* side : {"_l", "_r"}) {
    const int hand = p.skeleton.find(std::string("hand") + side);
    const int thumb = p.skeleton.find(std::string("thumb_01") + side);
    const int tip = p.findLandmark("hand_tip_l");
    const int wrist = p.findLandmark(std::string("wrist") + side);
    ASSERT_GE(hand, 0);
    ASSERT_GE(thumb, 0);
    ASSERT_GE(tip, 0);
    ASSERT_GE(wrist, 0);
    const Bone& tb = p.skeleton.bones[thumb];
    const glm::vec3 tdir = glm::normalize(tb.direction());
    for (const PoolMember& m : p.members) {
      const std::vector<glm::vec3>& P = m.positions;
      // The thumb's far end: the thumb vertex furthest along its bone.
      std::size_t t_end = 0;
      float best = kLow;
      for (std::size_t i = 0; i < P.size(); ++i)
        if (dom[i] == thumb && glm::dot(P[i] - tb.head_m, tdir) > best) {
          best = glm::dot(P[i] - tb.head_m, tdir);
          t_end = i;
        }
      ASSERT_GT(best, 0.0f) << m.name;
      // Separate from the fingers: its tip is clear of every hand vertex by >= 1 cm.
      float gap = std::numeric_limits<float>::max();
      for (std::size_t i = 0; i < P.size(); ++i)
        if (dom[i] == hand) gap = std::min(gap, glm::length(P[i] - P[t_end]));
      EXPECT_GT(gap, 0.010f) << m.name << side;
      // Long: from the wrist crease the thumb tip reaches >= 0.5 of the hand length, and the
      // part that the thumb bone moves (weight >= 0.25) spans >= 0.35 of it along the bone.
      if (side[1] == 'l') {
        const float hand_len = glm::length(P[p.landmarks[tip].vertex] - P[p.landmarks[wrist].vertex]);
        EXPECT_GT(glm::length(P[t_end] - P[p.landmarks[wrist].vertex]), 0.5f * hand_len) << m.name;
        float lo = std::numeric_limits<float>::max(), hi = kLow;
        for (std::size_t i = 0; i < P.size(); ++i)
          if (thumbWeight(p, i, thumb) >= 0.25f) {
            lo = std::min(lo, glm::dot(P[i] - tb.head_m, tdir));
            hi = std::max(hi, glm::dot(P[i] - tb.head_m, tdir));
          }
        EXPECT_GT(hi - lo, 0.35f * hand_len) << m.name;
      }
    }
  }
}

TEST_P(PoolAnatomy, FeetHaveHeelArchAndThinToes) {
  const Pool& p = pool(GetParam());
  const std::vector<int> dom = dominantJoints(p);
  const int foot = p.skeleton.find("foot_l"), ball = p.skeleton.find("ball_l"), calf = p.skeleton.find("calf_l");
  ASSERT_GE(foot, 0);
  ASSERT_GE(ball, 0);
  ASSERT_GE(calf, 0);
  const glm::vec3 ankle = p.skeleton.bones[foot].head_m;
  for (const PoolMember& m : p.members) {
    const std::vector<glm::vec3>& P = m.positions;
    float z_back = std::numeric_limits<float>::max(), z_front = kLow, calf_back = std::numeric_limits<float>::max();
    for (std::size_t i = 0; i < P.size(); ++i) {
      if (dom[i] == foot || dom[i] == ball) {
        z_back = std::min(z_back, P[i].z);
        z_front = std::max(z_front, P[i].z);
      }
      // The back of the leg 4-6 cm above the ankle joint (the Achilles tendon).
      if (dom[i] == calf && P[i].y > ankle.y + 0.04f && P[i].y < ankle.y + 0.06f) calf_back = std::min(calf_back, P[i].z);
    }
    // The heel bulges behind the Achilles tendon.
    EXPECT_LT(z_back, calf_back - 0.008f) << m.name;
    const float len = z_front - z_back;
    ASSERT_GT(len, 0.15f) << m.name;
    // Top and bottom of the foot over a band across the foot at fraction `f` of its length.
    auto band = [&](float f, float* lo, float* hi, float x_lo, float x_hi) {
      *lo = std::numeric_limits<float>::max();
      *hi = kLow;
      const float z = z_back + f * len;
      for (std::size_t i = 0; i < P.size(); ++i) {
        if ((dom[i] != foot && dom[i] != ball) || std::abs(P[i].z - z) > 0.006f) continue;
        if (P[i].x < x_lo || P[i].x > x_hi) continue;
        *lo = std::min(*lo, P[i].y);
        *hi = std::max(*hi, P[i].y);
      }
    };
    const float big = 1.0f;
    float lo = 0, hi = 0, toe_lo = 0, toe_hi = 0;
    band(0.45f, &lo, &hi, -big, big);
    band(0.93f, &toe_lo, &toe_hi, -big, big);
    // The toes are much thinner than the instep.
    EXPECT_LT(toe_hi - toe_lo, 0.6f * (hi - lo)) << m.name;
    // The arch: at mid-foot the sole on the medial side (towards x = 0 for the left foot) sits
    // higher than on the lateral side.
    float med_lo = 0, med_hi = 0, lat_lo = 0, lat_hi = 0;
    band(0.45f, &med_lo, &med_hi, ankle.x - 0.05f, ankle.x - 0.015f);
    band(0.45f, &lat_lo, &lat_hi, ankle.x + 0.005f, ankle.x + 0.05f);
    EXPECT_GT(med_lo - lat_lo, 0.004f) << m.name << ": medial sole " << med_lo << " lateral " << lat_lo;
  }
}

INSTANTIATE_TEST_SUITE_P(Sexes, PoolAnatomy, ::testing::Values(Sex::kFemale, Sex::kMale),
                         [](const auto& tp) { return std::string(sexName(tp.param)); });

}  // namespace
}  // namespace figurine::avatar
