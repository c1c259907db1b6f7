#include "avatar/animation.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace figurine::avatar {
namespace {

// Beyond this float time loses sub-millisecond resolution and accumulated root motion could
// overflow; 1e6 s is over 11 days of continuous playback.
constexpr float kMaxSampleTimeS = 1.0e6f;

bool finite3(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool finiteQ(const glm::quat& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}
bool finiteV(const glm::vec3& v) { return finite3(v); }
bool finiteV(const glm::quat& q) { return finiteQ(q); }

std::string fmt(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return buf;
}

template <class T>
core::Status validateTrack(const Track<T>& t, const std::string& where, float duration_s,
                           bool is_rotation) {
  if (t.times_s.empty()) {
    if (!t.values.empty())
      return core::Status::invalidArgument(where + ": " + std::to_string(t.values.size()) +
                                           " values but no key times");
    return core::Status::ok();
  }
  const std::size_t per_key = t.interpolation == Interpolation::kCubicSpline ? 3 : 1;
  if (t.values.size() != t.times_s.size() * per_key)
    return core::Status::invalidArgument(
        where + ": " + std::to_string(t.values.size()) + " values for " +
        std::to_string(t.times_s.size()) + " keys; " + interpolationName(t.interpolation) +
        " needs " + std::to_string(per_key) + " per key");
  for (std::size_t k = 0; k < t.times_s.size(); ++k) {
    const float tk = t.times_s[k];
    if (!std::isfinite(tk) || tk < 0.0f)
      return core::Status::invalidArgument(where + ": key " + std::to_string(k) + " time = " +
                                           fmt(tk) + " s must be finite and >= 0");
    if (k > 0 && !(tk > t.times_s[k - 1]))
      return core::Status::invalidArgument(where + ": key " + std::to_string(k) + " time = " +
                                           fmt(tk) + " s must be above the previous key (" +
                                           fmt(t.times_s[k - 1]) + " s)");
    if (tk > duration_s * (1.0f + 1e-5f) + 1e-6f)
      return core::Status::invalidArgument(where + ": key " + std::to_string(k) + " time = " +
                                           fmt(tk) + " s must not exceed duration_s = " +
                                           fmt(duration_s) + " s");
  }
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    if (!finiteV(t.values[k]))
      return core::Status::invalidArgument(where + ": value " + std::to_string(k) +
                                           " must be finite");
    if constexpr (std::is_same_v<T, glm::quat>) {
      // Tangents of a cubic rotation track may be zero; values may not.
      const bool is_value = per_key == 1 || k % 3 == 1;
      if (is_rotation && is_value && glm::length(t.values[k]) < 1e-6f)
        return core::Status::invalidArgument(where + ": rotation " + std::to_string(k / per_key) +
                                             " must be a non-zero quaternion");
    }
  }
  return core::Status::ok();
}

// Finds the key interval [k, k+1] containing time t (t already clamped into the key range).
std::size_t findKey(const std::vector<float>& times, float t) {
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin());
  return k == 0 ? 0 : std::min(k - 1, times.size() - 1);
}

// glTF 2.0 Appendix C cubic Hermite: p(s) = (2s^3-3s^2+1) v_k + (s^3-2s^2+s) dt b_k
//                                        + (-2s^3+3s^2) v_k+1 + (s^3-s^2) dt a_k+1,
// with b_k the out-tangent of key k and a_k+1 the in-tangent of key k+1.
template <class T>
T hermite(const T& v0, const T& out0, const T& in1, const T& v1, float s, float dt) {
  const float s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v0 + (s3 - 2 * s2 + s) * dt * out0 + (-2 * s3 + 3 * s2) * v1 +
         (s3 - s2) * dt * in1;
}

template <class T, class Lerp>
T sampleGeneric(const Track<T>& track, float time_s, Lerp lerp) {
  const auto& times = track.times_s;
  const bool cubic = track.interpolation == Interpolation::kCubicSpline;
  auto value = [&](std::size_t k) -> const T& { return track.values[cubic ? 3 * k + 1 : k]; };
  if (time_s <= times.front()) return value(0);
  if (time_s >= times.back()) return value(times.size() - 1);
  const std::size_t k = findKey(times, time_s);
  const float t0 = times[k], t1 = times[k + 1];
  const float dt = t1 - t0;
  const float s = std::clamp((time_s - t0) / dt, 0.0f, 1.0f);
  switch (track.interpolation) {
    case Interpolation::kStep:
      return value(k);
    case Interpolation::kLinear:
      return lerp(value(k), value(k + 1), s);
    case Interpolation::kCubicSpline:
      return hermite(track.values[3 * k + 1], track.values[3 * k + 2], track.values[3 * k + 3],
                     track.values[3 * k + 4], s, dt);
  }
  return value(k);
}

}  // namespace

