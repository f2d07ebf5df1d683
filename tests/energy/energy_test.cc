#include "gausshand/energy/energy.h"

#include <gtest/gtest.h>

#include "support/options_test_util.h"
#include "tracker/scene_test_util.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

using Scene = testing::RenderedScene;

// Near enough to the truth for every term to be active.
Dofs Perturbed(const Dofs& d) {
  return testing::PerturbedPose(d, Eigen::Vector3d(0.006, -0.004, 0.01),
                                Eigen::Vector3d(0.05, -0.04, 0.08), 0.12);
}

EnergyOptions Only(const std::string& term) {
  EnergyOptions o;
  if (term == "all") return o;
  o.similarity_weight = term == "similarity" ? 1.0 : 0.0;
  o.coverage_weight = term == "coverage" ? 1.0 : 0.0;
  o.limit_weight = term == "limits" ? 1.0 : 0.0;
  o.collision_weight = term == "collision" ? 1.0 : 0.0;
  o.smoothness_weight = term == "smoothness" ? 1.0 : 0.0;
  o.empty_space_weight = term == "empty" ? 1.0 : 0.0;
  o.coupling_weight = term == "coupling" ? 1.0 : 0.0;
  return o;
}

// The analytic gradient at `at` against central differences; E_smo against the true pose
// when `with_prediction`, else off.
void CheckGradient(bool iso, const std::string& term, Dofs at, bool with_prediction = true) {
  Scene s = testing::MakeCheckedScene(iso);
  Energy energy(s.model, Only(term));
  testing::SetSceneFrame(s, &energy);
  const Dofs* prediction = with_prediction ? &s.truth : nullptr;
  Dofs g;
  EnergyTerms terms;
  const double e = energy.Evaluate(at, prediction, &g, &terms);
  EXPECT_NE(e, 0.0) << term << " is inactive at the test pose";
  const double h = 1e-6;
  double scale = g.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0) << term;
  for (int k = 0; k < kNumDofs; ++k) {
    Dofs step = Dofs::Zero();
    step[k] = h;
    const double ep = energy.Evaluate(ApplyStep(at, step), prediction, nullptr, nullptr);
    const double em = energy.Evaluate(ApplyStep(at, -step), prediction, nullptr, nullptr);
    const double fd = (ep - em) / (2 * h);
    EXPECT_NEAR(g[k], fd, 2e-4 * scale + 1e-3 * std::abs(fd)) << term << " dof " << DofNames()[k];
  }
}

// The gradient cases at the perturbed true pose, one DOF moved further where the term needs
// it to be active.
struct GradientCase {
  const char* name;
  bool iso;
  const char* term;
  int moved_dof;  // -1: none
  double move;
};

void PrintTo(const GradientCase& c, std::ostream* os) { *os << c.name; }

class EnergyGradient : public ::testing::TestWithParam<GradientCase> {};

TEST_P(EnergyGradient, MatchesCentralDifferences) {
  const GradientCase& c = GetParam();
  Scene s = testing::MakeCheckedScene(c.iso);
  Dofs at = Perturbed(s.truth);
  if (c.moved_dof >= 0) at[c.moved_dof] += c.move;
  CheckGradient(c.iso, c.term, at);
}

INSTANTIATE_TEST_SUITE_P(
    Energy, EnergyGradient,
    ::testing::Values(GradientCase{"SimilaritySog", true, "similarity", -1, 0.0},
                      GradientCase{"SimilaritySag", false, "similarity", -1, 0.0},
                      // Partly in front of the observed surface.
                      GradientCase{"CoverageSog", true, "coverage", 2, -0.02},
                      GradientCase{"CoverageSag", false, "coverage", 2, -0.02},
                      // The model pushed partly off the silhouette.
                      GradientCase{"EmptySpaceSog", true, "empty", 0, 0.03},
                      GradientCase{"EmptySpaceSag", false, "empty", 0, 0.03},
                      GradientCase{"Coupling", true, "coupling", -1, 0.0},
                      GradientCase{"Smoothness", true, "smoothness", -1, 0.0},
                      GradientCase{"Total", true, "all", -1, 0.0}),
    [](const ::testing::TestParamInfo<GradientCase>& info) {
      return std::string(info.param.name);
    });

