// A hand model: skeleton proportions (a SkeletonDefinition) dressed in 3D Gaussians, either
// isotropic (SoG: S = s^2 I) or anisotropic (SAG: S = R diag(a, b, c)^2 R^T), each attached
// to a bone with a fixed offset and carrying its hand-part id and a colour. Stored as JSON
// (docs/model_format.md); the shipped defaults are models/hand_sog.json and
// models/hand_sag.json, proportioned like the WebXR generic hand.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/core/status.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

enum class GaussianKind { kIsotropic, kAnisotropic };

struct ModelGaussian {
  int bone = 0;                                      // skeleton bone 0..19
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // mean in the bone frame, metres
  double sigma = 0.01;                               // isotropic standard deviation, metres
  Eigen::Vector3d axes = Eigen::Vector3d::Constant(0.01);  // anisotropic std devs, metres
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // bone_from_gaussian
  int part = 2;                                      // hand-part id (core/parts.h)
  Eigen::Vector3d color = Eigen::Vector3d(0.85, 0.65, 0.55);  // RGB in [0, 1]

  // Covariance in the bone frame (isotropic: sigma^2 I).
  Eigen::Matrix3d CovarianceInBone(GaussianKind kind) const;
};

struct HandModel {
  std::string name = "hand";
  GaussianKind kind = GaussianKind::kIsotropic;
  SkeletonDefinition skeleton;
  std::vector<ModelGaussian> gaussians;
  std::array<double, kNumJoints> joint_radii = DefaultJointRadii();

  // Checks the skeleton, every Gaussian (bone range, positive finite sizes, unit rotation,
  // part id, colour in [0, 1]) and radii; the message names the field.
  bool IsValid(std::string* error) const;
};

// Reads a model file; the error names the file and the offending field.
Status LoadHandModel(const std::string& path, HandModel* model);
// Same, from JSON text; `source` names it in errors (fuzzing, tests).
Status ParseHandModel(const std::string& json_text, const std::string& source, HandModel* model);
// Writes atomically; Save then Load reproduces the model exactly (doubles round-trip).
Status SaveHandModel(const std::string& path, const HandModel& model);
std::string SerializeHandModel(const HandModel& model);

// Mirror image (right <-> left): skeleton mirrored, offsets x -> -x, rotations conjugated.
HandModel MirrorModel(const HandModel& model);
// Uniform scale of skeleton and Gaussians.
HandModel ScaleModel(const HandModel& model, double scale);

}  // namespace gausshand
