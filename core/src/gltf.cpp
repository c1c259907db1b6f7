// glTF 2.0 reading and writing on tinygltf (Khronos glTF 2.0 specification, sections 3.6–3.11:
// buffers, accessors, meshes, skins, morph targets, animations). tinygltf parses the container
// and JSON; everything it hands us is re-checked here (accessor bounds, index ranges, types),
// because a corrupt file must produce a Status, never an out-of-bounds read.
#include "core/gltf.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "core/file_io.hpp"

namespace figurine::core::gltf {
namespace {

namespace tg = tinygltf;
using nlohmann::json;

constexpr int kModeTriangles = 4;
constexpr int kTargetArrayBuffer = 34962;
constexpr int kTargetElementArrayBuffer = 34963;

// ---------------------------------------------------------------------------------------------
// Extras: tinygltf::Value <-> JSON text.

json toJson(const tg::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsReal()) return v.Get<double>();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    json a = json::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(toJson(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsObject()) {
    json o = json::object();
    for (const std::string& k : v.Keys()) o[k] = toJson(v.Get(k));
    return o;
  }
  return nullptr;
}

tg::Value toValue(const json& j) {
  switch (j.type()) {
    case json::value_t::boolean: return tg::Value(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: {
      const auto i = j.get<long long>();
      if (i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max()) {
        return tg::Value(static_cast<int>(i));
      }
      return tg::Value(static_cast<double>(i));
    }
    case json::value_t::number_float: return tg::Value(j.get<double>());
    case json::value_t::string: return tg::Value(j.get<std::string>());
    case json::value_t::array: {
      tg::Value::Array a;
      for (const json& e : j) a.push_back(toValue(e));
      return tg::Value(std::move(a));
    }
    case json::value_t::object: {
      tg::Value::Object o;
      for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = toValue(it.value());
      return tg::Value(std::move(o));
    }
    default: return tg::Value();
  }
}

Result<json> parseExtras(const std::string& text, const std::string& where) {
  if (text.empty()) return json();
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return Status::invalidArgument(where + " extras_json is not valid JSON text");
  }
  return j;
}

std::string dumpExtras(const tg::Value& v) {
  if (v.Type() == tg::NULL_TYPE) return {};
  return toJson(v).dump();
}

// ---------------------------------------------------------------------------------------------
// Accessor reading with full bounds checks.

std::string accessorName(int index) { return "accessor " + std::to_string(index); }

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

int componentSize(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// Reads one component as double; normalised integers map to [0,1] / [-1,1] (glTF 2.0 §3.11,
// "Animations" table of normalised integer conversions).
double readComponent(const std::uint8_t* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

/// Accessor contents as doubles, `comps` per element, after checking every byte lies in bounds.
struct AccessorData {
  std::vector<double> values;
  int comps = 0;
  size_t count = 0;
  int component_type = 0;
};

Result<AccessorData> readAccessor(const tg::Model& m, int index, const std::string& what) {
  const std::string name = what + " (" + accessorName(index) + ")";
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) {
    return Status::parseError(what + " refers to " + accessorName(index) + ": the file has " +
                              std::to_string(m.accessors.size()) + " accessors");
  }
  const tg::Accessor& a = m.accessors[static_cast<size_t>(index)];
  if (a.sparse.isSparse) {
    return Status::unsupported(name + " is sparse: sparse accessors are not supported");
  }
  const int comps = componentCount(a.type);
  const int csize = componentSize(a.componentType);
  if (comps == 0 || csize == 0) {
    return Status::parseError(name + " has type " + std::to_string(a.type) + " / componentType " +
                              std::to_string(a.componentType) + ": not a glTF accessor type");
  }
  AccessorData out;
  out.comps = comps;
  out.count = a.count;
  out.component_type = a.componentType;
  if (a.count > (1u << 28)) {
    return Status::parseError(name + " count = " + std::to_string(a.count) + ": implausibly large");
  }
  out.values.assign(a.count * static_cast<size_t>(comps), 0.0);
  if (a.bufferView < 0) return out;  // all zeros (glTF 2.0 §3.6.2.3)
  if (a.bufferView >= static_cast<int>(m.bufferViews.size())) {
    return Status::parseError(name + " bufferView = " + std::to_string(a.bufferView) +
                              ": the file has " + std::to_string(m.bufferViews.size()));
  }
  const tg::BufferView& bv = m.bufferViews[static_cast<size_t>(a.bufferView)];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m.buffers.size())) {
    return Status::parseError("bufferView " + std::to_string(a.bufferView) + " buffer = " +
                              std::to_string(bv.buffer) + ": out of range");
  }
  const std::vector<unsigned char>& buf = m.buffers[static_cast<size_t>(bv.buffer)].data;
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset) {
    return Status::parseError("bufferView " + std::to_string(a.bufferView) + " (offset " +
                              std::to_string(bv.byteOffset) + ", length " +
                              std::to_string(bv.byteLength) + ") exceeds its buffer of " +
                              std::to_string(buf.size()) + " bytes");
  }
  const size_t elem = static_cast<size_t>(comps) * static_cast<size_t>(csize);
  if (a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3) {
    if (csize < 4) {
      return Status::unsupported(name + ": padded small-component matrices are not supported");
    }
  }
  const size_t stride = bv.byteStride ? bv.byteStride : elem;
  if (stride < elem) {
    return Status::parseError(name + " byteStride = " + std::to_string(bv.byteStride) +
                              " is smaller than its element size " + std::to_string(elem));
  }
  if (a.count > 0) {
    const size_t need = a.byteOffset + stride * (a.count - 1) + elem;
    if (a.byteOffset > bv.byteLength || need > bv.byteLength) {
      return Status::parseError(name + " needs " + std::to_string(need) +
                                " bytes but its bufferView has " + std::to_string(bv.byteLength));
    }
  }
  const std::uint8_t* base = buf.data() + bv.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i) {
    const std::uint8_t* p = base + i * stride;
    for (int c = 0; c < comps; ++c) {
      const double v = readComponent(p + c * csize, a.componentType, a.normalized);
      out.values[i * static_cast<size_t>(comps) + static_cast<size_t>(c)] = v;
    }
  }
  for (double v : out.values) {
    if (!std::isfinite(v)) return Status::parseError(name + " contains a non-finite value");
  }
  return out;
}

