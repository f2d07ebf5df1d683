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

// A model Gaussian placed in the world by a pose: what projection and the energy consume.
struct WorldGaussian {
  // "World" = the frame of the pose (the skeleton's root frame): for the tracker the depth
  // camera's frame (skeleton/frames.h), not the sequence's world frame.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();        // metres, the pose's frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // metres^2, the pose's frame
  double sigma = 0.0;  // isotropic models: the standard deviation (metres); else 0
  int part = 2;        // hand-part id (core/parts.h)
  int bone = 0;        // skeleton bone it rides on
};

// World-space means and covariances of all Gaussians of `model` in the pose `kinematics`
// (from Skeleton::Compute with the model's skeleton): mean = world_from_bone * offset,
// covariance = R_wb C_bone R_wb^T. `out` is resized to model.gaussians.size() and keeps its
// capacity across calls (no allocation once sized). O(number of Gaussians).
void PoseGaussians(const HandModel& model, const PoseKinematics& kinematics,
                   std::vector<WorldGaussian>* out);

// Rest-pose distance from the wrist joint to the middle fingertip (metres), the usual
// "hand length" of anthropometry.
double WristToMiddleTipLength(const SkeletonDefinition& skeleton);

// Name of a Gaussian kind in model files: "sog" (isotropic) or "sag" (anisotropic).
const char* GaussianKindName(GaussianKind kind);

// Mirror image (right <-> left): skeleton mirrored, offsets x -> -x, rotations conjugated.
HandModel MirrorModel(const HandModel& model);
// Uniform scale of skeleton and Gaussians.
HandModel ScaleModel(const HandModel& model, double scale);
// The model with finger f's phalanges (thumb: proximal and distal; other fingers: proximal,
// intermediate and distal) `factor` times as long: the joint translations between them,
// the fingertip offset, and the positions along the bone axis (z) of the Gaussians on
// them. The finger's thickness (Gaussian sizes, offsets across the bone) and joint radii
// are kept. factor 1 returns the model unchanged.
HandModel ScaleFingerModel(const HandModel& model, int finger, double factor);

}  // namespace gausshand
