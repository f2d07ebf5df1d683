// gausshand_make_models: fits the shipped default hand models (models/hand_sog.json and
// models/hand_sag.json) to the WebXR generic hand mesh, deterministically, and optionally
// draws them (docs/images/model_*_{rest,fist}.png). See docs/model_format.md.
//
//   gausshand_make_models --mesh models/webxr-generic-hand/right.glb --out models
//                         --pictures docs/images
//
// The skeleton is DefaultRightHandDefinition() (the mesh's own joints). Each mesh vertex
// belongs to its most heavily weighted bone and carries a third of the area of its
// triangles. Gaussians:
//  - palm (wrist and the four finger metacarpals, vertices on the wrist's hand side):
//    area-weighted k-means in the palm plane (wrist frame x, z) from a fixed grid; each
//    cluster's centroid is the mean, attached to the palm bone most of its vertices ride on;
//  - fingers: each phalanx (and the thumb metacarpal) is cut into k equal slices along the
//    bone; a slice's area-weighted centroid is the mean.
// Sizes: SoG sigma = RMS distance of the slice's vertices from the bone axis through the
// centroid (the finger's radius); palm sigma = the cluster's half thickness. SAG axes are
// the principal directions of the vertex covariance with semi-axes = half the 5-95 %
// extent along each (a tube's radius and half length, a slab's half thickness).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "gausshand/core/file_util.h"
#include "gausshand/core/parts.h"
#include "gausshand/core/statistics.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"
#include "model_picture.h"

namespace gausshand {
namespace {

const Eigen::Vector3d kSkinColor(0.87, 0.68, 0.57);

struct Sample {
  Eigen::Vector3d x_wrist;  // rest position, wrist frame
  double area;              // weight
  int bone;                 // main bone
};

std::vector<Sample> Samples(const HandMesh& mesh) {
  std::vector<Sample> s(mesh.positions.size());
  for (size_t v = 0; v < s.size(); ++v) {
    s[v].x_wrist = mesh.positions[v].cast<double>();
    s[v].area = 0.0;
    s[v].bone = mesh.bones[v][0];
  }
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = s[t[0]].x_wrist, b = s[t[1]].x_wrist, c = s[t[2]].x_wrist;
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) s[t[k]].area += area / 3.0;
  }
  return s;
}

int PartOfBone(int bone) {
  if (bone == 0) return kPartPalm;
  if (bone <= 3) return bone == 3 ? kPartThumbTip : kPartThumbBase;
  const int finger = FingerOfBone(bone);
  const int k = (bone - 4) % 4;
  if (k == 0) return kPartPalm;
  return k == 1 ? BasePart(finger) : TipPart(finger);
}

bool IsPalmBone(int bone) { return bone == 0 || IsFingerMetacarpal(bone); }

// Length vector of a bone (its child joint or tip, in the bone frame).
Eigen::Vector3d BoneVector(const SkeletonDefinition& d, int bone) {
  for (int f = 0; f < kNumFingers; ++f)
    if (DistalBone(f) == bone) return d.tip_offsets[f];
  for (int c = 0; c < kNumBones; ++c)
    if (BoneParent(c) == bone) return d.bones[c].parent_from_bone_translation;
  return Eigen::Vector3d(0, 0, -0.01);
}

struct Cluster {
  int bone = 0;  // bone the Gaussian rides on
  Eigen::Vector3d mean_bone = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_bone = Eigen::Matrix3d::Zero();  // area-weighted covariance
  std::vector<Eigen::Vector3d> points_bone;
  std::vector<double> weights;
  Eigen::Vector3d axis_bone = Eigen::Vector3d::UnitZ();  // finger axis (unit), for SoG radius
  bool palm = false;
  int part = -1;  // >= 0: overrides the bone's part
};

void Finish(Cluster* c) {
  double w = 0.0;
  c->mean_bone.setZero();
  for (size_t i = 0; i < c->points_bone.size(); ++i) {
    c->mean_bone += c->weights[i] * c->points_bone[i];
    w += c->weights[i];
  }
  c->mean_bone /= w;
  c->cov_bone.setZero();
  for (size_t i = 0; i < c->points_bone.size(); ++i) {
    const Eigen::Vector3d d = c->points_bone[i] - c->mean_bone;
    c->cov_bone += c->weights[i] * d * d.transpose();
  }
  c->cov_bone /= w;
}