Result<std::vector<glm::vec3>> readVec3(const tg::Model& m, int index, const std::string& what,
                                        size_t expect_count) {
  FIG_ASSIGN_OR_RETURN(AccessorData d, readAccessor(m, index, what));
  if (d.comps != 3) return Status::parseError(what + " must be VEC3");
  if (expect_count != SIZE_MAX && d.count != expect_count) {
    return Status::parseError(what + " has " + std::to_string(d.count) + " elements: expected " +
                              std::to_string(expect_count));
  }
  std::vector<glm::vec3> out(d.count);
  for (size_t i = 0; i < d.count; ++i) {
    out[i] = glm::vec3(d.values[3 * i], d.values[3 * i + 1], d.values[3 * i + 2]);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Loading.

std::string primitiveWhat(const std::string& mesh_name, const char* attr) {
  return "mesh '" + mesh_name + "' attribute " + attr;
}

Status readPrimitive(const tg::Model& m, const tg::Mesh& src, size_t prim, MeshData& dst,
                     std::vector<std::string>& warnings) {
  const std::string& mn = dst.name;
  const tg::Primitive& p = src.primitives[prim];
  if (p.mode != kModeTriangles && p.mode != -1) {
    return Status::unsupported("mesh '" + mn + "' primitive mode = " + std::to_string(p.mode) +
                               ": only triangles (4) are supported");
  }
  auto attr = [&](const char* key) -> int {
    auto it = p.attributes.find(key);
    return it == p.attributes.end() ? -1 : it->second;
  };
  const int pos = attr("POSITION");
  if (pos < 0) return Status::parseError("mesh '" + mn + "' has no POSITION attribute");
  Mesh& mesh = dst.mesh;
  FIG_ASSIGN_OR_RETURN(mesh.positions, readVec3(m, pos, primitiveWhat(mn, "POSITION"), SIZE_MAX));
  const size_t n = mesh.positions.size();
  if (const int a = attr("NORMAL"); a >= 0) {
    FIG_ASSIGN_OR_RETURN(mesh.normals, readVec3(m, a, primitiveWhat(mn, "NORMAL"), n));
  }
  if (const int a = attr("TEXCOORD_0"); a >= 0) {
    FIG_ASSIGN_OR_RETURN(AccessorData d, readAccessor(m, a, primitiveWhat(mn, "TEXCOORD_0")));
    if (d.comps != 2 || d.count != n) {
      return Status::parseError(primitiveWhat(mn, "TEXCOORD_0") + " must be VEC2 with " +
                                std::to_string(n) + " elements");
    }
    mesh.uvs.resize(n);
    for (size_t i = 0; i < n; ++i) mesh.uvs[i] = glm::vec2(d.values[2 * i], d.values[2 * i + 1]);
  }
  if (const int a = attr("COLOR_0"); a >= 0) {
    FIG_ASSIGN_OR_RETURN(AccessorData d, readAccessor(m, a, primitiveWhat(mn, "COLOR_0")));
    if ((d.comps != 3 && d.comps != 4) || d.count != n) {
      return Status::parseError(primitiveWhat(mn, "COLOR_0") + " must be VEC3 or VEC4 with " +
                                std::to_string(n) + " elements");
    }
    mesh.colors.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double* v = &d.values[i * static_cast<size_t>(d.comps)];
      mesh.colors[i] = glm::vec4(v[0], v[1], v[2], d.comps == 4 ? v[3] : 1.0);
    }
  }
  const int ja = attr("JOINTS_0"), wa = attr("WEIGHTS_0");
  if ((ja >= 0) != (wa >= 0)) {
    return Status::parseError("mesh '" + mn + "' has only one of JOINTS_0 / WEIGHTS_0");
  }
  if (ja >= 0) {
    FIG_ASSIGN_OR_RETURN(AccessorData j, readAccessor(m, ja, primitiveWhat(mn, "JOINTS_0")));
    FIG_ASSIGN_OR_RETURN(AccessorData w, readAccessor(m, wa, primitiveWhat(mn, "WEIGHTS_0")));
    if (j.comps != 4 || j.count != n || w.comps != 4 || w.count != n) {
      return Status::parseError("mesh '" + mn + "' JOINTS_0 / WEIGHTS_0 must be VEC4 with " +
                                std::to_string(n) + " elements");
    }
    if (j.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        j.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      return Status::parseError(primitiveWhat(mn, "JOINTS_0") +
                                " must be unsigned byte or unsigned short");
    }
    mesh.joints.resize(n);
    mesh.weights.resize(n);
    for (size_t i = 0; i < n; ++i) {
      glm::vec4 wv(w.values[4 * i], w.values[4 * i + 1], w.values[4 * i + 2], w.values[4 * i + 3]);
      const float sum = wv.x + wv.y + wv.z + wv.w;
      if (!(sum > 0.0f) || wv.x < 0 || wv.y < 0 || wv.z < 0 || wv.w < 0) {
        return Status::parseError(primitiveWhat(mn, "WEIGHTS_0") + " of vertex " +
                                  std::to_string(i) + " sum to " + std::to_string(sum) +
                                  ": must be non-negative with a positive sum");
      }
      // Quantised weights only sum to 1 within rounding (glTF 2.0 §3.7.3.3): renormalise.
      mesh.weights[i] = wv / sum;
      mesh.joints[i] = glm::u16vec4(j.values[4 * i], j.values[4 * i + 1], j.values[4 * i + 2],
                                    j.values[4 * i + 3]);
    }
  }
  for (const auto& [key, value] : p.attributes) {
    static const char* kKnown[] = {"POSITION", "NORMAL",   "TEXCOORD_0",
                                   "COLOR_0",  "JOINTS_0", "WEIGHTS_0"};
    if (std::find_if(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return key == k; }) == std::end(kKnown)) {
      warnings.push_back("mesh '" + mn + "' attribute " + key + " is ignored");
    }
  }
  if (p.indices >= 0) {
    FIG_ASSIGN_OR_RETURN(AccessorData d, readAccessor(m, p.indices, "mesh '" + mn + "' indices"));
    if (d.comps != 1 || d.component_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        d.component_type == TINYGLTF_COMPONENT_TYPE_BYTE ||
        d.component_type == TINYGLTF_COMPONENT_TYPE_SHORT) {
      return Status::parseError("mesh '" + mn + "' indices must be unsigned integer scalars");
    }
    mesh.indices.resize(d.count);
    for (size_t i = 0; i < d.count; ++i) {
      mesh.indices[i] = static_cast<std::uint32_t>(d.values[i]);
      if (mesh.indices[i] >= n) {
        return Status::parseError("mesh '" + mn + "' index " + std::to_string(i) + " = " +
                                  std::to_string(mesh.indices[i]) +
                                  " is not below the vertex count " + std::to_string(n));
      }
    }
  } else {
    mesh.indices.resize(n);
    for (size_t i = 0; i < n; ++i) mesh.indices[i] = static_cast<std::uint32_t>(i);
  }
  if (mesh.indices.size() % 3 != 0) {
    return Status::parseError("mesh '" + mn + "' has " + std::to_string(mesh.indices.size()) +
                              " indices: not a multiple of 3 for triangles");
  }
  if (p.material < -1 || p.material >= static_cast<int>(m.materials.size())) {
    return Status::parseError("mesh '" + mn + "' material = " + std::to_string(p.material) +
                              ": the file has " + std::to_string(m.materials.size()));
  }
  dst.material = p.material;

  // Morph targets (glTF 2.0 §3.7.2.2); names from mesh.extras.targetNames (a common convention).
  FIG_ASSIGN_OR_RETURN(json extras, parseExtras(dumpExtras(src.extras), "mesh '" + mn + "'"));
  std::vector<std::string> names;
  if (extras.is_object() && extras.contains("targetNames")) {
    const json& tn = extras["targetNames"];
    if (tn.is_array()) {
      for (const json& e : tn) names.push_back(e.is_string() ? e.get<std::string>() : "");
    }
    extras.erase("targetNames");
    if (extras.empty()) extras = json();
  }
  dst.extras_json = extras.is_null() ? std::string() : extras.dump();
  for (size_t t = 0; t < p.targets.size(); ++t) {
    MorphTarget target;
    target.name = t < names.size() && !names[t].empty() ? names[t] : "target" + std::to_string(t);
    for (const auto& [key, acc] : p.targets[t]) {
      const std::string what = "mesh '" + mn + "' morph target " + std::to_string(t) + " " + key;
      if (key == "POSITION") {
        FIG_ASSIGN_OR_RETURN(target.position_deltas, readVec3(m, acc, what, n));
      } else if (key == "NORMAL") {
        FIG_ASSIGN_OR_RETURN(target.normal_deltas, readVec3(m, acc, what, n));
      } else {
        warnings.push_back(what + " is ignored");
      }
    }
    if (target.position_deltas.empty()) target.position_deltas.assign(n, glm::vec3(0.0f));
    dst.targets.push_back(std::move(target));
  }
  if (!src.weights.empty()) {
    if (src.weights.size() != p.targets.size()) {
      return Status::parseError("mesh '" + mn + "' has " + std::to_string(src.weights.size()) +
                                " default weights for " + std::to_string(p.targets.size()) +
                                " morph targets");
    }
    for (double w : src.weights) dst.default_weights.push_back(static_cast<float>(w));
  }
  return mesh.validate().withContext("mesh '" + mn + "'");
}

