// Helpers of the command-line tests (tests/tools/): a scratch folder per test and the
// gausshand program run with arguments, its failure shown with what it printed.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {

// ::testing::TempDir()/name, with whatever an earlier run left there removed.
inline std::filesystem::path EmptyTempFolder(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  return dir;
}

// Runs `gausshand args` (RunCommand: stderr merged); returns its exit code and stores what
// it printed in *output.
inline int RunCli(const std::string& args, std::string* output) {
  return testing_support::RunCommand(testing_support::CliPath() + " " + args, output);
}

// Success when `gausshand args` exits 0; else a failure showing the command, its exit code
// and what it printed. *output gets what it printed.
inline ::testing::AssertionResult CliSucceeds(const std::string& args, std::string* output) {
  const int code = RunCli(args, output);
  if (code == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "gausshand " << args << " exited " << code << ":\n"
                                       << *output;
}

}  // namespace gausshand
