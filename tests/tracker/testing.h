// Test helpers for the tracking modules (energy, optimizer, tracker): small hand models
// built in code (Gaussians on the bones of the default skeleton), a canonical visible pose,
// and a ray-caster that renders a model's own Gaussians as a depth image, so tests have a
// known answer (render at a pose, perturb, recover).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gausshand/core/parts.h"
#include "gausshand/core/rotation.h"
#include "gausshand/energy/energy.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/image/quadtree.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/tracker.h"
#include "support/facing_rotation.h"

namespace gausshand::testing {

// The tracker's options for tracking alone (no detection guidance, no forest): the models
// built here are not the shipped forest's hand.
inline TrackerOptions TrackingAlone() {
  TrackerOptions o;
  o.guidance.enabled = false;
  return o;
}

// Part of a bone (wrist/metacarpals: palm; proximal: base; intermediate/distal: tip).
inline int PartOfBone(int bone) {
  if (bone == 0) return kPartPalm;
  if (bone <= 3) return bone == 3 ? kPartThumbTip : kPartThumbBase;
  const int finger = (bone - 4) / 4 + 1, seg = (bone - 4) % 4;
  if (seg == 0) return kPartPalm;
  return seg == 1 ? BasePart(finger) : TipPart(finger);
}

// Length of bone b (distance to its child joint or the fingertip).
inline double BoneLength(const SkeletonDefinition& d, int b) {
  for (int c = 0; c < kNumBones; ++c)
    if (BoneParent(c) == b && b != 0) return d.bones[c].parent_from_bone_translation.norm();
  for (int f = 0; f < kNumFingers; ++f)
    if (DistalBone(f) == b) return d.tip_offsets[f].norm();
  return 0.0;
}

// A model named `name` of `kind` on the default right-hand skeleton, with no Gaussians yet.
inline HandModel EmptyTestModel(const std::string& name, GaussianKind kind) {
  HandModel m;
  m.name = name;
  m.kind = kind;
  m.skeleton = DefaultRightHandDefinition();
  return m;
}

// Isotropic model: two Gaussians per finger bone along the bone (-Z), three per metacarpal.
inline HandModel MakeTestSogModel() {
  HandModel m = EmptyTestModel("test_sog", GaussianKind::kIsotropic);
  for (int b = 1; b < kNumBones; ++b) {
    const double len = BoneLength(m.skeleton, b);
    const bool metacarpal = IsFingerMetacarpal(b);
    const int finger = FingerOfBone(b);
    const double sigma = metacarpal ? 0.011 : (finger == 0 ? 0.0095 : 0.0085 - 0.0004 * ((b - 4) % 4));
    const std::vector<double> ts = metacarpal ? std::vector<double>{0.3, 0.75} : std::vector<double>{0.3, 0.8};
    for (double t : ts) {
      ModelGaussian g;
      g.bone = b;
      g.offset = Eigen::Vector3d(0, 0, -t * len);
      g.sigma = sigma;
      g.part = PartOfBone(b);
      m.gaussians.push_back(g);
    }
  }
  return m;
}

// Anisotropic model: one elongated Gaussian per bone (metacarpals flattened into a palm).
inline HandModel MakeTestSagModel() {
  HandModel m = EmptyTestModel("test_sag", GaussianKind::kAnisotropic);
  for (int b = 1; b < kNumBones; ++b) {
    const double len = BoneLength(m.skeleton, b);
    const bool metacarpal = IsFingerMetacarpal(b);
    ModelGaussian g;
    g.bone = b;
    g.offset = Eigen::Vector3d(0, 0, -0.55 * len);
    g.axes = metacarpal ? Eigen::Vector3d(0.012, 0.009, 0.4 * len) : Eigen::Vector3d(0.008, 0.008, 0.45 * len);
    g.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * (b % 3), Eigen::Vector3d::UnitZ()));
    g.part = PartOfBone(b);
    m.gaussians.push_back(g);
  }
  return m;
}

// A pose with the palm facing the camera, fingers up (-y), wrist at `wrist_m`, fingers
// slightly flexed.
inline Dofs FacingPose(const SkeletonDefinition& definition, const Eigen::Vector3d& wrist_m) {
  const Eigen::Matrix3d R = FacingRotation(definition);
  Dofs d = Dofs::Zero();
  d.head<3>() = wrist_m;
  d.segment<3>(3) = LogSO3(R);
  for (int f = 1; f < kNumFingers; ++f) {
    d[6 + 4 * f] = 0.2;
    d[6 + 4 * f + 2] = 0.25;
    d[6 + 4 * f + 3] = 0.15;
  }
  d[6] = 0.2;
  d[8] = 0.2;
  return d;
}

