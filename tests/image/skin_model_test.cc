#include "gausshand/image/skin_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "gausshand/core/file_util.h"
#include "support/test_folder.h"

namespace gausshand {
namespace {

Rgb Scaled(Rgb c, double f) {
  auto s = [&](uint8_t v) { return static_cast<uint8_t>(std::clamp(std::lround(v * f), 0L, 255L)); };
  return {s(c.r), s(c.g), s(c.b)};
}

// A calibration frame: a skin disc of `tone` (with +-3 levels of texture) in the middle, a
// background of coloured stripes around it; `mask` marks the disc.
void CalibrationFrame(Rgb tone, ColorImage* image, Image<uint8_t>* mask) {
  const Rgb stripes[5] = {{60, 110, 200}, {60, 160, 60}, {128, 128, 128}, {230, 230, 235}, {40, 40, 45}};
  *image = ColorImage(96, 72);
  *mask = Image<uint8_t>(96, 72, 0);
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x) {
      const bool skin = (x - 48) * (x - 48) + (y - 36) * (y - 36) < 25 * 25;
      const int d = (x * 7 + y * 3) % 7 - 3;
      const Rgb base = skin ? tone : stripes[(x / 12) % 5];
      image->at(x, y) = {static_cast<uint8_t>(base.r + d), static_cast<uint8_t>(base.g + d),
                         static_cast<uint8_t>(base.b + d)};
      mask->at(x, y) = skin;
    }
}

const Rgb kBackgroundColours[5] = {{60, 110, 200}, {60, 160, 60}, {128, 128, 128}, {230, 230, 235}, {40, 40, 45}};

TEST(SkinModel, GenericPriorAcceptsLightToDarkSkinAndRejectsOtherColours) {
  const SkinModel prior;
  // Fitzpatrick-like tones from light to dark, each at three brightnesses.
  const Rgb tones[6] = {{236, 196, 170}, {224, 172, 138}, {198, 140, 105}, {160, 105, 75}, {115, 75, 52}, {75, 48, 34}};
  for (const Rgb& t : tones)
    for (double f : {0.6, 1.0})
      EXPECT_GT(prior.SkinProbability(Scaled(t, f)), 0.5f) << int(t.r) << " x" << f;
  for (const Rgb& c : kBackgroundColours) EXPECT_LT(prior.SkinProbability(c), 0.5f) << int(c.r) << "," << int(c.g);
  EXPECT_EQ(prior.SkinProbability({5, 3, 2}), 0.0f);  // too dark to tell
}

TEST(SkinModel, LearnedToneIsRecognisedUnderHalfAndDoubleBrightness) {
  for (const Rgb tone : {Rgb{120, 84, 66}, Rgb{100, 62, 44}}) {
    ColorImage image;
    Image<uint8_t> mask;
    CalibrationFrame(tone, &image, &mask);
    SkinModel model;
    ASSERT_TRUE(SkinModel::Learn({{&image, &mask, nullptr}}, SkinModelOptions(), &model).ok());
    for (double f : {0.5, 1.0, 2.0})
      EXPECT_GT(model.SkinProbability(Scaled(tone, f)), 0.9f) << int(tone.r) << " x" << f;
    for (const Rgb& c : kBackgroundColours)
      for (double f : {0.5, 1.0}) EXPECT_LT(model.SkinProbability(Scaled(c, f)), 0.1f);
    // The table agrees with the exact Bayes rule at a bin's centre colour.
    const Rgb c = Scaled(tone, 2.0);
    EXPECT_NEAR(model.SkinProbability(c),
                model.SkinProbabilityExact(((c.r >> 2) * 4 + 1.5) / 255, ((c.g >> 2) * 4 + 1.5) / 255,
                                           ((c.b >> 2) * 4 + 1.5) / 255),
                1.0 / 255);
    // Histograms are normalised.
    double s = 0, b = 0;
    for (float v : model.skin_histogram()) s += v;
    for (float v : model.background_histogram()) b += v;
    EXPECT_NEAR(s, 1.0, 1e-4);
    EXPECT_NEAR(b, 1.0, 1e-4);
  }
}

TEST(SkinModel, ValidMaskLeavesSamplesOut) {
  ColorImage image;
  Image<uint8_t> mask;
  CalibrationFrame({120, 84, 66}, &image, &mask);
  // Everything invalid but the skin: no background samples.
  Image<uint8_t> valid = mask;
  SkinModel model;
  const Status s = SkinModel::Learn({{&image, &mask, &valid}}, SkinModelOptions(), &model);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no background pixels"), std::string::npos) << s.message();
}

TEST(SkinModel, AdaptationMovesTowardsTheNewTone) {
  ColorImage a, b;
  Image<uint8_t> mask;
  CalibrationFrame({200, 150, 125}, &a, &mask);
  CalibrationFrame({110, 60, 40}, &b, &mask);
  SkinModel model;
  ASSERT_TRUE(SkinModel::Learn({{&a, &mask, nullptr}}, SkinModelOptions(), &model).ok());
  const Rgb new_tone{110, 60, 40};
  const float before = model.SkinProbability(new_tone);
  ASSERT_TRUE(model.Adapt({{&b, &mask, nullptr}}, 0.2).ok());
  const float after = model.SkinProbability(new_tone);
  EXPECT_GT(after, before);
  EXPECT_GT(after, 0.5f);
  EXPECT_GT(model.SkinProbability({200, 150, 125}), 0.5f);  // the old tone is still skin
  EXPECT_FALSE(model.Adapt({{&b, &mask, nullptr}}, 0.0).ok());
  EXPECT_FALSE(model.Adapt({{&b, &mask, nullptr}}, std::numeric_limits<double>::quiet_NaN()).ok());
}

TEST(SkinModel, ProbabilityImageMatchesThePixels) {
  ColorImage image;
  Image<uint8_t> mask;
  CalibrationFrame({120, 84, 66}, &image, &mask);
  const SkinModel prior;
  Image<float> p;
  prior.ProbabilityImage(image, &p);
  ASSERT_EQ(p.width, image.width);
  ASSERT_EQ(p.data.size(), image.data.size());
  for (size_t i = 0; i < p.data.size(); i += 37) EXPECT_EQ(p.data[i], prior.SkinProbability(image.data[i]));
}

TEST(SkinModel, BadSamplesAndOptionsGiveAClearStatus) {
  ColorImage image;
  Image<uint8_t> mask;
  CalibrationFrame({120, 84, 66}, &image, &mask);
  SkinModel model;
  EXPECT_FALSE(SkinModel::Learn({}, SkinModelOptions(), &model).ok());
  Image<uint8_t> small(10, 10, 1);
  Status s = SkinModel::Learn({{&image, &small, nullptr}}, SkinModelOptions(), &model);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("samples[0]: mask is 10x10, image 96x72"), std::string::npos) << s.message();
  const ColorImage empty;
  const Image<uint8_t> empty_mask;
  s = SkinModel::Learn({{&empty, &empty_mask, nullptr}}, SkinModelOptions(), &model);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("empty"), std::string::npos) << s.message();
  EXPECT_FALSE(SkinModel::Learn({{nullptr, &mask, nullptr}}, SkinModelOptions(), &model).ok());
  const Image<uint8_t> no_skin(96, 72, 0);
  s = SkinModel::Learn({{&image, &no_skin, nullptr}}, SkinModelOptions(), &model);
  EXPECT_NE(s.message().find("no skin pixels"), std::string::npos) << s.message();
  SkinModelOptions o;
  o.skin_prior = std::numeric_limits<double>::quiet_NaN();
  s = SkinModel::Learn({{&image, &mask, nullptr}}, o, &model);
  EXPECT_NE(s.message().find("skin_prior"), std::string::npos) << s.message();
  o = SkinModelOptions();
  o.bins = 2;
  EXPECT_FALSE(SkinModel::CreateGeneric(o, SkinPrior(), &model).ok());
  SkinPrior p;
  p.sigma_along = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(SkinModel::CreateGeneric(SkinModelOptions(), p, &model).ok());
}

