#include "gausshand/synth/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace gausshand {
namespace {

// True when pixel (x, y) touches a depth discontinuity: a 4-neighbour that is invalid while
// it is valid (or the reverse), or valid neighbours differing by more than `jump_m`.
// `*other_m` receives the neighbour depth differing most (0 = an invalid neighbour).
bool IsEdge(const DepthImage& d, int x, int y, double jump_m, float* other_m) {
  const float z = d.at(x, y);
  const int dx[4] = {1, -1, 0, 0};
  const int dy[4] = {0, 0, 1, -1};
  bool edge = false;
  float best_diff = -1.0f;
  for (int k = 0; k < 4; ++k) {
    const int nx = x + dx[k], ny = y + dy[k];
    if (!d.Contains(nx, ny)) continue;
    const float n = d.at(nx, ny);
    float diff;
    if ((n > 0.0f) != (z > 0.0f)) {
      diff = std::numeric_limits<float>::max();
    } else if (z > 0.0f) {
      diff = std::abs(n - z);
      if (diff <= jump_m) continue;
    } else {
      continue;
    }
    edge = true;
    if (diff > best_diff) {
      best_diff = diff;
      *other_m = n;
    }
  }
  return edge;
}

void ApplyKinect1(const SensorNoiseOptions& o, const Camera& camera, SynthRandom* rng,
                  DepthImage* depth) {
  const DepthImage clean = *depth;
  const int w = clean.width, h = clean.height;
  const double f = o.kinect_focal_px_at_640 * w / 640.0;
  const double fb = f * o.kinect_baseline_m;  // disparity (px) = fb / z
  (void)camera;
  // Projector shadows: the projector sits at +baseline along x, so a point at column x with
  // disparity d lands on projector column x - d. Scanning right to left, a point is
  // occluded from the projector when some point to its right reaches a smaller projector
  // column (it is nearer and in front of it along the projector ray).
  std::vector<uint8_t> hole(static_cast<size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    double min_projector_x = std::numeric_limits<double>::infinity();
    for (int x = w - 1; x >= 0; --x) {
      const float z = clean.at(x, y);
      if (z <= 0.0f) continue;
      const double xp = x - fb / z;
      if (xp > min_projector_x + 0.5) hole[static_cast<size_t>(y) * w + x] = 1;
      min_projector_x = std::min(min_projector_x, xp);
    }
  }
  const double sigma_disparity = o.kinect_sigma_z_coefficient * fb;
  const double step = o.kinect_disparity_step_px;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const float z = clean.data[i];
      // Variates are drawn only for valid pixels: the stream depends on the clean image alone.
      if (z <= 0.0f) {
        depth->data[i] = 0.0f;
        continue;
      }
      const double u = rng->Uniform();
      const double g = rng->Gaussian();
      float other = 0.0f;
      if (hole[i] || (u < o.kinect_edge_dropout && IsEdge(clean, x, y, o.edge_jump_m, &other))) {
        depth->data[i] = 0.0f;
        continue;
      }
      const double disparity = fb / z + sigma_disparity * g;
      const double quantised = std::round(disparity / step) * step;
      const double zq = quantised > 0.0 ? fb / quantised : 0.0;
      depth->data[i] = (zq >= o.kinect_min_depth_m && zq <= o.kinect_max_depth_m)
                           ? static_cast<float>(zq)
                           : 0.0f;
    }
  }
}

void ApplyTof(const SensorNoiseOptions& o, SynthRandom* rng, DepthImage* depth) {
  const DepthImage clean = *depth;
  const int w = clean.width, h = clean.height;
  constexpr float kNoReturnExtraM = 0.3f;  // "nothing" mixes like a surface this far behind
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      float z = clean.data[i];
      float other = 0.0f;
      const bool edge = IsEdge(clean, x, y, o.edge_jump_m, &other);
      if (z <= 0.0f && !edge) continue;  // nothing seen, nothing mixed in (stays 0)
      const double u = rng->Uniform();
      const double alpha = rng->Uniform();
      const double g = rng->Gaussian();
      if (u < o.tof_flying_probability && edge) {
        // Mixed return of this pixel's surface and its neighbour's.
        const float a = z > 0.0f ? z : other + kNoReturnExtraM;
        const float b = other > 0.0f ? other : z + kNoReturnExtraM;
        z = static_cast<float>(alpha * a + (1.0 - alpha) * b);
        // A pixel that saw nothing only returns when the near surface dominates.
        if (clean.data[i] <= 0.0f && alpha > 0.5) z = 0.0f;
      }
      if (z <= 0.0f) {
        depth->data[i] = 0.0f;
        continue;
      }
      const double sigma = o.tof_sigma_at_half_metre_m * (z / 0.5) * (z / 0.5);
      const double zn = z + sigma * g;
      depth->data[i] = (zn > 0.0 && zn <= o.tof_max_depth_m) ? static_cast<float>(zn) : 0.0f;
    }
  }
}

}  // namespace

