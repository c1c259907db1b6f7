// Two frames in flight (RendererDesc::frames_in_flight = 2): a Renderer over two complete
// renderers ("slots", each with its own logical device) that receive every mesh, line and size
// change alike and take turns rendering frames. Private to the engine.
#pragma once

#include <memory>

#include "engine/renderer.hpp"

namespace figurine::engine {

/// Wraps two freshly created, identically configured offscreen renderers (no meshes yet).
std::unique_ptr<Renderer> makeTwoSlotRenderer(std::unique_ptr<Renderer> first,
                                              std::unique_ptr<Renderer> second);

}  // namespace figurine::engine
