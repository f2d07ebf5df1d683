// Colour-view conditions of the synthesizer (docs/synth.md, "Colour views"): skin tones,
// changing light, colour noise and blur, the cluttered backdrop; and the skin model and
// colour regions of the image module on them (docs/multiview.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "gausshand/core/parts.h"
#include "gausshand/image/color_gaussians.h"
#include "gausshand/image/skin_model.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/synth/sensor_noise.h"
#include "gausshand/synth/synthesizer.h"
#include "support/run_command.h"
#include "support/test_folder.h"
#include "support/test_paths.h"
#include "synth/hand_mesh_fixture.h"

namespace gausshand {
namespace {

double Luminance(const Eigen::Vector3d& c) { return 0.30 * c.x() + 0.59 * c.y() + 0.11 * c.z(); }

TEST(ColorConditions, SkinTonesGoFromLightToDark) {
  EXPECT_EQ(SkinToneColor(0.0), Eigen::Vector3f(236, 196, 170));
  EXPECT_EQ(SkinToneColor(1.0), Eigen::Vector3f(75, 48, 34));
  double last = 1e9;
  for (double t = 0.0; t <= 1.0001; t += 0.05) {
    const Eigen::Vector3d c = SkinToneColor(t).cast<double>();
    EXPECT_LT(Luminance(c), last) << t;
    last = Luminance(c);
    EXPECT_GT(c.x(), c.y());  // skin: R > G > B
    EXPECT_GT(c.y(), c.z());
  }
}

TEST(ColorConditions, ColourTemperatureTintsHaveUnitLuminance) {
  const Eigen::Vector3d white = ColorTemperatureTint(6500);
  EXPECT_NEAR(white.x(), white.z(), 0.05);
  const Eigen::Vector3d warm = ColorTemperatureTint(3000), cool = ColorTemperatureTint(9000);
  EXPECT_GT(warm.x(), 1.5 * warm.z());
  EXPECT_GT(cool.z(), cool.x());
  for (double k : {2000.0, 3000.0, 4750.0, 6500.0, 12000.0}) EXPECT_NEAR(Luminance(ColorTemperatureTint(k)), 1.0, 1e-9);
}

TEST(ColorConditions, ChangingLightStaysInItsBoundsAndVaries) {
  const LightingOptions o;
  double lo = 1e9, hi = -1e9, r_over_b_lo = 1e9, r_over_b_hi = -1e9;
  for (int i = 0; i < 300; ++i) {
    const ColorLighting l = LightingAt(o, 7, i / 30.0);
    lo = std::min(lo, l.intensity);
    hi = std::max(hi, l.intensity);
    r_over_b_lo = std::min(r_over_b_lo, l.tint.x() / l.tint.z());
    r_over_b_hi = std::max(r_over_b_hi, l.tint.x() / l.tint.z());
    EXPECT_NEAR(l.towards_light.norm(), 1.0, 1e-9);
    EXPECT_LT(l.towards_light.z(), 0.0);  // towards the cameras
    EXPECT_LT(l.towards_light.y(), 0.0);  // from above
  }
  EXPECT_GE(lo, o.intensity_min - 1e-9);
  EXPECT_LE(hi, o.intensity_max + 1e-9);
  EXPECT_GT(hi - lo, 0.6);  // 10 s cover more than a period
  EXPECT_GT(r_over_b_hi / r_over_b_lo, 1.5);
  EXPECT_EQ(LightingAt(o, 7, 1.0).intensity, LightingAt(o, 7, 1.0).intensity);
  EXPECT_NE(LightingAt(o, 7, 1.0).intensity, LightingAt(o, 8, 1.0).intensity);
  LightingOptions bad;
  bad.intensity_min = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.IsValid(nullptr));
  bad = LightingOptions();
  bad.temperature_max_k = 2000;
  EXPECT_FALSE(bad.IsValid(nullptr));
}

TEST(ColorConditions, NoiseHasItsSigmaAndBlurSoftensEdges) {
  ColorImage flat(64, 64, Rgb{100, 120, 140});
  ColorNoiseOptions o;
  o.sigma = 3.0;
  ApplyColorNoise(o, 1, 2, 0, &flat);
  double sum = 0, sum2 = 0;
  for (const Rgb& p : flat.data) {
    sum += p.g - 120.0;
    sum2 += (p.g - 120.0) * (p.g - 120.0);
  }
  const double n = static_cast<double>(flat.data.size());
  EXPECT_NEAR(sum / n, 0.0, 0.2);
  EXPECT_NEAR(std::sqrt(sum2 / n), 3.0, 0.2);
  ColorImage again(64, 64, Rgb{100, 120, 140}), other_view(64, 64, Rgb{100, 120, 140});
  ApplyColorNoise(o, 1, 2, 0, &again);
  ApplyColorNoise(o, 1, 2, 1, &other_view);
  EXPECT_EQ(again.data.size(), flat.data.size());
  EXPECT_TRUE(std::equal(again.data.begin(), again.data.end(), flat.data.begin(),
                         [](Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }));
  int differ = 0;
  for (size_t i = 0; i < flat.data.size(); ++i) differ += flat.data[i].g != other_view.data[i].g;
  EXPECT_GT(differ, 1000);
  ColorImage step(32, 8, Rgb{0, 0, 0});
  for (int y = 0; y < 8; ++y)
    for (int x = 16; x < 32; ++x) step.at(x, y) = {200, 200, 200};
  ColorNoiseOptions blur;
  blur.blur_sigma_px = 1.5;
  ApplyColorNoise(blur, 1, 0, 0, &step);
  EXPECT_GT(step.at(15, 4).r, 40);
  EXPECT_LT(step.at(16, 4).r, 160);
  EXPECT_EQ(step.at(2, 4).r, 0);
  o.sigma = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(nullptr));
}

