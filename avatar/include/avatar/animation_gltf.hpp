// glTF 2.0 animations <-> Clip, through core::gltf::Document.
// Channels address nodes; a node maps to a bone by name. glTF stores absolute local TRS values,
// our clips rest-relative ones (see animation.hpp): rotations are the same (our rest rotations are
// the identity), translations differ by the node's rest translation.
#pragma once

#include <string>

#include "avatar/animation.hpp"
#include "avatar/skeleton.hpp"
#include "core/gltf.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// Index of the animation called `name` in `doc`, or -1.
int findGltfAnimation(const core::gltf::Document& doc, const std::string& name);

/// Converts animation `index` of `doc` into a Clip. Rotation channels of nodes with a non-identity
/// rest rotation are rejected (kUnsupported) because our skeletons have none; weights channels
/// are ignored and reported in `warning` (may be null). Step, linear and cubic-spline samplers are
/// kept as they are. reference_leg_length_m is set from `skeleton` when given (non-null), so the
/// translations scale when the clip is bound to another figurine of the same pool.
core::Result<Clip> clipFromGltf(const core::gltf::Document& doc, int index,
                                const Skeleton* skeleton = nullptr, std::string* warning = nullptr);

/// Appends `clip` to `doc` as a glTF animation, one channel per animated property of every bone
/// whose name matches a node (tracks of bones without a node are rejected, kNotFound). Translation
/// values are written as the node's rest translation plus the offset scaled from the clip's
/// reference leg length to `skeleton`'s (pass the skeleton the document's nodes were made from).
core::Status appendClipToGltf(const Clip& clip, const Skeleton& skeleton, core::gltf::Document& doc);

}  // namespace figurine::avatar