TEST(SkinModel, FileRoundTrip) {
  ColorImage image;
  Image<uint8_t> mask;
  CalibrationFrame({120, 84, 66}, &image, &mask);
  SkinModel model;
  ASSERT_TRUE(SkinModel::Learn({{&image, &mask, nullptr}}, SkinModelOptions(), &model).ok());
  const std::string path = testing_support::FreshTestFolder("skin_model") + "/skin.json";
  ASSERT_TRUE(model.Save(path).ok());
  SkinModel loaded;
  const Status s = SkinModel::Load(path, &loaded);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(loaded.bins(), model.bins());
  EXPECT_EQ(loaded.skin_prior(), model.skin_prior());
  EXPECT_EQ(loaded.options().min_intensity, model.options().min_intensity);
  EXPECT_EQ(loaded.skin_histogram(), model.skin_histogram());
  EXPECT_EQ(loaded.background_histogram(), model.background_histogram());
  for (int r = 0; r < 256; r += 5)
    for (int g = 0; g < 256; g += 7)
      for (int b = 0; b < 256; b += 11) {
        const Rgb c{static_cast<uint8_t>(r), static_cast<uint8_t>(g), static_cast<uint8_t>(b)};
        ASSERT_EQ(loaded.SkinProbability(c), model.SkinProbability(c));
      }
}

