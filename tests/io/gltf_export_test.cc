#include "gausshand/io/gltf_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/io/poses.h"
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

// FNV-1a (64 bit) of a file's bytes: the fingerprint of the one-hand regression below.
uint64_t Fnv1a(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

// A one-hand poses.jsonl (6 frames of `track` output, frame 3 without a hand) exports to
// exactly the bytes of the exporter before files with several hands existed (b32f9c1,
// `gausshand export-gltf tests/io/data/one_hand_poses.jsonl` with the shipped model and
// mesh), through BuildGltf and through BuildGltfHands with that one hand.
TEST(GltfExport, OneHandFileIsByteIdenticalToBefore) {
  const std::string poses = testing_support::SourceDir() + "/tests/io/data/one_hand_poses.jsonl";
  const std::string mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
  if (!std::filesystem::exists(mesh_path)) GTEST_SKIP() << "no hand mesh at " << mesh_path;
  std::vector<PoseRecord> records;
  ASSERT_TRUE(ReadPosesJsonl(poses, &records).ok());
  HandModel model;
  ASSERT_TRUE(LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &model).ok());
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(mesh_path, &mesh).ok());
  std::vector<GltfPoseFrame> frames;
  ASSERT_TRUE(GltfFramesFromPoses(records, 0, &model, &frames).ok());
  struct Case {
    GltfSurface surface;
    bool binary;
    size_t size;
    uint64_t fnv;
  };
  const Case cases[] = {{GltfSurface::kMesh, true, 100508, 0x4c005f69b79d33aull},
                        {GltfSurface::kSkeletonOnly, false, 34379, 0xf4df6da412f0c213ull},
                        {GltfSurface::kGaussians, false, 358475, 0xca3515c1e4600fd4ull}};
  for (const Case& c : cases) {
    GltfExportOptions options;
    options.surface = c.surface;
    std::string bytes, hands_bytes;
    ASSERT_TRUE(BuildGltf(model, &mesh, frames, options, c.binary, &bytes, nullptr).ok());
    EXPECT_EQ(bytes.size(), c.size);
    EXPECT_EQ(Fnv1a(bytes), c.fnv) << "surface " << static_cast<int>(c.surface);
    GltfHandTrack hand;
    hand.model = &model;
    hand.mesh = &mesh;
    hand.frames = frames;
    ASSERT_TRUE(BuildGltfHands({hand}, options, c.binary, &hands_bytes, nullptr).ok());
    EXPECT_TRUE(hands_bytes == bytes);
  }
}

// Two hands: a right one (id 3) and its mirror image, a left one (id 5), 15 cm apart, each
// untracked on other frames.
struct TwoHands {
  HandModel right, left;
  Sequence right_seq, left_seq;
  std::vector<GltfHandTrack> tracks;
};

TwoHands MakeTwoHands(int frames) {
  TwoHands t;
  t.right = TestModel(GaussianKind::kAnisotropic);
  t.left = MirrorModel(t.right);
  t.right_seq = MakeSequence(t.right, frames, {0, 4});
  t.left_seq = MakeSequence(t.left, frames, {6, 7, 8});
  for (GltfPoseFrame& f : t.left_seq.frames)
    for (Eigen::Vector3d& p : f.joints.positions) p.x() += 0.15;
  t.tracks.resize(2);
  t.tracks[0].id = 3;
  t.tracks[0].model = &t.right;
  t.tracks[0].frames = t.right_seq.frames;
  t.tracks[1].id = 5;
  t.tracks[1].model = &t.left;
  t.tracks[1].frames = t.left_seq.frames;
  return t;
}