const char* interpolationName(Interpolation i) {
  switch (i) {
    case Interpolation::kStep: return "step";
    case Interpolation::kLinear: return "linear";
    case Interpolation::kCubicSpline: return "cubic";
  }
  return "?";
}

glm::quat slerpShortest(const glm::quat& q0, const glm::quat& q1_in, float t) {
  glm::quat q1 = q1_in;
  float d = glm::dot(q0, q1);
  // q and -q are the same rotation; taking the one within 90 degrees of q0 (in 4D) gives the
  // shorter of the two arcs in 3D (Shoemake 1985).
  if (d < 0.0f) {
    q1 = -q1;
    d = -d;
  }
  if (d > 0.9995f) return glm::normalize(q0 + t * (q1 - q0));
  const float theta = std::acos(std::min(d, 1.0f));
  const float s = std::sin(theta);
  const float w0 = std::sin((1.0f - t) * theta) / s;
  const float w1 = std::sin(t * theta) / s;
  return glm::normalize(w0 * q0 + w1 * q1);
}

glm::vec3 sampleTrack(const Vec3Track& track, float time_s) {
  if (track.empty()) return glm::vec3(0.0f);
  return sampleGeneric(track, time_s, [](const glm::vec3& a, const glm::vec3& b, float s) {
    return a + s * (b - a);
  });
}

glm::quat sampleTrack(const QuatTrack& track, float time_s) {
  if (track.empty()) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  const glm::quat q = sampleGeneric(track, time_s, slerpShortest);
  const float len = glm::length(q);
  return len > 1e-12f ? q / len : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
}

core::Status Clip::validate() const {
  const std::string where = "clip '" + name + "'";
  if (!std::isfinite(duration_s) || duration_s <= 0.0f)
    return core::Status::invalidArgument(where + ": duration_s = " + fmt(duration_s) +
                                         " s must be finite and above 0");
  if (!std::isfinite(reference_leg_length_m) || reference_leg_length_m < 0.0f)
    return core::Status::invalidArgument(where + ": reference_leg_length_m = " +
                                         fmt(reference_leg_length_m) +
                                         " m must be finite and >= 0");
  if (!finite3(loop_displacement_m))
    return core::Status::invalidArgument(where + ": loop_displacement_m must be finite");
  std::set<std::string> names;
  for (const BoneTrack& bt : tracks) {
    if (bt.bone.empty()) return core::Status::invalidArgument(where + ": a track has no bone name");
    if (!names.insert(bt.bone).second)
      return core::Status::invalidArgument(where + ": bone '" + bt.bone +
                                           "' has more than one track");
    const std::string w = where + ", bone '" + bt.bone + "'";
    FIG_RETURN_IF_ERROR(validateTrack(bt.rotation, w + " rotation", duration_s, true));
    FIG_RETURN_IF_ERROR(validateTrack(bt.translation, w + " translation", duration_s, false));
    FIG_RETURN_IF_ERROR(validateTrack(bt.scale, w + " scale", duration_s, false));
  }
  return core::Status::ok();
}

const BoneTrack* Clip::find(const std::string& bone) const {
  for (const BoneTrack& t : tracks)
    if (t.bone == bone) return &t;
  return nullptr;
}

float legLengthM(const Skeleton& skeleton) {
  const int thigh = skeleton.find("thigh_l");
  const int calf = skeleton.find("calf_l");
  if (thigh >= 0 && calf >= 0)
    return glm::length(skeleton.bones[thigh].direction()) +
           glm::length(skeleton.bones[calf].direction());
  if (skeleton.bones.empty()) return 0.0f;
  return std::max(skeleton.bones[0].head_m.y, 0.0f);
}

core::Status restLocalPose(const Skeleton& skeleton, std::span<Transform> out) {
  if (out.size() != skeleton.bones.size())
    return core::Status::invalidArgument("rest pose: output has " + std::to_string(out.size()) +
                                         " transforms, the skeleton " +
                                         std::to_string(skeleton.bones.size()) + " bones");
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Bone& b = skeleton.bones[i];
    const glm::vec3 parent_head = b.parent >= 0 ? skeleton.bones[b.parent].head_m : glm::vec3(0);
    out[i] = Transform{b.head_m - parent_head, glm::quat(1, 0, 0, 0), glm::vec3(1.0f)};
  }
  return core::Status::ok();
}