TEST(Energy, CollisionGradient) {
  Scene s = testing::MakeCheckedScene(true);
  Dofs at = s.truth;
  at[11] = -0.35;  // index and middle abducted into each other
  at[15] = 0.35;
  CheckGradient(true, "collision", at);
  CheckGradient(false, "collision", at);
}
// E_col uses each Gaussian's extent along the line joining the means, sqrt(u^T S u): the
// elongated finger Gaussians of a flat hand do not collide across fingers, but turning the
// index's proximal Gaussian sideways (long axis towards the middle finger) makes them.
TEST(Energy, AnisotropicCollisionUsesExtentTowardsTheOther) {
  Scene s = testing::MakeCheckedScene(false);
  Dofs flat = s.truth;
  for (int k = 6; k < kNumDofs; ++k) flat[k] = 0.0;
  EnergyTerms terms;
  Energy along(s.model, Only("collision"));
  testing::SetSceneFrame(s, &along);
  along.Evaluate(flat, nullptr, nullptr, &terms);
  EXPECT_EQ(terms.collision, 0.0);

  HandModel sideways = s.model;
  constexpr int kIndexProximal = 5;
  for (ModelGaussian& g : sideways.gaussians)
    if (g.bone == kIndexProximal)
      g.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  Energy across(sideways, Only("collision"));
  testing::SetSceneFrame(s, &across);
  across.Evaluate(flat, nullptr, nullptr, &terms);
  EXPECT_GT(terms.collision, 0.01);
}
TEST(Energy, LimitGradient) {
  Scene s = testing::MakeCheckedScene(true);
  Dofs at = s.truth;
  at[12] = -0.3;  // index PIP hyperextended
  at[22] = 2.0;   // little MCP over-flexed
  CheckGradient(true, "limits", at);
}
TEST(Energy, TotalGradientWithoutPrediction) {
  for (bool iso : {true, false}) {
    Scene s = testing::MakeCheckedScene(iso);
    CheckGradient(iso, "all", Perturbed(s.truth), /*with_prediction=*/false);
  }
}

// The prediction is an argument: null switches E_smo off, another prediction moves the
// energy and its gradient by exactly the term's, and the frame's data are untouched.
TEST(Energy, PredictionArgument) {
  Scene s = testing::MakeCheckedScene(true);
  Energy energy(s.model, EnergyOptions());
  testing::SetSceneFrame(s, &energy);
  const Dofs at = Perturbed(s.truth);
  Dofs g_none, g_truth, g_zero;
  EnergyTerms t_none, t_truth, t_zero;
  const double e_none = energy.Evaluate(at, nullptr, &g_none, &t_none);
  const double e_truth = energy.Evaluate(at, &s.truth, &g_truth, &t_truth);
  const Dofs origin = Dofs::Zero();
  const double e_zero = energy.Evaluate(at, &origin, &g_zero, &t_zero);
  EXPECT_EQ(t_none.smoothness, 0.0);
  EXPECT_GT(t_truth.smoothness, 0.0);
  EXPECT_GT(t_zero.smoothness, t_truth.smoothness);  // the origin is further from `at`
  EXPECT_EQ(t_none.similarity, t_truth.similarity);
  EXPECT_EQ(t_none.coverage, t_zero.coverage);
  const double w = EnergyOptions().smoothness_weight;
  EXPECT_NEAR(e_none - e_truth, w * t_truth.smoothness, 1e-12);
  EXPECT_NEAR(e_none - e_zero, w * t_zero.smoothness, 1e-12);
  EXPECT_GT((g_truth - g_none).norm(), 0.0);
  // Evaluating without a prediction again gives the first result exactly (no state kept).
  Dofs g_again;
  EXPECT_EQ(energy.Evaluate(at, nullptr, &g_again, nullptr), e_none);
  EXPECT_EQ(g_again, g_none);
}
TEST(Energy, SmoothnessIsOffWithoutPrediction) {
  Scene s = testing::MakeCheckedScene(true);
  Energy energy(s.model, Only("smoothness"));
  testing::SetSceneFrame(s, &energy);
  Dofs g;
  EXPECT_EQ(energy.Evaluate(Perturbed(s.truth), nullptr, &g, nullptr), 0.0);
  EXPECT_EQ(g, Dofs::Zero());
}

