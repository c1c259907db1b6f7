#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "avatar/animation.hpp"
#include "avatar/animation_gltf.hpp"
#include "avatar/bvh.hpp"
#include "avatar/clip_library.hpp"
#include "avatar/hull.hpp"
#include "avatar/pool.hpp"
#include "avatar/retarget.hpp"
#include "avatar/skinning.hpp"
#include "core/file_io.hpp"

namespace figurine::app {
namespace {

using core::Result;
using core::Status;
using nlohmann::json;
namespace gltf = core::gltf;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// --- strict JSON field readers: every message names the key path --------------------------------

Status checkKeys(const json& obj, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!obj.is_object()) return Status::parseError(where + " must be a JSON object");
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return Status::parseError(where + "." + it.key() + ": unknown key (allowed: " + list + ")");
    }
  }
  return Status::ok();
}

Result<float> readNumber(const json& v, const std::string& key, double lo, double hi) {
  if (!v.is_number()) return Status::invalidArgument(key + " = " + v.dump() + ": must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) {
    return Status::outOfRange(key + " = " + v.dump() + ": must be within " + fmt(lo) + "–" + fmt(hi));
  }
  return static_cast<float>(d);
}

Result<glm::vec3> readVec3(const json& v, const std::string& key, double lo, double hi) {
  if (!v.is_array() || v.size() != 3) {
    return Status::invalidArgument(key + " = " + v.dump() + ": must be an array of 3 numbers");
  }
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    FIG_ASSIGN_OR_RETURN(out[i], readNumber(v[static_cast<size_t>(i)], key + "[" + std::to_string(i) + "]", lo, hi));
  }
  return out;
}

Result<bool> readBool(const json& v, const std::string& key) {
  if (!v.is_boolean()) return Status::invalidArgument(key + " = " + v.dump() + ": must be true or false");
  return v.get<bool>();
}

Result<std::vector<glm::vec3>> readPoints(const json& v, const std::string& key) {
  if (!v.is_array() || v.size() < 2) {
    return Status::invalidArgument(key + ": must be an array of at least 2 points [x, y, z]");
  }
  std::vector<glm::vec3> pts;
  for (size_t i = 0; i < v.size(); ++i) {
    FIG_ASSIGN_OR_RETURN(glm::vec3 p, readVec3(v[i], key + "[" + std::to_string(i) + "]", -1e4, 1e4));
    pts.push_back(p);
  }
  return pts;
}

Result<ScenePlane> readPlane(const json& v, const std::string& key) {
  FIG_RETURN_IF_ERROR(checkKeys(v, key, {"name", "origin", "normal"}));
  ScenePlane p;
  if (v.contains("name")) {
    if (!v["name"].is_string()) return Status::invalidArgument(key + ".name must be a string");
    p.name = v["name"].get<std::string>();
  }
  if (!v.contains("origin") || !v.contains("normal")) {
    return Status::invalidArgument(key + ": needs origin and normal");
  }
  FIG_ASSIGN_OR_RETURN(p.origin, readVec3(v["origin"], key + ".origin", -1e4, 1e4));
  FIG_ASSIGN_OR_RETURN(p.normal, readVec3(v["normal"], key + ".normal", -1e4, 1e4));
  if (glm::length(p.normal) < 1e-6f) return Status::invalidArgument(key + ".normal must not be zero");
  p.normal = glm::normalize(p.normal);
  return p;
}

Result<engine::LineStrip> readRing(const json& v, const std::string& key) {
  FIG_RETURN_IF_ERROR(checkKeys(v, key, {"name", "points", "color", "closed"}));
  engine::LineStrip s;
  if (!v.contains("points")) return Status::invalidArgument(key + ": needs points");
  FIG_ASSIGN_OR_RETURN(s.points, readPoints(v["points"], key + ".points"));
  if (v.contains("color")) {
    FIG_ASSIGN_OR_RETURN(glm::vec3 c, readVec3(v["color"], key + ".color", 0, 1));
    s.color = glm::vec4(c, 1.0f);
  }
  if (v.contains("closed")) {
    FIG_ASSIGN_OR_RETURN(s.closed, readBool(v["closed"], key + ".closed"));
  }
  return s;
}

// "animation": {"clip": NAME|FILE, "time": s, "loop": bool, "in_place": bool}. A clip that names
// a file (.bvh, .glb, .gltf, optionally FILE.glb#ANIMATION) is resolved against the scene folder.
Result<SceneAnimation> readAnimation(const json& v, const std::string& key, const std::filesystem::path& base_dir) {
  FIG_RETURN_IF_ERROR(checkKeys(v, key, {"clip", "time", "loop", "in_place"}));
  SceneAnimation a;
  a.label = key + ".clip";
  if (!v.contains("clip") || !v["clip"].is_string() || v["clip"].get<std::string>().empty()) {
    return Status::invalidArgument(key + ".clip: must be a clip name or a .bvh / .glb file");
  }
  a.clip = v["clip"].get<std::string>();
  if (isClipFile(a.clip) && std::filesystem::path(a.clip).is_relative()) a.clip = (base_dir / a.clip).string();
  if (v.contains("time")) {
    FIG_ASSIGN_OR_RETURN(a.time_s, readNumber(v["time"], key + ".time", 0, 1e6));
  }
  if (v.contains("loop")) {
    FIG_ASSIGN_OR_RETURN(a.loop, readBool(v["loop"], key + ".loop"));
  }
  if (v.contains("in_place")) {
    FIG_ASSIGN_OR_RETURN(a.in_place, readBool(v["in_place"], key + ".in_place"));
  }
  return a;
}

// --- posing ------------------------------------------------------------------------------------

glm::mat4 figurineTransform(const SceneFigurine& f) {
  return glm::translate(glm::mat4(1.0f), f.translation) *
         glm::rotate(glm::mat4(1.0f), glm::radians(f.yaw_deg), glm::vec3(0, 1, 0)) *
         glm::scale(glm::mat4(1.0f), glm::vec3(f.scale));
}