std::string detectMime(const std::vector<unsigned char>& bytes) {
  if (bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' &&
      bytes[3] == 'G') {
    return "image/png";
  }
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    return "image/jpeg";
  }
  return {};
}

// Keeps images encoded (the renderer decodes them), so no image codec runs on untrusted input here.
bool keepEncodedImage(tg::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + std::max(size, 0));
  image->width = -1;
  image->height = -1;
  image->as_is = true;
  return true;
}

Result<Document> convert(const tg::Model& m) {
  Document doc;
  doc.generator = m.asset.generator;
  std::string extras = dumpExtras(m.asset.extras);
  if (extras.empty() && !m.scenes.empty()) {
    const int s = m.defaultScene >= 0 && m.defaultScene < static_cast<int>(m.scenes.size())
                      ? m.defaultScene
                      : 0;
    extras = dumpExtras(m.scenes[static_cast<size_t>(s)].extras);
  }
  doc.extras_json = extras;
  if (!m.extensionsRequired.empty()) {
    return Status::unsupported("extension " + m.extensionsRequired[0] +
                               " is required by the file but not supported");
  }

  for (size_t i = 0; i < m.images.size(); ++i) {
    const tg::Image& src = m.images[i];
    Image img;
    img.name = src.name;
    if (src.bufferView >= 0) {
      if (src.bufferView >= static_cast<int>(m.bufferViews.size())) {
        return Status::parseError("image " + std::to_string(i) + " bufferView out of range");
      }
      const tg::BufferView& bv = m.bufferViews[static_cast<size_t>(src.bufferView)];
      if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m.buffers.size())) {
        return Status::parseError("image " + std::to_string(i) + " buffer out of range");
      }
      const auto& buf = m.buffers[static_cast<size_t>(bv.buffer)].data;
      if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset) {
        return Status::parseError("image " + std::to_string(i) + " bufferView exceeds its buffer");
      }
      img.encoded.assign(buf.begin() + static_cast<std::ptrdiff_t>(bv.byteOffset),
                         buf.begin() + static_cast<std::ptrdiff_t>(bv.byteOffset + bv.byteLength));
    } else {
      img.encoded = src.image;
    }
    img.mime_type = detectMime(img.encoded);
    if (img.mime_type.empty()) {
      return Status::unsupported("image " + std::to_string(i) + " ('" + src.name +
                                 "') is neither PNG nor JPEG");
    }
    doc.images.push_back(std::move(img));
  }

  for (size_t i = 0; i < m.materials.size(); ++i) {
    const tg::Material& src = m.materials[i];
    Material mat;
    mat.name = src.name;
    const auto& pbr = src.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4) {
      mat.base_color = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1],
                                 pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
    }
    mat.metallic = static_cast<float>(pbr.metallicFactor);
    mat.roughness = static_cast<float>(pbr.roughnessFactor);
    mat.double_sided = src.doubleSided;
    const std::string mname = "material " + std::to_string(i) + " ('" + src.name + "')";
    if (pbr.baseColorTexture.index >= 0) {
      const int t = pbr.baseColorTexture.index;
      if (t >= static_cast<int>(m.textures.size())) {
        return Status::parseError(mname + " baseColorTexture = " + std::to_string(t) +
                                  ": out of range");
      }
      const int source = m.textures[static_cast<size_t>(t)].source;
      if (source < 0 || source >= static_cast<int>(doc.images.size())) {
        return Status::parseError(mname + " texture " + std::to_string(t) + " source = " +
                                  std::to_string(source) + ": out of range");
      }
      if (pbr.baseColorTexture.texCoord != 0) {
        return Status::unsupported(mname + " uses TEXCOORD_" +
                                   std::to_string(pbr.baseColorTexture.texCoord) +
                                   ": only TEXCOORD_0 is supported");
      }
      mat.base_color_image = source;
    }
    if (src.normalTexture.index >= 0) doc.warnings.push_back(mname + " normal texture is ignored");
    if (src.occlusionTexture.index >= 0) doc.warnings.push_back(mname + " occlusion texture is ignored");
    if (src.emissiveTexture.index >= 0) doc.warnings.push_back(mname + " emissive texture is ignored");
    if (pbr.metallicRoughnessTexture.index >= 0) {
      doc.warnings.push_back(mname + " metallic-roughness texture is ignored");
    }
    json ex = toJson(src.extras);
    if (ex.is_object() && ex.contains("figurine_shading")) {
      const json& s = ex["figurine_shading"];
      const std::string v = s.is_string() ? s.get<std::string>() : "";
      if (v == "skin") {
        mat.shading = Shading::kSkin;
      } else if (v == "fabric") {
        mat.shading = Shading::kFabric;
      } else if (v != "default") {
        return Status::parseError(mname + " extras.figurine_shading = " + s.dump() +
                                  ": must be \"default\", \"skin\" or \"fabric\"");
      }
    }
    doc.materials.push_back(std::move(mat));
  }

  // A glTF mesh with several primitives becomes one MeshData per primitive ("name", "name#1",
  // ...); nodes using it get a child node per extra primitive (see the header).
  std::vector<std::vector<int>> mesh_prims(m.meshes.size());
  for (size_t i = 0; i < m.meshes.size(); ++i) {
    const std::string base = m.meshes[i].name;
    if (m.meshes[i].primitives.empty()) {
      return Status::parseError("mesh " + std::to_string(i) + " ('" + base + "') has no primitives");
    }
    for (size_t k = 0; k < m.meshes[i].primitives.size(); ++k) {
      MeshData md;
      md.name = (base.empty() ? "#" + std::to_string(i) : base) + (k ? "#" + std::to_string(k) : "");
      FIG_RETURN_IF_ERROR(readPrimitive(m, m.meshes[i], k, md, doc.warnings));
      md.name = k ? base + "#" + std::to_string(k) : base;
      mesh_prims[i].push_back(static_cast<int>(doc.meshes.size()));
      doc.meshes.push_back(std::move(md));
    }
    if (m.meshes[i].primitives.size() > 1) {
      doc.warnings.push_back("mesh '" + base + "' has " + std::to_string(m.meshes[i].primitives.size()) +
                             " primitives: split into one mesh per primitive, drawn by child nodes");
    }
  }

  const int node_count = static_cast<int>(m.nodes.size());
  doc.nodes.resize(m.nodes.size());
  for (int i = 0; i < node_count; ++i) {
    const tg::Node& src = m.nodes[static_cast<size_t>(i)];
    Node& n = doc.nodes[static_cast<size_t>(i)];
    const std::string nn = "node " + std::to_string(i) + " ('" + src.name + "')";
    n.name = src.name;
    if (src.mesh >= static_cast<int>(m.meshes.size()) || src.mesh < -1) {
      return Status::parseError(nn + " mesh = " + std::to_string(src.mesh) + ": out of range");
    }
    if (src.skin >= static_cast<int>(m.skins.size()) || src.skin < -1) {
      return Status::parseError(nn + " skin = " + std::to_string(src.skin) + ": out of range");
    }
    n.mesh = src.mesh >= 0 ? mesh_prims[static_cast<size_t>(src.mesh)][0] : -1;
    n.skin = src.skin;
    if (src.matrix.size() == 16) {
      glm::mat4 mat;
      for (int k = 0; k < 16; ++k) glm::value_ptr(mat)[k] = static_cast<float>(src.matrix[static_cast<size_t>(k)]);
      // TRS decomposition of an affine matrix without shear (glTF 2.0 §3.5.3 requires matrices
      // to be decomposable to TRS): columns' lengths are the scales.
      n.translation = glm::vec3(mat[3]);
      glm::vec3 s(glm::length(glm::vec3(mat[0])), glm::length(glm::vec3(mat[1])),
                  glm::length(glm::vec3(mat[2])));
      if (glm::determinant(glm::mat3(mat)) < 0) s.x = -s.x;
      if (!(s.x != 0 && s.y != 0 && s.z != 0) || !std::isfinite(s.x + s.y + s.z)) {
        return Status::parseError(nn + " matrix is singular or not finite");
      }
      const glm::mat3 r(glm::vec3(mat[0]) / s.x, glm::vec3(mat[1]) / s.y, glm::vec3(mat[2]) / s.z);
      n.rotation = glm::normalize(glm::quat_cast(r));
      n.scale = s;
    } else {
      if (src.translation.size() == 3) {
        n.translation = glm::vec3(src.translation[0], src.translation[1], src.translation[2]);
      }
      if (src.rotation.size() == 4) {
        n.rotation = glm::quat(static_cast<float>(src.rotation[3]), static_cast<float>(src.rotation[0]),
                               static_cast<float>(src.rotation[1]), static_cast<float>(src.rotation[2]));
      }
      if (src.scale.size() == 3) n.scale = glm::vec3(src.scale[0], src.scale[1], src.scale[2]);
    }
    const float check = n.translation.x + n.translation.y + n.translation.z + n.rotation.w +
                        n.rotation.x + n.rotation.y + n.rotation.z + n.scale.x + n.scale.y + n.scale.z;
    if (!std::isfinite(check)) return Status::parseError(nn + " transform is not finite");
    for (int c : src.children) {
      if (c < 0 || c >= node_count) {
        return Status::parseError(nn + " child " + std::to_string(c) + ": out of range");
      }
      if (c == i || doc.nodes[static_cast<size_t>(c)].parent >= 0) {
        return Status::parseError(nn + " child " + std::to_string(c) +
                                  ": a node may have only one parent and never itself");
      }
      doc.nodes[static_cast<size_t>(c)].parent = i;
      n.children.push_back(c);
    }
  }
  // Reject cycles: walking up from any node must end at a root within node_count steps.
  for (int i = 0; i < node_count; ++i) {
    int p = i, steps = 0;
    while (p >= 0 && steps <= node_count) {
      p = doc.nodes[static_cast<size_t>(p)].parent;
      ++steps;
    }
    if (p >= 0) return Status::parseError("node " + std::to_string(i) + " is part of a cycle");
  }
  if (!m.scenes.empty()) {
    const int s = m.defaultScene >= 0 && m.defaultScene < static_cast<int>(m.scenes.size())
                      ? m.defaultScene
                      : 0;
    for (int r : m.scenes[static_cast<size_t>(s)].nodes) {
      if (r < 0 || r >= node_count || doc.nodes[static_cast<size_t>(r)].parent >= 0) {
        return Status::parseError("scene " + std::to_string(s) + " root node " +
                                  std::to_string(r) + ": out of range or not a root");
      }
      doc.scene_roots.push_back(r);
    }
    if (m.scenes.size() > 1) {
      doc.warnings.push_back("the file has " + std::to_string(m.scenes.size()) +
                             " scenes: only scene " + std::to_string(s) + " is used");
    }
  } else {
    for (int i = 0; i < node_count; ++i) {
      if (doc.nodes[static_cast<size_t>(i)].parent < 0) doc.scene_roots.push_back(i);
    }
  }

  // Extra primitives: identity child nodes with the same skin (a skinned mesh ignores its node's
  // transform anyway; an unskinned one inherits the parent's).
  for (int i = 0; i < node_count; ++i) {
    const int src_mesh = m.nodes[static_cast<size_t>(i)].mesh;
    if (src_mesh < 0) continue;
    const std::vector<int>& prims = mesh_prims[static_cast<size_t>(src_mesh)];
    for (size_t k = 1; k < prims.size(); ++k) {
      Node child;
      child.name = doc.nodes[static_cast<size_t>(i)].name + "#" + std::to_string(k);
      child.parent = i;
      child.mesh = prims[k];
      child.skin = doc.nodes[static_cast<size_t>(i)].skin;
      doc.nodes.push_back(child);
      doc.nodes[static_cast<size_t>(i)].children.push_back(static_cast<int>(doc.nodes.size()) - 1);
    }
  }

  for (size_t i = 0; i < m.skins.size(); ++i) {
    const tg::Skin& src = m.skins[i];
    Skin skin;
    skin.name = src.name;
    const std::string sn = "skin " + std::to_string(i) + " ('" + src.name + "')";
    for (int j : src.joints) {
      if (j < 0 || j >= node_count) {
        return Status::parseError(sn + " joint " + std::to_string(j) + ": out of range");
      }
      skin.joints.push_back(j);
    }
    if (src.skeleton < -1 || src.skeleton >= node_count) {
      return Status::parseError(sn + " skeleton = " + std::to_string(src.skeleton) +
                                ": out of range");
    }
    skin.skeleton = src.skeleton;
    if (src.inverseBindMatrices >= 0) {
      FIG_ASSIGN_OR_RETURN(AccessorData d,
                           readAccessor(m, src.inverseBindMatrices, sn + " inverseBindMatrices"));
      if (d.comps != 16 || d.count != skin.joints.size()) {
        return Status::parseError(sn + " inverseBindMatrices must be MAT4 with one per joint (" +
                                  std::to_string(skin.joints.size()) + ")");
      }
      for (size_t k = 0; k < d.count; ++k) {
        glm::mat4 mat;
        for (int c = 0; c < 16; ++c) {
          glm::value_ptr(mat)[c] = static_cast<float>(d.values[16 * k + static_cast<size_t>(c)]);
        }
        skin.inverse_bind.push_back(mat);
      }
    } else {
      skin.inverse_bind.assign(skin.joints.size(), glm::mat4(1.0f));
    }
    doc.skins.push_back(std::move(skin));
  }
  // Every skinned vertex must refer to a joint of the skin its node uses.
  for (const Node& n : doc.nodes) {
    if (n.mesh < 0) continue;
    const Mesh& mesh = doc.meshes[static_cast<size_t>(n.mesh)].mesh;
    if (mesh.joints.empty()) continue;
    if (n.skin < 0) {
      doc.warnings.push_back("node '" + n.name + "' has a skinned mesh but no skin: drawn unskinned");
      continue;
    }
    const size_t jc = doc.skins[static_cast<size_t>(n.skin)].joints.size();
    for (size_t v = 0; v < mesh.joints.size(); ++v) {
      for (int k = 0; k < 4; ++k) {
        if (mesh.weights[v][k] > 0 && mesh.joints[v][k] >= jc) {
          return Status::parseError("mesh '" + doc.meshes[static_cast<size_t>(n.mesh)].name +
                                    "' vertex " + std::to_string(v) + " joint " +
                                    std::to_string(mesh.joints[v][k]) + " is not below the joint count " +
                                    std::to_string(jc) + " of its skin");
        }
      }
    }
  }

  for (size_t i = 0; i < m.animations.size(); ++i) {
    const tg::Animation& src = m.animations[i];
    Animation anim;
    anim.name = src.name;
    const std::string an = "animation " + std::to_string(i) + " ('" + src.name + "')";
    for (size_t c = 0; c < src.channels.size(); ++c) {
      const tg::AnimationChannel& ch = src.channels[c];
      const std::string cn = an + " channel " + std::to_string(c);
      AnimChannel out;
      if (ch.target_node < 0 || ch.target_node >= node_count) {
        return Status::parseError(cn + " target node " + std::to_string(ch.target_node) +
                                  ": out of range");
      }
      out.node = ch.target_node;
      int comps = 0;
      if (ch.target_path == "translation") {
        out.path = AnimPath::kTranslation;
        comps = 3;
      } else if (ch.target_path == "rotation") {
        out.path = AnimPath::kRotation;
        comps = 4;
      } else if (ch.target_path == "scale") {
        out.path = AnimPath::kScale;
        comps = 3;
      } else if (ch.target_path == "weights") {
        out.path = AnimPath::kWeights;
        const int mi = doc.nodes[static_cast<size_t>(out.node)].mesh;
        if (mi < 0) return Status::parseError(cn + " animates weights of a node without mesh");
        comps = static_cast<int>(doc.meshes[static_cast<size_t>(mi)].targets.size());
      } else {
        return Status::unsupported(cn + " path '" + ch.target_path + "' is not supported");
      }
      if (ch.sampler < 0 || ch.sampler >= static_cast<int>(src.samplers.size())) {
        return Status::parseError(cn + " sampler " + std::to_string(ch.sampler) + ": out of range");
      }
      const tg::AnimationSampler& s = src.samplers[static_cast<size_t>(ch.sampler)];
      if (s.interpolation == "STEP") {
        out.interpolation = AnimInterpolation::kStep;
      } else if (s.interpolation == "CUBICSPLINE") {
        out.interpolation = AnimInterpolation::kCubicSpline;
      } else if (s.interpolation == "LINEAR" || s.interpolation.empty()) {
        out.interpolation = AnimInterpolation::kLinear;
      } else {
        return Status::parseError(cn + " interpolation '" + s.interpolation + "' is not glTF");
      }
      FIG_ASSIGN_OR_RETURN(AccessorData in, readAccessor(m, s.input, cn + " input"));
      FIG_ASSIGN_OR_RETURN(AccessorData val, readAccessor(m, s.output, cn + " output"));
      if (in.comps != 1) return Status::parseError(cn + " input must be SCALAR");
      for (size_t k = 0; k < in.count; ++k) {
        out.times_s.push_back(static_cast<float>(in.values[k]));
        if (k > 0 && !(out.times_s[k] > out.times_s[k - 1])) {
          return Status::parseError(cn + " key times must increase strictly (key " +
                                    std::to_string(k) + ")");
        }
      }
      const size_t per_key = static_cast<size_t>(comps) *
                             (out.interpolation == AnimInterpolation::kCubicSpline ? 3 : 1);
      if (val.values.size() != per_key * in.count) {
        return Status::parseError(cn + " output has " + std::to_string(val.values.size()) +
                                  " values: expected " + std::to_string(per_key * in.count));
      }
      for (double v : val.values) out.values.push_back(static_cast<float>(v));
      anim.channels.push_back(std::move(out));
    }
    doc.animations.push_back(std::move(anim));
  }
  return doc;
}