// Segmentation options for frames of RenderModelDepth: the nearest blob. Its fingers are
// rows of separate blobs and its forearm starts 2 cm behind the wrist, so hand finding
// (image/hand_evidence.h) has too little evidence to start on it without a pose; tests of
// the later stages take the rendered hand as it is.
inline SegmentationOptions NearestBlobOptions() {
  SegmentationOptions o;
  o.score_candidates = false;
  return o;
}

// Ray-casts the model's Gaussians at `dofs` as ellipsoids of `radius_sigmas` standard
// deviations: depth (metres, 0 = background). Optional forearm: a cylinder from the wrist
// backwards (away from the fingers), radius 3 cm, 25 cm long.
inline DepthImage RenderModelDepth(const HandModel& model, const Dofs& dofs, const Camera& camera,
                                   double radius_sigmas = 1.3, bool forearm = false) {
  const Skeleton sk(model.skeleton);
  PoseKinematics kin;
  sk.Compute(dofs, &kin);
  std::vector<WorldGaussian> world;
  PoseGaussians(model, kin, &world);
  std::vector<Eigen::Matrix3d> inv;
  for (const WorldGaussian& g : world)
    inv.push_back((g.covariance * radius_sigmas * radius_sigmas).inverse());
  const Eigen::Vector3d wrist = kin.world_from_bone[0].translation();
  const Eigen::Vector3d axis = (wrist - sk.Fingertip(kin, 2)).normalized();
  // Nearest hit per pixel, +inf where nothing is hit.
  std::vector<double> best(static_cast<size_t>(camera.width) * camera.height,
                           std::numeric_limits<double>::infinity());
  auto ray_of = [&](int x, int y) { return camera.Unproject(x, y, 1.0); };  // z = 1
  // Each ellipsoid only touches the pixels of its bounding sphere's image: test those.
  for (size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d& m = world[i].mean;
    // Bounding sphere (sqrt of the trace >= the largest semi-axis), then the image box of
    // its bounding cube, whose extremes are at the cube's corners (x / z is monotone).
    const double r = radius_sigmas * std::sqrt(world[i].covariance.trace());
    if (m.z() - r <= 1e-3) continue;  // at or behind the camera: not in the test scenes
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (double dz : {-r, r}) {
      for (double d : {-r, r}) {
        const Eigen::Vector2d p = camera.Project(Eigen::Vector3d(m.x() + d, m.y() + d, m.z() + dz));
        u0 = std::min(u0, p.x());
        u1 = std::max(u1, p.x());
        v0 = std::min(v0, p.y());
        v1 = std::max(v1, p.y());
      }
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
    const int x1 = std::min(camera.width - 1, static_cast<int>(std::ceil(u1)) + 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
    const int y1 = std::min(camera.height - 1, static_cast<int>(std::ceil(v1)) + 1);
    const Eigen::Matrix3d& A = inv[i];
    const Eigen::Vector3d Am = A * m;
    const double c0 = m.dot(Am) - 1;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        // (t r - m)^T A (t r - m) = 1
        const Eigen::Vector3d ray = ray_of(x, y);
        const double a = ray.dot(A * ray), b = -2 * ray.dot(Am);
        const double disc = b * b - 4 * a * c0;
        if (disc < 0) continue;
        const double t = (-b - std::sqrt(disc)) / (2 * a);
        double& d = best[static_cast<size_t>(y) * camera.width + x];
        if (t > 0) d = std::min(d, t);
      }
    }
  }
  DepthImage depth(camera.width, camera.height, 0.0f);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      double& hit = best[static_cast<size_t>(y) * camera.width + x];
      if (forearm) {
        // Cylinder p = wrist + s axis + r, |r| = 0.03, s in [0.02, 0.27].
        const Eigen::Vector3d ray = ray_of(x, y);
        const double radius = 0.03;
        const Eigen::Vector3d o = -wrist;
        const Eigen::Vector3d rp = ray - ray.dot(axis) * axis, op = o - o.dot(axis) * axis;
        const double a = rp.squaredNorm(), b = 2 * rp.dot(op), c = op.squaredNorm() - radius * radius;
        const double disc = b * b - 4 * a * c;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          const double s = (t * ray - wrist).dot(axis);
          if (t > 0 && s > 0.02 && s < 0.27) hit = std::min(hit, t);
        }
      }
      if (std::isfinite(hit)) depth.at(x, y) = static_cast<float>(hit);  // ray z = 1
    }
  }
  return depth;
}