// Ring of a plane on a posed triangle mesh: the segments where triangles cross the plane
// (signed distances of the three corners, linear interpolation along crossing edges).
void slice(const std::vector<glm::vec3>& pos, const std::vector<std::uint32_t>& idx,
           const ScenePlane& plane, std::vector<glm::vec3>& segments) {
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const glm::vec3 p[3] = {pos[idx[t]], pos[idx[t + 1]], pos[idx[t + 2]]};
    float d[3];
    for (int i = 0; i < 3; ++i) d[i] = glm::dot(p[i] - plane.origin, plane.normal);
    glm::vec3 hits[2];
    int n = 0;
    for (int i = 0; i < 3 && n < 2; ++i) {
      const int j = (i + 1) % 3;
      if ((d[i] < 0) != (d[j] < 0)) {
        const float s = d[i] / (d[i] - d[j]);
        hits[n++] = p[i] + s * (p[j] - p[i]);
      }
    }
    if (n == 2) {
      segments.push_back(hits[0]);
      segments.push_back(hits[1]);
    }
  }
}

Result<std::vector<ScenePlane>> planesFromExtras(const std::string& extras, const std::string& where,
                                                 std::vector<engine::LineStrip>& rings) {
  std::vector<ScenePlane> out;
  if (extras.empty()) return out;
  const json j = json::parse(extras, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return out;
  if (j.contains("figurine_planes")) {
    const json& a = j["figurine_planes"];
    if (!a.is_array()) return Status::parseError(where + " extras.figurine_planes must be an array");
    for (size_t i = 0; i < a.size(); ++i) {
      FIG_ASSIGN_OR_RETURN(ScenePlane p, readPlane(a[i], where + " extras.figurine_planes[" + std::to_string(i) + "]"));
      out.push_back(p);
    }
  }
  if (j.contains("figurine_rings")) {
    const json& a = j["figurine_rings"];
    if (!a.is_array()) return Status::parseError(where + " extras.figurine_rings must be an array");
    for (size_t i = 0; i < a.size(); ++i) {
      FIG_ASSIGN_OR_RETURN(engine::LineStrip r, readRing(a[i], where + " extras.figurine_rings[" + std::to_string(i) + "]"));
      rings.push_back(std::move(r));
    }
  }
  return out;
}

// Rings of a pool file's cutting planes as the paper measures them: the convex hull of the near
// vertices projected into the plane (Grabbe 2003 §4.2.2, eqs. 12-13), lifted back to 3D in the
// plane's frame (eqs. 8-9). Positions are the posed ones; the frame is posed with `place`.
std::vector<engine::LineStrip> poolRings(const avatar::Pool& pool, const std::vector<glm::vec3>& posed,
                                         const glm::mat4& place) {
  std::vector<engine::LineStrip> out;
  for (const avatar::CuttingPlane& plane : pool.planes) {
    const avatar::PlaneFrame rest = pool.planeFrame(plane);
    const avatar::PlaneFrame f = avatar::PlaneFrame::make(
        glm::vec3(place * glm::vec4(rest.origin, 1.0f)), glm::vec3(place * glm::vec4(rest.normal, 0.0f)),
        glm::vec3(place * glm::vec4(rest.u, 0.0f)));
    std::vector<glm::vec2> pts;
    for (std::uint32_t v : plane.near) {
      if (v < posed.size()) pts.push_back(f.project(posed[v]));
    }
    const std::vector<glm::vec2> hull = avatar::convexHull(pts);
    if (hull.size() < 3) continue;
    engine::LineStrip ring;
    for (const glm::vec2& q : hull) ring.points.push_back(f.origin + f.u * q.x + f.v * q.y);
    out.push_back(std::move(ring));
  }
  return out;
}

engine::ShadingModel shadingOf(gltf::Shading s) {
  switch (s) {
    case gltf::Shading::kSkin: return engine::ShadingModel::kSkin;
    case gltf::Shading::kFabric: return engine::ShadingModel::kFabric;
    default: return engine::ShadingModel::kDefault;
  }
}


// --- animation ---------------------------------------------------------------------------------

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "FILE.glb#NAME" -> {"FILE.glb", "NAME"}; anything else -> {clip, ""}.
std::pair<std::string, std::string> splitAnimationRef(const std::string& clip) {
  const size_t hash = clip.rfind('#');
  if (hash != std::string::npos) {
    const std::string ext = lower(std::filesystem::path(clip.substr(0, hash)).extension().string());
    if (ext == ".glb" || ext == ".gltf") return {clip.substr(0, hash), clip.substr(hash + 1)};
  }
  return {clip, ""};
}

bool nearlyIdentity(const glm::quat& q) { return std::abs(std::abs(q.w) - 1.0f) < 1e-5f; }
bool nearlyOne(const glm::vec3& s) { return glm::length(s - glm::vec3(1.0f)) < 1e-5f; }

}  // namespace

bool isClipFile(const std::string& clip) {
  const std::string ext = lower(std::filesystem::path(splitAnimationRef(clip).first).extension().string());
  return ext == ".bvh" || ext == ".glb" || ext == ".gltf";
}

// A figurine's skeleton as the clips see it, taken from the glTF skins: every joint node is a bone
// (named after the node), its parent the nearest joint ancestor, its head the rest position in the
// space of the skeleton root's parent node (`base`). Our clips are rest-relative with identity
// rest rotations (avatar/animation.hpp), so joint nodes must have no rest rotation or scale.
struct SceneAnimator {
  avatar::Skeleton skeleton;
  std::vector<int> bone_node;  ///< doc node of every bone
  std::vector<int> node_bone;  ///< bone of every doc node, -1 for non-joints
  glm::mat4 base{1.0f};        ///< world matrix of the skeleton root's parent node
  std::optional<avatar::Animation> animation;
  float time_s = 0.0f;
  bool loop = false;
  bool in_place = false;
  std::vector<avatar::Transform> local;
  std::vector<glm::mat4> model;
  /// Morph-weight channels of a glTF animation played from the figurine's own file.
  std::vector<gltf::AnimChannel> weight_channels;

  /// Samples the clip at time_s + offset_s into model-space matrices (no allocation).
  Status pose(float offset_s) {
    FIG_RETURN_IF_ERROR((avatar::SamplingJob{&*animation, time_s + offset_s, loop, local}.run()));
    if (in_place) {
      for (size_t b = 0; b < skeleton.bones.size(); ++b) {
        if (skeleton.bones[b].parent >= 0) continue;
        local[b].translation.x = animation->restPose()[b].translation.x;
        local[b].translation.z = animation->restPose()[b].translation.z;
      }
    }
    return avatar::LocalToModelJob{&skeleton, local, model}.run();
  }

