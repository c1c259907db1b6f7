// The Vulkan renderer (Vulkan 1.2, classic render passes). One frame: a depth-only shadow pass
// from the first light, then the colour pass into a 4x MSAA target resolved into an sRGB image,
// which is copied to a host buffer (offscreen readback) and/or blitted to the swapchain (window).
// One frame in flight: the CPU waits for the frame's fence, which keeps resource lifetimes simple
// and costs little on lavapipe, where the "GPU" is the same CPU.
#include "engine/renderer.hpp"

#include <malloc.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/window.hpp"
#include "host_skinning.hpp"
#include "two_slot_renderer.hpp"
#include "line_frag.spv.h"
#include "line_vert.spv.h"
#include "mesh_frag.spv.h"
#include "mesh_vert.spv.h"
#include "shadow_vert.spv.h"
#include "vk_util.hpp"

namespace figurine::engine {
namespace {

// The two external dependencies of the main pass and of its depth-output variant
// (VkSubpassDependency / VkSubpassDependency2 have the same fields): one definition keeps the two
// passes compatible at 1x, since dependencies are part of render pass compatibility.
// deps[0]: the previous frame's transfer reads of the resolved image and depth tests before new
// writes; deps[1]: colour (and depth) writes before the readback copy.
template <class Dependency>
void setMainPassDependencies(Dependency (&deps)[2]) {
  const VkPipelineStageFlags fragment_out = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                            VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                                            VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  const VkAccessFlags attachment_writes = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | fragment_out;
  deps[0].dstStageMask = fragment_out;
  deps[0].srcAccessMask = attachment_writes;
  deps[0].dstAccessMask = attachment_writes | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = fragment_out;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].srcAccessMask = attachment_writes;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
}

using core::Result;
using core::Status;

/// A zeroed Vulkan struct with its sType set.
template <class T>
T make(VkStructureType type) {
  T x{};
  x.sType = type;
  return x;
}

constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_SRGB;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
constexpr std::uint32_t kMaxJoints = 1024;
constexpr VkDeviceSize kJointRange = kMaxJoints * sizeof(glm::mat4);
constexpr std::uint32_t kMaxMorphTargets = 256;
constexpr VkDeviceSize kMorphRange = kMaxMorphTargets * 8;
constexpr VkDeviceSize kArenaSize = 32u << 20;
constexpr std::uint32_t kMaxMeshes = 4096;
constexpr std::uint32_t kGroundSides = 48;  ///< sides of the ground disc polygon

// Mirrors shaders/common/frame.glsl (std140).
struct FrameUniforms {
  glm::mat4 view_proj;
  glm::mat4 light_view_proj;
  glm::vec4 eye;
  glm::vec4 light_dir[2];
  glm::vec4 light_color[2];
  glm::vec4 ambient;
  glm::vec4 ground;
  glm::vec4 background;
  glm::vec4 wire_color;
  glm::vec4 studio;
  glm::vec4 shadow_rect;
};

struct DrawPush {
  glm::mat4 model;
  glm::vec4 base_color;
  glm::vec4 params;
  glm::uvec4 flags;
  glm::uvec4 counts;
};
static_assert(sizeof(DrawPush) == 128, "push constants must fit the 128-byte minimum");

struct Vertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  glm::vec4 color;
  glm::u16vec4 joints;
  glm::vec4 weights;
};

struct LineVertex {
  glm::vec3 position;
  glm::vec4 color;
};

constexpr std::uint32_t kShadingGround = 3, kShadingWire = 4;

/// What a pipeline draws; with the specialisation constants below it is the pipeline cache key.
enum class PipelineRole : std::uint32_t { kMesh, kGround, kWire, kShadow };

/// One pipeline variant: specialisation constants fold the material and vertex paths at pipeline
/// creation, since lavapipe executes both sides of every shader branch under a mask.
struct PipelineVariant {
  PipelineRole role = PipelineRole::kMesh;
  std::uint32_t shading = 0;  ///< kShading* of the fragment shader
  bool textured = false, colored = false, double_sided = false, skinned = false, morphed = false;
  bool depth_pass = false;  ///< for the main pass that resolves depth (4x MSAA depth readback)
  /// Positions and normals come from a host-skinned vertex buffer (binding 1), the rest of the
  /// attributes from the mesh's (binding 0); skinned and morphed are then false.
  bool host_skinned = false;
  bool soft_shadow = false;  ///< four shadow taps (ShadowFilter::kSoft), mesh and ground roles
  bool unshadowed = false;   ///< ground outside the casters' footprint: no shadow lookup
  std::uint32_t key() const {
    return static_cast<std::uint32_t>(role) | shading << 2 | (textured ? 1u : 0u) << 5 | (colored ? 1u : 0u) << 6 |
           (double_sided ? 1u : 0u) << 7 | (skinned ? 1u : 0u) << 8 | (morphed ? 1u : 0u) << 9 |
           (depth_pass ? 1u : 0u) << 10 | (host_skinned ? 1u : 0u) << 11 | (soft_shadow ? 1u : 0u) << 12 |
           (unshadowed ? 1u : 0u) << 13;
  }
};

/// Specialisation data, constant_id = field index (shaders/mesh.frag, shaders/common/skin.glsl).
struct SpecData {
  VkBool32 unshadowed = VK_FALSE;
  std::uint32_t shading = 0;
  VkBool32 textured = VK_FALSE, colored = VK_FALSE, double_sided = VK_FALSE, skinned = VK_FALSE,
           morphed = VK_FALSE, soft_shadow = VK_FALSE;
};
constexpr std::uint32_t kFlagSkinned = 1, kFlagTexture = 2, kFlagColors = 4, kFlagDoubleSided = 8;

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkDeviceSize size = 0;
};

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};

struct GpuMesh {
  Buffer vertices;  ///< mapped (host-visible device memory) when `vertices.mapped`
  Buffer indices;
  Buffer shadow_indices;            ///< simplified caster (RendererDesc::shadow_caster_cells)
  std::uint32_t shadow_index_count = 0;  ///< 0: the shadow pass draws `indices`
  Buffer morph;
  Image texture;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::uint32_t index_count = 0;
  std::uint32_t vertex_count = 0;
  std::uint32_t target_count = 0;
  std::uint32_t joint_count = 0;
  MaterialDesc material;
  bool has_colors = false;
  bool has_texture = false;
  bool live = false;
  std::uint16_t generation = 0;  ///< bumped on destroy: the high 16 bits of the handle
  std::uint32_t revision = 0;    ///< bumped on every updateMesh (part of the shadow-map key)
  /// Axis-aligned bounds of the current positions (mesh space; rest shape plus updateMesh),
  /// for the shadow casters' footprint in the map (casterRect).
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};
  /// The vertex data, kept when `vertices` cannot be mapped or when host skinning must not read
  /// device memory (a forced SkinningMode::kHost on a GPU).
  std::vector<Vertex> host_copy;
  bool host_skin = false;          ///< skinned or morphed on the host (SkinningMode)
  std::vector<glm::vec4> host_morph;  ///< host skinning: morph deltas, layout of `morph`
};

/// Appends the bytes of `data` to a cache key (the shadow map's, the cached ground's).
void appendKey(std::vector<std::uint8_t>& key, const void* data, size_t bytes) {
  const auto* b = static_cast<const std::uint8_t*>(data);
  key.insert(key.end(), b, b + bytes);
}

/// The pixels of an `extent` target covered by the screen bounds [lo, hi] (pixel units), grown by
/// `margin` pixels and clamped to the target; empty when nothing of it lies on the target.
VkRect2D pixelBox(const glm::vec2& lo, const glm::vec2& hi, float margin, VkExtent2D extent) {
  const float w = static_cast<float>(extent.width), h = static_cast<float>(extent.height);
  const auto x0 = static_cast<std::int32_t>(std::clamp(std::floor(lo.x) - margin, 0.0f, w));
  const auto y0 = static_cast<std::int32_t>(std::clamp(std::floor(lo.y) - margin, 0.0f, h));
  const auto x1 = static_cast<std::int32_t>(std::clamp(std::ceil(hi.x) + margin, 0.0f, w));
  const auto y1 = static_cast<std::int32_t>(std::clamp(std::ceil(hi.y) + margin, 0.0f, h));
  if (x1 <= x0 || y1 <= y0) return VkRect2D{};
  return VkRect2D{{x0, y0}, {static_cast<std::uint32_t>(x1 - x0), static_cast<std::uint32_t>(y1 - y0)}};
}

/// Handle ids: low 16 bits = slot + 1, high 16 bits = the slot's generation.
constexpr std::uint32_t handleId(std::uint32_t slot, std::uint16_t generation) {
  return (static_cast<std::uint32_t>(generation) << 16) | (slot + 1);
}

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data,
                                             void* user) {
  auto* sink = static_cast<std::pair<std::mutex, std::vector<std::string>>*>(user);
  std::lock_guard<std::mutex> lock(sink->first);
  sink->second.emplace_back(data && data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string versionString(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

DeviceInfo describe(VkPhysicalDevice pd) {
  auto driver = make<VkPhysicalDeviceDriverProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES);
  auto props = make<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
  props.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props);
  DeviceInfo info;
  info.name = props.properties.deviceName;
  info.driver = std::string(driver.driverName) + " " + driver.driverInfo;
  info.api_version = versionString(props.properties.apiVersion);
  info.is_cpu = props.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  return info;
}

int deviceRank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

class VulkanRenderer final : public Renderer {
 public:
  VulkanRenderer(const RendererDesc& desc, Window* window) : m_desc(desc), m_window(window) {}
  ~VulkanRenderer() override { destroy(); }

  Status init();

  const DeviceInfo& device() const override { return m_info; }
  bool hostSkinning() const override { return m_host_skinning; }
  glm::ivec2 extent() const override {
    return {static_cast<int>(m_extent.width), static_cast<int>(m_extent.height)};
  }
  Result<MeshHandle> createMesh(const MeshDesc& desc) override;
  Status updateMesh(MeshHandle mesh, const MeshUpdate& update) override;
  Status destroyMesh(MeshHandle mesh) override;
  std::uint32_t meshCount() const override { return m_live_meshes; }
  Status setLines(std::span<const LineStrip> lines) override;
  Status resize(int width, int height) override;
  Status drawFrame(const FrameDesc& frame, std::span<const DrawItem> draws) override {
    FIG_RETURN_IF_ERROR(submitFrame(frame, draws));
    return finishFrame();
  }
  Status submitFrame(const FrameDesc& frame, std::span<const DrawItem> draws) override;
  Status finishFrame() override;
  bool frameInFlight() const override { return m_pending.in_flight; }
  Result<Rgba8Image> finishOldestFrame() override {
    if (!m_pending.in_flight) return Status::invalidArgument("finishOldestFrame(): no frame is in flight");
    const bool has_image = m_pending.readback;
    FIG_RETURN_IF_ERROR(finishFrame());
    if (!has_image) return Rgba8Image{};
    return readback();
  }
  Result<Rgba8Image> readback() override;
  Result<DepthImage> readbackDepth() override;
  FrameStats lastFrameStats() const override { return m_stats; }
  bool validationActive() const override { return m_messenger != VK_NULL_HANDLE; }
  void emitDebugMessage(const std::string& text) override {
    if (!m_messenger) return;
    auto submit = reinterpret_cast<PFN_vkSubmitDebugUtilsMessageEXT>(
        vkGetInstanceProcAddr(m_instance, "vkSubmitDebugUtilsMessageEXT"));
    if (!submit) return;
    auto data = make<VkDebugUtilsMessengerCallbackDataEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CALLBACK_DATA_EXT);
    data.pMessage = text.c_str();
    submit(m_instance, VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT,
           VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT, &data);
  }
  std::vector<std::string> validationMessages() const override {
    std::lock_guard<std::mutex> lock(m_messages.first);
    return m_messages.second;
  }

 private:
  Status createInstance();
  Status pickDevice();
  Status createDevice();
  Status createLayoutsAndPipelines();
  Status createShadowResources();
  Status createTargets(VkExtent2D extent);
  void destroyTargets();
  Status createSwapchain();
  void destroySwapchain();
  Status createBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host, Buffer& out);
  Status uploadBuffer(const void* data, VkDeviceSize size, VkBufferUsageFlags usage, Buffer& out);
  /// Copies `size` bytes into the existing device buffer `dst` through a staging buffer.
  Status uploadInto(const void* data, VkDeviceSize size, Buffer& dst);
  /// A vertex buffer holding `data`: in mapped host-visible device memory when the device has it
  /// (unified memory, e.g. lavapipe: updates are plain writes), else device-local and uploaded.
  Status createVertexBuffer(const void* data, VkDeviceSize size, Buffer& out);
  /// The simplified shadow-caster triangle list of a mesh (RendererDesc::shadow_caster_cells), or
  /// empty when the mesh casts its own triangles.
  /// The shadow map uv rectangle (min xy, max xy) outside which this frame's casters leave the map
  /// at its cleared depth: the union of each draw's light-space footprint (host-skinned vertices,
  /// or the bounds of a static mesh), widened by the filter's reach; the whole map when a draw is
  /// deformed on the device; an empty one without draws. Call after host skinning.
  glm::vec4 casterRect(std::span<const DrawItem> draws, const glm::mat4& light_view_proj, float map_size) const;
  /// Calls `point(p)` with mesh-space points whose convex hull holds draw `i` as drawn this
  /// frame: its host-skinned vertices, or the corners of a static mesh's bounds. False (and no
  /// call) when the mesh is deformed in the vertex shaders, so its shape is unknown on the host.
  /// Call after host skinning.
  template <class Point>
  bool forEachDrawPoint(size_t i, const DrawItem& d, Point&& point) const {
    const GpuMesh& g = meshOf(d.mesh);
    if (g.host_skin) {
      const auto* v = static_cast<const SkinnedVertex*>(m_skinned[i].mapped);
      for (std::uint32_t k = 0; k < g.vertex_count; ++k) point(v[k].position);
      return true;
    }
    if (g.joint_count || g.target_count) return false;
    for (int k = 0; k < 8; ++k) {
      point(glm::vec3(k & 1 ? g.bounds_max.x : g.bounds_min.x, k & 2 ? g.bounds_max.y : g.bounds_min.y,
                      k & 4 ? g.bounds_max.z : g.bounds_min.z));
    }
    return true;
  }
  /// The pixels of the colour target where the ground can receive a shadow: the screen bounds of
  /// the ground plane's part that the light projects into `rect` (casterRect), or the whole
  /// target when that part is not entirely in front of the camera. Empty for an empty rect.
  VkRect2D groundShadowBox(const FrameUniforms& u, const glm::vec4& rect, float ground_height_m) const;
  std::vector<std::uint32_t> simplifiedCaster(std::span<const glm::vec3> positions,
                                              std::span<const std::uint32_t> indices) const;
  /// The live mesh of a handle, or null.
  GpuMesh* findMesh(MeshHandle h);
  /// The mesh of a handle already validated by drawFrame.
  const GpuMesh& meshOf(MeshHandle h) const { return m_meshes[(h.id & 0xffffu) - 1]; }
  /// The main render pass (with depth output when `depth`) and its pipeline-compatibility class.
  VkRenderPass mainPass(bool depth) const { return depth && m_depth_pass_distinct ? m_depth_pass : m_main_pass; }
  Status createDepthOutput();
  /// The readback buffer (and at 4x the resolve image and framebuffer) for depth readback.
  Status createDepthTargets();
  Result<VkPipeline> linePipeline(bool hidden, bool depth_pass);
  Status createImage(VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                     VkSampleCountFlagBits samples, VkImageAspectFlags aspect, Image& out);
  Status uploadTexture(const Rgba8Image& img, Image& out);
  Result<std::uint32_t> memoryType(std::uint32_t bits, VkMemoryPropertyFlags props) const;
  Status oneShot(const std::function<void(VkCommandBuffer)>& record);
  void destroyBuffer(Buffer& b);
  void destroyImage(Image& i);
  Result<VkPipeline> makePipeline(VkRenderPass pass, VkPipelineLayout layout, bool shadow, bool lines,
                                  VkPolygonMode mode, VkCullModeFlags cull, VkCompareOp depth_op,
                                  bool depth_write, bool blend, float depth_bias,
                                  const SpecData& spec = {}, bool host_skinned = false);
  /// The pipeline of a variant, created on first use and kept.
  Result<VkPipeline> pipeline(const PipelineVariant& v);
  /// The variant a mesh is drawn with in `role`.
  PipelineVariant variantOf(const GpuMesh& g, PipelineRole role) const;
  /// How a frame gets the ground outside its shadow box (RendererDesc::disable_ground_cache).
  enum class GroundCache { kOff, kBuild, kReuse };
  /// Whether this frame can start from the cached ground: a perspective camera above the ground
  /// plane and every draw's world bounds known on the host (host-skinned vertices, or a static
  /// mesh's bounds through its model). `redraw` is then the screen box where the ground must
  /// still be drawn over the meshes because something lies below the plane (empty if nothing
  /// does). Call after host skinning.
  bool groundCacheBox(const FrameDesc& frame, std::span<const DrawItem> draws, const glm::mat4& view_proj,
                      VkRect2D& redraw) const;
  void recordFrame(VkCommandBuffer cmd, const FrameDesc& frame, std::span<const DrawItem> draws,
                   const std::vector<std::array<VkPipeline, 3>>& pipes, VkPipeline ground_pipe,
                   VkPipeline ground_lit_pipe, const VkRect2D& shadow_box, bool shadow_pass,
                   GroundCache ground_cache, const VkRect2D& ground_redraw,
                   const std::vector<std::uint32_t>& joint_offsets,
                   const std::vector<std::uint32_t>& morph_offsets,
                   const std::vector<std::uint32_t>& morph_counts);
  void destroy();

  RendererDesc m_desc;
  Window* m_window = nullptr;
  DeviceInfo m_info;
  mutable std::pair<std::mutex, std::vector<std::string>> m_messages;

  VkInstance m_instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT m_messenger = VK_NULL_HANDLE;
  VkSurfaceKHR m_surface = VK_NULL_HANDLE;
  VkPhysicalDevice m_physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties m_props{};
  VkPhysicalDeviceMemoryProperties m_mem_props{};
  VkDevice m_device = VK_NULL_HANDLE;
  std::uint32_t m_queue_family = 0;
  VkQueue m_queue = VK_NULL_HANDLE;
  VkCommandPool m_pool = VK_NULL_HANDLE;
  VkCommandBuffer m_cmd = VK_NULL_HANDLE;
  VkFence m_fence = VK_NULL_HANDLE;
  /// What finishFrame() records once the submitted frame's fence has signalled.
  struct PendingFrame {
    bool in_flight = false;
    bool readback = false, depth = false, shadow_pass = false;
    std::vector<std::uint8_t> shadow_key;
    glm::vec4 shadow_rect{0.0f};
    bool ground_build = false;  ///< this frame writes the ground cache that ground_key describes
    std::vector<std::uint8_t> ground_key;
    FrameStats stats;
  } m_pending;
  VkSemaphore m_acquired = VK_NULL_HANDLE;
  VkSemaphore m_rendered = VK_NULL_HANDLE;
  bool m_wide_lines = false;
  bool m_fill_non_solid = false;
  VkSampleCountFlagBits m_samples = VK_SAMPLE_COUNT_4_BIT;

  VkDescriptorSetLayout m_frame_layout = VK_NULL_HANDLE;
  VkDescriptorSetLayout m_mesh_layout = VK_NULL_HANDLE;
  VkDescriptorSetLayout m_draw_layout = VK_NULL_HANDLE;
  VkPipelineLayout m_pipeline_layout = VK_NULL_HANDLE;
  VkDescriptorPool m_descriptor_pool = VK_NULL_HANDLE;
  VkDescriptorSet m_frame_set = VK_NULL_HANDLE;
  VkDescriptorSet m_draw_set = VK_NULL_HANDLE;
  VkShaderModule m_mesh_vert = VK_NULL_HANDLE, m_mesh_frag = VK_NULL_HANDLE;
  VkShaderModule m_shadow_vert = VK_NULL_HANDLE;
  VkShaderModule m_line_vert = VK_NULL_HANDLE, m_line_frag = VK_NULL_HANDLE;
  VkRenderPass m_main_pass = VK_NULL_HANDLE;
  /// m_main_pass loading the colour attachment (the cached ground copied into it).
  VkRenderPass m_main_load_pass = VK_NULL_HANDLE;
  VkRenderPass m_shadow_pass = VK_NULL_HANDLE;
  std::map<std::uint32_t, VkPipeline> m_variants;  ///< by PipelineVariant::key()
  std::vector<std::uint8_t> m_shadow_key;  ///< light projection and draws the shadow map shows
  bool m_shadow_valid = false;
  /// The casters' footprint in the shadow map that the key above describes (casterRect).
  glm::vec4 m_shadow_rect{0.0f, 0.0f, 1.0f, 1.0f};
  // The colour pass of the frame being recorded (with or without depth output).
  VkRenderPass m_cur_pass = VK_NULL_HANDLE;
  VkFramebuffer m_cur_framebuffer = VK_NULL_HANDLE;
  VkPipeline m_cur_line[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};  ///< visible, hidden

  Image m_shadow;
  VkFramebuffer m_shadow_fb = VK_NULL_HANDLE;
  VkSampler m_shadow_sampler = VK_NULL_HANDLE;
  VkSampler m_texture_sampler = VK_NULL_HANDLE;

  VkExtent2D m_extent{0, 0};
  Image m_msaa_color, m_msaa_depth, m_resolved;
  VkFramebuffer m_framebuffer = VK_NULL_HANDLE;
  Buffer m_readback;
  bool m_has_frame = false;
  /// 1x: the colour target holding only the unshadowed ground and background, for the camera,
  /// lights and ground that m_ground_key describes (RendererDesc::disable_ground_cache).
  Image m_ground_cache;
  std::vector<std::uint8_t> m_ground_key;
  bool m_ground_cache_valid = false;
  glm::vec3 m_lines_min{0.0f}, m_lines_max{0.0f};  ///< bounds of the line strips (setLines)

  VkSwapchainKHR m_swapchain = VK_NULL_HANDLE;
  VkFormat m_swap_format = VK_FORMAT_UNDEFINED;
  std::vector<VkImage> m_swap_images;
  bool m_swap_blit = true;
  glm::ivec2 m_swap_request{0, 0};  ///< window size the swapchain was made for

  Buffer m_uniforms;
  Buffer m_arena;
  Buffer m_lines;
  std::uint32_t m_line_vertex_count = 0;
  Buffer m_dummy_morph;
  Image m_white;
  VkDescriptorSet m_ground_set = VK_NULL_HANDLE;
  Buffer m_ground_vertices, m_ground_indices;
  std::vector<GpuMesh> m_meshes;
  std::vector<std::uint32_t> m_free_slots;
  std::uint32_t m_live_meshes = 0;
  bool m_host_skinning = false;     ///< RendererDesc::skinning resolved for the device
  std::vector<Buffer> m_skinned;    ///< host skinning: one vertex buffer per draw index, reused

  FrameStats m_stats;

  // Depth readback (FrameDesc::readback_depth): a main pass that stores depth (1x: compatible
  // with m_main_pass, same pipelines) or resolves sample 0 into a single-sample image (4x: its
  // own pipelines, keyed by PipelineVariant::depth_pass).
  VkRenderPass m_depth_pass = VK_NULL_HANDLE;
  bool m_depth_pass_distinct = false;
  bool m_depth_resolve_supported = false;
  Image m_resolved_depth;                        ///< 4x only
  VkFramebuffer m_depth_framebuffer = VK_NULL_HANDLE;  ///< 4x only (1x uses m_framebuffer)
  Buffer m_depth_readback;
  bool m_has_depth = false;
  std::map<std::uint32_t, VkPipeline> m_line_pipes;  ///< by hidden | depth_pass << 1
};

