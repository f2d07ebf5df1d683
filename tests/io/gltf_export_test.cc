#include "gausshand/io/gltf_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

#include "gausshand/core/file_util.h"
#include "gausshand/core/rotation.h"
#include "gausshand/mesh/hand_mesh.h"
#include "support/options_test_util.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gausshand_gltf_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// A small model on the default skeleton: one Gaussian per bone plus two on the palm.
HandModel TestModel(GaussianKind kind) {
  HandModel model;
  model.name = "test";
  model.kind = kind;
  model.skeleton = DefaultRightHandDefinition();
  for (int b = 0; b < kNumBones; ++b) {
    ModelGaussian g;
    g.bone = b;
    g.offset = Eigen::Vector3d(0, 0, b == 0 ? 0.0 : -0.01);
    g.sigma = 0.008;
    g.axes = Eigen::Vector3d(0.008, 0.006, 0.012);
    g.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * b, Eigen::Vector3d(1, 2, 3).normalized()));
    g.part = 2;
    g.color = Eigen::Vector3d(0.2 + 0.03 * b, 0.5, 0.7);
    model.gaussians.push_back(g);
  }
  return model;
}

Dofs RandomPose(std::mt19937* rng, double t) {
  std::uniform_real_distribution<double> u(-1, 1);
  Dofs d = Dofs::Zero();
  d.head<3>() = Eigen::Vector3d(0.02 * u(*rng), 0.03 * u(*rng), 0.45 + 0.05 * u(*rng));
  d.segment<3>(3) = Eigen::Vector3d(M_PI / 2 + 0.3 * u(*rng), 0.3 * u(*rng), 0.2 * t);
  const DofLimits lim = DefaultDofLimits();
  for (int k = 6; k < kNumDofs; ++k) d[k] = lim.lower[k] + (0.5 + 0.5 * u(*rng)) * (lim.upper[k] - lim.lower[k]);
  return d;
}

struct Sequence {
  std::vector<Dofs> dofs;
  std::vector<GltfPoseFrame> frames;
};

// `n` frames at 30 fps; frames listed in `untracked` carry no hand.
Sequence MakeSequence(const HandModel& model, int n, const std::vector<int>& untracked) {
  std::mt19937 rng(7);
  const Skeleton skeleton(model.skeleton);
  Sequence s;
  for (int i = 0; i < n; ++i) {
    GltfPoseFrame f;
    f.time_s = 0.5 + i / 30.0;
    s.dofs.push_back(RandomPose(&rng, f.time_s));
    f.tracked = std::find(untracked.begin(), untracked.end(), i) == untracked.end();
    if (f.tracked) f.joints = ComputeJoints(skeleton, s.dofs.back());
    s.frames.push_back(f);
  }
  return s;
}

double MaxJointError(const GltfHandAnimation& a, int key, const HandJoints& truth) {
  const auto p = a.JointPositions(key);
  double e = 0;
  for (int j = 0; j < kNumJoints; ++j) e = std::max(e, (p[j] - truth.positions[j]).norm());
  return e;
}

TEST(GltfExport, NodeNamesFollowOpenXr) {
  EXPECT_EQ(GltfJointNodeNames()[kPalm], "XR_HAND_JOINT_PALM_EXT");
  EXPECT_EQ(GltfJointNodeNames()[kWrist], "XR_HAND_JOINT_WRIST_EXT");
  EXPECT_EQ(GltfJointNodeNames()[kThumbTip], "XR_HAND_JOINT_THUMB_TIP_EXT");
  EXPECT_EQ(GltfJointNodeNames()[kLittleIntermediate], "XR_HAND_JOINT_LITTLE_INTERMEDIATE_EXT");
  EXPECT_EQ(GltfJointParent(kWrist), -1);
  EXPECT_EQ(GltfJointParent(kPalm), kWrist);
  EXPECT_EQ(GltfJointParent(kIndexMetacarpal), kWrist);
  EXPECT_EQ(GltfJointParent(kIndexTip), kIndexDistal);
  EXPECT_EQ(GltfJointParent(kThumbProximal), kThumbMetacarpal);
  // Camera (x right, y down, z forward) to glTF (y up, z towards the viewer).
  const Eigen::Vector3d p = GltfFromCamera() * Eigen::Vector3d(1, 2, 3);
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(1, -2, -3)));
}

// Export -> read back: every key reproduces the camera-frame joints (to float precision,
// far below the 0.1 mm requirement), untracked frames hold the last tracked pose, and the
// key times are the frames' times.
class GltfRoundTrip : public ::testing::TestWithParam<std::tuple<GltfSurface, bool>> {};

