// measure_accuracy: held-out accuracy of the measurement model. 5-fold cross-validation inside
// the ANSUR II training files (folds by SubjectId order, per sex): the tables are refitted on
// four folds and every subject of the fifth is predicted. For each measurement not given,
// the mean absolute error in mm of
//   paper  Grabbe 2003 eq. 1 (+ §3.3) with the subject's age class, and
//   stat   the conditional Gaussian on log-values (with the subject's age when kStatConditions-
//          OnAge; the "stat, no age" column shows the same model without the age),
// given (a) the mandatory set M_m (entered from the subject) and (b) a size only (the subject's
// nearest EU size of the default chart by chest/bust girth). Plus the median over measurements.
//
//   measure_accuracy [--data DIR]      prints a Markdown table (bench/README.md)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "avatar/measurement_fit.hpp"
#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"

namespace fa = figurine::avatar;
using fa::MeasurementId;

namespace {

constexpr int kFolds = 5;
enum Column { kPaperMandatory, kStatMandatory, kStatNoAgeMandatory, kPaperSize, kStatSize, kColumns };
const char* kColumnNames[kColumns] = {"paper, M_m", "stat, M_m", "stat no age, M_m",
                                      "paper, size", "stat, size"};

struct Accum {
  std::array<std::array<double, fa::kMeasurementCount>, kColumns> sum{};
  std::array<std::array<int, fa::kMeasurementCount>, kColumns> n{};
  std::array<int, kColumns> failures{};
};

// The EU size whose chest/bust centre is nearest to the subject's.
const fa::SizeEntry* nearestSize(const fa::SizeChart& chart, fa::Sex sex, double chest) {
  const fa::SizeEntry* best = nullptr;
  double best_d = 1e300;
  const size_t c = static_cast<size_t>(fa::index(MeasurementId::kChestGirth));
  for (const fa::SizeEntry& e : chart.entries()) {
    if (e.sex != sex || e.system != "EU" || !e.value_cm[c]) continue;
    const double d = std::fabs(*e.value_cm[c] - chest);
    if (d < best_d) {
      best_d = d;
      best = &e;
    }
  }
  return best;
}

void evaluate(const fa::FillInput& in, const fa::Subject& s, const fa::MeasurementTables& t,
              Column col, Accum& acc) {
  auto f = fa::fillMeasurements(in, t);
  if (!f) {
    ++acc.failures[col];
    return;
  }
  for (size_t j = 0; j < fa::kMeasurementCount; ++j) {
    if (in.entered[j]) continue;
    acc.sum[col][j] += std::fabs(f->value_cm[j] - s.value_cm[j]) * 10.0;  // cm → mm
    ++acc.n[col][j];
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = std::string(FIGURINE_SHARED_DATA) + "/anthropometry/ansur2";
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else {
      std::fprintf(stderr, "usage: measure_accuracy [--data DIR]\n");
      return 2;
    }
  }
  auto all = fa::readAnsurTraining(data);
  if (!all) {
    std::fprintf(stderr, "measure_accuracy: %s\n", all.status().message().c_str());
    return 2;
  }
  std::vector<fa::Subject> subjects = *all;
  std::stable_sort(subjects.begin(), subjects.end(), [](const fa::Subject& a, const fa::Subject& b) {
    return a.sex != b.sex ? a.sex < b.sex : a.subject_id < b.subject_id;
  });
  // Fold of each subject: its rank within its sex, modulo 5.
  std::vector<int> fold(subjects.size());
  std::array<int, 2> rank{};
  for (size_t k = 0; k < subjects.size(); ++k) {
    fold[k] = rank[static_cast<size_t>(subjects[k].sex)]++ % kFolds;
  }
  const fa::SizeChart& chart = fa::SizeChart::builtin();
  std::array<Accum, 2> acc{};
  for (int f = 0; f < kFolds; ++f) {
    std::vector<fa::Subject> train;
    for (size_t k = 0; k < subjects.size(); ++k) {
      if (fold[k] != f) train.push_back(subjects[k]);
    }
    auto tables = fa::fitMeasurementTables(train);
    if (!tables) {
      std::fprintf(stderr, "measure_accuracy: fold %d: %s\n", f, tables.status().message().c_str());
      return 1;
    }
    for (size_t k = 0; k < subjects.size(); ++k) {
      if (fold[k] != f) continue;
      const fa::Subject& s = subjects[k];
      Accum& a = acc[static_cast<size_t>(s.sex)];
      fa::FillInput in;
      in.sex = s.sex;
      in.age_years = s.age_years;
      for (MeasurementId id : fa::kMandatoryMeasurements) {
        in.entered[static_cast<size_t>(fa::index(id))] = s.value_cm[static_cast<size_t>(fa::index(id))];
      }
      in.method = fa::FillMethod::kPaper;
      evaluate(in, s, *tables, kPaperMandatory, a);
      in.method = fa::FillMethod::kStat;
      evaluate(in, s, *tables, kStatMandatory, a);
      // Same model without the age: drop it from the input (the age class of the paper
      // tables is not used by the stat method).
      fa::FillInput in_no_age = in;
      in_no_age.age_years.reset();
      evaluate(in_no_age, s, *tables, kStatNoAgeMandatory, a);
      const fa::SizeEntry* size = nearestSize(
          chart, s.sex, s.value_cm[static_cast<size_t>(fa::index(MeasurementId::kChestGirth))]);
      if (!size) continue;
      fa::FillInput sz;
      sz.sex = s.sex;
      sz.age_years = s.age_years;
      sz.size = size->value_cm;
      sz.method = fa::FillMethod::kPaper;
      evaluate(sz, s, *tables, kPaperSize, a);
      sz.method = fa::FillMethod::kStat;
      evaluate(sz, s, *tables, kStatSize, a);
    }
  }
  std::printf("5-fold cross-validation on the ANSUR II training files (female %d, male %d "
              "subjects). MAE in mm per measurement not given; M_m = the mandatory set entered; "
              "size = the nearest EU size of the default chart only.\n\n", rank[0], rank[1]);
  for (int sx = 0; sx < 2; ++sx) {
    const Accum& a = acc[static_cast<size_t>(sx)];
    std::printf("### %s\n\n| measurement |", sx == 0 ? "Women" : "Men");
    for (const char* c : kColumnNames) std::printf(" %s |", c);
    std::printf("\n|---|");
    for (int c = 0; c < kColumns; ++c) std::printf("---:|");
    std::printf("\n");
    std::array<std::vector<double>, kColumns> per{};
    for (int j = 0; j < fa::kMeasurementCount; ++j) {
      std::printf("| %s |", fa::measurementName(fa::measurementAt(j)));
      for (int c = 0; c < kColumns; ++c) {
        const int n = a.n[static_cast<size_t>(c)][static_cast<size_t>(j)];
        if (n == 0) {
          std::printf(" – |");
          continue;
        }
        const double mae = a.sum[static_cast<size_t>(c)][static_cast<size_t>(j)] / n;
        per[static_cast<size_t>(c)].push_back(mae);
        std::printf(" %.1f |", mae);
      }
      std::printf("\n");
    }
    std::printf("| **median** |");
    for (int c = 0; c < kColumns; ++c) std::printf(" **%.1f** |", median(per[static_cast<size_t>(c)]));
    std::printf("\n| failed fills |");
    for (int c = 0; c < kColumns; ++c) std::printf(" %d |", a.failures[static_cast<size_t>(c)]);
    std::printf("\n\n");
  }
  return 0;
}
