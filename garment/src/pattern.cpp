#include "garment/pattern.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"

namespace figurine::garment {
namespace {

using core::Result;
using core::Status;
using Json = nlohmann::json;

std::string fmt(float v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// Signed area by the shoelace formula (positive = counter-clockwise).
float signedArea(const std::vector<glm::vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::vec2& u = p[i];
    const glm::vec2& v = p[(i + 1) % p.size()];
    a += static_cast<double>(u.x) * v.y - static_cast<double>(v.x) * u.y;
  }
  return static_cast<float>(0.5 * a);
}

float cross2(glm::vec2 a, glm::vec2 b) { return a.x * b.y - a.y * b.x; }

// Proper or touching intersection of closed segments [p1,p2] and [q1,q2] (orientation tests,
// Cormen et al., "Introduction to Algorithms" §33.1).
bool segmentsIntersect(glm::vec2 p1, glm::vec2 p2, glm::vec2 q1, glm::vec2 q2) {
  const float d1 = cross2(q2 - q1, p1 - q1), d2 = cross2(q2 - q1, p2 - q1);
  const float d3 = cross2(p2 - p1, q1 - p1), d4 = cross2(p2 - p1, q2 - p1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](glm::vec2 a, glm::vec2 b, glm::vec2 c, float d) {
    return d == 0.0f && std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) &&
           std::min(a.y, b.y) <= c.y && c.y <= std::max(a.y, b.y);
  };
  return on(q1, q2, p1, d1) || on(q1, q2, p2, d2) || on(p1, p2, q1, d3) || on(p1, p2, q2, d4);
}

Status checkPanelShape(const Panel& panel, const std::string& size) {
  const std::string where = "panel '" + panel.name + "' (size " + size + ")";
  const auto& p = panel.points_cm;
  if (p.size() < 3)
    return Status::invalidArgument(where + ": " + std::to_string(p.size()) +
                                   " points, a panel needs at least 3");
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y))
      return Status::invalidArgument(where + ": point " + std::to_string(i) + " is not finite");
    if (std::abs(p[i].x) > 1000.0f || std::abs(p[i].y) > 1000.0f)
      return Status::invalidArgument(where + ": point " + std::to_string(i) +
                                     " lies beyond 1000 cm of the origin");
    const float len = glm::length(p[(i + 1) % p.size()] - p[i]);
    if (len < 0.1f)
      return Status::invalidArgument(where + ": edge " + std::to_string(i) + " is " + fmt(len) +
                                     " cm long, edges must be at least 0.1 cm");
  }
  // All points on one line: a zero-area panel (reported as such, not as self-intersecting).
  float spread = 0.0f;
  const glm::vec2 dir = glm::normalize(p[1] - p[0]);
  for (const glm::vec2& q : p) spread = std::max(spread, std::abs(cross2(dir, q - p[0])));
  if (spread < 1e-3f)
    return Status::invalidArgument(where + ": all points lie on one line, area = 0 cm² (zero-area panel)");
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // neighbours share a corner
      if (segmentsIntersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
        return Status::invalidArgument(where + ": edges " + std::to_string(i) + " and " +
                                       std::to_string(j) + " intersect (self-intersecting panel)");
    }
  }
  const float area = signedArea(p);
  if (std::abs(area) < 1.0f)
    return Status::invalidArgument(where + ": area = " + fmt(std::abs(area)) +
                                   " cm², a panel needs at least 1 cm² (zero-area panel)");
  if (area < 0.0f)
    return Status::invalidArgument(where + ": points run clockwise (area " + fmt(area) +
                                   " cm²), they must run counter-clockwise seen from outside");
  return Status::ok();
}

// --- JSON helpers: every error names the field path. ---
Status need(const Json& j, const char* key, const std::string& path) {
  if (!j.is_object() || !j.contains(key))
    return Status::parseError(path + "." + key + " is missing");
  return Status::ok();
}

Result<float> getFloat(const Json& j, const char* key, const std::string& path,
                       std::optional<float> fallback = std::nullopt) {
  if (!j.contains(key)) {
    if (fallback) return *fallback;
    return Status::parseError(path + "." + key + " is missing");
  }
  const Json& v = j.at(key);
  if (!v.is_number())
    return Status::parseError(path + "." + key + " = " + v.dump() + " must be a number");
  const float f = v.get<float>();
  if (!std::isfinite(f)) return Status::parseError(path + "." + key + " is not finite");
  return f;
}