// ---------------------------------------------------------------------------------------------

Status VulkanRenderer::createInstance() {
  auto app = make<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "figurine";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers;
  std::vector<const char*> exts;
  std::vector<std::string> window_exts;
  if (m_window) window_exts = m_window->requiredInstanceExtensions();
  for (const std::string& e : window_exts) exts.push_back(e.c_str());
  auto features = make<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
  const VkValidationFeatureEnableEXT enables[] = {
      VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  auto dbg = make<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = debugCallback;
  dbg.pUserData = &m_messages;
  auto ci = make<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  ci.pApplicationInfo = &app;
  if (m_desc.validation) {
    std::uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> props(count);
    vkEnumerateInstanceLayerProperties(&count, props.data());
    const bool found = std::any_of(props.begin(), props.end(), [](const VkLayerProperties& p) {
      return std::strcmp(p.layerName, "VK_LAYER_KHRONOS_validation") == 0;
    });
    if (!found) {
      return Status::deviceError(
          "validation requested but VK_LAYER_KHRONOS_validation is not installed "
          "(Debian: vulkan-validationlayers)");
    }
    layers.push_back("VK_LAYER_KHRONOS_validation");
    exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    features.pNext = &dbg;
    ci.pNext = &features;
  }
  ci.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<std::uint32_t>(exts.size());
  ci.ppEnabledExtensionNames = exts.data();
  const VkResult r = vkCreateInstance(&ci, nullptr, &m_instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    return Status::deviceError("no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)");
  }
  FIG_RETURN_IF_ERROR(vk::check(r, "vkCreateInstance"));
  if (m_desc.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(m_instance, "vkCreateDebugUtilsMessengerEXT"));
    if (create) FIG_VK(create(m_instance, &dbg, nullptr, &m_messenger));
  }
  if (m_window) FIG_RETURN_IF_ERROR(m_window->createSurface(m_instance, &m_surface));
  return Status::ok();
}

Status VulkanRenderer::pickDevice() {
  std::uint32_t count = 0;
  FIG_VK(vkEnumeratePhysicalDevices(m_instance, &count, nullptr));
  if (count == 0) {
    return Status::deviceError("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  }
  std::vector<VkPhysicalDevice> devices(count);
  FIG_VK(vkEnumeratePhysicalDevices(m_instance, &count, devices.data()));
  int best_rank = -1;
  std::string names;
  for (VkPhysicalDevice pd : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(pd, &p);
    names += (names.empty() ? "" : ", ") + std::string("'") + p.deviceName + "'";
    if (p.apiVersion < VK_API_VERSION_1_2) continue;
    if (!m_desc.device_name.empty() &&
        lower(p.deviceName).find(lower(m_desc.device_name)) == std::string::npos) {
      continue;
    }
    // A graphics queue (that can present, with a window) is required.
    std::uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> qs(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &qn, qs.data());
    int family = -1;
    for (std::uint32_t q = 0; q < qn; ++q) {
      if (!(qs[q].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
      if (m_surface) {
        VkBool32 present = VK_FALSE;
        vkGetPhysicalDeviceSurfaceSupportKHR(pd, q, m_surface, &present);
        if (!present) continue;
      }
      family = static_cast<int>(q);
      break;
    }
    if (family < 0) continue;
    const int rank = deviceRank(p.deviceType);
    if (rank > best_rank) {
      best_rank = rank;
      m_physical = pd;
      m_queue_family = static_cast<std::uint32_t>(family);
    }
  }
  if (!m_physical) {
    if (!m_desc.device_name.empty()) {
      return Status::notFound("--device " + m_desc.device_name +
                              ": no Vulkan 1.2 device with that name (available: " + names + ")");
    }
    return Status::deviceError("no Vulkan 1.2 device with a graphics queue (found: " + names + ")");
  }
  vkGetPhysicalDeviceProperties(m_physical, &m_props);
  vkGetPhysicalDeviceMemoryProperties(m_physical, &m_mem_props);
  m_info = describe(m_physical);
  return Status::ok();
}

Status VulkanRenderer::createDevice() {
  VkPhysicalDeviceFeatures have{};
  vkGetPhysicalDeviceFeatures(m_physical, &have);
  VkPhysicalDeviceFeatures want{};
  m_fill_non_solid = have.fillModeNonSolid;
  m_wide_lines = have.wideLines;
  want.fillModeNonSolid = have.fillModeNonSolid;
  want.wideLines = have.wideLines;
  const float prio = 1.0f;
  auto q = make<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  q.queueFamilyIndex = m_queue_family;
  q.queueCount = 1;
  q.pQueuePriorities = &prio;
  std::vector<const char*> exts;
  if (m_window) exts.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  auto ci = make<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  ci.queueCreateInfoCount = 1;
  ci.pQueueCreateInfos = &q;
  ci.pEnabledFeatures = &want;
  ci.enabledExtensionCount = static_cast<std::uint32_t>(exts.size());
  ci.ppEnabledExtensionNames = exts.data();
  FIG_VK(vkCreateDevice(m_physical, &ci, nullptr, &m_device));
  vkGetDeviceQueue(m_device, m_queue_family, 0, &m_queue);

  const VkSampleCountFlags counts =
      m_props.limits.framebufferColorSampleCounts & m_props.limits.framebufferDepthSampleCounts;
  if (m_desc.msaa_samples != 1 && m_desc.msaa_samples != 4) {
    return Status::invalidArgument("msaa_samples = " + std::to_string(m_desc.msaa_samples) +
                                   ": must be 1 or 4");
  }
  m_samples = (m_desc.msaa_samples == 4 && (counts & VK_SAMPLE_COUNT_4_BIT)) ? VK_SAMPLE_COUNT_4_BIT
                                                                             : VK_SAMPLE_COUNT_1_BIT;

  auto pci = make<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = m_queue_family;
  FIG_VK(vkCreateCommandPool(m_device, &pci, nullptr, &m_pool));
  auto ai = make<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  ai.commandPool = m_pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  FIG_VK(vkAllocateCommandBuffers(m_device, &ai, &m_cmd));
  auto fci = make<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  FIG_VK(vkCreateFence(m_device, &fci, nullptr, &m_fence));
  auto sci = make<VkSemaphoreCreateInfo>(VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO);
  FIG_VK(vkCreateSemaphore(m_device, &sci, nullptr, &m_acquired));
  FIG_VK(vkCreateSemaphore(m_device, &sci, nullptr, &m_rendered));
  return Status::ok();
}

Result<std::uint32_t> VulkanRenderer::memoryType(std::uint32_t bits,
                                                 VkMemoryPropertyFlags props) const {
  for (std::uint32_t i = 0; i < m_mem_props.memoryTypeCount; ++i) {
    if ((bits & (1u << i)) && (m_mem_props.memoryTypes[i].propertyFlags & props) == props) return i;
  }
  return Status::deviceError("no Vulkan memory type with properties " + std::to_string(props));
}

Status VulkanRenderer::createBuffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host,
                                    Buffer& out) {
  auto ci = make<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  ci.size = std::max<VkDeviceSize>(size, 16);
  ci.usage = usage;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  FIG_VK(vkCreateBuffer(m_device, &ci, nullptr, &out.buffer));
  out.size = ci.size;
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(m_device, out.buffer, &req);
  auto ai = make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  ai.allocationSize = req.size;
  Result<std::uint32_t> type = Status::internal("unset");
  if (host) {
    // Prefer cached memory for readback, then any coherent host-visible memory.
    type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                              VK_MEMORY_PROPERTY_HOST_COHERENT_BIT |
                                              VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    if (!type) {
      type = memoryType(req.memoryTypeBits,
                        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    }
  } else {
    type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  }
  if (!type) return type.status();
  ai.memoryTypeIndex = *type;
  FIG_VK(vkAllocateMemory(m_device, &ai, nullptr, &out.memory));
  FIG_VK(vkBindBufferMemory(m_device, out.buffer, out.memory, 0));
  if (host) FIG_VK(vkMapMemory(m_device, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped));
  return Status::ok();
}

Status VulkanRenderer::oneShot(const std::function<void(VkCommandBuffer)>& record) {
  auto bi = make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  FIG_VK(vkResetCommandBuffer(m_cmd, 0));
  FIG_VK(vkBeginCommandBuffer(m_cmd, &bi));
  record(m_cmd);
  FIG_VK(vkEndCommandBuffer(m_cmd));
  auto si = make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  si.commandBufferCount = 1;
  si.pCommandBuffers = &m_cmd;
  FIG_VK(vkResetFences(m_device, 1, &m_fence));
  FIG_VK(vkQueueSubmit(m_queue, 1, &si, m_fence));
  FIG_VK(vkWaitForFences(m_device, 1, &m_fence, VK_TRUE, UINT64_MAX));
  return Status::ok();
}

Status VulkanRenderer::uploadBuffer(const void* data, VkDeviceSize size, VkBufferUsageFlags usage,
                                    Buffer& out) {
  FIG_RETURN_IF_ERROR(createBuffer(size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false, out));
  Buffer staging;
  FIG_RETURN_IF_ERROR(createBuffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true, staging));
  std::memcpy(staging.mapped, data, size);
  Status s = oneShot([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, 0, size};
    vkCmdCopyBuffer(cmd, staging.buffer, out.buffer, 1, &region);
    auto mb = make<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_INDEX_READ_BIT |
                       VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, 0,
                         1, &mb, 0, nullptr, 0, nullptr);
  });
  destroyBuffer(staging);
  return s;
}

Status VulkanRenderer::uploadInto(const void* data, VkDeviceSize size, Buffer& dst) {
  Buffer staging;
  FIG_RETURN_IF_ERROR(createBuffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true, staging));
  std::memcpy(staging.mapped, data, size);
  Status s = oneShot([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, 0, size};
    vkCmdCopyBuffer(cmd, staging.buffer, dst.buffer, 1, &region);
    auto mb = make<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0, 1, &mb, 0,
                         nullptr, 0, nullptr);
  });
  destroyBuffer(staging);
  return s;
}

