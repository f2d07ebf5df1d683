#include "gausshand/skeleton/skeleton.h"

#include <cmath>
#include <limits>

#include "gausshand/core/rotation.h"
#include "gausshand/core/status.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {
namespace {

constexpr double kDeg = M_PI / 180.0;

// DOF -> driven bone, -1 for global DOFs.
constexpr std::array<int, kNumDofs> kBoneOfDof = {
    -1, -1, -1, -1, -1, -1,  // global
    1,  1,  2,  3,           // thumb: CMC flex, CMC abd, MCP, IP
    5,  5,  6,  7,           // index: MCP flex, MCP abd, PIP, DIP
    9,  9,  10, 11,          // middle
    13, 13, 14, 15,          // ring
    17, 17, 18, 19};         // little

constexpr std::array<int, kNumBones> kParent = {-1, 0, 1, 2,  0, 4,  5,  6,  0,  8,
                                                9,  10, 0, 12, 13, 14, 0, 16, 17, 18};

// Is DOF k an abduction DOF (rotation about local Y)?
bool IsAbduction(int k) { return k >= 6 && ((k - 6) % 4) == 1; }

// For each bone, the finger DOFs acting on it in application order (abduction first), or
// none. Bone b's local transform is rest * R_y(abduction) * R_x(-flexion).
struct BoneDofs {
  int flexion = -1;
  int abduction = -1;
};

std::array<BoneDofs, kNumBones> MakeBoneDofs() {
  std::array<BoneDofs, kNumBones> out;
  for (int k = 6; k < kNumDofs; ++k) {
    if (IsAbduction(k)) out[kBoneOfDof[k]].abduction = k;
    else out[kBoneOfDof[k]].flexion = k;
  }
  return out;
}
const std::array<BoneDofs, kNumBones> kBoneDofs = MakeBoneDofs();

// The WebXR generic hand (right.glb of @webxr-input-profiles/assets 1.0.20, MIT, (c) 2019
// Amazon): joint translations and rotations [x, y, z, w] in the armature frame, WebXR order.
struct MeshJoint {
  double t[3];
  double q[4];
};
constexpr MeshJoint kWebXrRight[25] = {
    {{0.039126083, 0.055775471, 0.009157167}, {-0.50000006, -0.49999997, -0.5, 0.5}},
    {{0.019968364, 0.019817045, -0.018871333}, {-0.46433008, 0.15825729, -0.20936522, 0.84588325}},
    {{0.004818434, -0.003443180, -0.035798557}, {-0.41826713, 0.03519446, -0.25594497, 0.87080789}},
    {{-0.004585756, -0.027347809, -0.057755366}, {-0.34497184, 0.10874804, -0.20858219, 0.90865934}},
    {{-0.009786000, -0.035902560, -0.068741456}, {-0.34348589, 0.11416632, -0.21483195, 0.90710020}},
    {{0.032062255, 0.026562730, -0.001005583}, {-0.48021170, -0.45485908, -0.52194571, 0.53858387}},
    {{0.031809624, -0.032773264, -0.014393509}, {-0.54257959, -0.46369508, -0.50293058, 0.48749888}},
    {{0.028575610, -0.077979051, -0.012864758}, {-0.53727204, -0.48695558, -0.50762016, 0.46533319}},
    {{0.026357045, -0.102144584, -0.011534457}, {-0.50759655, -0.54228604, -0.46313056, 0.48350978}},
    {{0.026966929, -0.113641992, -0.010267862}, {-0.51251239, -0.54770535, -0.45803511, 0.47702596}},
    {{0.033071972, 0.026669120, 0.005729737}, {-0.46226022, -0.51363504, -0.54177558, 0.47851211}},
    {{0.036582924, -0.035871148, 0.007431264}, {-0.54521209, -0.50149596, -0.50516498, 0.44277990}},
    {{0.032104649, -0.082339995, 0.011797464}, {-0.54773760, -0.51861489, -0.49601379, 0.43010750}},
    {{0.029333308, -0.109580144, 0.014843100}, {-0.48414561, -0.57865345, -0.46407368, 0.46411088}},
    {{0.030362675, -0.121632218, 0.016459547}, {-0.48041087, -0.57643360, -0.46897179, 0.46582747}},
    {{0.033071972, 0.028784944, 0.017254692}, {-0.47071695, -0.58544064, -0.53068399, 0.39250401}},
    {{0.032596778, -0.028918317, 0.026622411}, {-0.55450070, -0.55379438, -0.48806626, 0.38422942}},
    {{0.028241273, -0.070538975, 0.035918269}, {-0.54599327, -0.57863122, -0.49128229, 0.35456869}},
    {{0.024957471, -0.096112408, 0.042349361}, {-0.51223946, -0.57657427, -0.50311887, 0.38992867}},
    {{0.024183854, -0.107796654, 0.044679835}, {-0.51066923, -0.57727073, -0.50577110, 0.38751894}},
    {{0.029706251, 0.021701911, 0.032155741}, {-0.45937493, -0.64296776, -0.53476667, 0.29931882}},
    {{0.025434900, -0.018120367, 0.044211261}, {-0.51802820, -0.58073258, -0.52451807, 0.34536549}},
    {{0.021008838, -0.051627442, 0.051524639}, {-0.51596272, -0.62641855, -0.49963805, 0.30289298}},
    {{0.018154209, -0.070627742, 0.058112063}, {-0.48438122, -0.62121296, -0.50959638, 0.34609377}},
    {{0.017364429, -0.082131483, 0.061088219}, {-0.49810525, -0.63159301, -0.49632388, 0.32656401}},
};

// The ends of the WebXR hand's fingers (thumb first) in their distal bones' frames: the skin
// vertex farthest along each distal phalanx (SkinFingerEnds on right.glb), 21-25 mm from the
// distal joint. The mesh's own tip joints lie about 12 mm short of them, inside the finger;
// gausshand's fingertips are the ends (docs/skeleton.md). tests/mesh/hand_mesh_test.cc checks
// these against the mesh.
constexpr double kWebXrFingerEnds[kNumFingers][3] = {
    {0.000735153, 0.001121492, -0.024759147},
    {0.000226506, 0.000723720, -0.022709487},
    {0.000442993, 0.000973974, -0.024818731},
    {0.000304992, 0.001902741, -0.023528062},
    {0.000172455, 0.000866962, -0.021490056},
};

Eigen::Isometry3d MeshTransform(int webxr_index) {
  const MeshJoint& m = kWebXrRight[webxr_index];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(m.q[3], m.q[0], m.q[1], m.q[2]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(m.t[0], m.t[1], m.t[2]);
  return T;
}

// WebXR index of bone b: WebXR's joints are OpenXR's without the palm.
int WebXrOfBone(int b) { return JointOfBone(b) - 1; }

}  // namespace

const char* HandednessName(Handedness h) { return h == Handedness::kRight ? "right" : "left"; }

const std::array<std::string, kNumDofs>& DofNames() {
  static const std::array<std::string, kNumDofs> names = {
      "tx", "ty", "tz", "rx", "ry", "rz",
      "thumb_cmc_flexion", "thumb_cmc_abduction", "thumb_mcp_flexion", "thumb_ip_flexion",
      "index_mcp_flexion", "index_mcp_abduction", "index_pip_flexion", "index_dip_flexion",
      "middle_mcp_flexion", "middle_mcp_abduction", "middle_pip_flexion", "middle_dip_flexion",
      "ring_mcp_flexion", "ring_mcp_abduction", "ring_pip_flexion", "ring_dip_flexion",
      "little_mcp_flexion", "little_mcp_abduction", "little_pip_flexion", "little_dip_flexion"};
  return names;
}

const std::array<std::string, kNumBones>& BoneNames() {
  static const std::array<std::string, kNumBones> names = {
      "wrist", "thumb_metacarpal", "thumb_proximal", "thumb_distal",
      "index_metacarpal", "index_proximal", "index_intermediate", "index_distal",
      "middle_metacarpal", "middle_proximal", "middle_intermediate", "middle_distal",
      "ring_metacarpal", "ring_proximal", "ring_intermediate", "ring_distal",
      "little_metacarpal", "little_proximal", "little_intermediate", "little_distal"};
  return names;
}

int BoneParent(int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone index out of range");
  return kParent[bone];
}

int BoneOfDof(int dof) {
  GH_CHECK(dof >= 0 && dof < kNumDofs, "dof index out of range");
  return kBoneOfDof[dof];
}

int DistalBone(int finger) {
  GH_CHECK(finger >= 0 && finger < kNumFingers, "finger index out of range");
  return finger == 0 ? 3 : 3 + 4 * finger;
}

bool IsPhalanxBone(int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone out of range");
  if (bone == 0) return false;
  if (bone <= 3) return bone >= 2;  // thumb proximal, distal
  return !IsFingerMetacarpal(bone);
}

DofLimits DefaultDofLimits() {
  // Ranges of motion after Hume et al. 1990 ("Functional range of motion of the joints of
  // the hand", J Hand Surg) and Cobos et al. 2008 (IROS, "Efficient human hand kinematics
  // for manipulation tasks"), widened a little so the tracker can follow hyperextension;
  // measured from the rest pose of the skeleton definition.
  DofLimits l;
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    l.lower[k] = -inf;
    l.upper[k] = inf;
  }
  auto set = [&](int k, double lo_deg, double hi_deg) {
    l.lower[k] = lo_deg * kDeg;
    l.upper[k] = hi_deg * kDeg;
  };
  set(6, -20, 60);   // thumb CMC flexion
  set(7, -15, 60);   // thumb CMC abduction
  set(8, -10, 70);   // thumb MCP flexion
  set(9, -15, 90);   // thumb IP flexion
  for (int f = 1; f < kNumFingers; ++f) {
    const int k = FingerDof(f);
    set(k + 0, -20, 90);   // MCP flexion
    set(k + 1, -20, 20);   // MCP abduction
    set(k + 2, 0, 110);    // PIP flexion
    set(k + 3, -5, 90);    // DIP flexion
  }
  return l;
}

