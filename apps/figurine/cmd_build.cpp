// figurine build: a person (size and/or entered measurements, completed by the measurement
// model) + a pool of base figurines → the individual skinned figurine (Grabbe 2003 §4) as .glb,
// with an optional JSON report (wanted / measured / error / imposed per measurement, timings).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "avatar/figurine_builder.hpp"
#include "commands.hpp"
#include "core/file_io.hpp"
#include "person_options.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "build";

void printHelp() {
  std::printf(
      "usage: figurine build [--sex female|male] [--age YEARS] [--size LABEL] [--chart FILE]\n"
      "                      [--set NAME=VALUE]... [--method paper|stat] [--pool POOL.glb]\n"
      "                      --out FIGURINE.glb [--report REPORT.json] [--quiet]\n"
      "\n"
      "Builds the individual figurine of a person (Grabbe 2003 section 4): the 36 measurements\n"
      "are completed as by `figurine fill`, the skeleton gets the bone lengths of the vertical\n"
      "measurements and every cutting plane the person's girth (and width or depth) by\n"
      "interpolating the pool members. The result is a skinned glTF (one mesh, the skeleton with\n"
      "the new bone lengths, the pool's weights, planes and landmarks) in the pool file format\n"
      "with the single member 'individual': `figurine measure` and `figurine render` read it.\n"
      "  --pool    pool of base figurines (default: assets/pools/<sex>.glb)\n"
      "  --out     the figurine .glb to write\n"
      "  --report  JSON report: per measurement wanted_cm, measured_cm, error_cm, imposed, source,\n"
      "            note; plane factors, bone scales, the eq. 7 table and stage timings (ms)\n"
      "  --quiet   no table on stdout\n"
      "Person options as in `figurine fill --help`; without --size and --set the default person\n"
      "(women's size 38, men's 50) is built. A value outside what the pool reaches is an error\n"
      "naming it and the reachable range; a width or depth that was not entered with --set (from\n"
      "the size chart or predicted) and that the pool cannot reach with its girth is reported as\n"
      "not imposed.\n");
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

std::filesystem::path defaultPool(avatar::Sex sex) {
  return std::filesystem::path(FIGURINE_SOURCE_DIR) / "assets" / "pools" /
         (std::string(avatar::sexName(sex)) + ".glb");
}

nlohmann::ordered_json reportJson(const avatar::Figurine& fig, const Person& person,
                                  const avatar::FigurineBuilder& builder, const std::string& pool_path) {
  nlohmann::ordered_json j;
  j["person"] = {{"sex", avatar::sexName(person.filled.sex)},
                 {"description", person.description},
                 {"method", avatar::fillMethodName(person.filled.method)}};
  j["pool"] = {{"file", pool_path}, {"members", builder.memberChain()}};
  j["vertices"] = fig.pool.mesh.vertexCount();
  j["triangles"] = fig.pool.mesh.triangleCount();
  nlohmann::ordered_json ms = nlohmann::ordered_json::array();
  for (const avatar::MeasurementOutcome& o : fig.outcomes) {
    const std::size_t i = static_cast<std::size_t>(avatar::index(o.id));
    nlohmann::ordered_json m;
    m["name"] = avatar::measurementName(o.id);
    m["wanted_cm"] = round3(o.wanted_cm);
    m["measured_cm"] = o.measured_cm ? nlohmann::ordered_json(round3(*o.measured_cm)) : nlohmann::ordered_json(nullptr);
    m["error_cm"] = o.measured_cm ? nlohmann::ordered_json(round3(*o.measured_cm - o.wanted_cm)) : nlohmann::ordered_json(nullptr);
    m["imposed"] = o.imposed;
    m["source"] = avatar::sourceName(person.filled.source[i]);
    if (!o.note.empty()) m["note"] = o.note;
    ms.push_back(std::move(m));
  }
  j["measurements"] = std::move(ms);
  nlohmann::ordered_json planes = nlohmann::ordered_json::array();
  for (const avatar::PlaneSolution& p : fig.planes)
    planes.push_back({{"name", p.plane}, {"r_u", round3(p.r_u)}, {"r_v", round3(p.r_v)}, {"length_scale", round3(p.length_scale)}});
  j["planes"] = std::move(planes);
  nlohmann::ordered_json bones = nlohmann::ordered_json::array();
  for (std::size_t b = 0; b < fig.pool.skeleton.bones.size(); ++b)
    bones.push_back({{"name", fig.pool.skeleton.bones[b].name}, {"scale", round3(fig.bone_scale[b])}});
  j["bones"] = std::move(bones);
  // Rest-pose elbow flexion (degrees; negative: hyperextension) that lets arm_length,
  // upper_arm_length and forearm_length hold together (law of cosines).
  j["elbow_flexion_deg"] = round3(fig.elbow_flexion_deg);
  nlohmann::ordered_json eq7 = nlohmann::ordered_json::array();
  for (const avatar::BoneLengthRule& r : builder.boneLengthTable()) {
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (const avatar::BoneLengthTerm& t : r.terms)
      terms.push_back({{"a", std::round(t.a * 1e4) / 1e4},
                       {"upper", avatar::measurementName(t.upper)},
                       {"lower", t.lower ? nlohmann::ordered_json(avatar::measurementName(*t.lower)) : nlohmann::ordered_json(nullptr)}});
    eq7.push_back({{"bone", r.bone}, {"terms", terms}});
  }
  j["eq7"] = std::move(eq7);
  const avatar::FigurineTimings& t = fig.timings;
  j["timings_ms"] = {{"solve_planes", round3(t.solve_planes_ms)}, {"blend", round3(t.blend_ms)},
                     {"skeleton", round3(t.skeleton_ms)},         {"skin", round3(t.skin_ms)},
                     {"measure", round3(t.measure_ms)},           {"normals", round3(t.normals_ms)},
                     {"total", round3(t.total_ms)},               {"correction_passes", t.correction_passes}};
  return j;
}

void printTable(const avatar::Figurine& fig, const Person& person, const std::string& out) {
  std::printf("figurine: %s -> %s\n\n%-20s %9s %9s %8s  %s\n", person.description.c_str(), out.c_str(),
              "measurement", "wanted", "measured", "error", "imposed");
  for (const avatar::MeasurementOutcome& o : fig.outcomes) {
    if (o.measured_cm)
      std::printf("%-20s %9.2f %9.2f %8.3f  %s\n", avatar::measurementName(o.id), o.wanted_cm,
                  *o.measured_cm, *o.measured_cm - o.wanted_cm, o.imposed ? "yes" : "no");
    else
      std::printf("%-20s %9.2f %9s %8s  %s\n", avatar::measurementName(o.id), o.wanted_cm, "-", "-", "no");
  }
  std::printf("\nbuild %.2f ms (%d correction passes)\n", fig.timings.total_ms, fig.timings.correction_passes);
}

}  // namespace