Status VulkanRenderer::createVertexBuffer(const void* data, VkDeviceSize size, Buffer& out) {
  auto ci = make<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  ci.size = std::max<VkDeviceSize>(size, 16);
  ci.usage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  FIG_VK(vkCreateBuffer(m_device, &ci, nullptr, &out.buffer));
  out.size = ci.size;
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(m_device, out.buffer, &req);
  Result<std::uint32_t> type = memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT |
                                                                  VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (!type) {
    vkDestroyBuffer(m_device, out.buffer, nullptr);
    out = Buffer{};
    return uploadBuffer(data, size, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, out);
  }
  auto ai = make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = *type;
  FIG_VK(vkAllocateMemory(m_device, &ai, nullptr, &out.memory));
  FIG_VK(vkBindBufferMemory(m_device, out.buffer, out.memory, 0));
  FIG_VK(vkMapMemory(m_device, out.memory, 0, VK_WHOLE_SIZE, 0, &out.mapped));
  std::memcpy(out.mapped, data, size);
  return Status::ok();
}

Status VulkanRenderer::createImage(VkExtent2D extent, VkFormat format, VkImageUsageFlags usage,
                                   VkSampleCountFlagBits samples, VkImageAspectFlags aspect,
                                   Image& out) {
  auto ci = make<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
  ci.imageType = VK_IMAGE_TYPE_2D;
  ci.format = format;
  ci.extent = {extent.width, extent.height, 1};
  ci.mipLevels = 1;
  ci.arrayLayers = 1;
  ci.samples = samples;
  ci.tiling = VK_IMAGE_TILING_OPTIMAL;
  ci.usage = usage;
  ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  FIG_VK(vkCreateImage(m_device, &ci, nullptr, &out.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(m_device, out.image, &req);
  FIG_ASSIGN_OR_RETURN(std::uint32_t type,
                       memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT));
  auto ai = make<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  FIG_VK(vkAllocateMemory(m_device, &ai, nullptr, &out.memory));
  FIG_VK(vkBindImageMemory(m_device, out.image, out.memory, 0));
  auto vi = make<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
  vi.image = out.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, 1};
  FIG_VK(vkCreateImageView(m_device, &vi, nullptr, &out.view));
  return Status::ok();
}

Status VulkanRenderer::uploadTexture(const Rgba8Image& img, Image& out) {
  const VkExtent2D extent{static_cast<std::uint32_t>(img.width), static_cast<std::uint32_t>(img.height)};
  FIG_RETURN_IF_ERROR(createImage(extent, kColorFormat,
                                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                  VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT, out));
  Buffer staging;
  FIG_RETURN_IF_ERROR(createBuffer(img.pixels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true, staging));
  std::memcpy(staging.mapped, img.pixels.data(), img.pixels.size());
  Status s = oneShot([&](VkCommandBuffer cmd) {
    auto b = make<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    b.srcAccessMask = 0;
    b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = out.image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                         0, nullptr, 0, nullptr, 1, &b);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyBufferToImage(cmd, staging.buffer, out.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &region);
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                         0, 0, nullptr, 0, nullptr, 1, &b);
  });
  destroyBuffer(staging);
  return s;
}

void VulkanRenderer::destroyBuffer(Buffer& b) {
  if (!m_device) return;
  if (b.buffer) vkDestroyBuffer(m_device, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(m_device, b.memory, nullptr);
  b = Buffer{};
}

void VulkanRenderer::destroyImage(Image& i) {
  if (!m_device) return;
  if (i.view) vkDestroyImageView(m_device, i.view, nullptr);
  if (i.image) vkDestroyImage(m_device, i.image, nullptr);
  if (i.memory) vkFreeMemory(m_device, i.memory, nullptr);
  i = Image{};
}

Result<VkPipeline> VulkanRenderer::makePipeline(VkRenderPass pass, VkPipelineLayout layout,
                                                bool shadow, bool lines, VkPolygonMode mode,
                                                VkCullModeFlags cull, VkCompareOp depth_op,
                                                bool depth_write, bool blend, float depth_bias,
                                                const SpecData& spec_data, bool host_skinned) {
  static_assert(sizeof(SpecData) == 8 * 4, "one 4-byte entry per constant_id");
  std::array<VkSpecializationMapEntry, 8> entries{};
  for (std::uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, 4 * i, 4};
  VkSpecializationInfo spec{static_cast<std::uint32_t>(entries.size()), entries.data(), sizeof spec_data,
                            &spec_data};
  VkPipelineShaderStageCreateInfo stages[2] = {
      make<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO),
      make<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO)};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = lines ? m_line_vert : shadow ? m_shadow_vert : m_mesh_vert;
  stages[0].pName = "main";
  stages[0].pSpecializationInfo = lines ? nullptr : &spec;
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = lines ? m_line_frag : m_mesh_frag;
  stages[1].pName = "main";
  stages[1].pSpecializationInfo = lines ? nullptr : &spec;

  std::vector<VkVertexInputBindingDescription> bindings;
  std::vector<VkVertexInputAttributeDescription> attrs;
  if (lines) {
    bindings.push_back({0, sizeof(LineVertex), VK_VERTEX_INPUT_RATE_VERTEX});
    attrs.push_back({0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LineVertex, position)});
    attrs.push_back({1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(LineVertex, color)});
  } else if (host_skinned) {
    // Skinned positions and normals from binding 1, uv and colour from the mesh; no joints.
    bindings.push_back({0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX});
    bindings.push_back({1, sizeof(SkinnedVertex), VK_VERTEX_INPUT_RATE_VERTEX});
    attrs.push_back({0, 1, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SkinnedVertex, position)});
    if (!shadow) {
      attrs.push_back({1, 1, VK_FORMAT_R32G32B32_SFLOAT, offsetof(SkinnedVertex, normal)});
      attrs.push_back({2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)});
      attrs.push_back({3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, color)});
    }
    // The shaders declare joints and weights (unused without kSkinned): feed them from the mesh.
    attrs.push_back({4, 0, VK_FORMAT_R16G16B16A16_UINT, offsetof(Vertex, joints)});
    attrs.push_back({5, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, weights)});
  } else {
    bindings.push_back({0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX});
    attrs.push_back({0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)});
    if (!shadow) {
      attrs.push_back({1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)});
      attrs.push_back({2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)});
      attrs.push_back({3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, color)});
    }
    attrs.push_back({4, 0, VK_FORMAT_R16G16B16A16_UINT, offsetof(Vertex, joints)});
    attrs.push_back({5, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(Vertex, weights)});
  }
  auto vi = make<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
  vi.vertexBindingDescriptionCount = static_cast<std::uint32_t>(bindings.size());
  vi.pVertexBindingDescriptions = bindings.data();
  vi.vertexAttributeDescriptionCount = static_cast<std::uint32_t>(attrs.size());
  vi.pVertexAttributeDescriptions = attrs.data();
  auto ia = make<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
  ia.topology = lines ? VK_PRIMITIVE_TOPOLOGY_LINE_LIST : VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  auto vp = make<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  auto rs = make<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
  rs.polygonMode = mode;
  rs.cullMode = cull;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  if (depth_bias != 0.0f || shadow) {
    rs.depthBiasEnable = VK_TRUE;
    rs.depthBiasConstantFactor = shadow ? 1.25f : depth_bias;
    rs.depthBiasSlopeFactor = shadow ? 1.75f : depth_bias;
  }
  auto ms = make<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
  ms.rasterizationSamples = shadow ? VK_SAMPLE_COUNT_1_BIT : m_samples;
  auto ds = make<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
  ds.depthTestEnable = VK_TRUE;
  ds.depthWriteEnable = depth_write ? VK_TRUE : VK_FALSE;
  ds.depthCompareOp = depth_op;
  VkPipelineColorBlendAttachmentState att{};
  att.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                       VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  if (blend) {
    att.blendEnable = VK_TRUE;
    att.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    att.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    att.colorBlendOp = VK_BLEND_OP_ADD;
    att.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    att.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    att.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  auto cb = make<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
  cb.attachmentCount = shadow ? 0 : 1;
  cb.pAttachments = &att;
  std::vector<VkDynamicState> dyn = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  if (lines && m_wide_lines) dyn.push_back(VK_DYNAMIC_STATE_LINE_WIDTH);
  auto dy = make<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
  dy.dynamicStateCount = static_cast<std::uint32_t>(dyn.size());
  dy.pDynamicStates = dyn.data();
  auto ci = make<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
  ci.stageCount = shadow ? 1 : 2;
  ci.pStages = stages;
  ci.pVertexInputState = &vi;
  ci.pInputAssemblyState = &ia;
  ci.pViewportState = &vp;
  ci.pRasterizationState = &rs;
  ci.pMultisampleState = &ms;
  ci.pDepthStencilState = &ds;
  ci.pColorBlendState = &cb;
  ci.pDynamicState = &dy;
  ci.layout = layout;
  ci.renderPass = pass;
  VkPipeline p = VK_NULL_HANDLE;
  FIG_VK(vkCreateGraphicsPipelines(m_device, VK_NULL_HANDLE, 1, &ci, nullptr, &p));
  return p;
}