class ColorSceneTest : public HandMeshTest {
 protected:
  void SetUp() override {
    HandMeshTest::SetUp();
    motion_options_.motion = "pinch";
    motion_options_.seed = 3;
  }
  // Renders `frame` of the pinch motion for the depth camera and the 3-camera ring.
  void RenderFrame(const HandSceneOptions& base, int frame, const ColorLighting& lighting) {
    HandSceneOptions so = base;
    so.anchor_m = motion_options_.centre_m + Eigen::Vector3d(0, -0.03, 0);
    ASSERT_TRUE(HandScene::Create(mesh_, so, &scene_).ok());
    MotionGenerator motion;
    ASSERT_TRUE(MotionGenerator::Create(scene_.skeleton(), motion_options_, &motion).ok());
    views_ = ColorCameraRing(depth_camera_, 3, so.anchor_m, 0.5);
    scene_.Pose(motion.Sample(frame).dofs, true, &posed_);
    scene_.Render(depth_camera_, posed_, nullptr, &depth_);
    images_.resize(3);
    truth_.resize(3);
    for (int v = 0; v < 3; ++v) {
      scene_.RenderColor(views_[v], posed_, lighting, &images_[v]);
      RenderBuffers b;
      scene_.Render(views_[v], posed_, nullptr, &b);
      truth_[v] = Image<uint8_t>(b.raster.labels.width, b.raster.labels.height, 0);
      for (size_t i = 0; i < truth_[v].data.size(); ++i) truth_[v].data[i] = b.raster.labels.data[i] >= kPartForearm;
    }
  }
  Eigen::Vector3d MeanSkin(int view) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (size_t i = 0; i < truth_[view].data.size(); ++i)
      if (truth_[view].data[i]) {
        const Rgb c = images_[view].data[i];
        sum += Eigen::Vector3d(c.r, c.g, c.b);
        ++n;
      }
    return sum / std::max(n, 1);
  }

  MotionOptions motion_options_;
  Camera depth_camera_;
  HandScene scene_;
  PosedScene posed_;
  RenderBuffers depth_;
  std::vector<Camera> views_;
  std::vector<ColorImage> images_;
  std::vector<Image<uint8_t>> truth_;
};

