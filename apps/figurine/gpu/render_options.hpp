// Command-line options shared by `figurine render` and `figurine view`, and the offscreen render
// of one image or a turntable contact sheet.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "../args.hpp"
#include "core/status.hpp"
#include "engine/renderer.hpp"
#include "scene.hpp"

namespace figurine::app {

/// A parsed render / view request.
struct RenderJob {
  SceneSpec scene;
  std::filesystem::path out;      ///< PNG to write (render) or screenshot path (view); may be empty
  int width = 1280;
  int height = 720;
  int turntable = 0;              ///< 0 = one image
  std::string device;
  int msaa = 4;                   ///< samples per pixel: 1 or 4
  /// --skinning: where the renderer deforms skinned/morphed meshes (engine::SkinningMode).
  engine::SkinningMode skinning = engine::SkinningMode::kAuto;
  int frames = 0;                 ///< 0 = one image; N = a numbered PNG sequence (frameFileName)
  float fps = 30.0f;              ///< frame rate of the sequence: frame i is at clip time + i / fps
  /// --frames-in-flight: frames of a sequence rendering at once (engine::RendererDesc::
  /// frames_in_flight). 2 (the default) renders frame i + 1 while frame i is read back and
  /// written; 1 renders them one after the other with half the device memory. Same images.
  int frames_in_flight = 2;
  std::filesystem::path depth_out;  ///< render --depth-out: depth PNG to write; empty = none
};

/// One image rendered with its depth buffer and the projection that produced it.
struct ImageWithDepth {
  engine::Rgba8Image image;
  engine::DepthImage depth;
  glm::mat4 projection{1.0f};
};

/// A depth image as 8-bit grey levels (render --depth-out). Grey g of a drawn pixel is
/// round(254 (z - near_m) / (far_m - near_m)), z being the linear view distance along the
/// camera axis; near_m / far_m are the smallest / largest z drawn (g = 0 everywhere drawn when
/// they are equal); g = 255 where nothing was drawn.
struct DepthGray {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> gray;  ///< width * height, rows top to bottom
  double near_m = 0.0;
  double far_m = 0.0;
  long drawn = 0;                  ///< pixels with a drawn depth (< 1)
};

/// Linearises and normalises `depth` (window depth in [0, 1]) drawn with the perspective
/// `projection` (Vulkan clip space, depth 0..1); fails on a non-perspective matrix or a size
/// mismatch.
core::Result<DepthGray> depthToGray(const engine::DepthImage& depth, const glm::mat4& projection);

/// Encodes `gray` as an 8-bit greyscale PNG and writes it atomically (temporary file + rename).
core::Status writeDepthPng(const DepthGray& gray, const std::filesystem::path& path);

/// Name of frame `index` of a sequence written for --out `out`: the stem, "_", the index with four
/// digits, the extension (dir/walk.png -> dir/walk_0000.png, dir/walk_0001.png, ...).
std::filesystem::path frameFileName(const std::filesystem::path& out, int index);

/// Reads FILE / --scene, --out, --view, --turntable, --width, --height, --wireframe, --planes,
/// --morph, --device, --msaa, --no-ground, --clip, --time, --in-place, --frames, --fps,
/// --cpu-skinning, --depth-out (those present in the command's ArgSpec). `command` is "render" (needs --out)
/// or "view".
core::Result<RenderJob> parseRenderJob(const Args& args, const std::string& command);

/// Renders the job's image (or its turntable contact sheet) with an offscreen renderer.
core::Result<engine::Rgba8Image> renderImage(engine::Renderer& renderer, Scene& scene, const RenderJob& job);

/// Renders one image (no turntable) and reads back its depth buffer too.
core::Result<ImageWithDepth> renderImageWithDepth(engine::Renderer& renderer, Scene& scene, const RenderJob& job);

/// The frames in flight renderSequence streams with (engine::RendererDesc::frames_in_flight):
/// job.frames_in_flight for a sequence of two or more frames without CPU skinning, else 1.
int sequenceFramesInFlight(const RenderJob& job);

/// Renders the job's frame sequence (job.frames > 0): poses the scene at i / fps for every frame,
/// frames the camera once on the union of all poses, and hands each image to `sink` in order.
core::Status renderSequence(engine::Renderer& renderer, Scene& scene, const RenderJob& job,
                            const std::function<core::Status(int, const engine::Rgba8Image&)>& sink);

}  // namespace figurine::app
