#include "gausshand/fitting/model_fitting.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/sequence.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/synthesizer.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

HandModel DefaultModel() {
  HandModel model;
  const Status s = LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &model);
  GH_CHECK(s.ok(), s.message());
  return model;
}

TEST(HandShape, IdentityScaleAndLengths) {
  const HandModel base = DefaultModel();
  const HandModel same = ApplyHandShape(base, HandShape());
  for (int b = 0; b < kNumBones; ++b)
    EXPECT_NEAR(BoneLength(same.skeleton, b), BoneLength(base.skeleton, b), 1e-15);
  HandShape s;
  s.scale = 1.1;
  s.length_factors[4] = 1.2;  // LengthBone(4) = 5, the index proximal
  s.size_factors[SizeGroupOfBone(5)] = 0.9;
  const HandModel m = ApplyHandShape(base, s);
  for (int b = 1; b < kNumBones; ++b) {
    const double expect = BoneLength(base.skeleton, b) * 1.1 * (b == 5 ? 1.2 : 1.0);
    EXPECT_NEAR(BoneLength(m.skeleton, b), expect, 1e-12) << BoneNames()[b];
  }
  for (size_t i = 0; i < base.gaussians.size(); ++i) {
    const int b = base.gaussians[i].bone;
    const double f = 1.1 * (SizeGroupOfBone(b) == SizeGroupOfBone(5) ? 0.9 : 1.0);
    EXPECT_NEAR(m.gaussians[i].sigma, base.gaussians[i].sigma * f, 1e-12);
  }
  // Log vector round trip and validation.
  ASSERT_EQ(LengthBone(4), 5);
  const HandShape back = HandShape::FromLogVector(s.ToLogVector());
  EXPECT_NEAR(back.scale, 1.1, 1e-12);
  EXPECT_NEAR(back.length_factors[4], 1.2, 1e-12);
  HandShape bad;
  bad.scale = 5;
  EXPECT_FALSE(bad.IsValid(nullptr));
  FitOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.scale_candidates.clear();
  EXPECT_FALSE(o.IsValid(nullptr));
}

// Known answer for the finger factors: they multiply the phalanges of their finger only
// (not its metacarpal, not other fingers), on top of the scale and the per-bone factors;
// the Gaussians on a phalanx move with its length (offset along the bone scaled).
TEST(HandShape, FingerFactorsScalePhalangesOnly) {
  EXPECT_FALSE(IsPhalanxBone(0));
  EXPECT_FALSE(IsPhalanxBone(1));  // thumb metacarpal
  EXPECT_TRUE(IsPhalanxBone(2));
  EXPECT_TRUE(IsPhalanxBone(3));
  EXPECT_FALSE(IsPhalanxBone(4));  // index metacarpal
  EXPECT_TRUE(IsPhalanxBone(5));
  EXPECT_TRUE(IsPhalanxBone(19));
  const HandModel base = DefaultModel();
  HandShape s;
  s.scale = 0.9;
  s.finger_factors[1] = 1.2;  // index
  s.finger_factors[4] = 0.8;  // little
  s.length_factors[5] = 1.1;  // LengthBone(5) = 6, index intermediate
  const HandModel m = ApplyHandShape(base, s);
  for (int b = 1; b < kNumBones; ++b) {
    double expect = 0.9 * BoneLength(base.skeleton, b);
    if (b >= 5 && b <= 7) expect *= 1.2;
    if (b == 6) expect *= 1.1;
    if (b >= 17 && b <= 19) expect *= 0.8;
    EXPECT_NEAR(BoneLength(m.skeleton, b), expect, 1e-12) << BoneNames()[b];
  }
  EXPECT_NEAR(s.TotalLengthFactor(5), 1.32, 1e-12);
  EXPECT_NEAR(s.TotalLengthFactor(3), 1.0, 1e-12);  // index metacarpal
  // Log vector layout: scale, 5 finger factors, 19 lengths, 6 sizes.
  const Eigen::VectorXd v = s.ToLogVector();
  ASSERT_EQ(v.size(), kNumShapeParameters);
  EXPECT_NEAR(v[2], std::log(1.2), 1e-12);
  EXPECT_NEAR(v[1 + kNumFingers + 5], std::log(1.1), 1e-12);
  const HandShape back = HandShape::FromLogVector(v);
  EXPECT_NEAR(back.finger_factors[4], 0.8, 1e-12);
  HandShape bad;
  bad.finger_factors[2] = 2.0;
  bad.length_factors[9] = 2.0;  // middle distal: total 4 > 3
  EXPECT_FALSE(bad.IsValid(nullptr));
  // The Gaussians of the index proximal move out along it with the bone.
  for (size_t i = 0; i < base.gaussians.size(); ++i) {
    if (base.gaussians[i].bone != 5) continue;
    EXPECT_GT(m.gaussians[i].offset.norm(), 0.9 * base.gaussians[i].offset.norm() - 1e-12);
  }
}