std::vector<Cluster> FingerClusters(const std::vector<Sample>& samples,
                                    const std::array<Eigen::Isometry3d, kNumBones>& rest,
                                    const SkeletonDefinition& def, int bone, int slices) {
  const Eigen::Vector3d axis_vec = BoneVector(def, bone);
  const double length = axis_vec.norm();
  const Eigen::Vector3d axis = axis_vec / length;
  std::vector<Cluster> out(slices);
  for (Cluster& c : out) {
    c.bone = bone;
    c.axis_bone = axis;
  }
  const Eigen::Isometry3d bone_from_wrist = rest[bone].inverse();
  for (const Sample& s : samples) {
    if (s.bone != bone) continue;
    const Eigen::Vector3d p = bone_from_wrist * s.x_wrist;
    const double t = p.dot(axis) / length;
    const int k = std::clamp(static_cast<int>(std::floor(t * slices)), 0, slices - 1);
    out[k].points_bone.push_back(p);
    out[k].weights.push_back(s.area);
  }
  for (Cluster& c : out) Finish(&c);
  return out;
}

std::vector<Cluster> PalmClusters(const std::vector<Sample>& samples,
                                  const std::array<Eigen::Isometry3d, kNumBones>& rest, int k_rows,
                                  int k_cols) {
  // Palm vertices on the hand side of the wrist joint (wrist frame z <= small margin).
  std::vector<const Sample*> palm;
  for (const Sample& s : samples)
    if (IsPalmBone(s.bone) && s.x_wrist.z() <= 0.005) palm.push_back(&s);
  Eigen::AlignedBox2d box;
  for (const Sample* s : palm) box.extend(Eigen::Vector2d(s->x_wrist.x(), s->x_wrist.z()));
  std::vector<Eigen::Vector2d> centres;
  for (int r = 0; r < k_rows; ++r)
    for (int c = 0; c < k_cols; ++c)
      centres.push_back(box.min() + box.sizes().cwiseProduct(
                                        Eigen::Vector2d((c + 0.5) / k_cols, (r + 0.5) / k_rows)));
  const int K = static_cast<int>(centres.size());
  std::vector<int> label(palm.size(), 0);
  for (int iter = 0; iter < 50; ++iter) {
    for (size_t i = 0; i < palm.size(); ++i) {
      const Eigen::Vector2d q(palm[i]->x_wrist.x(), palm[i]->x_wrist.z());
      double best = 1e9;
      for (int k = 0; k < K; ++k) {
        const double d = (q - centres[k]).squaredNorm();
        if (d < best) {
          best = d;
          label[i] = k;
        }
      }
    }
    std::vector<Eigen::Vector2d> sum(K, Eigen::Vector2d::Zero());
    std::vector<double> w(K, 0.0);
    for (size_t i = 0; i < palm.size(); ++i) {
      sum[label[i]] += palm[i]->area * Eigen::Vector2d(palm[i]->x_wrist.x(), palm[i]->x_wrist.z());
      w[label[i]] += palm[i]->area;
    }
    for (int k = 0; k < K; ++k)
      if (w[k] > 0) centres[k] = sum[k] / w[k];
  }
  std::vector<Cluster> out(K);
  for (int k = 0; k < K; ++k) {
    // The palm bone most of the cluster's area rides on.
    std::array<double, kNumBones> per_bone{};
    for (size_t i = 0; i < palm.size(); ++i)
      if (label[i] == k) per_bone[palm[i]->bone] += palm[i]->area;
    out[k].bone = static_cast<int>(std::max_element(per_bone.begin(), per_bone.end()) - per_bone.begin());
    out[k].palm = true;
    const Eigen::Isometry3d bone_from_wrist = rest[out[k].bone].inverse();
    for (size_t i = 0; i < palm.size(); ++i) {
      if (label[i] != k) continue;
      out[k].points_bone.push_back(bone_from_wrist * palm[i]->x_wrist);
      out[k].weights.push_back(palm[i]->area);
    }
    out[k].axis_bone = bone_from_wrist.linear() * Eigen::Vector3d::UnitY();  // palm normal
    Finish(&out[k]);
  }
  return out;
}

