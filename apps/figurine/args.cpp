#include "args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace figurine::app {
namespace {

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

std::string formatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

core::Result<Args> Args::parse(const ArgSpec& spec, int argc, const char* const* argv,
                               int first) {
  Args args;
  bool options_done = false;
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (!options_done && arg == "--") {
      options_done = true;
      continue;
    }
    if (options_done || arg.size() < 2 || arg.rfind("--", 0) != 0) {
      if (arg.size() > 1 && arg[0] == '-' && !options_done &&
          !(std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.')) {
        return core::Status::invalidArgument("unknown option " + arg + " (options start with --)");
      }
      args.m_positional.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (contains(spec.flags, name)) {
      if (inline_value) {
        return core::Status::invalidArgument("option --" + name + " takes no value");
      }
      args.m_values[name].push_back("1");
      continue;
    }
    const bool single = contains(spec.value_options, name);
    const bool multi = contains(spec.multi_options, name);
    if (!single && !multi) {
      return core::Status::invalidArgument("unknown option --" + name + " for figurine " +
                                           spec.command);
    }
    std::string value;
    if (inline_value) {
      value = *inline_value;
    } else {
      if (i + 1 >= argc) {
        return core::Status::invalidArgument("option --" + name + " needs a value");
      }
      value = argv[++i];
    }
    if (single && args.m_values.count(name)) {
      return core::Status::invalidArgument("option --" + name + " given more than once");
    }
    args.m_values[name].push_back(value);
  }
  const int n = static_cast<int>(args.m_positional.size());
  // --help needs no positional arguments: the command prints its usage instead of running.
  const bool help = std::find(spec.flags.begin(), spec.flags.end(), "help") != spec.flags.end() &&
                    args.has("help");
  if (n < spec.min_positional && !help) {
    return core::Status::invalidArgument("missing " + spec.positional_name + " (see figurine " +
                                         spec.command + " --help)");
  }
  if (n > spec.max_positional) {
    return core::Status::invalidArgument("unexpected argument '" +
                                         args.m_positional[spec.max_positional] + "'");
  }
  return args;
}

bool Args::has(const std::string& name) const { return m_values.count(name) != 0; }

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = m_values.find(name);
  if (it == m_values.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::values(const std::string& name) const {
  auto it = m_values.find(name);
  return it == m_values.end() ? std::vector<std::string>{} : it->second;
}

core::Result<double> parseNumber(const std::string& what, const std::string& text) {
  if (text.empty()) return core::Status::invalidArgument(what + " is empty: needs a number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    return core::Status::invalidArgument(what + " = '" + text + "': not a finite number");
  }
  return v;
}

core::Result<std::optional<double>> Args::number(const std::string& name, double lo,
                                                 double hi) const {
  auto text = value(name);
  if (!text) return std::optional<double>{};
  auto v = parseNumber("--" + name, *text);
  if (!v) return v.status();
  if (*v < lo || *v > hi) {
    return core::Status::outOfRange("--" + name + " = " + *text + ": must be within " +
                                    formatNumber(lo) + "–" + formatNumber(hi));
  }
  return std::optional<double>(*v);
}

core::Result<std::optional<long>> Args::integer(const std::string& name, long lo, long hi) const {
  auto text = value(name);
  if (!text) return std::optional<long>{};
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || end != text->c_str() + text->size() || errno == ERANGE) {
    return core::Status::invalidArgument("--" + name + " = '" + *text + "': not an integer");
  }
  if (v < lo || v > hi) {
    return core::Status::outOfRange("--" + name + " = " + *text + ": must be within " +
                                    std::to_string(lo) + "–" + std::to_string(hi));
  }
  return std::optional<long>(v);
}

int failUsage(const std::string& command, const core::Status& status) {
  std::fprintf(stderr, "figurine %s: %s\n", command.c_str(), status.message().c_str());
  return 2;
}

std::optional<Args> parseCommand(const ArgSpec& spec, int argc, const char* const* argv,
                                 void (*print_help)(), int& exit_code) {
  core::Result<Args> args = Args::parse(spec, argc, argv, 2);
  if (!args) {
    exit_code = failUsage(spec.command, args.status());
    return std::nullopt;
  }
  if (args->has("help")) {
    print_help();
    exit_code = 0;
    return std::nullopt;
  }
  return std::move(args).value();
}

}  // namespace figurine::app
