// ExpectInvalidField: the check every options struct's IsValid gets in its module's
// options_test.cc: a valid value, one field made invalid, rejected with an error naming it.
#pragma once

#include <string>

#include <gtest/gtest.h>

namespace gausshand {

// `valid` passes IsValid; `valid` changed by `mutate(Options&)` fails with an error that
// contains `field`.
template <typename Options, typename Mutate>
void ExpectInvalidField(const Options& valid, const Mutate& mutate, const std::string& field) {
  std::string error;
  ASSERT_TRUE(valid.IsValid(&error)) << error;
  Options options = valid;
  mutate(options);
  error.clear();
  EXPECT_FALSE(options.IsValid(&error)) << field << " accepted";
  EXPECT_NE(error.find(field), std::string::npos) << "error '" << error << "' does not name " << field;
}

}  // namespace gausshand