TEST_F(ColorSceneTest, SkinToneAndLightSetTheHandsColour) {
  HandSceneOptions light, dark;
  light.skin_tone = 0.0;
  dark.skin_tone = 1.0;
  RenderFrame(light, 0, ColorLighting());
  const Eigen::Vector3d light_colour = MeanSkin(1);
  RenderFrame(dark, 0, ColorLighting());
  const Eigen::Vector3d dark_colour = MeanSkin(1);
  const ColorImage dark_image = images_[1];
  // The same shading: the ratio of the two is the ratio of the albedos (up to rounding).
  const Eigen::Vector3d albedo_ratio = (SkinToneColor(1.0).cast<double>().array() / SkinToneColor(0.0).cast<double>().array()).matrix();
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(dark_colour[c] / light_colour[c], albedo_ratio[c], 0.03) << c;
  ColorLighting half;
  half.intensity = 0.5;
  RenderFrame(dark, 0, half);
  int worst = 0;
  for (size_t i = 0; i < dark_image.data.size(); ++i) {
    worst = std::max(worst, std::abs(images_[1].data[i].r - dark_image.data[i].r / 2));
    worst = std::max(worst, std::abs(images_[1].data[i].g - dark_image.data[i].g / 2));
  }
  EXPECT_LE(worst, 1);
  ColorLighting warm;
  warm.tint = ColorTemperatureTint(3000);
  RenderFrame(dark, 0, warm);
  const Eigen::Vector3d warm_colour = MeanSkin(1);
  EXPECT_GT(warm_colour.x() / warm_colour.z(), 1.5 * dark_colour.x() / dark_colour.z());
}

TEST_F(ColorSceneTest, ClutteredBackdropHasSkinLikeColoursAndLeavesDepthAlone) {
  HandSceneOptions plain, clutter;
  clutter.color_backdrop = true;
  RenderFrame(plain, 0, ColorLighting());
  const DepthImage plain_depth = depth_.raster.depth;
  const SkinModel prior;
  auto skin_like_background = [&](int v) {
    int n = 0, skin = 0;
    for (size_t i = 0; i < truth_[v].data.size(); ++i) {
      if (truth_[v].data[i]) continue;
      ++n;
      skin += prior.SkinProbability(images_[v].data[i]) >= 0.5f;
    }
    return static_cast<double>(skin) / n;
  };
  double plain_fraction = 0;
  for (int v = 0; v < 3; ++v) plain_fraction += skin_like_background(v) / 3;
  RenderFrame(clutter, 0, ColorLighting());
  EXPECT_EQ(depth_.raster.depth.data, plain_depth.data);
  double clutter_fraction = 0;
  for (int v = 0; v < 3; ++v) clutter_fraction += skin_like_background(v) / 3;
  // Wood, orange and face-coloured patches (12 % of them) and the face pass the generic
  // prior (so does a fifth of the plain texture: the prior is broad).
  EXPECT_GT(clutter_fraction, 0.1);
  std::printf("background passing the generic skin prior: plain %.3f, clutter %.3f\n", plain_fraction, clutter_fraction);
}

// Item 1's learning path on item 5's data: a skin model learned from frame 0 of the depth
// hand region carried into each view, tested on frame 40 under other light. Chromaticity
// does not move with the light's intensity or direction; it does move with the light's
// colour, which Adapt follows (from the depth region of the frame, as a tracker would from
// its tracked hand).
class LearnedSkinTest : public ColorSceneTest, public ::testing::WithParamInterface<bool> {
 protected:
  // The depth hand region (hand and forearm) of the last RenderFrame carried into each view.
  std::vector<SkinSamples> DepthRegionSamples(std::vector<ColorRegion>* regions) {
    Image<uint8_t> depth_hand(depth_camera_.width, depth_camera_.height, 0);
    for (size_t i = 0; i < depth_hand.data.size(); ++i) depth_hand.data[i] = depth_.raster.labels.data[i] >= kPartForearm;
    regions->resize(3);
    std::vector<SkinSamples> samples;
    for (int v = 0; v < 3; ++v) {
      EXPECT_TRUE(ProjectDepthRegionToView(depth_.raster.depth, depth_hand, depth_camera_, views_[v],
                                           RegionProjectionOptions(), &(*regions)[v])
                      .ok());
      samples.push_back({&images_[v], &(*regions)[v].mask, nullptr});
    }
    return samples;
  }
};

