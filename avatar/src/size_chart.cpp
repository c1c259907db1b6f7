#include "avatar/size_chart.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/file_io.hpp"

namespace figurine::avatar {
namespace {

constexpr std::string_view kDefaultChartJson =
#include "size_chart_default.inc"
    ;

using Json = nlohmann::json;

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// Canonical form of a label for comparison: upper case, "2XL" → "XXL", "3XL"/"XXXL" alike.
std::string canonicalLabel(std::string_view s) {
  std::string u = upper(s);
  u.erase(std::remove_if(u.begin(), u.end(), [](char c) { return c == ' '; }), u.end());
  if (u == "2XL") return "XXL";
  if (u == "XXXL") return "3XL";
  if (u == "4XL" || u == "XXXXL") return "4XL";
  return u;
}

std::string shortJson(const Json& j) {
  std::string s = j.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

bool positiveNumber(const Json& j, double& v) {
  if (!j.is_number()) return false;
  v = j.get<double>();
  return std::isfinite(v) && v > 0.0;
}

}  // namespace

std::string_view defaultSizeChartJson() { return kDefaultChartJson; }

const char* defaultSizeLabel(Sex sex) { return sex == Sex::kFemale ? "38" : "50"; }

core::Result<SizeChart> SizeChart::parse(std::string_view json_text, const std::string& origin) {
  Json doc;
  try {
    doc = Json::parse(json_text.begin(), json_text.end());
  } catch (const Json::parse_error& e) {
    return core::Status::parseError(origin + ": not valid JSON (byte " + std::to_string(e.byte) +
                                    ")");
  } catch (const Json::exception&) {
    // The parser also throws out_of_range for numbers beyond double (e.g. 1e999).
    return core::Status::parseError(origin + ": not valid JSON (a number is out of range for a double)");
  }
  if (!doc.is_object()) return core::Status::parseError(origin + ": the chart must be a JSON object");
  if (doc.contains("format") && doc["format"] != "figurine-size-chart") {
    return core::Status::parseError(origin + ": format = " + shortJson(doc["format"]) +
                                    ": must be \"figurine-size-chart\"");
  }
  if (doc.contains("units") && doc["units"] != "cm") {
    return core::Status::parseError(origin + ": units = " + shortJson(doc["units"]) +
                                    ": only \"cm\" is supported");
  }
  SizeChart chart;
  chart.m_origin = origin;
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) return core::Status::parseError(origin + ": name: must be a string");
    chart.m_name = doc["name"].get<std::string>();
  }
  if (!doc.contains("sizes")) return core::Status::parseError(origin + ": missing key 'sizes'");
  const Json& sizes = doc["sizes"];
  if (!sizes.is_array() || sizes.empty()) {
    return core::Status::parseError(origin + ": sizes: must be a non-empty array");
  }
  for (size_t k = 0; k < sizes.size(); ++k) {
    const Json& s = sizes[k];
    std::string where = origin + ": sizes[" + std::to_string(k) + "]";
    if (!s.is_object()) return core::Status::parseError(where + ": must be an object");
    SizeEntry e;
    if (!s.contains("sex") || !s["sex"].is_string()) {
      return core::Status::parseError(where + ": sex: missing or not a string (female or male)");
    }
    auto sex = parseSex(s["sex"].get<std::string>());
    if (!sex) return core::Status::parseError(where + ": " + sex.status().message());
    e.sex = *sex;
    if (!s.contains("label")) return core::Status::parseError(where + ": missing key 'label'");
    if (s["label"].is_string()) {
      e.label = s["label"].get<std::string>();
    } else if (s["label"].is_number_integer()) {
      e.label = std::to_string(s["label"].get<long>());
    } else {
      return core::Status::parseError(where + ": label: must be a string or an integer");
    }
    if (e.label.empty()) return core::Status::parseError(where + ": label: must not be empty");
    where += " (" + std::string(sexName(e.sex)) + " " + e.label + ")";
    int given = 0;
    for (auto it = s.begin(); it != s.end(); ++it) {
      const std::string& key = it.key();
      if (key == "sex" || key == "label" || key == "notes") continue;
      if (key == "system") {
        if (!it->is_string()) return core::Status::parseError(where + ": system: must be a string");
        e.system = it->get<std::string>();
        continue;
      }
      if (key == "source") {
        if (!it->is_string() && !it->is_object()) {
          return core::Status::parseError(where + ": source: must be a string or an object");
        }
        continue;
      }
      auto id = findMeasurement(key);
      if (!id) {
        auto r = measurementByName(key);
        return core::Status::parseError(where + ": " + r.status().message());
      }
      const size_t j = static_cast<size_t>(index(*id));
      double lo = 0.0;
      double hi = 0.0;
      if (positiveNumber(*it, lo)) {
        e.value_cm[j] = lo;
      } else if (it->is_array() && it->size() == 2 && positiveNumber((*it)[0], lo) &&
                 positiveNumber((*it)[1], hi)) {
        if (lo > hi) {
          return core::Status::parseError(where + ": " + key + ": " + shortJson(*it) +
                                          ": min above max");
        }
        e.range_cm[j] = std::array<double, 2>{lo, hi};
        e.value_cm[j] = 0.5 * (lo + hi);
      } else {
        return core::Status::parseError(where + ": " + key + ": " + shortJson(*it) +
                                        ": must be a positive number of cm or [min, max]");
      }
      ++given;
    }
    if (given == 0) {
      return core::Status::parseError(where + ": gives no measurement (e.g. chest_girth)");
    }
    for (const SizeEntry& other : chart.m_entries) {
      if (other.sex == e.sex && canonicalLabel(other.label) == canonicalLabel(e.label)) {
        return core::Status::parseError(where + ": label '" + e.label + "' appears twice for " +
                                        sexName(e.sex));
      }
    }
    chart.m_entries.push_back(std::move(e));
  }
  return chart;
}

core::Result<SizeChart> SizeChart::load(const std::filesystem::path& path) {
  FIG_ASSIGN_OR_RETURN(std::string text, core::readFileText(path));
  return parse(text, path.string());
}

const SizeChart& SizeChart::builtin() {
  static const SizeChart chart = [] {
    auto c = parse(kDefaultChartJson, "default chart");
    assert(c.isOk() && "the compiled-in default chart must parse");
    return c.isOk() ? std::move(c).value() : SizeChart{};
  }();
  return chart;
}

core::Result<SizeEntry> SizeChart::find(Sex sex, std::string_view label) const {
  const std::string want = canonicalLabel(label);
  for (const SizeEntry& e : m_entries) {
    if (e.sex == sex && canonicalLabel(e.label) == want) return e;
  }
  std::string list;
  for (const std::string& l : labels(sex)) list += (list.empty() ? "" : ", ") + l;
  return core::Status::notFound("size '" + std::string(label) + "' is not in the " + m_origin +
                                " for " + (sex == Sex::kFemale ? "women" : "men") +
                                (list.empty() ? " (it has none)" : " (sizes: " + list + ")"));
}

std::vector<std::string> SizeChart::labels(Sex sex) const {
  std::vector<std::string> out;
  for (const SizeEntry& e : m_entries) {
    if (e.sex == sex) out.push_back(e.label);
  }
  return out;
}

}  // namespace figurine::avatar
