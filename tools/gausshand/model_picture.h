// Pictures of hand models for `gausshand info --picture` and tools/make_models.cc: the
// model's Gaussians (1-sigma ellipses, coloured by hand part) or its skeleton drawn over the skinned
// mesh (flat-shaded triangles with a z-buffer), orthographic, in two views side by side:
// the palm from the front and the hand from the thumb side.
#pragma once

#include <string>

#include "gausshand/core/status.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"

namespace gausshand::cli {

struct ModelPictureOptions {
  int panel_width = 300;   // pixels per view
  int panel_height = 400;
  double fill_alpha = 0.35;  // opacity of the ellipse fills
  std::string title;         // drawn at the top left; empty for none
  // Draw the skeleton instead of the Gaussians: bones between the 26 OpenXR joints, the
  // joints, and each joint's local axes (X red, Y green, Z blue, `axis_length_m` long).
  bool skeleton = false;
  double axis_length_m = 0.012;
};

// Renders `model` in pose `dofs` (global DOFs are ignored: the views are fixed in the wrist
// frame) over `mesh` (may be null: Gaussians only), skinned by the model's skeleton, and
// writes a PNG to `path` atomically. Error names the file.
Status WriteModelPicture(const std::string& path, const HandModel& model, const HandMesh* mesh,
                         const Dofs& dofs, const ModelPictureOptions& options);

// A fist: finger flexions at 90 % of their upper limits, thumb folded over the fingers.
Dofs FistPose(const HandModel& model);

}  // namespace gausshand::cli