TEST(SkinModel, MalformedFilesNameTheFileAndField) {
  const std::string good = SkinModel().ToJson();
  SkinModel model;
  ASSERT_TRUE(SkinModel::FromJson(good, "skin.json", &model).ok());
  auto error_of = [&](const std::string& text) {
    const Status s = SkinModel::FromJson(text, "skin.json", &model);
    EXPECT_FALSE(s.ok());
    return s.message();
  };
  EXPECT_NE(error_of(good.substr(0, good.size() / 2)).find("skin.json: invalid JSON"), std::string::npos);
  EXPECT_NE(error_of("[]").find("skin.json: must be a JSON object"), std::string::npos);
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  EXPECT_NE(error_of(edit("\"gausshand-skin-model\"", "\"other\"")).find("skin.json: format: must be"), std::string::npos);
  EXPECT_NE(error_of(edit("\"version\":1", "\"version\":2")).find("skin.json: version: unsupported"), std::string::npos);
  EXPECT_NE(error_of(edit("\"bins\":32", "\"bins\":\"32\"")).find("skin.json: bins: must be a number"), std::string::npos);
  EXPECT_NE(error_of(edit("\"bins\":32", "\"bins\":31")).find("skin.json: skin: must be an array of bins * bins = 961"),
            std::string::npos);
  EXPECT_NE(error_of(edit("\"bins\":32", "\"bins\":32.5")).find("bins: must be an integer"), std::string::npos);
  EXPECT_NE(error_of(edit("\"bins\":32,", "")).find("skin.json: bins: missing"), std::string::npos);
  EXPECT_NE(error_of(edit("\"skin\":[", "\"skin\":[-1,")).find("skin.json: skin"), std::string::npos);
  EXPECT_NE(error_of(edit("\"skin\":[", "\"skin\":[\"x\",")).find("skin.json: skin"), std::string::npos);
  EXPECT_NE(error_of(edit("\"skin_prior\":0.1", "\"skin_prior\":1e999")).find("skin.json"), std::string::npos);
  EXPECT_NE(error_of(edit("\"skin_prior\":0.1", "\"skin_prior\":NaN")).find("skin.json: invalid JSON"), std::string::npos);
  EXPECT_NE(error_of(edit("\"skin_prior\":0.1", "\"skin_prior\":1.5")).find("skin.json: skin model options: skin_prior"),
            std::string::npos);
  // A missing file names it.
  const Status s = SkinModel::Load("/nonexistent/skin.json", &model);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/skin.json"), std::string::npos) << s.message();
}

TEST(SkinModel, LevelThresholdIsTheProbabilityThreshold) {
  for (float t : {0.0f, 0.001f, 0.2f, 0.5f, 0.5019608f, 0.99f, 1.0f}) {
    const int level = SkinModel::LevelOf(t);
    for (int l = 0; l < 256; ++l) EXPECT_EQ(l >= level, l * (1.0f / 255.0f) >= t) << t << " " << l;
  }
  EXPECT_EQ(SkinModel::LevelOf(1.5f), 256);
}

}  // namespace
}  // namespace gausshand
