#include "avatar/retarget.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace figurine::avatar {
namespace {

// Shortest rotation taking unit vector a onto unit vector b (half-way quaternion construction,
// q = (1 + a.b, a x b) normalised; antiparallel vectors rotate 180 degrees about any normal).
glm::quat rotationBetween(glm::vec3 a, glm::vec3 b) {
  a = glm::normalize(a);
  b = glm::normalize(b);
  const float d = glm::dot(a, b);
  if (d < -0.999999f) {
    glm::vec3 axis = glm::cross(glm::vec3(1, 0, 0), a);
    if (glm::length(axis) < 1e-4f) axis = glm::cross(glm::vec3(0, 1, 0), a);
    return glm::angleAxis(glm::pi<float>(), glm::normalize(axis));
  }
  const glm::vec3 c = glm::cross(a, b);
  return glm::normalize(glm::quat(1.0f + d, c.x, c.y, c.z));
}

// Rest-pose tip of BVH joint j: the first child (descending through zero-length children), else
// the End Site; returns false when neither gives a non-zero direction.
bool bvhRestDirection(const BvhMotion& m, const std::vector<glm::vec3>& rest, int j,
                      const std::string& tip, glm::vec3& dir) {
  if (!tip.empty()) {
    const int t = m.find(tip);
    if (t < 0) return false;
    dir = rest[t] - rest[j];
    return glm::length(dir) > 1e-6f;
  }
  int cur = j;
  for (int guard = 0; guard < 64; ++guard) {
    int child = -1;
    for (std::size_t k = 0; k < m.joints.size(); ++k)
      if (m.joints[k].parent == cur) {
        child = static_cast<int>(k);
        break;
      }
    if (child < 0) {
      if (!m.joints[cur].has_end_site) return false;
      dir = rest[cur] + m.joints[cur].end_site - rest[j];
      return glm::length(dir) > 1e-6f;
    }
    dir = rest[child] - rest[j];
    if (glm::length(dir) > 1e-6f) return true;
    cur = child;
  }
  return false;
}

}  // namespace

SwingTwist swingTwist(const glm::quat& q_in, const glm::vec3& axis_in) {
  SwingTwist out;
  const float len = glm::length(axis_in);
  if (!(len > 0.0f)) return out;
  const glm::vec3 axis = axis_in / len;
  glm::quat q = glm::normalize(q_in);
  if (q.w < 0.0f) q = -q;  // same rotation; keeps the twist angle in (-pi, pi]
  // Dobrowolski 2015, eq. 4: twist = normalise(w, (v . a) a); swing = q twist^-1.
  const float p = q.x * axis.x + q.y * axis.y + q.z * axis.z;
  glm::quat twist(q.w, p * axis.x, p * axis.y, p * axis.z);
  const float tn = glm::length(twist);
  if (tn < 1e-6f) {
    out.swing = q;  // a 180 degree swing: any twist fits; report none
    return out;
  }
  twist = twist / tn;
  out.twist = twist;
  out.swing = glm::normalize(q * glm::inverse(twist));
  out.twist_rad = 2.0f * std::atan2(p / tn, twist.w);
  return out;
}

const BoneMap& cmuBoneMap() {
  static const BoneMap kMap = [] {
    BoneMap m;
    m.name = "cmu_mb";
    m.root_bvh = "Hips";
    m.bvh_hip = "LeftUpLeg";
    m.bvh_knee = "LeftLeg";
    m.bvh_ankle = "LeftFoot";
    m.entries = {
        {"pelvis", "Hips", "-"},
        {"spine_01", "LowerBack", "Spine"},
        {"spine_02", "Spine", "Spine1"},
        {"spine_03", "Spine1", "Neck1"},
        {"neck_01", "Neck1", "Head"},
        {"head", "Head", ""},
    };
    for (const char* side : {"l", "r"}) {
      const std::string s = side;
      const std::string L = s == "l" ? "Left" : "Right";
      const std::string c = s == "l" ? "L" : "R";
      m.entries.push_back({"clavicle_" + s, L + "Shoulder", L + "Arm"});
      m.entries.push_back({"upperarm_" + s, L + "Arm", L + "ForeArm"});
      m.entries.push_back({"lowerarm_" + s, L + "ForeArm", L + "Hand"});
      m.entries.push_back({"hand_" + s, L + "Hand", ""});
      m.entries.push_back({"thumb_01_" + s, c + "Thumb", ""});
      m.entries.push_back({"thigh_" + s, L + "UpLeg", L + "Leg"});
      m.entries.push_back({"calf_" + s, L + "Leg", L + "Foot"});
      m.entries.push_back({"foot_" + s, L + "Foot", L + "ToeBase"});
      m.entries.push_back({"ball_" + s, L + "ToeBase", ""});
    }
    return m;
  }();
  return kMap;
}

