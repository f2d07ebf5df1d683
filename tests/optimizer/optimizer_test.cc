#include "gausshand/optimizer/optimizer.h"

#include <gtest/gtest.h>

#include "support/options_test_util.h"
#include "tracker/scene_test_util.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

using Scene = testing::RenderedScene;

double MeanTipErrorM(const HandModel& model, const Dofs& a, const Dofs& b) {
  const Skeleton sk(model.skeleton);
  PoseKinematics ka, kb;
  sk.Compute(a, &ka);
  sk.Compute(b, &kb);
  double e = 0;
  for (int f = 0; f < kNumFingers; ++f) e += (sk.Fingertip(ka, f) - sk.Fingertip(kb, f)).norm();
  return e / kNumFingers;
}

// Fingertips about 2 cm off the truth: a pose for the optimizer to recover from.
Dofs Perturbed(const Dofs& d) {
  return testing::PerturbedPose(d, Eigen::Vector3d(0.01, -0.008, 0.012),
                                Eigen::Vector3d(0.06, -0.05, 0.1), 0.15);
}

void CheckRecovers(bool iso) {
  Scene s = testing::MakeCheckedScene(iso);
  Energy energy(s.model, EnergyOptions());
  testing::SetSceneFrame(s, &energy);
  const Dofs start = Perturbed(s.truth);
  OptimizerOptions o;
  o.max_evaluations = 200;
  const OptimizationSummary r = MaximizeEnergy(o, start, nullptr, &energy);
  const double before = MeanTipErrorM(s.model, start, s.truth);
  const double after = MeanTipErrorM(s.model, r.dofs, s.truth);
  EXPECT_GT(r.energy, r.initial_energy);
  EXPECT_LE(r.evaluations, o.max_evaluations);
  EXPECT_GT(before, 0.02);
  // The SAG test model's energy optimum sits a few mm off its ray-cast ellipsoids.
  EXPECT_LT(after, iso ? 0.005 : 0.011) << (iso ? "sog" : "sag") << " before " << before;
}

TEST(Optimizer, RecoversPerturbedPoseSog) { CheckRecovers(true); }
TEST(Optimizer, RecoversPerturbedPoseSag) { CheckRecovers(false); }

TEST(Optimizer, DeterministicAndBudgeted) {
  Scene s = testing::MakeCheckedScene(true);
  Energy energy(s.model, EnergyOptions());
  testing::SetSceneFrame(s, &energy);
  OptimizerOptions o;
  o.max_evaluations = 17;
  const OptimizationSummary a = MaximizeEnergy(o, Perturbed(s.truth), nullptr, &energy);
  const OptimizationSummary b = MaximizeEnergy(o, Perturbed(s.truth), nullptr, &energy);
  EXPECT_EQ(a.dofs, b.dofs);
  EXPECT_EQ(a.energy, b.energy);
  EXPECT_LE(a.evaluations, 17);
}

TEST(Optimizer, LateFusionKeepsTheBest) {
  Scene s = testing::MakeCheckedScene(true);
  Energy energy(s.model, EnergyOptions());
  testing::SetSceneFrame(s, &energy);
  Dofs far = s.truth;
  far[0] += 0.08;  // far off the hand
  std::vector<Hypothesis> hyps = {{far, "far"}, {Perturbed(s.truth), "near"}};
  OptimizerOptions o;
  o.max_evaluations = 30;
  const FusionSummary f = OptimizeHypotheses(o, hyps, nullptr, &energy);
  ASSERT_EQ(f.results.size(), 2u);
  EXPECT_EQ(f.best, 1);
  EXPECT_GE(f.results[1].energy, f.results[0].energy);
}

TEST(Optimizer, OptionsValidation) {
  ExpectInvalidField(
      OptimizerOptions(), [](OptimizerOptions& o) { o.max_evaluations = 0; }, "max_evaluations");
}

}  // namespace
}  // namespace gausshand
