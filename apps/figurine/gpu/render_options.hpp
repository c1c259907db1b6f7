// Command-line options shared by `figurine render` and `figurine view`, and the offscreen render
// of one image or a turntable contact sheet.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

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
  int frames = 0;                 ///< 0 = one image; N = a numbered PNG sequence (frameFileName)
  float fps = 30.0f;              ///< frame rate of the sequence: frame i is at clip time + i / fps
};

/// Name of frame `index` of a sequence written for --out `out`: the stem, "_", the index with four
/// digits, the extension (dir/walk.png -> dir/walk_0000.png, dir/walk_0001.png, ...).
std::filesystem::path frameFileName(const std::filesystem::path& out, int index);

/// Reads FILE / --scene, --out, --view, --turntable, --width, --height, --wireframe, --planes,
/// --morph, --device, --msaa, --no-ground, --clip, --time, --in-place, --frames, --fps,
/// --cpu-skinning (those present in the command's ArgSpec). `command` is "render" (needs --out)
/// or "view".
core::Result<RenderJob> parseRenderJob(const Args& args, const std::string& command);

/// Renders the job's image (or its turntable contact sheet) with an offscreen renderer.
core::Result<engine::Rgba8Image> renderImage(engine::Renderer& renderer, Scene& scene, const RenderJob& job);

/// Renders the job's frame sequence (job.frames > 0): poses the scene at i / fps for every frame,
/// frames the camera once on the union of all poses, and hands each image to `sink` in order.
core::Status renderSequence(engine::Renderer& renderer, Scene& scene, const RenderJob& job,
                            const std::function<core::Status(int, const engine::Rgba8Image&)>& sink);

}  // namespace figurine::app