// Export -> read back (tinygltf): both hands with their ids and labels, every key's joints,
// hidden where untracked; the skins' inverse bind matrices are the inverse rest poses of
// each hand's own model; the ellipsoids sit on each hand's posed Gaussians; and the
// document has one subtree, skin, mesh and set of channels per hand with consistent counts
// and bounds.
TEST(GltfTwoHands, RoundTripHidesUntrackedFrames) {
  const int n = 10;
  TwoHands t = MakeTwoHands(n);
  GltfExportOptions options;
  options.surface = GltfSurface::kGaussians;
  options.ellipsoid_segments = 8;
  const std::string path = TempPath("two.gltf");
  GltfExportSummary summary;
  const Status s = ExportGltfHands(path, t.tracks, options, &summary);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(summary.hands, 2);
  EXPECT_EQ(summary.frames, n);
  EXPECT_EQ(summary.tracked_frames, 2 * n - 5);
  EXPECT_EQ(summary.held_frames, 5);

  std::vector<GltfHandAnimation> hands;
  const Status r = ReadGltfHandAnimations(path, &hands);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(hands.size(), 2u);
  GltfHandAnimation first;
  ASSERT_TRUE(ReadGltfHandAnimation(path, &first).ok());
  EXPECT_EQ(first.hand_id, 3);
  const HandModel* models[2] = {&t.right, &t.left};
  const Sequence* seqs[2] = {&t.right_seq, &t.left_seq};
  for (int h = 0; h < 2; ++h) {
    const GltfHandAnimation& a = hands[h];
    SCOPED_TRACE("hand " + std::to_string(h));
    EXPECT_EQ(a.hand_id, h == 0 ? 3 : 5);
    EXPECT_EQ(a.handedness, h == 0 ? "right" : "left");
    ASSERT_EQ(a.times_s.size(), static_cast<size_t>(n));
    ASSERT_EQ(a.visible.size(), static_cast<size_t>(n));
    const std::vector<GltfPoseFrame>& frames = seqs[h]->frames;
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(a.times_s[k], frames[k].time_s, 1e-6);
      EXPECT_EQ(a.visible[k], frames[k].tracked) << "key " << k;
      if (!frames[k].tracked) {
        // Hidden: the hand node's scale 0 collapses every joint onto its origin.
        for (const Eigen::Vector3d& p : a.JointPositions(k)) EXPECT_LT(p.norm(), 1e-9) << "key " << k;
        continue;
      }
      EXPECT_LT(MaxJointError(a, k, frames[k].joints), 2e-6) << "key " << k;
    }
    // Joint matrices: inverse bind = inverse rest pose of the hand's own (mirrored) model.
    const Skeleton skeleton(models[h]->skeleton);
    const HandJoints rest = ComputeJoints(skeleton, Dofs::Zero());
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Isometry3d rest_j = Eigen::Isometry3d::Identity();
      rest_j.linear() = rest.orientations[j].toRotationMatrix();
      rest_j.translation() = rest.positions[j];
      EXPECT_LT((a.inverse_bind[j] * rest_j.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-5) << j;
      EXPECT_DOUBLE_EQ(a.joint_radii[j], models[h]->joint_radii[j]);
    }
    // Skinned by the file at a tracked key, each ellipsoid's vertex mean is its posed
    // Gaussian's mean (the left hand's Gaussians are the mirrored model's).
    const int key = 2;
    ASSERT_TRUE(frames[key].tracked);
    std::vector<Eigen::Vector3f> pos, nrm;
    a.SkinnedSurface(key, &pos, &nrm);
    PoseKinematics kin;
    skeleton.Compute(seqs[h]->dofs[key], &kin);
    std::vector<WorldGaussian> world;
    PoseGaussians(*models[h], kin, &world);
    const Eigen::Vector3d shift(h == 1 ? 0.15 : 0.0, 0, 0);
    const int per = static_cast<int>(pos.size() / world.size());
    ASSERT_EQ(per * world.size(), pos.size());
    for (size_t g = 0; g < world.size(); ++g) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int v = 0; v < per; ++v) mean += pos[g * per + v].cast<double>() / per;
      EXPECT_LT((mean - world[g].mean - shift).norm(), 1e-5) << "gaussian " << g;
    }
  }
  // A hidden hand is not drawn: the picture of key 7 (the left hand hidden) equals the one
  // of the right hand alone.
  ColorImage both(120, 90), right_alone(120, 90);
  RenderGltfHandsFrame(hands, 7, false, &both);
  RenderGltfHandsFrame({hands[0]}, 7, false, &right_alone);
  int differ = 0;
  for (size_t i = 0; i < both.data.size(); ++i)
    differ += both.data[i].r != right_alone.data[i].r || both.data[i].g != right_alone.data[i].g ||
              both.data[i].b != right_alone.data[i].b;
  EXPECT_EQ(differ, 0);

  // The document.
  std::string text;
  ASSERT_TRUE(ReadFile(path, &text).ok());
  const nlohmann::json doc = nlohmann::json::parse(text);
  const auto& nodes = doc["nodes"];
  ASSERT_EQ(nodes.size(), 1u + 2 * (1 + kNumJoints) + 2);
  EXPECT_EQ(nodes[0]["children"], nlohmann::json::array({1, 2 + kNumJoints}));
  EXPECT_EQ(nodes[1]["name"], "gausshand_hand3");
  EXPECT_EQ(nodes[2 + kNumJoints]["name"], "gausshand_hand5");
  EXPECT_EQ(nodes[2 + kWrist]["name"], "hand3_XR_HAND_JOINT_WRIST_EXT");
  EXPECT_EQ(nodes[3 + kNumJoints + kWrist]["name"], "hand5_XR_HAND_JOINT_WRIST_EXT");
  EXPECT_EQ(doc["scenes"][0]["nodes"], nlohmann::json::array({0, 55, 56}));
  ASSERT_EQ(doc["skins"].size(), 2u);
  ASSERT_EQ(doc["meshes"].size(), 2u);
  for (int h = 0; h < 2; ++h) {
    const int hand_node = 1 + h * (1 + kNumJoints);
    EXPECT_EQ(doc["skins"][h]["skeleton"], hand_node);
    ASSERT_EQ(doc["skins"][h]["joints"].size(), static_cast<size_t>(kNumJoints));
    EXPECT_EQ(doc["skins"][h]["joints"][0], hand_node + 1);
    EXPECT_EQ(nodes[55 + h]["skin"], h);
    EXPECT_EQ(nodes[55 + h]["mesh"], h);
    // POSITION bounds are those of the bind-space vertices read back.
    const auto& accessor = doc["accessors"][doc["meshes"][h]["primitives"][0]["attributes"]["POSITION"].get<int>()];
    EXPECT_EQ(accessor["count"], hands[h].positions.size());
    for (int c = 0; c < 3; ++c) {
      float lo = 1e9f, hi = -1e9f;
      for (const Eigen::Vector3f& p : hands[h].positions) lo = std::min(lo, p[c]), hi = std::max(hi, p[c]);
      EXPECT_FLOAT_EQ(accessor["min"][c].get<float>(), lo);
      EXPECT_FLOAT_EQ(accessor["max"][c].get<float>(), hi);
    }
  }
  ASSERT_EQ(doc["animations"].size(), 1u);
  const auto& anim = doc["animations"][0];
  ASSERT_EQ(anim["channels"].size(), 2u * (2 * kNumJoints + 1));
  int scale_channels = 0;
  for (const auto& ch : anim["channels"]) {
    const auto& sampler = anim["samplers"][ch["sampler"].get<int>()];
    const auto& input = doc["accessors"][sampler["input"].get<int>()];
    const auto& output = doc["accessors"][sampler["output"].get<int>()];
    EXPECT_EQ(input["count"], n);
    EXPECT_EQ(output["count"], n);
    EXPECT_FLOAT_EQ(input["min"][0].get<float>(), static_cast<float>(t.right_seq.frames[0].time_s));
    EXPECT_FLOAT_EQ(input["max"][0].get<float>(), static_cast<float>(t.right_seq.frames[n - 1].time_s));
    if (ch["target"]["path"] != "scale") continue;
    ++scale_channels;
    EXPECT_EQ(sampler["interpolation"], "STEP");
    const int node = ch["target"]["node"];
    EXPECT_TRUE(node == 1 || node == 2 + kNumJoints) << node;
  }
  EXPECT_EQ(scale_channels, 2);
  EXPECT_EQ(doc["asset"]["extras"]["hands"].size(), 2u);
  std::filesystem::remove(path);
}

