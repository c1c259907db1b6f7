#include "avatar/measurement_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "core/file_io.hpp"

namespace figurine::avatar {
namespace {

std::vector<std::string> splitCsvLine(const std::string& line) {
  // ANSUR II has no quoted fields with commas in the columns we read; quotes are stripped.
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

// Linear-interpolation percentile (Hyndman & Fan type 7) of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double t = pos - static_cast<double>(lo);
  return sorted[lo] + t * (sorted[hi] - sorted[lo]);
}

bool inClass(const Subject& s, AgeClass c) {
  return c == AgeClass::kAll || ageClassFor(s.age_years) == c;
}

// Least-squares ratio through the origin, a = Σ x y / Σ x² (Grabbe 2003 eq. 1 fitted per class).
double lsRatio(const std::vector<const Subject*>& subjects, int i, int j) {
  double sxy = 0.0;
  double sxx = 0.0;
  for (const Subject* s : subjects) {
    const double x = s->value_cm[static_cast<size_t>(i)];
    sxy += x * s->value_cm[static_cast<size_t>(j)];
    sxx += x * x;
  }
  return sxx > 0.0 ? sxy / sxx : 0.0;
}

double meanRelativeResidual(const std::vector<const Subject*>& subjects, int i, int j, double a) {
  double sum = 0.0;
  for (const Subject* s : subjects) {
    const double y = s->value_cm[static_cast<size_t>(j)];
    sum += std::fabs(y - a * s->value_cm[static_cast<size_t>(i)]) / y;
  }
  return subjects.empty() ? 0.0 : sum / static_cast<double>(subjects.size());
}

void appendf(std::string& out, const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  out += buf;
}

}  // namespace

core::Result<std::vector<Subject>> readAnsurCsv(const std::filesystem::path& path) {
  FIG_ASSIGN_OR_RETURN(std::string text, core::readFileText(path));
  const std::string where = path.string();
  std::vector<Subject> subjects;
  size_t pos = 0;
  int line_no = 0;
  std::vector<int> column(kMeasurementCount, -1);
  int col_id = -1;
  int col_gender = -1;
  int col_age = -1;
  size_t header_size = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = splitCsvLine(line);
    if (line_no == 1) {
      header_size = f.size();
      std::map<std::string, int> by_name;
      for (size_t k = 0; k < f.size(); ++k) by_name[f[k]] = static_cast<int>(k);
      for (const MeasurementInfo& m : measurementCatalogue()) {
        auto it = by_name.find(m.ansur_column);
        if (it == by_name.end()) {
          return core::Status::parseError(where + ": header has no column '" + m.ansur_column +
                                          "' (needed for " + m.name + ")");
        }
        column[static_cast<size_t>(index(m.id))] = it->second;
      }
      for (auto [name, dst] : {std::pair{"SubjectId", &col_id}, std::pair{"Gender", &col_gender},
                               std::pair{"Age", &col_age}}) {
        auto it = by_name.find(name);
        if (it == by_name.end()) {
          return core::Status::parseError(where + ": header has no column '" + name + "'");
        }
        *dst = it->second;
      }
      continue;
    }
    const std::string at = where + ":" + std::to_string(line_no);
    if (f.size() != header_size) {
      return core::Status::parseError(at + ": " + std::to_string(f.size()) + " fields, header has " +
                                      std::to_string(header_size));
    }
    Subject s;
    double v = 0.0;
    if (!parseDouble(f[static_cast<size_t>(col_id)], v)) {
      return core::Status::parseError(at + ": SubjectId = '" + f[static_cast<size_t>(col_id)] +
                                      "' is not a number");
    }
    s.subject_id = static_cast<int>(v);
    const std::string& g = f[static_cast<size_t>(col_gender)];
    if (g == "Female") {
      s.sex = Sex::kFemale;
    } else if (g == "Male") {
      s.sex = Sex::kMale;
    } else {
      return core::Status::parseError(at + ": Gender = '" + g + "': must be Female or Male");
    }
    if (!parseDouble(f[static_cast<size_t>(col_age)], s.age_years) || s.age_years < 10 ||
        s.age_years > 100) {
      return core::Status::parseError(at + ": Age = '" + f[static_cast<size_t>(col_age)] +
                                      "' is not an age in years");
    }
    for (const MeasurementInfo& m : measurementCatalogue()) {
      const std::string& cell = f[static_cast<size_t>(column[static_cast<size_t>(index(m.id))])];
      if (!parseDouble(cell, v) || v <= 0.0) {
        return core::Status::parseError(at + ": " + m.ansur_column + " = '" + cell +
                                        "' is not a positive number of mm");
      }
      s.value_cm[static_cast<size_t>(index(m.id))] = v / 10.0;  // ANSUR II stores mm
    }
    subjects.push_back(s);
  }
  if (subjects.empty()) return core::Status::parseError(where + ": no subjects");
  return subjects;
}

