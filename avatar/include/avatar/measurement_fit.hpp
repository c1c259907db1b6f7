// Fitting the measurement tables from survey subjects: reading the ANSUR II CSV files, fitting
// the paper's eq. 1 coefficients, the statistical model and the percentiles, and writing the
// compiled-in table source. Deterministic: the same subjects always give the same bytes.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "avatar/measurement_tables.hpp"

namespace figurine::avatar {

/// One survey subject: sex, age and the 36 catalogue measurements in cm.
struct Subject {
  int subject_id = 0;
  Sex sex = Sex::kFemale;
  double age_years = 0.0;
  std::array<double, kMeasurementCount> value_cm{};
};

/// Reads an ANSUR II CSV (header row; measurements in mm; columns named as in the catalogue,
/// plus SubjectId, Gender and Age). Errors name the file, line and column.
core::Result<std::vector<Subject>> readAnsurCsv(const std::filesystem::path& path);

/// Reads ANSUR_II_FEMALE_train.csv and ANSUR_II_MALE_train.csv from `folder`.
core::Result<std::vector<Subject>> readAnsurTraining(const std::filesystem::path& folder);

/// Fits every table on `subjects` (both sexes must be present, at least 10 subjects each).
/// h(m_j) (Grabbe 2003 eq. 1–2) is chosen once for both sexes: the mandatory measurement of the
/// same kind whose least-squares ratio a = Σ m_i m_j / Σ m_i² leaves the smallest mean relative
/// residual over both sexes. a_ij is that ratio per sex and age class.
core::Result<MeasurementTables> fitMeasurementTables(std::span<const Subject> subjects);

/// The C++ source of `tables` as compiled into the library (avatar/src/measurement_tables.inc).
std::string formatMeasurementTables(const MeasurementTables& tables);

}  // namespace figurine::avatar
