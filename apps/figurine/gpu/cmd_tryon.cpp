// Placeholder until issue 7 lands: the command exists in the dispatcher but is not available.
#include <cstdio>

#include "../commands.hpp"

namespace figurine::app {

int cmdTryon(int, const char* const* argv) {
  std::fprintf(stderr, "figurine %s: not available in this build yet\n", argv[1]);
  return 2;
}

}  // namespace figurine::app
