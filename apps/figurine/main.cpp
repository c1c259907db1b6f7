// figurine: the command-line front end. Dispatches to one subcommand per capability.
#include <cstdio>
#include <cstring>

#include "commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, const char* const*);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"fill", figurine::app::cmdFill, "complete a person's 36 body measurements"},
    {"pool-info", figurine::app::cmdPoolInfo, "describe a pool of base figurines"},
    {"import-makehuman", figurine::app::cmdImportMakehuman, "build a pool from MakeHuman assets"},
    {"build", figurine::app::cmdBuild, "compute an individual figurine from measurements"},
    {"measure", figurine::app::cmdMeasure, "measure a figurine at its planes and landmarks"},
    {"drape", figurine::app::cmdDrape, "drape garments on a figurine and report the fit"},
    {"animate", figurine::app::cmdAnimate, "animate a (dressed) figurine with a clip"},
#ifdef FIGURINE_HAVE_ENGINE
    {"render", figurine::app::cmdRender, "render a glTF file or a scene to PNG (offscreen)"},
    {"view", figurine::app::cmdView, "show a glTF file in an interactive window"},
    {"tryon", figurine::app::cmdTryon, "build, dress, report and render in one go"},
#endif
};

void printUsage(std::FILE* out) {
  std::fprintf(out, "usage: figurine COMMAND [OPTIONS]\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-18s %s\n", c.name, c.summary);
  std::fprintf(out, "\nRun 'figurine COMMAND --help' for a command's options.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    printUsage(stdout);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (!std::strcmp(argv[1], c.name)) return c.run(argc, argv);
  }
  std::fprintf(stderr, "figurine: unknown command '%s' (see figurine --help)\n", argv[1]);
  return 2;
}
