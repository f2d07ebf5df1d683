// Discrete hidden Markov models for dynamic gestures (L. R. Rabiner, "A Tutorial on Hidden
// Markov Models and Selected Applications in Speech Recognition", Proc. IEEE 1989):
// N states, M symbols, initial distribution pi, transitions A (N x N, rows sum to 1) and
// emissions B (N x M, rows sum to 1). Gesture models are left-right (Bakis): they start in
// state 0, state i may only move to i, i+1, ..., i + out_degree, and (optionally) must end
// in the last state. Likelihoods use the scaled forward algorithm; training is Baum-Welch
// over several sequences with scaling (Rabiner Sec. V.A, V.B), with a floor on emission
// probabilities so that unseen symbols keep a small probability.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"

namespace gausshand {

struct HmmTrainOptions {
  int max_iterations = 100;
  double tolerance = 1e-5;             // stop when the mean log-likelihood per symbol
                                       // improves by less than this
  double min_emission = 1e-3;          // floor on every B entry after each re-estimation

  bool IsValid(std::string* error) const;
};

struct HmmTrainSummary {
  int iterations = 0;
  double initial_log_likelihood = 0.0;  // sum over the sequences used
  double final_log_likelihood = 0.0;
  int sequences_used = 0;               // sequences with non-zero likelihood
};

class DiscreteHmm {
 public:
  DiscreteHmm() = default;
  // A left-right model: pi = e_0; row i of A spreads uniformly over states i .. i +
  // out_degree (clipped at the last state); B uniform. Requires states >= 1, symbols >= 1,
  // out_degree >= 1.
  static DiscreteHmm LeftRight(int states, int symbols, int out_degree, bool end_in_last_state);
  // A single-state model whose emissions are the symbol frequencies of `sequences` (plus
  // `min_emission`): the "garbage" or threshold model used to reject non-gestures.
  static DiscreteHmm Unigram(int symbols, const std::vector<std::vector<int>>& sequences,
                             double min_emission);

  int num_states() const { return static_cast<int>(pi_.size()); }
  int num_symbols() const { return static_cast<int>(b_.cols()); }
  bool end_in_last_state() const { return end_in_last_state_; }
  const Eigen::VectorXd& pi() const { return pi_; }
  const Eigen::MatrixXd& a() const { return a_; }
  const Eigen::MatrixXd& b() const { return b_; }

  // log P(observations | model) by the scaled forward algorithm; -infinity when the
  // sequence is impossible (or empty). Symbols must be in [0, num_symbols).
  double LogLikelihood(const std::vector<int>& observations) const;

  // Baum-Welch re-estimation from several sequences; zero entries of pi and A stay zero (the
  // left-right structure is kept). Sequences with zero likelihood are skipped; fails when
  // none is usable or a symbol is out of range.
  Status Train(const std::vector<std::vector<int>>& sequences, const HmmTrainOptions& options,
               HmmTrainSummary* summary);

  // Replaces the parameters (validated: sizes, non-negative, rows summing to 1 within 1e-6).
  Status SetParameters(const Eigen::VectorXd& pi, const Eigen::MatrixXd& a,
                       const Eigen::MatrixXd& b, bool end_in_last_state);

 private:
  Eigen::VectorXd pi_;
  Eigen::MatrixXd a_;
  Eigen::MatrixXd b_;
  bool end_in_last_state_ = true;
};

}  // namespace gausshand
