// The pool file: glTF 2.0 binary. The average member is the base mesh, the other members are
// morph targets (position and normal deltas, named by mesh.extras.targetNames), the skeleton is a
// skin (one joint node per bone, rest pose without rotation), and everything the paper's
// individualisation needs is in asset.extras.figurine_pool (format in assets/README.md).
#include <algorithm>
#include <cmath>
#include <map>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "avatar/pool.hpp"
#include "core/file_io.hpp"
#include "core/gltf.hpp"

namespace figurine::avatar {
namespace {

using Json = nlohmann::json;
constexpr int kFormatVersion = 1;

Json vec(glm::vec3 v) { return Json::array({v.x, v.y, v.z}); }

core::Result<glm::vec3> readVec(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    return core::Status::parseError(where + " must be an array of 3 numbers");
  glm::vec3 v(j[0].get<float>(), j[1].get<float>(), j[2].get<float>());
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    return core::Status::parseError(where + " must be finite");
  return v;
}

core::Result<std::string> readString(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string())
    return core::Status::parseError(where + "." + key + " must be a string");
  return j[key].get<std::string>();
}

core::Result<const Json*> readArray(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_array())
    return core::Status::parseError(where + "." + key + " must be an array");
  return &j[key];
}

core::Result<std::uint32_t> readIndex(const Json& j, const std::string& where) {
  if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<long long>() >= 0))
    return core::Status::parseError(where + " must be a non-negative integer");
  const unsigned long long v = j.get<unsigned long long>();
  if (v > 0xffffffffull) return core::Status::parseError(where + " is too large");
  return static_cast<std::uint32_t>(v);
}

}  // namespace

core::Result<std::vector<std::uint8_t>> encodePool(const Pool& pool) {
  FIG_RETURN_IF_ERROR(pool.validate());
  namespace gl = core::gltf;
  gl::Document doc;
  doc.generator = "figurine pool";
  const Skeleton& sk = pool.skeleton;
  const int nb = static_cast<int>(sk.bones.size());
  gl::Skin skin;
  skin.name = "skeleton";
  for (int i = 0; i < nb; ++i) {
    const Bone& b = sk.bones[i];
    gl::Node n;
    n.name = b.name;
    n.parent = b.parent;
    n.translation = b.parent < 0 ? b.head_m : b.head_m - sk.bones[b.parent].head_m;
    doc.nodes.push_back(n);
    skin.joints.push_back(i);
    skin.inverse_bind.push_back(glm::translate(glm::mat4(1.0f), -b.head_m));
  }
  for (int i = 0; i < nb; ++i)
    if (sk.bones[i].parent >= 0) doc.nodes[sk.bones[i].parent].children.push_back(i);
  skin.skeleton = 0;
  doc.skins.push_back(skin);

  gl::Material mat;
  mat.name = "skin";
  mat.base_color = {0.80f, 0.62f, 0.50f, 1.0f};
  mat.roughness = 0.6f;
  mat.shading = gl::Shading::kSkin;
  doc.materials.push_back(mat);

  gl::MeshData md;
  md.name = std::string("figurine_") + sexName(pool.sex);
  md.mesh = pool.mesh;
  md.mesh.positions = pool.members[pool.base_member].positions;
  md.mesh.normals = pool.members[pool.base_member].normals;
  md.material = 0;
  Json target_names = Json::array();
  const std::size_t nv = md.mesh.positions.size();
  for (std::size_t m = 0; m < pool.members.size(); ++m) {
    if (static_cast<int>(m) == pool.base_member) continue;
    gl::MorphTarget t;
    t.name = pool.members[m].name;
    t.position_deltas.resize(nv);
    t.normal_deltas.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      t.position_deltas[i] = pool.members[m].positions[i] - md.mesh.positions[i];
      t.normal_deltas[i] = pool.members[m].normals[i] - md.mesh.normals[i];
    }
    md.targets.push_back(std::move(t));
    md.default_weights.push_back(0.0f);
    target_names.push_back(pool.members[m].name);
  }
  doc.meshes.push_back(std::move(md));
  gl::Node mesh_node;
  mesh_node.name = doc.meshes[0].name;
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  doc.nodes.push_back(mesh_node);
  doc.scene_roots = {0, nb};

  Json ex;
  ex["version"] = kFormatVersion;
  ex["sex"] = sexName(pool.sex);
  ex["description"] = pool.description;
  Json members = Json::array();
  for (const PoolMember& m : pool.members) members.push_back(m.name);
  ex["members"] = members;
  ex["base_member"] = pool.members[pool.base_member].name;
  ex["member_targets"] = target_names;
  Json bones = Json::array();
  for (const Bone& b : sk.bones)
    bones.push_back({{"name", b.name}, {"parent", b.parent < 0 ? Json() : Json(sk.bones[b.parent].name)},
                     {"head", vec(b.head_m)}, {"tail", vec(b.tail_m)}});
  ex["bones"] = bones;
  Json planes = Json::array();
  for (const CuttingPlane& p : pool.planes) {
    Json ms = Json::array();
    for (const PlaneMeasurement& m : p.measurements)
      ms.push_back({{"name", m.name}, {"quantity", planeQuantityName(m.quantity)}});
    planes.push_back({{"name", p.name}, {"bone", sk.bones[p.bone].name}, {"cut", p.cut},
                      {"tag", vec(p.tag)}, {"set", planeSetName(p.set())}, {"measurements", ms},
                      {"near", p.near}});
  }
  ex["planes"] = planes;
  Json areas = Json::array();
  for (const BodyArea& a : pool.areas) {
    Json ab = Json::array(), ap = Json::array();
    for (int b : a.bones) ab.push_back(sk.bones[b].name);
    for (int p : a.planes) ap.push_back(pool.planes[p].name);
    areas.push_back({{"name", a.name}, {"bones", ab}, {"planes", ap}});
  }
  ex["areas"] = areas;
  ex["vertex_area"] = pool.vertex_area;
  Json lms = Json::array();
  for (const Landmark& l : pool.landmarks) lms.push_back({{"name", l.name}, {"vertex", l.vertex}});
  ex["landmarks"] = lms;
  Json vert = Json::array();
  for (const VerticalMeasure& v : pool.vertical)
    vert.push_back({{"measurement", v.measurement}, {"from", pool.landmarks[v.from].name},
                    {"to", v.to < 0 ? Json() : Json(pool.landmarks[v.to].name)}});
  ex["vertical"] = vert;
  Json root;
  root["figurine_pool"] = ex;
  doc.extras_json = root.dump();

  // gltf::save writes files only; encode through a private temporary file.
  std::filesystem::path tmp = core::tempPathFor(std::filesystem::temp_directory_path() / "figurine_pool");
  tmp += ".glb";
  FIG_RETURN_IF_ERROR(gl::save(doc, tmp));
  core::Result<std::vector<std::uint8_t>> bytes = core::readFileBytes(tmp);
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  return bytes;
}