  /// Time in the clip's key range that sampling uses (for morph-weight channels).
  float clipTime(float offset_s) const {
    const float d = animation->duration();
    float t = time_s + offset_s;
    if (loop && d > 0.0f) t -= std::floor(t / d) * d;
    return std::clamp(t, 0.0f, d);
  }
};

namespace {

// Builds the skeleton of the joint nodes of `d`'s skins (see SceneAnimator). Tails come from the
// pool's skeleton when the file is a pool file (the exact bone directions retargeting aligns);
// otherwise from the child joint that best continues the bone's direction, and leaves extend their
// parent's direction by half its length.
Status skeletonFromSkins(const gltf::Document& d, const std::string& file, const avatar::Pool* pool,
                         SceneAnimator& out) {
  const int nodes = static_cast<int>(d.nodes.size());
  std::vector<bool> is_joint(d.nodes.size(), false);
  for (const gltf::Skin& skin : d.skins) {
    for (int j : skin.joints) {
      if (j >= 0 && j < nodes) is_joint[static_cast<size_t>(j)] = true;
    }
  }
  auto jointParent = [&](int n) {
    for (int p = d.nodes[static_cast<size_t>(n)].parent; p >= 0 && p < nodes; p = d.nodes[static_cast<size_t>(p)].parent) {
      if (is_joint[static_cast<size_t>(p)]) return p;
    }
    return -1;
  };
  // Roots of the joint forest and a breadth-first order (parents before children).
  std::vector<int> order;
  for (int n = 0; n < nodes; ++n) {
    if (is_joint[static_cast<size_t>(n)] && jointParent(n) < 0) order.push_back(n);
  }
  if (order.empty()) return Status::invalidArgument(file + " has no skin: a clip needs a skinned figurine");
  const int root_parent = d.nodes[static_cast<size_t>(order[0])].parent;
  for (int r : order) {
    if (d.nodes[static_cast<size_t>(r)].parent != root_parent) {
      return Status::unsupported(file + ": skin joints '" + d.nodes[static_cast<size_t>(order[0])].name + "' and '" +
                                 d.nodes[static_cast<size_t>(r)].name + "' have different parents; a clip needs one skeleton");
    }
  }
  for (size_t i = 0; i < order.size(); ++i) {
    for (int c = 0; c < nodes; ++c) {
      if (is_joint[static_cast<size_t>(c)] && jointParent(c) == order[i]) order.push_back(c);
    }
  }
  out.base = root_parent >= 0 ? gltf::worldMatrix(d, root_parent) : glm::mat4(1.0f);
  const glm::mat4 inv_base = glm::inverse(out.base);
  out.node_bone.assign(d.nodes.size(), -1);
  out.bone_node = order;
  std::vector<avatar::Bone>& bones = out.skeleton.bones;
  for (size_t b = 0; b < order.size(); ++b) {
    const int n = order[b];
    out.node_bone[static_cast<size_t>(n)] = static_cast<int>(b);
    // Every node from the joint up to the base must be a pure translation.
    for (int p = n; p >= 0 && p != root_parent; p = d.nodes[static_cast<size_t>(p)].parent) {
      const gltf::Node& node = d.nodes[static_cast<size_t>(p)];
      if (!nearlyIdentity(node.rotation) || !nearlyOne(node.scale)) {
        return Status::unsupported(file + ": node '" + node.name + "' of the skeleton has a rest rotation or scale; clips need "
                                   "skeletons without them (as Figurine writes them)");
      }
    }
    avatar::Bone bone;
    bone.name = d.nodes[static_cast<size_t>(n)].name.empty() ? "node_" + std::to_string(n) : d.nodes[static_cast<size_t>(n)].name;
    const int jp = jointParent(n);
    bone.parent = jp < 0 ? -1 : out.node_bone[static_cast<size_t>(jp)];
    bone.head_m = glm::vec3(inv_base * gltf::worldMatrix(d, n)[3]);
    bones.push_back(bone);
  }
  for (size_t b = 0; b < bones.size(); ++b) {
    avatar::Bone& bone = bones[b];
    const int pb = pool ? pool->skeleton.find(bone.name) : -1;
    if (pb >= 0) {
      bone.tail_m = bone.head_m + pool->skeleton.bones[static_cast<size_t>(pb)].direction();
      continue;
    }
    const glm::vec3 incoming = bone.parent >= 0 ? bone.head_m - bones[static_cast<size_t>(bone.parent)].head_m : glm::vec3(0, 1, 0);
    const glm::vec3 dir_in = glm::length(incoming) > 1e-6f ? glm::normalize(incoming) : glm::vec3(0, 1, 0);
    float best = -2.0f;
    for (size_t c = b + 1; c < bones.size(); ++c) {
      if (bones[c].parent != static_cast<int>(b)) continue;
      const glm::vec3 v = bones[c].head_m - bone.head_m;
      if (glm::length(v) < 1e-6f) continue;
      const float score = glm::dot(glm::normalize(v), dir_in);
      if (score > best) {
        best = score;
        bone.tail_m = bones[c].head_m;
      }
    }
    if (best < -1.5f) bone.tail_m = bone.head_m + (glm::length(incoming) > 1e-6f ? 0.5f * incoming : glm::vec3(0, 0.05f, 0));
  }
  if (Status st = out.skeleton.validate(); !st) return st.withContext(file + ": skeleton of the skin");
  out.local.resize(bones.size());
  out.model.resize(bones.size());
  return Status::ok();
}

const std::string kClipHelp = "a generated clip (idle, walk, turn, arms_raised), a .bvh file or a .glb file";

// Resolves an animation reference to a clip bound to `anim`'s skeleton (see SceneAnimation).
Status bindClip(const SceneAnimation& a, const gltf::Document& d, const std::string& file, SceneAnimator& anim,
                std::vector<std::string>& warnings) {
  const std::string what = a.label + " " + a.clip;
  std::optional<avatar::Clip> clip;
  bool loops = false;
  std::string warning;
  if (const int own = avatar::findGltfAnimation(d, a.clip); own >= 0 && !isClipFile(a.clip)) {
    auto c = avatar::clipFromGltf(d, own, &anim.skeleton, &warning);
    if (!c) return c.status().withContext(what);
    clip = std::move(c).value();
    // Morph-weight channels (e.g. garments baked per frame) are sampled here, not by the clip.
    for (const gltf::AnimChannel& ch : d.animations[static_cast<size_t>(own)].channels) {
      if (ch.path != gltf::AnimPath::kWeights) continue;
      anim.weight_channels.push_back(ch);
      // The clip's duration counts only joint channels; weights keys extend it.
      if (!ch.times_s.empty()) clip->duration_s = std::max(clip->duration_s, ch.times_s.back());
    }
    warning.clear();
  } else if (!isClipFile(a.clip)) {
    bool generated = false;
    for (const avatar::GeneratedClipInfo& info : avatar::generatedClips()) {
      if (info.name == a.clip) {
        generated = true;
        loops = info.loops;
      }
    }
    if (!generated) {
      std::string own_names;
      for (const gltf::Animation& an : d.animations) own_names += (own_names.empty() ? "" : ", ") + an.name;
      return Status::notFound(what + ": not an animation of " + file +
                              (own_names.empty() ? std::string(" (it has none)") : " (it has " + own_names + ")") +
                              ", nor " + kClipHelp);
    }
    auto c = avatar::makeGeneratedClip(a.clip);
    if (!c) return c.status().withContext(what);
    clip = std::move(c).value();
  } else {
    const auto [path, name] = splitAnimationRef(a.clip);
    if (lower(std::filesystem::path(path).extension().string()) == ".bvh") {
      auto bvh = avatar::loadBvh(path);
      if (!bvh) return bvh.status().withContext(a.label);
      avatar::RetargetOptions o;
      o.fps = 60.0f;
      o.name = std::filesystem::path(path).stem().string();
      auto c = avatar::retargetBvh(*bvh, anim.skeleton, avatar::cmuBoneMap(), o);
      if (!c) return c.status().withContext(what + ": does not fit the skeleton of " + file);
      clip = std::move(c).value();
    } else {
      auto src = gltf::load(path);
      if (!src) return src.status().withContext(a.label);
      int index = src->animations.empty() ? -1 : 0;
      if (!name.empty()) index = avatar::findGltfAnimation(*src, name);
      if (index < 0) {
        std::string names;
        for (const gltf::Animation& an : src->animations) names += (names.empty() ? "" : ", ") + an.name;
        return Status::notFound(what + ": " + path + (name.empty() ? " has no animation" : " has no animation '" + name + "'") +
                                (names.empty() ? std::string() : " (it has " + names + ")"));
      }
      SceneAnimator src_anim;
      const avatar::Skeleton* src_skeleton = nullptr;
      if (skeletonFromSkins(*src, path, nullptr, src_anim)) src_skeleton = &src_anim.skeleton;
      auto c = avatar::clipFromGltf(*src, index, src_skeleton, &warning);
      if (!c) return c.status().withContext(what);
      clip = std::move(c).value();
    }
  }
  if (!warning.empty()) warnings.push_back(what + ": " + warning);
  auto bound = avatar::buildAnimation(*clip, anim.skeleton);
  if (!bound) return bound.status().withContext(what + ": does not fit the skeleton of " + file);
  anim.animation = std::move(bound).value();
  anim.time_s = a.time_s;
  anim.loop = a.loop.value_or(loops);
  anim.in_place = a.in_place;
  return Status::ok();
}

// Value of a morph-weight channel at `t` (step / linear; cubic splines use their key values).
void sampleWeights(const gltf::AnimChannel& ch, float t, std::vector<float>& weights) {
  const size_t keys = ch.times_s.size();
  if (keys == 0) return;
  const bool cubic = ch.interpolation == gltf::AnimInterpolation::kCubicSpline;
  const size_t per = cubic ? 3 : 1;
  const size_t n = ch.values.size() / (keys * per);
  if (n == 0) return;
  auto value = [&](size_t k, size_t i) { return ch.values[(k * per + (cubic ? 1 : 0)) * n + i]; };
  size_t k1 = static_cast<size_t>(std::upper_bound(ch.times_s.begin(), ch.times_s.end(), t) - ch.times_s.begin());
  const size_t k0 = k1 == 0 ? 0 : k1 - 1;
  k1 = std::min(k1, keys - 1);
  float s = 0.0f;
  if (k1 != k0 && ch.interpolation != gltf::AnimInterpolation::kStep) {
    s = (t - ch.times_s[k0]) / (ch.times_s[k1] - ch.times_s[k0]);
  }
  for (size_t i = 0; i < std::min(n, weights.size()); ++i) weights[i] = value(k0, i) + s * (value(k1, i) - value(k0, i));
}

// CPU pose for bounds and rings: p = model * skin(p0 + sum_t w_t d_t) (the same as mesh.vert;
// joint indices clamped as the shader does).
void cpuPose(const gltf::MeshData& md, const std::vector<glm::mat4>& joints, const std::vector<float>& weights,
             const glm::mat4& model, std::vector<glm::vec3>& posed) {
  posed = md.mesh.positions;
  for (size_t t = 0; t < md.targets.size() && t < weights.size(); ++t) {
    if (weights[t] == 0.0f) continue;
    for (size_t v = 0; v < posed.size(); ++v) posed[v] += weights[t] * md.targets[t].position_deltas[v];
  }
  const bool skinned = !joints.empty() && md.mesh.joints.size() == posed.size();
  for (size_t v = 0; v < posed.size(); ++v) {
    glm::vec4 p(posed[v], 1.0f);
    if (skinned) {
      glm::mat4 s(0.0f);
      for (int k = 0; k < 4; ++k) {
        const size_t j = std::min<size_t>(md.mesh.joints[v][k], joints.size() - 1);
        s += md.mesh.weights[v][k] * joints[j];
      }
      p = s * p;
    }
    posed[v] = glm::vec3(model * p);
  }
}

}  // namespace

