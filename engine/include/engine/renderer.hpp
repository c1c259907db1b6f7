// The Vulkan renderer: one code path for offscreen images (default; no window system) and a GLFW
// window with a swapchain. It draws static and skinned meshes (four influences and morph targets,
// deformed in the vertex shaders with joint matrices in a storage buffer, or on the host for CPU
// devices: SkinningMode), per-vertex colours, a wireframe overlay, measurement-plane lines, a
// ground plane with a shadow map, skin / fabric / default materials with an optional base-colour
// texture, 4x MSAA into an sRGB target. No Vulkan type appears here.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/type_precision.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/status.hpp"
#include "engine/image.hpp"

namespace figurine::engine {

class Window;

/// Applies the glibc malloc thresholds that stop lavapipe from faulting in fresh pages on every
/// frame (M_MMAP_THRESHOLD 32 MiB, M_TRIM_THRESHOLD 1 GiB, M_TOP_PAD 256 MiB; measured 2-3x faster
/// frames here, see ../shared/VULKAN-NOTES.md). Call once at start-up; idempotent.
void applyMallocTuning();

/// Where skinned and morphed meshes are deformed.
enum class SkinningMode {
  /// On the host when the device is a CPU rasteriser (lavapipe: its vertex stage fetches the four
  /// joint matrices lane by lane, once per pass), else on the device.
  kAuto,
  kDevice,  ///< in the vertex shaders (shaders/common/skin.glsl), once per pass
  kHost,    ///< once per draw and frame on the calling thread(s), then drawn as a static mesh
};

/// How the first light's shadow map is filtered on meshes and the ground.
enum class ShadowFilter {
  /// kSoft where a shadow texel covers more than 1.5 pixels at the shadow centre (large images:
  /// the one-tap edge shows the texel staircase there), else kSharp.
  kAuto,
  kSharp,  ///< one bilinear compare tap (2 x 2 PCF)
  kSoft,   ///< four bilinear compare taps one texel apart (3 x 3 texel tent, 16 compares)
};

/// How to create a renderer. Zero values are the documented defaults.
struct RendererDesc {
  int width = 0;              ///< offscreen image width in pixels (0 = 1280); ignored with a window
  int height = 0;             ///< offscreen image height (0 = 720)
  int msaa_samples = 4;       ///< 1 or 4
  std::string device_name;    ///< case-insensitive substring of the device name; empty = best
  bool validation = false;    ///< enable VK_LAYER_KHRONOS_validation (core + synchronization)
  bool vsync = true;          ///< window only: FIFO present mode when true
  int shadow_map_size = 1024; ///< texels per side of the shadow map
  SkinningMode skinning = SkinningMode::kAuto;
  int skinning_threads = 2;   ///< host skinning: threads per mesh (the caller included), 1..8
  ShadowFilter shadow_filter = ShadowFilter::kAuto;
  /// Shadow casters of meshes with more than 8192 triangles are simplified by vertex clustering
  /// (Rossignac & Borrel 1993) on a grid of this many cells along the mesh's longest side: the
  /// shadow pass then draws fewer triangles of the same vertices (skinning and morphs still
  /// apply). 0 = the default, 128 (13 mm cells on a 1.7 m figure); negative = every mesh casts
  /// its full triangle list. Chosen at createMesh from the rest shape.
  int shadow_caster_cells = 0;
  /// Frames that may be rendering at once, offscreen: 0 or 1 = one (submitFrame's next call
  /// finishes it); 2 = two, each in its own slot (a second logical device with its own copy of
  /// every mesh, lines and targets, so twice the device memory), which submitFrame and
  /// finishOldestFrame take turns on. On lavapipe one device's queue thread (vertex stage and
  /// binning) and its rasterisers wait for each other at every barrier, so a second device lets
  /// the next frame's binning run while this one rasterises. Ignored with a window (one frame).
  int frames_in_flight = 0;
  /// Rasteriser threads of a CPU device (lavapipe's LP_NUM_THREADS), per slot; used only when the
  /// environment does not set LP_NUM_THREADS. 0 = lavapipe's default (one per CPU) with one frame
  /// in flight, and half the CPUs per slot (at least 1) with two, so that the two slots' threads
  /// do not outnumber the cores. Ignored by GPUs.
  int cpu_raster_threads = 0;
  /// The ground outside the shadow's screen box is rendered once per camera, lights,
  /// background and ground, and later frames start from a copy of that image instead of shading
  /// it again (only while everything drawn is above the ground and the camera looks from above,
  /// so the ground hides nothing; images are bit-identical). true = always shade the ground.
  bool disable_ground_cache = false;
};

/// The device the renderer runs on.
struct DeviceInfo {
  std::string name;           ///< e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string driver;         ///< driver name and version, e.g. "llvmpipe Mesa 22.3.6"
  std::string api_version;    ///< e.g. "1.3.230"
  bool is_cpu = false;        ///< a software rasteriser (lavapipe)
};

/// Lists the Vulkan devices present (for --device messages); empty when there is none.
core::Result<std::vector<DeviceInfo>> listDevices();

enum class ShadingModel { kDefault, kSkin, kFabric };

/// A surface material. A texture is RGBA8, sRGB-encoded, rows top to bottom.
struct MaterialDesc {
  glm::vec4 base_color{1.0f};  ///< linear RGBA factor
  float roughness = 0.8f;
  float metallic = 0.0f;
  bool double_sided = false;
  ShadingModel shading = ShadingModel::kDefault;
  const Rgba8Image* texture = nullptr;  ///< optional, borrowed during createMesh()
};

/// Geometry of one mesh, borrowed during createMesh(). Optional attributes are empty or have one
/// entry per vertex. Morph targets: one span of position deltas per target (normal deltas
/// optional: empty or one span per target).
struct MeshDesc {
  std::span<const glm::vec3> positions;
  std::span<const glm::vec3> normals;
  std::span<const glm::vec2> uvs;
  std::span<const glm::vec4> colors;
  std::span<const glm::u16vec4> joints;
  std::span<const glm::vec4> weights;
  std::span<const std::uint32_t> indices;
  std::vector<std::span<const glm::vec3>> target_positions;
  std::vector<std::span<const glm::vec3>> target_normals;
  int joint_count = 0;         ///< number of skinning matrices a draw must provide when skinned
  MaterialDesc material;
};

/// A mesh created on the device (0 = none). A destroyed mesh's handle stays invalid: its slot
/// may be reused, but under a new handle.
struct MeshHandle {
  std::uint32_t id = 0;
};

/// New per-vertex data for an uploaded mesh (Renderer::updateMesh). Each span is empty (keep the
/// current values) or has one entry per vertex of the mesh; borrowed during the call. Colours may
/// be given to a mesh created without them (they are used from then on).
struct MeshUpdate {
  std::span<const glm::vec3> positions;
  std::span<const glm::vec3> normals;
  std::span<const glm::vec4> colors;
};

/// One draw of a mesh this frame. For a skinned mesh `joint_matrices` holds one skinning matrix
/// per joint (joint world matrix * inverse bind matrix); `model` is applied after skinning.
struct DrawItem {
  MeshHandle mesh;
  glm::mat4 model{1.0f};
  std::span<const glm::mat4> joint_matrices;
  std::span<const float> morph_weights;   ///< empty or one per morph target
  bool wireframe = false;                 ///< overlay the triangle edges
};

/// A polyline in world space (e.g. the ring where a cutting plane meets the body).
struct LineStrip {
  std::vector<glm::vec3> points;
  glm::vec4 color{1.0f, 0.45f, 0.1f, 1.0f};  ///< linear RGBA
  bool closed = true;
};

/// A directional light; `direction` points from the scene towards the light.
struct Light {
  glm::vec3 direction{0.4f, 0.8f, 0.6f};
  glm::vec3 color{1.0f, 0.97f, 0.92f};
  float intensity = 2.0f;
};

/// Everything about a frame that is not a mesh.
struct FrameDesc {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};        ///< Vulkan clip space
  glm::vec3 eye{0.0f, 1.0f, 3.0f};   ///< camera position (for specular)
  std::vector<Light> lights;         ///< up to 2; the first casts the shadow; empty = defaults
  glm::vec3 ambient{0.22f, 0.24f, 0.28f};
  /// Studio terms in units of `ambient`, so that side and back views stay readable with the key
  /// light in front: an unshadowed diffuse fill from the camera and a rim at grazing angles.
  /// 0 and 0 give the look of the first renderer (one key light, dark backs).
  float camera_fill = 1.0f;
  float rim = 0.6f;
  glm::vec3 background{0.78f, 0.80f, 0.83f};  ///< linear
  bool ground = true;
  float ground_height_m = 0.0f;
  float ground_radius_m = 2.5f;
  glm::vec3 ground_center{0.0f};
  glm::vec3 shadow_center{0.0f, 0.9f, 0.0f};  ///< centre of the shadowed region
  float shadow_radius_m = 1.5f;               ///< radius it must cover
  glm::vec4 wire_color{0.05f, 0.07f, 0.12f, 0.55f};  ///< blended over the shading
  bool lines = true;                  ///< draw the line strips given to setLines()
  bool readback = true;               ///< copy the image to host memory for readback()
  bool readback_depth = false;        ///< also copy the depth buffer for readbackDepth()
};

