// Set-up shared by the engine tests that draw the test tube (test_tube.hpp): a renderer or a
// recorded test failure, the tube as a skinned mesh description, and the two-joint bend pose.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <gtest/gtest.h>

#include "engine/renderer.hpp"
#include "test_tube.hpp"

namespace figurine::engine {

/// The renderer `desc` describes, or nullptr after recording a test failure with the reason.
inline std::unique_ptr<Renderer> createRendererOrFail(const RendererDesc& desc) {
  auto r = Renderer::create(desc);
  if (!r) {
    ADD_FAILURE() << r.status().message();
    return nullptr;
  }
  return std::move(r).value();
}

/// The tube skinned to its two joints, skin shading, no morph targets. The spans borrow `tube`,
/// which must outlive the createMesh call.
inline MeshDesc skinnedTubeMesh(const Tube& tube) {
  MeshDesc d;
  d.positions = tube.positions;
  d.normals = tube.normals;
  d.joints = tube.joints;
  d.weights = tube.weights;
  d.joint_count = 2;
  d.indices = tube.indices;
  d.material.shading = ShadingModel::kSkin;
  return d;
}

/// Skinning matrices for the tube: joint 0 at rest, joint 1 turned by `deg` about +z through the
/// point (0, pivot_y, 0).
inline std::vector<glm::mat4> bendAbout(float pivot_y, float deg) {
  const glm::vec3 pivot(0.0f, pivot_y, 0.0f);
  return {glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), pivot) *
                               glm::rotate(glm::mat4(1.0f), glm::radians(deg), glm::vec3(0, 0, 1)) *
                               glm::translate(glm::mat4(1.0f), -pivot)};
}

}  // namespace figurine::engine
