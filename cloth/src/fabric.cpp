#include "cloth/fabric.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace figurine::cloth {

using core::Result;
using core::Status;

const char* phaseName(Phase phase) {
  switch (phase) {
    case Phase::kStretch: return "stretch";
    case Phase::kShear: return "shear";
    case Phase::kBend: return "bend";
  }
  return "unknown";
}

namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

// Greedy colouring of distance constraints so that no two constraints of one colour share a
// particle: each constraint takes the smallest colour unused by both endpoints. Constraints are
// then stably sorted by colour. A mesh of maximum valence k needs at most 2k − 1 colours.
void colour(std::vector<DistanceConstraint>& cs, std::size_t particles,
            std::vector<std::uint32_t>& offsets) {
  // used[p] is a 64-bit mask of colours taken at particle p; beyond 64 colours fall back to
  // a serial tail colour (never reached by cloth meshes, whose valence is small).
  std::vector<std::uint64_t> used(particles, 0);
  std::vector<std::uint32_t> col(cs.size());
  std::uint32_t n_colours = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const std::uint64_t taken = used[cs[k].i] | used[cs[k].j];
    std::uint32_t c = 64;
    if (~taken != 0) c = static_cast<std::uint32_t>(__builtin_ctzll(~taken));
    col[k] = c;
    if (c < 64) {
      used[cs[k].i] |= 1ull << c;
      used[cs[k].j] |= 1ull << c;
    }
    n_colours = std::max(n_colours, c + 1);
  }
  std::vector<std::uint32_t> count(n_colours + 1, 0);
  for (std::uint32_t c : col) ++count[c + 1];
  for (std::uint32_t c = 0; c < n_colours; ++c) count[c + 1] += count[c];
  offsets = count;
  std::vector<DistanceConstraint> sorted(cs.size());
  for (std::size_t k = 0; k < cs.size(); ++k) sorted[count[col[k]]++] = cs[k];
  cs.swap(sorted);
}

}  // namespace

Status FabricDesc::validate() const {
  const std::size_t n = rest_positions.size();
  if (n < 3)
    return Status::invalidArgument("rest_positions: " + std::to_string(n) +
                                   " particles, a fabric needs at least 3");
  if (n > (1u << 24))
    return Status::invalidArgument("rest_positions: " + std::to_string(n) +
                                   " particles, more than the supported 16777216");
  for (std::size_t k = 0; k < n; ++k)
    if (!finite(rest_positions[k]))
      return Status::invalidArgument("rest_positions[" + std::to_string(k) + "] is not finite");
  if (triangles.empty() || triangles.size() % 3 != 0)
    return Status::invalidArgument("triangles: " + std::to_string(triangles.size()) +
                                   " indices, must be a positive multiple of 3");
  for (std::size_t k = 0; k < triangles.size(); ++k)
    if (triangles[k] >= n)
      return Status::invalidArgument("triangles[" + std::to_string(k) + "] = " +
                                     std::to_string(triangles[k]) + ": must be below " +
                                     std::to_string(n) + " (the particle count)");
  for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const glm::vec3& a = rest_positions[triangles[t]];
    const glm::vec3& b = rest_positions[triangles[t + 1]];
    const glm::vec3& c = rest_positions[triangles[t + 2]];
    if (glm::length(glm::cross(b - a, c - a)) <= 1e-12f)
      return Status::invalidArgument("triangle " + std::to_string(t / 3) +
                                     " has zero area at rest (degenerate)");
  }
  if (!std::isfinite(areal_density_kg_m2) || areal_density_kg_m2 <= 0.0f)
    return Status::invalidArgument("areal_density_kg_m2 = " + std::to_string(areal_density_kg_m2) +
                                   ": must be finite and > 0");
  for (int p = 0; p < kPhaseCount; ++p) {
    for (std::size_t k = 0; k < pairs[p].size(); ++k) {
      const auto& e = pairs[p][k];
      const std::string name = std::string(phaseName(static_cast<Phase>(p))) + " pair " +
                               std::to_string(k) + " (" + std::to_string(e[0]) + ", " +
                               std::to_string(e[1]) + ")";
      if (e[0] >= n || e[1] >= n)
        return Status::invalidArgument(name + ": index must be below " + std::to_string(n));
      if (glm::length(rest_positions[e[0]] - rest_positions[e[1]]) <= 1e-9f)
        return Status::invalidArgument(name + ": rest length is 0, particles must differ");
    }
  }
  std::vector<std::uint8_t> referenced(n, 0);
  for (std::uint32_t i : triangles) referenced[i] = 1;
  for (std::size_t k = 0; k < n; ++k)
    if (!referenced[k])
      return Status::invalidArgument("particle " + std::to_string(k) +
                                     " is in no triangle (it would have no mass)");
  return Status::ok();
}