bool isBinary(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
}

// ---------------------------------------------------------------------------------------------
// Saving.

/// Builds one binary buffer with 4-byte aligned views (glTF 2.0 §3.6.2.4 alignment rules).
class BufferBuilder {
 public:
  explicit BufferBuilder(tg::Model& m) : m_model(m) {}

  int addView(const void* data, size_t bytes, int target, int stride = 0) {
    while (m_data.size() % 4) m_data.push_back(0);
    tg::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = m_data.size();
    bv.byteLength = bytes;
    bv.byteStride = static_cast<size_t>(stride);
    bv.target = target;
    const auto* p = static_cast<const std::uint8_t*>(data);
    m_data.insert(m_data.end(), p, p + bytes);
    m_model.bufferViews.push_back(bv);
    return static_cast<int>(m_model.bufferViews.size()) - 1;
  }

  int addAccessor(const void* data, size_t count, int component_type, int type, int target,
                  bool normalized = false, std::vector<double> min = {},
                  std::vector<double> max = {}) {
    const size_t bytes = count * static_cast<size_t>(componentSize(component_type)) *
                         static_cast<size_t>(componentCount(type));
    tg::Accessor a;
    a.bufferView = addView(data, bytes, target);
    a.byteOffset = 0;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.normalized = normalized;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    m_model.accessors.push_back(a);
    return static_cast<int>(m_model.accessors.size()) - 1;
  }