Result<std::string> getString(const Json& j, const char* key, const std::string& path,
                              std::optional<std::string> fallback = std::nullopt) {
  if (!j.contains(key)) {
    if (fallback) return *fallback;
    return Status::parseError(path + "." + key + " is missing");
  }
  const Json& v = j.at(key);
  if (!v.is_string())
    return Status::parseError(path + "." + key + " = " + v.dump() + " must be a string");
  return v.get<std::string>();
}

Result<int> getInt(const Json& j, const char* key, const std::string& path) {
  FIG_RETURN_IF_ERROR(need(j, key, path));
  const Json& v = j.at(key);
  if (!v.is_number_integer())
    return Status::parseError(path + "." + key + " = " + v.dump() + " must be an integer");
  const long long x = v.get<long long>();
  if (x < 0 || x > 100000)
    return Status::parseError(path + "." + key + " = " + v.dump() + " must be in 0..100000");
  return static_cast<int>(x);
}

Result<std::vector<glm::vec2>> getPoints(const Json& j, const char* key, const std::string& path) {
  FIG_RETURN_IF_ERROR(need(j, key, path));
  const Json& a = j.at(key);
  if (!a.is_array()) return Status::parseError(path + "." + key + " must be an array of [x, y]");
  std::vector<glm::vec2> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Json& e = a[i];
    if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
      return Status::parseError(path + "." + key + "[" + std::to_string(i) + "] = " + e.dump() +
                                " must be [x, y] in cm");
    out.emplace_back(e[0].get<float>(), e[1].get<float>());
  }
  return out;
}

Status range(float v, float lo, float hi, const std::string& field, const char* unit) {
  if (!(v >= lo && v <= hi))
    return Status::invalidArgument(field + " = " + fmt(v) + " " + unit + " must be in " +
                                   fmt(lo) + ".." + fmt(hi));
  return Status::ok();
}

Result<SeamSide> parseSide(const Json& j, const std::string& path) {
  if (!j.is_object()) return Status::parseError(path + " must be an object");
  SeamSide s;
  FIG_ASSIGN_OR_RETURN(s.panel, getString(j, "panel", path));
  FIG_ASSIGN_OR_RETURN(s.from, getInt(j, "from", path));
  FIG_ASSIGN_OR_RETURN(s.to, getInt(j, "to", path));
  if (j.contains("reversed")) {
    if (!j["reversed"].is_boolean()) return Status::parseError(path + ".reversed must be a boolean");
    s.reversed = j["reversed"].get<bool>();
  }
  return s;
}

