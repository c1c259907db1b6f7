// Biovision Hierarchy (BVH) motion capture: parser of the HIERARCHY + MOTION text format.
// Format reference: Meredith & Maddock 2001, "Motion capture file formats explained" (Univ. of
// Sheffield), §2: a joint tree with OFFSET and CHANNELS (any subset/order of X/Y/Z position and
// rotation, rotations in degrees applied in the listed order), End Site leaves, then
// "Frames: N", "Frame Time: T" and N lines of one number per channel.
// Values are kept in the file's units; the CMU conversion (cgspeed, B. Hahne 2008) uses the
// ASF length unit of 1/0.45 inch (kCmuBvhUnitM), but retargeting scales by leg length and does
// not need the unit.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "core/status.hpp"

namespace figurine::avatar {

/// Length of one unit of the CMU BVH conversion in metres (ASF "length 0.45": 1/0.45 inch).
inline constexpr float kCmuBvhUnitM = 0.0254f / 0.45f;

/// One BVH channel.
enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };
const char* bvhChannelName(BvhChannel c);  ///< "Xposition", ...

/// One joint (ROOT or JOINT) of the hierarchy.
struct BvhJoint {
  std::string name;
  int parent = -1;                   ///< index into BvhMotion::joints; parents come first
  glm::vec3 offset{0.0f};            ///< from the parent joint, file units
  std::vector<BvhChannel> channels;  ///< in file order
  int first_channel = 0;             ///< column of channels[0] in a frame
  bool has_end_site = false;
  glm::vec3 end_site{0.0f};          ///< End Site offset (file units) when has_end_site
};

/// A parsed BVH file.
struct BvhMotion {
  std::vector<BvhJoint> joints;
  int channel_count = 0;        ///< numbers per frame
  int frame_count = 0;
  float frame_time_s = 0.0f;    ///< > 0
  std::vector<float> frames;    ///< frame_count * channel_count values (degrees / file units)

  int find(std::string_view name) const;  ///< joint index or -1
  float value(int frame, int column) const { return frames[std::size_t(frame) * channel_count + column]; }
  /// Local rotation of `joint` in `frame`: the product of its rotation channels in file order
  /// (a "Zrotation Yrotation Xrotation" joint gives Rz * Ry * Rx, Meredith & Maddock §2.2).
  glm::quat localRotation(int joint, int frame) const;
  /// Local translation of `joint` in `frame`: offset plus its position channels.
  glm::vec3 localTranslation(int joint, int frame) const;
  /// Rest-pose position of every joint (all channels zero), file units.
  std::vector<glm::vec3> restPositions() const;
};

/// Limits that keep a hostile file from exhausting memory.
struct BvhLimits {
  int max_joints = 1024;
  long long max_values = 50'000'000;  ///< frame_count * channel_count
};

/// Parses BVH text. Errors (kParseError) name the line and what was expected: unknown keywords,
/// bad or unbalanced braces, a CHANNELS count outside 0..6 or different from the number of channel
/// names that follow, an unknown or repeated channel, duplicate joint names, a missing MOTION section, a non-number, a frame count
/// that does not match the data, a non-positive frame time.
core::Result<BvhMotion> parseBvh(std::string_view text, const BvhLimits& limits = {});

/// Reads and parses a .bvh file (errors are prefixed with the path).
core::Result<BvhMotion> loadBvh(const std::filesystem::path& path, const BvhLimits& limits = {});

}  // namespace figurine::avatar