Status parseMorphArg(const std::string& arg, std::map<std::string, float>& out) {
  const size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    return Status::invalidArgument("--morph '" + arg + "': must be NAME=WEIGHT");
  }
  const std::string name = arg.substr(0, eq), value = arg.substr(eq + 1);
  char* end = nullptr;
  const double w = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(w)) {
    return Status::invalidArgument("--morph " + name + " = '" + value + "': not a finite number");
  }
  if (w < -10.0 || w > 10.0) {
    return Status::outOfRange("--morph " + name + " = " + value + ": must be within -10–10");
  }
  out[name] = static_cast<float>(w);
  return Status::ok();
}

Result<SceneSpec> parseSceneText(const std::string& text, const std::filesystem::path& base_dir,
                                 const std::string& name) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::parseError(name + ": not valid JSON");
  auto run = [&]() -> Result<SceneSpec> {
    SceneSpec spec;
    FIG_RETURN_IF_ERROR(checkKeys(j, "scene", {"figurines", "camera", "lights", "ambient", "background",
                                                "ground", "wireframe", "planes", "cutting_planes", "rings",
                                                "width", "height"}));
    if (!j.contains("figurines") || !j["figurines"].is_array() || j["figurines"].empty()) {
      return Status::invalidArgument("scene.figurines: must be a non-empty array");
    }
    for (size_t i = 0; i < j["figurines"].size(); ++i) {
      const json& f = j["figurines"][i];
      const std::string key = "scene.figurines[" + std::to_string(i) + "]";
      FIG_RETURN_IF_ERROR(checkKeys(f, key, {"file", "translation", "yaw_deg", "scale", "morph", "animation"}));
      SceneFigurine fig;
      if (!f.contains("file") || !f["file"].is_string() || f["file"].get<std::string>().empty()) {
        return Status::invalidArgument(key + ".file: must be a file name");
      }
      fig.file = f["file"].get<std::string>();
      if (fig.file.is_relative()) fig.file = base_dir / fig.file;
      if (f.contains("translation")) {
        FIG_ASSIGN_OR_RETURN(fig.translation, readVec3(f["translation"], key + ".translation", -1e3, 1e3));
      }
      if (f.contains("yaw_deg")) {
        FIG_ASSIGN_OR_RETURN(fig.yaw_deg, readNumber(f["yaw_deg"], key + ".yaw_deg", -3600, 3600));
      }
      if (f.contains("scale")) {
        FIG_ASSIGN_OR_RETURN(fig.scale, readNumber(f["scale"], key + ".scale", 1e-3, 1e3));
      }
      if (f.contains("morph")) {
        if (!f["morph"].is_object()) return Status::invalidArgument(key + ".morph: must be an object {name: weight}");
        for (auto it = f["morph"].begin(); it != f["morph"].end(); ++it) {
          FIG_ASSIGN_OR_RETURN(fig.morph[it.key()], readNumber(it.value(), key + ".morph." + it.key(), -10, 10));
        }
      }
      if (f.contains("animation")) {
        FIG_ASSIGN_OR_RETURN(fig.animation, readAnimation(f["animation"], key + ".animation", base_dir));
      }
      spec.figurines.push_back(std::move(fig));
    }
    if (j.contains("camera")) {
      const json& c = j["camera"];
      FIG_RETURN_IF_ERROR(checkKeys(c, "scene.camera", {"view", "yaw_deg", "pitch_deg", "distance_m", "fov_deg", "target"}));
      if (c.contains("view")) {
        const auto v = c["view"].is_string() ? engine::parseView(c["view"].get<std::string>()) : std::nullopt;
        if (!v) return Status::invalidArgument("scene.camera.view = " + c["view"].dump() + ": must be front, side, back or three-quarter");
        spec.camera.view = *v;
      }
      if (c.contains("yaw_deg")) {
        FIG_ASSIGN_OR_RETURN(spec.camera.yaw_deg, readNumber(c["yaw_deg"], "scene.camera.yaw_deg", -3600, 3600));
      }
      if (c.contains("pitch_deg")) {
        FIG_ASSIGN_OR_RETURN(spec.camera.pitch_deg, readNumber(c["pitch_deg"], "scene.camera.pitch_deg", -89, 89));
      }
      if (c.contains("distance_m")) {
        FIG_ASSIGN_OR_RETURN(spec.camera.distance_m, readNumber(c["distance_m"], "scene.camera.distance_m", 0.05, 1e3));
      }
      if (c.contains("fov_deg")) {
        FIG_ASSIGN_OR_RETURN(spec.camera.fov_deg, readNumber(c["fov_deg"], "scene.camera.fov_deg", 5, 120));
      }
      if (c.contains("target")) {
        FIG_ASSIGN_OR_RETURN(spec.camera.target, readVec3(c["target"], "scene.camera.target", -1e3, 1e3));
      }
    }
    if (j.contains("lights")) {
      const json& l = j["lights"];
      if (!l.is_array() || l.size() > 2) return Status::invalidArgument("scene.lights: must be an array of at most 2 lights");
      for (size_t i = 0; i < l.size(); ++i) {
        const std::string key = "scene.lights[" + std::to_string(i) + "]";
        FIG_RETURN_IF_ERROR(checkKeys(l[i], key, {"direction", "color", "intensity"}));
        engine::Light light;
        if (l[i].contains("direction")) {
          FIG_ASSIGN_OR_RETURN(light.direction, readVec3(l[i]["direction"], key + ".direction", -1e3, 1e3));
          if (glm::length(light.direction) < 1e-6f) return Status::invalidArgument(key + ".direction must not be zero");
        }
        if (l[i].contains("color")) {
          FIG_ASSIGN_OR_RETURN(light.color, readVec3(l[i]["color"], key + ".color", 0, 1));
        }
        if (l[i].contains("intensity")) {
          FIG_ASSIGN_OR_RETURN(light.intensity, readNumber(l[i]["intensity"], key + ".intensity", 0, 100));
        }
        spec.lights.push_back(light);
      }
    }
    if (j.contains("ambient")) {
      FIG_ASSIGN_OR_RETURN(spec.ambient, readVec3(j["ambient"], "scene.ambient", 0, 10));
    }
    if (j.contains("background")) {
      FIG_ASSIGN_OR_RETURN(spec.background, readVec3(j["background"], "scene.background", 0, 1));
    }
    if (j.contains("ground")) {
      FIG_ASSIGN_OR_RETURN(spec.ground, readBool(j["ground"], "scene.ground"));
    }
    if (j.contains("wireframe")) {
      FIG_ASSIGN_OR_RETURN(spec.wireframe, readBool(j["wireframe"], "scene.wireframe"));
    }
    if (j.contains("planes")) {
      FIG_ASSIGN_OR_RETURN(spec.planes, readBool(j["planes"], "scene.planes"));
    }
    if (j.contains("cutting_planes")) {
      if (!j["cutting_planes"].is_array()) return Status::invalidArgument("scene.cutting_planes: must be an array");
      for (size_t i = 0; i < j["cutting_planes"].size(); ++i) {
        FIG_ASSIGN_OR_RETURN(ScenePlane p, readPlane(j["cutting_planes"][i], "scene.cutting_planes[" + std::to_string(i) + "]"));
        spec.extra_planes.push_back(p);
      }
    }
    if (j.contains("rings")) {
      if (!j["rings"].is_array()) return Status::invalidArgument("scene.rings: must be an array");
      for (size_t i = 0; i < j["rings"].size(); ++i) {
        FIG_ASSIGN_OR_RETURN(engine::LineStrip r, readRing(j["rings"][i], "scene.rings[" + std::to_string(i) + "]"));
        spec.rings.push_back(std::move(r));
      }
    }
    for (const char* k : {"width", "height"}) {
      if (!j.contains(k)) continue;
      const json& v = j[k];
      if (!v.is_number_integer() || v.get<long>() < 16 || v.get<long>() > 8192) {
        return Status::outOfRange(std::string("scene.") + k + " = " + v.dump() + ": must be an integer within 16–8192");
      }
      (std::string(k) == "width" ? spec.width : spec.height) = static_cast<int>(v.get<long>());
    }
    return spec;
  };
  auto spec = run();
  if (!spec) return spec.status().withContext(name);
  return spec;
}

