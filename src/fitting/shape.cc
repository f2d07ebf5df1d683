// The shape parameters of a fit (HandShape) and how they change a model (ApplyHandShape).
#include <cmath>

#include "fitting/fitting_internal.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

int ChildBone(int bone) {
  if (bone == 0) return -1;
  for (int c = 1; c < kNumBones; ++c)
    if (BoneParent(c) == bone) return c;
  return -1;
}

int FingerOfDistal(int bone) {
  const int f = FingerOfBone(bone);
  return f >= 0 && DistalBone(f) == bone ? f : -1;
}

Eigen::Vector3d BoneDirection(const SkeletonDefinition& s, int bone) {
  const int child = ChildBone(bone);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (child >= 0)
    v = s.bones[child].parent_from_bone_translation;
  else if (FingerOfDistal(bone) >= 0)
    v = s.tip_offsets[FingerOfDistal(bone)];
  return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
}

int LengthBone(int index) {
  GH_CHECK(index >= 0 && index < kNumLengthBones, "length index out of range");
  return index + 1;
}

double BoneLength(const SkeletonDefinition& skeleton, int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone out of range");
  const int child = ChildBone(bone);
  if (child >= 0) return skeleton.bones[child].parent_from_bone_translation.norm();
  const int finger = FingerOfDistal(bone);
  return finger >= 0 ? skeleton.tip_offsets[finger].norm() : 0.0;
}

int SizeGroupOfBone(int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone out of range");
  if (bone == 0 || bone == 1) return 0;  // wrist, thumb metacarpal
  if (bone <= 3) return 1;               // thumb phalanges
  return IsFingerMetacarpal(bone) ? 0 : 1 + FingerOfBone(bone);  // palm; finger 1..4 -> 2..5
}

double HandShape::TotalLengthFactor(int i) const {
  const int bone = LengthBone(i);
  return length_factors[i] * (IsPhalanxBone(bone) ? finger_factors[FingerOfBone(bone)] : 1.0);
}

Eigen::VectorXd HandShape::ToLogVector() const {
  Eigen::VectorXd v(kNumShapeParameters);
  v[0] = std::log(scale);
  for (int f = 0; f < kNumFingers; ++f) v[1 + f] = std::log(finger_factors[f]);
  for (int i = 0; i < kNumLengthBones; ++i) v[1 + kNumFingers + i] = std::log(length_factors[i]);
  for (int i = 0; i < kNumSizeGroups; ++i)
    v[1 + kNumFingers + kNumLengthBones + i] = std::log(size_factors[i]);
  return v;
}

HandShape HandShape::FromLogVector(const Eigen::VectorXd& v) {
  GH_CHECK(v.size() == kNumShapeParameters, "shape vector has the wrong size");
  HandShape s;
  s.scale = std::exp(v[0]);
  for (int f = 0; f < kNumFingers; ++f) s.finger_factors[f] = std::exp(v[1 + f]);
  for (int i = 0; i < kNumLengthBones; ++i) s.length_factors[i] = std::exp(v[1 + kNumFingers + i]);
  for (int i = 0; i < kNumSizeGroups; ++i)
    s.size_factors[i] = std::exp(v[1 + kNumFingers + kNumLengthBones + i]);
  return s;
}

bool HandShape::IsValid(std::string* error) const {
  auto ok = [](double x) { return std::isfinite(x) && x >= 0.3 && x <= 3.0; };
  if (!ok(scale)) return Invalid(error, "scale must be in [0.3, 3]");
  for (int f = 0; f < kNumFingers; ++f)
    if (!ok(finger_factors[f]))
      return Invalid(error, "finger factor " + std::to_string(f) + " must be in [0.3, 3]");
  for (int i = 0; i < kNumLengthBones; ++i)
    if (!ok(TotalLengthFactor(i)))
      return Invalid(
          error, "total length factor of " + BoneNames()[LengthBone(i)] + " must be in [0.3, 3]");
  for (int i = 0; i < kNumLengthBones; ++i)
    if (!ok(length_factors[i]))
      return Invalid(error,
                     "length factor of " + BoneNames()[LengthBone(i)] + " must be in [0.3, 3]");
  for (int i = 0; i < kNumSizeGroups; ++i)
    if (!ok(size_factors[i]))
      return Invalid(error, "size factor " + std::to_string(i) + " must be in [0.3, 3]");
  return true;
}

HandModel ApplyHandShape(const HandModel& base, const HandShape& shape) {
  std::string error;
  GH_CHECK(shape.IsValid(&error), error);
  HandModel out = base;
  SkeletonDefinition& s = out.skeleton;
  const double k = shape.scale;
  for (int b = 0; b < kNumBones; ++b) s.bones[b].parent_from_bone_translation *= k;
  for (auto& t : s.tip_offsets) t *= k;
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int bone = LengthBone(i);
    const int child = ChildBone(bone);
    const double factor = shape.TotalLengthFactor(i);
    if (child >= 0)
      s.bones[child].parent_from_bone_translation *= factor;
    else
      s.tip_offsets[FingerOfDistal(bone)] *= factor;
  }
  for (ModelGaussian& g : out.gaussians) {
    const Eigen::Vector3d u = BoneDirection(base.skeleton, g.bone);
    const int li = LengthIndexOfBone(g.bone);
    const double along_factor = li >= 0 ? shape.TotalLengthFactor(li) : 1.0;
    const double along = u.dot(g.offset);
    g.offset = k * (g.offset + (along_factor - 1.0) * along * u);
    const double size = k * shape.size_factors[SizeGroupOfBone(g.bone)];
    g.sigma *= size;
    g.axes *= size;
  }
  for (int j = 0; j < kNumJoints; ++j)
    out.joint_radii[j] *= k * shape.size_factors[SizeGroupOfBone(BoneOfJoint(j))];
  return out;
}

}  // namespace gausshand