FabricDesc gridFabricDesc(int columns, int rows, float width_m, float depth_m,
                          float areal_density_kg_m2) {
  FabricDesc d;
  d.areal_density_kg_m2 = areal_density_kg_m2;
  if (columns < 2 || rows < 2) return d;  // validate() rejects the empty result
  const auto idx = [columns](int c, int r) { return static_cast<std::uint32_t>(r * columns + c); };
  d.rest_positions.reserve(static_cast<std::size_t>(columns) * rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c)
      d.rest_positions.emplace_back(width_m * (static_cast<float>(c) / (columns - 1) - 0.5f), 0.0f,
                                    depth_m * (static_cast<float>(r) / (rows - 1) - 0.5f));
  auto& stretch = d.pairs[static_cast<int>(Phase::kStretch)];
  auto& shear = d.pairs[static_cast<int>(Phase::kShear)];
  auto& bend = d.pairs[static_cast<int>(Phase::kBend)];
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      if (c + 1 < columns) stretch.push_back({idx(c, r), idx(c + 1, r)});
      if (r + 1 < rows) stretch.push_back({idx(c, r), idx(c, r + 1)});
      if (c + 1 < columns && r + 1 < rows) {
        shear.push_back({idx(c, r), idx(c + 1, r + 1)});
        shear.push_back({idx(c + 1, r), idx(c, r + 1)});
        // Alternate the split diagonal (a "union jack" pattern) so the cloth has no preferred
        // folding direction. Counter-clockwise seen from +Y.
        if ((c + r) % 2 == 0) {
          d.triangles.insert(d.triangles.end(), {idx(c, r), idx(c, r + 1), idx(c + 1, r + 1)});
          d.triangles.insert(d.triangles.end(), {idx(c, r), idx(c + 1, r + 1), idx(c + 1, r)});
        } else {
          d.triangles.insert(d.triangles.end(), {idx(c, r), idx(c, r + 1), idx(c + 1, r)});
          d.triangles.insert(d.triangles.end(), {idx(c + 1, r), idx(c, r + 1), idx(c + 1, r + 1)});
        }
      }
      if (c + 2 < columns) bend.push_back({idx(c, r), idx(c + 2, r)});
      if (r + 2 < rows) bend.push_back({idx(c, r), idx(c, r + 2)});
    }
  }
  return d;
}