TEST_P(GltfRoundTrip, JointsAndTimes) {
  const auto [surface, binary] = GetParam();
  const HandModel model = TestModel(GaussianKind::kAnisotropic);
  // Frames 0-1 untracked (take the first tracked pose), 5 untracked (holds 4).
  const Sequence seq = MakeSequence(model, 12, {0, 1, 5});
  GltfExportOptions options;
  options.surface = surface;
  HandMesh mesh;  // a tiny two-triangle mesh on the index finger for kMesh
  if (surface == GltfSurface::kMesh) {
    const Skeleton skeleton(model.skeleton);
    PoseKinematics kin;
    skeleton.Compute(Dofs::Zero(), &kin);
    mesh.rest_world_from_bone = kin.world_from_bone;
    for (int k = 0; k < 4; ++k) {
      mesh.positions.push_back((kin.world_from_bone[5] * Eigen::Vector3d(0.005 * (k % 2), 0.005 * (k / 2), -0.01)).cast<float>());
      mesh.normals.push_back(Eigen::Vector3f::UnitY());
      mesh.bones.push_back({5, 6, 0, 0});
      mesh.weights.push_back({0.7f, 0.3f, 0.0f, 0.0f});
    }
    mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  }
  const std::string path = TempPath(binary ? "rt.glb" : "rt.gltf");
  GltfExportSummary summary;
  const Status s = ExportGltf(path, model, &mesh, seq.frames, options, &summary);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(summary.frames, 12);
  EXPECT_EQ(summary.tracked_frames, 9);
  EXPECT_EQ(summary.held_frames, 3);
  EXPECT_NEAR(summary.duration_s, 11 / 30.0, 1e-9);

  GltfHandAnimation a;
  const Status r = ReadGltfHandAnimation(path, &a);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(a.times_s.size(), 12u);
  const int source[12] = {2, 2, 2, 3, 4, 4, 6, 7, 8, 9, 10, 11};
  for (int k = 0; k < 12; ++k) {
    EXPECT_NEAR(a.times_s[k], seq.frames[k].time_s, 1e-6);
    const double e = MaxJointError(a, k, seq.frames[source[k]].joints);
    EXPECT_LT(e, 1e-4) << "key " << k;  // the requirement: 0.1 mm
    EXPECT_LT(e, 2e-6) << "key " << k;  // what float32 storage actually gives
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Quaterniond q(a.camera_from_joint[k][j].linear());
      EXPECT_LT(q.angularDistance(seq.frames[source[k]].joints.orientations[j]), 1e-5);
    }
  }
  for (int j = 0; j < kNumJoints; ++j) EXPECT_DOUBLE_EQ(a.joint_radii[j], model.joint_radii[j]);
  EXPECT_EQ(a.has_surface(), surface != GltfSurface::kSkeletonOnly);
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, GltfRoundTrip,
                         ::testing::Combine(::testing::Values(GltfSurface::kMesh,
                                                              GltfSurface::kGaussians,
                                                              GltfSurface::kSkeletonOnly),
                                            ::testing::Bool()));

// The ellipsoids, skinned by the file's skin at a key, sit on the model's Gaussians posed
// by the same frame (their vertex mean is the Gaussian's mean).
TEST(GltfExport, GaussianEllipsoidsFollowTheirBones) {
  for (GaussianKind kind : {GaussianKind::kIsotropic, GaussianKind::kAnisotropic}) {
    const HandModel model = TestModel(kind);
    const Sequence seq = MakeSequence(model, 3, {});
    GltfExportOptions options;
    options.surface = GltfSurface::kGaussians;
    options.ellipsoid_segments = 8;
    std::string bytes;
    GltfExportSummary summary;
    ASSERT_TRUE(BuildGltf(model, nullptr, seq.frames, options, true, &bytes, &summary).ok());
    const std::string path = TempPath("ell.glb");
    ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
    GltfHandAnimation a;
    ASSERT_TRUE(ReadGltfHandAnimation(path, &a).ok());
    const int per = summary.vertices / static_cast<int>(model.gaussians.size());
    ASSERT_EQ(per * static_cast<int>(model.gaussians.size()), summary.vertices);
    const Skeleton skeleton(model.skeleton);
    for (int k = 0; k < 3; ++k) {
      std::vector<Eigen::Vector3f> pos, nrm;
      a.SkinnedSurface(k, &pos, &nrm);
      PoseKinematics kin;
      skeleton.Compute(seq.dofs[k], &kin);
      std::vector<WorldGaussian> world;
      PoseGaussians(model, kin, &world);
      for (size_t g = 0; g < world.size(); ++g) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (int v = 0; v < per; ++v) mean += pos[g * per + v].cast<double>() / per;
        EXPECT_LT((mean - world[g].mean).norm(), 1e-5) << "gaussian " << g << " key " << k;
        // A vertex lies on the 1-sigma ellipsoid: Mahalanobis distance 1.
        const Eigen::Vector3d d = pos[g * per + 3].cast<double>() - world[g].mean;
        EXPECT_NEAR(std::sqrt(d.dot(world[g].covariance.inverse() * d)), 1.0, 1e-3);
      }
    }
    std::filesystem::remove(path);
  }
}

