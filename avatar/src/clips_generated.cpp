// Generated clips (see clip_library.hpp). Each clip is a pose function of time sampled into
// linear keys at kKeyRate; looping clips end on their first pose.
#include <array>
#include <cmath>
#include <functional>

#include <glm/gtc/constants.hpp>

#include "avatar/clip_library.hpp"
#include "avatar/skeleton.hpp"

namespace figurine::avatar {
namespace {

constexpr float kKeyRate = 30.0f;  // keys per second
constexpr float kPi = glm::pi<float>();
// Reference leg proportions (thigh : shank of the default pools, 0.406 : 0.362 m).
constexpr float kThighFrac = 0.53f;
constexpr float kShankFrac = 0.47f;

enum B {
  kPelvis, kSpine1, kSpine2, kSpine3, kNeck, kHead,
  kClavL, kUpperL, kLowerL, kHandL, kThumbL,
  kClavR, kUpperR, kLowerR, kHandR, kThumbR,
  kThighL, kCalfL, kFootL, kBallL, kThighR, kCalfR, kFootR, kBallR, kBoneCount
};

struct Pose {
  std::array<glm::quat, kBoneCount> q;
  glm::vec3 root{0.0f};  // offset of the pelvis from rest, reference metres
  Pose() { q.fill(glm::quat(1, 0, 0, 0)); }
};

float rad(float deg) { return deg * kPi / 180.0f; }
glm::quat rx(float deg) { return glm::angleAxis(rad(deg), glm::vec3(1, 0, 0)); }
glm::quat ry(float deg) { return glm::angleAxis(rad(deg), glm::vec3(0, 1, 0)); }
glm::quat rz(float deg) { return glm::angleAxis(rad(deg), glm::vec3(0, 0, 1)); }

// Periodic Gaussian bump of unit height centred at phase c (width w, phases in [0, 1)).
float bump(float phase, float c, float w) {
  float d = phase - c;
  d -= std::round(d);
  return std::exp(-0.5f * (d * d) / (w * w));
}

float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Nominal A-pose arm direction of the pools (50 degrees below horizontal), per side.
glm::vec3 armDir(bool left) {
  const float c = std::cos(rad(50.0f)), s = std::sin(rad(50.0f));
  return glm::vec3(left ? c : -c, -s, 0.0f);
}
// Elbow flexion: rotates the forearm's rest direction towards +Z (forward) about d x z.
glm::quat elbow(bool left, float deg) {
  const glm::vec3 axis = glm::normalize(glm::cross(armDir(left), glm::vec3(0, 0, 1)));
  return glm::angleAxis(rad(deg), axis);
}
// Upper arm: adduct towards the body by `down` degrees (frontal plane), then swing forward by
// `fwd` degrees about the lateral axis.
glm::quat upperArm(bool left, float down, float fwd) {
  return rx(-fwd) * rz(left ? -down : down);
}

Clip sampleClip(const std::string& name, float duration_s, bool loops,
                const std::function<Pose(float)>& pose, glm::vec3 loop_displacement) {
  Clip clip;
  clip.name = name;
  clip.duration_s = duration_s;
  clip.reference_leg_length_m = kClipReferenceLegLengthM;
  clip.loop_displacement_m = loop_displacement;
  const int keys = static_cast<int>(std::round(duration_s * kKeyRate)) + 1;
  const std::vector<std::string>& names = humanoidBoneNames();
  std::vector<Pose> poses(keys);
  for (int k = 0; k < keys; ++k) {
    const float t = duration_s * static_cast<float>(k) / static_cast<float>(keys - 1);
    poses[k] = pose(loops && k == keys - 1 ? 0.0f : t);
    // The last key of a loop repeats the first pose one loop further on (root motion).
    if (loops && k == keys - 1) poses[k].root = poses[0].root + loop_displacement;
  }
  for (int b = 0; b < kBoneCount; ++b) {
    bool moves = b == kPelvis;
    for (const Pose& p : poses)
      if (std::fabs(std::fabs(p.q[b].w) - 1.0f) > 1e-6f) moves = true;
    if (!moves) continue;
    BoneTrack t;
    t.bone = names[b];
    for (int k = 0; k < keys; ++k) {
      const float time = duration_s * static_cast<float>(k) / static_cast<float>(keys - 1);
      glm::quat q = glm::normalize(poses[k].q[b]);
      if (!t.rotation.values.empty() && glm::dot(t.rotation.values.back(), q) < 0.0f) q = -q;
      t.rotation.times_s.push_back(time);
      t.rotation.values.push_back(q);
      if (b == kPelvis) {
        t.translation.times_s.push_back(time);
        t.translation.values.push_back(poses[k].root);
      }
    }
    clip.tracks.push_back(std::move(t));
  }
  return clip;
}

// ---- walk -------------------------------------------------------------------------------
constexpr float kWalkCycleS = 1.1f;

// Sagittal joint angles (degrees, flexion positive) at gait phase p (0 = heel strike of that leg).
// Shapes after Perry & Burnfield 2010, ch. 4-5 (normal free walking).
float hipFlex(float p) { return 8.0f + 17.0f * std::cos(2.0f * kPi * p) + 2.0f * bump(p, 0.85f, 0.08f); }
float kneeFlex(float p) {
  return 4.0f + 13.0f * bump(p, 0.14f, 0.07f) + 56.0f * bump(p, 0.72f, 0.11f);
}
float ankleDorsi(float p) {
  return -4.0f * bump(p, 0.05f, 0.03f) + 9.0f * bump(p, 0.42f, 0.09f) -
         16.0f * bump(p, 0.62f, 0.05f) + 2.0f * bump(p, 0.85f, 0.08f);
}
// Hip-to-ankle vector in the sagittal plane for a leg of unit length: (forward, down).
glm::vec2 ankleFromHip(float p) {
  const float h = rad(hipFlex(p)), k = rad(kneeFlex(p));
  return {kThighFrac * std::sin(h) + kShankFrac * std::sin(h - k),
          kThighFrac * std::cos(h) + kShankFrac * std::cos(h - k)};
}

struct WalkRoot {
  std::vector<glm::vec2> zy;  // forward, vertical offset per fine step
  float stride = 0.0f;
};

// Integrates the root so that the stance ankle (the lower one) stays fixed: z advances by the
// stance ankle's backward motion relative to the hip; y drops by the stance leg's shortening.
const WalkRoot& walkRoot() {
  static const WalkRoot kRoot = [] {
    constexpr int kSteps = 2000;
    WalkRoot r;
    r.zy.resize(kSteps + 1);
    float z = 0.0f;
    const float L = kClipReferenceLegLengthM;
    for (int i = 0; i <= kSteps; ++i) {
      const float p = static_cast<float>(i) / kSteps;
      const glm::vec2 al = ankleFromHip(p), ar = ankleFromHip(p + 0.5f - std::floor(p + 0.5f));
      const bool left_stance = al.y >= ar.y;
      if (i > 0) {
        const float pp = static_cast<float>(i - 1) / kSteps;
        const float ph = left_stance ? pp : pp + 0.5f - std::floor(pp + 0.5f);
        const float pn = left_stance ? p : p + 0.5f - std::floor(p + 0.5f);
        z += L * (ankleFromHip(ph).x - ankleFromHip(pn).x);
      }
      r.zy[i] = {z, L * (std::max(al.y, ar.y) - 1.0f)};
    }
    r.stride = z;
    return r;
  }();
  return kRoot;
}

Pose walkPose(float t) {
  const float p = t / kWalkCycleS - std::floor(t / kWalkCycleS);
  const float pr = p + 0.5f - std::floor(p + 0.5f);
  Pose o;
  const WalkRoot& wr = walkRoot();
  const float fi = p * static_cast<float>(wr.zy.size() - 1);
  const std::size_t i0 = std::min<std::size_t>(static_cast<std::size_t>(fi), wr.zy.size() - 2);
  const float a = fi - static_cast<float>(i0);
  const glm::vec2 zy = wr.zy[i0] + a * (wr.zy[i0 + 1] - wr.zy[i0]);
  const float c = std::cos(2.0f * kPi * p), s = std::sin(2.0f * kPi * p);
  // Pelvis: lateral sway over the stance leg, rotation with the swinging leg, obliquity.
  o.root = glm::vec3(0.022f * s, zy.y, zy.x);
  const float yaw = -5.0f * c, roll = 3.5f * std::sin(4.0f * kPi * p + 0.3f);
  o.q[kPelvis] = ry(yaw) * rz(roll);
  o.q[kSpine1] = ry(-0.3f * yaw) * rz(-0.4f * roll);
  o.q[kSpine2] = ry(-0.4f * yaw) * rz(-0.3f * roll) * rx(2.0f);
  o.q[kSpine3] = ry(-0.5f * yaw) * rz(-0.3f * roll);
  o.q[kNeck] = ry(0.1f * yaw) * rx(-1.0f);
  o.q[kHead] = rz(0.2f * roll) * rx(-1.0f);
  // Legs (relative to the pelvis, whose yaw/roll we undo in the thigh so the feet point ahead).
  // The lateral sway is taken by the legs leaning against it (as in idle), so the stance foot
  // does not slide sideways.
  const float lean = std::atan(o.root.x / kClipReferenceLegLengthM) * 180.0f / kPi;
  const glm::quat undo = glm::inverse(o.q[kPelvis]) * rz(-lean);
  o.q[kThighL] = undo * rx(-hipFlex(p)) * rz(-1.5f);
  o.q[kCalfL] = rx(kneeFlex(p));
  o.q[kFootL] = rx(-ankleDorsi(p));
  o.q[kThighR] = undo * rx(-hipFlex(pr)) * rz(1.5f);
  o.q[kCalfR] = rx(kneeFlex(pr));
  o.q[kFootR] = rx(-ankleDorsi(pr));
  o.q[kBallL] = rx(-20.0f * bump(p, 0.58f, 0.05f));
  o.q[kBallR] = rx(-20.0f * bump(pr, 0.58f, 0.05f));
  // Arms swing opposite to the legs: left arm forward with the right leg (phase 0.5).
  const float swing_l = 4.0f - 14.0f * c, swing_r = 4.0f + 14.0f * c;
  o.q[kClavL] = rz(-4.0f);
  o.q[kClavR] = rz(4.0f);
  // Adducted 27 degrees from the 40-degree A-pose: the arms hang 13 degrees out from the vertical,
  // so the hands pass beside the hips (42 mm or more clear on the default women's 38 figurine)
  // instead of brushing them, and a skirt or T-shirt hem between hand and hip is not pinched.
  o.q[kUpperL] = upperArm(true, 27.0f, swing_l);
  o.q[kUpperR] = upperArm(false, 27.0f, swing_r);
  o.q[kLowerL] = elbow(true, 14.0f + 0.6f * std::max(swing_l, 0.0f));
  o.q[kLowerR] = elbow(false, 14.0f + 0.6f * std::max(swing_r, 0.0f));
  o.q[kHandL] = rz(-5.0f);
  o.q[kHandR] = rz(5.0f);
  return o;
}

// ---- idle --------------------------------------------------------------------------------
constexpr float kIdleS = 8.0f;

Pose idlePose(float t) {
  Pose o;
  const float breath = 0.5f - 0.5f * std::cos(2.0f * kPi * t / 4.0f);  // 0 exhaled .. 1 inhaled
  const float shift = std::sin(2.0f * kPi * t / kIdleS);               // -1 right .. +1 left
  const float L = kClipReferenceLegLengthM;
  const float dx = 0.03f * shift;  // pelvis over the loaded leg
  o.root = glm::vec3(dx, -0.004f * std::fabs(shift), 0.0f);
  const float roll = -2.0f * shift;  // the unloaded side's hip drops
  o.q[kPelvis] = rz(roll) * ry(1.5f * std::sin(2.0f * kPi * t / kIdleS + 1.0f));
  o.q[kSpine1] = rz(-0.5f * roll);
  o.q[kSpine2] = rz(-0.4f * roll) * rx(-1.2f * breath);
  o.q[kSpine3] = rz(-0.3f * roll) * rx(-1.8f * breath);
  o.q[kNeck] = rx(1.0f * breath) * ry(3.0f * std::sin(2.0f * kPi * t / kIdleS * 1.5f));
  o.q[kHead] = rx(0.8f * breath + 1.5f * std::sin(2.0f * kPi * t / kIdleS * 0.5f));
  o.q[kClavL] = rz(1.5f * breath - 3.0f);
  o.q[kClavR] = rz(-1.5f * breath + 3.0f);
  o.q[kUpperL] = upperArm(true, 33.0f - 1.5f * breath, 3.0f);
  o.q[kUpperR] = upperArm(false, 33.0f - 1.5f * breath, 3.0f);
  o.q[kLowerL] = elbow(true, 12.0f);
  o.q[kLowerR] = elbow(false, 12.0f);
  // Feet stay where they are: each leg leans by the angle the pelvis moved sideways (small-angle
  // geometry of a straight leg of length L), corrected for the pelvis roll.
  const float lean = std::atan(dx / L) * 180.0f / kPi;
  const glm::quat undo = glm::inverse(o.q[kPelvis]);
  o.q[kThighL] = undo * rz(-lean);
  o.q[kThighR] = undo * rz(-lean);
  // The unloaded knee relaxes a little.
  o.q[kCalfL] = rx(2.0f + 4.0f * std::max(-shift, 0.0f));
  o.q[kCalfR] = rx(2.0f + 4.0f * std::max(shift, 0.0f));
  o.q[kThighL] = o.q[kThighL] * rx(-2.0f * std::max(-shift, 0.0f));
  o.q[kThighR] = o.q[kThighR] * rx(-2.0f * std::max(shift, 0.0f));
  o.q[kFootL] = rz(lean);
  o.q[kFootR] = rz(lean);
  return o;
}

// ---- turn on the spot -----------------------------------------------------------------------
constexpr float kTurnS = 2.0f;

Pose turnPose(float t) {
  Pose o;
  const float yaw = 90.0f * smoothstep(0.15f, 1.75f, t);
  o.q[kPelvis] = ry(yaw);
  // Two steps: left foot lifts and re-plants (0.2-0.9 s), then the right (0.9-1.6 s).
  const float lift_l = std::sin(kPi * std::clamp((t - 0.2f) / 0.7f, 0.0f, 1.0f));
  const float lift_r = std::sin(kPi * std::clamp((t - 0.9f) / 0.7f, 0.0f, 1.0f));
  o.q[kThighL] = rx(-22.0f * lift_l) * ry(-8.0f * lift_l);
  o.q[kCalfL] = rx(40.0f * lift_l);
  o.q[kFootL] = rx(10.0f * lift_l);
  o.q[kThighR] = rx(-22.0f * lift_r) * ry(-8.0f * lift_r);
  o.q[kCalfR] = rx(40.0f * lift_r);
  o.q[kFootR] = rx(10.0f * lift_r);
  // The stance leg carries the body: pelvis a little lower and over it.
  o.root = glm::vec3(0.02f * (lift_l - lift_r), -0.01f * (lift_l + lift_r), 0.0f);
  // Head and chest lead the turn.
  const float lead = 12.0f * (smoothstep(0.0f, 0.8f, t) - smoothstep(1.0f, 1.9f, t));
  o.q[kSpine3] = ry(0.4f * lead);
  o.q[kNeck] = ry(0.6f * lead);
  o.q[kUpperL] = upperArm(true, 30.0f, 5.0f);
  o.q[kUpperR] = upperArm(false, 30.0f, 5.0f);
  o.q[kLowerL] = elbow(true, 18.0f);
  o.q[kLowerR] = elbow(false, 18.0f);
  return o;
}

// ---- arms raised --------------------------------------------------------------------------
constexpr float kArmsS = 3.0f;

Pose armsPose(float t) {
  Pose o;
  const float up = smoothstep(0.1f, 1.0f, t) - smoothstep(2.0f, 2.9f, t);
  // Overhead: shoulder elevation through the frontal plane, shared clavicle/upper arm
  // (scapulohumeral rhythm about 1:2, Inman et al. 1944).
  o.q[kClavL] = rz(22.0f * up);
  o.q[kClavR] = rz(-22.0f * up);
  o.q[kUpperL] = rz(108.0f * up) * rx(-8.0f * up);
  o.q[kUpperR] = rz(-108.0f * up) * rx(-8.0f * up);
  o.q[kLowerL] = elbow(true, 10.0f * up);
  o.q[kLowerR] = elbow(false, 10.0f * up);
  o.q[kSpine3] = rx(-3.0f * up);
  o.q[kHead] = rx(-6.0f * up);
  return o;
}

}  // namespace

const std::vector<GeneratedClipInfo>& generatedClips() {
  static const std::vector<GeneratedClipInfo> kClips = {
      {"idle", "standing: breathing and a slow weight shift", true},
      {"walk", "one walk cycle with root motion (1.1 s)", true},
      {"turn", "a 90 degree turn to the left on the spot", false},
      {"arms_raised", "both arms raised overhead, held, lowered", true},
  };
  return kClips;
}

core::Result<Clip> makeGeneratedClip(const std::string& name) {
  if (name == "idle") return sampleClip("idle", kIdleS, true, idlePose, glm::vec3(0.0f));
  if (name == "walk")
    return sampleClip("walk", kWalkCycleS, true, walkPose, glm::vec3(0.0f, 0.0f, walkRoot().stride));
  if (name == "turn") return sampleClip("turn", kTurnS, false, turnPose, glm::vec3(0.0f));
  if (name == "arms_raised") return sampleClip("arms_raised", kArmsS, true, armsPose, glm::vec3(0.0f));
  std::string known;
  for (const GeneratedClipInfo& c : generatedClips()) known += (known.empty() ? "" : ", ") + c.name;
  return core::Status::notFound("clip = '" + name + "': not a generated clip (known: " + known + ")");
}

}  // namespace figurine::avatar
