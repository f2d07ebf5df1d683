#include "gausshand/gestures/hmm.h"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

namespace gausshand {
namespace {

// P(O) by enumerating every state path (the definition), for small models.
double BruteForceLikelihood(const DiscreteHmm& m, const std::vector<int>& o) {
  const int N = m.num_states(), T = static_cast<int>(o.size());
  double total = 0.0;
  std::vector<int> path(T, 0);
  std::function<void(int, double)> rec = [&](int t, double p) {
    if (t == T) {
      if (!m.end_in_last_state() || path[T - 1] == N - 1) total += p;
      return;
    }
    for (int s = 0; s < N; ++s) {
      path[t] = s;
      const double step = (t == 0 ? m.pi()[s] : m.a()(path[t - 1], s)) * m.b()(s, o[t]);
      if (step > 0) rec(t + 1, p * step);
    }
  };
  rec(0, 1.0);
  return total;
}

DiscreteHmm TrueModel() {
  DiscreteHmm m = DiscreteHmm::LeftRight(3, 4, 1, true);
  Eigen::MatrixXd a(3, 3), b(3, 4);
  a << 0.7, 0.3, 0, 0, 0.8, 0.2, 0, 0, 1;
  b << 0.85, 0.05, 0.05, 0.05, 0.05, 0.85, 0.05, 0.05, 0.05, 0.05, 0.1, 0.8;
  EXPECT_TRUE(m.SetParameters(m.pi(), a, b, true).ok());
  return m;
}

std::vector<int> Sample(const DiscreteHmm& m, std::mt19937* rng) {
  std::vector<int> o;
  int s = 0;
  for (;;) {
    std::vector<double> emission(m.num_symbols());
    for (int k = 0; k < m.num_symbols(); ++k) emission[k] = m.b()(s, k);
    std::discrete_distribution<int> emit(emission.begin(), emission.end());
    o.push_back(emit(*rng));
    if (s == m.num_states() - 1 && o.size() > 3) {
      std::bernoulli_distribution stop(0.3);
      if (stop(*rng)) break;
    }
    std::vector<double> row(m.num_states());
    for (int j = 0; j < m.num_states(); ++j) row[j] = m.a()(s, j);
    std::discrete_distribution<int> next(row.begin(), row.end());
    s = next(*rng);
  }
  return o;
}

TEST(HmmTest, LeftRightStructure) {
  const DiscreteHmm m = DiscreteHmm::LeftRight(5, 3, 2, true);
  EXPECT_EQ(m.pi()[0], 1.0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(m.a().row(i).sum(), 1.0, 1e-12);
    for (int j = 0; j < 5; ++j) EXPECT_EQ(m.a()(i, j) > 0, j >= i && j <= i + 2) << i << j;
  }
}

TEST(HmmTest, ForwardMatchesPathEnumeration) {
  DiscreteHmm m = TrueModel();
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> sym(0, 3);
  for (bool end_last : {true, false}) {
    ASSERT_TRUE(m.SetParameters(m.pi(), m.a(), m.b(), end_last).ok());
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<int> o(1 + trial % 6);
      for (int& x : o) x = sym(rng);
      const double brute = BruteForceLikelihood(m, o);
      const double ll = m.LogLikelihood(o);
      if (brute == 0) {
        EXPECT_TRUE(std::isinf(ll));
      } else {
        EXPECT_NEAR(ll, std::log(brute), 1e-9);
      }
    }
  }
  EXPECT_TRUE(std::isinf(m.LogLikelihood({})));
  EXPECT_TRUE(std::isinf(m.LogLikelihood({7})));
}

TEST(HmmTest, BaumWelchRecoversAKnownModel) {
  const DiscreteHmm truth = TrueModel();
  std::mt19937 rng(11);
  std::vector<std::vector<int>> data;
  for (int i = 0; i < 300; ++i) data.push_back(Sample(truth, &rng));
  DiscreteHmm m = DiscreteHmm::LeftRight(3, 4, 1, true);
  // A slightly informed start so that states align with the truth (left-right models are
  // identifiable up to that).
  Eigen::MatrixXd b0(3, 4);
  b0 << 0.4, 0.2, 0.2, 0.2, 0.2, 0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4;
  ASSERT_TRUE(m.SetParameters(m.pi(), m.a(), b0, true).ok());
  HmmTrainSummary summary;
  HmmTrainOptions options;
  options.min_emission = 1e-4;
  ASSERT_TRUE(m.Train(data, options, &summary).ok());
  EXPECT_GT(summary.final_log_likelihood, summary.initial_log_likelihood);
  EXPECT_EQ(summary.sequences_used, 300);
  EXPECT_LT((m.b() - truth.b()).cwiseAbs().maxCoeff(), 0.06) << m.b();
  EXPECT_LT((m.a() - truth.a()).cwiseAbs().maxCoeff(), 0.06) << m.a();
  // The left-right structure is kept.
  EXPECT_EQ(m.a()(1, 0), 0.0);
  EXPECT_EQ(m.a()(0, 2), 0.0);
  double total_truth = 0, total_model = 0;
  for (const auto& o : data) {
    total_truth += truth.LogLikelihood(o);
    total_model += m.LogLikelihood(o);
  }
  EXPECT_GE(total_model, total_truth - 1e-6);  // ML fit at least as good on its data
}

TEST(HmmTest, TrainingNeverDecreasesLikelihood) {
  std::mt19937 rng(4);
  const DiscreteHmm truth = TrueModel();
  std::vector<std::vector<int>> data;
  for (int i = 0; i < 40; ++i) data.push_back(Sample(truth, &rng));
  DiscreteHmm m = DiscreteHmm::LeftRight(4, 4, 2, true);
  Eigen::MatrixXd b = Eigen::MatrixXd::Constant(4, 4, 0.25);
  b.row(0) << 0.4, 0.2, 0.2, 0.2;
  b.row(3) << 0.2, 0.2, 0.2, 0.4;
  ASSERT_TRUE(m.SetParameters(m.pi(), m.a(), b, true).ok());
  double previous = -1e300;
  for (int it = 0; it < 15; ++it) {
    HmmTrainOptions o;
    o.max_iterations = 1;
    o.min_emission = 0;
    o.tolerance = 0.0;  // with max_iterations = 1: exactly one re-estimation per call
    HmmTrainSummary s;
    ASSERT_TRUE(m.Train(data, o, &s).ok());
    EXPECT_GE(s.initial_log_likelihood, previous - 1e-7) << it;
    previous = s.initial_log_likelihood;
  }
}

TEST(HmmTest, BadInput) {
  DiscreteHmm m = DiscreteHmm::LeftRight(2, 2, 1, true);
  HmmTrainSummary s;
  EXPECT_FALSE(m.Train({{0, 5}}, HmmTrainOptions(), &s).ok());
  EXPECT_FALSE(m.Train({{0}}, HmmTrainOptions(), &s).ok());  // length 1 cannot reach state 1
  Eigen::MatrixXd a(2, 2);
  a << 0.5, 0.6, 0, 1;
  EXPECT_FALSE(m.SetParameters(m.pi(), a, m.b(), true).ok());
  const DiscreteHmm u = DiscreteHmm::Unigram(3, {{0, 0, 1}}, 0.0);
  EXPECT_NEAR(u.LogLikelihood({0, 1}), std::log(2.0 / 3) + std::log(1.0 / 3), 1e-12);
}

}  // namespace
}  // namespace gausshand