TEST_P(LearnedSkinTest, SkinModelLearnedFromTheDepthRegionFindsTheHandLater) {
  const bool colour_changes = GetParam();
  HandSceneOptions so;
  so.skin_tone = 0.8;
  so.color_backdrop = true;
  LightingOptions lighting;
  lighting.changing = true;
  if (!colour_changes) lighting.temperature_min_k = lighting.temperature_max_k = 5500;
  RenderFrame(so, 0, LightingAt(lighting, 3, 0.0));
  std::vector<ColorRegion> regions;
  SkinModel model;
  ASSERT_TRUE(SkinModel::Learn(DepthRegionSamples(&regions), SkinModelOptions(), &model).ok());
  const SkinModel first = model;
  for (int frame = 4; frame <= 40; frame += 4) {
    RenderFrame(so, frame, LightingAt(lighting, 3, frame / 30.0));
    if (frame == 40) break;
    if (colour_changes) {
      ASSERT_TRUE(model.Adapt(DepthRegionSamples(&regions), 0.3).ok());
    }
  }
  auto rates = [&](const SkinModel& m, int v, double* recall, double* fpr) {
    int hand = 0, hit = 0, background = 0, false_positive = 0;
    for (size_t i = 0; i < truth_[v].data.size(); ++i) {
      const bool skin = m.SkinProbability(images_[v].data[i]) >= 0.5f;
      if (truth_[v].data[i]) {
        ++hand;
        hit += skin;
      } else {
        ++background;
        false_positive += skin;
      }
    }
    *recall = static_cast<double>(hit) / hand;
    *fpr = static_cast<double>(false_positive) / background;
  };
  for (int v = 0; v < 3; ++v) {
    double recall, fpr, first_recall, first_fpr;
    rates(model, v, &recall, &fpr);
    rates(first, v, &first_recall, &first_fpr);
    std::printf("%s (%s): hand recall %.3f, background false positives %.3f (not adapted: %.3f, %.3f)\n",
                views_[v].name.c_str(), colour_changes ? "colour temperature drifting, adapted" : "intensity and direction",
                recall, fpr, first_recall, first_fpr);
    EXPECT_GT(recall, 0.9) << views_[v].name;
    // The backdrop's wood, orange and face-coloured patches (12 %) have skin's
    // chromaticity: they are the floor of the false positives.
    EXPECT_LT(fpr, 0.16) << views_[v].name;
    if (colour_changes) {
      EXPECT_LT(fpr, first_fpr) << views_[v].name;
    }
    // The skin region of the view holds the hand.
    ColorRegion region;
    ASSERT_TRUE(FindSkinRegion(images_[v], model, SkinRegionOptions(), &region).ok());
    int inside = 0, hand_pixels = 0;
    for (size_t i = 0; i < truth_[v].data.size(); ++i) {
      hand_pixels += truth_[v].data[i];
      inside += truth_[v].data[i] && region.mask.data[i];
    }
    EXPECT_GT(inside, 0.8 * hand_pixels) << views_[v].name;
  }
}

INSTANTIATE_TEST_SUITE_P(Light, LearnedSkinTest, ::testing::Bool());

TEST(ColorConditionsCli, FlagsAreCheckedAndWritten) {
  const std::string cli = testing_support::CliPath();
  if (cli.empty()) GTEST_SKIP() << "the gausshand program is not built";
  const std::string dir = testing_support::FreshTestFolder("color_conditions");
  std::string out;
  const std::string base = cli + " synth --quiet --frames 2 --cameras 2 --out " + dir + "/seq";
  ASSERT_EQ(testing_support::RunCommand(base + " --skin-tone 0.7 --lighting changing --color-noise 2 --color-blur 0.5"
                                               " --color-background clutter",
                                        &out),
            0)
      << out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/seq/color/cam2/000001.png")) << out;
  EXPECT_NE(testing_support::RunCommand(base + " --skin-tone 1.5", &out), 0);
  EXPECT_NE(out.find("--skin-tone: must be in [0, 1]"), std::string::npos) << out;
  EXPECT_NE(testing_support::RunCommand(base + " --lighting sometimes", &out), 0);
  EXPECT_NE(out.find("--lighting: must be fixed or changing"), std::string::npos) << out;
  EXPECT_NE(testing_support::RunCommand(base + " --color-background wood", &out), 0);
  EXPECT_NE(out.find("--color-background: must be plain or clutter"), std::string::npos) << out;
  EXPECT_NE(testing_support::RunCommand(base + " --color-noise -1", &out), 0);
  EXPECT_NE(out.find("colour noise: sigma"), std::string::npos) << out;
}

}  // namespace
}  // namespace gausshand
