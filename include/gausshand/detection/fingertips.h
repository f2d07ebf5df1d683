// Fingertip and palm detection from the forest's part probabilities (forest.h), as in
// Sridhar et al., "Fast and Robust Hand Tracking Using Detection-Guided Optimization"
// (CVPR 2015): the pixels of each part are back-projected to 3D with the depth camera,
// weighted by their part probability times their surface area, and the densest mode is
// found by mean shift (Comaniciu and Meer 2002). A fingertip is then placed at the far end
// of its tip-part cluster (away from the finger's base part, or the palm) and pushed
// behind the visible surface by a finger radius, so it estimates the OpenXR `*_tip`
// joint rather than the centre of the tip part. The confidence of a detection grows with
// its cluster's probability mass (the area of tip surface seen, in m^2) up to 1.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "gausshand/core/parts.h"
#include "gausshand/core/status.h"
#include "gausshand/forest/forest.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct FingertipDetectionOptions {
  // Mean-shift kernel (Gaussian sigma, metres) for tips and bases, and for the palm.
  double tip_bandwidth_m = 0.012;
  double palm_bandwidth_m = 0.03;
  int max_iterations = 20;
  int max_seeds = 12;  // mean-shift starting points per part
  // Pixels whose probability of the part is below this do not vote for it.
  double min_probability = 0.25;
  // Use every pixel_stride-th pixel in x and y (2: a quarter of the cost, same modes).
  int pixel_stride = 2;
  // Probability mass (m^2 of surface) that gives confidence 1, for tips and the palm.
  double full_tip_mass_m2 = 3.0e-4;
  double full_palm_mass_m2 = 3.0e-3;
  // Detections with lower confidence are dropped (found = false).
  double min_confidence = 0.1;
  // The tip is the mean of the cluster points within this distance of its far end, moved
  // tip_extension_m further along the finger: the far end of the visible points lies short
  // of the end of the finger, where the *_tip joints are (docs/skeleton.md). 10 mm: the
  // correct detections' mean offset along the finger is -9.0 mm without it and -0.5 mm
  // with it on the tuning sequences (synth --motion random --seed 901/902, docs/forest.md).
  double tip_end_band_m = 0.006;
  double tip_extension_m = 0.010;
  // Distances from the visible surface to the joint inside, along the viewing ray.
  double tip_depth_offset_m = 0.007;
  double base_depth_offset_m = 0.008;
  double palm_depth_offset_m = 0.02;
  // The palm part's mode lies towards the wrist from the OpenXR palm joint (the part also
  // covers the heel of the hand): the estimate is moved this far towards the fingers
  // (direction: palm mode -> mean of the detected finger bases, else forearm -> palm).
  double palm_towards_fingers_m = 0.02;
  // Two fingers' tips cannot be at the same place: when the tips of two different fingers
  // are detected closer than this (one finger's tip part labelled on another finger), only
  // the more confident detection is kept (tip and tip centre). 0 disables the test.
  double min_tip_separation_m = 0.012;

  bool IsValid(std::string* error) const;
};

struct PartDetection {
  bool found = false;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // camera frame, metres
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // projection of position_m
  double confidence = 0.0;                               // 0..1
  double mass_m2 = 0.0;                                  // probability-weighted area
  int num_pixels = 0;                                    // pixels in the cluster
};

struct HandDetections {
  std::array<PartDetection, kNumFingers> fingertips;    // estimates of the *_tip joints
  std::array<PartDetection, kNumFingers> tip_centres;   // modes of the tip parts
  std::array<PartDetection, kNumFingers> finger_bases;  // modes of the base parts
  PartDetection palm;                                   // estimate of the palm joint
  PartDetection forearm;                                // centroid of the forearm part
  // Unit normal of the palm surface, pointing towards the camera (valid with the palm).
  Eigen::Vector3d palm_normal = Eigen::Vector3d(0, 0, -1);
  int NumFingertips() const;
};

// Detects the palm, up to five labelled fingertips and the finger bases in `part_map`
// (from RandomForest::Classify on `depth`, metres). Errors: size mismatch, bad options.
// A frame with no hand gives a summary with nothing found (not an error).
Status DetectHandParts(const DepthImage& depth, const Camera& camera, const PartMap& part_map,
                       const FingertipDetectionOptions& options, HandDetections* detections);

}  // namespace gausshand