  int addVec3(const std::vector<glm::vec3>& v, bool with_bounds) {
    std::vector<double> lo, hi;
    if (with_bounds && !v.empty()) {
      glm::vec3 a = v[0], b = v[0];
      for (const glm::vec3& p : v) {
        a = glm::min(a, p);
        b = glm::max(b, p);
      }
      lo = {a.x, a.y, a.z};
      hi = {b.x, b.y, b.z};
    }
    return addAccessor(v.data(), v.size(), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                       kTargetArrayBuffer, false, lo, hi);
  }

  void finish() {
    while (m_data.size() % 4) m_data.push_back(0);
    tg::Buffer b;
    b.data = std::move(m_data);
    m_model.buffers.push_back(std::move(b));
  }

 private:
  tg::Model& m_model;
  std::vector<unsigned char> m_data;
};

Status validateForSave(const Document& doc) {
  const int nn = static_cast<int>(doc.nodes.size());
  for (size_t i = 0; i < doc.nodes.size(); ++i) {
    const Node& n = doc.nodes[i];
    const std::string name = "node " + std::to_string(i) + " ('" + n.name + "')";
    if (n.mesh < -1 || n.mesh >= static_cast<int>(doc.meshes.size())) {
      return Status::invalidArgument(name + " mesh = " + std::to_string(n.mesh) + ": out of range");
    }
    if (n.skin < -1 || n.skin >= static_cast<int>(doc.skins.size())) {
      return Status::invalidArgument(name + " skin = " + std::to_string(n.skin) + ": out of range");
    }
    for (int c : n.children) {
      if (c < 0 || c >= nn || c == static_cast<int>(i)) {
        return Status::invalidArgument(name + " child " + std::to_string(c) + ": out of range");
      }
    }
    const float check = n.translation.x + n.translation.y + n.translation.z + n.rotation.w +
                        n.rotation.x + n.rotation.y + n.rotation.z + n.scale.x + n.scale.y + n.scale.z;
    if (!std::isfinite(check)) return Status::invalidArgument(name + " transform is not finite");
  }
  for (int r : doc.scene_roots) {
    if (r < 0 || r >= nn) {
      return Status::invalidArgument("scene root " + std::to_string(r) + ": out of range");
    }
  }
  for (size_t i = 0; i < doc.meshes.size(); ++i) {
    const MeshData& md = doc.meshes[i];
    const std::string name = "mesh " + std::to_string(i) + " ('" + md.name + "')";
    FIG_RETURN_IF_ERROR(md.mesh.validate().withContext(name));
    if (md.mesh.positions.empty()) return Status::invalidArgument(name + " has no vertices");
    if (md.material < -1 || md.material >= static_cast<int>(doc.materials.size())) {
      return Status::invalidArgument(name + " material = " + std::to_string(md.material) +
                                     ": out of range");
    }
    for (const MorphTarget& t : md.targets) {
      if (t.position_deltas.size() != md.mesh.positions.size() ||
          (!t.normal_deltas.empty() && t.normal_deltas.size() != md.mesh.positions.size())) {
        return Status::invalidArgument(name + " morph target '" + t.name +
                                       "' must have one delta per vertex (" +
                                       std::to_string(md.mesh.positions.size()) + ")");
      }
    }
    if (!md.default_weights.empty() && md.default_weights.size() != md.targets.size()) {
      return Status::invalidArgument(name + " has " + std::to_string(md.default_weights.size()) +
                                     " default weights for " + std::to_string(md.targets.size()) +
                                     " targets");
    }
  }
  for (size_t i = 0; i < doc.materials.size(); ++i) {
    const int img = doc.materials[i].base_color_image;
    if (img < -1 || img >= static_cast<int>(doc.images.size())) {
      return Status::invalidArgument("material " + std::to_string(i) + " base_color_image = " +
                                     std::to_string(img) + ": out of range");
    }
  }
  for (size_t i = 0; i < doc.images.size(); ++i) {
    if (doc.images[i].mime_type != "image/png" && doc.images[i].mime_type != "image/jpeg") {
      return Status::invalidArgument("image " + std::to_string(i) + " mime_type = '" +
                                     doc.images[i].mime_type + "': must be image/png or image/jpeg");
    }
  }
  for (size_t i = 0; i < doc.skins.size(); ++i) {
    const Skin& s = doc.skins[i];
    for (int j : s.joints) {
      if (j < 0 || j >= nn) {
        return Status::invalidArgument("skin " + std::to_string(i) + " joint " +
                                       std::to_string(j) + ": out of range");
      }
    }
    if (!s.inverse_bind.empty() && s.inverse_bind.size() != s.joints.size()) {
      return Status::invalidArgument("skin " + std::to_string(i) + " has " +
                                     std::to_string(s.inverse_bind.size()) +
                                     " inverse bind matrices for " + std::to_string(s.joints.size()) +
                                     " joints");
    }
  }
  for (size_t i = 0; i < doc.animations.size(); ++i) {
    for (size_t c = 0; c < doc.animations[i].channels.size(); ++c) {
      const AnimChannel& ch = doc.animations[i].channels[c];
      const std::string name =
          "animation " + std::to_string(i) + " channel " + std::to_string(c);
      if (ch.node < 0 || ch.node >= nn) {
        return Status::invalidArgument(name + " node " + std::to_string(ch.node) + ": out of range");
      }
      size_t comps = ch.path == AnimPath::kRotation ? 4 : 3;
      if (ch.path == AnimPath::kWeights) {
        const int mi = doc.nodes[static_cast<size_t>(ch.node)].mesh;
        if (mi < 0) return Status::invalidArgument(name + " animates weights of a node without mesh");
        comps = doc.meshes[static_cast<size_t>(mi)].targets.size();
      }
      const size_t per = comps * (ch.interpolation == AnimInterpolation::kCubicSpline ? 3 : 1);
      if (ch.times_s.empty() || ch.values.size() != per * ch.times_s.size()) {
        return Status::invalidArgument(name + " has " + std::to_string(ch.values.size()) +
                                       " values for " + std::to_string(ch.times_s.size()) +
                                       " keys: expected " + std::to_string(per) + " per key");
      }
      for (size_t k = 1; k < ch.times_s.size(); ++k) {
        if (!(ch.times_s[k] > ch.times_s[k - 1])) {
          return Status::invalidArgument(name + " key times must increase strictly");
        }
      }
    }
  }
  return Status::ok();
}

