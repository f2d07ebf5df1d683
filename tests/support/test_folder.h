// Test support: a test's own output folder under the build tree, so that what a failed test
// wrote stays there to be looked at until the test runs again.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/test_paths.h"

namespace gausshand {
namespace testing_support {

// BinaryDir()/group/<the running test's name>, emptied and created.
inline std::string FreshTestFolder(const std::string& group) {
  const std::string dir = (std::filesystem::path(BinaryDir()) / group /
                           ::testing::UnitTest::GetInstance()->current_test_info()->name())
                              .string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace testing_support
}  // namespace gausshand
