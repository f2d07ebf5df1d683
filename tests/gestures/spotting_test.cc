#include "gausshand/gestures/spotting.h"

#include <random>

#include <gtest/gtest.h>

namespace gausshand {
namespace {

struct FilterRun {
  std::vector<int> starts, ends;
  std::vector<double> values;
};

FilterRun Feed(const SpottingFilterOptions& o, const std::vector<bool>& x) {
  SpottingFilter filter(o);
  FilterRun r;
  for (size_t t = 0; t < x.size(); ++t) {
    const SpottingTransition tr = filter.Push(x[t]);
    if (tr == SpottingTransition::kStart) r.starts.push_back(static_cast<int>(t));
    if (tr == SpottingTransition::kEnd) r.ends.push_back(static_cast<int>(t));
    r.values.push_back(filter.value());
  }
  return r;
}

// 20 frames of nothing, a 40-frame hold with every fifth frame dropped (20 %), 60 frames of
// nothing.
std::vector<bool> HoldWithRegularDropouts() {
  std::vector<bool> x(120, false);
  for (int h = 0; h < 40; ++h) x[20 + h] = (h % 5 != 4);
  return x;
}

TEST(SpottingTest, OneStartAndOneEndAtPredictedFrames) {
  SpottingFilterOptions o;
  o.order = 24;
  o.on_threshold = 0.5;
  o.off_threshold = 0.3;
  const FilterRun r = Feed(o, HoldWithRegularDropouts());
  // Start: the first frame with 13 of 24 ones: 16 hold frames minus 3 dropouts -> hold frame
  // 15 = frame 35. End: the first window holding <= 7 ones: hold frames 31..39 (7 ones,
  // 39 and 34 dropped) -> the window ends at frame 20 + 31 + 23 = 74.
  ASSERT_EQ(r.starts.size(), 1u);
  ASSERT_EQ(r.ends.size(), 1u);
  EXPECT_EQ(r.starts[0], 35);
  EXPECT_EQ(r.ends[0], 74);
}

TEST(SpottingTest, OutputIsTheMovingAverage) {
  std::mt19937 rng(3);
  std::bernoulli_distribution coin(0.6);
  std::vector<bool> x(300);
  for (size_t t = 0; t < x.size(); ++t) x[t] = coin(rng);
  for (int n : {1, 24, 42, 100}) {
    SpottingFilterOptions o;
    o.order = n;
    const FilterRun r = Feed(o, x);
    for (size_t t = 0; t < x.size(); ++t) {
      int sum = 0;
      for (int k = 0; k < n && k <= static_cast<int>(t); ++k) sum += x[t - k] ? 1 : 0;
      ASSERT_NEAR(r.values[t], static_cast<double>(sum) / n, 1e-12) << "N " << n << " t " << t;
    }
  }
}

TEST(SpottingTest, RandomDropoutsGiveExactlyOneEventPairForEveryOrder) {
  for (int n : {24, 42, 100}) {
    for (uint32_t seed = 0; seed < 20; ++seed) {
      std::mt19937 rng(seed);
      std::bernoulli_distribution drop(0.2);
      const int hold = 3 * n;
      std::vector<bool> x(n + hold + 2 * n, false);
      for (int h = 0; h < hold; ++h) x[n + h] = !drop(rng);
      SpottingFilterOptions o;
      o.order = n;
      const FilterRun r = Feed(o, x);
      ASSERT_EQ(r.starts.size(), 1u) << "N " << n << " seed " << seed;
      ASSERT_EQ(r.ends.size(), 1u) << "N " << n << " seed " << seed;
      EXPECT_GT(r.starts[0], n);
      EXPECT_LT(r.starts[0], n + n);
      EXPECT_GE(r.ends[0], n + hold);
      EXPECT_LT(r.ends[0], n + hold + n);
    }
  }
}

TEST(SpottingTest, ResetAndValidation) {
  SpottingFilterOptions o;
  o.order = 4;
  SpottingFilter f(o);
  for (int i = 0; i < 4; ++i) f.Push(true);
  EXPECT_TRUE(f.active());
  EXPECT_DOUBLE_EQ(f.value(), 1.0);
  f.Reset();
  EXPECT_FALSE(f.active());
  EXPECT_DOUBLE_EQ(f.value(), 0.0);
  std::string error;
  o.order = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o.order = 24;
  o.off_threshold = 0.8;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("off_threshold"), std::string::npos);
}

}  // namespace
}  // namespace gausshand
