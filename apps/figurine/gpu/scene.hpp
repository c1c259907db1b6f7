// What `figurine render` and `figurine view` draw: figurines loaded from glTF, posed on the CPU
// once for bounds and rings, uploaded to the renderer, plus camera, lights and overlay settings.
// The scene file format is documented in engine/README.md ("Scene files").
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "core/gltf.hpp"
#include "core/status.hpp"
#include "engine/camera.hpp"
#include "engine/renderer.hpp"

namespace figurine::app {

/// A cutting plane whose intersection with the posed surface is drawn as a ring.
struct ScenePlane {
  std::string name;
  glm::vec3 origin{0.0f};
  glm::vec3 normal{0.0f, 1.0f, 0.0f};
};

/// A clip that poses a figurine (skinned on the GPU through the renderer's joint matrices).
/// `clip` is, in this order of lookup: the name of an animation in the figurine's own glTF file,
/// a generated clip (idle, walk, turn, arms_raised; avatar/clip_library.hpp), a .bvh file
/// (retargeted onto the figurine's skeleton, avatar/retarget.hpp) or a .glb/.gltf file whose
/// first animation (or the one named after '#', FILE.glb#NAME) is played.
struct SceneAnimation {
  std::string clip;
  float time_s = 0.0f;           ///< sampling time, seconds (>= 0)
  std::optional<bool> loop;      ///< unset: generated clips that loop do, files clamp at the end
  bool in_place = false;         ///< keep the root over its rest position on the floor plane
  std::string label = "--clip";  ///< how messages name the clip (flag or scene key)
};

/// Whether `clip` names a file (.bvh, .glb or .gltf, the latter optionally with "#ANIMATION").
bool isClipFile(const std::string& clip);

/// One figurine (a glTF file) placed in the scene.
struct SceneFigurine {
  std::filesystem::path file;
  glm::vec3 translation{0.0f};
  float yaw_deg = 0.0f;
  float scale = 1.0f;
  std::map<std::string, float> morph;  ///< target name -> weight (overrides the file's defaults)
  std::optional<SceneAnimation> animation;  ///< unset: the bind pose
};

/// Camera settings; unset fields come from the named view and automatic framing.
struct SceneCamera {
  engine::View view = engine::View::kFront;
  std::optional<float> yaw_deg, pitch_deg, distance_m, fov_deg;
  std::optional<glm::vec3> target;
};

/// The whole scene description (from the command line or a scene file).
struct SceneSpec {
  std::vector<SceneFigurine> figurines;
  SceneCamera camera;
  std::vector<engine::Light> lights;       ///< empty = default key + fill light
  std::optional<glm::vec3> ambient;
  glm::vec3 background{0.78f, 0.80f, 0.83f};
  bool ground = true;
  bool wireframe = false;
  bool planes = false;                      ///< draw the rings of the cutting planes
  std::vector<ScenePlane> extra_planes;     ///< planes given in the scene file
  std::vector<engine::LineStrip> rings;     ///< explicit rings given in the scene file
  std::optional<int> width, height;
  /// Skin on the CPU (avatar LBS job) and draw static meshes instead of skinning on the GPU: the
  /// reference the GPU path is checked against (command line only, --cpu-skinning).
  bool cpu_skinning = false;
};

/// Parses a scene file (JSON). Unknown keys and bad values are kParseError / kInvalidArgument
/// naming the key, e.g. `scene.json: figurines[0].scale = -1: must be positive`. Relative
/// figurine paths are resolved against the scene file's folder.
core::Result<SceneSpec> parseSceneFile(const std::filesystem::path& path);
/// Same, from text (`base_dir` resolves relative paths; `name` prefixes messages).
core::Result<SceneSpec> parseSceneText(const std::string& text, const std::filesystem::path& base_dir,
                                       const std::string& name);

/// Parses "NAME=WEIGHT" of --morph.
core::Status parseMorphArg(const std::string& arg, std::map<std::string, float>& out);

struct SceneAnimator;  // a figurine's skeleton, bound clip and pose buffers (scene.cpp)

/// A loaded scene: documents, posed geometry, bounds and rings; uploads itself to a renderer.
class Scene {
 public:
  /// Loads every figurine, checks morph names, binds animation clips to the figurines' skeletons
  /// and poses on the CPU (clip at its time, morph weights) for bounds and rings.
  static core::Result<Scene> load(const SceneSpec& spec);

  /// Whether any figurine is animated.
  bool animated() const;
  /// Poses every animated figurine at its clip time + `offset_s` (joint matrices for the GPU;
  /// bounds recomputed). With cpu_skinning, call upload() again before drawing.
  core::Status pose(float offset_s);

  /// Uploads meshes, textures and rings to `renderer` (call once per renderer).
  core::Status upload(engine::Renderer& renderer);
  /// The draws of one frame (valid while this Scene lives).
  std::vector<engine::DrawItem> draws(bool wireframe) const;
  /// Bounds of the posed figurines (metres).
  const engine::Bounds& bounds() const { return m_bounds; }
  /// Frames the camera, ground and shadow on `b` instead of the current bounds (e.g. the union
  /// over a whole frame sequence, so the camera stays put while the figurine moves).
  void setFraming(const engine::Bounds& b) { m_framing = b; }
  const engine::Bounds& framing() const { return m_framing ? *m_framing : m_bounds; }
  /// Frame settings (lights, ground under the figurines, shadow extent) for a camera.
  engine::FrameDesc frame(const engine::OrbitCamera& camera, float aspect) const;
  /// An orbit camera for the spec's camera settings, framing the bounds.
  engine::OrbitCamera camera(float aspect) const;
  const SceneSpec& spec() const { return m_spec; }
  SceneSpec& spec() { return m_spec; }
  /// Number of rings available for --planes.
  size_t ringCount() const { return m_rings.size(); }
  /// Non-fatal notes from loading (ignored glTF features), one line each.
  const std::vector<std::string>& warnings() const { return m_warnings; }

 private:
  struct Instance {
    int doc = 0;
    int figurine = 0;
    int skin = -1;
    int node = 0;
    int mesh = 0;
    glm::mat4 model{1.0f};
    std::vector<glm::mat4> joints;
    std::vector<float> weights;
    engine::MeshHandle handle;
    bool uploaded = false;  ///< handle is a live mesh of this instance's own (cpu_skinning)
    std::vector<glm::vec3> cpu_positions, cpu_normals;  ///< cpu_skinning: the skinned mesh
  };
  core::Status poseInstance(Instance& inst);
  std::optional<engine::Bounds> m_framing;
  float m_offset_s = 0.0f;  ///< time offset of the current pose (pose())
  SceneSpec m_spec;
  std::vector<std::shared_ptr<core::gltf::Document>> m_docs;
  std::vector<std::vector<engine::Rgba8Image>> m_textures;  ///< per doc, per image (decoded lazily)
  std::vector<Instance> m_instances;
  std::vector<engine::LineStrip> m_rings;
  engine::Bounds m_bounds;
  std::vector<std::string> m_warnings;
  std::vector<std::shared_ptr<SceneAnimator>> m_animators;  ///< per figurine, null when not animated
};

}  // namespace figurine::app
