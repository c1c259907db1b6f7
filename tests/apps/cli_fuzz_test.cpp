// Fuzzing the command lines: each command starts from an argument list that works, and every
// case applies one or two edits a user's typo or a script's bug makes (a value replaced by an
// empty, negative, huge, non-numeric or over-long string or by a path to a folder, a missing, an
// empty or a text file; a token dropped, repeated or moved; an unknown flag or an extra operand).
// Each run must exit 0 and write its outputs, or exit 2 (1 where the command documents an
// internal error) with exactly one line on stderr, nothing on stdout and no new file in the
// scratch folder: no crash, no partial output, no temporary file left behind. Fixed seed.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_cli.hpp"

namespace figurine::test {
namespace {
namespace fs = std::filesystem;

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    names.insert(fs::relative(e.path(), dir).string());
  }
  return names;
}

/// The scratch folder of one command: fixtures that argument values may point at.
struct Fixture {
  fs::path dir;
  void reset() const {
    fs::create_directories(dir / "folder.glb");
    std::ofstream(dir / "empty.glb", std::ios::trunc).flush();
    std::ofstream(dir / "text.glb", std::ios::trunc) << "this is not a glTF file\n";
    std::ofstream(dir / "chart.json", std::ios::trunc) << "{\"sizes\": [}";
  }
};

class ArgvMutator {
 public:
  ArgvMutator(unsigned seed, const Fixture& fx) : rng_(seed) {
    values_ = {"",      "-",        "--",     "-1",       "0",           "nan",
               "inf",   "1e999",    "-1e999", "0x10",     "3.5.2",       "abc",
               "12cm",  "\xef\xbc\x91\xef\xbc\x92",      "a=b=c",       "=",
               "waist_girth=", "=80", "tshirt:", ":38", "robot:38",  "skirt:99",
               std::string(5000, 'x'),
               (fx.dir / "missing.glb").string(), (fx.dir / "folder.glb").string(),
               (fx.dir / "empty.glb").string(),   (fx.dir / "text.glb").string(),
               (fx.dir / "chart.json").string(),  (fx.dir / "no" / "such" / "dir.glb").string()};
  }

  /// Values that also make sense for this command (view names, sizes, member names...), so that
  /// some edited cases are accepted and run past the parser.
  void addPlausible(const std::vector<std::string>& values) {
    for (int k = 0; k < 6; ++k) values_.insert(values_.end(), values.begin(), values.end());
  }

  std::vector<std::string> mutate(std::vector<std::string> args) {
    const int edits = 1 + static_cast<int>(pick(4) == 0);
    for (int e = 0; e < edits; ++e) {
      // args[0] is the command: never edited, so every case exercises that command's parser.
      const std::size_t n = args.size();
      const std::size_t i = 1 + pick(n - 1);
      const std::size_t kind = pick(20);
      if (kind < 11) {
        // Replace a value (a token that is not an option name), the commonest mistake.
        std::vector<std::size_t> values;
        for (std::size_t k = 1; k < n; ++k) {
          if (args[k].rfind("--", 0) != 0) values.push_back(k);
        }
        if (!values.empty()) args[values[pick(values.size())]] = values_[pick(values_.size())];
      } else if (kind < 13) {
        args.erase(args.begin() + static_cast<std::ptrdiff_t>(i));
      } else if (kind < 15) {
        // Repeat an option with its value (legal for --set, --garment, --morph).
        const std::vector<std::string> pair(args.begin() + static_cast<std::ptrdiff_t>(i),
                                            args.begin() + static_cast<std::ptrdiff_t>(std::min(n, i + 2)));
        args.insert(args.end(), pair.begin(), pair.end());
      } else if (kind < 17) {
        std::swap(args[i], args[1 + pick(n - 1)]);
      } else if (kind < 19) {
        args.insert(args.begin() + static_cast<std::ptrdiff_t>(i), pick(2) ? "--frobnicate" : "-x");
      } else {
        args.push_back(values_[pick(values_.size())]);
      }
      if (args.size() < 2) break;
    }
    return args;
  }

