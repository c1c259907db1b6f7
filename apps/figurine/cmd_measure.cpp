// figurine measure: measures a figurine (from figurine build) or a pool member on its own cutting
// planes (girth = hull perimeter, eq. 13; width/depth = hull extent, eq. 14; Grabbe 2003 §4.2.2)
// and landmarks (vertical measurements), in cm.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "avatar/figurine_builder.hpp"
#include "commands.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "measure";

void printHelp() {
  std::printf(
      "usage: figurine measure FIGURINE.glb [--member NAME] [--json]\n"
      "\n"
      "Measures a figurine written by `figurine build`, or one member of a pool, on the cutting\n"
      "planes and landmarks it carries (cm). Measurements it carries no plane or landmark for are\n"
      "left out.\n"
      "  --member  pool member to measure (default: the base member, 'individual' for a figurine)\n"
      "  --json    {\"file\", \"member\", \"measurements\": [{\"name\", \"value_cm\"}]}\n");
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

}  // namespace

int cmdMeasure(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = {"member"};
  spec.flags = {"json", "help"};
  spec.min_positional = 1;
  spec.max_positional = 1;
  spec.positional_name = "FIGURINE.glb";
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  const std::string file = args->positional()[0];
  core::Result<avatar::Pool> pool = avatar::loadPool(file);
  if (!pool) return failUsage(kCommand, pool.status());
  int member = pool->base_member;
  if (auto name = args->value("member")) {
    member = pool->findMember(*name);
    if (member < 0) {
      std::string names;
      for (const avatar::PoolMember& m : pool->members) names += (names.empty() ? "" : ", ") + m.name;
      return failUsage(kCommand, core::Status::notFound("--member '" + *name + "': " + file +
                                                        " has the members " + names));
    }
  }
  const auto values = avatar::measureFigurine(*pool, member);
  const std::string& member_name = pool->members[static_cast<std::size_t>(member)].name;
  if (args->has("json")) {
    nlohmann::ordered_json j;
    j["file"] = file;
    j["member"] = member_name;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (int i = 0; i < avatar::kMeasurementCount; ++i)
      if (values[static_cast<std::size_t>(i)])
        list.push_back({{"name", avatar::measurementName(avatar::measurementAt(i))},
                        {"value_cm", round3(*values[static_cast<std::size_t>(i)])}});
    j["measurements"] = std::move(list);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s, member %s\n\n%-20s %9s\n", file.c_str(), member_name.c_str(), "measurement", "value cm");
  for (int i = 0; i < avatar::kMeasurementCount; ++i)
    if (values[static_cast<std::size_t>(i)])
      std::printf("%-20s %9.2f\n", avatar::measurementName(avatar::measurementAt(i)), *values[static_cast<std::size_t>(i)]);
  return 0;
}

}  // namespace figurine::app
