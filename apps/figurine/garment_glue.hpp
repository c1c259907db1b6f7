// Glue between avatar figurines and the garment module: the figurine's body as plain garment
// data (regions from its landmarks and cutting planes, girth rings), shipped garment lookup and
// NAME:SIZE parsing, and the dressed glTF (body plus skinned garments).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avatar/pool.hpp"
#include "core/status.hpp"
#include "garment/drape.hpp"
#include "garment/pattern.hpp"

namespace figurine::app {

/// The body of pool member `member` for draping: triangles, regions (torso and pelvis around the
/// vertical axis through the chest/waist plane origins; arms from acromion to elbow; legs along
/// the thigh planes' normals, anchored at the crotch height) and rings (chest, waist, hip,
/// upper_arm_l, thigh_l with the figurine's girths, Grabbe 2003 eq. 13).
core::Result<garment::Body> bodyFromFigurine(const avatar::Pool& pool, int member);

/// A garment request "NAME:SIZE": NAME a shipped garment (assets/garments/NAME.json) or a path to
/// a garment file; SIZE one of its size labels.
struct GarmentRequest {
  garment::Pattern pattern;
  std::string size;
};
core::Result<GarmentRequest> resolveGarment(const std::string& spec);

/// Names of the shipped garments (assets/garments/*.json), sorted.
std::vector<std::string> shippedGarments();

/// Writes the dressed figurine: the figurine's glTF with its body mesh renamed "body" and one
/// mesh per draped garment, named after the garment, skinned to the body's skeleton (each garment
/// vertex takes the joints and weights of the nearest body vertex). With `fit_map`, garment vertex
/// colours show the stretch round the body (DrapedGarment::fit_strain, garment::fitMapColour:
/// blue 0 % → green 2-4 % → orange above the 4 % too-tight threshold → red at 8 %).
core::Status writeDressedGltf(const std::filesystem::path& figurine_glb,
                              const std::vector<garment::DrapedGarment>& garments, bool fit_map,
                              const std::filesystem::path& out);

}  // namespace figurine::app
