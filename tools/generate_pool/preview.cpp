#include "preview.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "core/file_io.hpp"

namespace figurine::tools {

core::Status writePreview(const std::vector<glm::vec3>& positions,
                          const std::vector<std::uint32_t>& indices,
                          const std::filesystem::path& png, int panel_h) {
  const int pw = panel_h * 3 / 4, ph = panel_h, views = 4, W = pw * views;
  std::vector<std::uint8_t> rgb(std::size_t(W) * ph * 3, 255);
  float ymin = std::numeric_limits<float>::max(), ymax = -ymin;
  for (const glm::vec3& p : positions) {
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
  }
  const float scale = 0.94f * ph / std::max(1e-3f, ymax - ymin);
  const float yaw_deg[views] = {0.0f, 90.0f, 180.0f, 45.0f};  // front, left side, back, 3/4
  std::vector<float> depth(std::size_t(pw) * ph);
  for (int v = 0; v < views; ++v) {
    const float a = yaw_deg[v] * 3.14159265f / 180.0f;
    // Camera on +Z looking at -Z after turning the body by -yaw about Y.
    auto xf = [&](glm::vec3 p) {
      return glm::vec3(p.x * std::cos(a) - p.z * std::sin(a), p.y, p.x * std::sin(a) + p.z * std::cos(a));
    };
    std::fill(depth.begin(), depth.end(), -std::numeric_limits<float>::max());
    const glm::vec3 light = glm::normalize(glm::vec3(-0.4f, 0.6f, 1.0f));
    std::vector<glm::vec3> vn(positions.size(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
      const glm::vec3 fn = glm::cross(positions[indices[t + 1]] - positions[indices[t]],
                                      positions[indices[t + 2]] - positions[indices[t]]);
      for (int k = 0; k < 3; ++k) vn[indices[t + k]] += fn;
    }
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
      glm::vec3 q[3];
      for (int k = 0; k < 3; ++k) q[k] = xf(positions[indices[t + k]]);
      glm::vec3 n = glm::cross(q[1] - q[0], q[2] - q[0]);
      if (glm::length(n) < 1e-12f) continue;
      glm::vec3 nq[3];
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 m = vn[indices[t + k]];
        nq[k] = glm::length(m) > 0 ? xf(glm::normalize(m)) : glm::vec3(0, 0, 1);
      }
      glm::vec2 s[3];
      for (int k = 0; k < 3; ++k) s[k] = {pw * 0.5f + q[k].x * scale, ph * 0.97f - (q[k].y - ymin) * scale};
      const float area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[1].y - s[0].y) * (s[2].x - s[0].x);
      if (std::abs(area) < 1e-9f) continue;
      const int x0 = std::max(0, int(std::floor(std::min({s[0].x, s[1].x, s[2].x}))));
      const int x1 = std::min(pw - 1, int(std::ceil(std::max({s[0].x, s[1].x, s[2].x}))));
      const int y0 = std::max(0, int(std::floor(std::min({s[0].y, s[1].y, s[2].y}))));
      const int y1 = std::min(ph - 1, int(std::ceil(std::max({s[0].y, s[1].y, s[2].y}))));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const glm::vec2 p(x + 0.5f, y + 0.5f);
          float w0 = ((s[1].x - p.x) * (s[2].y - p.y) - (s[1].y - p.y) * (s[2].x - p.x)) / area;
          float w1 = ((s[2].x - p.x) * (s[0].y - p.y) - (s[2].y - p.y) * (s[0].x - p.x)) / area;
          float w2 = 1.0f - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = w0 * q[0].z + w1 * q[1].z + w2 * q[2].z;
          float& d = depth[std::size_t(y) * pw + x];
          if (z <= d) continue;
          d = z;
          const glm::vec3 nn = glm::normalize(w0 * nq[0] + w1 * nq[1] + w2 * nq[2] + glm::vec3(1e-9f));
          const float shade = 0.15f + 0.85f * std::max(0.0f, glm::dot(nn, light));
          std::uint8_t* px = &rgb[(std::size_t(y) * W + v * pw + x) * 3];
          px[0] = std::uint8_t(std::min(255.0f, 235.0f * shade));
          px[1] = std::uint8_t(std::min(255.0f, 205.0f * shade));
          px[2] = std::uint8_t(std::min(255.0f, 180.0f * shade));
        }
    }
  }
  int len = 0;
  unsigned char* data = stbi_write_png_to_mem(rgb.data(), W * 3, W, ph, 3, &len);
  if (!data) return core::Status::ioError(png.string() + ": PNG encoding failed");
  std::vector<std::uint8_t> bytes(data, data + len);
  STBIW_FREE(data);
  return core::writeFileAtomic(png, bytes);
}

}  // namespace figurine::tools
