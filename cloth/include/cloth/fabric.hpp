// Fabric: the immutable part of a cloth — rest shape, triangles, particle masses and the
// distance constraints grouped by phase (stretch, shear, bend), each phase graph-coloured so that
// constraints of one colour share no particle (needed for parallel Gauss-Seidel).
// Built once from a FabricDesc; shared by any number of Instances (NvCloth's Fabric, PBD's model).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "core/status.hpp"

namespace figurine::cloth {

/// The constraint phases of a fabric, solved in this order.
enum class Phase : int { kStretch = 0, kShear = 1, kBend = 2 };
inline constexpr int kPhaseCount = 3;

/// Lower-case name of a phase ("stretch").
const char* phaseName(Phase phase);

/// A distance constraint between particles i and j with its rest length.
struct DistanceConstraint {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  float rest_length_m = 0.0f;
};

/// Editable input of a fabric. Units: metres and kg/m².
struct FabricDesc {
  /// Rest position of every particle (metres). At least 3 particles.
  std::vector<glm::vec3> rest_positions;
  /// Triangles, 3 indices each, counter-clockwise seen from the cloth's outside (front).
  std::vector<std::uint32_t> triangles;
  /// Areal density (kg/m²), > 0; a particle's mass is density × one third of its triangles' area.
  float areal_density_kg_m2 = 0.2f;
  /// Optional explicit constraint pairs per phase (rest lengths come from rest_positions). When all
  /// three are empty they are derived from the triangles: stretch = the unique triangle edges,
  /// bend = the two opposite vertices of each interior edge ("cross-edge" bending, as NvCloth);
  /// shear stays empty because a triangle's edges already resist shear.
  std::array<std::vector<std::array<std::uint32_t, 2>>, kPhaseCount> pairs;

  /// Checks counts, index bounds, finiteness, degenerate triangles and pairs, the density.
  core::Status validate() const;
};

/// A regular N×M particle grid in the XZ plane (y = 0), centred on the origin, front facing +Y:
/// structural edges (stretch), both quad diagonals (shear) and every-other-particle edges (bend).
/// Particle (col, row) has index row * columns + col; row runs along +Z, col along +X.
FabricDesc gridFabricDesc(int columns, int rows, float width_m, float depth_m,
                          float areal_density_kg_m2);

/// The immutable, validated fabric.
class Fabric {
 public:
  /// Validates `desc` and builds the fabric (masses, rest lengths, colouring).
  static core::Result<Fabric> build(const FabricDesc& desc);

  std::size_t particleCount() const { return m_rest_positions.size(); }
  std::span<const glm::vec3> restPositions() const { return m_rest_positions; }
  std::span<const std::uint32_t> triangles() const { return m_triangles; }
  /// Mass of each particle (kg), > 0.
  std::span<const float> masses() const { return m_masses; }
  float totalMass_kg() const { return m_total_mass_kg; }
  float arealDensity_kg_m2() const { return m_areal_density; }

  /// Constraints of one phase, sorted by colour.
  std::span<const DistanceConstraint> constraints(Phase phase) const {
    return m_constraints[static_cast<int>(phase)];
  }
  /// Colour boundaries of a phase: colour k is constraints(phase)[offsets[k], offsets[k+1]).
  std::span<const std::uint32_t> colourOffsets(Phase phase) const {
    return m_colour_offsets[static_cast<int>(phase)];
  }
  /// Shortest stretch rest length (metres).
  float minStretchLength_m() const { return m_min_stretch_m; }
  /// Mean stretch rest length (metres).
  float meanStretchLength_m() const { return m_mean_stretch_m; }

 private:
  Fabric() = default;
  std::vector<glm::vec3> m_rest_positions;
  std::vector<std::uint32_t> m_triangles;
  std::vector<float> m_masses;
  float m_total_mass_kg = 0.0f;
  float m_areal_density = 0.0f;
  std::array<std::vector<DistanceConstraint>, kPhaseCount> m_constraints;
  std::array<std::vector<std::uint32_t>, kPhaseCount> m_colour_offsets;
  float m_min_stretch_m = 0.0f;
  float m_mean_stretch_m = 0.0f;
};

/// Per-edge stretch strain |len/rest − 1| of a fabric's stretch constraints at `positions`.
std::vector<float> stretchStrain(const Fabric& fabric, std::span<const glm::vec3> positions);

/// Per-particle strain: the largest |len/rest − 1| over the particle's stretch edges (for fit maps).
std::vector<float> vertexStrain(const Fabric& fabric, std::span<const glm::vec3> positions);

}  // namespace figurine::cloth
