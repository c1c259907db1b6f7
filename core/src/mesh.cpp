#include "core/mesh.hpp"

#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace figurine::core {
namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Status Mesh::validate() const {
  const size_t n = positions.size();
  auto sized = [n](size_t got, const char* name) -> Status {
    if (got != 0 && got != n) {
      return Status::invalidArgument(std::string("mesh ") + name + " has " + std::to_string(got) +
                                     " entries: must be 0 or one per vertex (" +
                                     std::to_string(n) + ")");
    }
    return Status::ok();
  };
  FIG_RETURN_IF_ERROR(sized(normals.size(), "normals"));
  FIG_RETURN_IF_ERROR(sized(uvs.size(), "uvs"));
  FIG_RETURN_IF_ERROR(sized(colors.size(), "colors"));
  FIG_RETURN_IF_ERROR(sized(joints.size(), "joints"));
  FIG_RETURN_IF_ERROR(sized(weights.size(), "weights"));
  if (joints.size() != weights.size()) {
    return Status::invalidArgument("mesh joints and weights must both be present or both absent");
  }
  if (indices.size() % 3 != 0) {
    return Status::invalidArgument("mesh index count " + std::to_string(indices.size()) +
                                   " is not a multiple of 3");
  }
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= n) {
      return Status::invalidArgument("mesh index " + std::to_string(i) + " = " +
                                     std::to_string(indices[i]) + " is not below the vertex count " +
                                     std::to_string(n));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!finite(positions[i])) {
      return Status::invalidArgument("mesh position " + std::to_string(i) + " is not finite");
    }
  }
  for (size_t i = 0; i < weights.size(); ++i) {
    const glm::vec4& w = weights[i];
    const float sum = w.x + w.y + w.z + w.w;
    if (!(std::fabs(sum - 1.0f) < 1e-3f) || w.x < 0 || w.y < 0 || w.z < 0 || w.w < 0) {
      return Status::invalidArgument("mesh skin weights of vertex " + std::to_string(i) +
                                     " sum to " + std::to_string(sum) +
                                     ": must be non-negative and sum to 1");
    }
  }
  return Status::ok();
}

void computeVertexNormals(Mesh& mesh) {
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    // The cross product's length is twice the area, so this weights by area.
    const glm::vec3 n = glm::cross(mesh.positions[b] - mesh.positions[a],
                                   mesh.positions[c] - mesh.positions[a]);
    mesh.normals[a] += n;
    mesh.normals[b] += n;
    mesh.normals[c] += n;
  }
  for (glm::vec3& n : mesh.normals) {
    const float len = glm::length(n);
    n = len > 0.0f ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
  }
}

}  // namespace figurine::core