/// Statistics of the last frame.
struct FrameStats {
  std::uint64_t triangles = 0;
  std::uint32_t draws = 0;
  /// Whether the frame rendered the shadow map; it is reused while the first light's projection
  /// and every draw (mesh, model, joint matrices, morph weights) stay the same.
  bool shadow_pass = false;
  /// Triangles the shadow pass drew (0 when it was skipped); below `triangles` where casters are
  /// simplified (RendererDesc::shadow_caster_cells).
  std::uint64_t shadow_triangles = 0;
  /// Vertices skinned (or morphed) on the host this frame (SkinningMode; 0 = all on the device).
  std::uint64_t host_skinned_vertices = 0;
  /// Bilinear shadow-compare taps per shaded pixel this frame: 1 (kSharp) or 4 (kSoft).
  std::uint32_t shadow_taps = 1;
  /// Pixels of the image where the ground takes the shadow lookup: the screen box of the ground
  /// under the casters' footprint in the shadow map (the rest of the ground is drawn without the
  /// lookup, which returned 1 there). When a draw is deformed on the device (its footprint is
  /// unknown on the host) the box covers the whole shadow map's; 0 without ground or casters.
  std::uint64_t ground_shadow_pixels = 0;
  /// Whether the ground outside that box came from the cached ground image
  /// (RendererDesc::disable_ground_cache) instead of being shaded in the colour pass.
  bool ground_cached = false;
};