// The shipped right-hand mesh: the synthesizer's hand and the skin of the fitting cost.
std::string ShippedMeshPath() {
  return DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
}

// `path` = ShippedMeshPath(); skips the test when there is no file there.
#define REQUIRE_SHIPPED_MESH(path)            \
  const std::string path = ShippedMeshPath(); \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no hand mesh at " << path

// Where the skin's fingertip lies beyond the distal Gaussians: on the shipped model and
// mesh, beyond their 1-sigma spheres (docs/model_fitting.md: 4.6-6.6 mm); unchanged when
// model and mesh are scaled together (a property of the shape, in sigmas); an error when
// the mesh is not the model's.
TEST(MeasureTipSurface, ShippedMeshScaleInvariantAndChecked) {
  REQUIRE_SHIPPED_MESH(path);
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(path, &mesh).ok());
  const HandModel model = DefaultModel();
  std::array<double, kNumFingers> k{};
  Status s = MeasureTipSurface(model, mesh, &k);
  ASSERT_TRUE(s.ok()) << s.message();
  for (int f = 0; f < kNumFingers; ++f) {
    EXPECT_GT(k[f], 1.3) << f;
    EXPECT_LT(k[f], 2.5) << f;
  }
  HandMesh big = mesh;
  for (auto& p : big.positions) p *= 1.2f;
  for (auto& t : big.rest_world_from_bone) t.translation() *= 1.2;
  for (auto& t : big.rest_fingertips) t *= 1.2;
  std::array<double, kNumFingers> kb{};
  s = MeasureTipSurface(ScaleModel(model, 1.2), big, &kb);
  ASSERT_TRUE(s.ok()) << s.message();
  for (int f = 0; f < kNumFingers; ++f) EXPECT_NEAR(kb[f], k[f], 1e-5) << f;
  EXPECT_FALSE(MeasureTipSurface(model, big, &kb).ok());  // joints 20 % away
  FitOptions o;
  o.tip_surface_sigmas[2] = -1;
  EXPECT_FALSE(o.IsValid(nullptr));
  o = FitOptions();
  o.fine_scale_factors = {0.1};
  EXPECT_FALSE(o.IsValid(nullptr));
}

// The palm surface for the fitting cost: the SAG model's Gaussians on the wrist and finger
// metacarpals; not from an isotropic model; only on palm bones.
TEST(PalmSurface, FromSagModelAndChecked) {
  HandModel sag;
  ASSERT_TRUE(LoadHandModel(testing_support::ModelsDir() + "/hand_sag.json", &sag).ok());
  std::vector<ModelGaussian> palm;
  Status s = PalmSurfaceFromModel(sag, &palm);
  ASSERT_TRUE(s.ok()) << s.message();
  int expected = 0;
  for (const ModelGaussian& g : sag.gaussians)
    if (g.bone == 0 || g.bone == 4 || g.bone == 8 || g.bone == 12 || g.bone == 16) ++expected;
  EXPECT_GT(expected, 0);
  EXPECT_EQ(static_cast<int>(palm.size()), expected);
  FitOptions o;
  o.palm_surface = palm;
  EXPECT_TRUE(o.IsValid(nullptr));
  EXPECT_FALSE(PalmSurfaceFromModel(DefaultModel(), &palm).ok());  // isotropic
  o.palm_surface.back().bone = 5;                                  // index proximal
  EXPECT_FALSE(o.IsValid(nullptr));
  o.palm_surface.back().bone = 4;
  o.palm_surface.back().axes.x() = 0;
  EXPECT_FALSE(o.IsValid(nullptr));
}

// Largest |fitted - true| bone length (metres) of the synthesizer's proportions.
double MaxBoneError(const HandModel& fitted, double hand_scale,
                    const std::array<double, kNumFingers>& finger_scales, std::string* worst) {
  const SkeletonDefinition truth =
      RetargetDefinition(DefaultRightHandDefinition(), hand_scale, finger_scales);
  double max_m = 0.0;
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int b = LengthBone(i);
    const double e = std::abs(BoneLength(fitted.skeleton, b) - BoneLength(truth, b));
    if (e > max_m) {
      max_m = e;
      *worst = BoneNames()[b];
    }
  }
  return max_m;
}

