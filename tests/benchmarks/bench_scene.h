// Shared scene of the tracking benchmarks: the shipped SoG (or SAG) model ray-cast with a
// forearm along a smooth hand motion (tests/tracker/testing.h), 320x240, the Dexter 1
// intrinsics. Deterministic.
#pragma once

#include <string>
#include <vector>

#include "bench_check.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"
#include "tracker/testing.h"

namespace gausshand::bench {

struct BenchSequence {
  HandModel model;
  std::vector<Dofs> truth;
  std::vector<Frame> frames;
};

inline BenchSequence MakeBenchSequence(const std::string& model_file, int n) {
  BenchSequence s;
  const std::string path = testing_support::ModelsDir() + "/" + model_file;
  if (!LoadHandModel(path, &s.model).ok()) s.model = testing::MakeTestSogModel();
  testing::RenderWavingFrames(s.model, s.model, n, &s.truth, &s.frames);
  return s;
}

// The first frame's hand (the nearest blob) and its image Gaussians.
inline void FirstFrameData(const BenchSequence& s, HandSegmentation* seg, ImageGaussians* img,
                           const QuadtreeOptions& quadtree = QuadtreeOptions()) {
  RequireOk(SegmentHand(s.frames[0].depth, s.frames[0].depth_camera, testing::NearestBlobOptions(), nullptr, seg));
  DecomposeDepth(s.frames[0].depth, *seg, quadtree, img);
}

}  // namespace gausshand::bench
