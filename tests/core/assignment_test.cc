#include "gausshand/core/assignment.h"

#include <gtest/gtest.h>

namespace gausshand {
namespace {

TEST(GatedAssignment, LeastTotalCostNotGreedy) {
  // Greedy would take (0, 0) at 1 and leave row 1 to column 1 at 9: total 10. The best is
  // (0, 1) + (1, 0): 2 + 2.
  const std::vector<std::vector<double>> cost = {{1, 2}, {2, 9}};
  EXPECT_EQ(GatedAssignment(cost, 20), (std::vector<int>{1, 0}));
}

TEST(GatedAssignment, PairsBeyondTheGateAreNotUsed) {
  const std::vector<std::vector<double>> cost = {{0.5, 7}, {8, 9}, {6, 0.2}};
  EXPECT_EQ(GatedAssignment(cost, 1.0), (std::vector<int>{0, -1, 1}));
  EXPECT_EQ(GatedAssignment({}, 1.0), std::vector<int>{});
  EXPECT_EQ(GatedAssignment({{}, {}}, 1.0), (std::vector<int>{-1, -1}));
}

TEST(GatedAssignment, ManyRowsGreedy) {
  // 8 x 8 identity-like costs: the greedy path gives each row its own column.
  std::vector<std::vector<double>> cost(8, std::vector<double>(8, 5.0));
  for (int i = 0; i < 8; ++i) cost[i][7 - i] = 0.1 * i;
  const std::vector<int> a = GatedAssignment(cost, 1.0);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(a[i], 7 - i);
}

}  // namespace
}  // namespace gausshand