Result<SceneSpec> parseSceneFile(const std::filesystem::path& path) {
  FIG_ASSIGN_OR_RETURN(std::string text, core::readFileText(path));
  return parseSceneText(text, path.parent_path(), path.string());
}

Result<Scene> Scene::load(const SceneSpec& spec) {
  Scene scene;
  scene.m_spec = spec;
  std::vector<ScenePlane> planes;  // world space
  for (size_t f = 0; f < spec.figurines.size(); ++f) {
    const SceneFigurine& fig = spec.figurines[f];
    FIG_ASSIGN_OR_RETURN(gltf::Document doc, gltf::load(fig.file));
    for (const std::string& w : doc.warnings) scene.m_warnings.push_back(fig.file.string() + ": " + w);
    auto shared = std::make_shared<gltf::Document>(std::move(doc));
    const gltf::Document& d = *shared;
    const int di = static_cast<int>(scene.m_docs.size());
    scene.m_docs.push_back(shared);
    scene.m_textures.emplace_back(d.images.size());
    const glm::mat4 place = figurineTransform(fig);

    // Morph names must exist somewhere in this figurine.
    std::set<std::string> names;
    for (const auto& m : d.meshes) {
      for (const auto& t : m.targets) names.insert(t.name);
    }
    for (const auto& [name, w] : fig.morph) {
      if (!names.count(name)) {
        std::string avail;
        for (const std::string& n : names) avail += (avail.empty() ? "" : ", ") + n;
        return Status::notFound("--morph " + name + ": " + fig.file.string() + " has no morph target of that name (" +
                                (avail.empty() ? std::string("it has none") : "available: " + avail) + ")");
      }
    }

    std::vector<engine::LineStrip> doc_rings;
    FIG_ASSIGN_OR_RETURN(std::vector<ScenePlane> doc_planes,
                         planesFromExtras(d.extras_json, fig.file.string(), doc_rings));
    for (ScenePlane& p : doc_planes) {
      p.origin = glm::vec3(place * glm::vec4(p.origin, 1.0f));
      p.normal = glm::normalize(glm::vec3(place * glm::vec4(p.normal, 0.0f)));
    }
    for (engine::LineStrip& r : doc_rings) {
      for (glm::vec3& p : r.points) p = glm::vec3(place * glm::vec4(p, 1.0f));
      scene.m_rings.push_back(std::move(r));
    }

    // A pool file (asset.extras.figurine_pool) carries its planes relative to its skeleton.
    std::optional<avatar::Pool> pool;
    if (d.extras_json.find("\"figurine_pool\"") != std::string::npos) {
      auto loaded = avatar::loadPool(fig.file);
      if (!loaded) return loaded.status();
      pool = std::move(loaded).value();
    }

    // An animated figurine: its skeleton from the skins, the clip bound to it and posed at its time.
    std::shared_ptr<SceneAnimator> animator;
    if (fig.animation) {
      animator = std::make_shared<SceneAnimator>();
      const std::string what = fig.animation->label + " " + fig.animation->clip;
      FIG_RETURN_IF_ERROR(skeletonFromSkins(d, fig.file.string(), pool ? &*pool : nullptr, *animator).withContext(what));
      FIG_RETURN_IF_ERROR(bindClip(*fig.animation, d, fig.file.string(), *animator, scene.m_warnings));
      FIG_RETURN_IF_ERROR(animator->pose(0.0f).withContext(what));
    }
    scene.m_animators.push_back(animator);

    // Walk the default scene's node trees.
    std::vector<int> stack(d.scene_roots.rbegin(), d.scene_roots.rend());
    std::vector<bool> seen(d.nodes.size(), false);
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (n < 0 || n >= static_cast<int>(d.nodes.size()) || seen[static_cast<size_t>(n)]) continue;
      seen[static_cast<size_t>(n)] = true;
      const gltf::Node& node = d.nodes[static_cast<size_t>(n)];
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back(*it);
      if (node.mesh < 0) continue;
      const gltf::MeshData& md = d.meshes[static_cast<size_t>(node.mesh)];
      const bool skinned = node.skin >= 0 && !md.mesh.joints.empty();
      Instance inst;
      inst.doc = di;
      inst.node = n;
      inst.mesh = node.mesh;
      inst.figurine = static_cast<int>(f);
      inst.skin = skinned ? node.skin : -1;
      // glTF 2.0 §3.7.3: a skinned mesh ignores its node's transform; joints carry it.
      inst.model = skinned ? place : place * gltf::worldMatrix(d, n);
      if (skinned) {
        const gltf::Skin& skin = d.skins[static_cast<size_t>(node.skin)];
        for (size_t j = 0; j < skin.joints.size(); ++j) {
          inst.joints.push_back(gltf::worldMatrix(d, skin.joints[j]) * skin.inverse_bind[j]);
        }
        if (inst.joints.empty()) return Status::invalidArgument(fig.file.string() + ": skin '" + skin.name + "' has no joints");
      }
      inst.weights.assign(md.targets.size(), 0.0f);
      for (size_t t = 0; t < md.targets.size(); ++t) {
        if (t < md.default_weights.size()) inst.weights[t] = md.default_weights[t];
      }
      // Posed by the clip (joint matrices and morph-weight channels), then the user's morph weights.
      FIG_RETURN_IF_ERROR(scene.poseInstance(inst));
      std::vector<glm::vec3> posed;
      cpuPose(md, inst.joints, inst.weights, inst.model, posed);
      for (const glm::vec3& p : posed) scene.m_bounds.add(p);
      // Rings: planes of the mesh extras and of the document (figurine space), and the scene file's.
      std::vector<engine::LineStrip> mesh_rings;
      FIG_ASSIGN_OR_RETURN(std::vector<ScenePlane> all,
                           planesFromExtras(md.extras_json, fig.file.string() + " mesh '" + md.name + "'", mesh_rings));
      for (ScenePlane& p : all) {
        p.origin = glm::vec3(place * glm::vec4(p.origin, 1.0f));
        p.normal = glm::normalize(glm::vec3(place * glm::vec4(p.normal, 0.0f)));
      }
      for (engine::LineStrip& r : mesh_rings) {
        for (glm::vec3& p : r.points) p = glm::vec3(place * glm::vec4(p, 1.0f));
        scene.m_rings.push_back(std::move(r));
      }
      all.insert(all.end(), doc_planes.begin(), doc_planes.end());
      std::vector<ScenePlane> world_planes = all;
      world_planes.insert(world_planes.end(), spec.extra_planes.begin(), spec.extra_planes.end());
      for (const ScenePlane& p : world_planes) {
        std::vector<glm::vec3> seg;
        slice(posed, md.mesh.indices, p, seg);
        for (size_t s = 0; s + 1 < seg.size(); s += 2) {
          engine::LineStrip ls;
          ls.points = {seg[s], seg[s + 1]};
          ls.closed = false;
          scene.m_rings.push_back(std::move(ls));
        }
      }
      if (pool && md.mesh.positions.size() == pool->mesh.positions.size()) {
        for (engine::LineStrip& r : poolRings(*pool, posed, place)) scene.m_rings.push_back(std::move(r));
        pool.reset();  // one set of rings per pool
      }
      scene.m_instances.push_back(std::move(inst));
    }
  }
  for (const engine::LineStrip& r : spec.rings) scene.m_rings.push_back(r);
  if (scene.m_instances.empty()) {
    return Status::invalidArgument(spec.figurines.empty() ? std::string("no figurine to render")
                                                          : spec.figurines[0].file.string() + ": the default scene has no mesh to draw");
  }
  return scene;
}

