#include "gausshand/optimizer/least_squares.h"

#include <gtest/gtest.h>

#include <vector>

#include "gausshand/core/rotation.h"

namespace gausshand {
namespace {

// Rosenbrock as least squares: r = (10 (y - x^2), 1 - x), minimum 0 at (1, 1).
class Rosenbrock : public LeastSquaresProblem<Eigen::Vector2d, 2> {
 public:
  double Linearize(const Eigen::Vector2d& p, NormalEquations* eq) override {
    const Eigen::Vector2d r = Residual(p);
    Eigen::Matrix2d J;
    J << -20 * p.x(), 10, -1, 0;
    eq->A = J.transpose() * J;
    eq->g = J.transpose() * r;
    return r.squaredNorm();
  }
  double Evaluate(const Eigen::Vector2d& p) override { return Residual(p).squaredNorm(); }
  bool Plus(const Eigen::Vector2d& p, const Eigen::Vector2d& delta, Eigen::Vector2d* out) override {
    *out = p + delta;
    return true;
  }
  void OnIteration(const Eigen::Vector2d&, const LeastSquaresIteration& it) override {
    iterations.push_back(it);
  }
  std::vector<LeastSquaresIteration> iterations;

 private:
  static Eigen::Vector2d Residual(const Eigen::Vector2d& p) {
    return Eigen::Vector2d(10 * (p.y() - p.x() * p.x()), 1 - p.x());
  }
};

TEST(LeastSquaresTest, RosenbrockReachesTheMinimum) {
  Rosenbrock problem;
  Eigen::Vector2d x(-1.2, 1.0);
  LeastSquaresOptions o;
  o.max_iterations = 200;
  o.function_tolerance = 1e-12;
  LeastSquaresSummary s;
  ASSERT_TRUE(MinimizeLeastSquares(o, &problem, &x, &s).ok());
  EXPECT_NEAR(x.x(), 1.0, 1e-5);
  EXPECT_NEAR(x.y(), 1.0, 1e-5);
  EXPECT_TRUE(s.converged()) << TerminationName(s.termination);
  EXPECT_LT(s.final_cost, 1e-10);
  EXPECT_NEAR(s.initial_cost, 24.2, 1e-12);  // 4.4^2 + 2.2^2
  EXPECT_GT(s.accepted_steps, 0);
  ASSERT_EQ(static_cast<int>(problem.iterations.size()), s.iterations);
  for (const LeastSquaresIteration& it : problem.iterations) EXPECT_LE(it.cost, it.start_cost);
}

TEST(LeastSquaresTest, TerminationReasons) {
  LeastSquaresOptions o;
  LeastSquaresSummary s;
  {
    // At the minimum no step lowers the cost.
    Rosenbrock problem;
    Eigen::Vector2d x(1.0, 1.0);
    ASSERT_TRUE(MinimizeLeastSquares(o, &problem, &x, &s).ok());
    EXPECT_EQ(s.termination, LeastSquaresTermination::kNoImprovingStep);
    EXPECT_EQ(s.iterations, 1);
    EXPECT_EQ(x, Eigen::Vector2d(1.0, 1.0));
  }
  {
    Rosenbrock problem;
    Eigen::Vector2d x(-1.2, 1.0);
    LeastSquaresOptions one = o;
    one.max_iterations = 1;
    ASSERT_TRUE(MinimizeLeastSquares(one, &problem, &x, &s).ok());
    EXPECT_EQ(s.termination, LeastSquaresTermination::kMaxIterations);
    EXPECT_FALSE(s.converged());
    EXPECT_EQ(s.iterations, 1);
  }
  {
    Rosenbrock problem;
    Eigen::Vector2d x(-1.2, 1.0);
    LeastSquaresOptions loose = o;
    loose.function_tolerance = 0.5;  // any step lowering the cost by less than half
    ASSERT_TRUE(MinimizeLeastSquares(loose, &problem, &x, &s).ok());
    EXPECT_EQ(s.termination, LeastSquaresTermination::kFunctionTolerance);
  }
  {
    // Damped Gauss-Newton on a linear problem: the second step is (nearly) zero.
    Rosenbrock problem;
    Eigen::Vector2d x(1.0, 0.5);
    LeastSquaresOptions gn = o;
    gn.monotonic = false;
    gn.damping_form = DampingForm::kLevenberg;
    gn.initial_damping = 1e-9;
    gn.parameter_tolerance = 1e-6;
    ASSERT_TRUE(MinimizeLeastSquares(gn, &problem, &x, &s).ok());
    EXPECT_EQ(s.termination, LeastSquaresTermination::kParameterTolerance);
    EXPECT_NEAR(x.y(), 1.0, 1e-6);
    EXPECT_EQ(s.cost_evaluations, 1);  // only the final cost
  }
  EXPECT_STREQ(TerminationName(LeastSquaresTermination::kNoImprovingStep), "no_improving_step");
  EXPECT_STREQ(TerminationName(LeastSquaresTermination::kMaxIterations), "max_iterations");
}

// A rigid transform from point pairs, rotation stepped on the manifold: R <- exp(w) R.
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

class RigidFit : public LeastSquaresProblem<Rigid, 6> {
 public:
  RigidFit(std::vector<Eigen::Vector3d> a, std::vector<Eigen::Vector3d> b) : a_(a), b_(b) {}
  double Linearize(const Rigid& x, NormalEquations* eq) override {
    eq->A.setZero();
    eq->g.setZero();
    double c = 0;
    for (size_t i = 0; i < a_.size(); ++i) {
      const Eigen::Vector3d p = x.R * a_[i] + x.t, r = p - b_[i];
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = -SkewOf(p - x.t);  // d(exp(w) R a)/dw at w = 0
      J.rightCols<3>().setIdentity();
      eq->A += J.transpose() * J;
      eq->g += J.transpose() * r;
      c += r.squaredNorm();
    }
    return c;
  }
  double Evaluate(const Rigid& x) override {
    double c = 0;
    for (size_t i = 0; i < a_.size(); ++i) c += (x.R * a_[i] + x.t - b_[i]).squaredNorm();
    return c;
  }
  bool Plus(const Rigid& x, const Vector& delta, Rigid* out) override {
    out->R = ExpSO3(delta.head<3>()) * x.R;
    out->t = x.t + delta.tail<3>();
    return true;
  }

