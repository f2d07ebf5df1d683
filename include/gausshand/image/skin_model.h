// Skin colour model: the probability that a colour pixel shows skin (docs/multiview.md, "Skin
// colour model"). A Bayes classifier over two 2D histograms, one of skin colours and one of
// background colours, in the luminance-normalised rg-chromaticity plane
//   r = R / (R + G + B),  g = G / (R + G + B),
// following Jones & Rehg (IJCV 2002), who found histograms better than mixtures for skin,
// with chromaticity instead of RGB so that a brighter or darker light (R, G, B all scaled by
// the same factor) leaves a pixel where it was:
//   P(skin | c) = P_s h_s(c) / (P_s h_s(c) + (1 - P_s) h_b(c))
// where h_s and h_b are the normalised, smoothed histograms (bins of 1 / bins) and P_s the
// skin prior. Pixels darker than `min_intensity` (R + G + B, colours in [0, 1]) have no
// reliable chromaticity and get probability 0.
//
// Three ways to get one: the generic prior (a Gaussian of skin chromaticities covering light
// to dark skin under white to warm light, against a uniform background; for a colour-only
// start), learning from labelled images (a calibration frame with a mask, or the first
// frames of a sequence where the depth camera's hand region, ProjectDepthRegionToView in
// image/color_gaussians.h, gives the mask), and a slow online adaptation from the tracked
// hand's pixels (Adapt). SkinProbability is one table lookup (64 levels per channel).
//
// Not thread-safe to modify; a const SkinModel may be read from several threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct SkinModelOptions {
  int bins = 32;                 // histogram bins per chromaticity axis
  double smoothing_bins = 1.0;   // Gaussian blur of the learned histograms (sigma, bins)
  double skin_prior = 0.5;       // P_s of the Bayes rule (0.5: the likelihood ratio test)
  double min_intensity = 0.12;   // R + G + B (each in [0, 1]) below this: probability 0
  // Pixels within this distance (pixels) of a mask's boundary are used neither as skin nor
  // as background: the boundary is where a projected depth mask is least certain.
  int boundary_px = 2;
  // A histogram bin's floor, as a fraction of the uniform density, so that a colour never
  // seen in training has a finite likelihood.
  double floor_fraction = 0.01;
  bool IsValid(std::string* error) const;
};

// The generic prior's skin distribution: a 2D Gaussian in (r, g) chromaticity.
struct SkinPrior {
  Eigen::Vector2d mean = Eigen::Vector2d(0.44, 0.31);
  // Standard deviations along the skin-tone axis (light skin at low r, dark at high r) and
  // across it, and the axis direction in (r, g).
  double sigma_along = 0.04;
  double sigma_across = 0.016;
  Eigen::Vector2d axis = Eigen::Vector2d(1.0, -0.2);
  double skin_prior = 0.1;  // P_s: the prior should claim only colours close to skin
};

// One labelled image for learning: `skin_mask` != 0 marks skin pixels; the other pixels are
// background unless `valid_mask` (optional, may be null) is 0 there.
struct SkinSamples {
  const ColorImage* image = nullptr;
  const Image<uint8_t>* skin_mask = nullptr;
  const Image<uint8_t>* valid_mask = nullptr;
};

class SkinModel {
 public:
  // The generic prior with default options.
  SkinModel();

  static Status CreateGeneric(const SkinModelOptions& options, const SkinPrior& prior,
                              SkinModel* model);
  // Learns both histograms from labelled images. Errors: invalid options, no images, a
  // null image or mask, a mask or valid mask whose size differs from its image, an empty
  // image, no skin or no background pixels at all.
  static Status Learn(const std::vector<SkinSamples>& samples, const SkinModelOptions& options,
                      SkinModel* model);

  // Online adaptation: each histogram moves towards the one of `samples` by `rate` (in
  // (0, 1]): h <- (1 - rate) h + rate h_samples; a histogram without samples is kept.
  // Errors as Learn's, and rate outside (0, 1].
  Status Adapt(const std::vector<SkinSamples>& samples, double rate);

  // P(skin | colour) in [0, 1] by table lookup (the colour's top 6 bits per channel):
  // SkinLevel(c) / 255.
  float SkinProbability(Rgb c) const { return SkinLevel(c) * (1.0f / 255.0f); }
  // The table's entry for a colour: P(skin | colour) times 255, rounded.
  uint8_t SkinLevel(Rgb c) const {
    return lut_[(static_cast<size_t>(c.r >> 2) << 12) | (static_cast<size_t>(c.g >> 2) << 6) | (c.b >> 2)];
  }
  // The smallest level whose probability is >= `probability` (256: none), so that
  // SkinLevel(c) >= LevelOf(p) exactly when SkinProbability(c) >= p: a threshold on levels.
  static int LevelOf(float probability) {
    int level = 0;
    while (level < 256 && !(level * (1.0f / 255.0f) >= probability)) ++level;
    return level;
  }
  // The same without quantisation (the Bayes rule on the histograms), for tests and tools.
  double SkinProbabilityExact(double r, double g, double b) const;

  // Per-pixel probabilities of `image` into `out` (resized to the image; capacity kept).
  void ProbabilityImage(const ColorImage& image, Image<float>* out) const;

  const SkinModelOptions& options() const { return options_; }
  int bins() const { return options_.bins; }
  // Normalised histograms (bins x bins, index r_bin * bins + g_bin; sum 1 over the bins).
  const std::vector<float>& skin_histogram() const { return skin_; }
  const std::vector<float>& background_histogram() const { return background_; }
  double skin_prior() const { return skin_prior_; }

  // JSON file (docs/multiview.md, "Skin colour model"): format, version, bins, skin_prior,
  // min_intensity, skin and background histograms. Written atomically; Load's errors name
  // the file and the field.
  Status Save(const std::string& path) const;
  static Status Load(const std::string& path, SkinModel* model);
  // The same on text ("where" names the source in errors).
  std::string ToJson() const;
  static Status FromJson(const std::string& text, const std::string& where, SkinModel* model);

 private:
  // Sets the histograms (normalised; floored when `add_floor`) and rebuilds the table.
  void SetHistograms(std::vector<double> skin, std::vector<double> background, double skin_prior,
                     bool add_floor);
  void RebuildTable();

  SkinModelOptions options_;
  double skin_prior_ = 0.5;
  std::vector<float> skin_;
  std::vector<float> background_;
  std::vector<uint8_t> lut_;  // 64^3 probabilities times 255
};

}  // namespace gausshand
