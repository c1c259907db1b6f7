#include "avatar/animation_gltf.hpp"

#include <cmath>
#include <map>

namespace figurine::avatar {
namespace gl = core::gltf;
namespace {

Interpolation fromGltf(gl::AnimInterpolation i) {
  switch (i) {
    case gl::AnimInterpolation::kStep: return Interpolation::kStep;
    case gl::AnimInterpolation::kLinear: return Interpolation::kLinear;
    case gl::AnimInterpolation::kCubicSpline: return Interpolation::kCubicSpline;
  }
  return Interpolation::kLinear;
}

gl::AnimInterpolation toGltf(Interpolation i) {
  switch (i) {
    case Interpolation::kStep: return gl::AnimInterpolation::kStep;
    case Interpolation::kLinear: return gl::AnimInterpolation::kLinear;
    case Interpolation::kCubicSpline: return gl::AnimInterpolation::kCubicSpline;
  }
  return gl::AnimInterpolation::kLinear;
}

bool isIdentity(const glm::quat& q) {
  return std::fabs(std::fabs(q.w) - 1.0f) < 1e-5f;
}

}  // namespace

int findGltfAnimation(const gl::Document& doc, const std::string& name) {
  for (std::size_t i = 0; i < doc.animations.size(); ++i)
    if (doc.animations[i].name == name) return static_cast<int>(i);
  return -1;
}

core::Result<Clip> clipFromGltf(const gl::Document& doc, int index, const Skeleton* skeleton,
                                std::string* warning) {
  if (index < 0 || index >= static_cast<int>(doc.animations.size()))
    return core::Status::notFound("glTF animation index " + std::to_string(index) +
                                  " out of range (the file has " +
                                  std::to_string(doc.animations.size()) + ")");
  const gl::Animation& src = doc.animations[index];
  Clip clip;
  clip.name = src.name.empty() ? "animation_" + std::to_string(index) : src.name;
  const std::string where = "glTF animation '" + clip.name + "'";
  std::map<int, std::size_t> track_of_node;
  int ignored_weights = 0;
  float last = 0.0f;
  for (std::size_t c = 0; c < src.channels.size(); ++c) {
    const gl::AnimChannel& ch = src.channels[c];
    const std::string cn = where + " channel " + std::to_string(c);
    if (ch.node < 0 || ch.node >= static_cast<int>(doc.nodes.size()))
      return core::Status::parseError(cn + ": node " + std::to_string(ch.node) + " out of range");
    if (ch.path == gl::AnimPath::kWeights) {
      ++ignored_weights;
      continue;
    }
    const gl::Node& node = doc.nodes[ch.node];
    auto [it, inserted] = track_of_node.try_emplace(ch.node, clip.tracks.size());
    if (inserted) {
      BoneTrack t;
      t.bone = node.name.empty() ? "node_" + std::to_string(ch.node) : node.name;
      clip.tracks.push_back(std::move(t));
    }
    BoneTrack& bt = clip.tracks[it->second];
    const bool cubic = ch.interpolation == gl::AnimInterpolation::kCubicSpline;
    const std::size_t per = cubic ? 3 : 1;
    const std::size_t comps = ch.path == gl::AnimPath::kRotation ? 4 : 3;
    if (ch.times_s.empty() || ch.values.size() != ch.times_s.size() * per * comps)
      return core::Status::parseError(cn + ": " + std::to_string(ch.values.size()) +
                                      " values for " + std::to_string(ch.times_s.size()) + " keys");
    last = std::max(last, ch.times_s.back());
    if (ch.path == gl::AnimPath::kRotation) {
      if (!bt.rotation.empty())
        return core::Status::unsupported(cn + ": node '" + bt.bone + "' has two rotation channels");
      if (!isIdentity(node.rotation))
        return core::Status::unsupported(cn + ": node '" + bt.bone +
                                         "' has a rest rotation; only skeletons without rest "
                                         "rotations (as Figurine writes them) are supported");
      bt.rotation.interpolation = fromGltf(ch.interpolation);
      bt.rotation.times_s = ch.times_s;
      for (std::size_t k = 0; k < ch.values.size(); k += 4)
        bt.rotation.values.emplace_back(ch.values[k + 3], ch.values[k], ch.values[k + 1],
                                        ch.values[k + 2]);
    } else {
      Vec3Track& vt = ch.path == gl::AnimPath::kTranslation ? bt.translation : bt.scale;
      if (!vt.empty())
        return core::Status::unsupported(cn + ": node '" + bt.bone + "' has two " +
                                         (ch.path == gl::AnimPath::kTranslation ? "translation"
                                                                                : "scale") +
                                         " channels");
      vt.interpolation = fromGltf(ch.interpolation);
      vt.times_s = ch.times_s;
      for (std::size_t k = 0; k < ch.values.size(); k += 3) {
        glm::vec3 v(ch.values[k], ch.values[k + 1], ch.values[k + 2]);
        // Translations become offsets from the rest translation (tangents are unchanged).
        const bool is_value = !cubic || (k / 3) % 3 == 1;
        if (ch.path == gl::AnimPath::kTranslation && is_value) v -= node.translation;
        vt.values.push_back(v);
      }
    }
  }
  // A single-key clip still needs a positive duration.
  clip.duration_s = std::max(last, 1.0f / 30.0f);
  if (skeleton != nullptr) clip.reference_leg_length_m = legLengthM(*skeleton);
  if (warning != nullptr)
    *warning = ignored_weights > 0 ? where + ": " + std::to_string(ignored_weights) +
                                         " morph-weight channels ignored"
                                   : std::string();
  auto st = clip.validate();
  if (!st.isOk()) return core::Status::parseError(st.message());
  return clip;
}

core::Status appendClipToGltf(const Clip& clip, const Skeleton& skeleton, gl::Document& doc) {
  FIG_RETURN_IF_ERROR(clip.validate());
  float scale = 1.0f;
  if (clip.reference_leg_length_m > 0.0f) {
    const float leg = legLengthM(skeleton);
    if (!(leg > 0.0f))
      return core::Status::invalidArgument("glTF export of clip '" + clip.name +
                                           "': the skeleton has no leg length");
    scale = leg / clip.reference_leg_length_m;
  }
  gl::Animation out;
  out.name = clip.name;
  for (const BoneTrack& bt : clip.tracks) {
    int node = -1;
    for (std::size_t i = 0; i < doc.nodes.size(); ++i)
      if (doc.nodes[i].name == bt.bone) {
        node = static_cast<int>(i);
        break;
      }
    if (node < 0)
      return core::Status::notFound("glTF export of clip '" + clip.name + "': bone '" + bt.bone +
                                    "' has no node in the document");
    if (!bt.rotation.empty()) {
      if (!isIdentity(doc.nodes[node].rotation))
        return core::Status::unsupported("glTF export of clip '" + clip.name + "': node '" +
                                         bt.bone + "' has a rest rotation");
      gl::AnimChannel ch;
      ch.node = node;
      ch.path = gl::AnimPath::kRotation;
      ch.interpolation = toGltf(bt.rotation.interpolation);
      ch.times_s = bt.rotation.times_s;
      for (const glm::quat& q : bt.rotation.values) {
        ch.values.insert(ch.values.end(), {q.x, q.y, q.z, q.w});
      }
      out.channels.push_back(std::move(ch));
    }
    for (int which = 0; which < 2; ++which) {
      const Vec3Track& vt = which == 0 ? bt.translation : bt.scale;
      if (vt.empty()) continue;
      gl::AnimChannel ch;
      ch.node = node;
      ch.path = which == 0 ? gl::AnimPath::kTranslation : gl::AnimPath::kScale;
      ch.interpolation = toGltf(vt.interpolation);
      ch.times_s = vt.times_s;
      const bool cubic = vt.interpolation == Interpolation::kCubicSpline;
      for (std::size_t k = 0; k < vt.values.size(); ++k) {
        glm::vec3 v = vt.values[k];
        if (which == 0) {
          v *= scale;
          if (!cubic || k % 3 == 1) v += doc.nodes[node].translation;
        }
        ch.values.insert(ch.values.end(), {v.x, v.y, v.z});
      }
      out.channels.push_back(std::move(ch));
    }
  }
  doc.animations.push_back(std::move(out));
  return core::Status::ok();
}

}  // namespace figurine::avatar