// A synthetic hand scaled by `hand_scale` (finger lengths as the mesh's).
HandSceneOptions ScaledHand(double hand_scale) {
  HandSceneOptions scene;
  scene.hand_scale = hand_scale;
  return scene;
}

// The altered fingers of the known-answer fits (index and middle longer, ring and little
// shorter).
HandSceneOptions AlteredFingers() {
  HandSceneOptions scene;
  scene.finger_scales = {1.0, 1.2, 1.15, 0.85, 0.8};
  return scene;
}

// The frames of a synthetic sequence and its ground truth.
struct SynthFit {
  std::vector<Frame> frames;
  std::vector<GroundTruthFrame> gt;
  const Dofs* first_pose() const { return &gt[0].hands[0].dofs; }  // the fit's start

  // FitHandModel on these frames from DefaultModel() and the first true pose.
  Status Fit(const FitOptions& options, FitSummary* summary) const {
    return FitHandModel(frames, DefaultModel(), first_pose(), options, summary);
  }
};

// Renders a flexex1 sequence of `frames` frames (seed 3: it starts with the open hand) of
// the hand `scene` with the shipped mesh into a temporary folder and reads every second
// frame (at most 16, as gausshand fit-model) and the ground truth. Depth is stored in units
// of `depth_unit_m` (gausshand synth's default is 0.1 mm; sensors often give 1 mm).
// Returns false (with a test failure) when something fails; removes the folder.
bool SynthFitFrames(const std::string& tag, const HandSceneOptions& scene, int frames,
                    double depth_unit_m, SynthFit* fit) {
  std::vector<Frame>* out = &fit->frames;
  std::vector<GroundTruthFrame>* gt = &fit->gt;
  const std::string folder = (std::filesystem::temp_directory_path() /
                              ("gausshand_fit_" + tag + "_" + std::to_string(::getpid())))
                                 .string();
  SynthOptions so;
  so.out_folder = folder;
  so.mesh_path = ShippedMeshPath();
  so.motion = "flexex1";
  so.frames = frames;
  so.seed = 3;
  so.scene = scene;
  so.write_labels = false;
  so.depth_camera.depth_unit_m = depth_unit_m;
  SynthSummary ss;
  const Status s = SynthesizeSequence(so, nullptr, &ss);
  EXPECT_TRUE(s.ok()) << s.message();
  SequenceReader reader;
  bool ok = s.ok() && reader.Open(folder).ok();
  for (int i = 0; ok && i < reader.frame_count() && out->size() < 16; i += 2) {
    Frame f;
    ok = reader.ReadFrame(i, &f).ok();
    out->push_back(f);
  }
  ok = ok && reader.ReadGroundTruth(gt).ok() && !gt->empty() && !(*gt)[0].hands.empty() &&
       (*gt)[0].hands[0].has_dofs;
  EXPECT_TRUE(ok) << "reading " << folder;
  std::filesystem::remove_all(folder);
  return ok;
}

