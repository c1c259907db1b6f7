// CPU images the renderer reads back, and PNG writing (stb_image_write) with atomic rename.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "core/status.hpp"

namespace figurine::engine {

/// An 8-bit RGBA image, rows top to bottom, sRGB-encoded (what a PNG viewer expects).
struct Rgba8Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< width * height * 4 bytes

  bool empty() const { return pixels.empty(); }
};

/// A depth image read back from the renderer: window-space depth in [0, 1] per pixel (Vulkan
/// convention: 0 = near plane, 1 = far plane and wherever nothing was drawn), rows top to bottom
/// like Rgba8Image. With MSAA it is the depth of sample 0 of each pixel.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth;  ///< width * height values

  bool empty() const { return depth.empty(); }
  /// The depth at pixel (x, y); (0, 0) is the top-left pixel. No bounds check.
  float at(int x, int y) const { return depth[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)]; }
};

/// Writes `image` as PNG to `path` atomically (temporary file + rename).
core::Status writePng(const Rgba8Image& image, const std::filesystem::path& path);

/// Decodes a PNG or JPEG (e.g. a glTF base-colour image) into RGBA8; errors name `what`.
core::Result<Rgba8Image> decodeImage(std::span<const std::uint8_t> encoded, const std::string& what);

/// Lays `cells` (all the same size) out left to right, top to bottom, `columns` per row.
/// Unused cells of the last row are filled with `fill` (RGBA8).
Rgba8Image contactSheet(std::span<const Rgba8Image> cells, int columns, std::uint32_t fill);

}  // namespace figurine::engine