int cmdBuild(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = personValueOptions();
  spec.value_options.insert(spec.value_options.end(), {"pool", "out", "report"});
  spec.multi_options = personMultiOptions();
  spec.flags = {"help", "quiet"};
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  const std::optional<std::string> out = args->value("out");
  if (!out || out->empty())
    return failUsage(kCommand, core::Status::invalidArgument("--out FIGURINE.glb is required (see figurine build --help)"));
  for (const char* o : {"out", "report"}) {
    if (auto path = args->value(o)) {
      if (core::Status s = core::checkOutputPath(*path); !s) return failUsage(kCommand, s.withContext(std::string("--") + o));
    }
  }
  core::Result<Person> person = parsePerson(*args);
  if (!person) {
    const core::StatusCode code = person.status().code();
    if (code == core::StatusCode::kInternal || code == core::StatusCode::kNumerical) {
      std::fprintf(stderr, "figurine build: %s\n", person.status().message().c_str());
      return 1;
    }
    return failUsage(kCommand, person.status());
  }
  const std::string pool_path = args->value("pool").value_or(defaultPool(person->filled.sex).string());
  core::Result<avatar::Pool> pool = avatar::loadPool(pool_path);
  if (!pool) return failUsage(kCommand, pool.status().withContext("--pool"));
  if (pool->sex != person->filled.sex)
    return failUsage(kCommand, core::Status::invalidArgument(
                                   "--pool " + pool_path + " is a " + avatar::sexName(pool->sex) +
                                   " pool, the person is " + avatar::sexName(person->filled.sex)));
  core::Result<avatar::FigurineBuilder> builder = avatar::FigurineBuilder::create(*pool);
  if (!builder) return failUsage(kCommand, builder.status().withContext("--pool " + pool_path));
  std::array<bool, avatar::kMeasurementCount> required{};
  for (int i = 0; i < avatar::kMeasurementCount; ++i) {
    const avatar::MeasurementSource s = person->filled.source[static_cast<std::size_t>(i)];
    required[static_cast<std::size_t>(i)] = s == avatar::MeasurementSource::kEntered;
  }
  core::Result<avatar::Figurine> fig = builder->build(person->filled.value_cm, required);
  if (!fig) {
    if (fig.status().code() == core::StatusCode::kInternal || fig.status().code() == core::StatusCode::kNumerical) {
      std::fprintf(stderr, "figurine build: %s\n", fig.status().message().c_str());
      return 1;
    }
    return failUsage(kCommand, fig.status());
  }
  core::Result<std::vector<std::uint8_t>> bytes = avatar::encodePool(fig->pool);
  if (!bytes) {
    std::fprintf(stderr, "figurine build: %s\n", bytes.status().message().c_str());
    return 1;
  }
  std::string report_text;
  if (args->value("report")) report_text = reportJson(*fig, *person, *builder, pool_path).dump(2) + "\n";
  if (core::Status s = core::writeFileAtomic(*out, *bytes); !s) return failUsage(kCommand, s.withContext("--out"));
  if (auto report = args->value("report")) {
    if (core::Status s = core::writeFileAtomic(*report, report_text); !s) {
      std::error_code ec;
      std::filesystem::remove(*out, ec);  // all or nothing
      return failUsage(kCommand, s.withContext("--report"));
    }
  }
  for (const std::string& n : person->filled.notes) std::fprintf(stderr, "figurine build: note: %s\n", n.c_str());
  if (!args->has("quiet")) printTable(*fig, *person, *out);
  return 0;
}

}  // namespace figurine::app
