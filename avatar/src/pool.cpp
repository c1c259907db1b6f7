#include "avatar/pool.hpp"

#include <cmath>
#include <set>
#include <string>

#include <glm/geometric.hpp>

namespace figurine::avatar {

const char* planeQuantityName(PlaneQuantity q) {
  switch (q) {
    case PlaneQuantity::kGirth: return "girth";
    case PlaneQuantity::kWidth: return "width";
    case PlaneQuantity::kDepth: return "depth";
  }
  return "girth";
}

const char* planeSetName(PlaneSet s) {
  switch (s) {
    case PlaneSet::kGirth: return "E_u";
    case PlaneSet::kGirthLength: return "E_ul";
    case PlaneSet::kLengths: return "E_l";
  }
  return "E_u";
}

PlaneSet CuttingPlane::set() const {
  bool girth = false;
  int lengths = 0;
  for (const PlaneMeasurement& m : measurements) {
    if (m.quantity == PlaneQuantity::kGirth) girth = true;
    else ++lengths;
  }
  if (girth && lengths > 0) return PlaneSet::kGirthLength;
  if (girth) return PlaneSet::kGirth;
  return PlaneSet::kLengths;
}

int Pool::findMember(const std::string& name) const {
  for (std::size_t i = 0; i < members.size(); ++i)
    if (members[i].name == name) return static_cast<int>(i);
  return -1;
}
int Pool::findPlane(const std::string& name) const {
  for (std::size_t i = 0; i < planes.size(); ++i)
    if (planes[i].name == name) return static_cast<int>(i);
  return -1;
}
int Pool::findLandmark(const std::string& name) const {
  for (std::size_t i = 0; i < landmarks.size(); ++i)
    if (landmarks[i].name == name) return static_cast<int>(i);
  return -1;
}

PlaneFrame Pool::planeFrame(const CuttingPlane& plane) const {
  const Bone& b = skeleton.bones.at(static_cast<std::size_t>(plane.bone));
  return PlaneFrame::make(b.head_m + plane.cut * b.direction(), b.direction(), plane.tag);
}

HullFigures Pool::measurePlane(const CuttingPlane& plane,
                               const std::vector<glm::vec3>& positions) const {
  return measureHull(positions, plane.near, planeFrame(plane));
}

double Pool::planeValue(const CuttingPlane& plane, const PlaneMeasurement& m,
                        const std::vector<glm::vec3>& positions) const {
  HullFigures f = measurePlane(plane, positions);
  switch (m.quantity) {
    case PlaneQuantity::kGirth: return f.girth_m;
    case PlaneQuantity::kWidth: return f.width_m;
    case PlaneQuantity::kDepth: return f.depth_m;
  }
  return f.girth_m;
}

double Pool::verticalValue(const VerticalMeasure& v, const std::vector<glm::vec3>& positions) const {
  const glm::vec3 a = positions.at(landmarks.at(static_cast<std::size_t>(v.from)).vertex);
  if (v.to < 0) {
    float floor_y = positions.empty() ? 0.0f : positions[0].y;
    for (const glm::vec3& p : positions) floor_y = std::min(floor_y, p.y);
    return double(a.y) - floor_y;
  }
  const glm::vec3 b = positions.at(landmarks.at(static_cast<std::size_t>(v.to)).vertex);
  return glm::length(b - a);
}

core::Status Pool::validate() const {
  using core::Status;
  FIG_RETURN_IF_ERROR(skeleton.validate());
  FIG_RETURN_IF_ERROR(mesh.validate().withContext("pool mesh"));
  const std::size_t nv = mesh.vertexCount();
  if (nv == 0) return Status::invalidArgument("pool mesh: no vertices");
  if (mesh.joints.size() != nv || mesh.weights.size() != nv)
    return Status::invalidArgument("pool mesh: skin weights are required on every vertex");
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 4; ++k)
      if (mesh.weights[i][k] > 0.0f && mesh.joints[i][k] >= skeleton.bones.size())
        return Status::invalidArgument("vertex " + std::to_string(i) + ": joint " +
                                       std::to_string(mesh.joints[i][k]) + " must be below " +
                                       std::to_string(skeleton.bones.size()) + " bones");
  if (members.empty()) return Status::invalidArgument("pool: no members");
  if (base_member < 0 || base_member >= static_cast<int>(members.size()))
    return Status::invalidArgument("pool: base_member = " + std::to_string(base_member) +
                                   " must index one of " + std::to_string(members.size()) +
                                   " members");
  std::set<std::string> names;
  for (const PoolMember& m : members) {
    if (m.name.empty()) return Status::invalidArgument("pool member: name must not be empty");
    if (!names.insert(m.name).second)
      return Status::invalidArgument("pool member '" + m.name + "': name must be unique");
    if (m.positions.size() != nv || m.normals.size() != nv)
      return Status::invalidArgument("pool member '" + m.name + "': " +
                                     std::to_string(m.positions.size()) +
                                     " positions, must equal the base mesh's " +
                                     std::to_string(nv) + " vertices");
    for (const glm::vec3& p : m.positions)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return Status::invalidArgument("pool member '" + m.name + "': positions must be finite");
  }
  std::set<std::string> plane_names;
  for (const CuttingPlane& p : planes) {
    const std::string where = "plane '" + p.name + "'";
    if (p.name.empty() || !plane_names.insert(p.name).second)
      return Status::invalidArgument(where + ": name must be unique and non-empty");
    if (p.bone < 0 || p.bone >= static_cast<int>(skeleton.bones.size()))
      return Status::invalidArgument(where + ": bone = " + std::to_string(p.bone) +
                                     " must index one of " +
                                     std::to_string(skeleton.bones.size()) + " bones");
    if (!(p.cut >= 0.0f && p.cut <= 1.0f))
      return Status::invalidArgument(where + ": cut = " + std::to_string(p.cut) +
                                     " must be in [0, 1]");
    if (!std::isfinite(p.tag.x) || !std::isfinite(p.tag.y) || !std::isfinite(p.tag.z) ||
        glm::length(p.tag) < 1e-3f)
      return Status::invalidArgument(where + ": tag vector must be finite and non-zero");
    if (p.near.size() < 3)
      return Status::invalidArgument(where + ": near set has " + std::to_string(p.near.size()) +
                                     " vertices, needs at least 3");
    for (std::uint32_t i : p.near)
      if (i >= nv)
        return Status::invalidArgument(where + ": near vertex " + std::to_string(i) +
                                       " must be below " + std::to_string(nv));
    if (p.measurements.empty())
      return Status::invalidArgument(where + ": carries no measurement");
    int girths = 0;
    for (const PlaneMeasurement& m : p.measurements) {
      if (m.name.empty()) return Status::invalidArgument(where + ": measurement without a name");
      if (m.quantity == PlaneQuantity::kGirth) ++girths;
    }
    if (girths > 1) return Status::invalidArgument(where + ": carries more than one girth");
  }
  for (const BodyArea& a : areas) {
    if (a.planes.empty() || a.planes.size() > 2)
      return Status::invalidArgument("body area '" + a.name + "': has " +
                                     std::to_string(a.planes.size()) +
                                     " planes, must have one or two");
    for (int p : a.planes)
      if (p < 0 || p >= static_cast<int>(planes.size()))
        return Status::invalidArgument("body area '" + a.name + "': plane " + std::to_string(p) +
                                       " must index one of " + std::to_string(planes.size()));
    for (int b : a.bones)
      if (b < 0 || b >= static_cast<int>(skeleton.bones.size()))
        return Status::invalidArgument("body area '" + a.name + "': bone " + std::to_string(b) +
                                       " out of range");
  }
  if (vertex_area.size() != nv)
    return Status::invalidArgument("pool: vertex_area has " + std::to_string(vertex_area.size()) +
                                   " entries, must have one per vertex (" + std::to_string(nv) +
                                   ")");
  for (std::size_t i = 0; i < nv; ++i)
    if (vertex_area[i] >= areas.size())
      return Status::invalidArgument("vertex " + std::to_string(i) + ": area " +
                                     std::to_string(vertex_area[i]) + " must be below " +
                                     std::to_string(areas.size()));
  for (const Landmark& l : landmarks)
    if (l.vertex >= nv)
      return Status::invalidArgument("landmark '" + l.name + "': vertex " +
                                     std::to_string(l.vertex) + " must be below " +
                                     std::to_string(nv));
  for (const VerticalMeasure& v : vertical) {
    const int nl = static_cast<int>(landmarks.size());
    if (v.from < 0 || v.from >= nl || v.to < -1 || v.to >= nl)
      return Status::invalidArgument("vertical measurement '" + v.measurement +
                                     "': landmark index out of range");
  }
  return Status::ok();
}