// Known answer: a 0.85-scaled synthetic hand (gausshand synth, the WebXR mesh); every bone
// length fitted with the cost on the skin within 3 mm of the synthesizer's skeleton.
TEST(FitHandModel, RecoversHandScale) {
  REQUIRE_SHIPPED_MESH(mesh);
  const HandSceneOptions scene = ScaledHand(0.85);
  SynthFit data;
  ASSERT_TRUE(SynthFitFrames("scale", scene, 24, 0.0001, &data));
  // The cost on the skin (gausshand fit-model's default).
  FitOptions options;
  options.iterations = 4;
  ASSERT_TRUE(LoadHandMesh(mesh, &options.surface_mesh).ok());
  options.tip_weight = 0.0;
  FitSummary summary;
  const Status fit = data.Fit(options, &summary);
  ASSERT_TRUE(fit.ok()) << fit.message();
  // Scale and finger factors trade off a little (the palm length is seen only through the
  // knuckles), so the criterion is the issue's: every bone length within 3 mm.
  EXPECT_NEAR(summary.shape.scale, 0.85, 0.06);
  std::string worst;
  EXPECT_LT(MaxBoneError(summary.model, 0.85, {1, 1, 1, 1, 1}, &worst), 0.003) << worst;
  // Every accepted step lowers the cost measured with its iteration's fingertip targets
  // (across iterations the targets change, so the objectives need not fall).
  ASSERT_FALSE(summary.iterations.empty());
  int improved = 0;
  for (const FitIteration& it : summary.iterations) {
    EXPECT_LE(it.objective, it.start_objective + 1e-15);
    if (it.step > 0 && it.objective < it.start_objective) ++improved;
  }
  EXPECT_GT(improved, 0);
  ASSERT_EQ(summary.search_costs.size(), options.scale_candidates.size());
  // The cost on the Gaussians with the search options off by default: the SAG palm in the
  // cost, pooled starts and the interpolated scale. The fit still finds the hand's scale, the
  // search compares every candidate, and the fitted model is the initial (SoG) model with the
  // shape: the palm surface is only the cost's.
  HandModel sag;
  ASSERT_TRUE(LoadHandModel(testing_support::ModelsDir() + "/hand_sag.json", &sag).ok());
  ASSERT_TRUE(PalmSurfaceFromModel(sag, &options.palm_surface).ok());
  options.surface_mesh = HandMesh();
  options.tip_weight = 1.0;
  options.search_pooled_starts = true;
  options.search_interpolate = true;
  options.iterations = 2;
  FitSummary with_palm;
  const Status fit2 = data.Fit(options, &with_palm);
  ASSERT_TRUE(fit2.ok()) << fit2.message();
  EXPECT_NEAR(with_palm.shape.scale, 0.85, 0.06);
  ASSERT_EQ(with_palm.search_costs.size(), options.scale_candidates.size());
  for (double c : with_palm.search_costs) EXPECT_TRUE(std::isfinite(c) && c > 0);
  EXPECT_EQ(with_palm.model.kind, GaussianKind::kIsotropic);
  EXPECT_EQ(with_palm.model.gaussians.size(), DefaultModel().gaussians.size());
}

// The whole fitting path at a size the sanitizer stage runs in seconds (this file's
// multi-frame known-answer fits run in the release stage only: tests/reliability/sanitizer/release_only.txt):
// four frames of a 0.85-scaled hand, a coarse scale search over three candidates, one joint
// step. The search prefers a smaller hand than the default, every accepted step lowers its
// cost, and the fitted model is valid.
TEST(FitHandModel, ShortFitRunsTheWholePath) {
  REQUIRE_SHIPPED_MESH(mesh);
  const HandSceneOptions scene = ScaledHand(0.85);
  SynthFit data;
  ASSERT_TRUE(SynthFitFrames("short", scene, 8, 0.0001, &data));
  ASSERT_EQ(data.frames.size(), 4u);
  FitOptions options;
  options.iterations = 1;
  options.search_iterations = 1;
  options.final_starts = 1;
  options.scale_candidates = {0.85, 1.0, 1.15};
  ASSERT_TRUE(LoadHandMesh(mesh, &options.surface_mesh).ok());
  FitSummary summary;
  const Status fit = data.Fit(options, &summary);
  ASSERT_TRUE(fit.ok()) << fit.message();
  ASSERT_EQ(summary.search_costs.size(), 3u);
  for (double c : summary.search_costs) EXPECT_TRUE(std::isfinite(c) && c > 0);
  EXPECT_LT(summary.search_costs[0], summary.search_costs[2]) << "0.85 explains the hand better than 1.15";
  EXPECT_LT(summary.shape.scale, 0.95);
  for (const FitIteration& it : summary.iterations) EXPECT_LE(it.objective, it.start_objective + 1e-15);
  std::string error;
  EXPECT_TRUE(summary.model.IsValid(&error)) << error;
}

