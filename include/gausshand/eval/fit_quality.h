// Fit quality without ground truth (`gausshand eval --fit-quality`): how well a tracked hand
// explains its depth frame, with the two measures model-based trackers report on real data
// (Tagliasacchi et al., "Robust Articulated-ICP for Real-Time Hand Tracking", SGP 2015):
//
// - E3D: the mean distance (mm) of the hand's depth points to the posed hand's surface;
// - E2D: the disagreement of the hand's rendered silhouette and the segmented hand in the
//   image: the fraction of pixels in one and not the other (of those in either), and the
//   mean distance (pixels) of the model's pixels to the data silhouette (0 inside it) and
//   of the data's pixels to the model silhouette.
//
// The posed surface is built from what poses.jsonl carries, so that it works for any
// tracker's output: the 26 joints with their radii (OpenXR: the distance from the joint to
// the skin) as a sphere mesh (Tkach et al. 2016), i.e. a capsule along every bone whose
// radius runs linearly between its joints' radii, and the palm as sphere-triangles between
// the four finger metacarpals' bases and knuckles. Both the distances and the silhouette
// use the same dense set of spheres sampled on it (every `sample_spacing_m`).
//
// The hand's depth points are the segmentation (image/segmentation.h) of the frame with the
// forearm cut at the tracked wrist: the blob found is the data's own, not the tracked pose's,
// so a pose fitted to the wrong object scores badly. The record's joints (world frame, as
// poses.jsonl) are moved into the depth camera's frame first (skeleton/frames.h).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

struct FitQualityOptions {
  SegmentationOptions segmentation;
  double sample_spacing_m = 0.002;  // spheres along bones and across the palm
  bool IsValid(std::string* error) const;
};

// A sphere of the sampled hand surface (in the frame of the joints it was sampled from).
struct SurfaceSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// The sampled sphere mesh of a hand given its 26 joints and radii (metres).
std::vector<SurfaceSphere> SampleHandSurface(const std::array<Eigen::Vector3d, kNumJoints>& joints,
                                             const std::array<double, kNumJoints>& radii,
                                             double spacing_m);

struct FitQualityFrame {
  int frame = 0;
  bool scored = false;    // a tracked hand and a segmented hand
  std::string note;       // why not scored
  int data_pixels = 0;    // segmented hand pixels (valid depth)
  int model_pixels = 0;   // rendered model silhouette pixels
  double e3d_mm = 0.0;    // mean |distance| of the data points to the surface
  double e2d_disagreement = 0.0;  // |data xor model| / |data or model|
  double e2d_model_to_data_px = 0.0;  // mean over model pixels of the distance to data
  double e2d_data_to_model_px = 0.0;  // mean over data pixels of the distance to the model
};

struct FitQualityReport {
  std::vector<FitQualityFrame> frames;
  int scored_frames = 0;
  // Means over scored frames (NaN when none).
  double mean_e3d_mm = 0.0;
  double mean_e2d_disagreement = 0.0;
  double mean_e2d_model_to_data_px = 0.0;
  double mean_e2d_data_to_model_px = 0.0;
};

// Scores one frame's first tracked hand (`record` may have none: not scored, not an error).
// Errors only for an invalid frame or options.
Status EvaluateFitQuality(const Frame& frame, const PoseRecord& record,
                          const FitQualityOptions& options, FitQualityFrame* out);

// Means over the scored frames of `report.frames` (fills the other fields).
void SummarizeFitQuality(FitQualityReport* report);

// Scores every frame of the sequence `reader` has open against the record of the same
// frame number in `records` (poses.jsonl, frame order): a frame without a record is not
// scored, its note says so with `records_name`. Fills `report` (SummarizeFitQuality
// included). Errors for a frame that cannot be read or invalid options.
Status EvaluateSequenceFitQuality(const SequenceReader& reader, const std::vector<PoseRecord>& records,
                                  const std::string& records_name, const FitQualityOptions& options,
                                  FitQualityReport* report);

// report.json text: e3d_mm, e2d {disagreement, model_to_data_px, data_to_model_px},
// scored_frames, frames, and per_frame [{frame, scored, e3d_mm, e2d_disagreement, ...}].
std::string FitQualityReportJson(const FitQualityReport& report);

}  // namespace gausshand