bool SkeletonDefinition::IsValid(std::string* error) const {
  for (int b = 0; b < kNumBones; ++b) {
    const BoneDefinition& bone = bones[b];
    if (!bone.parent_from_bone_translation.allFinite())
      return Invalid(error, "bone " + BoneNames()[b] + ": translation is not finite");
    if (!bone.parent_from_bone_rotation.coeffs().allFinite() ||
        std::abs(bone.parent_from_bone_rotation.norm() - 1.0) > 1e-6)
      return Invalid(error, "bone " + BoneNames()[b] + ": rotation is not a unit quaternion");
    if (b > 0 && bone.parent_from_bone_translation.norm() > 0.5)
      return Invalid(error, "bone " + BoneNames()[b] + ": translation longer than 0.5 m");
    if (b > 0 && kParent[b] != 0 && bone.parent_from_bone_translation.norm() < 1e-4)
      return Invalid(error, "bone " + BoneNames()[b] + ": length below 0.1 mm");
  }
  for (int f = 0; f < kNumFingers; ++f) {
    const double len = tip_offsets[f].norm();
    if (!tip_offsets[f].allFinite() || len < 1e-4 || len > 0.2)
      return Invalid(error,
                     "finger " + std::to_string(f) + ": tip offset must be finite, 0.1 mm..20 cm");
  }
  for (int k = 6; k < kNumDofs; ++k) {
    if (!std::isfinite(limits.lower[k]) || !std::isfinite(limits.upper[k]) ||
        limits.lower[k] > limits.upper[k] || limits.upper[k] - limits.lower[k] > 2 * M_PI)
      return Invalid(error,
                     "limits of " + DofNames()[k] + ": need finite lower <= upper within 2 pi");
  }
  return true;
}