bool Scene::animated() const {
  for (const auto& a : m_animators) {
    if (a) return true;
  }
  return false;
}

Status Scene::poseInstance(Instance& inst) {
  const SceneAnimator* anim = m_animators[static_cast<size_t>(inst.figurine)].get();
  const gltf::Document& d = *m_docs[static_cast<size_t>(inst.doc)];
  const gltf::MeshData& md = d.meshes[static_cast<size_t>(inst.mesh)];
  if (anim && inst.skin >= 0) {
    // Skinning matrices K_j = W_j * B_j^-1 (glTF 2.0 §3.7.3), W_j = base * M_j from the clip.
    const gltf::Skin& skin = d.skins[static_cast<size_t>(inst.skin)];
    for (size_t j = 0; j < skin.joints.size() && j < inst.joints.size(); ++j) {
      const int b = anim->node_bone[static_cast<size_t>(skin.joints[j])];
      const glm::mat4 ibm = j < skin.inverse_bind.size() ? skin.inverse_bind[j] : glm::mat4(1.0f);
      inst.joints[j] = anim->base * anim->model[static_cast<size_t>(b)] * ibm;
    }
  }
  if (anim && !anim->weight_channels.empty()) {
    const gltf::Node& node = d.nodes[static_cast<size_t>(inst.node)];
    for (const gltf::AnimChannel& ch : anim->weight_channels) {
      const bool split_child = node.parent == ch.node &&
                               node.name.rfind(d.nodes[static_cast<size_t>(ch.node)].name + "#", 0) == 0;
      if (ch.node == inst.node || split_child) sampleWeights(ch, anim->clipTime(m_offset_s), inst.weights);
    }
  }
  // The user's morph weights (--morph, scene "morph") override defaults and animation channels.
  const auto& user = m_spec.figurines[static_cast<size_t>(inst.figurine)].morph;
  for (size_t t = 0; t < md.targets.size() && t < inst.weights.size(); ++t) {
    if (auto it = user.find(md.targets[t].name); it != user.end()) inst.weights[t] = it->second;
  }
  if (m_spec.cpu_skinning && !inst.joints.empty()) {
    // The reference path: morph on the CPU, then the avatar LBS job (avatar/skinning.hpp).
    std::vector<glm::vec3> pos = md.mesh.positions, nrm = md.mesh.normals;
    if (nrm.size() != pos.size()) {
      core::Mesh copy = md.mesh;
      core::computeVertexNormals(copy);
      nrm = copy.normals;
    }
    for (size_t t = 0; t < md.targets.size() && t < inst.weights.size(); ++t) {
      const float w = inst.weights[t];
      if (w == 0.0f) continue;
      for (size_t v = 0; v < pos.size(); ++v) pos[v] += w * md.targets[t].position_deltas[v];
      if (md.targets[t].normal_deltas.size() == nrm.size()) {
        for (size_t v = 0; v < nrm.size(); ++v) nrm[v] += w * md.targets[t].normal_deltas[v];
      }
    }
    inst.cpu_positions.resize(pos.size());
    inst.cpu_normals.resize(nrm.size());
    avatar::SkinningJob job;
    job.joint_matrices = inst.joints;
    job.in_positions = pos;
    job.in_normals = nrm;
    job.joints = md.mesh.joints;
    job.weights = md.mesh.weights;
    job.out_positions = inst.cpu_positions;
    job.out_normals = inst.cpu_normals;
    FIG_RETURN_IF_ERROR(job.run().withContext("mesh '" + md.name + "': CPU skinning"));
  }
  return Status::ok();
}