core::Result<Animation> buildAnimation(const Clip& clip, const Skeleton& skeleton,
                                       const AnimationBuildOptions& options) {
  FIG_RETURN_IF_ERROR(clip.validate());
  FIG_RETURN_IF_ERROR(skeleton.validate());
  Animation a;
  a.m_name = clip.name;
  a.m_duration_s = clip.duration_s;
  const std::size_t n = skeleton.bones.size();
  a.m_rest.resize(n);
  FIG_RETURN_IF_ERROR(restLocalPose(skeleton, a.m_rest));
  a.m_rotation.resize(n);
  a.m_translation.resize(n);
  a.m_scale.resize(n);
  if (clip.reference_leg_length_m > 0.0f) {
    const float leg = legLengthM(skeleton);
    if (!(leg > 0.0f))
      return core::Status::invalidArgument("clip '" + clip.name +
                                           "': the skeleton has no leg length to scale root "
                                           "motion by (no thigh_l/calf_l and root at height 0)");
    a.m_translation_scale = leg / clip.reference_leg_length_m;
  }
  a.m_loop_displacement_m = clip.loop_displacement_m * a.m_translation_scale;
  for (const BoneTrack& bt : clip.tracks) {
    const int b = skeleton.find(bt.bone);
    if (b < 0) {
      if (options.ignore_unknown_bones) continue;
      return core::Status::notFound("clip '" + clip.name + "': bone '" + bt.bone +
                                    "' is not in the skeleton");
    }
    a.m_rotation[b] = bt.rotation;
    a.m_translation[b] = bt.translation;
    a.m_scale[b] = bt.scale;
  }
  return a;
}

core::Status SamplingJob::run() const {
  if (animation == nullptr) return core::Status::invalidArgument("sampling: animation is null");
  if (!std::isfinite(time_s) || std::fabs(time_s) > kMaxSampleTimeS)
    return core::Status::invalidArgument("sampling: time_s = " + fmt(time_s) +
                                         " s must be finite and within +-1e6 s");
  const Animation& a = *animation;
  if (output.size() != a.boneCount())
    return core::Status::invalidArgument("sampling: output has " +
                                         std::to_string(output.size()) + " transforms, the '" +
                                         a.name() + "' animation " +
                                         std::to_string(a.boneCount()) + " bones");
  const float d = a.duration();
  float t = time_s;
  float loops = 0.0f;
  if (loop) {
    loops = std::floor(t / d);
    t -= loops * d;
    if (t >= d) t = 0.0f;  // rounding at the upper edge
    if (t < 0.0f) t = 0.0f;
  } else {
    t = std::clamp(t, 0.0f, d);
  }
  const std::span<const Transform> rest = a.restPose();
  const float scale = a.translationScale();
  for (std::size_t i = 0; i < output.size(); ++i) {
    Transform x = rest[i];
    if (!a.rotation(i).empty()) x.rotation = sampleTrack(a.rotation(i), t);
    if (!a.translation(i).empty()) x.translation += scale * sampleTrack(a.translation(i), t);
    if (!a.scale(i).empty()) x.scale = sampleTrack(a.scale(i), t);
    output[i] = x;
  }
  // Root motion accumulates over completed loops (bone 0 is the root: parents come first).
  if (loop && loops != 0.0f && !output.empty()) output[0].translation += loops * a.loopDisplacement();
  return core::Status::ok();
}

core::Status BlendingJob::run() const {
  if (a.size() != b.size() || output.size() != a.size())
    return core::Status::invalidArgument("blending: pose sizes differ (a " +
                                         std::to_string(a.size()) + ", b " +
                                         std::to_string(b.size()) + ", output " +
                                         std::to_string(output.size()) + ")");
  if (!std::isfinite(weight) || weight < 0.0f || weight > 1.0f)
    return core::Status::invalidArgument("blending: weight = " + fmt(weight) +
                                         " must be in [0, 1]");
  for (std::size_t i = 0; i < output.size(); ++i) {
    const Transform& x = a[i];
    const Transform& y = b[i];
    Transform r;
    r.translation = x.translation + weight * (y.translation - x.translation);
    r.scale = x.scale + weight * (y.scale - x.scale);
    r.rotation = slerpShortest(x.rotation, y.rotation, weight);
    output[i] = r;
  }
  return core::Status::ok();
}

core::Status LocalToModelJob::run() const {
  if (skeleton == nullptr) return core::Status::invalidArgument("local-to-model: skeleton is null");
  const std::size_t n = skeleton->bones.size();
  if (input.size() != n || output.size() != n)
    return core::Status::invalidArgument("local-to-model: input has " +
                                         std::to_string(input.size()) + " and output " +
                                         std::to_string(output.size()) +
                                         " transforms, the skeleton " + std::to_string(n) +
                                         " bones");
  for (std::size_t i = 0; i < n; ++i) {
    const int p = skeleton->bones[i].parent;
    if (p >= static_cast<int>(i))
      return core::Status::invalidArgument("local-to-model: bone " + std::to_string(i) +
                                           " has parent " + std::to_string(p) +
                                           "; parents must come first");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Transform& x = input[i];
    glm::mat4 local = glm::mat4_cast(x.rotation);
    local[0] *= x.scale.x;
    local[1] *= x.scale.y;
    local[2] *= x.scale.z;
    local[3] = glm::vec4(x.translation, 1.0f);
    const int p = skeleton->bones[i].parent;
    output[i] = p >= 0 ? output[p] * local : local;
  }
  return core::Status::ok();
}

}  // namespace figurine::avatar
