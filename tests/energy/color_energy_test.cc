#include "gausshand/energy/color_energy.h"

#include <gtest/gtest.h>

#include "gausshand/energy/energy.h"
#include "support/options_test_util.h"
#include "tracker/color_testing.h"
#include "tracker/scene_test_util.h"

namespace gausshand {
namespace {

using Scene = testing::RenderedScene;

// The depth frame of colour-only energies (SetFrame references it: it must outlive them).
const ImageGaussians kNoImage;
const HandSegmentation kNoHand;

Dofs Perturbed(const Dofs& d) {
  return testing::PerturbedPose(d, Eigen::Vector3d(0.006, -0.004, 0.01), Eigen::Vector3d(0.05, -0.04, 0.08), 0.12);
}

// Only the colour term (weight 1), or (`with_depth`) the default depth energy plus it.
EnergyOptions ColorOnly(bool with_depth = false) {
  EnergyOptions o;
  if (!with_depth) {
    o.similarity_weight = o.coverage_weight = o.limit_weight = o.collision_weight = 0.0;
    o.smoothness_weight = o.empty_space_weight = o.coupling_weight = 0.0;
  }
  o.color.weight = 1.0;
  return o;
}

// The analytic gradient at `at` against central differences of the energy (rotation DOFs
// through ApplyStep's left increment, as the optimizer steps).
void CheckGradient(Energy* energy, const Dofs& at, const Dofs* prediction, const std::string& what) {
  Dofs g;
  EnergyTerms terms;
  const double e = energy->Evaluate(at, prediction, &g, &terms);
  EXPECT_NE(e, 0.0) << what << " is inactive at the test pose";
  EXPECT_GT(terms.color_pairs, 0) << what;
  const double h = 1e-6;
  const double scale = g.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0) << what;
  for (int k = 0; k < kNumDofs; ++k) {
    Dofs step = Dofs::Zero();
    step[k] = h;
    const double ep = energy->Evaluate(ApplyStep(at, step), prediction, nullptr, nullptr);
    const double em = energy->Evaluate(ApplyStep(at, -step), prediction, nullptr, nullptr);
    const double fd = (ep - em) / (2 * h);
    EXPECT_NEAR(g[k], fd, 2e-4 * scale + 1e-3 * std::abs(fd)) << what << " dof " << DofNames()[k];
  }
}

struct ColorCase {
  const char* name;
  bool iso;
  bool occlusion;
  bool with_depth;
  int views;
  double coverage_weight;
};
void PrintTo(const ColorCase& c, std::ostream* os) { *os << c.name; }

class ColorGradient : public ::testing::TestWithParam<ColorCase> {};

// Every DOF in colour cameras rotated and translated with respect to the depth camera: the
// chain through the projection, MoveGaussian and the skeleton, and each term (similarity
// with and without occlusion, coverage alone), SAG and SoG.
TEST_P(ColorGradient, MatchesCentralDifferences) {
  const ColorCase& c = GetParam();
  Scene s = testing::MakeCheckedScene(c.iso);
  const testing::ColorViews views = testing::MakeColorViews(s.model, s.truth, s.camera, c.views);
  for (const ColorImageGaussians& img : views.images) ASSERT_GT(img.gaussians.size(), 10u);
  EnergyOptions o = ColorOnly(c.with_depth);
  o.color.occlusion = c.occlusion;
  o.color.coverage_weight = c.coverage_weight;
  // Pairs pruned at 3 sigmas leave a step of about 1 % of a pair's overlap in the energy,
  // which a central difference that happens to straddle it reads as a large slope (it did
  // here, in the translations, the DOFs that move the Gaussians furthest per step); at 6
  // sigmas the step is exp(-18) of it.
  o.prune_sigmas = 6.0;
  Energy energy(s.model, o);
  energy.SetFrame(s.camera, s.image, s.segmentation, views.EnergyViews(s.camera));
  Dofs at = Perturbed(s.truth);
  at[0] += 0.01;  // partly off the silhouettes: the coverage term is active
  CheckGradient(&energy, at, c.with_depth ? &s.truth : nullptr, c.name);
  if (c.occlusion) {  // the visibility factors are active at the test pose
    EnergyOptions no_occlusion = o;
    no_occlusion.color.occlusion = false;
    Energy plain(s.model, no_occlusion);
    plain.SetFrame(s.camera, s.image, s.segmentation, views.EnergyViews(s.camera));
    EXPECT_GT(std::abs(plain.Evaluate(at, nullptr, nullptr, nullptr) - energy.Evaluate(at, nullptr, nullptr, nullptr)),
              1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(
    ColorEnergy, ColorGradient,
    ::testing::Values(ColorCase{"SimilaritySag", false, false, false, 3, 0.0},
                      ColorCase{"SimilaritySog", true, false, false, 3, 0.0},
                      ColorCase{"OcclusionSag", false, true, false, 3, 0.0},
                      ColorCase{"OcclusionSog", true, true, false, 3, 0.0},
                      ColorCase{"CoverageSag", false, false, false, 2, 1.0},
                      ColorCase{"CoverageSog", true, false, false, 2, 1.0},
                      ColorCase{"AllFiveViewsSag", false, true, false, 5, 0.5},
                      ColorCase{"DepthAndColorSag", false, true, true, 3, 0.5},
                      ColorCase{"DepthAndColorSog", true, true, true, 3, 0.5}),
    [](const ::testing::TestParamInfo<ColorCase>& info) { return std::string(info.param.name); });

// With the default options (weight 0) colour views change nothing: the depth-only energy
// and gradient, bit for bit.
TEST(ColorEnergy, OffByDefault) {
  Scene s = testing::MakeCheckedScene(false);
  const testing::ColorViews views = testing::MakeColorViews(s.model, s.truth, s.camera, 3);
  Energy plain(s.model, EnergyOptions()), with_views(s.model, EnergyOptions());
  plain.SetFrame(s.camera, s.image, s.segmentation);
  with_views.SetFrame(s.camera, s.image, s.segmentation, views.EnergyViews(s.camera));
  const Dofs at = Perturbed(s.truth);
  Dofs ga, gb;
  EnergyTerms ta, tb;
  EXPECT_EQ(plain.Evaluate(at, &s.truth, &ga, &ta), with_views.Evaluate(at, &s.truth, &gb, &tb));
  EXPECT_EQ(ga, gb);
  EXPECT_EQ(tb.color, 0.0);
  EXPECT_EQ(tb.color_views, 0);
  EXPECT_EQ(with_views.color_views().size(), 3u);
}

// The colour term alone prefers the true pose, and each view's terms are in [0, 1].
TEST(ColorEnergy, TruthScoresHigherThanPerturbed) {
  for (bool iso : {true, false}) {
    Scene s = testing::MakeCheckedScene(iso);
    const testing::ColorViews views = testing::MakeColorViews(s.model, s.truth, s.camera, 5);
    Energy energy(s.model, ColorOnly());
    energy.SetFrame(s.camera, kNoImage, kNoHand, views.EnergyViews(s.camera));
    EnergyTerms t_true, t_pert;
    const double e_true = energy.Evaluate(s.truth, nullptr, nullptr, &t_true);
    const double e_pert = energy.Evaluate(Perturbed(s.truth), nullptr, nullptr, &t_pert);
    EXPECT_GT(e_true, e_pert) << (iso ? "sog" : "sag");
    EXPECT_EQ(t_true.color_views, 5);
    EXPECT_GT(t_true.color_similarity, 0.5);
    EXPECT_LE(t_true.color_similarity, 1.0 + 1e-12);
    EXPECT_GT(t_true.color_coverage, 0.5);
    EXPECT_LE(t_true.color_coverage, 1.0 + 1e-12);
    EXPECT_GT(t_true.color_coverage, t_pert.color_coverage);
  }
}

// A model colour far from the image's (beyond r_c) explains nothing; the view's skin colour
// (EstimateSkinColor) given as every model Gaussian's colour explains it again.
TEST(ColorEnergy, ColourWeightAndSkinColour) {
  Scene s = testing::MakeCheckedScene(false);
  const Eigen::Vector3d skin(0.3, 0.5, 0.8);  // not the model's colour
  const testing::ColorViews views = testing::MakeColorViews(s.model, s.truth, s.camera, 2, skin);
  Energy energy(s.model, ColorOnly());
  EnergyTerms t;
  energy.SetFrame(s.camera, kNoImage, kNoHand, views.EnergyViews(s.camera));
  energy.Evaluate(s.truth, nullptr, nullptr, &t);
  EXPECT_EQ(t.color_pairs, 0);
  EXPECT_EQ(t.color_similarity, 0.0);

  std::vector<ColorEnergyView> coloured = views.EnergyViews(s.camera);
  for (ColorEnergyView& v : coloured) {
    Eigen::Vector3d c;
    ASSERT_TRUE(EstimateSkinColor(*v.image, 0.5, &c));
    EXPECT_LT((c - skin).norm(), 0.06);
    v.model_colors.assign(s.model.gaussians.size(), c);
  }
  energy.SetFrame(s.camera, kNoImage, kNoHand, coloured);
  energy.Evaluate(s.truth, nullptr, nullptr, &t);
  EXPECT_GT(t.color_similarity, 0.5);
  Eigen::Vector3d none;
  EXPECT_FALSE(EstimateSkinColor(ColorImageGaussians(), 0.5, &none));
}

// Occlusion: a model Gaussian straight behind another (along the only view) does not claim
// the image Gaussian the front one explains; without occlusion handling it does.
TEST(ColorEnergy, HiddenGaussianDoesNotClaimTheImage) {
  HandModel m = testing::EmptyTestModel("two", GaussianKind::kIsotropic);
  for (int bone : {0, 5}) {  // different bones: the wrist and the index proximal
    ModelGaussian g;
    g.bone = bone;
    g.sigma = 0.01;
    m.gaussians.push_back(g);
  }
  const Skeleton sk(m.skeleton);
  PoseKinematics kin;
  Dofs d = Dofs::Zero();
  sk.Compute(d, &kin);
  // Move the pose so that the index proximal's origin is 3 cm straight behind the wrist
  // along the colour camera's axis (the identity camera, looking down +z).
  const Eigen::Vector3d offset = kin.world_from_bone[5].translation();
  d[3] = 0.0;
  Camera camera;
  camera.kind = CameraKind::kColor;
  // The rotation that maps the wrist-to-index direction onto +z.
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(offset.normalized(), Eigen::Vector3d::UnitZ());
  d.segment<3>(3) = LogSO3(q.toRotationMatrix());
  d.head<3>() = Eigen::Vector3d(0, 0, 0.4);
  sk.Compute(d, &kin);
  ASSERT_NEAR(kin.world_from_bone[5].translation().x(), 0.0, 1e-9);
  ColorImageGaussians img;
  ColorImageGaussian front;
  front.mean_px = camera.Project(Eigen::Vector3d(0, 0, 0.4));
  // Twice the front model Gaussian's size: it explains 0.4 of it, the one behind 0.29 more
  // when it is counted (no occlusion handling), 0.4 * 0.29 when it is 60 % hidden.
  front.sigma_px = 2.0 * std::sqrt(camera.fx * camera.fy) * 0.01 / 0.4;
  front.color = m.gaussians[0].color;
  front.skin = 1.0;
  img.gaussians.push_back(front);
  img.self_overlap = M_PI * front.sigma_px * front.sigma_px;
  ColorEnergyView view;
  view.camera = camera;
  view.image = &img;
  EnergyOptions o = ColorOnly();
  o.soft_clamp = false;  // the hard clamp: one image Gaussian explained at most once
  o.color.coverage_weight = 0.0;
  EnergyTerms with, without;
  Energy energy(m, o);
  energy.SetFrame(camera, kNoImage, kNoHand, {view});
  energy.Evaluate(d, nullptr, nullptr, &with);
  o.color.occlusion = false;
  energy.set_options(o);
  energy.Evaluate(d, nullptr, nullptr, &without);
  EXPECT_GT(without.color_similarity, with.color_similarity + 0.1);
  EXPECT_GT(with.color_similarity, 0.4);
}

TEST(ColorEnergy, OptionsValidation) {
  ExpectInvalidField(
      ColorEnergyOptions(), [](ColorEnergyOptions& o) { o.color_radius = 0; }, "color_radius");
  ExpectInvalidField(
      ColorEnergyOptions(), [](ColorEnergyOptions& o) { o.weight = -1; }, "weight");
  ExpectInvalidField(
      EnergyOptions(), [](EnergyOptions& o) { o.color.occlusion_depth_m = 0; }, "occlusion_depth_m");
  ExpectInvalidField(
      ColorEnergyOptions(), [](ColorEnergyOptions& o) { o.num_threads = 0; }, "num_threads");
}

// The views on several threads give the one-thread energy, terms and gradient bit for bit
// (each view into buffers of its own, summed in view order), with depth and without.
TEST(ColorEnergy, ThreadsGiveTheSameResultBitForBit) {
  Scene s = testing::MakeCheckedScene(false);
  const testing::ColorViews views = testing::MakeColorViews(s.model, s.truth, s.camera, 5);
  const Dofs at = Perturbed(s.truth);
  for (bool with_depth : {false, true}) {
    EnergyOptions o = ColorOnly(with_depth);
    Energy one(s.model, o);
    one.SetFrame(s.camera, s.image, s.segmentation, views.EnergyViews(s.camera));
    Dofs g1;
    EnergyTerms t1;
    const double e1 = one.Evaluate(at, &s.truth, &g1, &t1);
    ASSERT_GT(t1.color_pairs, 0);
    for (int threads : {2, 3, 8}) {
      o.color.num_threads = threads;
      Energy many(s.model, o);
      many.SetFrame(s.camera, s.image, s.segmentation, views.EnergyViews(s.camera));
      Dofs g;
      EnergyTerms t;
      for (int repeat = 0; repeat < 3; ++repeat) {  // buffers reused between evaluations
        EXPECT_EQ(many.Evaluate(at, &s.truth, &g, &t), e1) << threads;
        EXPECT_EQ(g, g1) << threads;
        EXPECT_EQ(t.color_similarity, t1.color_similarity);
        EXPECT_EQ(t.color_coverage, t1.color_coverage);
        EXPECT_EQ(t.color_pairs, t1.color_pairs);
      }
      EXPECT_EQ(many.Evaluate(at, nullptr, nullptr, nullptr), one.Evaluate(at, nullptr, nullptr, nullptr));
    }
  }
}

}  // namespace
}  // namespace gausshand
