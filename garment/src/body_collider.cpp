#include "garment/body_collider.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace figurine::garment {

using core::Status;

void BodySubset::gather(std::span<const glm::vec3> body_positions_m, std::vector<glm::vec3>& out) const {
  out.resize(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) out[i] = body_positions_m[vertices[i]];
}

core::Result<BodySubsetSelector> BodySubsetSelector::create(std::size_t vertex_count,
                                                            std::span<const std::uint32_t> triangles) {
  if (triangles.empty() || triangles.size() % 3 != 0)
    return Status::invalidArgument("body triangle index count = " + std::to_string(triangles.size()) +
                                   " must be a positive multiple of 3");
  for (std::size_t k = 0; k < triangles.size(); ++k)
    if (triangles[k] >= vertex_count)
      return Status::invalidArgument("body triangle index [" + std::to_string(k) + "] = " +
                                     std::to_string(triangles[k]) + " must be below the vertex count " +
                                     std::to_string(vertex_count));
  BodySubsetSelector s;
  s.m_vertex_count = vertex_count;
  s.m_triangles.assign(triangles.begin(), triangles.end());
  s.m_keep.assign(triangles.size() / 3, 0);
  return s;
}

Status BodySubsetSelector::addPose(std::span<const glm::vec3> body_positions_m,
                                   std::span<const glm::vec3> points_m, float margin_m) {
  if (body_positions_m.size() != m_vertex_count)
    return Status::invalidArgument("body position count = " + std::to_string(body_positions_m.size()) +
                                   " must equal the body's vertex count " + std::to_string(m_vertex_count));
  if (!(margin_m >= 1e-4f && margin_m <= 10.0f))
    return Status::invalidArgument("margin_m = " + std::to_string(margin_m) + " must be in 0.0001..10 m");
  for (std::size_t i = 0; i < body_positions_m.size(); ++i) {
    const glm::vec3& p = body_positions_m[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      return Status::invalidArgument("body position [" + std::to_string(i) + "] must be finite");
  }
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const glm::vec3& p = points_m[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      return Status::invalidArgument("cloth point [" + std::to_string(i) + "] must be finite");
  }
  if (points_m.empty()) return Status::ok();
  // Uniform grid of the points, cells of margin_m: every point within margin_m + r of a sphere's
  // centre lies in the cells its grown box overlaps.
  const float inv_cell = 1.0f / margin_m;
  auto cellOf = [&](float v) { return static_cast<std::int64_t>(std::floor(v * inv_cell)); };
  auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x & 0x1fffff) << 42) | (static_cast<std::uint64_t>(y & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(z & 0x1fffff);
  };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  cells.reserve(points_m.size() / 4 + 16);
  for (std::uint32_t i = 0; i < points_m.size(); ++i)
    cells[key(cellOf(points_m[i].x), cellOf(points_m[i].y), cellOf(points_m[i].z))].push_back(i);
  const auto& T = m_triangles;
  for (std::size_t t = 0; t < m_keep.size(); ++t) {
    if (m_keep[t]) continue;
    const glm::vec3 a = body_positions_m[T[3 * t]], b = body_positions_m[T[3 * t + 1]],
                    c = body_positions_m[T[3 * t + 2]];
    const glm::vec3 centre = (a + b + c) * (1.0f / 3.0f);
    const float r = std::sqrt(std::max({glm::dot(a - centre, a - centre), glm::dot(b - centre, b - centre),
                                        glm::dot(c - centre, c - centre)}));
    const float reach = margin_m + r;
    const float reach2 = reach * reach;
    bool hit = false;
    for (std::int64_t x = cellOf(centre.x - reach); x <= cellOf(centre.x + reach) && !hit; ++x)
      for (std::int64_t y = cellOf(centre.y - reach); y <= cellOf(centre.y + reach) && !hit; ++y)
        for (std::int64_t z = cellOf(centre.z - reach); z <= cellOf(centre.z + reach) && !hit; ++z) {
          const auto it = cells.find(key(x, y, z));
          if (it == cells.end()) continue;
          for (std::uint32_t i : it->second)
            if (glm::dot(points_m[i] - centre, points_m[i] - centre) <= reach2) { hit = true; break; }
        }
    if (hit) m_keep[t] = 1;
  }
  return Status::ok();
}

std::size_t BodySubsetSelector::selectedCount() const {
  return static_cast<std::size_t>(std::count(m_keep.begin(), m_keep.end(), std::uint8_t{1}));
}

BodySubset BodySubsetSelector::subset() const {
  BodySubset s;
  std::vector<std::uint32_t> remap(m_vertex_count, 0xffffffffu);
  for (std::size_t t = 0; t < m_keep.size(); ++t)
    if (m_keep[t])
      for (int e = 0; e < 3; ++e) remap[m_triangles[3 * t + static_cast<std::size_t>(e)]] = 0;
  // Collider vertices in ascending body order (a stable, pose-independent numbering).
  for (std::uint32_t v = 0; v < m_vertex_count; ++v)
    if (remap[v] == 0) {
      remap[v] = static_cast<std::uint32_t>(s.vertices.size());
      s.vertices.push_back(v);
    }
  for (std::size_t t = 0; t < m_keep.size(); ++t) {
    if (!m_keep[t]) continue;
    for (int e = 0; e < 3; ++e) s.triangles.push_back(remap[m_triangles[3 * t + static_cast<std::size_t>(e)]]);
    s.body_triangles.push_back(static_cast<std::uint32_t>(t));
  }
  return s;
}

core::Result<BodySubset> selectBodySubset(std::span<const glm::vec3> body_positions_m,
                                          std::span<const std::uint32_t> triangles,
                                          std::span<const glm::vec3> points_m, float margin_m) {
  FIG_ASSIGN_OR_RETURN(BodySubsetSelector sel, BodySubsetSelector::create(body_positions_m.size(), triangles));
  FIG_RETURN_IF_ERROR(sel.addPose(body_positions_m, points_m, margin_m));
  return sel.subset();
}

}  // namespace figurine::garment
