// fit_measurements: fits the measurement model tables (Grabbe 2003 eq. 1 coefficients, the
// Gaussian on log-values, survey percentiles) on the ANSUR II training files and writes the C++
// table compiled into the avatar library. Deterministic: rerunning gives identical bytes.
//
//   fit_measurements [--data DIR] [--out FILE] [--check]
//     --data   folder with ANSUR_II_{FEMALE,MALE}_train.csv (default: FIGURINE_SHARED_DATA/
//              anthropometry/ansur2)
//     --out    file to write (default: avatar/src/measurement_tables.inc in the source tree)
//     --check  compare with --out instead of writing; exit 1 when they differ
#include <cstdio>
#include <cstring>
#include <string>

#include "avatar/measurement_fit.hpp"
#include "core/file_io.hpp"

int main(int argc, char** argv) {
  std::filesystem::path data = std::filesystem::path(FIGURINE_SHARED_DATA) / "anthropometry/ansur2";
  std::filesystem::path out = std::filesystem::path(FIGURINE_SOURCE_DIR) / "avatar/src/measurement_tables.inc";
  bool check = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--data" || a == "--out") && i + 1 < argc) {
      (a == "--data" ? data : out) = argv[++i];
    } else if (a == "--check") {
      check = true;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: fit_measurements [--data DIR] [--out FILE] [--check]\n");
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
  const std::string text = figurine::avatar::formatMeasurementTables(*tables);
  if (check) {
    auto old = figurine::core::readFileText(out);
    if (!old || *old != text) {
      std::fprintf(stderr, "fit_measurements: %s differs from a fresh fit\n", out.string().c_str());
      return 1;
    }
    std::printf("%s is up to date (%zu subjects)\n", out.string().c_str(), subjects->size());
    return 0;
  }
  if (auto st = figurine::core::writeFileAtomic(out, text); !st) {
    std::fprintf(stderr, "fit_measurements: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("wrote %s (%zu subjects)\n", out.string().c_str(), subjects->size());
  return 0;
}
