// A pool of base figurines (Grabbe 2003 §3-4): members of ONE figurine (e.g. thin, average, thick)
// sharing vertex order, connectivity, skeleton and skin weights, plus the cutting planes, body
// areas and landmarks that the individualisation (issue 5) measures and interpolates.
// File format: glTF 2.0 binary, see assets/README.md ("Pool file format").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "avatar/hull.hpp"
#include "avatar/measurement.hpp"
#include "avatar/skeleton.hpp"
#include "core/mesh.hpp"
#include "core/status.hpp"

namespace figurine::avatar {

/// What a plane measures.
enum class PlaneQuantity { kGirth, kWidth, kDepth };
const char* planeQuantityName(PlaneQuantity q);  ///< "girth" / "width" / "depth"

/// One measurement carried by a cutting plane.
struct PlaneMeasurement {
  std::string name;                           ///< measurement identifier, e.g. "waist_girth"
  PlaneQuantity quantity = PlaneQuantity::kGirth;
};

/// The paper's three plane sets (§4.2.1.2): one girth (E_u), a girth plus one length (E_ul), or
/// one or two lengths (E_l).
enum class PlaneSet { kGirth, kGirthLength, kLengths };
const char* planeSetName(PlaneSet s);  ///< "E_u" / "E_ul" / "E_l"

/// A cutting plane e_i (Grabbe 2003 §4.2.1.2). Its origin is head + cut * (tail - head) of its
/// bone and its normal the bone direction (eq. 8); the tag vector fixes the in-plane axis u along
/// which widths are taken (eqs. 9, 14; v = n x u gives depths).
struct CuttingPlane {
  std::string name;                 ///< e.g. "waist"
  int bone = -1;                    ///< index into the skeleton
  float cut = 0.5f;                 ///< position along the bone, [0, 1]
  glm::vec3 tag{1.0f, 0.0f, 0.0f};  ///< width direction in rest pose (unit, not along the bone)
  std::vector<std::uint32_t> near;  ///< near(e_i), eq. 12: vertex indices whose hull is measured
  std::vector<PlaneMeasurement> measurements;

  PlaneSet set() const;
};

/// A body area b_i (§4.2.1.3): the vertices between one or two planes that take their
/// interpolation factor from those planes (eq. 21).
struct BodyArea {
  std::string name;
  std::vector<int> bones;   ///< bones the area covers
  std::vector<int> planes;  ///< one or two indices into Pool::planes
};

/// A named vertex used by vertical measurements (e.g. "crotch", "top_of_head").
struct Landmark {
  std::string name;
  std::uint32_t vertex = 0;
};

/// How a vertical measurement is taken on a figurine: the height of a landmark above the floor
/// (the lowest vertex), or the straight distance between two landmarks.
struct VerticalMeasure {
  std::string measurement;  ///< e.g. "body_height"
  int from = -1;            ///< landmark index
  int to = -1;              ///< landmark index, or -1 for "height above the floor"
};

/// One member: vertex positions and normals (same order and connectivity as the base mesh).
struct PoolMember {
  std::string name;                ///< "thin", "average", "thick", ...
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
};

/// The whole pool.
struct Pool {
  Sex sex = Sex::kFemale;
  Skeleton skeleton;
  /// Shared topology, UVs and skin weights (joints index Skeleton::bones); positions/normals are
  /// those of member `base_member`.
  core::Mesh mesh;
  std::vector<PoolMember> members;
  int base_member = 0;                 ///< the member stored as the glTF base mesh ("average")
  std::vector<CuttingPlane> planes;
  std::vector<BodyArea> areas;
  std::vector<std::uint16_t> vertex_area;  ///< area index of every vertex (eq. 10)
  std::vector<Landmark> landmarks;
  std::vector<VerticalMeasure> vertical;
  std::string description;             ///< provenance (generator, data source)

  int findMember(const std::string& name) const;
  int findPlane(const std::string& name) const;
  int findLandmark(const std::string& name) const;

  /// Frame of `plane` in the rest skeleton (eqs. 8-9).
  PlaneFrame planeFrame(const CuttingPlane& plane) const;
  /// Measures every measurement of `plane` on `positions` (metres).
  HullFigures measurePlane(const CuttingPlane& plane, const std::vector<glm::vec3>& positions) const;
  /// Value in metres of one plane measurement.
  double planeValue(const CuttingPlane& plane, const PlaneMeasurement& m,
                    const std::vector<glm::vec3>& positions) const;
  /// Value in metres of a vertical measurement on `positions`.
  double verticalValue(const VerticalMeasure& v, const std::vector<glm::vec3>& positions) const;

  /// Checks every invariant (sizes, indices, weights, member topology, areas) and names the
  /// first broken one.
  core::Status validate() const;
};

/// Appends the 15 vertical measurements, taken between the standard landmarks both pool sources
/// name (top_of_head, cervicale, acromion_l, chest_front, omphalion, iliocristale_l, trochanter_l,
/// crotch, knee_l, ankle_l, elbow_l, wrist_l, hand_tip_l, heel_l, toe_tip_l), to
/// `pool.vertical`. Fails naming the first landmark the pool lacks.
core::Status addStandardVerticalMeasures(Pool& pool);

/// Writes `pool` as a .glb (see assets/README.md), atomically.
core::Status savePool(const Pool& pool, const std::filesystem::path& path);
/// Encodes `pool` as .glb bytes (what savePool writes).
core::Result<std::vector<std::uint8_t>> encodePool(const Pool& pool);
/// Reads and validates a pool .glb; errors name the file and the broken field.
core::Result<Pool> loadPool(const std::filesystem::path& path);

}  // namespace figurine::avatar
