// figurine tryon: bad input fails before anything is written (exit 2, one stderr line, no DIR).
#include <gtest/gtest.h>

#include <filesystem>

#include "run_cli.hpp"

namespace {

using namespace figurine::test;

#ifdef FIGURINE_HAVE_ENGINE
void expectRejected(const std::vector<std::string>& args, const std::string& fragment,
                    const std::filesystem::path& dir) {
  const CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(TryonCli, RejectsBadInputBeforeWriting) {
  const auto dir = scratchDir("tryon_bad") / "out";
  expectRejected({"tryon", "--out", dir.string()}, "--garment", dir);
  expectRejected({"tryon", "--garment", "tshirt:38"}, "--out", dir);
  expectRejected({"tryon", "--garment", "tshirt:99", "--out", dir.string()}, "size '99'", dir);
  expectRejected({"tryon", "--garment", "cape:38", "--out", dir.string()}, "cape", dir);
  expectRejected({"tryon", "--garment", "skirt:38", "--size", "999", "--out", dir.string()}, "999", dir);
}
#else
TEST(TryonCli, NeedsTheEngine) { GTEST_SKIP() << "figurine tryon renders: built without the engine"; }
#endif

}  // namespace