// With the WebXR meshes, each hand's surface skinned by the file is SkinMesh of the mesh of
// its handedness (the left: the shipped left mesh) in that hand's pose.
TEST(GltfTwoHands, EachHandSkinsItsOwnMesh) {
  std::array<HandMesh, 2> meshes;
  for (int h = 0; h < 2; ++h) {
    const std::string path =
        DefaultHandMeshPath(testing_support::ModelsDir(), h == 0 ? Handedness::kRight : Handedness::kLeft);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no hand mesh at " << path;
    ASSERT_TRUE(LoadHandMesh(path, &meshes[h]).ok());
  }
  TwoHands t = MakeTwoHands(5);
  // Models on the meshes' own skeletons, so that SkinMesh is the reference.
  t.right = TestModel(GaussianKind::kIsotropic);
  t.right.skeleton = MeshSkeletonDefinition(meshes[0]);
  t.left = t.right;
  t.left.skeleton = MeshSkeletonDefinition(meshes[1]);
  const Skeleton skeletons[2] = {Skeleton(t.right.skeleton), Skeleton(t.left.skeleton)};
  for (int h = 0; h < 2; ++h) {
    t.tracks[h].mesh = &meshes[h];
    for (int k = 0; k < 5; ++k)
      if (t.tracks[h].frames[k].tracked) t.tracks[h].frames[k].joints = ComputeJoints(skeletons[h], (h ? t.left_seq : t.right_seq).dofs[k]);
  }
  std::string bytes;
  const Status s = BuildGltfHands(t.tracks, GltfExportOptions(), true, &bytes, nullptr);
  ASSERT_TRUE(s.ok()) << s.message();
  const std::string path = TempPath("two_mesh.glb");
  ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
  std::vector<GltfHandAnimation> hands;
  ASSERT_TRUE(ReadGltfHandAnimations(path, &hands).ok());
  ASSERT_EQ(hands.size(), 2u);
  for (int h = 0; h < 2; ++h) {
    ASSERT_EQ(hands[h].positions.size(), meshes[h].positions.size());
    for (int k = 0; k < 5; ++k) {
      if (!t.tracks[h].frames[k].tracked) continue;
      std::vector<Eigen::Vector3f> pos, nrm, ref, ref_n;
      hands[h].SkinnedSurface(k, &pos, &nrm);
      PoseKinematics kin;
      skeletons[h].Compute((h ? t.left_seq : t.right_seq).dofs[k], &kin);
      SkinMesh(meshes[h], kin, &ref, &ref_n);
      double worst = 0;
      for (size_t v = 0; v < pos.size(); ++v) worst = std::max(worst, double((pos[v] - ref[v]).norm()));
      EXPECT_LT(worst, 2e-5) << "hand " << h << " key " << k;
    }
  }
  std::filesystem::remove(path);
}

