// MakeHuman hm08 import (see makehuman.hpp). Facts used from the data's README: units are
// decimetres, Y up; body = vertices 0-13379 (group `body`, quads); targets are sparse
// `index dx dy dz` lines; macro targets combine by the product of their factors (at gender 0 or
// 1, age 0.5 and the default race mix of 1/3 each, a `universal-<sex>-young-...` target has
// weight 1 and each `<race>-<sex>-young` target 1/3); joints are the mean of their vertex lists;
// game_engine bones sum the default weights of their `weights_reference` bones.
#include "avatar/makehuman.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"
#include "pool_rules.hpp"

namespace figurine::avatar {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;
constexpr std::size_t kBodyVertices = 13380;
constexpr float kDecimetre = 0.1f;

struct Obj {
  std::vector<glm::vec3> positions;              // all vertices, decimetres
  std::vector<glm::vec2> uvs;
  std::vector<std::array<int, 4>> body_faces;    // vertex indices (quads; tri: [3] = -1)
  std::vector<std::array<int, 4>> body_uv_faces;
};

core::Result<Obj> readObj(const fs::path& path) {
  FIG_ASSIGN_OR_RETURN(std::string text, core::readFileText(path));
  Obj obj;
  std::istringstream in(text);
  std::string line, group;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.size() < 2) continue;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      glm::vec3 p;
      if (!(ls >> p.x >> p.y >> p.z) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return core::Status::parseError(path.string() + ":" + std::to_string(lineno) + ": bad vertex");
      obj.positions.push_back(p);
    } else if (tag == "vt") {
      glm::vec2 t;
      if (!(ls >> t.x >> t.y)) return core::Status::parseError(path.string() + ":" + std::to_string(lineno) + ": bad uv");
      obj.uvs.push_back(t);
    } else if (tag == "g") {
      ls >> group;
    } else if (tag == "f" && group == "body") {
      std::array<int, 4> f{-1, -1, -1, -1}, t{-1, -1, -1, -1};
      std::string tok;
      int k = 0;
      while (ls >> tok) {
        if (k == 4) return core::Status::unsupported(path.string() + ":" + std::to_string(lineno) + ": faces of more than 4 vertices");
        const std::size_t slash = tok.find('/');
        try {
          f[k] = std::stoi(tok.substr(0, slash)) - 1;
          if (slash != std::string::npos) t[k] = std::stoi(tok.substr(slash + 1)) - 1;
        } catch (...) {
          return core::Status::parseError(path.string() + ":" + std::to_string(lineno) + ": bad face '" + tok + "'");
        }
        ++k;
      }
      if (k < 3) return core::Status::parseError(path.string() + ":" + std::to_string(lineno) + ": face with fewer than 3 vertices");
      obj.body_faces.push_back(f);
      obj.body_uv_faces.push_back(t);
    }
  }
  if (obj.positions.size() < kBodyVertices)
    return core::Status::parseError(path.string() + ": " + std::to_string(obj.positions.size()) +
                                    " vertices, the hm08 base mesh has at least " + std::to_string(kBodyVertices));
  if (obj.body_faces.empty()) return core::Status::parseError(path.string() + ": no faces in group 'body'");
  for (const auto& f : obj.body_faces)
    for (int v : f)
      if (v >= static_cast<int>(kBodyVertices))
        return core::Status::parseError(path.string() + ": body face uses helper vertex " + std::to_string(v));
  return obj;
}

/// Closes every hole of a triangle mesh (the body of base.obj is open at the eye sockets, where
/// MakeHuman's separate eyeballs sit): each boundary loop, followed along its faces' edges, gets
/// a fan of triangles from its first vertex, oriented against the loop so that every edge ends
/// up with one face on each side. No vertex is added, so members and weights stay as they are.
void closeHoles(std::vector<std::uint32_t>& indices) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) ++directed[{indices[t + k], indices[t + (k + 1) % 3]}];
  std::map<std::uint32_t, std::uint32_t> next;  // boundary half-edge a -> b (no b -> a)
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) next[e.first] = e.second;
  while (!next.empty()) {
    std::vector<std::uint32_t> loop;
    std::uint32_t v = next.begin()->first;
    while (next.count(v)) {
      loop.push_back(v);
      const std::uint32_t w = next[v];
      next.erase(v);
      v = w;
    }
    if (loop.size() < 3 || v != loop.front()) continue;  // not a simple closed loop: leave it
    for (std::size_t i = 1; i + 1 < loop.size(); ++i)
      for (std::uint32_t x : {loop[0], loop[i + 1], loop[i]}) indices.push_back(x);
  }
}

