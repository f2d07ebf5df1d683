#include "gausshand/core/file_util.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace gausshand {
namespace {

std::string TempDir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("gausshand_" + name + "_" +
                                                           std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

TEST(FileUtilTest, AtomicWriteRoundTrip) {
  const std::string dir = TempDir("atomic");
  const std::string path = dir + "/a.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "hello").ok());
  std::string s;
  ASSERT_TRUE(ReadFile(path, &s).ok());
  EXPECT_EQ(s, "hello");
  ASSERT_TRUE(WriteFileAtomically(path, std::string("a\0b", 3)).ok());
  ASSERT_TRUE(ReadFile(path, &s).ok());
  EXPECT_EQ(s.size(), 3u);
}

TEST(FileUtilTest, FailedWriteLeavesOldFileIntact) {
  const std::string dir = TempDir("intact");
  const std::string path = dir + "/keep.txt";
  ASSERT_TRUE(WriteFileAtomically(path, "good").ok());
  // Writing into a folder that does not exist fails and names the file.
  const Status st = WriteFileAtomically(dir + "/missing/x.txt", "bad");
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("missing/x.txt"), std::string::npos);
  std::string s;
  ASSERT_TRUE(ReadFile(path, &s).ok());
  EXPECT_EQ(s, "good");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos);
}

TEST(FileUtilTest, ReadMissingFileNamesIt) {
  std::string s;
  const Status st = ReadFile("/nonexistent/file.json", &s);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("/nonexistent/file.json"), std::string::npos);
  EXPECT_NE(st.message().find("not found"), std::string::npos);
}

}  // namespace
}  // namespace gausshand