 private:
  static Eigen::Matrix3d SkewOf(const Eigen::Vector3d& v) {
    Eigen::Matrix3d s;
    s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return s;
  }
  std::vector<Eigen::Vector3d> a_, b_;
};

TEST(LeastSquaresTest, RigidFitOnTheRotationManifold) {
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0.4, -0.9, 1.3));
  const Eigen::Vector3d t(0.1, -0.05, 0.4);
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 8; ++i) {
    a.emplace_back(0.05 * std::cos(i), 0.03 * std::sin(2.0 * i), 0.02 * i);
    b.push_back(R * a.back() + t);
  }
  RigidFit problem(a, b);
  Rigid x;
  LeastSquaresOptions o;
  o.function_tolerance = 1e-14;
  LeastSquaresSummary s;
  ASSERT_TRUE(MinimizeLeastSquares(o, &problem, &x, &s).ok());
  EXPECT_LT((x.R - R).norm(), 1e-6);
  EXPECT_LT((x.t - t).norm(), 1e-6);
  EXPECT_NEAR((x.R.transpose() * x.R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_TRUE(s.converged());
}

// min (x - 2)^2 over x <= 1.5 (Plus refuses points beyond), and a second parameter held
// by extra_diagonal: its step is g / (A + 1), so it moves only part of the way.
class Bounded : public LeastSquaresProblem<Eigen::Vector2d> {
 public:
  int NumTangent() const override { return 2; }
  double Linearize(const Eigen::Vector2d& x, NormalEquations* eq) override {
    eq->A = Eigen::Matrix2d::Identity();
    eq->g = Eigen::Vector2d(x[0] - 2, x[1] - 1);
    eq->extra_diagonal = Eigen::Vector2d(0, 1e6);
    return Evaluate(x);
  }
  double Evaluate(const Eigen::Vector2d& x) override {
    return (x[0] - 2) * (x[0] - 2) + (x[1] - 1) * (x[1] - 1);
  }
  bool Plus(const Eigen::Vector2d& x, const Eigen::VectorXd& d, Eigen::Vector2d* out) override {
    *out = x + d;
    ++plus_calls;
    return (*out)[0] <= 1.5;
  }
  int plus_calls = 0;
};

TEST(LeastSquaresTest, RejectedPlusAndFixedRegularization) {
  Bounded problem;
  Eigen::Vector2d x(0.0, 0.0);
  LeastSquaresOptions o;
  o.max_iterations = 30;
  LeastSquaresSummary s;
  ASSERT_TRUE(MinimizeLeastSquares(o, &problem, &x, &s).ok());
  EXPECT_LE(x[0], 1.5);
  EXPECT_GT(x[0], 1.3);  // approaches the bound
  EXPECT_LT(std::abs(x[1]), 1e-3);  // held near its start
  EXPECT_GT(problem.plus_calls, s.accepted_steps);
}

TEST(LeastSquaresTest, InvalidOptions) {
  auto invalid = [](auto change) {
    LeastSquaresOptions o;
    change(&o);
    std::string error;
    const bool ok = o.IsValid(&error);
    EXPECT_FALSE(error.empty() && !ok);
    Rosenbrock problem;
    Eigen::Vector2d x(0, 0);
    LeastSquaresSummary s;
    const Status status = MinimizeLeastSquares(o, &problem, &x, &s);
    EXPECT_EQ(status.ok(), ok);
    return !ok;
  };
  std::string error;
  EXPECT_TRUE(LeastSquaresOptions().IsValid(&error)) << error;
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->max_iterations = -1; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->max_attempts = 0; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->initial_damping = -1; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->damping_increase = 0.5; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->damping_decrease = 2; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->damping_decrease_divisor = 0; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->min_damping = 1, o->max_damping = 0.5; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->diagonal_floor = std::nan(""); }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->function_tolerance = -1; }));
  EXPECT_TRUE(invalid([](LeastSquaresOptions* o) { o->parameter_tolerance = -1; }));
  EXPECT_FALSE(invalid([](LeastSquaresOptions* o) {
    o->damping_decrease = 1, o->damping_decrease_divisor = 3;
  }));
}

}  // namespace
}  // namespace gausshand
