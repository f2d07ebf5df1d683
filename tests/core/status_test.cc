#include "gausshand/core/status.h"

#include <gtest/gtest.h>

namespace gausshand {
namespace {

TEST(StatusTest, OkAndErrorWithContext) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_TRUE(Status::Ok().message().empty());
  const Status s = Status::Error("field 'fps' must be positive").WithContext("seq/sequence.json");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "seq/sequence.json: field 'fps' must be positive");
  EXPECT_TRUE(Status::Ok().WithContext("x").ok());
}

TEST(StatusDeathTest, CheckAborts) {
  EXPECT_DEATH(GH_CHECK(1 == 2, "boom"), "boom");
}

}  // namespace
}  // namespace gausshand
