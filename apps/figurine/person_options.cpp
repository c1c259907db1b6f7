#include "person_options.hpp"

#include <optional>

#include "avatar/size_chart.hpp"

namespace figurine::app {
namespace {

core::Status setEntered(avatar::FillInput& input, const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos)
    return core::Status::invalidArgument("--set '" + text + "': expected NAME=VALUE, e.g. --set waist_girth=78.5");
  const std::string name = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  if (name.empty()) return core::Status::invalidArgument("--set '" + text + "': the measurement name is missing");
  FIG_ASSIGN_OR_RETURN(avatar::MeasurementId id, avatar::measurementByName(name));
  if (value.empty()) return core::Status::invalidArgument("--set " + name + "= has no value: give it in cm");
  FIG_ASSIGN_OR_RETURN(double v, parseNumber("--set " + name, value));
  auto& slot = input.entered[static_cast<std::size_t>(avatar::index(id))];
  if (slot) return core::Status::invalidArgument("--set " + name + " given more than once");
  if (v <= 0.0) return core::Status::outOfRange("--set " + name + " = " + value + ": must be positive (cm)");
  slot = v;
  return core::Status::ok();
}

}  // namespace

std::vector<std::string> personValueOptions() { return {"sex", "age", "size", "chart", "method"}; }
std::vector<std::string> personMultiOptions() { return {"set"}; }

core::Result<Person> parsePerson(const Args& args) {
  avatar::FillInput input;
  if (auto sex = args.value("sex")) {
    auto s = avatar::parseSex(*sex);
    if (!s) return core::Status::invalidArgument("--sex '" + *sex + "': must be female or male");
    input.sex = *s;
  }
  FIG_ASSIGN_OR_RETURN(std::optional<double> age,
                       args.number("age", avatar::kSurveyMinAge, avatar::kMaxAcceptedAge));
  input.age_years = age;
  if (auto method = args.value("method")) {
    auto m = avatar::parseFillMethod(*method);
    if (!m) return core::Status::invalidArgument("--method '" + *method + "': must be paper or stat");
    input.method = *m;
  }
  bool any_entered = false;
  for (const std::string& s : args.values("set")) {
    FIG_RETURN_IF_ERROR(setEntered(input, s));
    any_entered = true;
  }
  const avatar::SizeChart* chart = &avatar::SizeChart::builtin();
  std::optional<avatar::SizeChart> loaded;
  if (auto file = args.value("chart")) {
    auto c = avatar::SizeChart::load(*file);
    if (!c) return c.status().withContext("--chart");
    loaded = std::move(c).value();
    chart = &*loaded;
  }
  Person person;
  person.size_text = "no size";
  std::optional<std::string> label = args.value("size");
  if (!label && !any_entered) label = avatar::defaultSizeLabel(input.sex);
  if (label) {
    auto entry = chart->find(input.sex, *label);
    if (!entry) return core::Status::notFound("--size " + entry.status().message());
    input.size = entry->value_cm;
    person.size_text = "size " + entry->label + (loaded ? " (" + chart->origin() + ")" : " (default chart)");
    if (!args.has("size")) person.size_text += ", the default person";
  }
  person.description = avatar::sexName(input.sex);
  if (label) person.description += ", " + person.size_text;
  if (any_entered) person.description += ", entered measurements";
  FIG_ASSIGN_OR_RETURN(person.filled, avatar::fillMeasurements(input));
  return person;
}

}  // namespace figurine::app
