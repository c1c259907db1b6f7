// PNG writing and image decoding with stb (libstb): the only translation unit defining them.
#include "engine/image.hpp"

#include <algorithm>
#include <cstring>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#include <stb_image.h>
#include <stb_image_write.h>

#include "core/file_io.hpp"

namespace figurine::engine {

core::Status writePng(const Rgba8Image& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 4) {
    return core::Status::invalidArgument(path.string() + ": image " + std::to_string(image.width) +
                                         " x " + std::to_string(image.height) +
                                         " has no or inconsistent pixels");
  }
  std::vector<std::uint8_t> bytes;
  const int ok = stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* out = static_cast<std::vector<std::uint8_t>*>(ctx);
        const auto* p = static_cast<const std::uint8_t*>(data);
        out->insert(out->end(), p, p + size);
      },
      &bytes, image.width, image.height, 4, image.pixels.data(), image.width * 4);
  if (!ok) return core::Status::ioError(path.string() + ": PNG encoding failed");
  return core::writeFileAtomic(path, bytes);
}

core::Result<Rgba8Image> decodeImage(std::span<const std::uint8_t> encoded, const std::string& what) {
  if (encoded.empty() || encoded.size() > static_cast<size_t>(1) << 30) {
    return core::Status::parseError(what + ": empty or oversized image data");
  }
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(encoded.data(), static_cast<int>(encoded.size()), &w, &h, &comp)) {
    return core::Status::parseError(what + ": not a decodable PNG or JPEG (" +
                                    std::string(stbi_failure_reason()) + ")");
  }
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
    return core::Status::unsupported(what + ": image " + std::to_string(w) + " x " +
                                     std::to_string(h) + " is outside 1..16384 pixels per side");
  }
  stbi_uc* data = stbi_load_from_memory(encoded.data(), static_cast<int>(encoded.size()), &w, &h,
                                        &comp, 4);
  if (!data) {
    return core::Status::parseError(what + ": decoding failed (" +
                                    std::string(stbi_failure_reason()) + ")");
  }
  Rgba8Image img;
  img.width = w;
  img.height = h;
  img.pixels.assign(data, data + static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  stbi_image_free(data);
  return img;
}

Rgba8Image contactSheet(std::span<const Rgba8Image> cells, int columns, std::uint32_t fill) {
  Rgba8Image sheet;
  if (cells.empty() || columns <= 0) return sheet;
  const int cw = cells[0].width, ch = cells[0].height;
  const int n = static_cast<int>(cells.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  sheet.width = cw * cols;
  sheet.height = ch * rows;
  sheet.pixels.resize(static_cast<size_t>(sheet.width) * static_cast<size_t>(sheet.height) * 4);
  const std::uint8_t f[4] = {static_cast<std::uint8_t>(fill >> 24), static_cast<std::uint8_t>(fill >> 16),
                             static_cast<std::uint8_t>(fill >> 8), static_cast<std::uint8_t>(fill)};
  for (size_t i = 0; i < sheet.pixels.size(); i += 4) std::memcpy(&sheet.pixels[i], f, 4);
  for (int i = 0; i < n; ++i) {
    const Rgba8Image& c = cells[static_cast<size_t>(i)];
    if (c.width != cw || c.height != ch) continue;
    const int x0 = (i % cols) * cw, y0 = (i / cols) * ch;
    for (int y = 0; y < ch; ++y) {
      std::memcpy(&sheet.pixels[(static_cast<size_t>(y0 + y) * sheet.width + x0) * 4],
                  &c.pixels[static_cast<size_t>(y) * cw * 4], static_cast<size_t>(cw) * 4);
    }
  }
  return sheet;
}

}  // namespace figurine::engine