Status Scene::pose(float offset_s) {
  if (!std::isfinite(offset_s)) return Status::invalidArgument("animation time offset is not finite");
  m_offset_s = offset_s;
  for (size_t f = 0; f < m_animators.size(); ++f) {
    if (!m_animators[f]) continue;
    const SceneAnimation& a = *m_spec.figurines[f].animation;
    FIG_RETURN_IF_ERROR(m_animators[f]->pose(offset_s).withContext(a.label + " " + a.clip));
  }
  m_bounds = engine::Bounds{};
  std::vector<glm::vec3> posed;
  for (Instance& inst : m_instances) {
    if (m_animators[static_cast<size_t>(inst.figurine)]) FIG_RETURN_IF_ERROR(poseInstance(inst));
    const gltf::MeshData& md = m_docs[static_cast<size_t>(inst.doc)]->meshes[static_cast<size_t>(inst.mesh)];
    cpuPose(md, inst.joints, inst.weights, inst.model, posed);
    for (const glm::vec3& p : posed) m_bounds.add(p);
  }
  return Status::ok();
}

Status Scene::upload(engine::Renderer& renderer) {
  std::map<std::pair<int, int>, engine::MeshHandle> done;
  for (Instance& inst : m_instances) {
    const bool cpu_skinned = m_spec.cpu_skinning && !inst.joints.empty();
    if (cpu_skinned && inst.uploaded) {
      // A new pose of a CPU-skinned mesh: new positions and normals in place (one mesh per
      // instance for the whole frame sequence, not one per frame).
      engine::MeshUpdate update;
      update.positions = inst.cpu_positions;
      update.normals = inst.cpu_normals;
      FIG_RETURN_IF_ERROR(renderer.updateMesh(inst.handle, update));
      continue;
    }
    const auto key = std::make_pair(inst.doc, inst.mesh);
    if (auto it = done.find(key); !cpu_skinned && it != done.end()) {
      inst.handle = it->second;
      continue;
    }
    const gltf::Document& d = *m_docs[static_cast<size_t>(inst.doc)];
    const gltf::MeshData& md = d.meshes[static_cast<size_t>(inst.mesh)];
    engine::MeshDesc desc;
    desc.positions = md.mesh.positions;
    std::vector<glm::vec3> normals;
    if (md.mesh.normals.empty()) {
      core::Mesh copy = md.mesh;
      core::computeVertexNormals(copy);
      normals = copy.normals;
      desc.normals = normals;
    } else {
      desc.normals = md.mesh.normals;
    }
    desc.uvs = md.mesh.uvs;
    desc.colors = md.mesh.colors;
    if (cpu_skinned) {
      // Already skinned and morphed on the CPU: a static mesh in figurine space.
      desc.positions = inst.cpu_positions;
      desc.normals = inst.cpu_normals;
    } else if (!inst.joints.empty()) {
      desc.joints = md.mesh.joints;
      desc.weights = md.mesh.weights;
      desc.joint_count = static_cast<int>(inst.joints.size());
    }
    desc.indices = md.mesh.indices;
    bool any_normals = false;
    for (const auto& t : md.targets) any_normals = any_normals || !t.normal_deltas.empty();
    for (const auto& t : md.targets) {
      if (cpu_skinned) break;
      desc.target_positions.emplace_back(t.position_deltas);
      if (any_normals) desc.target_normals.emplace_back(t.normal_deltas);
    }
    if (md.material >= 0) {
      const gltf::Material& m = d.materials[static_cast<size_t>(md.material)];
      desc.material.base_color = m.base_color;
      desc.material.roughness = m.roughness;
      desc.material.metallic = m.metallic;
      desc.material.double_sided = m.double_sided;
      desc.material.shading = shadingOf(m.shading);
      if (m.base_color_image >= 0) {
        auto& cache = m_textures[static_cast<size_t>(inst.doc)][static_cast<size_t>(m.base_color_image)];
        if (cache.empty()) {
          const gltf::Image& img = d.images[static_cast<size_t>(m.base_color_image)];
          FIG_ASSIGN_OR_RETURN(cache, engine::decodeImage(img.encoded, "image '" + img.name + "'"));
        }
        desc.material.texture = &cache;
      }
    } else {
      desc.material.base_color = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
    }
    auto handle = renderer.createMesh(desc);
    if (!handle) return handle.status().withContext("mesh '" + md.name + "'");
    inst.handle = *handle;
    inst.uploaded = cpu_skinned;
    if (!cpu_skinned) done[key] = *handle;
  }
  return renderer.setLines(m_spec.planes ? std::span<const engine::LineStrip>(m_rings)
                                         : std::span<const engine::LineStrip>());
}