Result<Pattern> parseJson(const Json& root) {
  if (!root.is_object()) return Status::parseError("the top level must be an object");
  FIG_ASSIGN_OR_RETURN(std::string format, getString(root, "format", ""));
  if (format != "figurine-garment")
    return Status::parseError("format = \"" + format + "\" must be \"figurine-garment\"");
  FIG_ASSIGN_OR_RETURN(float version, getFloat(root, "version", ""));
  if (version != 1.0f) return Status::unsupported("version = " + fmt(version) + ": only 1 is known");
  FIG_ASSIGN_OR_RETURN(std::string units, getString(root, "units", "", std::string("cm")));
  if (units != "cm") return Status::parseError("units = \"" + units + "\" must be \"cm\"");

  Pattern p;
  FIG_ASSIGN_OR_RETURN(p.name, getString(root, "name", ""));
  FIG_ASSIGN_OR_RETURN(p.description, getString(root, "description", "", std::string()));
  FIG_ASSIGN_OR_RETURN(p.sex, getString(root, "sex", "", std::string("female")));
  FIG_ASSIGN_OR_RETURN(p.base_size, getString(root, "base_size", ""));
  FIG_RETURN_IF_ERROR(need(root, "sizes", ""));
  if (!root["sizes"].is_array()) return Status::parseError(".sizes must be an array of labels");
  for (const Json& s : root["sizes"]) {
    if (!s.is_string()) return Status::parseError(".sizes entry " + s.dump() + " must be a string");
    p.sizes.push_back(s.get<std::string>());
  }
  if (root.contains("seam_tolerance")) {
    const Json& t = root["seam_tolerance"];
    FIG_ASSIGN_OR_RETURN(p.seam_tolerance_cm, getFloat(t, "cm", ".seam_tolerance", 1.0f));
    FIG_ASSIGN_OR_RETURN(p.seam_tolerance_fraction,
                         getFloat(t, "fraction", ".seam_tolerance", 0.03f));
  }

  FIG_RETURN_IF_ERROR(need(root, "fabric", ""));
  {
    const Json& f = root["fabric"];
    const std::string fp = ".fabric";
    FabricSpec& fs = p.fabric;
    FIG_ASSIGN_OR_RETURN(fs.name, getString(f, "name", fp, std::string("fabric")));
    FIG_ASSIGN_OR_RETURN(fs.areal_density_g_m2, getFloat(f, "areal_density_g_m2", fp));
    FIG_ASSIGN_OR_RETURN(fs.stretch_compliance, getFloat(f, "stretch_compliance", fp, 0.0f));
    FIG_ASSIGN_OR_RETURN(fs.shear_compliance, getFloat(f, "shear_compliance", fp, 1e-5f));
    FIG_ASSIGN_OR_RETURN(fs.bend_compliance, getFloat(f, "bend_compliance", fp, 2e-2f));
    FIG_ASSIGN_OR_RETURN(fs.thickness_mm, getFloat(f, "thickness_mm", fp, 1.0f));
    FIG_ASSIGN_OR_RETURN(fs.friction, getFloat(f, "friction", fp, 0.4f));
  }

  if (root.contains("layer")) {
    const Json& l = root["layer"];
    if (!l.is_number_integer()) return Status::parseError(".layer = " + l.dump() + " must be an integer 1..9");
    const auto v = l.get<std::int64_t>();
    if (v < 1 || v > 9) return Status::invalidArgument("layer = " + std::to_string(v) + " must be in 1..9");
    p.layer = static_cast<int>(v);
  }

  FIG_RETURN_IF_ERROR(need(root, "panels", ""));
  if (!root["panels"].is_array()) return Status::parseError(".panels must be an array");
  for (std::size_t i = 0; i < root["panels"].size(); ++i) {
    const Json& jp = root["panels"][i];
    const std::string pp = ".panels[" + std::to_string(i) + "]";
    if (!jp.is_object()) return Status::parseError(pp + " must be an object");
    Panel panel;
    FIG_ASSIGN_OR_RETURN(panel.name, getString(jp, "name", pp));
    FIG_ASSIGN_OR_RETURN(panel.points_cm, getPoints(jp, "points", pp));
    if (jp.contains("grade_cm_per_step")) {
      FIG_ASSIGN_OR_RETURN(panel.grade_cm_per_step, getPoints(jp, "grade_cm_per_step", pp));
    }
    if (jp.contains("grain")) {
      const Json& g = jp["grain"];
      if (!g.is_array() || g.size() != 2 || !g[0].is_number() || !g[1].is_number())
        return Status::parseError(pp + ".grain = " + g.dump() + " must be [x, y]");
      panel.grain = {g[0].get<float>(), g[1].get<float>()};
    }
    FIG_RETURN_IF_ERROR(need(jp, "placement", pp));
    const Json& pl = jp["placement"];
    FIG_ASSIGN_OR_RETURN(panel.placement.region, getString(pl, "region", pp + ".placement"));
    FIG_ASSIGN_OR_RETURN(panel.placement.side,
                         getString(pl, "side", pp + ".placement", std::string("front")));
    FIG_ASSIGN_OR_RETURN(panel.placement.anchor_y_cm, getFloat(pl, "anchor_y_cm", pp + ".placement"));
    p.panels.push_back(std::move(panel));
  }

  if (root.contains("seams")) {
    if (!root["seams"].is_array()) return Status::parseError(".seams must be an array");
    for (std::size_t i = 0; i < root["seams"].size(); ++i) {
      const Json& js = root["seams"][i];
      const std::string sp = ".seams[" + std::to_string(i) + "]";
      if (!js.is_object()) return Status::parseError(sp + " must be an object");
      Seam s;
      FIG_ASSIGN_OR_RETURN(s.name, getString(js, "name", sp, "seam " + std::to_string(i)));
      FIG_RETURN_IF_ERROR(need(js, "a", sp));
      FIG_RETURN_IF_ERROR(need(js, "b", sp));
      FIG_ASSIGN_OR_RETURN(s.a, parseSide(js["a"], sp + ".a"));
      FIG_ASSIGN_OR_RETURN(s.b, parseSide(js["b"], sp + ".b"));
      p.seams.push_back(std::move(s));
    }
  }
  if (root.contains("measures")) {
    if (!root["measures"].is_array()) return Status::parseError(".measures must be an array");
    for (std::size_t i = 0; i < root["measures"].size(); ++i) {
      const Json& jm = root["measures"][i];
      const std::string mp = ".measures[" + std::to_string(i) + "]";
      if (!jm.is_object()) return Status::parseError(mp + " must be an object");
      Measure m;
      FIG_ASSIGN_OR_RETURN(m.name, getString(jm, "name", mp));
      FIG_ASSIGN_OR_RETURN(m.region, getString(jm, "region", mp, m.name));
      FIG_ASSIGN_OR_RETURN(m.y_cm, getFloat(jm, "y_cm", mp));
      FIG_ASSIGN_OR_RETURN(m.grade_y_cm_per_step, getFloat(jm, "grade_y_cm_per_step", mp, 0.0f));
      if (jm.contains("design_ease_cm")) {
        const Json& je = jm["design_ease_cm"];
        if (!je.is_array() || je.size() != p.sizes.size())
          return Status::parseError(mp + ".design_ease_cm must be an array of " +
                                    std::to_string(p.sizes.size()) + " numbers (one per size)");
        for (std::size_t k = 0; k < je.size(); ++k) {
          if (!je[k].is_number() || !std::isfinite(je[k].get<float>()))
            return Status::parseError(mp + ".design_ease_cm[" + std::to_string(k) + "] = " + je[k].dump() +
                                      " must be a number");
          const float e = je[k].get<float>();
          FIG_RETURN_IF_ERROR(range(e, -20.0f, 60.0f, mp + ".design_ease_cm[" + std::to_string(k) + "]", "cm"));
          m.design_ease_cm.push_back(e);
        }
      }
      FIG_RETURN_IF_ERROR(need(jm, "panels", mp));
      if (!jm["panels"].is_array()) return Status::parseError(mp + ".panels must be an array");
      for (const Json& n : jm["panels"]) {
        if (!n.is_string()) return Status::parseError(mp + ".panels entry must be a string");
        m.panels.push_back(n.get<std::string>());
      }
      p.measures.push_back(std::move(m));
    }
  }
  return p;
}

}  // namespace

