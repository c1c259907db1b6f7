// Plain triangle-mesh data shared by avatar, cloth and engine, plus borrowed views of it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <glm/gtc/type_precision.hpp>

#include "core/status.hpp"

namespace figurine::core {

/// An indexed triangle mesh in metres (Y up, +Z forward/front of the body, glTF conventions).
/// Optional attributes are either empty or have one entry per vertex.
struct Mesh {
  std::vector<glm::vec3> positions;     ///< metres
  std::vector<glm::vec3> normals;       ///< unit length (optional)
  std::vector<glm::vec2> uvs;           ///< texture coordinates (optional)
  std::vector<glm::vec4> colors;        ///< linear RGBA per vertex (optional; e.g. fit maps)
  std::vector<glm::u16vec4> joints;     ///< up to 4 skin influences: joint indices (optional)
  std::vector<glm::vec4> weights;       ///< matching weights, sum 1 (optional)
  std::vector<std::uint32_t> indices;   ///< 3 per triangle, counter-clockwise seen from outside

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return indices.size() / 3; }

  /// Checks sizes, index bounds, finiteness and weight normalisation.
  Status validate() const;
};

/// Recomputes area-weighted vertex normals from the triangles.
void computeVertexNormals(Mesh& mesh);

/// Borrowed read-only view of the arrays a renderer or collider needs.
struct MeshView {
  std::span<const glm::vec3> positions;
  std::span<const glm::vec3> normals;
  std::span<const std::uint32_t> indices;
};

inline MeshView view(const Mesh& m) { return {m.positions, m.normals, m.indices}; }

}  // namespace figurine::core