// Known answer: the skin of the fitting cost with a synthesizer's proportions is the
// synthesizer's skinned hand (same mesh, same retargeting), in the rest pose and bent.
TEST(PoseSkinSurface, MatchesTheSynthesizersRetargetedHand) {
  REQUIRE_SHIPPED_MESH(path);
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(path, &mesh).ok());
  HandSceneOptions so;
  so.hand_scale = 0.9;
  so.finger_scales = {1.05, 1.2, 0.9, 1.1, 0.8};
  so.forearm = false;
  HandScene scene;
  ASSERT_TRUE(HandScene::Create(mesh, so, &scene).ok());
  HandShape shape;
  shape.scale = so.hand_scale;
  for (int f = 0; f < kNumFingers; ++f) {
    shape.finger_factors[f] = so.finger_scales[f];
    shape.size_factors[1 + f] = so.finger_scales[f];
  }
  for (int pose = 0; pose < 2; ++pose) {
    Dofs dofs = Dofs::Zero();
    if (pose == 1) {
      dofs.head<3>() = Eigen::Vector3d(0.02, -0.01, 0.4);
      dofs[3] = 0.3, dofs[4] = -0.2;
      for (int k = 6; k < kNumDofs; ++k) dofs[k] = 0.05 * (k % 5);
    }
    PosedScene posed;
    scene.Pose(dofs, false, &posed);
    std::vector<Eigen::Vector3d> skin;
    ASSERT_TRUE(PoseSkinSurface(mesh, DefaultModel(), shape, dofs, 0.06, &skin).ok());
    ASSERT_GT(skin.size(), mesh.positions.size());  // the forearm follows the mesh
    double worst = 0;
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      worst = std::max(worst, (skin[v] - posed.vertices[v].cast<double>()).norm());
    EXPECT_LT(worst, 1e-4) << "pose " << pose;
  }
  // The unit shape at rest returns the mesh; a model whose joints are not the mesh's fails.
  std::vector<Eigen::Vector3d> rest;
  ASSERT_TRUE(PoseSkinSurface(mesh, DefaultModel(), HandShape(), Dofs::Zero(), 0.0, &rest).ok());
  ASSERT_EQ(rest.size(), mesh.positions.size());
  for (size_t v = 0; v < rest.size(); ++v)
    EXPECT_LT((rest[v] - mesh.positions[v].cast<double>()).norm(), 1e-5);
  HandShape big;
  big.scale = 1.2;
  const Status s = PoseSkinSurface(mesh, ApplyHandShape(DefaultModel(), big), HandShape(),
                                   Dofs::Zero(), 0.06, &rest);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("rest joints"), std::string::npos) << s.message();
}

// Known answer: fingers of altered lengths (index and middle longer, ring and little
// shorter, as gausshand synth --finger-scale 1,1.2,1.15,0.85,0.8), depth in 1 mm units,
// fitted with the cost on the skin: every bone length within 3 mm of the synthesizer's
// skeleton. Without the border term (surface_border_tolerance_m) the little finger stayed
// 4.5 mm long here.
TEST(FitHandModel, SkinSurfaceRecoversAlteredFingers) {
  REQUIRE_SHIPPED_MESH(mesh_path);
  const HandSceneOptions scene = AlteredFingers();
  SynthFit data;
  ASSERT_TRUE(SynthFitFrames("fingers", scene, 40, 0.001, &data));
  FitOptions options;
  ASSERT_TRUE(LoadHandMesh(mesh_path, &options.surface_mesh).ok());
  options.tip_weight = 0.0;
  FitSummary summary;
  const Status fit = data.Fit(options, &summary);
  ASSERT_TRUE(fit.ok()) << fit.message();
  std::string worst;
  EXPECT_LT(MaxBoneError(summary.model, 1.0, scene.finger_scales, &worst), 0.003) << worst;
  for (const FitIteration& it : summary.iterations)
    EXPECT_LE(it.objective, it.start_objective + 1e-15);
  // A mesh that is not the model's is refused with the reason.
  FitOptions wrong = options;
  for (auto& p : wrong.surface_mesh.positions) p *= 1.1f;
  for (auto& t : wrong.surface_mesh.rest_world_from_bone) t.translation() *= 1.1;
  for (auto& t : wrong.surface_mesh.rest_fingertips) t *= 1.1;
  FitSummary unused;
  const Status refused = data.Fit(wrong, &unused);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("rest joints"), std::string::npos) << refused.message();
}

