// The command-line option structs' IsValid (tools/gausshand/cmd_*.cc), end to end: a bad
// flag value exits non-zero with the one-line message naming the flag, before any input is
// read.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

TEST(CliOptions, BadFlagValuesAreRejectedByName) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"classify /nonexistent --out /tmp/x.png --downsample 9", "--downsample"},
      {"classify /nonexistent --out /tmp/x.png --columns 0", "--columns"},
      {"classify /nonexistent", "--out"},
      {"train-forest --eval /nonexistent --eval-frame-step 0", "--eval-frame-step"},
      {"train-forest --eval /nonexistent --frame-step 0", "--frame-step"},
      {"train-forest --data /nonexistent", "--out"},
      {"info --pose wave", "--pose"},
      {"dollar-eval --data /nonexistent --templates 1,x", "--templates: 'x'"},
      {"gesture-eval --gt /nonexistent --orders 0", "--orders: '0'"},
  };
  for (const auto& [args, flag] : cases) {
    std::string out;
    EXPECT_NE(testing_support::RunCommand(testing_support::CliPath() + " " + args, &out), 0) << args;
    EXPECT_NE(out.find(flag), std::string::npos) << args << ": " << out;
    EXPECT_EQ(out.find("/nonexistent"), std::string::npos) << args << ": read an input before the check: " << out;
  }
}

}  // namespace
}  // namespace gausshand