TEST(GltfTwoHands, RejectsBadInput) {
  TwoHands t = MakeTwoHands(6);
  GltfExportOptions options;
  options.surface = GltfSurface::kSkeletonOnly;
  std::string bytes;
  auto expect_error = [&](const std::vector<GltfHandTrack>& hands, const std::string& text) {
    const Status s = BuildGltfHands(hands, options, true, &bytes, nullptr);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.message().find(text), std::string::npos) << s.message();
  };
  expect_error({}, "no hand");
  std::vector<GltfHandTrack> bad = t.tracks;
  bad[1].id = 3;
  expect_error(bad, "hand 3 is given twice");
  bad = t.tracks;
  bad[1].frames.pop_back();
  expect_error(bad, "hand 5: its frame times differ");
  bad = t.tracks;
  bad[1].frames[2].time_s += 1e-3;
  expect_error(bad, "hand 5: its frame times differ");
  bad = t.tracks;
  for (GltfPoseFrame& f : bad[1].frames) f.tracked = false;
  expect_error(bad, "hand 5: no tracked hand");
  bad = t.tracks;
  bad[0].frames[1].joints.positions[kIndexTip].y() = std::nan("");
  expect_error(bad, "hand 3: frame 1: joint index_tip");
  bad = t.tracks;
  bad[1].model = nullptr;
  expect_error(bad, "hand 5: no hand model");
  // A mesh of the other handedness for the left hand.
  HandMesh right_mesh;
  right_mesh.handedness = Handedness::kRight;
  options.surface = GltfSurface::kMesh;
  bad = t.tracks;
  bad[0].mesh = &right_mesh;
  bad[1].mesh = &right_mesh;
  expect_error(bad, "hand 5: hand mesh is right but the model is left");
}

TEST(GltfTwoHands, TrackedHandIdsAndTheirLabels) {
  std::vector<PoseRecord> records(4);
  auto add = [&](int frame, int id, const char* label, bool tracked) {
    TrackedHand h;
    h.id = id;
    h.handedness = label;
    h.tracked = tracked;
    records[frame].hands.push_back(h);
  };
  add(0, 2, "left", true);  // id 2: left once, right twice
  add(1, 2, "right", true);
  add(2, 2, "right", true);
  add(0, 0, "left", true);
  add(3, 0, "right", true);  // id 0: a tie, its first label
  add(1, 7, "right", false);  // id 7: never tracked
  std::vector<int> ids;
  std::vector<Handedness> labels;
  TrackedHandIds(records, &ids, &labels);
  EXPECT_EQ(ids, std::vector<int>({0, 2}));
  EXPECT_EQ(labels, std::vector<Handedness>({Handedness::kLeft, Handedness::kRight}));
  TrackedHandIds({}, &ids, &labels);
  EXPECT_TRUE(ids.empty());
}

}  // namespace
}  // namespace gausshand
