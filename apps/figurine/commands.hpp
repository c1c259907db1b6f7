// The figurine subcommands. Each takes the full argv (argv[1] is the subcommand name), parses
// from argv[2] and returns the process exit status: 0 success, 1 failure while running,
// 2 bad input (one line on stderr, nothing on stdout, no output files).
#pragma once

namespace figurine::app {

int cmdFill(int argc, const char* const* argv);
int cmdPoolInfo(int argc, const char* const* argv);
int cmdImportMakehuman(int argc, const char* const* argv);
int cmdBuild(int argc, const char* const* argv);
int cmdMeasure(int argc, const char* const* argv);
int cmdDrape(int argc, const char* const* argv);
int cmdAnimate(int argc, const char* const* argv);  // --frames needs the engine
#ifdef FIGURINE_HAVE_ENGINE
int cmdRender(int argc, const char* const* argv);
int cmdView(int argc, const char* const* argv);
int cmdTryon(int argc, const char* const* argv);
#endif

}  // namespace figurine::app