float Measure::designEase_cm(const std::vector<std::string>& size_labels, std::string_view label) const {
  const auto it = std::find(size_labels.begin(), size_labels.end(), label);
  if (it == size_labels.end() || design_ease_cm.size() != size_labels.size())
    return std::numeric_limits<float>::quiet_NaN();
  return design_ease_cm[static_cast<std::size_t>(it - size_labels.begin())];
}

int Pattern::panelIndex(std::string_view panel_name) const {
  for (std::size_t i = 0; i < panels.size(); ++i)
    if (panels[i].name == panel_name) return static_cast<int>(i);
  return -1;
}

core::Result<int> Pattern::sizeStep(std::string_view label) const {
  const auto it = std::find(sizes.begin(), sizes.end(), label);
  const auto base = std::find(sizes.begin(), sizes.end(), base_size);
  if (it == sizes.end() || base == sizes.end()) {
    std::string known;
    for (const auto& s : sizes) known += (known.empty() ? "" : ", ") + s;
    return Status::notFound("size '" + std::string(label) + "' is not a size of garment '" + name +
                            "' (sizes: " + known + ")");
  }
  return static_cast<int>(it - base);
}

core::Result<std::vector<Panel>> Pattern::gradedPanels(std::string_view label) const {
  FIG_ASSIGN_OR_RETURN(const int step, sizeStep(label));
  std::vector<Panel> out = panels;
  for (Panel& pn : out) {
    // Grading by rule: each point moves by its per-step displacement times the step count.
    for (std::size_t i = 0; i < pn.grade_cm_per_step.size() && i < pn.points_cm.size(); ++i)
      pn.points_cm[i] += pn.grade_cm_per_step[i] * static_cast<float>(step);
  }
  return out;
}

core::Result<float> Pattern::finishedGirth_cm(const Measure& m, std::string_view label) const {
  FIG_ASSIGN_OR_RETURN(const int step, sizeStep(label));
  FIG_ASSIGN_OR_RETURN(const std::vector<Panel> graded, gradedPanels(label));
  const float y = m.y_cm + m.grade_y_cm_per_step * static_cast<float>(step);
  float girth = 0.0f;
  for (const std::string& pn : m.panels) {
    const int k = panelIndex(pn);
    if (k < 0) return Status::notFound("measure '" + m.name + "': unknown panel '" + pn + "'");
    // Width of the polygon along the line y: the sum of the inside intervals between the sorted
    // crossings of the boundary (even-odd rule).
    const auto& p = graded[static_cast<std::size_t>(k)].points_cm;
    std::vector<float> xs;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const glm::vec2 a = p[i], b = p[(i + 1) % p.size()];
      if ((a.y <= y && b.y > y) || (b.y <= y && a.y > y))
        xs.push_back(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t i = 0; i + 1 < xs.size(); i += 2) girth += xs[i + 1] - xs[i];
  }
  return girth;
}