Status VulkanRenderer::createLayoutsAndPipelines() {
  auto module = [&](const std::uint32_t* code, size_t bytes, VkShaderModule& out) -> Status {
    auto ci = make<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = bytes;
    ci.pCode = code;
    FIG_VK(vkCreateShaderModule(m_device, &ci, nullptr, &out));
    return Status::ok();
  };
  FIG_RETURN_IF_ERROR(module(kMeshVertSpv, sizeof(kMeshVertSpv), m_mesh_vert));
  FIG_RETURN_IF_ERROR(module(kMeshFragSpv, sizeof(kMeshFragSpv), m_mesh_frag));
  FIG_RETURN_IF_ERROR(module(kShadowVertSpv, sizeof(kShadowVertSpv), m_shadow_vert));
  FIG_RETURN_IF_ERROR(module(kLineVertSpv, sizeof(kLineVertSpv), m_line_vert));
  FIG_RETURN_IF_ERROR(module(kLineFragSpv, sizeof(kLineFragSpv), m_line_frag));

  auto layout = [&](std::vector<VkDescriptorSetLayoutBinding> b, VkDescriptorSetLayout& out) -> Status {
    auto ci = make<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    ci.bindingCount = static_cast<std::uint32_t>(b.size());
    ci.pBindings = b.data();
    FIG_VK(vkCreateDescriptorSetLayout(m_device, &ci, nullptr, &out));
    return Status::ok();
  };
  const VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  FIG_RETURN_IF_ERROR(layout({{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, vf, nullptr},
                              {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                               VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}},
                             m_frame_layout));
  FIG_RETURN_IF_ERROR(layout({{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},
                              {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                               VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}},
                             m_mesh_layout));
  FIG_RETURN_IF_ERROR(
      layout({{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},
              {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr}},
             m_draw_layout));
  const VkDescriptorSetLayout sets[3] = {m_frame_layout, m_mesh_layout, m_draw_layout};
  VkPushConstantRange pc{vf, 0, sizeof(DrawPush)};
  auto pl = make<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  pl.setLayoutCount = 3;
  pl.pSetLayouts = sets;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &pc;
  FIG_VK(vkCreatePipelineLayout(m_device, &pl, nullptr, &m_pipeline_layout));

  const VkDescriptorPoolSize sizes[] = {
      {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 2},
      {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kMaxMeshes + 4},
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kMaxMeshes + 4},
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC, 4}};
  auto dp = make<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  dp.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;  // destroyMesh frees a mesh's set
  dp.maxSets = kMaxMeshes + 8;
  dp.poolSizeCount = 4;
  dp.pPoolSizes = sizes;
  FIG_VK(vkCreateDescriptorPool(m_device, &dp, nullptr, &m_descriptor_pool));

  // Main pass: MSAA colour + depth, resolved into the single-sample sRGB image.
  const bool msaa = m_samples != VK_SAMPLE_COUNT_1_BIT;
  std::vector<VkAttachmentDescription> atts;
  VkAttachmentDescription color{};
  color.format = kColorFormat;
  color.samples = m_samples;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color.storeOp = msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  color.finalLayout = msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  atts.push_back(color);
  VkAttachmentDescription depth = color;
  depth.format = kDepthFormat;
  depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  atts.push_back(depth);
  if (msaa) {
    VkAttachmentDescription resolve = color;
    resolve.samples = VK_SAMPLE_COUNT_1_BIT;
    resolve.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    resolve.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    resolve.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    atts.push_back(resolve);
  }
  VkAttachmentReference cref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference dref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkAttachmentReference rref{2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &cref;
  sub.pDepthStencilAttachment = &dref;
  sub.pResolveAttachments = msaa ? &rref : nullptr;
  // The dependencies are those of the depth-output pass (createDepthOutput), so that at 1x the
  // two passes stay compatible (dependencies are part of render pass compatibility).
  VkSubpassDependency deps[2]{};
  setMainPassDependencies(deps);
  auto rp = make<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
  rp.attachmentCount = static_cast<std::uint32_t>(atts.size());
  rp.pAttachments = atts.data();
  rp.subpassCount = 1;
  rp.pSubpasses = &sub;
  rp.dependencyCount = 2;
  rp.pDependencies = deps;
  FIG_VK(vkCreateRenderPass(m_device, &rp, nullptr, &m_main_pass));
  {
    // Compatible with m_main_pass (only the colour load op and initial layout differ): same
    // framebuffer and pipelines.
    atts[0].loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    atts[0].initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    FIG_VK(vkCreateRenderPass(m_device, &rp, nullptr, &m_main_load_pass));
    atts[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    atts[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  }

  // Shadow pass: depth only, left ready for sampling.
  VkAttachmentDescription sd = depth;
  sd.samples = VK_SAMPLE_COUNT_1_BIT;
  sd.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  sd.finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  VkAttachmentReference sref{0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription ssub{};
  ssub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  ssub.pDepthStencilAttachment = &sref;
  VkSubpassDependency sdeps[2]{};
  sdeps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  sdeps[0].dstSubpass = 0;
  sdeps[0].srcStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  sdeps[0].dstStageMask = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  sdeps[0].srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
  sdeps[0].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  sdeps[1].srcSubpass = 0;
  sdeps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  sdeps[1].srcStageMask = VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  sdeps[1].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  sdeps[1].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  sdeps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
  auto srp = make<VkRenderPassCreateInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO);
  srp.attachmentCount = 1;
  srp.pAttachments = &sd;
  srp.subpassCount = 1;
  srp.pSubpasses = &ssub;
  srp.dependencyCount = 2;
  srp.pDependencies = sdeps;
  FIG_VK(vkCreateRenderPass(m_device, &srp, nullptr, &m_shadow_pass));
  return createDepthOutput();
}

Status VulkanRenderer::createDepthOutput() {
  // The colour pass again, but keeping depth for readbackDepth(): at 1x the depth attachment is
  // stored (a pass compatible with m_main_pass: same pipelines, same framebuffer); at 4x sample 0
  // of each pixel is resolved into a single-sample image (Vulkan 1.2 depth/stencil resolve, mode
  // SAMPLE_ZERO, which every 1.2 device supports when it supports depth resolve at all).
  const bool msaa = m_samples != VK_SAMPLE_COUNT_1_BIT;
  auto resolve_props = make<VkPhysicalDeviceDepthStencilResolveProperties>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DEPTH_STENCIL_RESOLVE_PROPERTIES);
  auto props2 = make<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
  props2.pNext = &resolve_props;
  vkGetPhysicalDeviceProperties2(m_physical, &props2);
  m_depth_resolve_supported = !msaa || (resolve_props.supportedDepthResolveModes & VK_RESOLVE_MODE_SAMPLE_ZERO_BIT);
  if (!m_depth_resolve_supported) return Status::ok();  // readback_depth frames report it
  auto attachment = [](VkFormat format, VkSampleCountFlagBits samples, VkAttachmentLoadOp load,
                       VkAttachmentStoreOp store, VkImageLayout final_layout) {
    auto a = make<VkAttachmentDescription2>(VK_STRUCTURE_TYPE_ATTACHMENT_DESCRIPTION_2);
    a.format = format;
    a.samples = samples;
    a.loadOp = load;
    a.storeOp = store;
    a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    a.finalLayout = final_layout;
    return a;
  };
  auto reference = [](std::uint32_t index, VkImageLayout layout, VkImageAspectFlags aspect) {
    auto r = make<VkAttachmentReference2>(VK_STRUCTURE_TYPE_ATTACHMENT_REFERENCE_2);
    r.attachment = index;
    r.layout = layout;
    r.aspectMask = aspect;
    return r;
  };
  std::vector<VkAttachmentDescription2> atts = {
      attachment(kColorFormat, m_samples, VK_ATTACHMENT_LOAD_OP_CLEAR,
                 msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
                 msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL),
      attachment(kDepthFormat, m_samples, VK_ATTACHMENT_LOAD_OP_CLEAR,
                 msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
                 msaa ? VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)};
  if (msaa) {
    atts.push_back(attachment(kColorFormat, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                              VK_ATTACHMENT_STORE_OP_STORE, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL));
    atts.push_back(attachment(kDepthFormat, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                              VK_ATTACHMENT_STORE_OP_STORE, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL));
  }
  const auto cref = reference(0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_COLOR_BIT);
  const auto dref = reference(1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_DEPTH_BIT);
  const auto rref = reference(2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_COLOR_BIT);
  const auto drref = reference(3, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_DEPTH_BIT);
  auto dsr = make<VkSubpassDescriptionDepthStencilResolve>(VK_STRUCTURE_TYPE_SUBPASS_DESCRIPTION_DEPTH_STENCIL_RESOLVE);
  dsr.depthResolveMode = VK_RESOLVE_MODE_SAMPLE_ZERO_BIT;
  dsr.stencilResolveMode = VK_RESOLVE_MODE_NONE;
  dsr.pDepthStencilResolveAttachment = &drref;
  auto sub = make<VkSubpassDescription2>(VK_STRUCTURE_TYPE_SUBPASS_DESCRIPTION_2);
  sub.pNext = msaa ? &dsr : nullptr;
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &cref;
  sub.pDepthStencilAttachment = &dref;
  sub.pResolveAttachments = msaa ? &rref : nullptr;
  // As the main pass, plus: the depth (and its resolve, which runs in the colour-output stage)
  // is written before the transfer reads it.
  VkSubpassDependency2 deps[2] = {make<VkSubpassDependency2>(VK_STRUCTURE_TYPE_SUBPASS_DEPENDENCY_2),
                                  make<VkSubpassDependency2>(VK_STRUCTURE_TYPE_SUBPASS_DEPENDENCY_2)};
  setMainPassDependencies(deps);
  auto rp = make<VkRenderPassCreateInfo2>(VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO_2);
  rp.attachmentCount = static_cast<std::uint32_t>(atts.size());
  rp.pAttachments = atts.data();
  rp.subpassCount = 1;
  rp.pSubpasses = &sub;
  rp.dependencyCount = 2;
  rp.pDependencies = deps;
  FIG_VK(vkCreateRenderPass2(m_device, &rp, nullptr, &m_depth_pass));
  m_depth_pass_distinct = msaa;
  return Status::ok();
}

Result<VkPipeline> VulkanRenderer::linePipeline(bool hidden, bool depth_pass) {
  depth_pass = depth_pass && m_depth_pass_distinct;
  const std::uint32_t key = (hidden ? 1u : 0u) | (depth_pass ? 2u : 0u);
  const auto found = m_line_pipes.find(key);
  if (found != m_line_pipes.end()) return found->second;
  auto p = makePipeline(mainPass(depth_pass), m_pipeline_layout, false, true, VK_POLYGON_MODE_FILL,
                        VK_CULL_MODE_NONE, hidden ? VK_COMPARE_OP_GREATER : VK_COMPARE_OP_LESS_OR_EQUAL, false,
                        true, 0.0f);
  if (p) m_line_pipes.emplace(key, *p);
  return p;
}

PipelineVariant VulkanRenderer::variantOf(const GpuMesh& g, PipelineRole role) const {
  PipelineVariant v;
  v.role = role;
  v.host_skinned = g.host_skin;
  v.skinned = g.joint_count != 0 && !g.host_skin;
  v.morphed = g.target_count != 0 && !g.host_skin;
  if (role == PipelineRole::kMesh) {
    v.shading = static_cast<std::uint32_t>(g.material.shading);
    v.textured = g.has_texture;
    v.colored = g.has_colors;
    v.double_sided = g.material.double_sided;
  } else if (role == PipelineRole::kWire) {
    v.shading = kShadingWire;
  }
  return v;
}

Result<VkPipeline> VulkanRenderer::pipeline(const PipelineVariant& requested) {
  PipelineVariant v = requested;
  v.depth_pass = v.depth_pass && m_depth_pass_distinct && v.role != PipelineRole::kShadow;
  const auto found = m_variants.find(v.key());
  if (found != m_variants.end()) return found->second;
  SpecData spec;
  spec.shading = v.role == PipelineRole::kGround ? kShadingGround : v.shading;
  spec.textured = v.textured ? VK_TRUE : VK_FALSE;
  spec.colored = v.colored ? VK_TRUE : VK_FALSE;
  spec.double_sided = v.double_sided ? VK_TRUE : VK_FALSE;
  spec.skinned = v.skinned ? VK_TRUE : VK_FALSE;
  spec.morphed = v.morphed ? VK_TRUE : VK_FALSE;
  spec.soft_shadow = v.soft_shadow ? VK_TRUE : VK_FALSE;
  spec.unshadowed = v.unshadowed ? VK_TRUE : VK_FALSE;
  Result<VkPipeline> p = Status::internal("unset");
  switch (v.role) {
    case PipelineRole::kMesh:
      p = makePipeline(mainPass(v.depth_pass), m_pipeline_layout, false, false, VK_POLYGON_MODE_FILL,
                       v.double_sided ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT, VK_COMPARE_OP_LESS, true,
                       false, 0.0f, spec, v.host_skinned);
      break;
    case PipelineRole::kGround:
      p = makePipeline(mainPass(v.depth_pass), m_pipeline_layout, false, false, VK_POLYGON_MODE_FILL, VK_CULL_MODE_NONE,
                       VK_COMPARE_OP_LESS, true, false, 0.0f, spec);
      break;
    case PipelineRole::kWire:
      p = makePipeline(mainPass(v.depth_pass), m_pipeline_layout, false, false,
                       m_fill_non_solid ? VK_POLYGON_MODE_LINE : VK_POLYGON_MODE_FILL, VK_CULL_MODE_BACK_BIT,
                       VK_COMPARE_OP_LESS_OR_EQUAL, false, true, -1.0f, spec, v.host_skinned);
      break;
    case PipelineRole::kShadow:
      // The light's projection has no y flip, so its winding is mirrored: culling "back" faces
      // keeps the faces turned away from the light (front-face culling for shadow maps, which
      // halves the work and moves acne off the lit side).
      p = makePipeline(m_shadow_pass, m_pipeline_layout, true, false, VK_POLYGON_MODE_FILL, VK_CULL_MODE_BACK_BIT,
                       VK_COMPARE_OP_LESS, true, false, 0.0f, spec, v.host_skinned);
      break;
  }
  if (p) m_variants.emplace(v.key(), *p);
  return p;
}

Status VulkanRenderer::createShadowResources() {
  const std::uint32_t size = static_cast<std::uint32_t>(std::clamp(m_desc.shadow_map_size, 256, 8192));
  FIG_RETURN_IF_ERROR(createImage({size, size}, kDepthFormat,
                                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                  VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_DEPTH_BIT, m_shadow));
  auto fb = make<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
  fb.renderPass = m_shadow_pass;
  fb.attachmentCount = 1;
  fb.pAttachments = &m_shadow.view;
  fb.width = fb.height = size;
  fb.layers = 1;
  FIG_VK(vkCreateFramebuffer(m_device, &fb, nullptr, &m_shadow_fb));
  auto sc = make<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
  sc.magFilter = sc.minFilter = VK_FILTER_LINEAR;
  sc.addressModeU = sc.addressModeV = sc.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sc.compareEnable = VK_TRUE;
  sc.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  sc.maxLod = 0.0f;
  FIG_VK(vkCreateSampler(m_device, &sc, nullptr, &m_shadow_sampler));
  auto tc = make<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
  tc.magFilter = tc.minFilter = VK_FILTER_LINEAR;
  tc.addressModeU = tc.addressModeV = tc.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  FIG_VK(vkCreateSampler(m_device, &tc, nullptr, &m_texture_sampler));

  // Shared buffers and the frame / draw descriptor sets.
  FIG_RETURN_IF_ERROR(createBuffer(sizeof(FrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true, m_uniforms));
  FIG_RETURN_IF_ERROR(createBuffer(kArenaSize, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true, m_arena));
  const glm::vec4 zero(0.0f);
  FIG_RETURN_IF_ERROR(uploadBuffer(&zero, sizeof zero, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, m_dummy_morph));
  Rgba8Image white{1, 1, {255, 255, 255, 255}};
  FIG_RETURN_IF_ERROR(uploadTexture(white, m_white));

  auto ai = make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  ai.descriptorPool = m_descriptor_pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &m_frame_layout;
  FIG_VK(vkAllocateDescriptorSets(m_device, &ai, &m_frame_set));
  ai.pSetLayouts = &m_draw_layout;
  FIG_VK(vkAllocateDescriptorSets(m_device, &ai, &m_draw_set));
  ai.pSetLayouts = &m_mesh_layout;
  FIG_VK(vkAllocateDescriptorSets(m_device, &ai, &m_ground_set));
  VkDescriptorBufferInfo ub{m_uniforms.buffer, 0, sizeof(FrameUniforms)};
  VkDescriptorImageInfo sm{m_shadow_sampler, m_shadow.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkDescriptorBufferInfo jb{m_arena.buffer, 0, kJointRange};
  VkDescriptorBufferInfo mb{m_arena.buffer, 0, kMorphRange};
  VkDescriptorBufferInfo db{m_dummy_morph.buffer, 0, VK_WHOLE_SIZE};
  VkDescriptorImageInfo wt{m_texture_sampler, m_white.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w[6]{};
  for (auto& x : w) x.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
  w[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, m_frame_set, 0, 0, 1,
          VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, nullptr, &ub, nullptr};
  w[1] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, m_frame_set, 1, 0, 1,
          VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, &sm, nullptr, nullptr};
  w[2] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, m_draw_set, 0, 0, 1,
          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC, nullptr, &jb, nullptr};
  w[3] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, m_draw_set, 1, 0, 1,
          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC, nullptr, &mb, nullptr};
  w[4] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, m_ground_set, 0, 0, 1,
          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, nullptr, &db, nullptr};
  w[5] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, m_ground_set, 1, 0, 1,
          VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, &wt, nullptr, nullptr};
  vkUpdateDescriptorSets(m_device, 6, w, 0, nullptr);

  // Ground: a disc in XZ whose uv carries the local coordinates (the shader fades them into the
  // background by |uv| = 1). A polygon circumscribing the unit circle instead of the unit square:
  // the square's corners, 21 % of its area, are pure background and cost fragment shading.
  std::vector<Vertex> disc(kGroundSides + 1);
  std::vector<std::uint32_t> idx;
  const float outer = 1.0f / std::cos(3.14159265f / kGroundSides);
  for (std::uint32_t i = 0; i <= kGroundSides; ++i) {
    const float a = 6.2831853f * static_cast<float>(i) / kGroundSides;
    const glm::vec2 c = i == kGroundSides ? glm::vec2(0.0f) : outer * glm::vec2(std::cos(a), std::sin(a));
    Vertex& v = disc[i];
    v.position = glm::vec3(c.x, 0.0f, c.y);
    v.normal = glm::vec3(0, 1, 0);
    v.uv = c;
    v.color = glm::vec4(1.0f);
    v.weights = glm::vec4(1, 0, 0, 0);
    if (i < kGroundSides) idx.insert(idx.end(), {kGroundSides, (i + 1) % kGroundSides, i});
  }
  FIG_RETURN_IF_ERROR(uploadBuffer(disc.data(), disc.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                   m_ground_vertices));
  FIG_RETURN_IF_ERROR(uploadBuffer(idx.data(), idx.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, m_ground_indices));
  return Status::ok();
}

Status VulkanRenderer::createTargets(VkExtent2D extent) {
  m_extent = extent;
  const bool msaa = m_samples != VK_SAMPLE_COUNT_1_BIT;
  // With the cached ground the (multisampled) colour target is copied to and from m_ground_cache,
  // so it cannot be a transient attachment.
  const bool cache = !m_desc.disable_ground_cache;
  FIG_RETURN_IF_ERROR(createImage(extent, kColorFormat,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                      (msaa && !cache ? VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT
                                                      : VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT),
                                  m_samples, VK_IMAGE_ASPECT_COLOR_BIT, m_msaa_color));
  m_ground_cache_valid = false;  // the cache image itself is made by the first frame with a ground
  // At 1x the depth attachment itself is copied out for readbackDepth().
  FIG_RETURN_IF_ERROR(createImage(extent, kDepthFormat,
                                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT |
                                      (msaa ? VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT : VK_IMAGE_USAGE_TRANSFER_SRC_BIT),
                                  m_samples, VK_IMAGE_ASPECT_DEPTH_BIT, m_msaa_depth));
  std::vector<VkImageView> views = {m_msaa_color.view, m_msaa_depth.view};
  if (msaa) {
    FIG_RETURN_IF_ERROR(createImage(extent, kColorFormat,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                    VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_COLOR_BIT, m_resolved));
    views.push_back(m_resolved.view);
  }
  auto fb = make<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
  fb.renderPass = m_main_pass;
  fb.attachmentCount = static_cast<std::uint32_t>(views.size());
  fb.pAttachments = views.data();
  fb.width = extent.width;
  fb.height = extent.height;
  fb.layers = 1;
  FIG_VK(vkCreateFramebuffer(m_device, &fb, nullptr, &m_framebuffer));
  FIG_RETURN_IF_ERROR(createBuffer(static_cast<VkDeviceSize>(extent.width) * extent.height * 4,
                                   VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, m_readback));
  m_has_frame = false;
  return Status::ok();
}

void VulkanRenderer::destroyTargets() {
  if (!m_device) return;
  if (m_framebuffer) vkDestroyFramebuffer(m_device, m_framebuffer, nullptr);
  m_framebuffer = VK_NULL_HANDLE;
  if (m_depth_framebuffer) vkDestroyFramebuffer(m_device, m_depth_framebuffer, nullptr);
  m_depth_framebuffer = VK_NULL_HANDLE;
  destroyImage(m_resolved_depth);
  destroyBuffer(m_depth_readback);
  m_has_depth = false;
  destroyImage(m_msaa_color);
  destroyImage(m_msaa_depth);
  destroyImage(m_resolved);
  destroyImage(m_ground_cache);
  m_ground_cache_valid = false;
  destroyBuffer(m_readback);
}

