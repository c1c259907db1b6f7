// figurine import-makehuman: builds a pool from MakeHuman's CC0 hm08 assets (a folder with the
// layout of ../shared/data/makehuman) and writes it as a pool .glb (see assets/README.md).
#include <cstdio>
#include <string>

#include "args.hpp"
#include "avatar/makehuman.hpp"
#include "commands.hpp"

namespace figurine::app {
namespace {

constexpr const char* kCommand = "import-makehuman";

void printHelp() {
  std::printf(
      "usage: figurine import-makehuman DIR --sex female|male --out POOL.glb\n"
      "\n"
      "Imports MakeHuman hm08 assets (DIR has data/3dobjs/base.obj, data/targets/macrodetails,\n"
      "data/rigs/default_weights.mhw and assets/base/rigs/game_engine.mhskel) as a pool:\n"
      "members thin / average / thick (young-adult universal weight targets) and muscular where\n"
      "it widens a plane's range; the game_engine skeleton; planes, areas and landmarks found by\n"
      "Figurine's own rules. Inspect the result with figurine pool-info POOL.glb.\n");
}

}  // namespace

int cmdImportMakehuman(int argc, const char* const* argv) {
  ArgSpec spec;
  spec.command = kCommand;
  spec.value_options = {"sex", "out"};
  spec.flags = {"help"};
  spec.min_positional = 1;
  spec.max_positional = 1;
  spec.positional_name = "DIR";
  int exit_code = 0;
  std::optional<Args> args = parseCommand(spec, argc, argv, printHelp, exit_code);
  if (!args) return exit_code;
  auto out = args->value("out");
  if (!out) return failUsage(kCommand, core::Status::invalidArgument("--out POOL.glb is required"));
  auto sex_text = args->value("sex");
  if (!sex_text) return failUsage(kCommand, core::Status::invalidArgument("--sex female|male is required"));
  auto sex = avatar::parseSex(*sex_text);
  if (!sex) return failUsage(kCommand, core::Status::invalidArgument("--sex '" + *sex_text + "': must be female or male"));
  avatar::MakehumanImportOptions opt;
  opt.dir = args->positional()[0];
  opt.sex = *sex;
  core::Result<avatar::Pool> pool = avatar::importMakehuman(opt);
  if (!pool) return failUsage(kCommand, pool.status());
  core::Status st = avatar::savePool(*pool, *out);
  if (!st) {
    std::fprintf(stderr, "figurine %s: %s\n", kCommand, st.message().c_str());
    return 1;
  }
  std::printf("wrote %s: %zu members, %zu vertices, %zu bones, %zu planes\n", out->c_str(), pool->members.size(),
              pool->mesh.vertexCount(), pool->skeleton.bones.size(), pool->planes.size());
  return 0;
}

}  // namespace figurine::app