const char* NoiseModelName(NoiseModel model) {
  switch (model) {
    case NoiseModel::kNone: return "none";
    case NoiseModel::kKinect1: return "kinect1";
    case NoiseModel::kTof: return "tof";
  }
  return "none";
}

Status ParseNoiseModel(const std::string& name, NoiseModel* model) {
  for (NoiseModel m : {NoiseModel::kNone, NoiseModel::kKinect1, NoiseModel::kTof}) {
    if (name == NoiseModelName(m)) {
      *model = m;
      return Status::Ok();
    }
  }
  return Status::Error("unknown noise model '" + name + "' (valid: none, kinect1, tof)");
}

bool SensorNoiseOptions::IsValid(std::string* error) const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto probability = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  if (!positive(kinect_baseline_m)) return Invalid(error, "kinect_baseline_m must be positive");
  if (!positive(kinect_focal_px_at_640))
    return Invalid(error, "kinect_focal_px_at_640 must be positive");
  if (!(std::isfinite(kinect_sigma_z_coefficient) && kinect_sigma_z_coefficient >= 0.0))
    return Invalid(error, "kinect_sigma_z_coefficient must be >= 0");
  if (!positive(kinect_disparity_step_px))
    return Invalid(error, "kinect_disparity_step_px must be positive");
  if (!probability(kinect_edge_dropout))
    return Invalid(error, "kinect_edge_dropout must be in [0, 1]");
  if (!(kinect_min_depth_m >= 0.0 && kinect_max_depth_m > kinect_min_depth_m))
    return Invalid(error, "need 0 <= kinect_min_depth_m < kinect_max_depth_m");
  if (!(std::isfinite(tof_sigma_at_half_metre_m) && tof_sigma_at_half_metre_m >= 0.0))
    return Invalid(error, "tof_sigma_at_half_metre_m must be >= 0");
  if (!probability(tof_flying_probability))
    return Invalid(error, "tof_flying_probability must be in [0, 1]");
  if (!positive(tof_max_depth_m)) return Invalid(error, "tof_max_depth_m must be positive");
  if (!positive(edge_jump_m)) return Invalid(error, "edge_jump_m must be positive");
  return true;
}

void ApplySensorNoise(const SensorNoiseOptions& options, const Camera& camera, uint64_t seed,
                      int frame, DepthImage* depth) {
  GH_CHECK(depth != nullptr, "depth is null");
  std::string error;
  GH_CHECK(options.IsValid(&error), "sensor noise options: " + error);
  GH_CHECK(depth->width == camera.width && depth->height == camera.height,
           "depth size differs from the camera");
  SynthRandom rng(SynthRandom::Mix(seed, 0x6e6f697365ull + static_cast<uint64_t>(frame)));
  switch (options.model) {
    case NoiseModel::kNone: return;
    case NoiseModel::kKinect1: ApplyKinect1(options, camera, &rng, depth); return;
    case NoiseModel::kTof: ApplyTof(options, &rng, depth); return;
  }
}

bool ColorNoiseOptions::IsValid(std::string* error) const {
  if (!(sigma >= 0.0 && sigma <= 100.0)) return Invalid(error, "colour noise: sigma must be in [0, 100] (8-bit levels)");
  if (!(blur_sigma_px >= 0.0 && blur_sigma_px <= 20.0))
    return Invalid(error, "colour noise: blur_sigma_px must be in [0, 20]");
  return true;
}

void ApplyColorNoise(const ColorNoiseOptions& options, uint64_t seed, int frame, int view, ColorImage* image) {
  GH_CHECK(image != nullptr, "image is null");
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  if (image->empty()) return;
  if (options.blur_sigma_px > 0.0) {
    cv::Mat m(image->height, image->width, CV_8UC3, image->data.data());
    cv::GaussianBlur(m, m, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px, cv::BORDER_REPLICATE);
  }
  if (options.sigma <= 0.0) return;
  SynthRandom rng(SynthRandom::Mix(SynthRandom::Mix(seed, 0x636e6f697365ull + static_cast<uint64_t>(frame)),
                                   static_cast<uint64_t>(view)));
  auto noisy = [&](uint8_t v) {
    return static_cast<uint8_t>(std::clamp(std::lround(v + options.sigma * rng.Gaussian()), 0L, 255L));
  };
  for (Rgb& p : image->data) p = {noisy(p.r), noisy(p.g), noisy(p.b)};
}

uint64_t SynthRandom::Mix(uint64_t seed, uint64_t stream) {
  uint64_t z = seed * 0x9e3779b97f4a7c15ull + stream * 0xbf58476d1ce4e5b9ull + 0x94d049bb133111ebull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

uint64_t SynthRandom::Next() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double SynthRandom::Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

double SynthRandom::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

double SynthRandom::Gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Marsaglia's polar method: two normals per accepted pair, no trigonometry.
  double u, v, r2;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    r2 = u * u + v * v;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double k = std::sqrt(-2.0 * std::log(r2) / r2);
  spare_ = v * k;
  has_spare_ = true;
  return u * k;
}

}  // namespace gausshand