Result<tg::Model> toModel(const Document& doc) {
  FIG_RETURN_IF_ERROR(validateForSave(doc));
  tg::Model m;
  m.asset.version = "2.0";
  m.asset.generator = doc.generator.empty() ? "figurine" : doc.generator;
  FIG_ASSIGN_OR_RETURN(json doc_extras, parseExtras(doc.extras_json, "document"));
  if (!doc_extras.is_null()) m.asset.extras = toValue(doc_extras);
  BufferBuilder bb(m);

  for (const Image& img : doc.images) {
    tg::Image out;
    out.name = img.name;
    out.mimeType = img.mime_type;
    out.bufferView = bb.addView(img.encoded.data(), img.encoded.size(), 0);
    m.images.push_back(std::move(out));
  }
  bool need_sampler = false;
  for (const Material& mat : doc.materials) {
    tg::Material out;
    out.name = mat.name;
    out.pbrMetallicRoughness.baseColorFactor = {mat.base_color.r, mat.base_color.g,
                                                mat.base_color.b, mat.base_color.a};
    out.pbrMetallicRoughness.metallicFactor = mat.metallic;
    out.pbrMetallicRoughness.roughnessFactor = mat.roughness;
    out.doubleSided = mat.double_sided;
    if (mat.base_color.a < 1.0f) out.alphaMode = "BLEND";
    if (mat.base_color_image >= 0) {
      tg::Texture tex;
      tex.source = mat.base_color_image;
      tex.sampler = 0;
      need_sampler = true;
      m.textures.push_back(tex);
      out.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(m.textures.size()) - 1;
    }
    if (mat.shading != Shading::kDefault) {
      tg::Value::Object o;
      o["figurine_shading"] = tg::Value(std::string(mat.shading == Shading::kSkin ? "skin" : "fabric"));
      out.extras = tg::Value(std::move(o));
    }
    m.materials.push_back(std::move(out));
  }
  if (need_sampler) {
    tg::Sampler s;
    s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    s.wrapS = TINYGLTF_TEXTURE_WRAP_REPEAT;
    s.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
    m.samplers.push_back(s);
  }

  for (const MeshData& md : doc.meshes) {
    const Mesh& mesh = md.mesh;
    tg::Mesh out;
    out.name = md.name;
    tg::Primitive p;
    p.mode = kModeTriangles;
    p.material = md.material;
    p.attributes["POSITION"] = bb.addVec3(mesh.positions, true);
    if (!mesh.normals.empty()) p.attributes["NORMAL"] = bb.addVec3(mesh.normals, false);
    if (!mesh.uvs.empty()) {
      p.attributes["TEXCOORD_0"] =
          bb.addAccessor(mesh.uvs.data(), mesh.uvs.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                         TINYGLTF_TYPE_VEC2, kTargetArrayBuffer);
    }
    if (!mesh.colors.empty()) {
      p.attributes["COLOR_0"] =
          bb.addAccessor(mesh.colors.data(), mesh.colors.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                         TINYGLTF_TYPE_VEC4, kTargetArrayBuffer);
    }
    if (!mesh.joints.empty()) {
      p.attributes["JOINTS_0"] = bb.addAccessor(mesh.joints.data(), mesh.joints.size(),
                                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                TINYGLTF_TYPE_VEC4, kTargetArrayBuffer);
      p.attributes["WEIGHTS_0"] =
          bb.addAccessor(mesh.weights.data(), mesh.weights.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                         TINYGLTF_TYPE_VEC4, kTargetArrayBuffer);
    }
    if (!mesh.indices.empty()) {
      p.indices = bb.addAccessor(mesh.indices.data(), mesh.indices.size(),
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                 kTargetElementArrayBuffer);
    }
    for (const MorphTarget& t : md.targets) {
      std::map<std::string, int> target;
      target["POSITION"] = bb.addVec3(t.position_deltas, true);
      if (!t.normal_deltas.empty()) target["NORMAL"] = bb.addVec3(t.normal_deltas, false);
      p.targets.push_back(std::move(target));
    }
    out.primitives.push_back(std::move(p));
    for (float w : md.default_weights) out.weights.push_back(w);
    FIG_ASSIGN_OR_RETURN(json extras, parseExtras(md.extras_json, "mesh '" + md.name + "'"));
    if (!md.targets.empty()) {
      if (extras.is_null()) extras = json::object();
      if (!extras.is_object()) {
        return Status::invalidArgument("mesh '" + md.name +
                                       "' extras_json must be a JSON object when it has morph "
                                       "targets (their names go into extras.targetNames)");
      }
      json names = json::array();
      for (const MorphTarget& t : md.targets) names.push_back(t.name);
      extras["targetNames"] = names;
    }
    if (!extras.is_null()) out.extras = toValue(extras);
    m.meshes.push_back(std::move(out));
  }

  for (const Node& n : doc.nodes) {
    tg::Node out;
    out.name = n.name;
    out.mesh = n.mesh;
    out.skin = n.skin;
    out.children = n.children;
    // Children are the union of `children` and of nodes naming this one as `parent`.
    for (size_t c = 0; c < doc.nodes.size(); ++c) {
      if (doc.nodes[c].parent == static_cast<int>(m.nodes.size()) &&
          std::find(out.children.begin(), out.children.end(), static_cast<int>(c)) ==
              out.children.end()) {
        out.children.push_back(static_cast<int>(c));
      }
    }
    if (n.translation != glm::vec3(0.0f)) {
      out.translation = {n.translation.x, n.translation.y, n.translation.z};
    }
    if (n.rotation != glm::quat(1.0f, 0.0f, 0.0f, 0.0f)) {
      const glm::quat q = glm::normalize(n.rotation);
      out.rotation = {q.x, q.y, q.z, q.w};
    }
    if (n.scale != glm::vec3(1.0f)) out.scale = {n.scale.x, n.scale.y, n.scale.z};
    m.nodes.push_back(std::move(out));
  }

  for (const Skin& s : doc.skins) {
    tg::Skin out;
    out.name = s.name;
    out.joints = s.joints;
    out.skeleton = s.skeleton;
    std::vector<glm::mat4> ibm = s.inverse_bind;
    if (ibm.empty()) ibm.assign(s.joints.size(), glm::mat4(1.0f));
    if (!ibm.empty()) {
      out.inverseBindMatrices = bb.addAccessor(ibm.data(), ibm.size(),
                                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 0);
    }
    m.skins.push_back(std::move(out));
  }

  for (const Animation& a : doc.animations) {
    tg::Animation out;
    out.name = a.name;
    for (const AnimChannel& ch : a.channels) {
      tg::AnimationSampler s;
      const auto [lo, hi] = std::minmax_element(ch.times_s.begin(), ch.times_s.end());
      s.input = bb.addAccessor(ch.times_s.data(), ch.times_s.size(), TINYGLTF_COMPONENT_TYPE_FLOAT,
                               TINYGLTF_TYPE_SCALAR, 0, false, {*lo}, {*hi});
      const int type = ch.path == AnimPath::kRotation  ? TINYGLTF_TYPE_VEC4
                       : ch.path == AnimPath::kWeights ? TINYGLTF_TYPE_SCALAR
                                                       : TINYGLTF_TYPE_VEC3;
      const size_t per = static_cast<size_t>(componentCount(type));
      s.output = bb.addAccessor(ch.values.data(), ch.values.size() / per,
                                TINYGLTF_COMPONENT_TYPE_FLOAT, type, 0);
      s.interpolation = ch.interpolation == AnimInterpolation::kStep          ? "STEP"
                        : ch.interpolation == AnimInterpolation::kCubicSpline ? "CUBICSPLINE"
                                                                              : "LINEAR";
      out.samplers.push_back(s);
      tg::AnimationChannel c;
      c.sampler = static_cast<int>(out.samplers.size()) - 1;
      c.target_node = ch.node;
      c.target_path = ch.path == AnimPath::kTranslation ? "translation"
                      : ch.path == AnimPath::kRotation  ? "rotation"
                      : ch.path == AnimPath::kScale     ? "scale"
                                                        : "weights";
      out.channels.push_back(c);
    }
    m.animations.push_back(std::move(out));
  }
  bb.finish();
  if (m.buffers[0].data.empty()) m.buffers.clear();

  tg::Scene scene;
  scene.name = "scene";
  if (!doc.scene_roots.empty()) {
    scene.nodes = doc.scene_roots;
  } else {
    std::vector<bool> is_child(doc.nodes.size(), false);
    for (const tg::Node& n : m.nodes) {
      for (int c : n.children) is_child[static_cast<size_t>(c)] = true;
    }
    for (size_t i = 0; i < doc.nodes.size(); ++i) {
      if (!is_child[i]) scene.nodes.push_back(static_cast<int>(i));
    }
  }
  m.scenes.push_back(std::move(scene));
  m.defaultScene = 0;
  return m;
}

}  // namespace