core::Result<Clip> retargetBvh(const BvhMotion& motion, const Skeleton& target,
                               const BoneMap& map, const RetargetOptions& options) {
  FIG_RETURN_IF_ERROR(target.validate());
  if (motion.joints.empty() || motion.frame_count < 1 || !(motion.frame_time_s > 0.0f) ||
      motion.frames.size() !=
          static_cast<std::size_t>(motion.frame_count) * static_cast<std::size_t>(motion.channel_count))
    return core::Status::invalidArgument("retarget: the BVH motion is empty or inconsistent");
  if (!std::isfinite(options.start_s) || options.start_s < 0.0f || !std::isfinite(options.duration_s) ||
      options.duration_s < 0.0f || !std::isfinite(options.fps) || options.fps < 0.0f || options.fps > 1000.0f)
    return core::Status::invalidArgument("retarget: start_s, duration_s must be finite and >= 0 and "
                                         "fps in [0, 1000]");
  const std::vector<glm::vec3> rest = motion.restPositions();
  const std::size_t nb = target.bones.size();

  // Map entries -> (our bone, BVH joint, alignment A_b).
  std::vector<int> src(nb, -1);
  std::vector<glm::quat> align(nb, glm::quat(1, 0, 0, 0));
  for (const BoneMapEntry& e : map.entries) {
    const int b = target.find(e.bone);
    if (b < 0)
      return core::Status::notFound("retarget: bone map '" + map.name + "' names bone '" + e.bone +
                                    "', which the target skeleton does not have");
    const int j = motion.find(e.bvh);
    if (j < 0)
      return core::Status::notFound("retarget: bone map '" + map.name + "' needs BVH joint '" +
                                    e.bvh + "' (for " + e.bone + "), which the file does not have");
    src[b] = j;
    if (e.bvh_tip == "-") continue;
    glm::vec3 d_bvh;
    if (!bvhRestDirection(motion, rest, j, e.bvh_tip, d_bvh))
      return core::Status::notFound("retarget: BVH joint '" + e.bvh + "' has no rest direction (tip '" +
                                    e.bvh_tip + "' missing or at zero distance)");
    align[b] = rotationBetween(target.bones[b].direction(), d_bvh);
  }
  if (options.align_twist) {
    // Twist alignment (header): in the BVH rest pose every G_j is the identity, so a mapped
    // bone's world rotation is A_b and an unmapped one's its parent's. Parents come first.
    std::vector<glm::quat> rest_world(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      const int p = target.bones[b].parent;
      const glm::quat parent_world = p >= 0 ? rest_world[p] : glm::quat(1, 0, 0, 0);
      if (src[b] >= 0 && b != 0) {
        const SwingTwist st = swingTwist(glm::inverse(parent_world) * align[b], target.bones[b].direction());
        align[b] = glm::normalize(align[b] * glm::inverse(st.twist));
      }
      rest_world[b] = src[b] >= 0 ? align[b] : parent_world;
    }
  }
  const int root_j = motion.find(map.root_bvh);
  const int hip = motion.find(map.bvh_hip), knee = motion.find(map.bvh_knee),
            ankle = motion.find(map.bvh_ankle);
  if (root_j < 0 || hip < 0 || knee < 0 || ankle < 0)
    return core::Status::notFound("retarget: the BVH lacks the root or leg joints of map '" + map.name +
                                  "' (" + map.root_bvh + ", " + map.bvh_hip + ", " + map.bvh_knee +
                                  ", " + map.bvh_ankle + ")");
  const float src_leg = glm::length(rest[knee] - rest[hip]) + glm::length(rest[ankle] - rest[knee]);
  const float dst_leg = legLengthM(target);
  if (!(src_leg > 1e-6f) || !(dst_leg > 0.0f))
    return core::Status::invalidArgument("retarget: leg length is zero (source " +
                                         std::to_string(src_leg) + ", target " +
                                         std::to_string(dst_leg) + ")");
  const float root_scale = dst_leg / src_leg;

  const float total_s = static_cast<float>(motion.frame_count - 1) * motion.frame_time_s;
  if (options.start_s > total_s)
    return core::Status::outOfRange("retarget: start_s = " + std::to_string(options.start_s) +
                                    " s is past the end of the motion (" + std::to_string(total_s) + " s)");
  const float end_s =
      options.duration_s > 0.0f ? std::min(total_s, options.start_s + options.duration_s) : total_s;
  const float span_s = end_s - options.start_s;
  const float fps = options.fps > 0.0f ? options.fps : 1.0f / motion.frame_time_s;
  const int keys = std::max(2, static_cast<int>(std::floor(span_s * fps + 1e-3f)) + 1);
  const float key_dt = span_s > 0.0f ? span_s / static_cast<float>(keys - 1) : motion.frame_time_s;

  Clip clip;
  clip.name = options.name;
  clip.duration_s = key_dt * static_cast<float>(keys - 1);
  clip.reference_leg_length_m = dst_leg;
  std::vector<int> track_of(nb, -1);
  for (std::size_t b = 0; b < nb; ++b) {
    if (src[b] < 0 && b != 0) continue;
    track_of[b] = static_cast<int>(clip.tracks.size());
    BoneTrack t;
    t.bone = target.bones[b].name;
    t.rotation.times_s.reserve(keys);
    t.rotation.values.reserve(keys);
    clip.tracks.push_back(std::move(t));
  }
  if (track_of[0] < 0) return core::Status::internal("retarget: no root track");

  const std::size_t nj = motion.joints.size();
  std::vector<glm::quat> global(nj);
  std::vector<glm::quat> world(nb);
  glm::vec3 origin(0.0f);
  const glm::vec3 pelvis_rest = target.bones[0].head_m;
  for (int k = 0; k < keys; ++k) {
    const float t = static_cast<float>(k) * key_dt;
    const float f = std::clamp((options.start_s + t) / motion.frame_time_s, 0.0f,
                               static_cast<float>(motion.frame_count - 1));
    const int f0 = static_cast<int>(std::floor(f));
    const int f1 = std::min(f0 + 1, motion.frame_count - 1);
    const float a = f - static_cast<float>(f0);
    for (std::size_t j = 0; j < nj; ++j) {
      const glm::quat local = slerpShortest(motion.localRotation(static_cast<int>(j), f0),
                                            motion.localRotation(static_cast<int>(j), f1), a);
      const int p = motion.joints[j].parent;
      global[j] = p >= 0 ? global[p] * local : local;
    }
    for (std::size_t b = 0; b < nb; ++b) {
      const int p = target.bones[b].parent;
      const glm::quat parent_world = p >= 0 ? world[p] : glm::quat(1, 0, 0, 0);
      world[b] = src[b] >= 0 ? glm::normalize(global[src[b]] * align[b]) : parent_world;
      if (track_of[b] < 0) continue;
      glm::quat q = glm::normalize(glm::inverse(parent_world) * world[b]);
      QuatTrack& rt = clip.tracks[track_of[b]].rotation;
      // Keep consecutive keys on one hemisphere so that any interpolation (incl. a consumer's
      // plain lerp) takes the short way.
      if (!rt.values.empty() && glm::dot(rt.values.back(), q) < 0.0f) q = -q;
      rt.times_s.push_back(t);
      rt.values.push_back(q);
    }
    if (options.root_motion) {
      const glm::vec3 p0 = motion.localTranslation(root_j, f0);
      const glm::vec3 p1 = motion.localTranslation(root_j, f1);
      const glm::vec3 p = p0 + a * (p1 - p0);
      if (k == 0) origin = glm::vec3(p.x, 0.0f, p.z);
      const glm::vec3 scaled = (p - origin) * root_scale;
      const glm::vec3 target_pos(pelvis_rest.x + scaled.x, scaled.y, pelvis_rest.z + scaled.z);
      Vec3Track& tt = clip.tracks[track_of[0]].translation;
      tt.times_s.push_back(t);
      tt.values.push_back(target_pos - pelvis_rest);
    }
  }
  FIG_RETURN_IF_ERROR(clip.validate());
  return clip;
}

}  // namespace figurine::avatar