Result<Fabric> Fabric::build(const FabricDesc& desc) {
  FIG_RETURN_IF_ERROR(desc.validate());
  Fabric f;
  const std::size_t n = desc.rest_positions.size();
  f.m_rest_positions = desc.rest_positions;
  f.m_triangles = desc.triangles;

  // Lumped mass: each triangle gives a third of its mass to each corner.
  f.m_masses.assign(n, 0.0f);
  double total = 0.0;
  for (std::size_t t = 0; t < desc.triangles.size(); t += 3) {
    const glm::vec3& a = desc.rest_positions[desc.triangles[t]];
    const glm::vec3& b = desc.rest_positions[desc.triangles[t + 1]];
    const glm::vec3& c = desc.rest_positions[desc.triangles[t + 2]];
    const float m = 0.5f * glm::length(glm::cross(b - a, c - a)) * desc.areal_density_kg_m2;
    for (int k = 0; k < 3; ++k) f.m_masses[desc.triangles[t + k]] += m / 3.0f;
    total += m;
  }
  f.m_total_mass_kg = static_cast<float>(total);
  f.m_areal_density = desc.areal_density_kg_m2;

  std::array<std::vector<std::array<std::uint32_t, 2>>, kPhaseCount> pairs = desc.pairs;
  const bool derive = pairs[0].empty() && pairs[1].empty() && pairs[2].empty();
  if (derive) {
    // Edge → first opposite vertex; a second triangle on the edge makes a bend pair.
    std::unordered_map<std::uint64_t, std::uint32_t> opposite;
    opposite.reserve(desc.triangles.size());
    for (std::size_t t = 0; t < desc.triangles.size(); t += 3) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = desc.triangles[t + k], b = desc.triangles[t + (k + 1) % 3];
        const std::uint32_t o = desc.triangles[t + (k + 2) % 3];
        auto [it, inserted] = opposite.emplace(edgeKey(a, b), o);
        if (inserted) {
          pairs[0].push_back({a, b});
        } else if (it->second != o && it->second != 0xffffffffu) {
          if (glm::length(desc.rest_positions[it->second] - desc.rest_positions[o]) > 1e-9f)
            pairs[2].push_back({it->second, o});
          it->second = 0xffffffffu;  // non-manifold edges give one bend pair only
        }
      }
    }
  }
  for (int p = 0; p < kPhaseCount; ++p) {
    // Drop duplicates so that a pair is never projected twice per iteration.
    std::unordered_map<std::uint64_t, char> seen;
    auto& cs = f.m_constraints[p];
    for (const auto& e : pairs[p]) {
      if (e[0] == e[1] || !seen.emplace(edgeKey(e[0], e[1]), 1).second) continue;
      cs.push_back({e[0], e[1],
                    glm::length(desc.rest_positions[e[0]] - desc.rest_positions[e[1]])});
    }
    colour(cs, n, f.m_colour_offsets[p]);
  }
  const auto& st = f.m_constraints[0];
  if (st.empty()) return Status::invalidArgument("fabric has no stretch constraints");
  double sum = 0.0;
  f.m_min_stretch_m = st[0].rest_length_m;
  for (const auto& c : st) {
    sum += c.rest_length_m;
    f.m_min_stretch_m = std::min(f.m_min_stretch_m, c.rest_length_m);
  }
  f.m_mean_stretch_m = static_cast<float>(sum / static_cast<double>(st.size()));
  return f;
}

std::vector<float> stretchStrain(const Fabric& fabric, std::span<const glm::vec3> positions) {
  const auto cs = fabric.constraints(Phase::kStretch);
  std::vector<float> out(cs.size(), 0.0f);
  if (positions.size() != fabric.particleCount()) return out;
  for (std::size_t k = 0; k < cs.size(); ++k)
    out[k] = std::abs(glm::length(positions[cs[k].i] - positions[cs[k].j]) / cs[k].rest_length_m -
                      1.0f);
  return out;
}

std::vector<float> vertexStrain(const Fabric& fabric, std::span<const glm::vec3> positions) {
  std::vector<float> out(fabric.particleCount(), 0.0f);
  const auto cs = fabric.constraints(Phase::kStretch);
  const std::vector<float> e = stretchStrain(fabric, positions);
  for (std::size_t k = 0; k < cs.size(); ++k) {
    out[cs[k].i] = std::max(out[cs[k].i], e[k]);
    out[cs[k].j] = std::max(out[cs[k].j], e[k]);
  }
  return out;
}

}  // namespace figurine::cloth
