#include <gtest/gtest.h>

#include "run_cli.hpp"

namespace figurine::test {
namespace {

TEST(Cli, HelpListsCommands) {
  CliResult r = runFigurine({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("fill"), std::string::npos);
}

TEST(Cli, UnknownCommandExitsTwoWithOneLine) {
  CliResult r = runFigurine({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(lineCount(r.err), 1);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos);
}

TEST(Cli, NoCommandExitsTwo) {
  CliResult r = runFigurine({});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace figurine::test