Status VulkanRenderer::createSwapchain() {
  VkSurfaceCapabilitiesKHR caps;
  FIG_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(m_physical, m_surface, &caps));
  std::uint32_t n = 0;
  FIG_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(m_physical, m_surface, &n, nullptr));
  if (n == 0) return Status::deviceError("the window surface offers no formats (use a 24-bit display)");
  std::vector<VkSurfaceFormatKHR> formats(n);
  FIG_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(m_physical, m_surface, &n, formats.data()));
  VkSurfaceFormatKHR chosen = formats[0];
  for (const auto& f : formats) {
    if ((f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) &&
        f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
      chosen = f;
      break;
    }
  }
  m_swap_format = chosen.format;
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(m_physical, m_swap_format, &fp);
  m_swap_blit = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT) != 0;
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)) {
    return Status::unsupported("the window surface cannot be a transfer destination");
  }
  int w = 0, h = 0;
  m_window->framebufferSize(w, h);
  m_swap_request = {w, h};
  VkExtent2D extent = caps.currentExtent;
  if (extent.width == UINT32_MAX) {
    extent.width = std::clamp(static_cast<std::uint32_t>(w), caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(static_cast<std::uint32_t>(h), caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  std::uint32_t pm_count = 0;
  vkGetPhysicalDeviceSurfacePresentModesKHR(m_physical, m_surface, &pm_count, nullptr);
  std::vector<VkPresentModeKHR> modes(pm_count);
  vkGetPhysicalDeviceSurfacePresentModesKHR(m_physical, m_surface, &pm_count, modes.data());
  VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;
  if (!m_desc.vsync) {
    for (VkPresentModeKHR m : modes) {
      if (m == VK_PRESENT_MODE_MAILBOX_KHR || m == VK_PRESENT_MODE_IMMEDIATE_KHR) mode = m;
    }
  }
  auto ci = make<VkSwapchainCreateInfoKHR>(VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR);
  ci.surface = m_surface;
  ci.minImageCount = std::max(caps.minImageCount, 2u);
  if (caps.maxImageCount) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = chosen.format;
  ci.imageColorSpace = chosen.colorSpace;
  ci.imageExtent = extent;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = mode;
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = m_swapchain;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  FIG_VK(vkCreateSwapchainKHR(m_device, &ci, nullptr, &created));
  destroySwapchain();
  m_swapchain = created;
  FIG_VK(vkGetSwapchainImagesKHR(m_device, m_swapchain, &n, nullptr));
  m_swap_images.resize(n);
  FIG_VK(vkGetSwapchainImagesKHR(m_device, m_swapchain, &n, m_swap_images.data()));
  destroyTargets();
  return createTargets(extent);
}

void VulkanRenderer::destroySwapchain() {
  if (m_swapchain) vkDestroySwapchainKHR(m_device, m_swapchain, nullptr);
  m_swapchain = VK_NULL_HANDLE;
  m_swap_images.clear();
}

Status VulkanRenderer::init() {
  FIG_RETURN_IF_ERROR(createInstance());
  FIG_RETURN_IF_ERROR(pickDevice());
  if (m_desc.skinning_threads < 1 || m_desc.skinning_threads > 8) {
    return Status::invalidArgument("skinning_threads = " + std::to_string(m_desc.skinning_threads) +
                                   ": must be within 1..8");
  }
  m_host_skinning = m_desc.skinning == SkinningMode::kHost ||
                    (m_desc.skinning == SkinningMode::kAuto && m_info.is_cpu);
  FIG_RETURN_IF_ERROR(createDevice());
  FIG_RETURN_IF_ERROR(createLayoutsAndPipelines());
  FIG_RETURN_IF_ERROR(createShadowResources());
  if (m_window) return createSwapchain();
  const int w = m_desc.width > 0 ? m_desc.width : 1280;
  const int h = m_desc.height > 0 ? m_desc.height : 720;
  return resize(w, h);
}

Status VulkanRenderer::resize(int width, int height) {
  FIG_RETURN_IF_ERROR(finishFrame());
  if (m_window) return Status::invalidArgument("resize() is for offscreen renderers; windows follow their size");
  const int max_dim = static_cast<int>(m_props.limits.maxFramebufferWidth);
  if (width < 1 || height < 1 || width > max_dim || height > max_dim) {
    return Status::outOfRange("image size " + std::to_string(width) + " x " + std::to_string(height) +
                              ": must be within 1.." + std::to_string(max_dim) + " per side");
  }
  if (m_extent.width == static_cast<std::uint32_t>(width) &&
      m_extent.height == static_cast<std::uint32_t>(height) && m_framebuffer) {
    return Status::ok();
  }
  if (m_device) vkDeviceWaitIdle(m_device);
  destroyTargets();
  return createTargets({static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height)});
}

Result<MeshHandle> VulkanRenderer::createMesh(const MeshDesc& d) {
  FIG_RETURN_IF_ERROR(finishFrame());  // uploads share the frame's fence
  const size_t n = d.positions.size();
  auto sized = [n](size_t got, const char* what) -> Status {
    if (got != 0 && got != n) {
      return Status::invalidArgument(std::string("mesh ") + what + " has " + std::to_string(got) +
                                     " entries: must be 0 or one per vertex (" + std::to_string(n) + ")");
    }
    return Status::ok();
  };
  if (n == 0 || d.indices.empty()) return Status::invalidArgument("mesh has no vertices or no triangles");
  if (n > (1u << 26)) return Status::outOfRange("mesh has " + std::to_string(n) + " vertices: at most 2^26");
  FIG_RETURN_IF_ERROR(sized(d.normals.size(), "normals"));
  FIG_RETURN_IF_ERROR(sized(d.uvs.size(), "uvs"));
  FIG_RETURN_IF_ERROR(sized(d.colors.size(), "colors"));
  FIG_RETURN_IF_ERROR(sized(d.joints.size(), "joints"));
  FIG_RETURN_IF_ERROR(sized(d.weights.size(), "weights"));
  if (d.joints.size() != d.weights.size()) return Status::invalidArgument("mesh joints and weights must come together");
  if (d.indices.size() % 3) return Status::invalidArgument("mesh index count is not a multiple of 3");
  for (size_t i = 0; i < d.indices.size(); ++i) {
    if (d.indices[i] >= n) {
      return Status::invalidArgument("mesh index " + std::to_string(i) + " = " + std::to_string(d.indices[i]) +
                                     " is not below the vertex count " + std::to_string(n));
    }
  }
  const bool skinned = !d.joints.empty();
  if (skinned && (d.joint_count < 1 || d.joint_count > static_cast<int>(kMaxJoints))) {
    return Status::outOfRange("mesh joint_count = " + std::to_string(d.joint_count) + ": must be within 1.." +
                              std::to_string(kMaxJoints) + " for a skinned mesh");
  }
  for (size_t v = 0; v < d.joints.size(); ++v) {
    for (int k = 0; k < 4; ++k) {
      if (d.joints[v][k] >= d.joint_count && d.weights[v][k] > 0.0f) {
        return Status::invalidArgument("mesh vertex " + std::to_string(v) + " joint " +
                                       std::to_string(d.joints[v][k]) + " is not below joint_count " +
                                       std::to_string(d.joint_count));
      }
    }
  }
  if (d.target_positions.size() > kMaxMorphTargets) {
    return Status::outOfRange("mesh has " + std::to_string(d.target_positions.size()) +
                              " morph targets: at most " + std::to_string(kMaxMorphTargets));
  }
  if (!d.target_normals.empty() && d.target_normals.size() != d.target_positions.size()) {
    return Status::invalidArgument("mesh morph normals must be absent or given for every target");
  }
  for (size_t t = 0; t < d.target_positions.size(); ++t) {
    if (d.target_positions[t].size() != n) return Status::invalidArgument("mesh morph target " + std::to_string(t) + " needs one delta per vertex");
    if (!d.target_normals.empty() && !d.target_normals[t].empty() && d.target_normals[t].size() != n) {
      return Status::invalidArgument("mesh morph target " + std::to_string(t) + " normals need one delta per vertex");
    }
  }
  if (m_live_meshes >= kMaxMeshes) {
    return Status::outOfRange("too many meshes (at most " + std::to_string(kMaxMeshes) +
                              " alive; destroyMesh() frees one)");
  }

  GpuMesh g;
  g.vertex_count = static_cast<std::uint32_t>(n);
  g.index_count = static_cast<std::uint32_t>(d.indices.size());
  g.target_count = static_cast<std::uint32_t>(d.target_positions.size());
  g.joint_count = skinned ? static_cast<std::uint32_t>(d.joint_count) : 0;
  g.material = d.material;
  g.material.texture = nullptr;
  g.has_colors = !d.colors.empty();
  g.host_skin = m_host_skinning && (skinned || g.target_count != 0);
  g.bounds_min = g.bounds_max = d.positions[0];
  for (const glm::vec3& p : d.positions) {
    g.bounds_min = glm::min(g.bounds_min, p);
    g.bounds_max = glm::max(g.bounds_max, p);
  }
  std::vector<Vertex> verts(n);
  for (size_t i = 0; i < n; ++i) {
    Vertex& v = verts[i];
    v.position = d.positions[i];
    v.normal = d.normals.empty() ? glm::vec3(0, 1, 0) : d.normals[i];
    v.uv = d.uvs.empty() ? glm::vec2(0) : d.uvs[i];
    v.color = d.colors.empty() ? glm::vec4(1) : d.colors[i];
    v.joints = skinned ? glm::u16vec4(glm::min(glm::uvec4(d.joints[i]), glm::uvec4(d.joint_count - 1)))
                       : glm::u16vec4(0);
    v.weights = skinned ? d.weights[i] : glm::vec4(1, 0, 0, 0);
  }
  FIG_RETURN_IF_ERROR(createVertexBuffer(verts.data(), verts.size() * sizeof(Vertex), g.vertices));
  // Host skinning reads the rest vertices every frame: from the mapped buffer only where that is
  // ordinary cached memory (a CPU device), else from a host copy.
  if (!g.vertices.mapped || (g.host_skin && !m_info.is_cpu)) g.host_copy = verts;
  FIG_RETURN_IF_ERROR(uploadBuffer(d.indices.data(), d.indices.size() * 4,
                                   VK_BUFFER_USAGE_INDEX_BUFFER_BIT, g.indices));
  if (const std::vector<std::uint32_t> caster = simplifiedCaster(d.positions, d.indices); !caster.empty()) {
    FIG_RETURN_IF_ERROR(uploadBuffer(caster.data(), caster.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                     g.shadow_indices));
    g.shadow_index_count = static_cast<std::uint32_t>(caster.size());
  }
  if (g.target_count) {
    std::vector<glm::vec4> deltas(2 * n * g.target_count, glm::vec4(0.0f));
    for (size_t t = 0; t < g.target_count; ++t) {
      for (size_t v = 0; v < n; ++v) deltas[t * n + v] = glm::vec4(d.target_positions[t][v], 0.0f);
      if (!d.target_normals.empty() && !d.target_normals[t].empty()) {
        for (size_t v = 0; v < n; ++v) {
          deltas[(g.target_count + t) * n + v] = glm::vec4(d.target_normals[t][v], 0.0f);
        }
      }
    }
    if (g.host_skin) {
      g.host_morph = std::move(deltas);  // the device never reads them
    } else {
      FIG_RETURN_IF_ERROR(uploadBuffer(deltas.data(), deltas.size() * sizeof(glm::vec4),
                                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, g.morph));
    }
  }
  if (d.material.texture && !d.material.texture->empty()) {
    const Rgba8Image& t = *d.material.texture;
    if (t.pixels.size() != static_cast<size_t>(t.width) * static_cast<size_t>(t.height) * 4) {
      return Status::invalidArgument("mesh texture pixels do not match its size");
    }
    FIG_RETURN_IF_ERROR(uploadTexture(t, g.texture));
    g.has_texture = true;
  }
  auto ai = make<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  ai.descriptorPool = m_descriptor_pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &m_mesh_layout;
  FIG_VK(vkAllocateDescriptorSets(m_device, &ai, &g.set));
  VkDescriptorBufferInfo mb{g.morph.buffer ? g.morph.buffer : m_dummy_morph.buffer, 0, VK_WHOLE_SIZE};
  VkDescriptorImageInfo ti{m_texture_sampler, g.has_texture ? g.texture.view : m_white.view,
                           VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w[2] = {
      {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, g.set, 0, 0, 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
       nullptr, &mb, nullptr},
      {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, nullptr, g.set, 1, 0, 1,
       VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, &ti, nullptr, nullptr}};
  vkUpdateDescriptorSets(m_device, 2, w, 0, nullptr);
  g.live = true;
  ++m_live_meshes;
  if (!m_free_slots.empty()) {
    const std::uint32_t slot = m_free_slots.back();
    m_free_slots.pop_back();
    g.generation = m_meshes[slot].generation;
    m_meshes[slot] = std::move(g);
    return MeshHandle{handleId(slot, m_meshes[slot].generation)};
  }
  m_meshes.push_back(std::move(g));
  return MeshHandle{handleId(static_cast<std::uint32_t>(m_meshes.size() - 1), 0)};
}

std::vector<std::uint32_t> VulkanRenderer::simplifiedCaster(std::span<const glm::vec3> positions,
                                                            std::span<const std::uint32_t> indices) const {
  // Vertex clustering (Rossignac & Borrel 1993, "Multi-resolution 3D approximations for rendering
  // complex scenes"): vertices are binned on a uniform grid, each cell is represented by the
  // vertex nearest to its vertices' mean, and every triangle is re-indexed to the
  // representatives; triangles that collapse are dropped. The representatives are vertices of the
  // mesh, so the same vertex buffer, skinning and morphs serve the caster. The shadow map only
  // needs the silhouette seen from the light, at a texel of millimetres.
  constexpr size_t kMinTriangles = 8192;
  if (m_desc.shadow_caster_cells < 0 || indices.size() / 3 <= kMinTriangles) return {};
  const int cells = m_desc.shadow_caster_cells > 0 ? m_desc.shadow_caster_cells : 128;
  glm::vec3 lo(positions[0]), hi(positions[0]);
  for (const glm::vec3& p : positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const float side = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  if (!(side > 0.0f) || !std::isfinite(side)) return {};
  const float inv_cell = static_cast<float>(cells) / side;
  const glm::ivec3 dims = glm::min(glm::ivec3((hi - lo) * inv_cell) + 1, glm::ivec3(cells + 1));
  auto cellOf = [&](const glm::vec3& p) {
    const glm::ivec3 c = glm::clamp(glm::ivec3((p - lo) * inv_cell), glm::ivec3(0), dims - 1);
    return static_cast<std::uint64_t>((static_cast<std::int64_t>(c.z) * dims.y + c.y) * dims.x + c.x);
  };
  // Only referenced vertices count; cells are numbered in order of first use.
  std::vector<std::uint32_t> cell_of(positions.size(), UINT32_MAX);
  std::unordered_map<std::uint64_t, std::uint32_t> cell_index;
  std::vector<glm::dvec3> sum;
  std::vector<std::uint32_t> count;
  for (const std::uint32_t v : indices) {
    if (cell_of[v] != UINT32_MAX) continue;
    const auto [it, added] = cell_index.try_emplace(cellOf(positions[v]), static_cast<std::uint32_t>(sum.size()));
    if (added) {
      sum.emplace_back(0.0);
      count.push_back(0);
    }
    cell_of[v] = it->second;
    sum[it->second] += glm::dvec3(positions[v]);
    ++count[it->second];
  }
  std::vector<std::uint32_t> rep(sum.size(), UINT32_MAX);
  std::vector<double> best(sum.size(), 0.0);
  for (std::uint32_t v = 0; v < positions.size(); ++v) {
    const std::uint32_t c = cell_of[v];
    if (c == UINT32_MAX) continue;
    const glm::dvec3 d = glm::dvec3(positions[v]) - sum[c] / static_cast<double>(count[c]);
    const double d2 = glm::dot(d, d);
    if (rep[c] == UINT32_MAX || d2 < best[c]) {
      rep[c] = v;
      best[c] = d2;
    }
  }
  std::vector<std::uint32_t> out;
  out.reserve(indices.size() / 2);
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const std::uint32_t a = rep[cell_of[indices[t]]], b = rep[cell_of[indices[t + 1]]], c = rep[cell_of[indices[t + 2]]];
    if (a == b || b == c || a == c) continue;
    out.insert(out.end(), {a, b, c});
  }
  // Not worth a second index buffer when clustering removes little.
  if (out.empty() || out.size() * 10 > indices.size() * 9) return {};
  return out;
}

glm::vec4 VulkanRenderer::casterRect(std::span<const DrawItem> draws, const glm::mat4& light_view_proj,
                                     float map_size) const {
  const glm::vec4 whole(0.0f, 0.0f, 1.0f, 1.0f);
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (size_t i = 0; i < draws.size(); ++i) {
    // The light projection is orthographic and models are affine, so map uv = 0.5 * (M p).xy + 0.5
    // is affine in p: the image of the points' hull (host-skinned vertices: the exact footprint;
    // a static mesh's bounds) bounds the image of the mesh.
    const glm::mat4 m = light_view_proj * draws[i].model;
    if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f) return whole;
    const bool known = forEachDrawPoint(i, draws[i], [&](const glm::vec3& p) {
      const glm::vec2 c(m[0][0] * p.x + m[1][0] * p.y + m[2][0] * p.z + m[3][0],
                        m[0][1] * p.x + m[1][1] * p.y + m[2][1] * p.z + m[3][1]);
      lo = glm::min(lo, c);
      hi = glm::max(hi, c);
    });
    if (!known) return whole;
  }
  if (draws.empty()) return glm::vec4(1.0f, 1.0f, 0.0f, 0.0f);  // nothing casts: every lookup is lit
  if (!std::isfinite(lo.x) || !std::isfinite(lo.y) || !std::isfinite(hi.x) || !std::isfinite(hi.y)) return whole;
  // Clip space to map uv, widened by 3 texels: a bilinear tap reads +-1 texel, the soft filter's
  // taps sit +-0.5 texel further out, and rasterisation covers texel centres inside the triangles.
  const float pad = 3.0f / map_size;
  return glm::clamp(glm::vec4(0.5f * lo + 0.5f - pad, 0.5f * hi + 0.5f + pad), 0.0f, 1.0f);
}

VkRect2D VulkanRenderer::groundShadowBox(const FrameUniforms& u, const glm::vec4& rect, float ground_height_m) const {
  const VkRect2D whole{{0, 0}, m_extent};
  if (rect.z <= rect.x || rect.w <= rect.y) return VkRect2D{};
  // Map uv -> light clip xy = 2 uv - 1 is affine in world space (orthographic light): on the plane
  // y = h, clip = A (x, z) + c with A the light matrix's x and z columns; solve the 2 x 2 system for
  // each corner of the rectangle.
  const glm::mat4& l = u.light_view_proj;
  const glm::mat2 a(l[0][0], l[0][1], l[2][0], l[2][1]);
  const float det = glm::determinant(a);
  if (!(std::abs(det) > 1e-6f)) return whole;  // light grazing the plane
  const glm::mat2 inv = glm::inverse(a);
  const glm::vec2 c(l[1][0] * ground_height_m + l[3][0], l[1][1] * ground_height_m + l[3][1]);
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (int k = 0; k < 4; ++k) {
    const glm::vec2 uv(k & 1 ? rect.z : rect.x, k & 2 ? rect.w : rect.y);
    const glm::vec2 xz = inv * (2.0f * uv - 1.0f - c);
    const glm::vec4 clip = u.view_proj * glm::vec4(xz.x, ground_height_m, xz.y, 1.0f);
    if (!(clip.w > 1e-4f)) return whole;  // behind the camera: the quad's image is unbounded
    const glm::vec2 px = (glm::vec2(clip) / clip.w * 0.5f + 0.5f) *
                         glm::vec2(static_cast<float>(m_extent.width), static_cast<float>(m_extent.height));
    lo = glm::min(lo, px);
    hi = glm::max(hi, px);
  }
  if (!std::isfinite(lo.x) || !std::isfinite(lo.y) || !std::isfinite(hi.x) || !std::isfinite(hi.y)) return whole;
  // Two pixels of margin for rounding and for the 2 x 2 pixel quads derivatives are taken over.
  return pixelBox(lo, hi, 2.0f, m_extent);
}

GpuMesh* VulkanRenderer::findMesh(MeshHandle h) {
  const std::uint32_t slot = (h.id & 0xffffu) - 1;  // id 0 wraps to an invalid slot
  if ((h.id & 0xffffu) == 0 || slot >= m_meshes.size()) return nullptr;
  GpuMesh& g = m_meshes[slot];
  return g.live && g.generation == (h.id >> 16) ? &g : nullptr;
}

Status VulkanRenderer::updateMesh(MeshHandle mesh, const MeshUpdate& u) {
  FIG_RETURN_IF_ERROR(finishFrame());  // the frame in flight may still read the vertex buffer
  GpuMesh* g = findMesh(mesh);
  if (!g) return Status::invalidArgument("updateMesh: mesh handle " + std::to_string(mesh.id) + " is not a live mesh of this renderer");
  const size_t n = g->vertex_count;
  auto check = [n](size_t got, const char* what) -> Status {
    if (got != 0 && got != n) {
      return Status::invalidArgument(std::string("updateMesh: ") + what + " has " + std::to_string(got) +
                                     " entries: must be 0 or one per vertex (" + std::to_string(n) + ")");
    }
    return Status::ok();
  };
  FIG_RETURN_IF_ERROR(check(u.positions.size(), "positions"));
  FIG_RETURN_IF_ERROR(check(u.normals.size(), "normals"));
  FIG_RETURN_IF_ERROR(check(u.colors.size(), "colors"));
  auto finite = [](const float* f, size_t count, const char* what) -> Status {
    for (size_t i = 0; i < count; ++i) {
      if (!std::isfinite(f[i])) {
        return Status::invalidArgument(std::string("updateMesh: ") + what + " value " + std::to_string(i) +
                                       " is not finite");
      }
    }
    return Status::ok();
  };
  FIG_RETURN_IF_ERROR(finite(reinterpret_cast<const float*>(u.positions.data()), 3 * u.positions.size(), "positions"));
  FIG_RETURN_IF_ERROR(finite(reinterpret_cast<const float*>(u.normals.data()), 3 * u.normals.size(), "normals"));
  FIG_RETURN_IF_ERROR(finite(reinterpret_cast<const float*>(u.colors.data()), 4 * u.colors.size(), "colors"));
  if (u.positions.empty() && u.normals.empty() && u.colors.empty()) return Status::ok();
  // drawFrame waits for its fence, so between frames the device no longer reads the buffer: a
  // mapped (coherent) buffer is written in place, the next submission makes the writes visible.
  // With a host copy, it is written and then copied to the device (mapped or staged).
  Vertex* verts = g->host_copy.empty() ? static_cast<Vertex*>(g->vertices.mapped) : g->host_copy.data();
  for (size_t i = 0; i < u.positions.size(); ++i) verts[i].position = u.positions[i];
  if (!u.positions.empty()) {
    g->bounds_min = g->bounds_max = u.positions[0];
    for (const glm::vec3& p : u.positions) {
      g->bounds_min = glm::min(g->bounds_min, p);
      g->bounds_max = glm::max(g->bounds_max, p);
    }
  }
  for (size_t i = 0; i < u.normals.size(); ++i) verts[i].normal = u.normals[i];
  for (size_t i = 0; i < u.colors.size(); ++i) verts[i].color = u.colors[i];
  if (!g->host_copy.empty()) {
    if (g->vertices.mapped) std::memcpy(g->vertices.mapped, verts, n * sizeof(Vertex));
    else FIG_RETURN_IF_ERROR(uploadInto(verts, n * sizeof(Vertex), g->vertices));
  }
  if (!u.colors.empty()) g->has_colors = true;
  ++g->revision;
  return Status::ok();
}

Status VulkanRenderer::destroyMesh(MeshHandle mesh) {
  FIG_RETURN_IF_ERROR(finishFrame());
  GpuMesh* g = findMesh(mesh);
  if (!g) return Status::invalidArgument("destroyMesh: mesh handle " + std::to_string(mesh.id) + " is not a live mesh of this renderer");
  // Frames are complete when drawFrame returns; the wait covers uploads and a windowed present.
  FIG_VK(vkDeviceWaitIdle(m_device));
  destroyBuffer(g->vertices);
  destroyBuffer(g->indices);
  destroyBuffer(g->shadow_indices);
  destroyBuffer(g->morph);
  destroyImage(g->texture);
  if (g->set) FIG_VK(vkFreeDescriptorSets(m_device, m_descriptor_pool, 1, &g->set));
  const std::uint16_t next_generation = static_cast<std::uint16_t>(g->generation + 1);
  *g = GpuMesh{};
  g->generation = next_generation;
  m_free_slots.push_back((mesh.id & 0xffffu) - 1);
  --m_live_meshes;
  return Status::ok();
}

Status VulkanRenderer::setLines(std::span<const LineStrip> lines) {
  FIG_RETURN_IF_ERROR(finishFrame());  // the line buffer is rewritten below
  std::vector<LineVertex> verts;
  for (const LineStrip& s : lines) {
    const size_t n = s.points.size();
    if (n < 2) continue;
    for (size_t i = 0; i + 1 < n + (s.closed ? 1 : 0); ++i) {
      const glm::vec3& a = s.points[i];
      const glm::vec3& b = s.points[(i + 1) % n];
      if (!std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z)) {
        return Status::invalidArgument("line strip point is not finite");
      }
      verts.push_back({a, s.color});
      verts.push_back({b, s.color});
    }
  }
  vkDeviceWaitIdle(m_device);
  destroyBuffer(m_lines);
  m_line_vertex_count = static_cast<std::uint32_t>(verts.size());
  m_lines_min = glm::vec3(std::numeric_limits<float>::max());
  m_lines_max = -m_lines_min;
  for (const LineVertex& v : verts) {
    m_lines_min = glm::min(m_lines_min, v.position);
    m_lines_max = glm::max(m_lines_max, v.position);
  }
  if (verts.empty()) return Status::ok();
  FIG_RETURN_IF_ERROR(createBuffer(verts.size() * sizeof(LineVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true, m_lines));
  std::memcpy(m_lines.mapped, verts.data(), verts.size() * sizeof(LineVertex));
  return Status::ok();
}

bool VulkanRenderer::groundCacheBox(const FrameDesc& frame, std::span<const DrawItem> draws,
                                    const glm::mat4& view_proj, VkRect2D& redraw) const {
  // With the eye above the plane y = h, the segment from the eye to any point at or above it
  // stays above the plane (both ends are, and the half-space is convex), so no ground pixel lies
  // in front of that point: there, meshes drawn over the ground give the image of the ground
  // depth-tested after them. Only fragments below the plane can be hidden by the ground; they
  // project inside the screen box of the world box (drawn geometry's bounds, y <= h).
  redraw = VkRect2D{};
  if (frame.projection[2][3] == 0.0f) return false;  // orthographic: no eye point
  const float h = frame.ground_height_m;
  const glm::mat4 inv_view = glm::inverse(frame.view);
  if (!(inv_view[3][1] > h)) return false;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  bool below = false;
  auto addBox = [&](const glm::vec3& bmin, const glm::vec3& bmax) {
    if (bmin.y >= h) return;
    below = true;
    lo = glm::min(lo, bmin);
    hi = glm::max(hi, glm::vec3(bmax.x, std::min(bmax.y, h), bmax.z));
  };
  if (frame.lines && m_line_vertex_count) addBox(m_lines_min, m_lines_max);
  for (size_t i = 0; i < draws.size(); ++i) {
    const glm::mat4& m = draws[i].model;
    if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f) return false;
    glm::vec3 bmin(std::numeric_limits<float>::max()), bmax(-std::numeric_limits<float>::max());
    const bool known = forEachDrawPoint(i, draws[i], [&](const glm::vec3& p) {
      const glm::vec3 w(m * glm::vec4(p, 1.0f));
      bmin = glm::min(bmin, w);
      bmax = glm::max(bmax, w);
    });
    if (!known) return false;
    if (!std::isfinite(bmin.x + bmin.y + bmin.z + bmax.x + bmax.y + bmax.z)) return false;
    addBox(bmin, bmax);
  }
  if (!below) return true;
  const VkRect2D whole{{0, 0}, m_extent};
  glm::vec2 plo(std::numeric_limits<float>::max()), phi(-std::numeric_limits<float>::max());
  for (int k = 0; k < 8; ++k) {
    const glm::vec4 c = view_proj * glm::vec4(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z, 1.0f);
    if (!(c.w > 1e-4f)) {  // behind the camera: the whole image
      redraw = whole;
      return true;
    }
    const glm::vec2 px((0.5f * c.x / c.w + 0.5f) * static_cast<float>(m_extent.width),
                       (0.5f * c.y / c.w + 0.5f) * static_cast<float>(m_extent.height));
    plo = glm::min(plo, px);
    phi = glm::max(phi, px);
  }
  // One pixel of margin for rasterisation at the box's edges.
  redraw = pixelBox(plo, phi, 1.0f, m_extent);
  return true;
}