// Template mismatch: the frames of SynthFitFrames (seed 3, 0.1 mm units) re-rendered from
// the WebXR mesh with every phalanx vertex moved `phalanx_m` and every other vertex `palm_m`
// out along its normal (another surface on the same skeleton). Returns the mean of how much
// nearer the camera the re-rendered depth is, over the pixels both renders cover.
double RenderFromOffsetSurface(const HandMesh& mesh, const HandSceneOptions& scene, float phalanx_m,
                               float palm_m, const std::vector<GroundTruthFrame>& gt,
                               std::vector<Frame>* frames) {
  HandMesh moved = mesh;
  for (size_t v = 0; v < moved.positions.size(); ++v) {
    int strongest = 0;
    for (int k = 1; k < 4; ++k)
      if (moved.weights[v][k] > moved.weights[v][strongest]) strongest = k;
    const std::string& bone = BoneNames()[moved.bones[v][strongest]];
    const bool phalanx = bone.find("metacarpal") == std::string::npos && bone != "wrist";
    moved.positions[v] += (phalanx ? phalanx_m : palm_m) * moved.normals[v].normalized();
  }
  HandScene moved_scene;
  EXPECT_TRUE(HandScene::Create(moved, scene, &moved_scene).ok());
  PosedScene posed;
  RenderBuffers buffers;
  double nearer_m = 0.0;
  int compared = 0;
  for (size_t k = 0; k < frames->size() && 2 * k < gt.size(); ++k) {
    Frame& frame = (*frames)[k];
    moved_scene.Pose(gt[2 * k].hands[0].dofs, false, &posed);
    moved_scene.Render(frame.depth_camera, posed, nullptr, &buffers);
    DepthImage& depth = buffers.raster.depth;
    for (size_t p = 0; p < depth.data.size(); ++p) {
      depth.data[p] = std::round(depth.data[p] / 1e-4f) * 1e-4f;  // the sequence's unit
      if (depth.data[p] > 0.0f && frame.depth.data[p] > 0.0f) {
        nearer_m += frame.depth.data[p] - depth.data[p];
        ++compared;
      }
    }
    frame.depth = depth;
  }
  return compared > 0 ? nearer_m / compared : 0.0;
}

// Known answer on another surface: a 0.85-scaled hand whose phalanges are 2 mm and palm 1 mm
// thicker than the fit's skin (the unmodified mesh), on the same skeleton: every bone within
// 3 mm (the Gaussian size factors take up the thickness).
TEST(FitHandModel, SkinSurfaceToleratesAThickerHand) {
  REQUIRE_SHIPPED_MESH(mesh_path);
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(mesh_path, &mesh).ok());
  const HandSceneOptions scene = ScaledHand(0.85);
  SynthFit data;
  ASSERT_TRUE(SynthFitFrames("thick", scene, 24, 0.0001, &data));
  const double nearer_m =
      RenderFromOffsetSurface(mesh, scene, 0.002f, 0.001f, data.gt, &data.frames);
  EXPECT_GT(nearer_m, 0.0008);  // about the added thickness
  FitOptions options;
  options.iterations = 6;
  options.surface_mesh = mesh;
  options.tip_weight = 0.0;
  FitSummary summary;
  const Status fit = data.Fit(options, &summary);
  ASSERT_TRUE(fit.ok()) << fit.message();
  std::string worst;
  const double error_m = MaxBoneError(summary.model, 0.85, {1, 1, 1, 1, 1}, &worst);
  EXPECT_LT(error_m, 0.003) << worst;
  std::printf("thicker hand: surface %.2f mm nearer, scale %.4f, max bone error %.2f mm (%s)\n",
              1e3 * nearer_m, summary.shape.scale, 1e3 * error_m, worst.c_str());
}

// Known answer for the curl prior: the altered fingers (ring 0.85, little 0.8) on a surface
// with 1.5 mm thicker phalanges and a 1.5 mm thinner palm than the fit's skin. Without the
// prior the too long ring and little fingers of the model curl their tips out of sight in
// the open-hand frames and stay long; with it every bone is within 3 mm.
TEST(FitHandModel, CurlPriorShortensAFingerThatWouldHideItsLength) {
  REQUIRE_SHIPPED_MESH(mesh_path);
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(mesh_path, &mesh).ok());
  const HandSceneOptions scene = AlteredFingers();
  SynthFit data;
  ASSERT_TRUE(SynthFitFrames("curl", scene, 32, 0.0001, &data));
  RenderFromOffsetSurface(mesh, scene, 0.0015f, -0.0015f, data.gt, &data.frames);
  FitOptions options;
  options.surface_mesh = mesh;
  options.tip_weight = 0.0;
  FitSummary with, without;
  ASSERT_TRUE(data.Fit(options, &with).ok());
  options.curl_prior_weight = 0.0;
  ASSERT_TRUE(data.Fit(options, &without).ok());
  std::string worst_with, worst_without;
  const double e_with = MaxBoneError(with.model, 1.0, scene.finger_scales, &worst_with);
  const double e_without = MaxBoneError(without.model, 1.0, scene.finger_scales, &worst_without);
  std::printf("curl prior: max bone error %.2f mm (%s), without %.2f mm (%s)\n", 1e3 * e_with,
              worst_with.c_str(), 1e3 * e_without, worst_without.c_str());
  EXPECT_LT(e_with, 0.003) << worst_with;
  EXPECT_GT(e_without, 0.004) << worst_without;
}
}  // namespace
}  // namespace gausshand