core::Status savePool(const Pool& pool, const std::filesystem::path& path) {
  FIG_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, encodePool(pool));
  return core::writeFileAtomic(path, bytes);
}

namespace {

core::Result<Pool> decodePool(const core::gltf::Document& doc) {
  using core::Status;
  Json root = Json::parse(doc.extras_json.empty() ? std::string("null") : doc.extras_json, nullptr, false);
  if (root.is_discarded() || !root.is_object() || !root.contains("figurine_pool"))
    return Status::parseError("asset.extras.figurine_pool is missing: not a Figurine pool");
  const Json& ex = root["figurine_pool"];
  const std::string w = "figurine_pool";
  if (!ex.is_object()) return Status::parseError(w + " must be an object");
  if (!ex.contains("version") || !ex["version"].is_number_integer() || ex["version"].get<int>() != kFormatVersion)
    return Status::unsupported(w + ".version must be " + std::to_string(kFormatVersion));
  Pool pool;
  FIG_ASSIGN_OR_RETURN(std::string sex, readString(ex, "sex", w));
  if (sex == "female") pool.sex = Sex::kFemale;
  else if (sex == "male") pool.sex = Sex::kMale;
  else return Status::parseError(w + ".sex = '" + sex + "' must be 'female' or 'male'");
  if (ex.contains("description") && ex["description"].is_string()) pool.description = ex["description"];

  FIG_ASSIGN_OR_RETURN(const Json* bones, readArray(ex, "bones", w));
  std::map<std::string, int> bone_index;
  for (std::size_t i = 0; i < bones->size(); ++i) {
    const Json& b = (*bones)[i];
    const std::string bw = w + ".bones[" + std::to_string(i) + "]";
    Bone bone;
    FIG_ASSIGN_OR_RETURN(bone.name, readString(b, "name", bw));
    if (b.contains("parent") && !b["parent"].is_null()) {
      if (!b["parent"].is_string()) return Status::parseError(bw + ".parent must be a bone name or null");
      auto it = bone_index.find(b["parent"].get<std::string>());
      if (it == bone_index.end())
        return Status::parseError(bw + ".parent = '" + b["parent"].get<std::string>() +
                                  "' must name an earlier bone");
      bone.parent = it->second;
    }
    if (!b.contains("head") || !b.contains("tail")) return Status::parseError(bw + " needs head and tail");
    FIG_ASSIGN_OR_RETURN(bone.head_m, readVec(b["head"], bw + ".head"));
    FIG_ASSIGN_OR_RETURN(bone.tail_m, readVec(b["tail"], bw + ".tail"));
    bone_index[bone.name] = static_cast<int>(i);
    pool.skeleton.bones.push_back(std::move(bone));
  }
  FIG_RETURN_IF_ERROR(pool.skeleton.validate().withContext(w));

  if (doc.meshes.size() != 1)
    return Status::parseError("a pool has exactly one mesh, this file has " + std::to_string(doc.meshes.size()));
  const core::gltf::MeshData& md = doc.meshes[0];
  pool.mesh = md.mesh;
  if (pool.mesh.normals.size() != pool.mesh.positions.size())
    return Status::parseError("mesh '" + md.name + "': normals are required");
  FIG_ASSIGN_OR_RETURN(const Json* members, readArray(ex, "members", w));
  FIG_ASSIGN_OR_RETURN(std::string base_name, readString(ex, "base_member", w));
  if (std::find(members->begin(), members->end(), Json(base_name)) == members->end())
    return Status::parseError(w + ".base_member = '" + base_name + "' is not one of the members");
  for (std::size_t i = 0; i < members->size(); ++i) {
    if (!(*members)[i].is_string()) return Status::parseError(w + ".members must be strings");
    const std::string name = (*members)[i];
    PoolMember m;
    m.name = name;
    if (name == base_name) {
      pool.base_member = static_cast<int>(i);
      m.positions = pool.mesh.positions;
      m.normals = pool.mesh.normals;
    } else {
      const core::gltf::MorphTarget* t = nullptr;
      for (const auto& tg : md.targets)
        if (tg.name == name) t = &tg;
      if (!t) return Status::parseError(w + ".members: no morph target named '" + name + "'");
      const std::size_t nv = pool.mesh.positions.size();
      if (t->position_deltas.size() != nv || t->normal_deltas.size() != nv)
        return Status::parseError("morph target '" + name + "' must have position and normal deltas for all " +
                                  std::to_string(nv) + " vertices");
      m.positions.resize(nv);
      m.normals.resize(nv);
      for (std::size_t v = 0; v < nv; ++v) {
        m.positions[v] = pool.mesh.positions[v] + t->position_deltas[v];
        m.normals[v] = pool.mesh.normals[v] + t->normal_deltas[v];
      }
    }
    pool.members.push_back(std::move(m));
  }
  if (pool.findMember(base_name) < 0)
    return Status::parseError(w + ".base_member = '" + base_name + "' is not one of the members");

  FIG_ASSIGN_OR_RETURN(const Json* planes, readArray(ex, "planes", w));
  for (std::size_t i = 0; i < planes->size(); ++i) {
    const Json& p = (*planes)[i];
    const std::string pw = w + ".planes[" + std::to_string(i) + "]";
    CuttingPlane cp;
    FIG_ASSIGN_OR_RETURN(cp.name, readString(p, "name", pw));
    FIG_ASSIGN_OR_RETURN(std::string bone, readString(p, "bone", pw));
    auto it = bone_index.find(bone);
    if (it == bone_index.end()) return Status::parseError(pw + ".bone = '" + bone + "' is not a bone");
    cp.bone = it->second;
    if (!p.contains("cut") || !p["cut"].is_number()) return Status::parseError(pw + ".cut must be a number");
    cp.cut = p["cut"].get<float>();
    if (!p.contains("tag")) return Status::parseError(pw + ".tag is missing");
    FIG_ASSIGN_OR_RETURN(cp.tag, readVec(p["tag"], pw + ".tag"));
    FIG_ASSIGN_OR_RETURN(const Json* ms, readArray(p, "measurements", pw));
    for (const Json& m : *ms) {
      PlaneMeasurement pm;
      FIG_ASSIGN_OR_RETURN(pm.name, readString(m, "name", pw + ".measurements"));
      FIG_ASSIGN_OR_RETURN(std::string q, readString(m, "quantity", pw + ".measurements"));
      if (q == "girth") pm.quantity = PlaneQuantity::kGirth;
      else if (q == "width") pm.quantity = PlaneQuantity::kWidth;
      else if (q == "depth") pm.quantity = PlaneQuantity::kDepth;
      else return Status::parseError(pw + ".measurements quantity = '" + q + "' must be girth, width or depth");
      cp.measurements.push_back(pm);
    }
    FIG_ASSIGN_OR_RETURN(const Json* near, readArray(p, "near", pw));
    for (const Json& n : *near) {
      FIG_ASSIGN_OR_RETURN(std::uint32_t v, readIndex(n, pw + ".near[]"));
      cp.near.push_back(v);
    }
    pool.planes.push_back(std::move(cp));
  }
  FIG_ASSIGN_OR_RETURN(const Json* areas, readArray(ex, "areas", w));
  for (std::size_t i = 0; i < areas->size(); ++i) {
    const Json& a = (*areas)[i];
    const std::string aw = w + ".areas[" + std::to_string(i) + "]";
    BodyArea area;
    FIG_ASSIGN_OR_RETURN(area.name, readString(a, "name", aw));
    FIG_ASSIGN_OR_RETURN(const Json* ab, readArray(a, "bones", aw));
    for (const Json& b : *ab) {
      auto it = b.is_string() ? bone_index.find(b.get<std::string>()) : bone_index.end();
      if (it == bone_index.end()) return Status::parseError(aw + ".bones: " + b.dump() + " is not a bone");
      area.bones.push_back(it->second);
    }
    FIG_ASSIGN_OR_RETURN(const Json* ap, readArray(a, "planes", aw));
    for (const Json& p : *ap) {
      const int pi = p.is_string() ? pool.findPlane(p.get<std::string>()) : -1;
      if (pi < 0) return Status::parseError(aw + ".planes: " + p.dump() + " is not a plane");
      area.planes.push_back(pi);
    }
    pool.areas.push_back(std::move(area));
  }
  FIG_ASSIGN_OR_RETURN(const Json* va, readArray(ex, "vertex_area", w));
  for (const Json& a : *va) {
    FIG_ASSIGN_OR_RETURN(std::uint32_t v, readIndex(a, w + ".vertex_area[]"));
    if (v > 0xffff) return Status::parseError(w + ".vertex_area: " + std::to_string(v) + " is too large");
    pool.vertex_area.push_back(static_cast<std::uint16_t>(v));
  }
  FIG_ASSIGN_OR_RETURN(const Json* lms, readArray(ex, "landmarks", w));
  for (const Json& l : *lms) {
    Landmark lm;
    FIG_ASSIGN_OR_RETURN(lm.name, readString(l, "name", w + ".landmarks"));
    if (!l.contains("vertex")) return Status::parseError(w + ".landmarks '" + lm.name + "' needs a vertex");
    FIG_ASSIGN_OR_RETURN(lm.vertex, readIndex(l["vertex"], w + ".landmarks '" + lm.name + "'.vertex"));
    pool.landmarks.push_back(lm);
  }
  FIG_ASSIGN_OR_RETURN(const Json* vert, readArray(ex, "vertical", w));
  for (const Json& v : *vert) {
    VerticalMeasure vm;
    FIG_ASSIGN_OR_RETURN(vm.measurement, readString(v, "measurement", w + ".vertical"));
    FIG_ASSIGN_OR_RETURN(std::string from, readString(v, "from", w + ".vertical"));
    vm.from = pool.findLandmark(from);
    if (vm.from < 0) return Status::parseError(w + ".vertical '" + vm.measurement + "': no landmark '" + from + "'");
    if (v.contains("to") && !v["to"].is_null()) {
      FIG_ASSIGN_OR_RETURN(std::string to, readString(v, "to", w + ".vertical"));
      vm.to = pool.findLandmark(to);
      if (vm.to < 0) return Status::parseError(w + ".vertical '" + vm.measurement + "': no landmark '" + to + "'");
    }
    pool.vertical.push_back(vm);
  }
  FIG_RETURN_IF_ERROR(pool.validate());
  return pool;
}

}  // namespace

core::Result<Pool> loadPool(const std::filesystem::path& path) {
  core::Result<core::gltf::Document> doc = core::gltf::load(path);
  if (!doc) return doc.status();
  core::Result<Pool> pool = decodePool(*doc);
  if (!pool) return pool.status().withContext(path.string());
  return pool;
}

}  // namespace figurine::avatar