// The stub of the forearm beyond the wrist joint (wrist frame z > 5 mm): one Gaussian of
// part "forearm" on the wrist bone, so consumers can keep or drop it by part id.
Cluster ForearmCluster(const std::vector<Sample>& samples) {
  Cluster c;
  c.bone = 0;
  c.part = kPartForearm;
  c.axis_bone = Eigen::Vector3d::UnitZ();
  for (const Sample& s : samples) {
    if (!IsPalmBone(s.bone) || s.x_wrist.z() <= 0.005) continue;
    c.points_bone.push_back(s.x_wrist);
    c.weights.push_back(s.area);
  }
  Finish(&c);
  return c;
}

ModelGaussian Isotropic(const Cluster& c) {
  ModelGaussian g;
  g.bone = c.bone;
  g.offset = c.mean_bone;
  double sum = 0.0, w = 0.0;
  for (size_t i = 0; i < c.points_bone.size(); ++i) {
    const Eigen::Vector3d d = c.points_bone[i] - c.mean_bone;
    // Fingers: distance from the axis through the centroid; palm: along the palm normal.
    const double r2 = c.palm ? std::pow(d.dot(c.axis_bone), 2)
                             : (d - d.dot(c.axis_bone) * c.axis_bone).squaredNorm();
    sum += c.weights[i] * r2;
    w += c.weights[i];
  }
  g.sigma = std::sqrt(sum / w);
  if (c.palm) {
    // Half thickness, but no smaller than a third of the cluster's in-plane spread.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.cov_bone);
    g.sigma = std::max(g.sigma, std::sqrt(es.eigenvalues()[2]) / 1.5);
  }
  g.part = PartOfBone(c.bone);
  g.color = kSkinColor;
  return g;
}

ModelGaussian Anisotropic(const Cluster& c) {
  ModelGaussian g;
  g.bone = c.bone;
  g.offset = c.mean_bone;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.cov_bone);
  // Columns: principal directions, largest first; signs fixed for determinism.
  Eigen::Matrix3d R;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d e = es.eigenvectors().col(2 - a);
    const int big = e.cwiseAbs().maxCoeff() == std::abs(e.x()) ? 0
                    : e.cwiseAbs().maxCoeff() == std::abs(e.y()) ? 1 : 2;
    if (e[big] < 0) e = -e;
    R.col(a) = e;
  }
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  for (int a = 0; a < 3; ++a) {
    std::vector<std::pair<double, double>> proj;
    for (size_t i = 0; i < c.points_bone.size(); ++i)
      proj.push_back({(c.points_bone[i] - c.mean_bone).dot(R.col(a)), c.weights[i]});
    g.axes[a] = 0.5 * (WeightedQuantile(proj, 0.95) - WeightedQuantile(proj, 0.05));
  }
  g.rotation = Eigen::Quaterniond(R).normalized();
  g.part = PartOfBone(c.bone);
  g.color = kSkinColor;
  return g;
}

struct Layout {
  int forearm;  // 0 or 1
  int palm_rows, palm_cols;
  int thumb_metacarpal, thumb_proximal, thumb_distal;
  int finger_proximal, finger_intermediate, finger_distal;
};

HandModel Fit(const HandMesh& mesh, GaussianKind kind, const Layout& layout, const std::string& name) {
  HandModel m;
  m.name = name;
  m.kind = kind;
  m.skeleton = DefaultRightHandDefinition();
  const std::vector<Sample> samples = Samples(mesh);
  std::vector<Cluster> clusters =
      PalmClusters(samples, mesh.rest_world_from_bone, layout.palm_rows, layout.palm_cols);
  if (layout.forearm) clusters.push_back(ForearmCluster(samples));
  auto add = [&](int bone, int slices) {
    for (const Cluster& c : FingerClusters(samples, mesh.rest_world_from_bone, m.skeleton, bone, slices))
      clusters.push_back(c);
  };
  add(1, layout.thumb_metacarpal);
  add(2, layout.thumb_proximal);
  add(3, layout.thumb_distal);
  for (int f = 1; f < kNumFingers; ++f) {
    add(FirstBoneOfFinger(f) + 1, layout.finger_proximal);
    add(FirstBoneOfFinger(f) + 2, layout.finger_intermediate);
    add(FirstBoneOfFinger(f) + 3, layout.finger_distal);
  }
  for (const Cluster& c : clusters) {
    m.gaussians.push_back(kind == GaussianKind::kIsotropic ? Isotropic(c) : Anisotropic(c));
    if (c.part >= 0) m.gaussians.back().part = c.part;
  }
  return m;
}

