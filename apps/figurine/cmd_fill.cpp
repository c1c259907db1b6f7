// figurine fill: completes a person's 36 body measurements from a clothing size and/or entered
// tape measurements (Grabbe 2003 §3, or the statistical model), as a table or JSON.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "avatar/measurement_model.hpp"
#include "avatar/size_chart.hpp"
#include "commands.hpp"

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

core::Status setEntered(avatar::FillInput& input, const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos) {
    return core::Status::invalidArgument("--set '" + text + "': expected NAME=VALUE, e.g. " +
                                         "--set waist_girth=78.5");
  }
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  if (name.empty()) {
    return core::Status::invalidArgument("--set '" + text + "': the measurement name is missing");
  }
  FIG_ASSIGN_OR_RETURN(MeasurementId id, avatar::measurementByName(name));
  if (value.empty()) {
    return core::Status::invalidArgument("--set " + name + "= has no value: give it in cm");
  }
  FIG_ASSIGN_OR_RETURN(double v, parseNumber("--set " + name, value));
  auto& slot = input.entered[static_cast<size_t>(avatar::index(id))];
  if (slot) return core::Status::invalidArgument("--set " + name + " given more than once");
  if (v <= 0.0) {
    return core::Status::outOfRange("--set " + name + " = " + value + ": must be positive (cm)");
  }
  slot = v;
  return core::Status::ok();
}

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
  spec.value_options = {"sex", "age", "size", "chart", "method"};
  spec.multi_options = {"set"};
  spec.flags = {"json", "help"};
  auto args = Args::parse(spec, argc, argv, 2);
  if (!args) return failUsage(kCommand, args.status());
  if (args->has("help")) {
    printHelp();
    return 0;
  }
  avatar::FillInput input;
  if (auto sex = args->value("sex")) {
    auto s = avatar::parseSex(*sex);
    if (!s) return failUsage(kCommand, core::Status::invalidArgument("--sex " + s.status().message().substr(6)));
    input.sex = *s;
  }
  auto age = args->number("age", avatar::kSurveyMinAge, avatar::kMaxAcceptedAge);
  if (!age) return failUsage(kCommand, age.status());
  input.age_years = *age;
  if (auto method = args->value("method")) {
    auto m = avatar::parseFillMethod(*method);
    if (!m) {
      return failUsage(kCommand, core::Status::invalidArgument("--method '" + *method +
                                                               "': must be paper or stat"));
    }
    input.method = *m;
  }
  for (const std::string& s : args->values("set")) {
    if (auto st = setEntered(input, s); !st) return failUsage(kCommand, st);
  }
  bool any_entered = false;
  for (const auto& e : input.entered) any_entered = any_entered || e.has_value();

  const avatar::SizeChart* chart = &avatar::SizeChart::builtin();
  std::optional<avatar::SizeChart> loaded;
  if (auto file = args->value("chart")) {
    auto c = avatar::SizeChart::load(*file);
    if (!c) return failUsage(kCommand, c.status().withContext("--chart"));
    loaded = std::move(c).value();
    chart = &*loaded;
  }
  std::optional<std::string> label = args->value("size");
  if (!label && !any_entered) label = avatar::defaultSizeLabel(input.sex);
  std::string size_text = "no size";
  if (label) {
    auto entry = chart->find(input.sex, *label);
    if (!entry) return failUsage(kCommand, core::Status::notFound("--size " + entry.status().message()));
    input.size = entry->value_cm;
    size_text = "size " + entry->label + (loaded ? " (" + chart->origin() + ")" : " (default chart)");
    if (!args->has("size")) size_text += ", the default person";
  }
  auto filled = avatar::fillMeasurements(input);
  if (!filled) {
    const core::StatusCode code = filled.status().code();
    if (code == core::StatusCode::kInternal || code == core::StatusCode::kNumerical) {
      std::fprintf(stderr, "figurine fill: %s\n", filled.status().message().c_str());
      return 1;
    }
    return failUsage(kCommand, filled.status());
  }
  if (args->has("json")) {
    printJson(*filled);
  } else {
    printTable(*filled, size_text);
  }
  return 0;
}

}  // namespace figurine::app