SkeletonDefinition DefaultRightHandDefinition() {
  SkeletonDefinition d;
  d.handedness = Handedness::kRight;
  for (int b = 0; b < kNumBones; ++b) {
    Eigen::Isometry3d parent_from_bone;
    if (b == 0) {
      parent_from_bone = Eigen::Isometry3d::Identity();  // the wrist frame is the hand frame
    } else {
      parent_from_bone =
          MeshTransform(WebXrOfBone(kParent[b])).inverse() * MeshTransform(WebXrOfBone(b));
    }
    d.bones[b].parent_from_bone_translation = parent_from_bone.translation();
    d.bones[b].parent_from_bone_rotation = Eigen::Quaterniond(parent_from_bone.linear());
    d.bones[b].parent_from_bone_rotation.normalize();
  }
  for (int f = 0; f < kNumFingers; ++f)
    d.tip_offsets[f] = Eigen::Vector3d(kWebXrFingerEnds[f][0], kWebXrFingerEnds[f][1], kWebXrFingerEnds[f][2]);
  return d;
}

SkeletonDefinition MirrorDefinition(const SkeletonDefinition& in) {
  // Reflection S = diag(-1, 1, 1): translations t -> S t, rotations R -> S R S.
  SkeletonDefinition out = in;
  out.handedness = in.handedness == Handedness::kRight ? Handedness::kLeft : Handedness::kRight;
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  for (auto& bone : out.bones) {
    bone.parent_from_bone_translation = S * bone.parent_from_bone_translation;
    const Eigen::Matrix3d R = S * bone.parent_from_bone_rotation.toRotationMatrix() * S;
    bone.parent_from_bone_rotation = Eigen::Quaterniond(R).normalized();
  }
  for (auto& t : out.tip_offsets) t = S * t;
  return out;
}

SkeletonDefinition ScaleDefinition(const SkeletonDefinition& in, double scale) {
  SkeletonDefinition out = in;
  for (auto& bone : out.bones) bone.parent_from_bone_translation *= scale;
  for (auto& t : out.tip_offsets) t *= scale;
  return out;
}

double HandLength(const SkeletonDefinition& definition) {
  double length = definition.tip_offsets[2].norm();
  for (int b = DistalBone(2); b > 0; b = BoneParent(b)) length += definition.bones[b].parent_from_bone_translation.norm();
  return length;
}

