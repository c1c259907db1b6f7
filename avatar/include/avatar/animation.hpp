// Skeletal animation runtime: keyframed clips, sampling, blending and local-to-model conversion,
// in the input -> build -> runtime shape of ozz-animation (Clip is editable input; buildAnimation
// binds it to one Skeleton and returns an immutable Animation; per-frame work is done by small
// jobs over spans whose run() validates everything first and writes nothing on failure).
//
// Pose model. Our skeletons have no rest rotations (pool bones are pure offsets, see pool.hpp), so
// the rest local transform of bone i is T(head_i - head_parent). A clip drives, per bone:
//   rotation    the local rotation relative to the rest pose (= the absolute local rotation, since
//               rest rotations are the identity), in the parent's frame;
//   translation an offset added to the rest local translation, in metres of the clip's reference
//               skeleton; it is scaled by leg length (legLengthM) when the clip is bound to a
//               skeleton, so that feet do not slide on a shorter or taller figurine;
//   scale       an optional local scale (1 = rest).
// Bones without a track keep their rest transform. Clips that animate only rotations and the root
// translation (everything generated or retargeted here) never stretch a bone.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "avatar/skeleton.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// A local bone transform: translation (metres), rotation (unit quaternion), scale.
struct Transform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  ///< w, x, y, z
  glm::vec3 scale{1.0f};
};

/// How a track is interpolated between keys.
enum class Interpolation {
  kStep,         ///< hold the previous key
  kLinear,       ///< lerp for vectors, shortest-path slerp for rotations
  kCubicSpline,  ///< glTF 2.0 cubic Hermite spline (Appendix C) with in/out tangents per key
};
const char* interpolationName(Interpolation i);  ///< "step" / "linear" / "cubic"

/// Keys of one animated property. `values` has one entry per key, or three per key for
/// kCubicSpline (in-tangent, value, out-tangent; tangents in units per second, as in glTF).
template <class T>
struct Track {
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times_s;  ///< strictly increasing, finite, >= 0
  std::vector<T> values;

  bool empty() const { return times_s.empty(); }
};
using Vec3Track = Track<glm::vec3>;
using QuatTrack = Track<glm::quat>;

/// The tracks of one bone, addressed by bone name. Empty tracks leave that property at rest.
struct BoneTrack {
  std::string bone;
  QuatTrack rotation;     ///< local rotation relative to rest
  Vec3Track translation;  ///< offset from the rest local translation, metres (reference skeleton)
  Vec3Track scale;        ///< local scale
};

/// An editable animation clip (input of buildAnimation).
struct Clip {
  std::string name;
  float duration_s = 0.0f;  ///< > 0; keys beyond it are rejected
  std::vector<BoneTrack> tracks;
  /// Leg length (legLengthM) of the skeleton the translations were made for; 0 = never scale.
  float reference_leg_length_m = 0.0f;
  /// Root displacement after one full loop (e.g. one walk cycle forward), metres of the reference
  /// skeleton. Looped sampling adds it once per completed loop so that root motion accumulates.
  glm::vec3 loop_displacement_m{0.0f};

  /// Checks duration, names (non-empty, unique), key times (finite, increasing, within duration),
  /// value counts per interpolation and finiteness; rotations must be non-zero quaternions.
  core::Status validate() const;
  /// The track of `bone`, or nullptr.
  const BoneTrack* find(const std::string& bone) const;
};

/// Leg length used to scale root motion: |thigh_l| + |calf_l| (hip to ankle along the bones), or
/// the height of the root head when the skeleton has no such bones. Metres.
float legLengthM(const Skeleton& skeleton);

/// Options of buildAnimation.
struct AnimationBuildOptions {
  /// Track bone names missing from the skeleton: rejected (kNotFound) unless this is true, in which
  /// case they are ignored (e.g. finger tracks on a skeleton without fingers).
  bool ignore_unknown_bones = false;
};