void VulkanRenderer::recordFrame(VkCommandBuffer cmd, const FrameDesc& frame,
                                 std::span<const DrawItem> draws,
                                 const std::vector<std::array<VkPipeline, 3>>& pipes, VkPipeline ground_pipe,
                                 VkPipeline ground_lit_pipe, const VkRect2D& shadow_box, bool shadow_pass,
                                 GroundCache ground_cache, const VkRect2D& ground_redraw,
                                 const std::vector<std::uint32_t>& joint_offsets,
                                 const std::vector<std::uint32_t>& morph_offsets,
                                 const std::vector<std::uint32_t>& morph_counts) {
  const VkDeviceSize zero = 0;
  auto bindMesh = [&](const GpuMesh& g, size_t i) {
    if (g.host_skin) {
      const VkBuffer buffers[2] = {g.vertices.buffer, m_skinned[i].buffer};
      const VkDeviceSize offsets[2] = {0, 0};
      vkCmdBindVertexBuffers(cmd, 0, 2, buffers, offsets);
    } else {
      vkCmdBindVertexBuffers(cmd, 0, 1, &g.vertices.buffer, &zero);
    }
    vkCmdBindIndexBuffer(cmd, g.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    const std::uint32_t offsets[2] = {joint_offsets[i], morph_offsets[i]};
    const VkDescriptorSet sets[3] = {m_frame_set, g.set, m_draw_set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout, 0, 3, sets, 2, offsets);
  };
  auto push = [&](const GpuMesh& g, const DrawItem& d, size_t i, std::uint32_t kind) {
    DrawPush p{};
    p.model = d.model;
    p.base_color = g.material.base_color;
    p.params = glm::vec4(g.material.roughness, g.material.metallic, 1.0f, 0.0f);
    std::uint32_t bits = 0;
    if (g.joint_count) bits |= kFlagSkinned;
    if (g.has_texture) bits |= kFlagTexture;
    if (g.has_colors) bits |= kFlagColors;
    if (g.material.double_sided) bits |= kFlagDoubleSided;
    if (kind == 0) kind = static_cast<std::uint32_t>(g.material.shading);
    p.flags = glm::uvec4(kind, bits, morph_counts[i], g.vertex_count);
    p.counts = glm::uvec4(g.target_count, 0, 0, 0);
    vkCmdPushConstants(cmd, m_pipeline_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                       0, sizeof p, &p);
  };
  auto groundPush = [&]() {
    DrawPush p{};
    p.model = glm::translate(glm::mat4(1.0f), glm::vec3(frame.ground_center.x, frame.ground_height_m,
                                                         frame.ground_center.z)) *
              glm::scale(glm::mat4(1.0f), glm::vec3(frame.ground_radius_m, 1.0f, frame.ground_radius_m));
    p.base_color = glm::vec4(0.62f, 0.63f, 0.65f, 1.0f);
    p.params = glm::vec4(0.9f, 0.0f, 1.0f, 0.0f);
    p.flags = glm::uvec4(kShadingGround, 0, 0, kGroundSides + 1);
    vkCmdPushConstants(cmd, m_pipeline_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                       0, sizeof p, &p);
  };

  // Shadow pass (skipped when the map from an earlier frame is still valid).
  if (shadow_pass) {
    const std::uint32_t size = static_cast<std::uint32_t>(std::clamp(m_desc.shadow_map_size, 256, 8192));
    VkClearValue clear{};
    clear.depthStencil = {1.0f, 0};
    auto rb = make<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
    rb.renderPass = m_shadow_pass;
    rb.framebuffer = m_shadow_fb;
    rb.renderArea = {{0, 0}, {size, size}};
    rb.clearValueCount = 1;
    rb.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport vp{0, 0, static_cast<float>(size), static_cast<float>(size), 0, 1};
    VkRect2D sc{{0, 0}, {size, size}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    for (size_t i = 0; i < draws.size(); ++i) {
      const GpuMesh& g = meshOf(draws[i].mesh);
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes[i][2]);
      bindMesh(g, i);
      push(g, draws[i], i, 0);
      if (g.shadow_index_count) {
        vkCmdBindIndexBuffer(cmd, g.shadow_indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexed(cmd, g.shadow_index_count, 1, 0, 0, 0);
      } else {
        vkCmdDrawIndexed(cmd, g.index_count, 1, 0, 0, 0);
      }
    }
    vkCmdEndRenderPass(cmd);
  }

  // Colour pass.
  VkClearValue clears[4]{};
  clears[0].color = {{frame.background.r, frame.background.g, frame.background.b, 1.0f}};
  clears[1].depthStencil = {1.0f, 0};
  clears[2].color = clears[0].color;
  clears[3].depthStencil = clears[1].depthStencil;
  auto groundBindings = [&]() {
    vkCmdBindVertexBuffers(cmd, 0, 1, &m_ground_vertices.buffer, &zero);
    vkCmdBindIndexBuffer(cmd, m_ground_indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    const std::uint32_t offsets[2] = {0, 0};
    const VkDescriptorSet sets[3] = {m_frame_set, m_ground_set, m_draw_set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout, 0, 3, sets, 2, offsets);
    groundPush();
  };
  auto imageBarrier = [&](VkImage image, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags src_stage,
                          VkAccessFlags src_access, VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
    auto b = make<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
  };
  const VkImageCopy whole_image{{VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1}, {0, 0, 0}, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                {0, 0, 0}, {m_extent.width, m_extent.height, 1}};
  const VkPipelineStageFlags color_out = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  const VkAccessFlags color_rw = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  if (ground_cache == GroundCache::kBuild) {
    // The background and the whole ground without shadow, kept for the next frames: a colour
    // pass of its own, copied into m_ground_cache; the colour pass below then loads it.
    auto gb = make<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
    gb.renderPass = m_main_pass;
    gb.framebuffer = m_framebuffer;
    gb.renderArea = {{0, 0}, m_extent};
    gb.clearValueCount = m_samples == VK_SAMPLE_COUNT_1_BIT ? 2 : 3;
    gb.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &gb, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport gvp{0, 0, static_cast<float>(m_extent.width), static_cast<float>(m_extent.height), 0, 1};
    const VkRect2D gsc{{0, 0}, m_extent};
    vkCmdSetViewport(cmd, 0, 1, &gvp);
    vkCmdSetScissor(cmd, 0, 1, &gsc);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ground_lit_pipe);
    groundBindings();
    vkCmdDrawIndexed(cmd, 3 * kGroundSides, 1, 0, 0, 0);
    vkCmdEndRenderPass(cmd);
    if (m_samples != VK_SAMPLE_COUNT_1_BIT) {  // 1x: already TRANSFER_SRC_OPTIMAL (final layout)
      imageBarrier(m_msaa_color.image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                   color_out, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                   VK_ACCESS_TRANSFER_READ_BIT);
    }
    imageBarrier(m_ground_cache.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    vkCmdCopyImage(cmd, m_msaa_color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m_ground_cache.image,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &whole_image);
    imageBarrier(m_ground_cache.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_TRANSFER_READ_BIT);
    imageBarrier(m_msaa_color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, 0, color_out, color_rw);
  } else if (ground_cache == GroundCache::kReuse) {
    // The previous frame's readback copy and blits read the target: an execution dependency on
    // the transfer stage before it is overwritten.
    imageBarrier(m_msaa_color.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT | color_out, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    vkCmdCopyImage(cmd, m_ground_cache.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m_msaa_color.image,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &whole_image);
    imageBarrier(m_msaa_color.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, color_out, color_rw);
  }
  auto rb = make<VkRenderPassBeginInfo>(VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO);
  rb.renderPass = ground_cache == GroundCache::kOff ? m_cur_pass : m_main_load_pass;
  rb.framebuffer = m_cur_framebuffer;
  rb.renderArea = {{0, 0}, m_extent};
  rb.clearValueCount = m_samples == VK_SAMPLE_COUNT_1_BIT ? 2 : m_cur_framebuffer == m_depth_framebuffer ? 4 : 3;
  rb.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport vp{0, 0, static_cast<float>(m_extent.width), static_cast<float>(m_extent.height), 0, 1};
  VkRect2D sc{{0, 0}, m_extent};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  for (size_t i = 0; i < draws.size(); ++i) {
    const GpuMesh& g = meshOf(draws[i].mesh);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes[i][0]);
    bindMesh(g, i);
    push(g, draws[i], i, 0);
    vkCmdDrawIndexed(cmd, g.index_count, 1, 0, 0, 0);
  }
  if (frame.ground) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ground_pipe);
    groundBindings();
    // lavapipe runs the masked shadow lookup on every ground pixel, so the disc is drawn with it
    // only inside the box where a caster's shadow can fall, and with the variant without it in
    // the (up to four) bands around the box; outside, the lookup returned exactly 1.
    const std::int32_t w = static_cast<std::int32_t>(m_extent.width), h = static_cast<std::int32_t>(m_extent.height);
    const std::int32_t x0 = shadow_box.offset.x, y0 = shadow_box.offset.y;
    const std::int32_t x1 = x0 + static_cast<std::int32_t>(shadow_box.extent.width);
    const std::int32_t y1 = y0 + static_cast<std::int32_t>(shadow_box.extent.height);
    auto drawIn = [&](std::int32_t ax, std::int32_t ay, std::int32_t bx, std::int32_t by) {
      if (bx <= ax || by <= ay) return;
      const VkRect2D r{{ax, ay}, {static_cast<std::uint32_t>(bx - ax), static_cast<std::uint32_t>(by - ay)}};
      vkCmdSetScissor(cmd, 0, 1, &r);
      vkCmdDrawIndexed(cmd, 3 * kGroundSides, 1, 0, 0, 0);
    };
    if (x1 > x0 && y1 > y0) drawIn(x0, y0, x1, y1);
    // Around the box without the lookup: in the whole image, or with the cached ground (the
    // target already holds it) only where geometry below the ground plane may show through.
    std::int32_t ox0 = 0, oy0 = 0, ox1 = w, oy1 = h;
    if (ground_cache != GroundCache::kOff) {
      ox0 = ground_redraw.offset.x;
      oy0 = ground_redraw.offset.y;
      ox1 = ox0 + static_cast<std::int32_t>(ground_redraw.extent.width);
      oy1 = oy0 + static_cast<std::int32_t>(ground_redraw.extent.height);
    }
    if (ground_lit_pipe != VK_NULL_HANDLE && ox1 > ox0 && oy1 > oy0) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ground_lit_pipe);
      if (x1 > x0 && y1 > y0) {
        // The outer box less the shadow box: up to four bands.
        drawIn(ox0, oy0, ox1, std::min(y0, oy1));
        drawIn(ox0, std::max(y1, oy0), ox1, oy1);
        drawIn(ox0, std::max(y0, oy0), std::min(x0, ox1), std::min(y1, oy1));
        drawIn(std::max(x1, ox0), std::max(y0, oy0), ox1, std::min(y1, oy1));
      } else {
        drawIn(ox0, oy0, ox1, oy1);
      }
    }
    vkCmdSetScissor(cmd, 0, 1, &sc);
  }
  for (size_t i = 0; i < draws.size(); ++i) {
    if (!draws[i].wireframe) continue;
    const GpuMesh& g = meshOf(draws[i].mesh);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes[i][1]);
    bindMesh(g, i);
    push(g, draws[i], i, kShadingWire);
    vkCmdDrawIndexed(cmd, g.index_count, 1, 0, 0, 0);
  }
  if (frame.lines && m_line_vertex_count) {
    const std::uint32_t offsets[2] = {0, 0};
    const VkDescriptorSet sets[3] = {m_frame_set, m_ground_set, m_draw_set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout, 0, 3, sets, 2, offsets);
    vkCmdBindVertexBuffers(cmd, 0, 1, &m_lines.buffer, &zero);
    for (int pass = 0; pass < 2; ++pass) {
      // Hidden parts first, faint; then the visible parts at full strength.
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pass == 0 ? m_cur_line[1] : m_cur_line[0]);
      if (m_wide_lines) vkCmdSetLineWidth(cmd, pass == 0 ? 1.0f : 2.0f);
      DrawPush p{};
      p.model = glm::mat4(1.0f);
      p.params = glm::vec4(0.0f, 0.0f, pass == 0 ? 0.3f : 1.0f, 0.0f);
      vkCmdPushConstants(cmd, m_pipeline_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                         0, sizeof p, &p);
      vkCmdDraw(cmd, m_line_vertex_count, 1, 0, 0);
    }
  }
  vkCmdEndRenderPass(cmd);
}