Result<Document> loadFromMemory(const std::vector<std::uint8_t>& bytes,
                                const std::filesystem::path& base_dir) {
  if (bytes.empty()) return Status::parseError("empty file: not glTF");
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
    return Status::unsupported("file larger than 4 GiB");
  }
  tg::TinyGLTF loader;
  loader.SetImageLoader(keepEncodedImage, nullptr);
  tg::Model model;
  std::string err, warn;
  bool ok = false;
  const bool binary = isBinary(bytes);
  // tinygltf throws (e.g. std::out_of_range from vector::at) on some malformed files instead of
  // reporting an error (found by tests/core/gltf_json_fuzz_test.cpp): turn that into a parse error.
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), base_dir.string());
    } else {
      // A JSON glTF must start with '{' (after optional whitespace / BOM); anything else is not glTF.
      size_t i = 0;
      if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
      while (i < bytes.size() && std::isspace(bytes[i])) ++i;
      if (i >= bytes.size() || bytes[i] != '{') {
        return Status::parseError("not glTF: neither a binary .glb (magic 'glTF') nor JSON text");
      }
      ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                      static_cast<unsigned int>(bytes.size()), base_dir.string());
    }
  } catch (const std::exception& e) {
    return Status::parseError(std::string(binary ? "invalid .glb: " : "invalid glTF: ") +
                              "malformed content (" + e.what() + ")");
  }
  if (!ok) {
    std::string msg = err.empty() ? warn : err;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    return Status::parseError(std::string(binary ? "invalid .glb: " : "invalid glTF: ") +
                              (msg.empty() ? "tinygltf rejected the file" : msg));
  }
  Result<Document> doc = convert(model);
  if (doc && !warn.empty()) {
    std::istringstream lines(warn);
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty()) doc->warnings.push_back(line);
    }
  }
  return doc;
}