 private:
  std::size_t pick(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  std::mt19937 rng_;
  std::vector<std::string> values_;
};

std::string joined(const std::vector<std::string>& args) {
  std::string s = "figurine";
  for (const std::string& a : args) s += " '" + (a.size() > 40 ? a.substr(0, 40) + "...'" : a + "'");
  return s;
}

/// Runs `cases` mutations of `base` (which must succeed unmutated) and checks the contract.
void fuzzCommand(const std::string& name, const std::vector<std::string>& base, int cases,
                 unsigned seed, const std::vector<std::string>& plausible,
                 const std::vector<fs::path>& inputs = {}) {
  Fixture fx{scratchDir("cli_fuzz_" + name)};
  // Accepted cases may write to a relative path (e.g. --out 12): run in the scratch folder.
  struct Cwd {
    fs::path saved = fs::current_path();
    ~Cwd() { fs::current_path(saved); }
  } cwd;
  fs::current_path(fx.dir);
  for (const fs::path& in : inputs) fs::copy_file(in, fx.dir / in.filename(), fs::copy_options::overwrite_existing);
  fx.reset();
  const std::set<std::string> before = filesIn(fx.dir);
  auto restore = [&] {
    for (const std::string& f : filesIn(fx.dir)) {
      if (!before.count(f)) fs::remove_all(fx.dir / f);
    }
    for (const fs::path& in : inputs) fs::copy_file(in, fx.dir / in.filename(), fs::copy_options::overwrite_existing);
    fx.reset();
  };
  {
    const CliResult r = runFigurine(base);
    ASSERT_EQ(r.exit_code, 0) << joined(base) << "\n" << r.err;
    restore();
  }
  ArgvMutator mutator(seed, fx);
  mutator.addPlausible(plausible);
  int accepted = 0, refused = 0;
  for (int c = 0; c < cases; ++c) {
    const std::vector<std::string> args = mutator.mutate(base);
    const CliResult r = runFigurine(args);
    const std::set<std::string> after = filesIn(fx.dir);
    SCOPED_TRACE(joined(args));
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 2)
        << "exit " << r.exit_code << " (a crash or a signal)\n" << r.err;
    if (r.exit_code == 0) {
      ++accepted;
    } else {
      ++refused;
      if (std::getenv("FIGURINE_CLI_FUZZ_VERBOSE")) std::fprintf(stderr, "%s\n  -> %s", joined(args).c_str(), r.err.c_str());
      EXPECT_TRUE(r.out.empty()) << r.out;
      EXPECT_EQ(lineCount(r.err), 1) << r.err;
      std::vector<std::string> added;
      std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(added));
      EXPECT_TRUE(added.empty()) << "a refused run left " << added.front();
    }
    restore();
  }
  // Both outcomes occur, so the cases reach past the first check of each parser.
  EXPECT_GT(refused, cases / 4) << name;
  EXPECT_GT(accepted, 0) << name;
}

const fs::path kSource = FIGURINE_SOURCE_DIR;

TEST(CliFuzz, Fill) {
  fuzzCommand("fill", {"fill", "--sex", "female", "--size", "40", "--set", "waist_girth=80",
                       "--method", "paper", "--age", "30", "--json"},
              80, 11u, {"male", "paper", "stat", "34", "M", "XL", "50", "hip_girth=101", "body_height=150", "chest_girth=200", "17", "90"});
}

TEST(CliFuzz, PoolInfoAndMeasure) {
  const fs::path pool = kSource / "assets" / "pools" / "male.glb";
  const fs::path dir = fs::path(FIGURINE_BINARY_DIR) / "tests" / "cli_fuzz_inputs";
  fs::create_directories(dir);
  fs::copy_file(pool, dir / "pool.glb", fs::copy_options::overwrite_existing);
  fuzzCommand("pool_info", {"pool-info", (scratchDir("cli_fuzz_pool_info") / "pool.glb").string(), "--json"},
              30, 12u, {"--json"}, {dir / "pool.glb"});
  fuzzCommand("measure", {"measure", (scratchDir("cli_fuzz_measure") / "pool.glb").string(), "--member",
                          "thin", "--json"},
              30, 13u, {"thick", "average", "individual", "--json"}, {dir / "pool.glb"});
}

TEST(CliFuzz, Build) {
  const fs::path dir = scratchDir("cli_fuzz_build");
  fuzzCommand("build", {"build", "--sex", "male", "--size", "52", "--set", "hip_girth=100",
                        "--out", (dir / "f.glb").string(), "--report", (dir / "r.json").string(), "--quiet"},
              40, 14u, {"female", "36", "L", "waist_girth=70", "knee_height=40", "arm_length=80", "--quiet"});
}

TEST(CliFuzz, Drape) {
  const fs::path inputs = fs::path(FIGURINE_BINARY_DIR) / "tests" / "cli_fuzz_inputs";
  fs::create_directories(inputs);
  const fs::path figurine = inputs / "person.glb";
  {
    const CliResult r = runFigurine({"build", "--out", figurine.string(), "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const fs::path dir = scratchDir("cli_fuzz_drape");
  fuzzCommand("drape", {"drape", (dir / "person.glb").string(), "--garment", "skirt:38", "--edge-cm", "8",
                        "--threads", "1", "--report", (dir / "fit.json").string(), "--out",
                        (dir / "d.glb").string(), "--quiet"},
              30, 15u, {"tshirt:38", "dress:40", "shorts:36", "skirt:M", "12", "20", "2", "--quiet"}, {figurine});
}

#ifdef FIGURINE_HAVE_ENGINE
TEST(CliFuzz, Render) {
  const fs::path pool = kSource / "assets" / "pools" / "female.glb";
  const fs::path inputs = fs::path(FIGURINE_BINARY_DIR) / "tests" / "cli_fuzz_inputs";
  fs::create_directories(inputs);
  fs::copy_file(pool, inputs / "model.glb", fs::copy_options::overwrite_existing);
  const fs::path dir = scratchDir("cli_fuzz_render");
  fuzzCommand("render", {"render", (dir / "model.glb").string(), "--out", (dir / "x.png").string(), "--width",
                         "24", "--height", "24", "--msaa", "1", "--view", "side", "--morph", "thin=0.5"},
              40, 16u, {"front", "back", "three-quarter", "16", "40", "4", "thick=1", "average=-2", "thin=nan"},
              {inputs / "model.glb"});
}
#endif

}  // namespace
}  // namespace figurine::test