/// Adds `weight` times a sparse target to `pos`.
core::Status applyTarget(const fs::path& path, float weight, std::vector<glm::vec3>& pos) {
  FIG_ASSIGN_OR_RETURN(std::string text, core::readFileText(path));
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    long idx;
    glm::vec3 d;
    if (!(ls >> idx >> d.x >> d.y >> d.z))
      return core::Status::parseError(path.string() + ":" + std::to_string(lineno) + ": expected 'index dx dy dz'");
    if (idx < 0 || idx >= static_cast<long>(pos.size()))
      return core::Status::parseError(path.string() + ":" + std::to_string(lineno) + ": index " + std::to_string(idx) +
                                      " out of range (" + std::to_string(pos.size()) + " vertices)");
    pos[idx] += weight * d;
  }
  return core::Status::ok();
}

core::Result<Json> readJson(const fs::path& path) {
  FIG_ASSIGN_OR_RETURN(std::string text, core::readFileText(path));
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return core::Status::parseError(path.string() + ": not valid JSON");
  return j;
}

/// Near set (Grabbe 2003, eq. 12): vertices of the allowed bones within a slab around the plane,
/// widened until the projected points surround their centroid in all 16 sectors.
std::vector<std::uint32_t> nearSet(const std::vector<glm::vec3>& pos, const std::vector<int>& dom,
                                   const std::vector<int>& allowed, const PlaneFrame& f, float radius) {
  std::vector<std::uint32_t> near;
  for (float slab = 0.003f; slab < 0.05f; slab *= 1.4f) {
    near.clear();
    glm::vec2 c(0.0f);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (std::find(allowed.begin(), allowed.end(), dom[i]) == allowed.end()) continue;
      if (std::abs(f.signedDistance(pos[i])) > slab) continue;
      const glm::vec2 q = f.project(pos[i]);
      if (glm::length(q) > radius) continue;
      near.push_back(static_cast<std::uint32_t>(i));
      c += q;
    }
    if (near.size() < 3) continue;
    c /= float(near.size());
    std::array<int, 16> sectors{};
    for (std::uint32_t i : near) {
      const glm::vec2 q = f.project(pos[i]) - c;
      const float a = std::atan2(q.y, q.x) + 3.14159265f;
      ++sectors[std::min(15, static_cast<int>(a / 6.2831853f * 16))];
    }
    if (std::all_of(sectors.begin(), sectors.end(), [](int n) { return n > 0; })) break;
  }
  return near;
}

}  // namespace