Result<Document> load(const std::filesystem::path& path) {
  FIG_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, readFileBytes(path));
  auto doc = loadFromMemory(bytes, path.parent_path());
  if (!doc) return doc.status().withContext(path.string());
  return doc;
}

Status save(const Document& doc, const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".glb" && ext != ".gltf") {
    return Status::invalidArgument(path.string() + ": extension '" + ext +
                                   "' must be .glb or .gltf");
  }
  auto model = toModel(doc);
  if (!model) return model.status().withContext(path.string());
  tg::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&*model, out, /*prettyPrint=*/ext == ".gltf",
                                     /*writeBinary=*/ext == ".glb")) {
    return Status::ioError(path.string() + ": tinygltf failed to serialise the document");
  }
  return writeFileAtomic(path, out.str());
}

glm::mat4 localMatrix(const Node& n) {
  // glTF 2.0 §3.5.3: M = T * R * S.
  return glm::translate(glm::mat4(1.0f), n.translation) * glm::mat4_cast(n.rotation) *
         glm::scale(glm::mat4(1.0f), n.scale);
}

glm::mat4 worldMatrix(const Document& doc, int node) {
  glm::mat4 m(1.0f);
  int steps = 0;
  const int count = static_cast<int>(doc.nodes.size());
  while (node >= 0 && node < count && steps++ <= count) {
    const Node& n = doc.nodes[static_cast<size_t>(node)];
    m = localMatrix(n) * m;
    node = n.parent;
  }
  return m;
}

}  // namespace figurine::core::gltf