core::Result<std::vector<Subject>> readAnsurTraining(const std::filesystem::path& folder) {
  FIG_ASSIGN_OR_RETURN(std::vector<Subject> all,
                       readAnsurCsv(folder / "ANSUR_II_FEMALE_train.csv"));
  FIG_ASSIGN_OR_RETURN(std::vector<Subject> male, readAnsurCsv(folder / "ANSUR_II_MALE_train.csv"));
  all.insert(all.end(), male.begin(), male.end());
  return all;
}

core::Result<MeasurementTables> fitMeasurementTables(std::span<const Subject> subjects) {
  MeasurementTables t;
  std::array<std::array<std::vector<const Subject*>, kAgeClassCount>, kSexCount> groups;
  for (const Subject& s : subjects) {
    const int sx = static_cast<int>(s.sex);
    for (int c = 0; c < kAgeClassCount; ++c) {
      if (inClass(s, static_cast<AgeClass>(c))) {
        groups[static_cast<size_t>(sx)][static_cast<size_t>(c)].push_back(&s);
      }
    }
  }
  for (int sx = 0; sx < kSexCount; ++sx) {
    for (int c = 0; c < kAgeClassCount; ++c) {
      const size_t n = groups[static_cast<size_t>(sx)][static_cast<size_t>(c)].size();
      t.subject_count[static_cast<size_t>(sx)][static_cast<size_t>(c)] = static_cast<int>(n);
      if (n < 10) {
        return core::Status::invalidArgument(
            std::string("subjects: ") + sexName(static_cast<Sex>(sx)) + " age class " +
            ageClassName(static_cast<AgeClass>(c)) + " has " + std::to_string(n) +
            " subjects, at least 10 needed");
      }
    }
  }

  // h(m_j): Grabbe 2003 eq. 1–2, the most influential mandatory measurement of the same kind.
  for (int j = 0; j < kMeasurementCount; ++j) {
    const MeasurementId mj = measurementAt(j);
    if (isMandatory(mj)) {
      t.paper.main[static_cast<size_t>(j)] = mj;
      continue;
    }
    double best = 1e300;
    MeasurementId best_main = mj;
    for (MeasurementId mi : kMandatoryMeasurements) {
      if (measurementInfo(mi).kind != measurementInfo(mj).kind) continue;
      double err = 0.0;
      for (int sx = 0; sx < kSexCount; ++sx) {
        const auto& g = groups[static_cast<size_t>(sx)][0];
        err += meanRelativeResidual(g, index(mi), j, lsRatio(g, index(mi), j));
      }
      if (err < best) {
        best = err;
        best_main = mi;
      }
    }
    t.paper.main[static_cast<size_t>(j)] = best_main;
  }
  for (int sx = 0; sx < kSexCount; ++sx) {
    for (int c = 0; c < kAgeClassCount; ++c) {
      const auto& g = groups[static_cast<size_t>(sx)][static_cast<size_t>(c)];
      for (int j = 0; j < kMeasurementCount; ++j) {
        const int i = index(t.paper.main[static_cast<size_t>(j)]);
        t.paper.coefficient[static_cast<size_t>(sx)][static_cast<size_t>(c)][static_cast<size_t>(j)] =
            i == j ? 1.0 : lsRatio(g, i, j);
      }
    }
  }

  // Statistical model: mean and (n−1)-normalised covariance of (ln m, age), two passes.
  constexpr int D = StatModel::kDim;
  for (int sx = 0; sx < kSexCount; ++sx) {
    const auto& g = groups[static_cast<size_t>(sx)][0];
    auto& mean = t.stat.mean[static_cast<size_t>(sx)];
    auto& cov = t.stat.covariance[static_cast<size_t>(sx)];
    std::vector<std::array<double, D>> rows(g.size());
    for (size_t r = 0; r < g.size(); ++r) {
      for (int j = 0; j < kMeasurementCount; ++j) {
        rows[r][static_cast<size_t>(j)] = std::log(g[r]->value_cm[static_cast<size_t>(j)]);
      }
      rows[r][StatModel::kAgeIndex] = g[r]->age_years;
    }
    mean.fill(0.0);
    for (const auto& row : rows) {
      for (int k = 0; k < D; ++k) mean[static_cast<size_t>(k)] += row[static_cast<size_t>(k)];
    }
    for (double& m : mean) m /= static_cast<double>(rows.size());
    cov.fill(0.0);
    for (const auto& row : rows) {
      for (int a = 0; a < D; ++a) {
        const double da = row[static_cast<size_t>(a)] - mean[static_cast<size_t>(a)];
        for (int b = a; b < D; ++b) {
          cov[static_cast<size_t>(a * D + b)] += da * (row[static_cast<size_t>(b)] - mean[static_cast<size_t>(b)]);
        }
      }
    }
    for (int a = 0; a < D; ++a) {
      for (int b = a; b < D; ++b) {
        double& v = cov[static_cast<size_t>(a * D + b)];
        v /= static_cast<double>(rows.size() - 1);
        cov[static_cast<size_t>(b * D + a)] = v;
      }
    }
    // Percentiles of the raw values (cm).
    for (int j = 0; j < kMeasurementCount; ++j) {
      std::vector<double> v;
      v.reserve(g.size());
      for (const Subject* s : g) v.push_back(s->value_cm[static_cast<size_t>(j)]);
      std::sort(v.begin(), v.end());
      t.percentiles.p001[static_cast<size_t>(sx)][static_cast<size_t>(j)] = percentile(v, 0.001);
      t.percentiles.p50[static_cast<size_t>(sx)][static_cast<size_t>(j)] = percentile(v, 0.5);
      t.percentiles.p999[static_cast<size_t>(sx)][static_cast<size_t>(j)] = percentile(v, 0.999);
    }
  }
  return t;
}

