// fit_measurements: fits the measurement model tables (Grabbe 2003 eq. 1 coefficients, the
// Gaussian on log-values, survey percentiles) on the ANSUR II training files and writes
//   avatar/src/measurement_tables.inc   the tables compiled into the avatar library
//   assets/size_charts/default.json     the default size chart (public facts + the model)
//   avatar/src/size_chart_default.inc   that chart embedded into the library
// Deterministic: rerunning on the same data gives identical bytes.
//
//   fit_measurements [--data DIR] [--source-dir DIR] [--check]
//     --data        folder with ANSUR_II_{FEMALE,MALE}_train.csv (default:
//                   FIGURINE_SHARED_DATA/anthropometry/ansur2)
//     --source-dir  the repository root to write into (default: this build's source tree)
//     --check       compare instead of writing; exit 1 when a file differs
#include <cstdio>
#include <string>
#include <vector>

#include "avatar/measurement_fit.hpp"
#include "avatar/size_chart_fit.hpp"
#include "core/file_io.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  fs::path data = fs::path(FIGURINE_SHARED_DATA) / "anthropometry/ansur2";
  fs::path root = FIGURINE_SOURCE_DIR;
  bool check = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--data" || a == "--source-dir") && i + 1 < argc) {
      (a == "--data" ? data : root) = argv[++i];
    } else if (a == "--check") {
      check = true;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: fit_measurements [--data DIR] [--source-dir DIR] [--check]\n");
      return 0;
    } else {
      std::fprintf(stderr, "fit_measurements: unknown or incomplete argument '%s'\n", a.c_str());
      return 2;
    }
  }
  auto subjects = figurine::avatar::readAnsurTraining(data);
  if (!subjects) {
    std::fprintf(stderr, "fit_measurements: %s\n", subjects.status().message().c_str());
    return 2;
  }
  auto tables = figurine::avatar::fitMeasurementTables(*subjects);
  if (!tables) {
    std::fprintf(stderr, "fit_measurements: %s\n", tables.status().message().c_str());
    return 1;
  }
  const std::string chart = figurine::avatar::generateDefaultSizeChartJson(*tables);
  const std::vector<std::pair<fs::path, std::string>> outputs = {
      {root / "avatar/src/measurement_tables.inc", figurine::avatar::formatMeasurementTables(*tables)},
      {root / "assets/size_charts/default.json", chart},
      {root / "avatar/src/size_chart_default.inc", figurine::avatar::embedSizeChartJson(chart)},
  };
  int rc = 0;
  for (const auto& [path, text] : outputs) {
    if (check) {
      auto old = figurine::core::readFileText(path);
      if (!old || *old != text) {
        std::fprintf(stderr, "fit_measurements: %s differs from a fresh fit\n", path.string().c_str());
        rc = 1;
      } else {
        std::printf("%s is up to date\n", path.string().c_str());
      }
      continue;
    }
    fs::create_directories(path.parent_path());
    if (auto st = figurine::core::writeFileAtomic(path, text); !st) {
      std::fprintf(stderr, "fit_measurements: %s\n", st.message().c_str());
      return 1;
    }
    std::printf("wrote %s\n", path.string().c_str());
  }
  std::printf("%zu subjects\n", subjects->size());
  return rc;
}
