// Rendering the frames of a simulated animation (`figurine animate --frames`, bench/animation):
// the body skinned on the GPU from the frame's skinning matrices, the garments as simulated.
// Declared without engine types; defined in gpu/animate_render.cpp (built with the engine only).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "animate_sim.hpp"
#include "core/status.hpp"

namespace figurine::app {

/// How frames are rendered.
struct FrameRenderOptions {
  int width = 640, height = 720;
  std::string view = "front";  ///< front, side, back, three-quarter
  int msaa_samples = 4;        ///< 1 or 4
  std::string device;
  bool write_png = true;       ///< false: render and read back only (timing runs)
  std::function<void(int, int)> progress;  ///< (done, total), may be empty
};

/// What renderAnimationFrames measured (wall milliseconds per frame).
struct FrameRenderTimes {
  double draw_ms = 0.0;      ///< garment mesh update + drawFrame (what a game pays per frame)
  double readback_ms = 0.0;  ///< copying the image back to the host (offscreen only)
  double total() const { return draw_ms + readback_ms; }
};

/// Renders every frame offscreen to DIR/frame_0000.png ...; the camera frames the whole motion
/// and stays put. Each garment is one mesh whose positions and normals are updated per frame.
/// Fails on a bad view name or MSAA count (kInvalidArgument), no Vulkan device, or a write error.
core::Result<FrameRenderTimes> renderAnimationFrames(const AnimatedFigurine& anim, const std::filesystem::path& dir,
                                                     const FrameRenderOptions& options);

/// A game's frame loop, simulated and rendered together: each frame is simulated
/// (simulateAnimation's loop), its garment meshes updated and the frame submitted to the renderer
/// without waiting (Renderer::submitFrame), so the device renders it while the next frame is
/// simulated; the next garment update waits for it. No readback, no files. The camera frames the
/// rest body grown by 0.5 m sideways and upwards, not below the floor (the whole motion is not
/// known in advance).
struct PipelinedTimes {
  /// Wall time per frame of the loop (frames 1 .. N-1: from one frame's submit to the next's),
  /// less the test instrument (AnimatedFigurine::last_instrument_ms), which a game does not run.
  double frame_ms = 0.0;
  double max_frame_ms = 0.0;
  /// Of that, waiting in the garment update for the previous frame's render to finish, and
  /// recording + submitting the frame.
  double wait_ms = 0.0;
  double submit_ms = 0.0;
};
struct PipelinedAnimation {
  AnimatedFigurine anim;
  PipelinedTimes times;
};
/// Fails as simulateAnimation and renderAnimationFrames do.
core::Result<PipelinedAnimation> simulateAndRender(const AnimateRequest& request, const FrameRenderOptions& options);

}  // namespace figurine::app