TEST(Energy, TruthScoresHigherThanPerturbed) {
  for (bool iso : {true, false}) {
    Scene s = testing::MakeCheckedScene(iso);
    Energy energy(s.model, EnergyOptions());
    testing::SetSceneFrame(s, &energy);
    EnergyTerms t_true, t_pert;
    const double e_true = energy.Evaluate(s.truth, nullptr, nullptr, &t_true);
    const double e_pert = energy.Evaluate(Perturbed(s.truth), nullptr, nullptr, &t_pert);
    EXPECT_GT(e_true, e_pert) << (iso ? "sog" : "sag");
    EXPECT_GT(t_true.similarity, 0.4);
    EXPECT_LT(t_true.similarity, 1.0 + 1e-12);
    EXPECT_LT(t_true.empty_space, t_pert.empty_space + 1e-12);
  }
}

TEST(Energy, OverlapMatchesDesignFormulaForOnePair) {
  // One model Gaussian straight in front of one image Gaussian of the same depth.
  HandModel m = testing::MakeTestSogModel();
  m.gaussians.resize(1);
  m.gaussians[0].bone = 0;
  m.gaussians[0].offset.setZero();
  m.gaussians[0].sigma = 0.01;
  Camera c;
  Dofs d = Dofs::Zero();
  d[2] = 0.5;
  ImageGaussians img;
  ImageGaussian q;
  q.mean_px = Eigen::Vector2d(c.cx + 3.0, c.cy - 2.0);
  q.sigma_px = 2.0;
  q.depth_m = 0.5 - 0.01;
  img.gaussians.push_back(q);
  img.self_overlap = M_PI * 4.0;
  HandSegmentation seg;  // not found: E_emp constant
  EnergyOptions o = Only("similarity");
  o.soft_clamp = false;
  Energy energy(m, o);
  energy.SetFrame(c, img, seg);
  EnergyTerms t;
  energy.Evaluate(d, nullptr, nullptr, &t);
  const double si = std::sqrt(c.fx * c.fy) * 0.01 / 0.5, sj = 2.0;
  const double vi = si * si, vj = sj * sj;
  const double D = 2 * M_PI * vi * vj / (vi + vj) * std::exp(-13.0 / (2 * (vi + vj)));
  EXPECT_NEAR(t.similarity, std::min(D, M_PI * vj) / (M_PI * vj), 1e-12);
}

TEST(Energy, SilhouetteDistanceIsEuclidean) {
  Scene s = testing::MakeCheckedScene(true);
  Energy energy(s.model, EnergyOptions());
  testing::SetSceneFrame(s, &energy);
  // Brute force at a few pixels.
  for (int y = s.segmentation.y_begin - 10; y < s.segmentation.y_end + 10; y += 7) {
    for (int x = s.segmentation.x_begin - 10; x < s.segmentation.x_end + 10; x += 11) {
      double best = 1e9;
      for (int v = 0; v < s.camera.height; ++v)
        for (int u = 0; u < s.camera.width; ++u)
          if (s.segmentation.mask.at(u, v)) best = std::min(best, std::hypot(u - x, v - y));
      EXPECT_NEAR(energy.SilhouetteDistance(x, y, nullptr), best, 1e-4);
    }
  }
}

TEST(Energy, OptionsValidation) {
  ExpectInvalidField(
      EnergyOptions(), [](EnergyOptions& o) { o.depth_radius_m = 0; }, "depth_radius_m");
}

}  // namespace
}  // namespace gausshand
