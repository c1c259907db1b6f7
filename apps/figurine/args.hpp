// Command-line parsing shared by the figurine subcommands: `--name VALUE`, `--name=VALUE`,
// repeatable options, boolean flags and positional arguments, with errors that name the flag.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/status.hpp"

namespace figurine::app {

/// What a subcommand accepts.
struct ArgSpec {
  std::string command;                    ///< e.g. "fill", used in messages
  std::vector<std::string> value_options; ///< options taking one value, at most once
  std::vector<std::string> multi_options; ///< options taking one value, repeatable
  std::vector<std::string> flags;         ///< boolean options
  int min_positional = 0;                 ///< not enforced when the "help" flag is given
  int max_positional = 0;
  std::string positional_name = "FILE";   ///< for messages
};

/// Parsed arguments of one subcommand.
class Args {
 public:
  /// Parses argv[first..argc) against `spec`; unknown options, missing values and repeated
  /// single-value options are errors naming the option.
  static core::Result<Args> parse(const ArgSpec& spec, int argc, const char* const* argv,
                                  int first);

  bool has(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  std::vector<std::string> values(const std::string& name) const;
  const std::vector<std::string>& positional() const { return m_positional; }

  /// The value of `name` as a finite number within [lo, hi]; errors name the option and value.
  core::Result<std::optional<double>> number(const std::string& name, double lo, double hi) const;
  /// The value of `name` as an integer within [lo, hi].
  core::Result<std::optional<long>> integer(const std::string& name, long lo, long hi) const;

 private:
  std::map<std::string, std::vector<std::string>> m_values;
  std::vector<std::string> m_positional;
};

/// Parses a whole string as a finite double; `what` names it in the error.
core::Result<double> parseNumber(const std::string& what, const std::string& text);

/// Prints `figurine CMD: message` on stderr and returns exit status 2.
int failUsage(const std::string& command, const core::Status& status);

/// The start of every subcommand: parses argv[2..argc) against `spec` (which lists "help" among
/// its flags). Returns the arguments when the command is to run; otherwise nullopt with
/// `exit_code` set: 0 after `print_help()` for --help, 2 after a usage error on stderr.
std::optional<Args> parseCommand(const ArgSpec& spec, int argc, const char* const* argv,
                                 void (*print_help)(), int& exit_code);

}  // namespace figurine::app
