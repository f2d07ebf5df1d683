#include "gausshand/core/statistics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace gausshand {
namespace {

TEST(StatisticsTest, MedianOfOddAndEvenCounts) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);  // the mean of the two middle values
  EXPECT_DOUBLE_EQ(Median({7}), 7.0);
  EXPECT_TRUE(std::isnan(Median({})));
}

TEST(StatisticsTest, QuantileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> v = {10, 40, 20, 30, 50};  // sorted 10 20 30 40 50, h = 4 q
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 50.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 20.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.9), 46.0);   // h = 3.6: 40 + 0.6 * 10
  EXPECT_DOUBLE_EQ(Quantile(v, 0.1), 14.0);   // h = 0.4
  EXPECT_DOUBLE_EQ(Quantile(v, -1.0), 10.0);  // clamped
  EXPECT_DOUBLE_EQ(Quantile(v, 2.0), 50.0);
  // Same values as NumPy's default: numpy.quantile([1, 2, 4, 8], 0.3) = 1.9.
  EXPECT_NEAR(Quantile({8, 1, 4, 2}, 0.3), 1.9, 1e-12);
  EXPECT_DOUBLE_EQ(Quantile({2, 2, 2}, 0.7), 2.0);
}

TEST(StatisticsTest, QuantileInPlaceMatchesTheCopyAndKeepsTheValues) {
  std::vector<double> v;
  for (int i = 0; i < 101; ++i) v.push_back(std::fmod(37.0 * i, 101.0));  // 0..100 shuffled
  const double q = Quantile(v, 0.98);
  std::vector<double> w = v;
  EXPECT_DOUBLE_EQ(QuantileInPlace(&w, 0.98), q);
  EXPECT_DOUBLE_EQ(q, 98.0);
  std::sort(w.begin(), w.end());
  std::sort(v.begin(), v.end());
  EXPECT_EQ(w, v);  // reordered, not changed
}

TEST(StatisticsTest, WeightedQuantileIsTheLowerInverseOfTheWeightedDistribution) {
  // Cumulative weights 1, 3, 4 of total 4 over the values 1, 2, 3.
  const std::vector<std::pair<double, double>> vw = {{3, 1}, {1, 1}, {2, 2}};
  EXPECT_DOUBLE_EQ(WeightedQuantile(vw, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(WeightedQuantile(vw, 0.25), 1.0);  // reaches 1 = 0.25 * 4 exactly
  EXPECT_DOUBLE_EQ(WeightedQuantile(vw, 0.26), 2.0);
  EXPECT_DOUBLE_EQ(WeightedQuantile(vw, 0.75), 2.0);
  EXPECT_DOUBLE_EQ(WeightedQuantile(vw, 0.95), 3.0);
  EXPECT_DOUBLE_EQ(WeightedQuantile(vw, 1.0), 3.0);
  // Equal weights: x_{ceil(q n) - 1}.
  EXPECT_DOUBLE_EQ(WeightedQuantile({{5, 1}, {1, 1}, {4, 1}, {2, 1}, {3, 1}}, 0.5), 3.0);
  EXPECT_TRUE(std::isnan(WeightedQuantile({}, 0.5)));
}

}  // namespace
}  // namespace gausshand