Skeleton::Skeleton(const SkeletonDefinition& definition) : definition_(definition) {
  std::string error;
  GH_CHECK(definition.IsValid(&error), error);
  abduction_sign_ = definition.handedness == Handedness::kRight ? 1.0 : -1.0;
  for (int b = 0; b < kNumBones; ++b) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = definition.bones[b].parent_from_bone_rotation.toRotationMatrix();
    T.translation() = definition.bones[b].parent_from_bone_translation;
    parent_from_bone_rest_[b] = T;
  }
}

void Skeleton::Compute(const Dofs& dofs, PoseKinematics* kin) const {
  GH_CHECK(kin != nullptr, "kinematics output is null");
  Eigen::Isometry3d world_from_root = Eigen::Isometry3d::Identity();
  world_from_root.linear() = ExpSO3(dofs.segment<3>(3));
  world_from_root.translation() = dofs.head<3>();
  for (int k = 0; k < 3; ++k) {
    kin->axis_world[k] = Eigen::Vector3d::Unit(k);
    kin->pivot_world[k] = world_from_root.translation();
    kin->axis_world[3 + k] = Eigen::Vector3d::Unit(k);
    kin->pivot_world[3 + k] = world_from_root.translation();
  }
  for (int b = 0; b < kNumBones; ++b) {
    const int parent = kParent[b];
    const Eigen::Isometry3d world_from_parent =
        parent < 0 ? world_from_root : kin->world_from_bone[parent];
    // world_from_bone = world_from_parent * rest * R_y(s * abd) * R_x(-flex)
    Eigen::Isometry3d T = world_from_parent * parent_from_bone_rest_[b];
    const BoneDofs& bd = kBoneDofs[b];
    if (bd.abduction >= 0) {
      kin->axis_world[bd.abduction] = abduction_sign_ * T.linear().col(1);
      kin->pivot_world[bd.abduction] = T.translation();
      T.linear() = T.linear() *
                   Eigen::AngleAxisd(abduction_sign_ * dofs[bd.abduction], Eigen::Vector3d::UnitY())
                       .toRotationMatrix();
    }
    if (bd.flexion >= 0) {
      kin->axis_world[bd.flexion] = -T.linear().col(0);
      kin->pivot_world[bd.flexion] = T.translation();
      T.linear() =
          T.linear() * Eigen::AngleAxisd(-dofs[bd.flexion], Eigen::Vector3d::UnitX()).toRotationMatrix();
    }
    kin->world_from_bone[b] = T;
  }
}

void Skeleton::PointJacobian(const PoseKinematics& kin, int bone, const Eigen::Vector3d& x,
                             Eigen::Matrix<double, 3, kNumDofs>* J) const {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone index out of range");
  GH_CHECK(J != nullptr, "jacobian output is null");
  J->setZero();
  J->leftCols<3>().setIdentity();
  const Eigen::Vector3d r = x - kin.pivot_world[3];
  // d/d delta of exp(delta) (x - t) + t = -[x - t]_x
  J->block<3, 3>(0, 3) = -Skew(r);
  for (int b = bone; b > 0; b = kParent[b]) {
    const BoneDofs& bd = kBoneDofs[b];
    if (bd.abduction >= 0)
      J->col(bd.abduction) = kin.axis_world[bd.abduction].cross(x - kin.pivot_world[bd.abduction]);
    if (bd.flexion >= 0)
      J->col(bd.flexion) = kin.axis_world[bd.flexion].cross(x - kin.pivot_world[bd.flexion]);
  }
}

Eigen::Vector3d Skeleton::Fingertip(const PoseKinematics& kin, int finger) const {
  return kin.world_from_bone[DistalBone(finger)] * definition_.tip_offsets[finger];
}

Dofs Skeleton::Clamp(const Dofs& dofs) const {
  Dofs out = dofs;
  for (int k = 6; k < kNumDofs; ++k)
    out[k] = std::min(std::max(out[k], definition_.limits.lower[k]), definition_.limits.upper[k]);
  return out;
}

double Skeleton::LimitViolation(const Dofs& dofs, Dofs* gradient) const {
  double e = 0.0;
  if (gradient) gradient->setZero();
  for (int k = 6; k < kNumDofs; ++k) {
    double v = 0.0;
    if (dofs[k] < definition_.limits.lower[k]) v = dofs[k] - definition_.limits.lower[k];
    if (dofs[k] > definition_.limits.upper[k]) v = dofs[k] - definition_.limits.upper[k];
    e += v * v;
    if (gradient) (*gradient)[k] = 2.0 * v;
  }
  return e;
}

Dofs ApplyStep(const Dofs& dofs, const Dofs& step) {
  Dofs out = dofs + step;
  out.segment<3>(3) = LeftIncrement(dofs.segment<3>(3), step.segment<3>(3));
  return out;
}

bool AllFinite(const Dofs& dofs) { return dofs.allFinite(); }

}  // namespace gausshand