core::Status addStandardVerticalMeasures(Pool& pool) {
  using MI = MeasurementId;
  struct Row {
    MI id;
    const char* from;
    const char* to;  // nullptr: height above the floor
  };
  static constexpr Row kRows[] = {
      {MI::kBodyHeight, "top_of_head", nullptr},
      {MI::kCervicaleHeight, "cervicale", nullptr},
      {MI::kShoulderHeight, "acromion_l", nullptr},
      {MI::kChestHeight, "chest_front", nullptr},
      {MI::kWaistHeight, "omphalion", nullptr},
      {MI::kIliacCrestHeight, "iliocristale_l", nullptr},
      {MI::kHipHeight, "trochanter_l", nullptr},
      {MI::kCrotchHeight, "crotch", nullptr},
      {MI::kKneeHeight, "knee_l", nullptr},
      {MI::kAnkleHeight, "ankle_l", nullptr},
      {MI::kArmLength, "acromion_l", "wrist_l"},
      {MI::kUpperArmLength, "acromion_l", "elbow_l"},
      {MI::kForearmLength, "elbow_l", "wrist_l"},
      {MI::kHandLength, "wrist_l", "hand_tip_l"},
      {MI::kFootLength, "heel_l", "toe_tip_l"},
  };
  auto find = [&](const char* name, int& index) -> core::Status {
    index = pool.findLandmark(name);
    if (index < 0) {
      return core::Status::notFound(std::string("landmark '") + name + "' (needed for " +
                                    "the vertical measurements) is missing from the pool");
    }
    return core::Status::ok();
  };
  for (const Row& r : kRows) {
    int from = -1, to = -1;
    FIG_RETURN_IF_ERROR(find(r.from, from));
    if (r.to) FIG_RETURN_IF_ERROR(find(r.to, to));
    pool.vertical.push_back({measurementName(r.id), from, to});
  }
  return core::Status::ok();
}

}  // namespace figurine::avatar
