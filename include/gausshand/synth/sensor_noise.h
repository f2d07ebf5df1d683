// Depth-sensor noise models applied to clean synthetic depth, deterministic per seed.
//
// - kNone: the clean z-buffer.
// - kKinect1: structured light (Microsoft Kinect v1 / PrimeSense). Depth comes from the
//   disparity d = f b / z between the IR camera and a projector b = 7.5 cm to its right
//   (f = 580 px at 640 px width, scaled to the image width). Gaussian noise of constant
//   disparity sigma (so the depth sigma grows with z^2: sigma_z = 1.4e-3 z^2 m, after
//   Khoshelham and Elberink 2012, "Accuracy and resolution of Kinect depth data"), then
//   quantisation to 1/8 pixel of disparity; pixels at depth discontinuities drop out at
//   random, and surfaces the projector cannot see (a band to the left of near objects,
//   as wide as their disparity difference) are holes.
// - kTof: time of flight (e.g. the Creative/SoftKinetic camera of Dexter 1). Gaussian
//   depth noise of 2 mm at 0.5 m growing with z^2, and "flying pixels": at depth edges the
//   return mixes foreground and background, giving depths strewn between the two.
// Invalid pixels are 0 in every model. The random stream depends only on (seed, frame), so
// a frame renders identically whatever the order or thread it is rendered in.
#pragma once

#include <cstdint>
#include <string>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

enum class NoiseModel { kNone, kKinect1, kTof };

// "none", "kinect1", "tof".
const char* NoiseModelName(NoiseModel model);
// Parses a name of NoiseModelName; error lists the valid names.
Status ParseNoiseModel(const std::string& name, NoiseModel* model);

struct SensorNoiseOptions {
  NoiseModel model = NoiseModel::kNone;
  // kinect1
  double kinect_baseline_m = 0.075;
  double kinect_focal_px_at_640 = 580.0;
  double kinect_sigma_z_coefficient = 1.4e-3;  // sigma_z = c z^2 (metres, z in metres)
  double kinect_disparity_step_px = 0.125;     // quantisation of disparity (pixels)
  double kinect_edge_dropout = 0.6;            // probability an edge pixel becomes a hole
  double kinect_min_depth_m = 0.3;             // nearer returns are holes
  double kinect_max_depth_m = 4.0;
  // tof
  double tof_sigma_at_half_metre_m = 0.002;    // sigma_z = this * (z / 0.5 m)^2
  double tof_flying_probability = 0.5;         // an edge pixel becomes a flying pixel
  double tof_max_depth_m = 2.0;
  // Both: a neighbour differing by more than this marks a depth edge (metres).
  double edge_jump_m = 0.02;

  bool IsValid(std::string* error) const;
};

// Applies the noise model in place to `depth` (metres, 0 = invalid) seen by `camera`
// (for the disparity focal length). Preconditions: depth has the camera's size and the
// options are valid (IsValid).
void ApplySensorNoise(const SensorNoiseOptions& options, const Camera& camera, uint64_t seed,
                      int frame, DepthImage* depth);

// Colour camera noise: a Gaussian blur (optics, defocus) and then Gaussian noise per
// channel, independent per pixel (`gausshand synth --color-blur`, `--color-noise`).
struct ColorNoiseOptions {
  double sigma = 0.0;          // noise standard deviation, 8-bit levels (0 = none)
  double blur_sigma_px = 0.0;  // blur standard deviation, pixels (0 = none)
  bool any() const { return sigma > 0.0 || blur_sigma_px > 0.0; }
  bool IsValid(std::string* error) const;
};

// Applies blur then noise in place; the random stream depends only on (seed, frame, view).
// Precondition: valid options.
void ApplyColorNoise(const ColorNoiseOptions& options, uint64_t seed, int frame, int view,
                     ColorImage* image);

// A small counter-based random generator (SplitMix64) shared by the synth module, so that
// results do not depend on the standard library's distributions.
class SynthRandom {
 public:
  explicit SynthRandom(uint64_t seed) : state_(seed) {}
  // Seed for stream `stream` derived from `seed` (hash of both).
  static uint64_t Mix(uint64_t seed, uint64_t stream);
  uint64_t Next();
  double Uniform();                       // [0, 1)
  double Uniform(double lo, double hi);   // [lo, hi)
  double Gaussian();                      // standard normal (Marsaglia polar method)

 private:
  uint64_t state_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace gausshand
