// Runs the figurine binary as a user would and captures its exit status, stdout and stderr.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace figurine::test {

struct CliResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `figurine ARGS...` (no shell; arguments passed verbatim) and waits for it.
CliResult runFigurine(const std::vector<std::string>& args);

/// A fresh, empty scratch folder for one test (removed and recreated).
std::filesystem::path scratchDir(const std::string& name);

/// Number of lines in `text` (a last line without newline counts).
int lineCount(const std::string& text);

}  // namespace figurine::test