// With the WebXR mesh and its own skeleton, the file's skinning equals gausshand's SkinMesh.
TEST(GltfExport, WebXrMeshSkinsLikeSkinMesh) {
  const std::string mesh_path =
      DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
  if (!std::filesystem::exists(mesh_path)) GTEST_SKIP() << "no hand mesh at " << mesh_path;
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(mesh_path, &mesh).ok());
  const HandModel model = TestModel(GaussianKind::kIsotropic);
  const Sequence seq = MakeSequence(model, 4, {});
  const std::string path = TempPath("mesh.glb");
  GltfExportSummary summary;
  const Status s = ExportGltf(path, model, &mesh, seq.frames, GltfExportOptions(), &summary);
  ASSERT_TRUE(s.ok()) << s.message();
  GltfHandAnimation a;
  ASSERT_TRUE(ReadGltfHandAnimation(path, &a).ok());
  ASSERT_EQ(a.positions.size(), mesh.positions.size());
  const Skeleton skeleton(model.skeleton);
  for (int k = 0; k < 4; ++k) {
    std::vector<Eigen::Vector3f> pos, nrm, ref, ref_n;
    a.SkinnedSurface(k, &pos, &nrm);
    PoseKinematics kin;
    skeleton.Compute(seq.dofs[k], &kin);
    SkinMesh(mesh, kin, &ref, &ref_n);
    double worst = 0;
    for (size_t v = 0; v < pos.size(); ++v) worst = std::max(worst, double((pos[v] - ref[v]).norm()));
    EXPECT_LT(worst, 2e-5) << "key " << k;
  }
  // A picture of the read-back file renders something hand-coloured in the middle.
  ColorImage image(160, 120);
  RenderGltfHandFrame(a, 0, false, &image);
  const Rgb c = image.at(80, 60);
  EXPECT_GT(c.r, c.b);
  std::filesystem::remove(path);
}

TEST(GltfExport, FramesFromPoses) {
  const HandModel model = TestModel(GaussianKind::kIsotropic);
  const Sequence seq = MakeSequence(model, 3, {});
  std::vector<PoseRecord> records(3);
  for (int i = 0; i < 3; ++i) {
    records[i].frame = i;
    records[i].time_s = seq.frames[i].time_s;
    TrackedHand h;
    h.id = 1;
    h.dofs = seq.dofs[i];
    for (int j = 0; j < kNumJoints; ++j) {
      h.joints[j] = seq.frames[i].joints.positions[j];
      h.joint_rotations[j] = seq.frames[i].joints.orientations[j];
    }
    if (i == 1) h.tracked = false;
    if (i == 2) h.joint_rotations.fill(Eigen::Quaterniond::Identity());  // no rotations written
    records[i].hands.push_back(h);
  }
  std::vector<GltfPoseFrame> frames;
  EXPECT_FALSE(GltfFramesFromPoses(records, 0, &model, &frames).ok());  // no hand 0
  ASSERT_TRUE(GltfFramesFromPoses(records, 1, &model, &frames).ok());
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_TRUE(frames[0].tracked);
  EXPECT_FALSE(frames[1].tracked);
  EXPECT_DOUBLE_EQ(frames[2].time_s, seq.frames[2].time_s);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(frames[0].joints.orientations[j].coeffs(), seq.frames[0].joints.orientations[j].coeffs());
    // Frame 2 had no rotations: recovered from its DOFs by forward kinematics.
    EXPECT_LT(frames[2].joints.orientations[j].angularDistance(seq.frames[2].joints.orientations[j]), 1e-9);
    EXPECT_LT((frames[2].joints.positions[j] - seq.frames[2].joints.positions[j]).norm(), 1e-12);
  }
}

