// A small glTF 2.0 document model (what Figurine reads and writes) and its .glb/.gltf I/O.
// The model is plain data: meshes with one triangle primitive each (load() splits a glTF mesh with
// k primitives into meshes "name", "name#1", ... and gives every node using it k - 1 child nodes
// "node#1", ... with identity transforms and the same skin), morph targets, materials with
// an optional base-colour texture, a node hierarchy, skins and animations. Extension data lives in
// `extras_json` strings (JSON text) so that this header pulls in no JSON library.
// Anything in a file that the model cannot represent is reported by load(), never dropped silently.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include "core/mesh.hpp"
#include "core/status.hpp"

namespace figurine::core::gltf {

/// One morph target of a mesh: per-vertex deltas (normals optional).
struct MorphTarget {
  std::string name;
  std::vector<glm::vec3> position_deltas;  ///< metres, one per vertex
  std::vector<glm::vec3> normal_deltas;    ///< empty or one per vertex
};

/// A named triangle mesh (a single glTF primitive) with optional morph targets.
struct MeshData {
  std::string name;
  Mesh mesh;
  int material = -1;                    ///< index into Document::materials, -1 = default
  std::vector<MorphTarget> targets;
  std::vector<float> default_weights;   ///< empty or one per target
  std::string extras_json;              ///< mesh-level extras (JSON text) or empty
};

/// Image stored inside the document (PNG or JPEG bytes, as in the file).
struct Image {
  std::string name;
  std::string mime_type;                ///< "image/png" or "image/jpeg"
  std::vector<std::uint8_t> encoded;
};

/// Shading model hint carried in material extras ("figurine_shading").
enum class Shading { kDefault, kSkin, kFabric };

/// A metallic-roughness material with an optional base-colour texture.
struct Material {
  std::string name;
  glm::vec4 base_color{1.0f};           ///< linear RGBA factor
  int base_color_image = -1;            ///< index into Document::images, -1 = none
  float metallic = 0.0f;
  float roughness = 0.8f;
  bool double_sided = false;
  Shading shading = Shading::kDefault;
};

/// A node of the scene hierarchy with its local TRS transform.
struct Node {
  std::string name;
  int parent = -1;                      ///< -1 for a root
  std::vector<int> children;
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  ///< w, x, y, z
  glm::vec3 scale{1.0f};
  int mesh = -1;                        ///< index into Document::meshes or -1
  int skin = -1;                        ///< index into Document::skins or -1
};

/// A skin: joint nodes and their inverse bind matrices.
struct Skin {
  std::string name;
  std::vector<int> joints;              ///< node indices
  std::vector<glm::mat4> inverse_bind;  ///< one per joint
  int skeleton = -1;                    ///< root joint node or -1
};

/// Which node property an animation channel drives.
enum class AnimPath { kTranslation, kRotation, kScale, kWeights };
/// How samples are interpolated between keys.
enum class AnimInterpolation { kLinear, kStep, kCubicSpline };

/// One animated property of one node.
struct AnimChannel {
  int node = -1;
  AnimPath path = AnimPath::kRotation;
  AnimInterpolation interpolation = AnimInterpolation::kLinear;
  std::vector<float> times_s;           ///< strictly increasing
  /// Flattened values: 3 (T/S), 4 (R, x y z w) or #targets (weights) floats per key, times 3 for
  /// cubic spline (in-tangent, value, out-tangent).
  std::vector<float> values;
};

/// A named animation clip.
struct Animation {
  std::string name;
  std::vector<AnimChannel> channels;
};

/// The whole file.
struct Document {
  std::vector<Node> nodes;
  std::vector<int> scene_roots;         ///< root nodes of the default scene
  std::vector<MeshData> meshes;
  std::vector<Material> materials;
  std::vector<Image> images;
  std::vector<Skin> skins;
  std::vector<Animation> animations;
  /// Document-level extras (JSON text). save() writes them to glTF `asset.extras`; load() reads
  /// `asset.extras`, or the default scene's `extras` when the asset has none.
  std::string extras_json;
  std::string generator = "figurine";
  /// Filled by load(): one line per thing in the file this model does not represent and that was
  /// therefore ignored (e.g. a normal texture, TEXCOORD_1, a second scene). Not written by save().
  std::vector<std::string> warnings;
};

/// Loads a .glb or .gltf file. Fails with a message naming the file and the problem for a missing
/// file, a file that is not glTF, corrupt buffers, out-of-range accessors or unsupported content.
Result<Document> load(const std::filesystem::path& path);

/// Parses glTF from memory (`base_dir` resolves external buffers of .gltf text; may be empty).
Result<Document> loadFromMemory(const std::vector<std::uint8_t>& bytes,
                                const std::filesystem::path& base_dir = {});

/// Writes `doc` as .glb (binary) or .gltf (embedded buffers) by the path's extension, atomically.
/// Layout: one buffer; JOINTS_0 as unsigned short VEC4, WEIGHTS_0 float VEC4, indices uint32;
/// every skin gets inverseBindMatrices (identity when `inverse_bind` is empty); morph targets carry
/// POSITION (with min/max) and NORMAL deltas and their names go into mesh `extras.targetNames`
/// (merged with MeshData::extras_json, which must then be an object); Material::shading goes into
/// material `extras.figurine_shading` ("skin" / "fabric"); images into buffer views. Node children
/// are the union of `children` and the nodes whose `parent` names the node. Rejects (kInvalidArgument)
/// a document with out-of-range indices or inconsistent sizes before writing anything.
Status save(const Document& doc, const std::filesystem::path& path);

/// Local matrix T * R * S of a node (glTF 2.0 §3.5.3).
glm::mat4 localMatrix(const Node& node);

/// World matrix of a node (parent chain applied). An out-of-range node gives the identity.
glm::mat4 worldMatrix(const Document& doc, int node);

}  // namespace figurine::core::gltf