Status VulkanRenderer::submitFrame(const FrameDesc& frame, std::span<const DrawItem> draws) {
  // The previous frame's command buffer, uniforms, arena and host-skinned buffers are reused.
  FIG_RETURN_IF_ERROR(finishFrame());
  // Validate the draws before touching anything.
  for (size_t i = 0; i < draws.size(); ++i) {
    const DrawItem& d = draws[i];
    const GpuMesh* found = findMesh(d.mesh);
    if (!found) {
      return Status::invalidArgument("draw " + std::to_string(i) + " mesh handle " + std::to_string(d.mesh.id) +
                                     " is not a live mesh of this renderer");
    }
    const GpuMesh& g = *found;
    if (g.joint_count && d.joint_matrices.size() != g.joint_count) {
      return Status::invalidArgument("draw " + std::to_string(i) + " has " +
                                     std::to_string(d.joint_matrices.size()) +
                                     " joint matrices: its skinned mesh needs " + std::to_string(g.joint_count));
    }
    if (!d.morph_weights.empty() && d.morph_weights.size() != g.target_count) {
      return Status::invalidArgument("draw " + std::to_string(i) + " has " +
                                     std::to_string(d.morph_weights.size()) + " morph weights for " +
                                     std::to_string(g.target_count) + " targets");
    }
  }
  if (frame.lights.size() > 2) return Status::invalidArgument("at most 2 lights (got " + std::to_string(frame.lights.size()) + ")");
  const bool want_depth = frame.readback_depth;
  if (want_depth && !m_depth_resolve_supported) {
    return Status::unsupported("readback_depth: the device cannot resolve a multisampled depth buffer "
                               "(VK_RESOLVE_MODE_SAMPLE_ZERO_BIT); use msaa_samples = 1");
  }
  if (want_depth) FIG_RETURN_IF_ERROR(createDepthTargets());
  // Shadow filter: how many pixels a shadow texel covers at the shadow centre (orthographic light
  // frustum 2 r wide over the map; the camera's pixels per metre at the centre's view depth).
  bool soft_shadow = m_desc.shadow_filter == ShadowFilter::kSoft;
  if (m_desc.shadow_filter == ShadowFilter::kAuto) {
    const float texel_m = 2.0f * std::max(frame.shadow_radius_m, 0.05f) /
                          static_cast<float>(std::clamp(m_desc.shadow_map_size, 256, 8192));
    float px_per_m = 0.5f * static_cast<float>(m_extent.height) * std::abs(frame.projection[1][1]);
    if (frame.projection[2][3] != 0.0f) {  // perspective: divide by the view depth
      const float depth = -(frame.view * glm::vec4(frame.shadow_center, 1.0f)).z;
      px_per_m = depth > 1e-3f ? px_per_m / depth : 0.0f;
    }
    soft_shadow = texel_m * px_per_m > 1.5f;
  }
  // Pipelines per draw (colour, wireframe, shadow), created on first use.
  std::vector<std::array<VkPipeline, 3>> pipes(draws.size());
  for (size_t i = 0; i < draws.size(); ++i) {
    const GpuMesh& g = meshOf(draws[i].mesh);
    PipelineVariant mv = variantOf(g, PipelineRole::kMesh);
    mv.depth_pass = want_depth;
    mv.soft_shadow = soft_shadow;
    FIG_ASSIGN_OR_RETURN(pipes[i][0], pipeline(mv));
    if (draws[i].wireframe) {
      PipelineVariant wv = variantOf(g, PipelineRole::kWire);
      wv.depth_pass = want_depth;
      FIG_ASSIGN_OR_RETURN(pipes[i][1], pipeline(wv));
    }
    FIG_ASSIGN_OR_RETURN(pipes[i][2], pipeline(variantOf(g, PipelineRole::kShadow)));
  }
  VkPipeline ground_pipe = VK_NULL_HANDLE;
  if (frame.ground) {
    PipelineVariant gv;
    gv.role = PipelineRole::kGround;
    gv.depth_pass = want_depth;
    gv.soft_shadow = soft_shadow;
    FIG_ASSIGN_OR_RETURN(ground_pipe, pipeline(gv));
  }
  if (frame.lines && m_line_vertex_count) {
    FIG_ASSIGN_OR_RETURN(m_cur_line[0], linePipeline(false, want_depth));
    FIG_ASSIGN_OR_RETURN(m_cur_line[1], linePipeline(true, want_depth));
  }
  m_cur_pass = want_depth ? m_depth_pass : m_main_pass;
  m_cur_framebuffer = want_depth && m_depth_pass_distinct ? m_depth_framebuffer : m_framebuffer;

  VkExtent2D swap_extent = m_extent;
  std::uint32_t image_index = 0;
  if (m_window) {
    int w = 0, h = 0;
    m_window->framebufferSize(w, h);
    if (w == 0 || h == 0) return Status::ok();  // minimised: nothing to present
    if (glm::ivec2(w, h) != m_swap_request) {
      vkDeviceWaitIdle(m_device);
      FIG_RETURN_IF_ERROR(createSwapchain());
    }
    VkResult r = vkAcquireNextImageKHR(m_device, m_swapchain, UINT64_MAX, m_acquired, VK_NULL_HANDLE, &image_index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      vkDeviceWaitIdle(m_device);
      return createSwapchain();
    }
    if (r != VK_SUBOPTIMAL_KHR) FIG_RETURN_IF_ERROR(vk::check(r, "vkAcquireNextImageKHR"));
    swap_extent = m_extent;
  }

  // Per-frame uniforms.
  FrameUniforms u{};
  u.view_proj = frame.projection * frame.view;
  std::vector<Light> lights = frame.lights;
  if (lights.empty()) {
    lights.push_back(Light{});
    Light fill;
    fill.direction = glm::vec3(-0.6f, 0.35f, 0.5f);
    fill.color = glm::vec3(0.75f, 0.82f, 1.0f);
    fill.intensity = 0.5f;
    lights.push_back(fill);
  }
  for (size_t i = 0; i < 2; ++i) {
    if (i < lights.size()) {
      const glm::vec3 dir = glm::length(lights[i].direction) > 0 ? glm::normalize(lights[i].direction)
                                                                  : glm::vec3(0, 1, 0);
      u.light_dir[i] = glm::vec4(dir, lights[i].intensity);
      u.light_color[i] = glm::vec4(lights[i].color, 1.0f);
    }
  }
  {
    // Orthographic light frustum around the shadowed sphere (centre, radius).
    const glm::vec3 dir = glm::vec3(u.light_dir[0]);
    const float r = std::max(frame.shadow_radius_m, 0.05f);
    const glm::vec3 up = std::abs(dir.y) > 0.95f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
    const glm::mat4 view = glm::lookAt(frame.shadow_center + dir * (2.0f * r), frame.shadow_center, up);
    const glm::mat4 proj = glm::orthoRH_ZO(-r, r, -r, r, 0.0f, 4.0f * r);
    u.light_view_proj = proj * view;
  }
  // The shadow map depends only on the light's projection and on what is drawn where: skip its
  // pass when none of that changed since the map was rendered (static scenes, orbiting cameras).
  std::vector<std::uint8_t> shadow_key;
  auto addKey = [&shadow_key](const void* data, size_t bytes) { appendKey(shadow_key, data, bytes); };
  addKey(&u.light_view_proj, sizeof u.light_view_proj);
  for (const DrawItem& d : draws) {
    const std::uint32_t head[4] = {d.mesh.id, meshOf(d.mesh).revision,
                                   static_cast<std::uint32_t>(d.joint_matrices.size()),
                                   static_cast<std::uint32_t>(d.morph_weights.size())};
    addKey(head, sizeof head);
    addKey(&d.model, sizeof d.model);
    addKey(d.joint_matrices.data(), d.joint_matrices.size_bytes());
    addKey(d.morph_weights.data(), d.morph_weights.size_bytes());
  }
  const bool shadow_pass = !m_shadow_valid || shadow_key != m_shadow_key;
  const float shadow_size = static_cast<float>(std::clamp(m_desc.shadow_map_size, 256, 8192));
  u.eye = glm::vec4(frame.eye, 1.0f);
  u.ambient = glm::vec4(frame.ambient, 0.85f);
  u.ground = glm::vec4(frame.ground_height_m, frame.ground_radius_m, 1.0f / shadow_size, 0.0f);
  u.background = glm::vec4(frame.background, 1.0f);
  u.wire_color = frame.wire_color;
  u.studio = glm::vec4(std::max(frame.camera_fill, 0.0f), std::max(frame.rim, 0.0f), 0.0f, 0.0f);

  // Host skinning (SkinningMode): each skinned or morphed draw gets its own vertex buffer of
  // deformed positions and normals, which both passes then read as a static mesh.
  std::uint64_t host_skinned_vertices = 0;
  for (size_t i = 0; i < draws.size(); ++i) {
    const DrawItem& d = draws[i];
    const GpuMesh& g = meshOf(d.mesh);
    if (!g.host_skin) continue;
    if (m_skinned.size() <= i) m_skinned.resize(i + 1);
    const VkDeviceSize bytes = static_cast<VkDeviceSize>(g.vertex_count) * sizeof(SkinnedVertex);
    if (m_skinned[i].size < bytes) {
      destroyBuffer(m_skinned[i]);  // the previous frame has completed (fence wait)
      FIG_RETURN_IF_ERROR(createBuffer(bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true, m_skinned[i]));
    }
    std::vector<ActiveMorph> active;
    for (size_t t = 0; t < d.morph_weights.size(); ++t) {
      const float w = d.morph_weights[t];
      if (!std::isfinite(w)) return Status::invalidArgument("draw " + std::to_string(i) + " morph weight is not finite");
      if (w != 0.0f) active.push_back({static_cast<std::uint32_t>(t), w});
    }
    SkinSource src;
    src.base = reinterpret_cast<const std::uint8_t*>(g.host_copy.empty() ? g.vertices.mapped : g.host_copy.data());
    src.stride = sizeof(Vertex);
    src.position_offset = offsetof(Vertex, position);
    src.normal_offset = offsetof(Vertex, normal);
    src.joints_offset = offsetof(Vertex, joints);
    src.weights_offset = offsetof(Vertex, weights);
    src.vertex_count = g.vertex_count;
    src.skinned = g.joint_count != 0;
    src.morph = g.host_morph.data();
    src.target_count = g.target_count;
    skinMesh(src, d.joint_matrices, active, m_desc.skinning_threads, static_cast<SkinnedVertex*>(m_skinned[i].mapped));
    host_skinned_vertices += g.vertex_count;
  }
  // Where the shadow map can hold a caster's depth: outside this rectangle it is the cleared far
  // plane, so receivers there skip the lookup (the ground disc is mostly outside it).
  const glm::vec4 shadow_rect = shadow_pass ? casterRect(draws, u.light_view_proj, shadow_size) : m_shadow_rect;
  u.shadow_rect = shadow_rect;
  std::memcpy(m_uniforms.mapped, &u, sizeof u);

  // Per-draw joint matrices and active morph weights into the arena.
  const VkDeviceSize align = std::max<VkDeviceSize>(m_props.limits.minStorageBufferOffsetAlignment, 16);
  VkDeviceSize cursor = 0;
  std::vector<std::uint32_t> joint_offsets(draws.size(), 0), morph_offsets(draws.size(), 0),
      morph_counts(draws.size(), 0);
  auto* arena = static_cast<std::uint8_t*>(m_arena.mapped);
  for (size_t i = 0; i < draws.size(); ++i) {
    const DrawItem& d = draws[i];
    const GpuMesh& g = meshOf(d.mesh);
    if (g.joint_count && !g.host_skin) {
      cursor = (cursor + align - 1) / align * align;
      if (cursor + kJointRange > kArenaSize) return Status::outOfRange("too many skinned draws in one frame");
      std::memcpy(arena + cursor, d.joint_matrices.data(), d.joint_matrices.size_bytes());
      joint_offsets[i] = static_cast<std::uint32_t>(cursor);
      cursor += d.joint_matrices.size_bytes();
    }
    std::vector<glm::uvec2> active;
    for (size_t t = 0; t < d.morph_weights.size(); ++t) {
      const float w = d.morph_weights[t];
      if (!std::isfinite(w)) return Status::invalidArgument("draw " + std::to_string(i) + " morph weight is not finite");
      if (w != 0.0f) {
        std::uint32_t bits;
        std::memcpy(&bits, &w, 4);
        active.emplace_back(static_cast<std::uint32_t>(t), bits);
      }
    }
    cursor = (cursor + align - 1) / align * align;
    if (cursor + kMorphRange > kArenaSize) return Status::outOfRange("too many morphed draws in one frame");
    if (!active.empty()) std::memcpy(arena + cursor, active.data(), active.size() * sizeof(glm::uvec2));
    morph_offsets[i] = static_cast<std::uint32_t>(cursor);
    morph_counts[i] = static_cast<std::uint32_t>(active.size());
    cursor += std::max<size_t>(active.size() * sizeof(glm::uvec2), 8);
  }
  // The dynamic descriptors cover a fixed range: keep it inside the buffer for every offset.
  for (size_t i = 0; i < draws.size(); ++i) {
    if (joint_offsets[i] + kJointRange > kArenaSize) joint_offsets[i] = 0;
  }

  // The cached ground's image (a colour target's worth of memory, ~15 MB at 1280 x 720 4x) only for
  // a renderer that draws a ground; destroyTargets drops it with the targets it copies.
  if (frame.ground && !want_depth && !m_desc.disable_ground_cache && !m_ground_cache.image) {
    FIG_RETURN_IF_ERROR(createImage(m_extent, kColorFormat,
                                    VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                        VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                    m_samples, VK_IMAGE_ASPECT_COLOR_BIT, m_ground_cache));
  }
  FIG_VK(vkResetCommandBuffer(m_cmd, 0));
  auto bi = make<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  FIG_VK(vkBeginCommandBuffer(m_cmd, &bi));
  const VkRect2D shadow_box = frame.ground ? groundShadowBox(u, shadow_rect, frame.ground_height_m) : VkRect2D{};
  // The cached ground (RendererDesc::disable_ground_cache; at 1x and 4x): its key is everything the unshadowed
  // ground's pixels depend on (camera, lights, ambient, background, ground placement, size).
  GroundCache ground_cache = GroundCache::kOff;
  std::vector<std::uint8_t> ground_key;  // set when this frame builds the cache
  VkRect2D ground_redraw{};
  if (frame.ground && m_ground_cache.image && !want_depth && groundCacheBox(frame, draws, u.view_proj, ground_redraw)) {
    FrameUniforms k = u;
    k.light_view_proj = glm::mat4(0.0f);
    k.shadow_rect = glm::vec4(0.0f);
    std::vector<std::uint8_t> key;
    appendKey(key, &k, sizeof k);
    appendKey(key, &frame.ground_center, sizeof frame.ground_center);
    appendKey(key, &frame.ground_height_m, sizeof frame.ground_height_m);
    appendKey(key, &frame.ground_radius_m, sizeof frame.ground_radius_m);
    ground_cache = m_ground_cache_valid && key == m_ground_key ? GroundCache::kReuse : GroundCache::kBuild;
    if (ground_cache == GroundCache::kBuild) {
      // Valid again only once this frame's commands have run (finishFrame), as the shadow map's key:
      // a failure before or at submit must not leave a key for an image nobody wrote.
      ground_key = std::move(key);
      m_ground_cache_valid = false;
    }
  }
  VkPipeline ground_lit_pipe = VK_NULL_HANDLE;
  if (frame.ground && (ground_cache != GroundCache::kOff || shadow_box.extent.width < m_extent.width ||
                       shadow_box.extent.height < m_extent.height)) {
    PipelineVariant gv;
    gv.role = PipelineRole::kGround;
    gv.depth_pass = want_depth;
    gv.unshadowed = true;
    FIG_ASSIGN_OR_RETURN(ground_lit_pipe, pipeline(gv));
  }
  recordFrame(m_cmd, frame, draws, pipes, ground_pipe, ground_lit_pipe, shadow_box, shadow_pass, ground_cache,
              ground_redraw, joint_offsets, morph_offsets, morph_counts);
  const VkImage resolved = m_samples != VK_SAMPLE_COUNT_1_BIT ? m_resolved.image : m_msaa_color.image;
  const bool want_readback = frame.readback;
  if (want_readback) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {m_extent.width, m_extent.height, 1};
    vkCmdCopyImageToBuffer(m_cmd, resolved, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m_readback.buffer, 1, &region);
    auto bb = make<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    bb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    bb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    bb.buffer = m_readback.buffer;
    bb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(m_cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1,
                         &bb, 0, nullptr);
  }
  if (want_depth) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
    region.imageExtent = {m_extent.width, m_extent.height, 1};
    vkCmdCopyImageToBuffer(m_cmd, m_depth_pass_distinct ? m_resolved_depth.image : m_msaa_depth.image,
                           VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m_depth_readback.buffer, 1, &region);
    auto bb = make<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    bb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    bb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    bb.buffer = m_depth_readback.buffer;
    bb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(m_cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1,
                         &bb, 0, nullptr);
  }
  if (m_window) {
    const VkImage target = m_swap_images[image_index];
    auto b = make<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    b.srcAccessMask = 0;
    b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = target;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(m_cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                         nullptr, 1, &b);
    if (m_swap_blit) {
      VkImageBlit blit{};
      blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      blit.dstSubresource = blit.srcSubresource;
      blit.srcOffsets[1] = {static_cast<int>(m_extent.width), static_cast<int>(m_extent.height), 1};
      blit.dstOffsets[1] = {static_cast<int>(swap_extent.width), static_cast<int>(swap_extent.height), 1};
      vkCmdBlitImage(m_cmd, resolved, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
    } else {
      VkImageCopy copy{};
      copy.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      copy.dstSubresource = copy.srcSubresource;
      copy.extent = {m_extent.width, m_extent.height, 1};
      vkCmdCopyImage(m_cmd, resolved, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    }
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = 0;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    vkCmdPipelineBarrier(m_cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0,
                         nullptr, 0, nullptr, 1, &b);
  }
  FIG_VK(vkEndCommandBuffer(m_cmd));
  auto si = make<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  si.commandBufferCount = 1;
  si.pCommandBuffers = &m_cmd;
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  if (m_window) {
    si.waitSemaphoreCount = 1;
    si.pWaitSemaphores = &m_acquired;
    si.pWaitDstStageMask = &wait_stage;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &m_rendered;
  }
  PendingFrame& p = m_pending;
  p.readback = want_readback;
  p.depth = want_depth;
  p.shadow_pass = shadow_pass;
  p.shadow_key = std::move(shadow_key);
  p.shadow_rect = shadow_rect;
  p.ground_build = ground_cache == GroundCache::kBuild;
  p.ground_key = std::move(ground_key);
  p.stats = {};
  p.stats.shadow_pass = shadow_pass;
  p.stats.host_skinned_vertices = host_skinned_vertices;
  p.stats.shadow_taps = soft_shadow ? 4u : 1u;
  p.stats.ground_shadow_pixels = static_cast<std::uint64_t>(shadow_box.extent.width) * shadow_box.extent.height;
  p.stats.ground_cached = ground_cache != GroundCache::kOff;
  for (const DrawItem& d : draws) {
    const GpuMesh& g = meshOf(d.mesh);
    p.stats.triangles += g.index_count / 3;
    if (shadow_pass) p.stats.shadow_triangles += (g.shadow_index_count ? g.shadow_index_count : g.index_count) / 3;
    ++p.stats.draws;
  }
  FIG_VK(vkResetFences(m_device, 1, &m_fence));
  FIG_VK(vkQueueSubmit(m_queue, 1, &si, m_fence));
  p.in_flight = true;
  if (m_window) {
    auto pi = make<VkPresentInfoKHR>(VK_STRUCTURE_TYPE_PRESENT_INFO_KHR);
    pi.waitSemaphoreCount = 1;
    pi.pWaitSemaphores = &m_rendered;
    pi.swapchainCount = 1;
    pi.pSwapchains = &m_swapchain;
    pi.pImageIndices = &image_index;
    const VkResult r = vkQueuePresentKHR(m_queue, &pi);
    if (r != VK_ERROR_OUT_OF_DATE_KHR && r != VK_SUBOPTIMAL_KHR) {
      FIG_RETURN_IF_ERROR(vk::check(r, "vkQueuePresentKHR"));
    }
  }
  return Status::ok();
}

Status VulkanRenderer::finishFrame() {
  if (!m_pending.in_flight) return Status::ok();
  PendingFrame& p = m_pending;
  p.in_flight = false;  // a failed wait is reported once; the device is then lost anyway
  FIG_VK(vkWaitForFences(m_device, 1, &m_fence, VK_TRUE, UINT64_MAX));
  if (p.readback) m_has_frame = true;
  if (p.depth) m_has_depth = true;
  if (p.shadow_pass) {
    m_shadow_key = std::move(p.shadow_key);
    m_shadow_rect = p.shadow_rect;
    m_shadow_valid = true;
  }
  if (p.ground_build) {
    m_ground_key = std::move(p.ground_key);
    m_ground_cache_valid = true;
  }
  m_stats = p.stats;
  return Status::ok();
}

Result<Rgba8Image> VulkanRenderer::readback() {
  FIG_RETURN_IF_ERROR(finishFrame());
  if (!m_has_frame) return Status::invalidArgument("readback(): no frame rendered with readback yet");
  Rgba8Image img;
  img.width = static_cast<int>(m_extent.width);
  img.height = static_cast<int>(m_extent.height);
  const auto* p = static_cast<const std::uint8_t*>(m_readback.mapped);
  img.pixels.assign(p, p + static_cast<size_t>(img.width) * static_cast<size_t>(img.height) * 4);
  return img;
}

Result<DepthImage> VulkanRenderer::readbackDepth() {
  FIG_RETURN_IF_ERROR(finishFrame());
  if (!m_has_depth) return Status::invalidArgument("readbackDepth(): no frame rendered with readback_depth yet");
  DepthImage img;
  img.width = static_cast<int>(m_extent.width);
  img.height = static_cast<int>(m_extent.height);
  const auto* p = static_cast<const float*>(m_depth_readback.mapped);
  img.depth.assign(p, p + static_cast<size_t>(img.width) * static_cast<size_t>(img.height));
  return img;
}

Status VulkanRenderer::createDepthTargets() {
  if (!m_depth_readback.buffer) {
    FIG_RETURN_IF_ERROR(createBuffer(static_cast<VkDeviceSize>(m_extent.width) * m_extent.height * 4,
                                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, m_depth_readback));
  }
  if (!m_depth_pass_distinct || m_depth_framebuffer) return Status::ok();
  FIG_RETURN_IF_ERROR(createImage(m_extent, kDepthFormat,
                                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                  VK_SAMPLE_COUNT_1_BIT, VK_IMAGE_ASPECT_DEPTH_BIT, m_resolved_depth));
  const VkImageView views[4] = {m_msaa_color.view, m_msaa_depth.view, m_resolved.view, m_resolved_depth.view};
  auto fb = make<VkFramebufferCreateInfo>(VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO);
  fb.renderPass = m_depth_pass;
  fb.attachmentCount = 4;
  fb.pAttachments = views;
  fb.width = m_extent.width;
  fb.height = m_extent.height;
  fb.layers = 1;
  FIG_VK(vkCreateFramebuffer(m_device, &fb, nullptr, &m_depth_framebuffer));
  return Status::ok();
}

void VulkanRenderer::destroy() {
  if (m_device) {
    vkDeviceWaitIdle(m_device);
    for (GpuMesh& g : m_meshes) {
      destroyBuffer(g.vertices);
      destroyBuffer(g.indices);
      destroyBuffer(g.shadow_indices);
      destroyBuffer(g.morph);
      destroyImage(g.texture);
    }
    m_meshes.clear();
    for (Buffer& b : m_skinned) destroyBuffer(b);
    m_skinned.clear();
    destroyBuffer(m_lines);
    destroyBuffer(m_uniforms);
    destroyBuffer(m_arena);
    destroyBuffer(m_dummy_morph);
    destroyBuffer(m_ground_vertices);
    destroyBuffer(m_ground_indices);
    destroyImage(m_white);
    destroyTargets();
    destroySwapchain();
    if (m_shadow_fb) vkDestroyFramebuffer(m_device, m_shadow_fb, nullptr);
    destroyImage(m_shadow);
    for (VkSampler s : {m_shadow_sampler, m_texture_sampler}) {
      if (s) vkDestroySampler(m_device, s, nullptr);
    }
    for (const auto& [key, p] : m_variants) vkDestroyPipeline(m_device, p, nullptr);
    m_variants.clear();
    for (const auto& [key, p] : m_line_pipes) vkDestroyPipeline(m_device, p, nullptr);
    m_line_pipes.clear();
    for (VkRenderPass rp : {m_main_pass, m_main_load_pass, m_shadow_pass, m_depth_pass}) {
      if (rp) vkDestroyRenderPass(m_device, rp, nullptr);
    }
    for (VkShaderModule m : {m_mesh_vert, m_mesh_frag, m_shadow_vert, m_line_vert, m_line_frag}) {
      if (m) vkDestroyShaderModule(m_device, m, nullptr);
    }
    if (m_pipeline_layout) vkDestroyPipelineLayout(m_device, m_pipeline_layout, nullptr);
    if (m_descriptor_pool) vkDestroyDescriptorPool(m_device, m_descriptor_pool, nullptr);
    for (VkDescriptorSetLayout l : {m_frame_layout, m_mesh_layout, m_draw_layout}) {
      if (l) vkDestroyDescriptorSetLayout(m_device, l, nullptr);
    }
    for (VkSemaphore s : {m_acquired, m_rendered}) {
      if (s) vkDestroySemaphore(m_device, s, nullptr);
    }
    if (m_fence) vkDestroyFence(m_device, m_fence, nullptr);
    if (m_pool) vkDestroyCommandPool(m_device, m_pool, nullptr);
    vkDestroyDevice(m_device, nullptr);
    m_device = VK_NULL_HANDLE;
  }
  if (m_instance) {
    if (m_surface) vkDestroySurfaceKHR(m_instance, m_surface, nullptr);
    if (m_messenger) {
      auto destroy_fn = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(m_instance, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy_fn) destroy_fn(m_instance, m_messenger, nullptr);
    }
    vkDestroyInstance(m_instance, nullptr);
    m_instance = VK_NULL_HANDLE;
  }
}

}  // namespace

