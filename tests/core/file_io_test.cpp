#include "core/file_io.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace figurine::core {
namespace {
namespace fs = std::filesystem;

fs::path scratchDir() {
  fs::path dir = fs::temp_directory_path() /
                 ("figurine_file_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                  "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(FileIo, WritesAtomicallyAndReadsBack) {
  const fs::path dir = scratchDir();
  const fs::path file = dir / "a.txt";
  ASSERT_TRUE(writeFileAtomic(file, std::string_view("hello")).isOk());
  auto text = readFileText(file);
  ASSERT_TRUE(text.isOk());
  EXPECT_EQ(*text, "hello");
  // No temporary files are left beside the target.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(FileIo, MissingFileIsNotFound) {
  auto r = readFileBytes("/nonexistent/figurine/file.bin");
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("/nonexistent/figurine/file.bin"), std::string::npos);
}

TEST(FileIo, UnwritableTargetLeavesNothing) {
  const fs::path dir = scratchDir();
  const fs::path file = dir / "missing_sub" / "x.bin";
  Status s = writeFileAtomic(file, std::string_view("x"));
  EXPECT_FALSE(s.isOk());
  EXPECT_FALSE(fs::exists(file));
  fs::remove_all(dir);
}

TEST(FileIo, CheckOutputPathAcceptsAWritablePathAndLeavesNothing) {
  const fs::path dir = scratchDir();
  EXPECT_TRUE(checkOutputPath(dir / "out.glb").isOk());
  EXPECT_TRUE(fs::is_empty(dir));  // the probe file is gone
  fs::remove_all(dir);
}

TEST(FileIo, CheckOutputPathNamesWhatIsWrong) {
  const fs::path dir = scratchDir();
  struct Case {
    fs::path path;
    std::string expected;
  };
  std::ofstream(dir / "plain.txt") << "x";
  const std::vector<Case> cases = {
      {"", "empty"},
      {dir, "is a folder"},
      {dir / "missing_sub" / "x.glb", "does not exist"},
      {dir / "plain.txt" / "x.glb", "is not a folder"},
      {dir / std::string(400, 'n'), "cannot write there"},  // longer than NAME_MAX
  };
  for (const Case& c : cases) {
    const Status s = checkOutputPath(c.path);
    EXPECT_FALSE(s.isOk()) << c.path;
    EXPECT_NE(s.message().find(c.expected), std::string::npos) << s.message();
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // plain.txt only
  fs::remove_all(dir);
}

}  // namespace
}  // namespace figurine::core
