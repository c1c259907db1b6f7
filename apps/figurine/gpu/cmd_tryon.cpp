// figurine tryon: build a person's figurine, drape garments on it, write the fit report and
// render the dressed figurine from the front, side, back and three-quarter views, in one go.
// Each stage is the corresponding command (build, drape, render) run in-process.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../args.hpp"
#include "../commands.hpp"
#include "../garment_glue.hpp"
#include "../person_options.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "tryon";

void printHelp() {
  std::printf(
      "usage: figurine tryon [person options] --garment NAME:SIZE [--garment NAME:SIZE]...\n"
      "                      --out DIR [--fit-map] [--edge-cm CM] [--threads N] [--no-layers]\n"
      "                      [--quiet]\n"
      "\n"
      "Builds the person's figurine (as `figurine build`), drapes the garments on it (as\n"
      "`figurine drape`) and renders the dressed figurine (as `figurine render`). Writes into DIR:\n"
      "figurine.glb, dressed.glb, fit.json and dressed_{front,side,back,three-quarter}.png, and\n"
      "lists them on stdout. Garments are layered as in `figurine drape` (by the layer of their\n"
      "garment file: a T-shirt over a skirt's waistband); --no-layers drapes each on the body alone.\n"
      "Person options as in `figurine fill --help` (default: women's size 38).\n"
      "  --fit-map  colour garments by their stretch round the body (mean of the edges round it at\n"
      "             each vertex), on the verdict's scale: blue = no stretch (slack), blending to\n"
      "             green at 2 %%, green up to 4 %% (fits), orange above 4 %% (the too_tight girth\n"
      "             strain) turning red at 8 %% and beyond\n");
}

int run(std::vector<std::string> argv_s) {
  std::vector<const char*> argv;
  for (const std::string& s : argv_s) argv.push_back(s.c_str());
  const int argc = static_cast<int>(argv.size());
  if (argv_s[1] == "build") return cmdBuild(argc, argv.data());
  if (argv_s[1] == "drape") return cmdDrape(argc, argv.data());
  return cmdRender(argc, argv.data());
}

}  // namespace

int cmdTryon(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = personValueOptions();
  for (const char* o : {"out", "edge-cm", "threads"}) spec.value_options.push_back(o);
  spec.multi_options = personMultiOptions();
  spec.multi_options.push_back("garment");
  spec.flags = {"fit-map", "quiet", "help", "no-layers"};
  spec.min_positional = 0;
  spec.max_positional = 0;
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  if (args->values("garment").empty())
    return failUsage(kCommand, core::Status::invalidArgument("missing --garment NAME:SIZE"));
  const auto out = args->value("out");
  if (!out) return failUsage(kCommand, core::Status::invalidArgument("missing --out DIR"));
  // Check the garments and the person before creating anything.
  for (const std::string& g : args->values("garment")) {
    auto r = resolveGarment(g);
    if (!r) return failUsage(kCommand, r.status());
  }
  auto person = parsePerson(*args);
  if (!person) return failUsage(kCommand, person.status());
  std::error_code ec;
  std::filesystem::create_directories(*out, ec);
  if (ec) return failUsage(kCommand, core::Status::ioError("--out " + *out + ": " + ec.message()));
  const std::filesystem::path dir = *out;

  std::vector<std::string> build{"figurine", "build"};
  for (const std::string& o : personValueOptions())
    if (auto v = args->value(o)) build.insert(build.end(), {"--" + o, *v});
  for (const std::string& o : personMultiOptions())
    for (const std::string& v : args->values(o)) build.insert(build.end(), {"--" + o, v});
  build.insert(build.end(), {"--out", (dir / "figurine.glb").string(), "--quiet"});
  if (const int rc = run(build)) return rc;

  std::vector<std::string> drape{"figurine", "drape", (dir / "figurine.glb").string()};
  for (const std::string& g : args->values("garment")) drape.insert(drape.end(), {"--garment", g});
  drape.insert(drape.end(), {"--out", (dir / "dressed.glb").string(), "--report", (dir / "fit.json").string()});
  for (const char* o : {"edge-cm", "threads"})
    if (auto v = args->value(o)) drape.insert(drape.end(), {std::string("--") + o, *v});
  if (args->has("fit-map")) drape.push_back("--fit-map");
  if (args->has("no-layers")) drape.push_back("--no-layers");
  if (args->has("quiet")) drape.push_back("--quiet");
  if (const int rc = run(drape)) return rc;

  std::vector<std::string> written = {(dir / "figurine.glb").string(), (dir / "dressed.glb").string(),
                                      (dir / "fit.json").string()};
  for (const char* view : {"front", "side", "back", "three-quarter"}) {
    const std::string png = (dir / (std::string("dressed_") + view + ".png")).string();
    std::vector<std::string> render{"figurine", "render", (dir / "dressed.glb").string(), "--view", view, "--out", png};
    if (const int rc = run(render)) return rc;
    written.push_back(png);
  }
  // Where everything went: stdout, one path per line.
  if (!args->has("quiet")) {
    std::printf("wrote:\n");
    for (const std::string& w : written) std::printf("  %s\n", w.c_str());
  }
  return 0;
}

}  // namespace figurine::app
