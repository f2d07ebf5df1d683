// Frames rendered from the shipped WebXR hand mesh (synth, noise-free, with a forearm) along
// a motion, with the shipped SoG model, for the tracker's tests.
#pragma once

#include <string>
#include <vector>

#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "support/test_paths.h"

namespace gausshand::testing {

struct MeshScene {
  bool ok = false;
  std::string error;              // why not ok (shipped files missing)
  HandModel model;                // models/hand_sog.json
  std::vector<Frame> frames;
  std::vector<HandJoints> truth;  // of the mesh's skeleton
  std::vector<Dofs> truth_dofs;
};

// Frames `first` .. `first + count - 1` of `motion` (seed `seed`).
inline MeshScene MakeMeshScene(const std::string& motion_name, uint64_t seed, int first, int count) {
  MeshScene s;
  const std::string models = testing_support::ModelsDir();
  Status st = LoadHandModel(models + "/hand_sog.json", &s.model);
  HandMesh mesh;
  if (st.ok()) st = LoadHandMesh(DefaultHandMeshPath(models, Handedness::kRight), &mesh);
  HandScene hand;
  if (st.ok()) st = HandScene::Create(mesh, HandSceneOptions(), &hand);
  MotionGenerator motion;
  MotionOptions mo;
  mo.motion = motion_name;
  mo.seed = seed;
  if (st.ok()) st = MotionGenerator::Create(hand.skeleton(), mo, &motion);
  if (!st.ok()) {
    s.error = st.message();
    return s;
  }
  for (int f = 0; f < count; ++f) {
    const Dofs dofs = motion.Sample(first + f).dofs;
    PosedScene posed;
    hand.Pose(dofs, false, &posed);
    RenderBuffers buffers;
    Frame frame;
    frame.index = f;
    frame.time_s = f / 30.0;
    hand.Render(frame.depth_camera, posed, nullptr, &buffers);
    frame.depth = buffers.raster.depth;
    s.frames.push_back(frame);
    s.truth.push_back(ComputeJoints(hand.skeleton(), dofs));
    s.truth_dofs.push_back(dofs);
  }
  s.ok = true;
  return s;
}

}  // namespace gausshand::testing