/// A clip bound to one skeleton: one (possibly empty) track per bone in skeleton order, the rest
/// pose, and the translation scale legLengthM(skeleton) / reference_leg_length_m. Immutable.
class Animation {
 public:
  const std::string& name() const { return m_name; }
  float duration() const { return m_duration_s; }
  std::size_t boneCount() const { return m_rest.size(); }
  std::span<const Transform> restPose() const { return m_rest; }
  float translationScale() const { return m_translation_scale; }
  const glm::vec3& loopDisplacement() const { return m_loop_displacement_m; }

  // Per-bone tracks (empty when the clip does not animate that property of the bone).
  const QuatTrack& rotation(std::size_t bone) const { return m_rotation[bone]; }
  const Vec3Track& translation(std::size_t bone) const { return m_translation[bone]; }
  const Vec3Track& scale(std::size_t bone) const { return m_scale[bone]; }

 private:
  friend core::Result<Animation> buildAnimation(const Clip&, const Skeleton&,
                                                const AnimationBuildOptions&);
  std::string m_name;
  float m_duration_s = 0.0f;
  float m_translation_scale = 1.0f;
  glm::vec3 m_loop_displacement_m{0.0f};
  std::vector<Transform> m_rest;
  std::vector<QuatTrack> m_rotation;
  std::vector<Vec3Track> m_translation;
  std::vector<Vec3Track> m_scale;
};

/// Validates `clip` and `skeleton` and binds the clip's tracks to the skeleton's bones by name.
core::Result<Animation> buildAnimation(const Clip& clip, const Skeleton& skeleton,
                                       const AnimationBuildOptions& options = {});

/// Rest local transforms of `skeleton` (translations head - parent head, identity rotations).
/// `out` must hold one entry per bone; returns kInvalidArgument otherwise (nothing written).
core::Status restLocalPose(const Skeleton& skeleton, std::span<Transform> out);

/// Samples an Animation at one time into local transforms (one per bone). No allocation.
struct SamplingJob {
  const Animation* animation = nullptr;
  float time_s = 0.0f;  ///< finite, |t| <= 1e6 s; wrapped into [0, duration) when looping, else clamped
  bool loop = true;
  std::span<Transform> output;  ///< boneCount() entries
  /// Fails (kInvalidArgument) on a null animation, a non-finite or too large time or a wrong
  /// output size.
  core::Status run() const;
};

/// Blends two local poses: out = (1 - weight) * a + weight * b (lerp for translation and scale,
/// shortest-path slerp for rotation). Output may alias a or b. No allocation.
struct BlendingJob {
  std::span<const Transform> a;
  std::span<const Transform> b;
  float weight = 0.0f;  ///< [0, 1]: 0 gives a, 1 gives b
  std::span<Transform> output;
  core::Status run() const;
};

/// Local transforms -> model-space matrices, M_i = M_parent(i) * T_i * R_i * S_i. No allocation.
struct LocalToModelJob {
  const Skeleton* skeleton = nullptr;
  std::span<const Transform> input;  ///< one per bone
  std::span<glm::mat4> output;       ///< one per bone
  core::Status run() const;
};

/// Shortest-path spherical linear interpolation of unit quaternions (Shoemake 1985, "Animating
/// rotation with quaternion curves": slerp(q0, q1, t) = q0 (q0^-1 q1)^t, with q1 negated when
/// dot(q0, q1) < 0 so the arc is at most 180 degrees); falls back to normalised lerp for nearly
/// parallel inputs. The result is unit length.
glm::quat slerpShortest(const glm::quat& q0, const glm::quat& q1, float t);

/// Value of a track at `time_s` (clamped to the key range). Rotations are normalised.
glm::vec3 sampleTrack(const Vec3Track& track, float time_s);
glm::quat sampleTrack(const QuatTrack& track, float time_s);

}  // namespace figurine::avatar
