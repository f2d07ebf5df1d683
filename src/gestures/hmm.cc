#include "gausshand/gestures/hmm.h"

#include <cmath>
#include <limits>

namespace gausshand {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Scaled forward pass: alpha rows normalized to sum 1, scale[t] = the normalizer. Returns
// false when the sequence has zero probability.
bool Forward(const DiscreteHmm& m, const std::vector<int>& o, Eigen::MatrixXd* alpha,
             Eigen::VectorXd* scale) {
  const int T = static_cast<int>(o.size());
  const int N = m.num_states();
  alpha->resize(T, N);
  scale->resize(T);
  for (int t = 0; t < T; ++t) {
    Eigen::RowVectorXd row(N);
    if (t == 0) {
      row = m.pi().transpose().cwiseProduct(m.b().col(o[0]).transpose());
    } else {
      row = (alpha->row(t - 1) * m.a()).cwiseProduct(m.b().col(o[t]).transpose());
    }
    if (t == T - 1 && m.end_in_last_state()) {
      const double last = row[N - 1];
      row.setZero();
      row[N - 1] = last;
    }
    const double c = row.sum();
    if (!(c > 0)) return false;
    (*scale)[t] = c;
    alpha->row(t) = row / c;
  }
  return true;
}

}  // namespace

bool HmmTrainOptions::IsValid(std::string* error) const {
  if (max_iterations < 0) return Invalid(error, "max_iterations must be >= 0");
  if (!(tolerance >= 0)) return Invalid(error, "tolerance must be >= 0");
  if (!(min_emission >= 0 && min_emission < 0.5))
    return Invalid(error, "min_emission must be in [0, 0.5)");
  return true;
}

DiscreteHmm DiscreteHmm::LeftRight(int states, int symbols, int out_degree,
                                   bool end_in_last_state) {
  GH_CHECK(states >= 1 && symbols >= 1 && out_degree >= 1, "bad left-right HMM sizes");
  DiscreteHmm m;
  m.pi_ = Eigen::VectorXd::Zero(states);
  m.pi_[0] = 1.0;
  m.a_ = Eigen::MatrixXd::Zero(states, states);
  for (int i = 0; i < states; ++i) {
    const int last = std::min(states - 1, i + out_degree);
    for (int j = i; j <= last; ++j) m.a_(i, j) = 1.0 / (last - i + 1);
  }
  m.b_ = Eigen::MatrixXd::Constant(states, symbols, 1.0 / symbols);
  m.end_in_last_state_ = end_in_last_state;
  return m;
}

DiscreteHmm DiscreteHmm::Unigram(int symbols, const std::vector<std::vector<int>>& sequences,
                                 double min_emission) {
  GH_CHECK(symbols >= 1, "bad symbol count");
  DiscreteHmm m;
  m.pi_ = Eigen::VectorXd::Ones(1);
  m.a_ = Eigen::MatrixXd::Ones(1, 1);
  m.b_ = Eigen::MatrixXd::Constant(1, symbols, min_emission);
  double total = 0.0;
  for (const auto& s : sequences)
    for (int o : s) {
      GH_CHECK(o >= 0 && o < symbols, "symbol out of range");
      m.b_(0, o) += 1.0;
      total += 1.0;
    }
  m.b_ /= m.b_.sum();
  (void)total;
  m.end_in_last_state_ = false;
  return m;
}

double DiscreteHmm::LogLikelihood(const std::vector<int>& o) const {
  if (o.empty() || pi_.size() == 0) return kNegInf;
  for (int s : o)
    if (s < 0 || s >= num_symbols()) return kNegInf;
  Eigen::MatrixXd alpha;
  Eigen::VectorXd scale;
  if (!Forward(*this, o, &alpha, &scale)) return kNegInf;
  return scale.array().log().sum();
}