TEST(GltfExport, RejectsBadInput) {
  const HandModel model = TestModel(GaussianKind::kIsotropic);
  Sequence seq = MakeSequence(model, 4, {});
  GltfExportOptions options;
  options.surface = GltfSurface::kSkeletonOnly;
  std::string bytes;
  EXPECT_FALSE(ExportGltf(TempPath("x.obj"), model, nullptr, seq.frames, options, nullptr).ok());
  // Mesh requested without a mesh.
  options.surface = GltfSurface::kMesh;
  Status s = BuildGltf(model, nullptr, seq.frames, options, true, &bytes, nullptr);
  EXPECT_FALSE(s.ok());
  options.surface = GltfSurface::kSkeletonOnly;
  // Times must increase.
  Sequence bad = seq;
  bad.frames[2].time_s = bad.frames[1].time_s;
  s = BuildGltf(model, nullptr, bad.frames, options, true, &bytes, nullptr);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("frame 2"), std::string::npos) << s.message();
  // No tracked frame.
  bad = seq;
  for (auto& f : bad.frames) f.tracked = false;
  EXPECT_FALSE(BuildGltf(model, nullptr, bad.frames, options, true, &bytes, nullptr).ok());
  // NaN joint.
  bad = seq;
  bad.frames[1].joints.positions[3].x() = std::nan("");
  s = BuildGltf(model, nullptr, bad.frames, options, true, &bytes, nullptr);
  EXPECT_NE(s.message().find("thumb_proximal"), std::string::npos) << s.message();
  // Empty.
  EXPECT_FALSE(BuildGltf(model, nullptr, {}, options, true, &bytes, nullptr).ok());
  // Failure leaves an existing file untouched.
  const std::string path = TempPath("keep.glb");
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  EXPECT_FALSE(ExportGltf(path, model, nullptr, {}, options, nullptr).ok());
  std::string content;
  ASSERT_TRUE(ReadFile(path, &content).ok());
  EXPECT_EQ(content, "old");
  std::filesystem::remove(path);
}

TEST(GltfExport, ReaderRejectsMalformedFiles) {
  const HandModel model = TestModel(GaussianKind::kIsotropic);
  const Sequence seq = MakeSequence(model, 3, {});
  GltfExportOptions options;
  options.surface = GltfSurface::kGaussians;
  std::string glb, gltf;
  ASSERT_TRUE(BuildGltf(model, nullptr, seq.frames, options, true, &glb, nullptr).ok());
  ASSERT_TRUE(BuildGltf(model, nullptr, seq.frames, options, false, &gltf, nullptr).ok());
  const std::string path = TempPath("bad.glb");
  GltfHandAnimation a;
  auto expect_error = [&](const std::string& content, const std::string& field) {
    ASSERT_TRUE(WriteFileAtomically(path, content).ok());
    const Status s = ReadGltfHandAnimation(path, &a);
    ASSERT_FALSE(s.ok()) << field;
    EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
  };
  expect_error(glb.substr(0, glb.size() / 2), "truncated glb");
  expect_error("{not json", "(top level)");
  std::string renamed = gltf;
  const size_t at = renamed.find("XR_HAND_JOINT_RING_TIP_EXT");
  ASSERT_NE(at, std::string::npos);
  renamed.replace(at, 7, "XX_HAND");
  expect_error(renamed, "XR_HAND_JOINT_RING_TIP_EXT");
  std::string bad_count = gltf;
  const size_t c = bad_count.find("\"count\": 3");  // the time accessor (3 keys)
  ASSERT_NE(c, std::string::npos);
  bad_count.replace(c, 10, "\"count\": 999999");
  expect_error(bad_count, "count");
  EXPECT_FALSE(ReadGltfHandAnimation(TempPath("missing.glb"), &a).ok());
  std::filesystem::remove(path);
}

TEST(GltfExport, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(GltfExportOptions().IsValid(&error)) << error;
  struct Case {
    const char* field;
    std::function<void(GltfExportOptions*)> mutate;
  };
  const std::vector<Case> cases = {
      {"gaussian_radius_sigmas", [](GltfExportOptions* o) { o->gaussian_radius_sigmas = 0; }},
      {"gaussian_radius_sigmas", [](GltfExportOptions* o) { o->gaussian_radius_sigmas = 5.5; }},
      {"gaussian_radius_sigmas", [](GltfExportOptions* o) { o->gaussian_radius_sigmas = std::nan(""); }},
      {"ellipsoid_segments", [](GltfExportOptions* o) { o->ellipsoid_segments = 5; }},
      {"ellipsoid_segments", [](GltfExportOptions* o) { o->ellipsoid_segments = 65; }},
      {"animation_name", [](GltfExportOptions* o) { o->animation_name.clear(); }},
      {"mesh_color", [](GltfExportOptions* o) { o->mesh_color.x() = 1.5; }},
      {"mesh_color", [](GltfExportOptions* o) { o->mesh_color.y() = -0.1; }},
      {"mesh_color", [](GltfExportOptions* o) { o->mesh_color.z() = std::nan(""); }},
  };
  const HandModel model = TestModel(GaussianKind::kIsotropic);
  const Sequence seq = MakeSequence(model, 2, {});
  for (const Case& c : cases) {
    ExpectInvalidField(GltfExportOptions(), [&c](GltfExportOptions& o) { c.mutate(&o); }, c.field);
    GltfExportOptions options;
    c.mutate(&options);
    std::string bytes;
    const Status s = BuildGltf(model, nullptr, seq.frames, options, true, &bytes, nullptr);
    EXPECT_FALSE(s.ok()) << c.field;
    EXPECT_NE(s.message().find(std::string("export options: ") + c.field), std::string::npos)
        << s.message();
  }
}

}  // namespace
}  // namespace gausshand