// A model rendered by RenderModelDepth at the facing pose 45 cm away, segmented and
// decomposed into image Gaussians: one frame of data for the energy and optimizer tests.
// ok = false when the segmentation found no hand.
struct RenderedScene {
  Camera camera;
  HandModel model;
  Dofs truth;
  DepthImage depth;
  HandSegmentation segmentation;
  ImageGaussians image;
  bool ok = false;
};

inline RenderedScene MakeRenderedScene(bool iso) {
  RenderedScene s;
  s.model = iso ? MakeTestSogModel() : MakeTestSagModel();
  s.truth = FacingPose(s.model.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  s.depth = RenderModelDepth(s.model, s.truth, s.camera);
  s.ok = SegmentHand(s.depth, s.camera, NearestBlobOptions(), nullptr, &s.segmentation).ok() && s.segmentation.found;
  DecomposeDepth(s.depth, s.segmentation, QuadtreeOptions(), &s.image);
  return s;
}

// `d` moved by `translation_m`, rotated by the left increment `rotation`, and every finger
// DOF k moved by finger_rad * sin(1.7 k): a pose near `d` to recover from or to test at.
inline Dofs PerturbedPose(const Dofs& d, const Eigen::Vector3d& translation_m,
                          const Eigen::Vector3d& rotation, double finger_rad) {
  Dofs p = d;
  p.head<3>() += translation_m;
  p.segment<3>(3) = LeftIncrement(d.segment<3>(3), rotation);
  for (int k = 6; k < kNumDofs; ++k) p[k] += finger_rad * std::sin(1.7 * k);
  return p;
}

// A rendered sequence: a model, its true poses and their frames.
struct RenderedSequence {
  HandModel model;
  std::vector<Dofs> truth;
  std::vector<Frame> frames;
};

// Mean distance (mm) of a result's fingertips to those of the pose `truth` of `model`.
inline double FingertipErrorMm(const TrackResult& r, const HandModel& model, const Dofs& truth) {
  const Skeleton sk(model.skeleton);
  PoseKinematics kin;
  sk.Compute(truth, &kin);
  double e = 0;
  for (int f = 0; f < kNumFingers; ++f) e += (r.fingertips[f] - sk.Fingertip(kin, f)).norm();
  return 1000.0 * e / kNumFingers;
}

// Gives `energy` the scene's frame (its camera, image Gaussians and segmentation).
inline void SetSceneFrame(const RenderedScene& s, Energy* energy) {
  energy->SetFrame(s.camera, s.image, s.segmentation);
}

// The tests' and benchmarks' waving motion at frame f (30 fps) from `base`: the hand sways
// and turns, the fingers flex and relax in turn.
inline Dofs WavingPose(const Dofs& base, int f) {
  const double t = f / 30.0;
  Dofs d = base;
  d[0] += 0.03 * std::sin(2.0 * t);
  d[2] += 0.02 * std::sin(1.3 * t);
  d.segment<3>(3) = LeftIncrement(base.segment<3>(3), Eigen::Vector3d(0.0, 0.25 * std::sin(1.5 * t), 0.1 * t));
  for (int k = 1; k < kNumFingers; ++k) {
    d[FingerDof(k, 0)] += 0.5 * std::sin(2.5 * t + k) * std::sin(2.5 * t + k);
    d[FingerDof(k, 2)] += 0.4 * std::sin(2.5 * t + k) * std::sin(2.5 * t + k);
  }
  return d;
}

// Frames 0 .. n-1 (30 fps) of the waving motion from the facing pose of `posed`'s skeleton 45
// cm away, `rendered` ray-cast with a forearm into the default camera; their poses appended
// to *truth and the frames to *frames.
inline void RenderWavingFrames(const HandModel& posed, const HandModel& rendered, int n,
                               std::vector<Dofs>* truth, std::vector<Frame>* frames) {
  const Dofs base = FacingPose(posed.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  for (int f = 0; f < n; ++f) {
    const Dofs d = WavingPose(base, f);
    truth->push_back(d);
    Frame frame;
    frame.index = f;
    frame.time_s = f / 30.0;
    frame.depth = RenderModelDepth(rendered, d, frame.depth_camera, 1.3, /*forearm=*/true);
    frames->push_back(frame);
  }
}

}  // namespace gausshand::testing
