// Our per-frame solver (optimizer/optimizer.h) against Ceres on the same energy: both
// maximize E (energy/energy.h) from the previous frame's pose on the same frames; Ceres
// minimizes -E with its line-search L-BFGS (GradientProblemSolver) on the 26 DOFs (the
// rotation vector's gradient is the left-increment gradient times the left Jacobian of
// SO(3)). Prints final energy, fingertip error and time per frame for both, and the ratios;
// then runs the Google benchmarks of the two.
//   build/tests/benchmarks/bench_solver_vs_ceres
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <chrono>
#include <cstdio>

#include "bench_check.h"
#include "bench_scene.h"
#include "gausshand/core/rotation.h"

namespace gausshand {
namespace {

// Left Jacobian of SO(3): exp(delta) exp(r) = exp(r + J_l(r)^-1 delta) to first order.
Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  const Eigen::Matrix3d K = Skew(r);
  if (theta < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * K;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(theta)) / (theta * theta) * K +
         (theta - std::sin(theta)) / (theta * theta * theta) * K * K;
}

class NegativeEnergy : public ceres::FirstOrderFunction {
 public:
  // E_smo against `prediction` (null: none), which must outlive the function.
  NegativeEnergy(Energy* energy, const Dofs* prediction) : energy_(energy), prediction_(prediction) {}
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const Dofs x = Eigen::Map<const Dofs>(parameters);
    Dofs g;
    *cost = -energy_->Evaluate(x, prediction_, gradient ? &g : nullptr, nullptr);
    if (gradient) {
      g.segment<3>(3) = LeftJacobian(x.segment<3>(3)).transpose() * g.segment<3>(3);
      Eigen::Map<Dofs> out(gradient);
      out = -g;
    }
    return true;
  }
  int NumParameters() const override { return kNumDofs; }

 private:
  Energy* energy_;
  const Dofs* prediction_;
};

struct Frames {
  bench::BenchSequence seq;
  std::vector<HandSegmentation> seg;
  std::vector<ImageGaussians> img;
};

const Frames& GetFrames() {
  static const Frames f = [] {
    Frames out;
    out.seq = bench::MakeBenchSequence("hand_sog.json", 30);
    out.seg.resize(out.seq.frames.size());
    out.img.resize(out.seq.frames.size());
    for (size_t i = 0; i < out.seq.frames.size(); ++i) {
      bench::RequireOk(SegmentHand(out.seq.frames[i].depth, out.seq.frames[i].depth_camera,
                                   testing::NearestBlobOptions(), nullptr, &out.seg[i]));
      DecomposeDepth(out.seq.frames[i].depth, out.seg[i], QuadtreeOptions(), &out.img[i]);
    }
    return out;
  }();
  return f;
}

double TipErrorMm(const Skeleton& sk, const Dofs& a, const Dofs& b) {
  PoseKinematics ka, kb;
  sk.Compute(a, &ka);
  sk.Compute(b, &kb);
  double e = 0;
  for (int f = 0; f < kNumFingers; ++f) e += (sk.Fingertip(ka, f) - sk.Fingertip(kb, f)).norm();
  return 1000.0 * e / kNumFingers;
}

struct SolveResult {
  Dofs dofs;
  double energy = 0;
  int evaluations = 0;
};

// Frame i (>= 1) from the previous frame's true pose, with E_smo against it.
SolveResult SolveOurs(Energy* energy, int i) {
  const Frames& f = GetFrames();
  energy->SetFrame(f.seq.frames[i].depth_camera, f.img[i], f.seg[i]);
  const OptimizationSummary s = MaximizeEnergy(OptimizerOptions(), f.seq.truth[i - 1], &f.seq.truth[i - 1], energy);
  return {s.dofs, s.energy, s.evaluations};
}

SolveResult SolveCeres(Energy* energy, int i, int max_iterations) {
  const Frames& f = GetFrames();
  energy->SetFrame(f.seq.frames[i].depth_camera, f.img[i], f.seg[i]);
  const Dofs* prediction = &f.seq.truth[i - 1];
  Dofs x = f.seq.truth[i - 1];
  ceres::GradientProblem problem(new NegativeEnergy(energy, prediction));
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-10;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, x.data(), &summary);
  return {x, energy->Evaluate(x, prediction, nullptr, nullptr),
          summary.num_cost_evaluations + summary.num_gradient_evaluations};
}

void PrintComparison() {
  const Frames& f = GetFrames();
  Energy energy(f.seq.model, EnergyOptions());
  const Skeleton sk(f.seq.model.skeleton);
  const int n = static_cast<int>(f.seq.frames.size());
  const int reps = 3;
  struct Row {
    const char* name;
    double energy = 0, err = 0, ms = 0, evals = 0;
  };
  Row ours{"gausshand (default budget)"}, ceres_conv{"ceres L-BFGS (converged, <= 200 it)"},
      ceres_budget{"ceres L-BFGS (<= 40 iterations)"};
  for (int i = 1; i < n; ++i) {
    for (Row* row : {&ours, &ceres_conv, &ceres_budget}) {
      SolveResult r;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) {
        if (row == &ours) r = SolveOurs(&energy, i);
        else r = SolveCeres(&energy, i, row == &ceres_conv ? 200 : 40);
      }
      row->ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / reps;
      row->energy += r.energy;
      row->err += TipErrorMm(sk, r.dofs, f.seq.truth[i]);
      row->evals += r.evaluations;
    }
  }
  std::printf("%d frames (320x240, %s, %zu Gaussians), start = previous frame's pose\n", n - 1,
              f.seq.model.name.c_str(), f.seq.model.gaussians.size());
  std::printf("%-38s %12s %14s %10s %12s\n", "solver", "mean energy", "tip error mm", "ms/frame", "evaluations");
  for (const Row* row : {&ours, &ceres_conv, &ceres_budget})
    std::printf("%-38s %12.5f %14.2f %10.3f %12.1f\n", row->name, row->energy / (n - 1), row->err / (n - 1),
                row->ms / (n - 1), row->evals / (n - 1));
  std::printf("ratio ours/ceres(converged): energy %.4f, time %.3f\n", ours.energy / ceres_conv.energy,
              ours.ms / ceres_conv.ms);
  std::printf("ratio ours/ceres(40 it):     energy %.4f, time %.3f\n", ours.energy / ceres_budget.energy,
              ours.ms / ceres_budget.ms);
}

void BM_OurSolver(benchmark::State& state) {
  const Frames& f = GetFrames();
  Energy energy(f.seq.model, EnergyOptions());
  int i = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolveOurs(&energy, i));
    i = i + 1 < static_cast<int>(f.seq.frames.size()) ? i + 1 : 1;
  }
}
BENCHMARK(BM_OurSolver)->Unit(benchmark::kMillisecond);

void BM_CeresLbfgs(benchmark::State& state) {
  const Frames& f = GetFrames();
  Energy energy(f.seq.model, EnergyOptions());
  int i = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolveCeres(&energy, i, static_cast<int>(state.range(0))));
    i = i + 1 < static_cast<int>(f.seq.frames.size()) ? i + 1 : 1;
  }
}
BENCHMARK(BM_CeresLbfgs)->Arg(40)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gausshand

int main(int argc, char** argv) {
  gausshand::PrintComparison();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
