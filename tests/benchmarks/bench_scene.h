// Shared scene of the tracking benchmarks: the shipped SoG (or SAG) model ray-cast with a
// forearm along a smooth hand motion (tests/tracker/testing.h), 320x240, the Dexter 1
// intrinsics. Deterministic.
#pragma once

#include <string>
#include <vector>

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
  const Dofs base = testing::FacingPose(s.model.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  for (int f = 0; f < n; ++f) {
    const double t = f / 30.0;
    Dofs d = base;
    d[0] += 0.03 * std::sin(2.0 * t);
    d[2] += 0.02 * std::sin(1.3 * t);
    d.segment<3>(3) = LeftIncrement(base.segment<3>(3), Eigen::Vector3d(0.0, 0.25 * std::sin(1.5 * t), 0.1 * t));
    for (int k = 1; k < kNumFingers; ++k) {
      d[6 + 4 * k] += 0.5 * std::sin(2.5 * t + k) * std::sin(2.5 * t + k);
      d[8 + 4 * k] += 0.4 * std::sin(2.5 * t + k) * std::sin(2.5 * t + k);
    }
    s.truth.push_back(d);
    Frame frame;
    frame.index = f;
    frame.time_s = t;
    frame.depth = testing::RenderModelDepth(s.model, d, frame.depth_camera, 1.3, /*forearm=*/true);
    s.frames.push_back(frame);
  }
  return s;
}

}  // namespace gausshand::bench