int seamSidePointCount(const SeamSide& side, int point_count) {
  const int n = point_count;
  const int d = side.reversed ? (side.from - side.to) : (side.to - side.from);
  return ((d % n) + n) % n + 1;
}

std::vector<int> seamSidePoints(const SeamSide& side, int point_count) {
  std::vector<int> out;
  const int count = seamSidePointCount(side, point_count);
  const int dir = side.reversed ? -1 : 1;
  for (int k = 0; k < count; ++k)
    out.push_back(((side.from + dir * k) % point_count + point_count) % point_count);
  return out;
}

float seamSideLength_cm(const SeamSide& side, const Panel& panel) {
  const int n = static_cast<int>(panel.points_cm.size());
  const std::vector<int> idx = seamSidePoints(side, n);
  float len = 0.0f;
  for (std::size_t k = 0; k + 1 < idx.size(); ++k)
    len += glm::length(panel.points_cm[static_cast<std::size_t>(idx[k + 1])] -
                       panel.points_cm[static_cast<std::size_t>(idx[k])]);
  return len;
}

core::Status Pattern::validate() const {
  if (name.empty()) return Status::invalidArgument("name is empty");
  if (sex != "female" && sex != "male")
    return Status::invalidArgument("sex = \"" + sex + "\" must be \"female\" or \"male\"");
  if (sizes.empty()) return Status::invalidArgument("sizes is empty, a garment needs at least one");
  if (layer < 1 || layer > 9) return Status::invalidArgument("layer = " + std::to_string(layer) + " must be in 1..9");
  std::set<std::string> labels;
  for (const auto& s : sizes)
    if (s.empty() || !labels.insert(s).second)
      return Status::invalidArgument("sizes: label '" + s + "' is empty or repeated");
  if (!labels.count(base_size))
    return Status::notFound("base_size = '" + base_size + "' is not one of sizes");
  FIG_RETURN_IF_ERROR(range(seam_tolerance_cm, 0.0f, 10.0f, "seam_tolerance.cm", "cm"));
  FIG_RETURN_IF_ERROR(range(seam_tolerance_fraction, 0.0f, 0.5f, "seam_tolerance.fraction", ""));
  FIG_RETURN_IF_ERROR(range(fabric.areal_density_g_m2, 20.0f, 1000.0f, "fabric.areal_density_g_m2", "g/m²"));
  FIG_RETURN_IF_ERROR(range(fabric.stretch_compliance, 0.0f, 1e-2f, "fabric.stretch_compliance", "m/N"));
  FIG_RETURN_IF_ERROR(range(fabric.shear_compliance, 0.0f, 1.0f, "fabric.shear_compliance", "m/N"));
  FIG_RETURN_IF_ERROR(range(fabric.bend_compliance, 0.0f, 10.0f, "fabric.bend_compliance", "m/N"));
  FIG_RETURN_IF_ERROR(range(fabric.thickness_mm, 0.1f, 10.0f, "fabric.thickness_mm", "mm"));
  FIG_RETURN_IF_ERROR(range(fabric.friction, 0.0f, 2.0f, "fabric.friction", ""));
  if (panels.empty()) return Status::invalidArgument("panels is empty, a garment needs at least one");

  static const std::set<std::string> kRegions = {"torso",    "pelvis",   "left_arm",
                                                 "right_arm", "left_leg", "right_leg"};
  static const std::set<std::string> kSides = {"front", "back", "left", "right"};
  std::set<std::string> names;
  for (const Panel& pn : panels) {
    if (pn.name.empty() || !names.insert(pn.name).second)
      return Status::invalidArgument("panel name '" + pn.name + "' is empty or repeated");
    if (!pn.grade_cm_per_step.empty() && pn.grade_cm_per_step.size() != pn.points_cm.size())
      return Status::invalidArgument("panel '" + pn.name + "': grade_cm_per_step has " +
                                     std::to_string(pn.grade_cm_per_step.size()) +
                                     " entries, points has " + std::to_string(pn.points_cm.size()));
    for (const glm::vec2& g : pn.grade_cm_per_step)
      if (!std::isfinite(g.x) || !std::isfinite(g.y) || std::abs(g.x) > 20 || std::abs(g.y) > 20)
        return Status::invalidArgument("panel '" + pn.name +
                                       "': a grading step must be finite and within 20 cm");
    const float gl = glm::length(pn.grain);
    if (!std::isfinite(gl) || gl < 1e-3f)
      return Status::invalidArgument("panel '" + pn.name + "': grain must be a non-zero direction");
    if (!kRegions.count(pn.placement.region))
      return Status::invalidArgument("panel '" + pn.name + "': placement.region = \"" +
                                     pn.placement.region +
                                     "\" must be torso, pelvis, left_arm, right_arm, left_leg or right_leg");
    if (!kSides.count(pn.placement.side))
      return Status::invalidArgument("panel '" + pn.name + "': placement.side = \"" +
                                     pn.placement.side + "\" must be front, back, left or right");
  }

  // Seam references are size independent; lengths are checked in every size.
  for (const Seam& s : seams) {
    for (const SeamSide* side : {&s.a, &s.b}) {
      const int k = panelIndex(side->panel);
      if (k < 0) return Status::notFound("seam '" + s.name + "': unknown panel '" + side->panel + "'");
      const int n = static_cast<int>(panels[static_cast<std::size_t>(k)].points_cm.size());
      if (side->from >= n || side->to >= n || side->from == side->to)
        return Status::invalidArgument("seam '" + s.name + "': on panel '" + side->panel +
                                       "' from = " + std::to_string(side->from) + ", to = " +
                                       std::to_string(side->to) +
                                       " must be two different points of its " +
                                       std::to_string(n) + "");
    }
  }
  // Each panel edge may belong to one seam side only.
  std::set<std::pair<int, int>> used;
  for (const Seam& s : seams) {
    for (const SeamSide* side : {&s.a, &s.b}) {
      const int k = panelIndex(side->panel);
      const int n = static_cast<int>(panels[static_cast<std::size_t>(k)].points_cm.size());
      const std::vector<int> idx = seamSidePoints(*side, n);
      for (std::size_t q = 0; q + 1 < idx.size(); ++q) {
        const int edge = side->reversed ? idx[q + 1] : idx[q];
        if (!used.insert({k, edge}).second)
          return Status::invalidArgument("seam '" + s.name + "': edge " + std::to_string(edge) +
                                         " of panel '" + side->panel +
                                         "' is already sewn by another seam");
      }
    }
  }
  for (const Measure& m : measures) {
    if (m.panels.empty()) return Status::invalidArgument("measure '" + m.name + "' lists no panels");
    for (const auto& pn : m.panels)
      if (panelIndex(pn) < 0)
        return Status::notFound("measure '" + m.name + "': unknown panel '" + pn + "'");
  }

  for (const std::string& size : sizes) {
    FIG_ASSIGN_OR_RETURN(const std::vector<Panel> graded, gradedPanels(size));
    for (const Panel& pn : graded) FIG_RETURN_IF_ERROR(checkPanelShape(pn, size));
    for (const Seam& s : seams) {
      const Panel& pa = graded[static_cast<std::size_t>(panelIndex(s.a.panel))];
      const Panel& pb = graded[static_cast<std::size_t>(panelIndex(s.b.panel))];
      const float la = seamSideLength_cm(s.a, pa), lb = seamSideLength_cm(s.b, pb);
      const float tol = std::max(seam_tolerance_cm, seam_tolerance_fraction * std::max(la, lb));
      if (std::abs(la - lb) > tol)
        return Status::invalidArgument("seam '" + s.name + "' (size " + size + "): side a on '" +
                                       s.a.panel + "' is " + fmt(la) + " cm, side b on '" +
                                       s.b.panel + "' is " + fmt(lb) +
                                       " cm; they may differ by at most " + fmt(tol) + " cm");
    }
  }
  return Status::ok();
}

core::Result<Pattern> parsePattern(std::string_view json_text, const std::string& source) {
  Json root = Json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (root.is_discarded()) return Status::parseError(source + ": not valid JSON");
  Result<Pattern> p = parseJson(root);
  if (!p) return p.status().withContext(source);
  const Status s = p->validate();
  if (!s) return s.withContext(source);
  return p;
}

core::Result<Pattern> loadPattern(const std::filesystem::path& path) {
  FIG_ASSIGN_OR_RETURN(const std::string text, core::readFileText(path));
  return parsePattern(text, path.string());
}

}  // namespace figurine::garment
