#include "gausshand/fitting/model_fitting.h"

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "gausshand/io/hand_mesh.h"
#include "gausshand/io/sequence.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/synthesizer.h"

namespace gausshand {
namespace {

HandModel DefaultModel() {
  HandModel model;
  const Status s = LoadHandModel(std::string(GAUSSHAND_MODELS_DIR) + "/hand_sog.json", &model);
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

// Known answer: a 0.85-scaled synthetic hand (gausshand synth, the WebXR mesh, not the
// model's Gaussians); every fitted bone length within 3 mm of the synthesizer's skeleton.
TEST(FitHandModel, RecoversHandScale) {
  const std::string mesh = DefaultHandMeshPath(GAUSSHAND_MODELS_DIR, Handedness::kRight);
  if (!std::filesystem::exists(mesh)) GTEST_SKIP() << "no hand mesh at " << mesh;
  const std::string folder =
      (std::filesystem::temp_directory_path() / ("gausshand_fit_" + std::to_string(::getpid()))).string();
  SynthOptions so;
  so.out_folder = folder;
  so.mesh_path = mesh;
  so.motion = "flexex1";
  so.frames = 24;
  so.seed = 3;
  so.scene.hand_scale = 0.85;
  so.write_labels = false;
  SynthSummary ss;
  const Status s = SynthesizeSequence(so, nullptr, &ss);
  ASSERT_TRUE(s.ok()) << s.message();
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(folder).ok());
  std::vector<Frame> frames;
  for (int i = 0; i < reader.frame_count(); i += 2) {
    Frame f;
    ASSERT_TRUE(reader.ReadFrame(i, &f).ok());
    frames.push_back(f);
  }
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(reader.ReadGroundTruth(&gt).ok());
  ASSERT_TRUE(gt[0].hands[0].has_dofs);
  FitOptions options;
  options.iterations = 4;
  FitSummary summary;
  const Status fit = FitHandModel(frames, DefaultModel(), &gt[0].hands[0].dofs, options, &summary);
  ASSERT_TRUE(fit.ok()) << fit.message();
  EXPECT_NEAR(summary.shape.scale, 0.85, 0.02);
  const SkeletonDefinition truth = RetargetDefinition(DefaultRightHandDefinition(), 0.85, {1, 1, 1, 1, 1});
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int b = LengthBone(i);
    EXPECT_LT(std::abs(BoneLength(summary.model.skeleton, b) - BoneLength(truth, b)), 0.003) << BoneNames()[b];
  }
  EXPECT_LT(summary.final_objective, summary.initial_objective + 1e-12);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace gausshand