std::vector<engine::DrawItem> Scene::draws(bool wireframe) const {
  std::vector<engine::DrawItem> out;
  for (const Instance& inst : m_instances) {
    engine::DrawItem d;
    d.mesh = inst.handle;
    d.model = inst.model;
    if (!m_spec.cpu_skinning || inst.joints.empty()) {
      d.joint_matrices = inst.joints;
      d.morph_weights = inst.weights;
    }
    d.wireframe = wireframe;
    out.push_back(d);
  }
  return out;
}

engine::OrbitCamera Scene::camera(float aspect) const {
  engine::OrbitCamera cam;
  cam.setView(m_spec.camera.view);
  if (m_spec.camera.yaw_deg) cam.yaw_deg = *m_spec.camera.yaw_deg;
  if (m_spec.camera.pitch_deg) cam.pitch_deg = *m_spec.camera.pitch_deg;
  if (m_spec.camera.fov_deg) cam.fov_y_deg = *m_spec.camera.fov_deg;
  cam.frame(framing(), aspect);
  if (m_spec.camera.target) cam.target = *m_spec.camera.target;
  if (m_spec.camera.distance_m) cam.distance_m = *m_spec.camera.distance_m;
  return cam;
}

engine::FrameDesc Scene::frame(const engine::OrbitCamera& cam, float aspect) const {
  engine::FrameDesc f;
  const engine::Bounds& box = framing();
  const glm::vec3 size = box.size();
  const float radius = std::max(0.5f * glm::length(size), 0.05f);
  f.ground_height_m = box.min.y;
  f.ground_center = box.center();
  f.ground_radius_m = std::max(2.5f, 3.0f * radius);
  const float near_m = std::max(0.01f, cam.distance_m - 2.0f * radius) * 0.5f;
  const float far_m = cam.distance_m + 2.0f * f.ground_radius_m + 2.0f * radius;
  f.view = cam.view();
  f.projection = cam.projection(aspect, near_m, far_m);
  f.eye = cam.eye();
  f.lights = m_spec.lights;
  if (m_spec.ambient) f.ambient = *m_spec.ambient;
  f.background = m_spec.background;
  f.ground = m_spec.ground;
  f.shadow_center = box.center();
  f.shadow_radius_m = radius * 1.6f;
  f.lines = m_spec.planes;
  return f;
}

}  // namespace figurine::app