core::Result<Pool> importMakehuman(const MakehumanImportOptions& options) {
  using core::Status;
  const fs::path dir = options.dir;
  if (!fs::is_directory(dir)) return Status::notFound(dir.string() + ": no such folder");
  const std::string sx = options.sex == Sex::kFemale ? "female" : "male";
  FIG_ASSIGN_OR_RETURN(Obj obj, readObj(dir / "data" / "3dobjs" / "base.obj"));
  const fs::path macro = dir / "data" / "targets" / "macrodetails";

  // The sex's young-adult average: base + 1/3 of each race target (product rule, race mix 1/3).
  std::vector<glm::vec3> avg = obj.positions;
  for (const char* race : {"african", "asian", "caucasian"})
    FIG_RETURN_IF_ERROR(applyTarget(macro / (std::string(race) + "-" + sx + "-young.target"), 1.0f / 3.0f, avg));
  struct MemberSpec { const char* name; const char* target; };
  const MemberSpec specs[] = {{"thin", "averagemuscle-minweight"}, {"average", nullptr},
                              {"thick", "averagemuscle-maxweight"}, {"muscular", "maxmuscle-averageweight"}};
  std::vector<std::pair<std::string, std::vector<glm::vec3>>> all;  // decimetres, all vertices
  for (const MemberSpec& m : specs) {
    std::vector<glm::vec3> p = avg;
    if (m.target)
      FIG_RETURN_IF_ERROR(applyTarget(macro / ("universal-" + sx + "-young-" + m.target + ".target"), 1.0f, p));
    // MakeHuman's weight targets leave the neck and wrists as they are; its measure modifiers
    // (additive targets, weight 1 at the slider's end) give thin and thick their range there.
    // Head and hand have no such target, so their girths keep the members' (zero) range.
    const std::string_view name = m.name;
    if (name == "thin" || name == "thick") {
      const char* dir_word = name == "thin" ? "decr" : "incr";
      for (const char* part : {"neck", "wrist"}) {
        const fs::path t = dir / "data" / "targets" / "measure" /
                           ("measure-" + std::string(part) + "-circ-" + dir_word + ".target");
        if (fs::exists(t)) FIG_RETURN_IF_ERROR(applyTarget(t, 1.0f, p));
      }
    }
    all.emplace_back(m.name, std::move(p));
  }

  // Skeleton: game_engine bones, joints at the mean of their vertex lists (average member).
  FIG_ASSIGN_OR_RETURN(Json skel, readJson(dir / "assets" / "base" / "rigs" / "game_engine.mhskel"));
  if (!skel.contains("bones") || !skel["bones"].is_object() || !skel.contains("joints") || !skel["joints"].is_object())
    return Status::parseError("game_engine.mhskel: needs 'bones' and 'joints' objects");
  const Json& jbones = skel["bones"];
  const Json& joints = skel["joints"];
  auto jointPos = [&](const std::string& name) -> core::Result<glm::vec3> {
    if (!joints.contains(name) || !joints[name].is_array() || joints[name].empty())
      return Status::parseError("game_engine.mhskel: joint '" + name + "' has no vertex list");
    glm::vec3 s(0.0f);
    for (const Json& v : joints[name]) {
      if (!v.is_number_integer() || v.get<long>() < 0 || v.get<long>() >= static_cast<long>(avg.size()))
        return Status::parseError("game_engine.mhskel: joint '" + name + "' has a bad vertex index");
      s += all[1].second[v.get<std::size_t>()];
    }
    return s / float(joints[name].size()) * kDecimetre;
  };
  // Parents before children (a breadth-first order from the roots, names sorted for determinism).
  std::vector<std::string> order;
  std::map<std::string, std::string> parent_of;
  for (auto it = jbones.begin(); it != jbones.end(); ++it)
    parent_of[it.key()] = it.value().contains("parent") && it.value()["parent"].is_string() ? it.value()["parent"].get<std::string>() : "";
  std::vector<std::string> frontier;
  for (const auto& [n, p] : parent_of)
    if (p.empty()) frontier.push_back(n);
  while (!frontier.empty()) {
    std::vector<std::string> next;
    for (const std::string& n : frontier) {
      order.push_back(n);
      for (const auto& [c, p] : parent_of)
        if (p == n) next.push_back(c);
    }
    frontier = std::move(next);
  }
  if (order.size() != parent_of.size()) return Status::parseError("game_engine.mhskel: bones do not form a tree");
  Pool pool;
  pool.sex = options.sex;
  std::map<std::string, int> bone_index;
  for (const std::string& n : order) {
    Bone b;
    b.name = n;
    b.parent = parent_of[n].empty() ? -1 : bone_index.at(parent_of[n]);
    FIG_ASSIGN_OR_RETURN(b.head_m, jointPos(n + "____head"));
    FIG_ASSIGN_OR_RETURN(b.tail_m, jointPos(n + "____tail"));
    bone_index[n] = static_cast<int>(pool.skeleton.bones.size());
    pool.skeleton.bones.push_back(b);
  }
  for (const char* need : {"pelvis", "spine_01", "spine_02", "spine_03", "neck_01", "head", "clavicle_l", "upperarm_l",
                           "lowerarm_l", "hand_l", "thigh_l", "calf_l", "foot_l", "ball_l", "clavicle_r", "upperarm_r",
                           "lowerarm_r", "hand_r", "thigh_r", "calf_r", "foot_r", "ball_r"})
    if (!bone_index.count(need)) return Status::parseError(std::string("game_engine.mhskel: bone '") + need + "' is missing");

  // Skin weights: sum the default bones of each game_engine bone, keep the top 4, renormalise.
  FIG_ASSIGN_OR_RETURN(Json mhw, readJson(dir / "data" / "rigs" / "default_weights.mhw"));
  if (!mhw.contains("weights") || !mhw["weights"].is_object())
    return Status::parseError("default_weights.mhw: needs a 'weights' object");
  const Json& dw = mhw["weights"];
  std::vector<std::map<int, float>> vw(kBodyVertices);
  for (const std::string& n : order) {
    const Json& jb = jbones[n];
    const Json* refs = jb.contains("weights_reference") ? &jb["weights_reference"] : jb.contains("reference") ? &jb["reference"] : nullptr;
    if (!refs || !refs->is_array()) continue;
    for (const Json& r : *refs) {
      if (!r.is_string() || !dw.contains(r.get<std::string>())) continue;
      for (const Json& pair : dw[r.get<std::string>()]) {
        if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() || !pair[1].is_number())
          return Status::parseError("default_weights.mhw: bone '" + r.get<std::string>() + "' has a malformed entry");
        const long v = pair[0].get<long>();
        if (v >= 0 && v < static_cast<long>(kBodyVertices)) vw[v][bone_index[n]] += pair[1].get<float>();
      }
    }
  }

  // Mesh: body vertices in metres, standing on y = 0; quads split along the shorter diagonal.
  float floor_y = 1e9f;
  for (std::size_t i = 0; i < kBodyVertices; ++i) floor_y = std::min(floor_y, all[1].second[i].y * kDecimetre);
  for (Bone& b : pool.skeleton.bones) {
    b.head_m.y -= floor_y;
    b.tail_m.y -= floor_y;
  }
  core::Mesh& mesh = pool.mesh;
  std::vector<glm::vec2> uv(kBodyVertices, glm::vec2(0.0f));
  for (std::size_t f = 0; f < obj.body_faces.size(); ++f)
    for (int k = 0; k < 4; ++k) {
      const int v = obj.body_faces[f][k], t = obj.body_uv_faces[f][k];
      if (v >= 0 && t >= 0 && t < static_cast<int>(obj.uvs.size())) uv[v] = {obj.uvs[t].x, 1.0f - obj.uvs[t].y};
    }
  for (const auto& f : obj.body_faces) {
    if (f[3] < 0) {
      for (int k = 0; k < 3; ++k) mesh.indices.push_back(static_cast<std::uint32_t>(f[k]));
      continue;
    }
    const glm::vec3* P = all[1].second.data();
    const bool diag02 = glm::length(P[f[0]] - P[f[2]]) <= glm::length(P[f[1]] - P[f[3]]);
    const std::array<int, 6> t = diag02 ? std::array<int, 6>{f[0], f[1], f[2], f[0], f[2], f[3]}
                                        : std::array<int, 6>{f[0], f[1], f[3], f[1], f[2], f[3]};
    for (int v : t) mesh.indices.push_back(static_cast<std::uint32_t>(v));
  }
  closeHoles(mesh.indices);
  mesh.uvs = uv;
  mesh.joints.resize(kBodyVertices);
  mesh.weights.resize(kBodyVertices);
  const int pelvis = bone_index["pelvis"];
  for (std::size_t i = 0; i < kBodyVertices; ++i) {
    std::vector<std::pair<float, int>> w;
    for (const auto& [b, x] : vw[i])
      if (x > 0) w.push_back({x, b});
    std::sort(w.begin(), w.end(), [](auto a, auto b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
    if (w.empty()) w.push_back({1.0f, pelvis});
    if (w.size() > 4) w.resize(4);
    float sum = 0;
    for (auto& p : w) sum += p.first;
    mesh.joints[i] = glm::u16vec4(0);
    mesh.weights[i] = glm::vec4(0.0f);
    for (std::size_t k = 0; k < w.size(); ++k) {
      mesh.joints[i][k] = static_cast<std::uint16_t>(w[k].second);
      mesh.weights[i][k] = w[k].first / sum;
    }
  }
  std::vector<PoolMember> members;
  for (auto& [name, p] : all) {
    PoolMember m;
    m.name = name;
    m.positions.resize(kBodyVertices);
    for (std::size_t i = 0; i < kBodyVertices; ++i) m.positions[i] = {p[i].x * kDecimetre, p[i].y * kDecimetre - floor_y, p[i].z * kDecimetre};
    core::Mesh tmp;
    tmp.positions = m.positions;
    tmp.indices = mesh.indices;
    core::computeVertexNormals(tmp);
    m.normals = std::move(tmp.normals);
    members.push_back(std::move(m));
  }
  pool.members = members;
  pool.base_member = 1;
  mesh.positions = pool.members[1].positions;
  mesh.normals = pool.members[1].normals;

  // Planes by our own rules on the average member.
  const std::vector<glm::vec3>& P = mesh.positions;
  std::vector<int> dom(kBodyVertices);
  for (std::size_t i = 0; i < kBodyVertices; ++i) {
    int k = 0;
    for (int j = 1; j < 4; ++j)
      if (mesh.weights[i][j] > mesh.weights[i][k]) k = j;
    dom[i] = mesh.joints[i][k];
  }
  auto B = [&](const std::string& n) { return bone_index.at(n); };
  auto descendants = [&](const std::string& root) {
    std::vector<int> out;
    for (std::size_t b = 0; b < pool.skeleton.bones.size(); ++b)
      for (int c = static_cast<int>(b); c >= 0; c = pool.skeleton.bones[c].parent)
        if (c == B(root)) { out.push_back(static_cast<int>(b)); break; }
    return out;
  };
  auto frameAt = [&](int bone, float cut, glm::vec3 tag) {
    const Bone& b = pool.skeleton.bones[bone];
    return PlaneFrame::make(b.head_m + cut * b.direction(), b.direction(), tag);
  };
  using MI = MeasurementId;
  using Q = PlaneQuantity;
  auto M = [](MI id, Q q) { return PlaneMeasurement{measurementName(id), q}; };
  auto addPlane = [&](const std::string& name, int bone, float cut, glm::vec3 tag, std::vector<PlaneMeasurement> ms,
                      const std::vector<int>& allowed, float radius) {
    CuttingPlane cp;
    cp.name = name;
    cp.bone = bone;
    cp.cut = std::clamp(cut, 0.0f, 1.0f);
    cp.tag = tag;
    cp.measurements = std::move(ms);
    cp.near = nearSet(P, dom, allowed, frameAt(bone, cp.cut, tag), radius);
    pool.planes.push_back(std::move(cp));
  };
  // The cut along `bone` in [lo, hi] whose plane girth is largest (or smallest).
  auto scanCut = [&](int bone, float lo, float hi, const std::vector<int>& allowed, float radius, bool largest) {
    float best_cut = lo;
    double best = largest ? -1.0 : 1e9;
    for (int s = 0; s <= 20; ++s) {
      const float cut = lo + (hi - lo) * s / 20.0f;
      const PlaneFrame f = frameAt(bone, cut, {1, 0, 0});
      const double g = measureHull(P, nearSet(P, dom, allowed, f, radius), f).girth_m;
      if ((largest && g > best) || (!largest && g < best)) { best = g; best_cut = cut; }
    }
    return best_cut;
  };
  // Cut of `bone` at height y (torso bones are near vertical).
  auto cutAtY = [&](int bone, float y) {
    const Bone& b = pool.skeleton.bones[bone];
    return (y - b.head_m.y) / (b.tail_m.y - b.head_m.y);
  };
  const glm::vec3 X(1, 0, 0), Z(0, 0, 1);
  const std::vector<int> legs_l = descendants("thigh_l"), legs_r = descendants("thigh_r");
  std::vector<int> hip_allowed = {B("pelvis"), B("spine_01")};
  hip_allowed.insert(hip_allowed.end(), legs_l.begin(), legs_l.end());
  hip_allowed.insert(hip_allowed.end(), legs_r.begin(), legs_r.end());
  const float hip_y = 0.5f * (pool.skeleton.bones[B("thigh_l")].head_m.y + pool.skeleton.bones[B("thigh_r")].head_m.y);
  const int pel = B("pelvis");
  addPlane("hip", pel, cutAtY(pel, hip_y), X, {M(MI::kHipGirth, Q::kGirth), M(MI::kHipWidth, Q::kWidth)}, hip_allowed, 0.3f);
  const std::vector<int> torso = {B("pelvis"), B("spine_01"), B("spine_02"), B("spine_03")};
  // Chest at the frontmost point of the torso between the spine_02 head and the shoulders.
  float chest_y = pool.skeleton.bones[B("spine_02")].head_m.y, zmax = -1e9f;
  for (std::size_t i = 0; i < kBodyVertices; ++i)
    if ((dom[i] == B("spine_02") || dom[i] == B("spine_03")) && std::abs(P[i].x) < 0.15f && P[i].z > zmax &&
        P[i].y < pool.skeleton.bones[B("upperarm_l")].head_m.y - 0.05f) {
      zmax = P[i].z;
      chest_y = P[i].y;
    }
  const int chest_bone = chest_y < pool.skeleton.bones[B("spine_03")].head_m.y ? B("spine_02") : B("spine_03");
  addPlane("chest", chest_bone, cutAtY(chest_bone, chest_y), X, {M(MI::kChestGirth, Q::kGirth), M(MI::kChestWidth, Q::kWidth)},
           {B("spine_01"), B("spine_02"), B("spine_03"), B("clavicle_l"), B("clavicle_r")}, 0.3f);
  // Waist: the narrowest torso section between hip and chest (on spine_01).
  const int sp1 = B("spine_01");
  const float waist_cut = scanCut(sp1, std::max(0.0f, cutAtY(sp1, hip_y + 0.08f)), std::min(1.0f, cutAtY(sp1, chest_y - 0.08f)), torso, 0.3f, false);
  addPlane("waist", sp1, waist_cut, X, {M(MI::kWaistGirth, Q::kGirth), M(MI::kWaistDepth, Q::kDepth)}, torso, 0.3f);
  const float sh_y = pool.skeleton.bones[B("upperarm_l")].head_m.y - 0.03f;
  const int sp3 = B("spine_03");
  addPlane("shoulder", sp3, cutAtY(sp3, sh_y), X, {M(MI::kShoulderGirth, Q::kGirth)},
           {B("spine_02"), sp3, B("clavicle_l"), B("clavicle_r"), B("upperarm_l"), B("upperarm_r")}, 0.32f);
  addPlane("neck", B("neck_01"), 0.25f, X, {M(MI::kNeckGirth, Q::kGirth)}, {sp3, B("neck_01"), B("head")}, 0.15f);
  const float head_cut = scanCut(B("head"), 0.3f, 0.8f, {B("head")}, 0.2f, true);
  addPlane("head", B("head"), head_cut, X, {M(MI::kHeadGirth, Q::kGirth)}, {B("head"), B("neck_01")}, 0.2f);
  for (const char* s : {"_l", "_r"}) {
    const std::string x = s;
    const int ua = B("upperarm" + x), fa = B("lowerarm" + x), ha = B("hand" + x), th = B("thigh" + x), ca = B("calf" + x),
              fo = B("foot" + x);
    std::vector<int> hand_all = descendants("hand" + x);
    std::vector<int> fingers_no_thumb;
    for (int b : hand_all)
      if (pool.skeleton.bones[b].name.rfind("thumb", 0) != 0) fingers_no_thumb.push_back(b);
    addPlane("upper_arm" + x, ua, 0.5f, Z, {M(MI::kUpperArmGirth, Q::kGirth)}, {ua, B("clavicle" + x)}, 0.12f);
    addPlane("forearm" + x, fa, 0.22f, Z, {M(MI::kForearmGirth, Q::kGirth)}, {ua, fa}, 0.12f);
    addPlane("wrist" + x, fa, 0.97f, Z, {M(MI::kWristGirth, Q::kGirth)}, {fa, ha}, 0.1f);
    addPlane("hand" + x, ha, 0.9f, Z, {M(MI::kHandGirth, Q::kGirth)}, fingers_no_thumb, 0.1f);
    addPlane("thigh" + x, th, 0.12f, Z, {M(MI::kThighGirth, Q::kGirth)}, {th, pel}, 0.15f);
    addPlane("lower_thigh" + x, th, 0.85f, Z, {M(MI::kLowerThighGirth, Q::kGirth)}, {th, ca}, 0.12f);
    const float calf_cut = scanCut(ca, 0.15f, 0.5f, {ca, th}, 0.12f, true);
    addPlane("calf" + x, ca, calf_cut, Z, {M(MI::kCalfGirth, Q::kGirth)}, {ca, th}, 0.12f);
    const float ankle_cut = scanCut(ca, 0.7f, 0.92f, {ca, fo}, 0.1f, false);
    addPlane("ankle" + x, ca, ankle_cut, Z, {M(MI::kAnkleGirth, Q::kGirth)}, {ca, fo}, 0.1f);
  }
  for (const CuttingPlane& cp : pool.planes)
    if (cp.near.size() < 3) return Status::internal("makehuman import: plane '" + cp.name + "' found no near vertices");

  // Body areas by chain: the span between consecutive planes along torso, arms and legs (eq. 10).
  FIG_RETURN_IF_ERROR(rules::addStandardAreas(pool, /*hand_with_thumb=*/false));
  const std::vector<int> arm_l = descendants("clavicle_l"), arm_r = descendants("clavicle_r");
  auto in = [](const std::vector<int>& v, int b) { return std::find(v.begin(), v.end(), b) != v.end(); };
  const PlaneFrame hip_frame = pool.planeFrame(pool.planes[pool.findPlane("hip")]);
  rules::assignVertexAreas(pool, P, [&](std::size_t i) {
    const glm::vec3 p = P[i];
    const int b = dom[i];
    const bool left = in(arm_l, b) || in(legs_l, b) || (p.x >= 0 && !in(arm_r, b) && !in(legs_r, b));
    const rules::Side sd = left ? rules::Side::kLeft : rules::Side::kRight;
    const bool arm = (in(arm_l, b) || in(arm_r, b)) && b != B(left ? "clavicle_l" : "clavicle_r");
    const bool leg = in(legs_l, b) || in(legs_r, b) || (b == pel && hip_frame.signedDistance(p) < 0);
    if (arm) return std::pair{rules::Limb::kArm, sd};
    if (leg) return std::pair{rules::Limb::kLeg, sd};
    return std::pair{rules::Limb::kTrunk, sd};
  });

  // Landmarks by geometric rules on the average member.
  auto pick = [&](auto&& filter, auto&& score) {
    std::uint32_t best = 0;
    float bs = -1e9f;
    for (std::size_t i = 0; i < kBodyVertices; ++i)
      if (filter(i) && score(P[i]) > bs) { bs = score(P[i]); best = static_cast<std::uint32_t>(i); }
    return best;
  };
  auto lm = [&](const std::string& n, std::uint32_t v) {
    pool.landmarks.push_back({n, v});
    return static_cast<int>(pool.landmarks.size() - 1);
  };
  auto nearOf = [&](const std::string& plane) { return pool.planes[pool.findPlane(plane)].near; };
  auto pickNear = [&](const std::string& plane, glm::vec3 toward) {
    std::uint32_t best = 0;
    float bs = -1e9f;
    for (std::uint32_t v : nearOf(plane))
      if (glm::dot(P[v], toward) > bs) { bs = glm::dot(P[v], toward); best = v; }
    return best;
  };
  const glm::vec3 ua_head = pool.skeleton.bones[B("upperarm_l")].head_m;
  lm("top_of_head", pick([](std::size_t) { return true; }, [](glm::vec3 q) { return q.y; }));
  lm("cervicale", pickNear("neck", {0, 0, -1}));
  lm("acromion_l", pick([&](std::size_t i) { return glm::length(P[i] - ua_head) < 0.07f; },
                        [](glm::vec3 q) { return q.y + 0.3f * q.x; }));
  lm("chest_front", pickNear("chest", {0, 0, 1}));
  const std::uint32_t omphalion = pickNear("waist", {0, 0, 1}), trochanter = pickNear("hip", {1, 0, 0});
  lm("omphalion", omphalion);
  lm("iliac_crest_l", pickNear("waist", {1, 0, 0}));
  lm("trochanter_l", trochanter);
  const float knee_y = pool.skeleton.bones[B("calf_l")].head_m.y;
  lm("crotch", pick([&](std::size_t i) { return std::abs(P[i].x) < 0.012f && P[i].y > knee_y + 0.1f; },
                    [](glm::vec3 q) { return -q.y; }));
  lm("knee_l", pick([&](std::size_t i) { return in(legs_l, dom[i]) && std::abs(P[i].y - knee_y) < 0.02f; },
                    [](glm::vec3 q) { return q.z; }));
  // Lateral malleolus (ANSUR II 'lateralmalleolusheight'): the lateral-facing vertex of the
  // lower leg at the knee height times the survey's median ratio of the two (63 / 447 for women,
  // 73 / 487 for men); MakeHuman's ankle joint sits higher than the outer ankle bone.
  {
    const double ratio = rules::ansurMedianM(options.sex, "lateralmalleolusheight") /
                         rules::ansurMedianM(options.sex, "kneeheightmidpatella");
    lm("ankle_l", rules::lateralVertexNear(P, mesh.normals, dom, {B("calf_l"), B("foot_l")}, rules::Side::kLeft,
                                           ratio * P[pool.landmarks[pool.findLandmark("knee_l")].vertex].y, nullptr));
  }
  auto ringBack = [&](const std::string& bone, const std::vector<int>& allowed) {
    const Bone& b = pool.skeleton.bones[B(bone)];
    const PlaneFrame f = PlaneFrame::make(b.head_m, b.direction(), {0, 0, 1});
    return pick([&](std::size_t i) { return in(allowed, dom[i]) && std::abs(f.signedDistance(P[i])) < 0.01f &&
                                            glm::length(f.project(P[i])) < 0.08f; },
                [](glm::vec3 q) { return -q.z; });
  };
  lm("elbow_l", ringBack("lowerarm_l", {B("upperarm_l"), B("lowerarm_l")}));
  lm("wrist_l", ringBack("hand_l", {B("lowerarm_l"), B("hand_l")}));
  const std::vector<int> hand_l = descendants("hand_l");
  const glm::vec3 hdir = glm::normalize(pool.skeleton.bones[B("hand_l")].direction());
  lm("hand_tip_l", pick([&](std::size_t i) { return in(hand_l, dom[i]); }, [&](glm::vec3 q) { return glm::dot(q, hdir); }));
  const std::vector<int> foot_l = descendants("foot_l");
  lm("heel_l", pick([&](std::size_t i) { return in(foot_l, dom[i]) || (in(legs_l, dom[i]) && P[i].y < 0.06f); },
                    [](glm::vec3 q) { return -q.z; }));
  lm("toe_tip_l", pick([&](std::size_t i) { return in(foot_l, dom[i]); }, [](glm::vec3 q) { return q.z; }));
  // Iliocristale: MakeHuman's rig has no bone at the iliac crest, so its height is placed between
  // the trochanter and the omphalion in the proportion of the ANSUR II medians (Gordon et al.
  // 2014; iliocristale lies above the omphalion: (992 - 843) / (977 - 843) = 1.11 for women,
  // 1.04 for men), on the lateral flank, at least 5 mm off the omphalion's height so that the
  // two heights can be imposed separately (`iliac_crest_l`, on the waist plane, is what
  // iliac_crest_height measures until the builder imposes it at this landmark).
  {
    const double troch = rules::ansurMedianM(options.sex, "trochanterionheight"),
                 omph = rules::ansurMedianM(options.sex, "waistheightomphalion"),
                 iliac = rules::ansurMedianM(options.sex, "iliocristaleheight");
    const float y_omph = P[omphalion].y, y_troch = P[trochanter].y;
    const double y = y_troch + (iliac - troch) / (omph - troch) * (y_omph - y_troch);
    lm("iliocristale_l", rules::lateralVertexNear(P, mesh.normals, dom, {B("pelvis"), B("spine_01"), B("spine_02")}, rules::Side::kLeft, y,
                                                 [&](std::size_t i) { return std::abs(P[i].y - y_omph) >= 0.005f; }));
  }
  FIG_RETURN_IF_ERROR(addStandardVerticalMeasures(pool));

  // Keep `muscular` only where it widens the range of some plane measurement.
  bool widens = false;
  for (const CuttingPlane& cp : pool.planes)
    for (const PlaneMeasurement& m : cp.measurements) {
      double lo = 1e9, hi = -1e9;
      for (int k = 0; k < 3; ++k) {
        const double v = pool.planeValue(cp, m, pool.members[k].positions);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      const double mv = pool.planeValue(cp, m, pool.members[3].positions);
      if (mv < lo - 0.002 || mv > hi + 0.002) widens = true;
    }
  if (!widens) pool.members.pop_back();
  pool.description = "imported from MakeHuman hm08 assets (CC0 1.0): base mesh body, young-adult universal " + sx +
                     " targets, game_engine skeleton, default weights";
  FIG_RETURN_IF_ERROR(pool.validate());
  return pool;
}

}  // namespace figurine::avatar