void applyMallocTuning() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 256 << 20);
  });
}

Result<std::vector<DeviceInfo>> listDevices() {
  auto app = make<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.apiVersion = VK_API_VERSION_1_2;
  auto ci = make<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  ci.pApplicationInfo = &app;
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) return std::vector<DeviceInfo>{};
  FIG_RETURN_IF_ERROR(vk::check(r, "vkCreateInstance"));
  std::uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> pds(n);
  vkEnumeratePhysicalDevices(instance, &n, pds.data());
  std::vector<DeviceInfo> out;
  for (VkPhysicalDevice pd : pds) out.push_back(describe(pd));
  vkDestroyInstance(instance, nullptr);
  return out;
}

/// Sets LP_NUM_THREADS for the renderer created in its lifetime, unless the environment sets it
/// (llvmpipe reads it when the device's screen is created, during VulkanRenderer::init).
class RasterThreadsScope {
 public:
  explicit RasterThreadsScope(int threads) {
    if (threads <= 0 || std::getenv("LP_NUM_THREADS")) return;
    m_set = setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0) == 0;
  }
  ~RasterThreadsScope() {
    if (m_set) unsetenv("LP_NUM_THREADS");
  }
  RasterThreadsScope(const RasterThreadsScope&) = delete;
  RasterThreadsScope& operator=(const RasterThreadsScope&) = delete;

 private:
  bool m_set = false;
};

Result<std::unique_ptr<Renderer>> Renderer::create(const RendererDesc& desc, Window* window) {
  if (desc.frames_in_flight < 0 || desc.frames_in_flight > 2) {
    return Status::invalidArgument("frames_in_flight = " + std::to_string(desc.frames_in_flight) +
                                   ": must be 0 (one), 1 or 2");
  }
  if (desc.cpu_raster_threads < 0 || desc.cpu_raster_threads > 64) {
    return Status::invalidArgument("cpu_raster_threads = " + std::to_string(desc.cpu_raster_threads) +
                                   ": must be within 0..64 (0 = default)");
  }
  const bool two = desc.frames_in_flight == 2 && !window;
  int threads = desc.cpu_raster_threads;
  if (threads == 0 && two) threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2);
  std::unique_ptr<VulkanRenderer> first, second;
  {
    const RasterThreadsScope scope(threads);
    first = std::make_unique<VulkanRenderer>(desc, window);
    FIG_RETURN_IF_ERROR(first->init());
    if (!two) return std::unique_ptr<Renderer>(std::move(first));
    // The second slot: its own logical device (and, on lavapipe, its own queue thread), so one
    // frame can be binned while the other rasterises (RendererDesc::frames_in_flight).
    second = std::make_unique<VulkanRenderer>(desc, nullptr);
    FIG_RETURN_IF_ERROR(second->init());
  }
  return makeTwoSlotRenderer(std::move(first), std::move(second));
}

}  // namespace figurine::engine
