// figurine fill: completes a person's 36 body measurements from a clothing size and/or entered
// tape measurements (Grabbe 2003 §3, or the statistical model), as a table or JSON.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "avatar/measurement_model.hpp"
#include "commands.hpp"
#include "person_options.hpp"

namespace figurine::app {
namespace {

using avatar::MeasurementId;

constexpr const char* kCommand = "fill";

void printHelp() {
  std::printf(
      "usage: figurine fill [--sex female|male] [--age YEARS] [--size LABEL] [--chart FILE]\n"
      "                     [--set NAME=VALUE]... [--method paper|stat] [--json]\n"
      "\n"
      "Completes all 36 body measurements (cm) of a person.\n"
      "  --sex      female (default) or male\n"
      "  --age      age in years, %g-%g (the survey covers %g-%g; older ages use the 45-58\n"
      "             tables); default: all ages pooled\n"
      "  --size     a size label of the chart (EU 32-54 women, 42-62 men; XS-3XL); its\n"
      "             measurements are used unless entered with --set\n"
      "  --chart    a size chart JSON file (default: the built-in chart, see\n"
      "             assets/size_charts/default.json)\n"
      "  --set      an entered measurement in cm, e.g. --set waist_girth=78.5 (repeatable);\n"
      "             entered values are kept exactly\n"
      "  --method   stat (default: Gaussian on log-values, with standard deviations) or paper\n"
      "             (Grabbe 2003 eq. 1 and the section 3.3 adaptation)\n"
      "  --json     one JSON object: {\"sex\", \"age\", \"method\", \"measurements\": [{\"name\",\n"
      "             \"value_cm\", \"source\", \"sd_cm\"}, ...]}\n"
      "Without --size and --set the default person is used: women's size 38 (men's 50).\n"
      "With --set but no --size, only the entered values are known; the paper method then\n"
      "predicts a missing mandatory measurement with the statistical model (and says so).\n"
      "\nmeasurements:\n",
      avatar::kSurveyMinAge, avatar::kMaxAcceptedAge, avatar::kSurveyMinAge,
      avatar::kSurveyMaxAge);
  for (const avatar::MeasurementInfo& m : avatar::measurementCatalogue()) {
    std::printf("  %-20s %s%s\n", m.name, m.definition,
                avatar::isMandatory(m.id) ? " [mandatory]" : "");
  }
}

double round1(double v) { return std::round(v * 10.0) / 10.0; }
double round2(double v) { return std::round(v * 100.0) / 100.0; }

void printTable(const avatar::FilledMeasurements& f, const std::string& size_text) {
  std::string age = f.age_years ? std::to_string(static_cast<int>(std::lround(*f.age_years))) +
                                      " (class " + avatar::ageClassName(f.age_class) + ")"
                                : std::string("not given (all ages)");
  std::printf("person: %s, age %s, %s, method %s\n", avatar::sexName(f.sex), age.c_str(),
              size_text.c_str(), avatar::fillMethodName(f.method));
  const bool with_sd = f.method == avatar::FillMethod::kStat;
  if (with_sd) {
    std::printf("\n%-20s %9s  %-9s  %5s\n", "measurement", "value cm", "source", "sd cm");
  } else {
    std::printf("\n%-20s %9s  %s\n", "measurement", "value cm", "source");
  }
  for (int j = 0; j < avatar::kMeasurementCount; ++j) {
    const MeasurementId id = avatar::measurementAt(j);
    if (j == avatar::index(MeasurementId::kNeckGirth)) std::printf("\n");
    std::string sd;
    if (with_sd) {
      char buf[32];
      const auto& s = f.sd_cm[static_cast<size_t>(j)];
      if (s) {
        std::snprintf(buf, sizeof buf, "  %5.1f", *s);
      } else {
        std::snprintf(buf, sizeof buf, "  %5s", "-");
      }
      sd = buf;
    }
    std::printf(with_sd ? "%-20s %9.1f  %-9s%s\n" : "%-20s %9.1f  %s%s\n",
                avatar::measurementName(id), f.value_cm[static_cast<size_t>(j)],
                avatar::sourceName(f.source[static_cast<size_t>(j)]), sd.c_str());
  }
  if (!f.notes.empty()) {
    std::printf("\nnotes:\n");
    for (const std::string& n : f.notes) std::printf("  %s\n", n.c_str());
  }
}

void printJson(const avatar::FilledMeasurements& f) {
  nlohmann::ordered_json j;
  j["sex"] = avatar::sexName(f.sex);
  j["age"] = f.age_years ? nlohmann::ordered_json(*f.age_years) : nlohmann::ordered_json(nullptr);
  j["method"] = avatar::fillMethodName(f.method);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (int k = 0; k < avatar::kMeasurementCount; ++k) {
    const size_t s = static_cast<size_t>(k);
    nlohmann::ordered_json m;
    m["name"] = avatar::measurementName(avatar::measurementAt(k));
    m["value_cm"] = round1(f.value_cm[s]);
    m["source"] = avatar::sourceName(f.source[s]);
    m["sd_cm"] = f.sd_cm[s] ? nlohmann::ordered_json(round2(*f.sd_cm[s]))
                            : nlohmann::ordered_json(nullptr);
    list.push_back(std::move(m));
  }
  j["measurements"] = std::move(list);
  std::printf("%s\n", j.dump(2).c_str());
  for (const std::string& n : f.notes) std::fprintf(stderr, "figurine fill: note: %s\n", n.c_str());
}

}  // namespace

int cmdFill(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = personValueOptions();
  spec.multi_options = personMultiOptions();
  spec.flags = {"json", "help"};
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  auto person = parsePerson(*args);
  if (!person) {
    const core::StatusCode code = person.status().code();
    if (code == core::StatusCode::kInternal || code == core::StatusCode::kNumerical) {
      std::fprintf(stderr, "figurine fill: %s\n", person.status().message().c_str());
      return 1;
    }
    return failUsage(kCommand, person.status());
  }
  const avatar::FilledMeasurements* filled = &person->filled;
  if (args->has("json")) {
    printJson(*filled);
  } else {
    printTable(*filled, person->size_text);
  }
  return 0;
}

}  // namespace figurine::app
