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

/// Writes `image` as PNG to `path` atomically (temporary file + rename).
core::Status writePng(const Rgba8Image& image, const std::filesystem::path& path);

/// Decodes a PNG or JPEG (e.g. a glTF base-colour image) into RGBA8; errors name `what`.
core::Result<Rgba8Image> decodeImage(std::span<const std::uint8_t> encoded, const std::string& what);

/// Lays `cells` (all the same size) out left to right, top to bottom, `columns` per row.
/// Unused cells of the last row are filled with `fill` (RGBA8).
Rgba8Image contactSheet(std::span<const Rgba8Image> cells, int columns, std::uint32_t fill);

}  // namespace figurine::engine