Status DiscreteHmm::Train(const std::vector<std::vector<int>>& sequences,
                          const HmmTrainOptions& options, HmmTrainSummary* summary) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("HMM training: " + error);
  const int N = num_states(), M = num_symbols();
  if (N == 0) return Status::Error("HMM training: model has no states");
  for (const auto& s : sequences)
    for (int o : s)
      if (o < 0 || o >= M) return Status::Error("HMM training: symbol out of range");
  HmmTrainSummary sum;
  double previous_mean = kNegInf;
  for (int iter = 0; iter <= options.max_iterations; ++iter) {
    Eigen::VectorXd pi_num = Eigen::VectorXd::Zero(N);
    Eigen::MatrixXd a_num = Eigen::MatrixXd::Zero(N, N);
    Eigen::VectorXd a_den = Eigen::VectorXd::Zero(N);
    Eigen::MatrixXd b_num = Eigen::MatrixXd::Zero(N, M);
    Eigen::VectorXd b_den = Eigen::VectorXd::Zero(N);
    double total_ll = 0.0;
    int used = 0;
    long symbols = 0;
    for (const auto& o : sequences) {
      if (o.empty()) continue;
      Eigen::MatrixXd alpha;
      Eigen::VectorXd scale;
      if (!Forward(*this, o, &alpha, &scale)) continue;
      ++used;
      symbols += static_cast<long>(o.size());
      total_ll += scale.array().log().sum();
      const int T = static_cast<int>(o.size());
      // Scaled backward pass with the same scale factors.
      Eigen::MatrixXd beta(T, N);
      beta.row(T - 1).setOnes();
      if (end_in_last_state_) {
        beta.row(T - 1).setZero();
        beta(T - 1, N - 1) = 1.0;
      }
      beta.row(T - 1) /= scale[T - 1];
      for (int t = T - 2; t >= 0; --t) {
        const Eigen::RowVectorXd next = beta.row(t + 1).cwiseProduct(b_.col(o[t + 1]).transpose());
        beta.row(t) = (a_ * next.transpose()).transpose() / scale[t];
      }
      // gamma_t(i) = alpha_t(i) beta_t(i) c_t (with these scalings the product sums to 1).
      for (int t = 0; t < T; ++t) {
        Eigen::RowVectorXd gamma = alpha.row(t).cwiseProduct(beta.row(t));
        const double g = gamma.sum();
        if (g > 0) gamma /= g;
        if (t == 0) pi_num += gamma.transpose();
        for (int i = 0; i < N; ++i) b_num(i, o[t]) += gamma[i];
        b_den += gamma.transpose();
        if (t + 1 < T) {
          a_den += gamma.transpose();
          const Eigen::RowVectorXd next =
              beta.row(t + 1).cwiseProduct(b_.col(o[t + 1]).transpose());
          Eigen::MatrixXd xi = (alpha.row(t).transpose() * next).cwiseProduct(a_);
          const double x = xi.sum();
          if (x > 0) a_num += xi / x;
        }
      }
    }
    if (used == 0) return Status::Error("HMM training: no sequence has non-zero likelihood");
    if (iter == 0) sum.initial_log_likelihood = total_ll;
    sum.final_log_likelihood = total_ll;
    sum.sequences_used = used;
    const double mean = total_ll / static_cast<double>(symbols);
    if (iter == options.max_iterations || mean - previous_mean < options.tolerance) {
      sum.iterations = iter;
      break;
    }
    previous_mean = mean;
    // M-step.
    pi_ = pi_num / pi_num.sum();
    for (int i = 0; i < N; ++i) {
      if (a_den[i] > 0) {
        const double row = a_num.row(i).sum();
        if (row > 0) a_.row(i) = a_num.row(i) / row;
      }
      if (b_den[i] > 0) b_.row(i) = b_num.row(i) / b_den[i];
      b_.row(i) = b_.row(i).array().max(options.min_emission);
      b_.row(i) /= b_.row(i).sum();
    }
  }
  if (summary) *summary = sum;
  return Status::Ok();
}

Status DiscreteHmm::SetParameters(const Eigen::VectorXd& pi, const Eigen::MatrixXd& a,
                                  const Eigen::MatrixXd& b, bool end_in_last_state) {
  const int N = static_cast<int>(pi.size());
  if (N < 1) return Status::Error("HMM: no states");
  if (a.rows() != N || a.cols() != N) return Status::Error("HMM: A must be N x N");
  if (b.rows() != N || b.cols() < 1) return Status::Error("HMM: B must be N x M");
  if (!pi.allFinite() || !a.allFinite() || !b.allFinite())
    return Status::Error("HMM: parameters are not finite");
  if ((pi.array() < 0).any() || (a.array() < 0).any() || (b.array() < 0).any())
    return Status::Error("HMM: negative probability");
  if (std::abs(pi.sum() - 1) > 1e-6) return Status::Error("HMM: pi does not sum to 1");
  for (int i = 0; i < N; ++i) {
    if (std::abs(a.row(i).sum() - 1) > 1e-6)
      return Status::Error("HMM: row " + std::to_string(i) + " of A does not sum to 1");
    if (std::abs(b.row(i).sum() - 1) > 1e-6)
      return Status::Error("HMM: row " + std::to_string(i) + " of B does not sum to 1");
  }
  pi_ = pi;
  a_ = a;
  b_ = b;
  end_in_last_state_ = end_in_last_state;
  return Status::Ok();
}

}  // namespace gausshand
