// Command-line options shared by `figurine render` and `figurine view`, and the offscreen render
// of one image or a turntable contact sheet.
#pragma once

#include <filesystem>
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
};

/// Reads FILE / --scene, --out, --view, --turntable, --width, --height, --wireframe, --planes,
/// --morph, --device, --msaa, --no-ground (those present in the command's ArgSpec). `command` is
/// "render" (needs --out) or "view".
core::Result<RenderJob> parseRenderJob(const Args& args, const std::string& command);

/// Renders the job's image (or its turntable contact sheet) with an offscreen renderer.
core::Result<engine::Rgba8Image> renderImage(engine::Renderer& renderer, Scene& scene, const RenderJob& job);

}  // namespace figurine::app