std::string formatMeasurementTables(const MeasurementTables& t) {
  std::string o;
  o += "// Generated by tools/fit_measurements from ../shared/data/anthropometry/ansur2\n";
  o += "// (ANSUR II training files, public domain). Do not edit: rerun the tool.\n";
  o += "// Subjects per sex (female, male) and age class (all, 17-24, 25-34, 35-44, 45-58):\n";
  for (int sx = 0; sx < kSexCount; ++sx) {
    o += std::string("//   ") + sexName(static_cast<Sex>(sx)) + ":";
    for (int c = 0; c < kAgeClassCount; ++c) {
      o += ' ';
      o += std::to_string(t.subject_count[static_cast<size_t>(sx)][static_cast<size_t>(c)]);
    }
    o += "\n";
  }
  o += "// clang-format off\n";
  o += "inline constexpr int kGenSubjectCount[2][5] = {\n";
  for (int sx = 0; sx < kSexCount; ++sx) {
    o += "  {";
    for (int c = 0; c < kAgeClassCount; ++c) {
      o += (c ? ", " : "") + std::to_string(t.subject_count[static_cast<size_t>(sx)][static_cast<size_t>(c)]);
    }
    o += "},\n";
  }
  o += "};\n";
  o += "// h(m_j) of Grabbe 2003 eq. 1 (index of the main measurement), per measurement.\n";
  o += "inline constexpr int kGenPaperMain[36] = {\n";
  for (int j = 0; j < kMeasurementCount; ++j) {
    o += "  " + std::to_string(index(t.paper.main[static_cast<size_t>(j)])) + ",  // " +
         measurementName(measurementAt(j)) + " -> " +
         measurementName(t.paper.main[static_cast<size_t>(j)]) + "\n";
  }
  o += "};\n";
  o += "// a_ij of Grabbe 2003 eq. 1 [sex][age class][measurement].\n";
  o += "inline constexpr double kGenPaperCoefficient[2][5][36] = {\n";
  for (int sx = 0; sx < kSexCount; ++sx) {
    o += "  {\n";
    for (int c = 0; c < kAgeClassCount; ++c) {
      o += "    {";
      for (int j = 0; j < kMeasurementCount; ++j) {
        if (j % 6 == 0) o += "\n      ";
        appendf(o, "%.10g, ", t.paper.coefficient[static_cast<size_t>(sx)][static_cast<size_t>(c)][static_cast<size_t>(j)]);
      }
      o += "\n    },\n";
    }
    o += "  },\n";
  }
  o += "};\n";
  o += "// Gaussian on (ln m_0..ln m_35 [ln cm], age [years]) per sex: mean and covariance.\n";
  o += "inline constexpr double kGenStatMean[2][37] = {\n";
  for (int sx = 0; sx < kSexCount; ++sx) {
    o += "  {";
    for (int k = 0; k < StatModel::kDim; ++k) {
      if (k % 6 == 0) o += "\n    ";
      appendf(o, "%.12g, ", t.stat.mean[static_cast<size_t>(sx)][static_cast<size_t>(k)]);
    }
    o += "\n  },\n";
  }
  o += "};\n";
  o += "inline constexpr double kGenStatCovariance[2][37 * 37] = {\n";
  for (int sx = 0; sx < kSexCount; ++sx) {
    o += "  {";
    for (int k = 0; k < StatModel::kDim * StatModel::kDim; ++k) {
      if (k % 6 == 0) o += "\n    ";
      appendf(o, "%.12g, ", t.stat.covariance[static_cast<size_t>(sx)][static_cast<size_t>(k)]);
    }
    o += "\n  },\n";
  }
  o += "};\n";
  const std::pair<const char*, const std::array<std::array<double, 36>, 2>*> pct[] = {
      {"kGenPercentile001", &t.percentiles.p001},
      {"kGenPercentile50", &t.percentiles.p50},
      {"kGenPercentile999", &t.percentiles.p999}};
  o += "// Survey percentiles (cm) per sex: 0.1, 50 and 99.9 (linear interpolation, type 7).\n";
  for (const auto& [name, arr] : pct) {
    o += std::string("inline constexpr double ") + name + "[2][36] = {\n";
    for (int sx = 0; sx < kSexCount; ++sx) {
      o += "  {";
      for (int j = 0; j < kMeasurementCount; ++j) {
        if (j % 6 == 0) o += "\n    ";
        appendf(o, "%.6g, ", (*arr)[static_cast<size_t>(sx)][static_cast<size_t>(j)]);
      }
      o += "\n  },\n";
    }
    o += "};\n";
  }
  o += "// clang-format on\n";
  return o;
}

}  // namespace figurine::avatar