class Renderer {
 public:
  /// Creates an offscreen renderer, or a windowed one when `window` is given (which must outlive
  /// the renderer). Fails with kDeviceError naming the problem when no usable device exists.
  static core::Result<std::unique_ptr<Renderer>> create(const RendererDesc& desc,
                                                        Window* window = nullptr);
  virtual ~Renderer() = default;

  virtual const DeviceInfo& device() const = 0;
  /// Whether skinned and morphed meshes are deformed on the host (RendererDesc::skinning resolved
  /// for this device).
  virtual bool hostSkinning() const = 0;
  /// Current image size in pixels.
  virtual glm::ivec2 extent() const = 0;

  /// Uploads a mesh; validates sizes and index bounds first.
  virtual core::Result<MeshHandle> createMesh(const MeshDesc& desc) = 0;
  /// Replaces positions, normals and/or colours of a mesh in place (same vertex count; topology,
  /// skin, morph targets and material stay). Call between frames (drawFrame has returned). Fails,
  /// changing nothing, on an unknown handle, a wrong span size or a non-finite value. A mesh
  /// drawn with new positions re-renders the shadow map.
  virtual core::Status updateMesh(MeshHandle mesh, const MeshUpdate& update) = 0;
  /// Frees a mesh's device memory; its handle becomes invalid (drawing it is an error). Fails on
  /// an unknown or already destroyed handle.
  virtual core::Status destroyMesh(MeshHandle mesh) = 0;
  /// Number of meshes currently alive (created and not destroyed).
  virtual std::uint32_t meshCount() const = 0;
  /// Replaces the overlay lines.
  virtual core::Status setLines(std::span<const LineStrip> lines) = 0;
  /// Offscreen: changes the image size.
  virtual core::Status resize(int width, int height) = 0;

  /// Renders one frame. Offscreen, it waits for the GPU; windowed, it presents (recreating the
  /// swapchain on resize, skipping frames while minimised).
  virtual core::Status drawFrame(const FrameDesc& frame, std::span<const DrawItem> draws) = 0;
  /// The first half of drawFrame: records and submits the frame (and presents, windowed), then
  /// returns without waiting for the device, so that the caller's own work for the next frame
  /// (pose, cloth, ...) runs while this one renders. `draws` and the spans it holds are read during
  /// the call only. The frame completes in finishFrame(), which every other call that needs it
  /// (submitFrame, drawFrame, readback, readbackDepth, createMesh, updateMesh, destroyMesh,
  /// setLines, resize) runs first; lastFrameStats() describes the last finished frame.
  virtual core::Status submitFrame(const FrameDesc& frame, std::span<const DrawItem> draws) = 0;
  /// Waits for the frame submitted last and makes its readback and statistics current; does
  /// nothing when no frame is in flight.
  virtual core::Status finishFrame() = 0;
  /// Whether a submitted frame has not been finished yet.
  virtual bool frameInFlight() const = 0;
  /// Streaming frames (RendererDesc::frames_in_flight = 2): waits for the oldest frame in flight
  /// only, while the newer one keeps rendering, makes lastFrameStats() describe it and returns its
  /// image (empty when it was submitted with `readback = false`). With one frame in flight it is
  /// finishFrame() then readback(). Fails when no frame is in flight. Use:
  ///   submitFrame(f0); for n = 1..: { submitFrame(fn); img(n-1) = finishOldestFrame(); }
  /// (submitFrame finishes the oldest itself when two are in flight). readback(), readbackDepth()
  /// and every other call that needs the frames finish all of them, as with one.
  virtual core::Result<Rgba8Image> finishOldestFrame() = 0;
  /// The last frame rendered with `readback = true`.
  virtual core::Result<Rgba8Image> readback() = 0;
  /// The depth buffer of the last frame rendered with `readback_depth = true` (sample 0 with MSAA).
  virtual core::Result<DepthImage> readbackDepth() = 0;
  virtual FrameStats lastFrameStats() const = 0;
  /// Validation messages collected so far (only with `validation = true`).
  virtual std::vector<std::string> validationMessages() const = 0;
  /// Whether the validation layer is active (and its messages are collected).
  virtual bool validationActive() const = 0;
  /// Sends `text` through the validation messenger (proves the sink works; tests only).
  virtual void emitDebugMessage(const std::string& text) = 0;
};

}  // namespace figurine::engine