int Run(int argc, char** argv) {
  std::string mesh_path = std::string(GAUSSHAND_SOURCE_MODELS_DIR) + "/webxr-generic-hand/right.glb";
  std::string out_dir = GAUSSHAND_SOURCE_MODELS_DIR;
  std::string pictures;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mesh" && i + 1 < argc) mesh_path = argv[++i];
    else if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--pictures" && i + 1 < argc) pictures = argv[++i];
    else {
      std::fprintf(stderr, "usage: gausshand_make_models [--mesh right.glb] [--out DIR] [--pictures DIR]\n");
      return 2;
    }
  }
  HandMesh mesh;
  Status s = LoadHandMesh(mesh_path, &mesh);
  if (!s.ok()) {
    std::fprintf(stderr, "gausshand_make_models: %s\n", s.message().c_str());
    return 1;
  }
  if (mesh.handedness != Handedness::kRight) {
    std::fprintf(stderr, "gausshand_make_models: %s: need the right-hand mesh\n", mesh_path.c_str());
    return 1;
  }
  // forearm, palm rows x cols, thumb metacarpal/proximal/distal, finger proximal/
  // intermediate/distal: 1 + 6 + 4 + 4 x 5 = 31 isotropic, 1 + 3 + 3 + 4 x 3 = 19 anisotropic.
  const Layout sog_layout{1, 2, 3, 2, 1, 1, 2, 2, 1};
  const Layout sag_layout{1, 1, 3, 1, 1, 1, 1, 1, 1};
  const HandModel sog = Fit(mesh, GaussianKind::kIsotropic, sog_layout, "webxr_generic_hand_sog");
  const HandModel sag = Fit(mesh, GaussianKind::kAnisotropic, sag_layout, "webxr_generic_hand_sag");
  for (const HandModel* m : {&sog, &sag}) {
    const std::string file = out_dir + "/hand_" + GaussianKindName(m->kind) + ".json";
    s = SaveHandModel(file, *m);
    if (!s.ok()) {
      std::fprintf(stderr, "gausshand_make_models: %s\n", s.message().c_str());
      return 1;
    }
    const ModelMeshFit rest = CompareModelToMesh(*m, mesh, Dofs::Zero());
    const ModelMeshFit fist = CompareModelToMesh(*m, mesh, cli::FistPose(*m));
    std::printf("%s: %zu Gaussians, wrist-middle tip %.1f mm, joints vs mesh mean %.3f mm "
                "(max %.3f); vertices within 1.5 sigma: rest %.1f %%, fist %.1f %%; mean "
                "distance outside 1 sigma %.2f mm, to the 1-sigma surface %.2f mm\n",
                file.c_str(), m->gaussians.size(), WristToMiddleTipLength(m->skeleton) * 1e3,
                rest.mean_joint_distance_m * 1e3, rest.max_joint_distance_m * 1e3,
                100 * rest.fraction_within_1_5_sigma, 100 * fist.fraction_within_1_5_sigma,
                rest.mean_distance_outside_m * 1e3, rest.mean_surface_distance_m * 1e3);
    if (!pictures.empty()) {
      for (int pose = 0; pose < 2; ++pose) {
        const std::string kind = GaussianKindName(m->kind);
        const std::string png = pictures + "/model_" + kind + (pose ? "_fist" : "_rest") + ".png";
        cli::ModelPictureOptions opt;
        opt.title = "hand_" + kind + ".json, " + std::to_string(m->gaussians.size()) +
                    " Gaussians, " + (pose ? "fist" : "rest");
        s = cli::WriteModelPicture(png, *m, &mesh, pose ? cli::FistPose(*m) : Dofs::Zero(), opt);
        if (!s.ok()) {
          std::fprintf(stderr, "gausshand_make_models: %s\n", s.message().c_str());
          return 1;
        }
        std::printf("wrote %s\n", png.c_str());
      }
    }
  }
  return 0;
}

}  // namespace
}  // namespace gausshand

int main(int argc, char** argv) { return gausshand::Run(argc, argv); }
