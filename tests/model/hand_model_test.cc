#include "gausshand/model/hand_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>

#include "gausshand/core/file_util.h"
#include "gausshand/core/parts.h"
#include "gausshand/core/rotation.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

// A model with awkward doubles (full-precision random values) to test exact round trips.
HandModel MakeModel(GaussianKind kind, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HandModel m;
  m.name = "test \"model\"";
  m.kind = kind;
  m.skeleton = DefaultRightHandDefinition();
  for (int i = 0; i < 25; ++i) {
    ModelGaussian g;
    g.bone = i % kNumBones;
    g.offset = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.02;
    if (kind == GaussianKind::kIsotropic) {
      g.sigma = 0.005 + 0.004 * std::abs(u(rng));
    } else {
      g.axes = Eigen::Vector3d(0.004, 0.006, 0.011) + 0.002 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      g.rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    }
    g.part = 1 + i % 12;
    g.color = Eigen::Vector3d(0.5 + 0.4 * u(rng), 0.5, 1.0 / 3.0);
    m.gaussians.push_back(g);
  }
  m.joint_radii[3] = 0.1 / 7.0;
  return m;
}

void ExpectBitExact(const HandModel& a, const HandModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.skeleton.handedness, b.skeleton.handedness);
  for (int i = 0; i < kNumBones; ++i) {
    EXPECT_TRUE((a.skeleton.bones[i].parent_from_bone_translation.array() ==
                 b.skeleton.bones[i].parent_from_bone_translation.array()).all()) << i;
    EXPECT_TRUE((a.skeleton.bones[i].parent_from_bone_rotation.coeffs().array() ==
                 b.skeleton.bones[i].parent_from_bone_rotation.coeffs().array()).all()) << i;
  }
  for (int f = 0; f < kNumFingers; ++f)
    EXPECT_TRUE((a.skeleton.tip_offsets[f].array() == b.skeleton.tip_offsets[f].array()).all());
  for (int k = 6; k < kNumDofs; ++k) {
    EXPECT_EQ(a.skeleton.limits.lower[k], b.skeleton.limits.lower[k]);
    EXPECT_EQ(a.skeleton.limits.upper[k], b.skeleton.limits.upper[k]);
  }
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(a.joint_radii[j], b.joint_radii[j]);
  ASSERT_EQ(a.gaussians.size(), b.gaussians.size());
  for (size_t i = 0; i < a.gaussians.size(); ++i) {
    const ModelGaussian& x = a.gaussians[i];
    const ModelGaussian& y = b.gaussians[i];
    EXPECT_EQ(x.bone, y.bone);
    EXPECT_TRUE((x.offset.array() == y.offset.array()).all()) << i;
    EXPECT_EQ(x.sigma, y.sigma);
    EXPECT_TRUE((x.axes.array() == y.axes.array()).all()) << i;
    EXPECT_TRUE((x.rotation.coeffs().array() == y.rotation.coeffs().array()).all()) << i;
    EXPECT_EQ(x.part, y.part);
    EXPECT_TRUE((x.color.array() == y.color.array()).all()) << i;
  }
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gausshand_model_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(HandModel, SaveLoadIsBitExact) {
  for (GaussianKind kind : {GaussianKind::kIsotropic, GaussianKind::kAnisotropic}) {
    const HandModel m = MakeModel(kind, kind == GaussianKind::kIsotropic ? 1 : 2);
    std::string error;
    ASSERT_TRUE(m.IsValid(&error)) << error;
    const std::string path = TempPath(std::string("rt_") + GaussianKindName(kind) + ".json");
    ASSERT_TRUE(SaveHandModel(path, m).ok());
    HandModel loaded;
    const Status s = LoadHandModel(path, &loaded);
    ASSERT_TRUE(s.ok()) << s.message();
    ExpectBitExact(m, loaded);
    // And the text is a fixed point.
    EXPECT_EQ(SerializeHandModel(m), SerializeHandModel(loaded));
    std::filesystem::remove(path);
  }
}

TEST(HandModel, LeftHandRoundTrip) {
  const HandModel m = MirrorModel(MakeModel(GaussianKind::kAnisotropic, 3));
  EXPECT_EQ(m.skeleton.handedness, Handedness::kLeft);
  HandModel loaded;
  ASSERT_TRUE(ParseHandModel(SerializeHandModel(m), "mem", &loaded).ok());
  ExpectBitExact(m, loaded);
}

TEST(HandModel, MirrorMirrorsWorldGaussians) {
  const HandModel right = MakeModel(GaussianKind::kAnisotropic, 4);
  const HandModel left = MirrorModel(right);
  Dofs dofs = Dofs::Zero();
  for (int k = 6; k < kNumDofs; ++k) dofs[k] = 0.1 * (k % 5);
  PoseKinematics kr, kl;
  Skeleton(right.skeleton).Compute(dofs, &kr);
  Skeleton(left.skeleton).Compute(dofs, &kl);
  std::vector<WorldGaussian> gr, gl;
  PoseGaussians(right, kr, &gr);
  PoseGaussians(left, kl, &gl);
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  ASSERT_EQ(gr.size(), gl.size());
  for (size_t i = 0; i < gr.size(); ++i) {
    EXPECT_LT((S * gr[i].mean - gl[i].mean).norm(), 1e-12);
    EXPECT_LT((S * gr[i].covariance * S - gl[i].covariance).norm(), 1e-12);
  }
}

TEST(HandModel, PoseGaussiansMatchesBoneTransform) {
  const HandModel m = MakeModel(GaussianKind::kAnisotropic, 5);
  Dofs dofs = Dofs::Zero();
  dofs.head<3>() = Eigen::Vector3d(0.1, -0.05, 0.4);
  dofs.segment<3>(3) = Eigen::Vector3d(0.3, -0.2, 1.0);
  dofs[14] = 0.7;
  PoseKinematics kin;
  Skeleton(m.skeleton).Compute(dofs, &kin);
  std::vector<WorldGaussian> w;
  PoseGaussians(m, kin, &w);
  ASSERT_EQ(w.size(), m.gaussians.size());
  for (size_t i = 0; i < w.size(); ++i) {
    const ModelGaussian& g = m.gaussians[i];
    const Eigen::Isometry3d& T = kin.world_from_bone[g.bone];
    EXPECT_LT((w[i].mean - T * g.offset).norm(), 1e-15);
    // Covariance: eigenvalues are the squared axes, and the first principal axis maps.
    const Eigen::Vector3d a = T.linear() * (g.rotation * Eigen::Vector3d::UnitX());
    EXPECT_NEAR(a.dot(w[i].covariance * a), g.axes[0] * g.axes[0], 1e-15);
    EXPECT_NEAR(w[i].covariance.determinant(),
                std::pow(g.axes[0] * g.axes[1] * g.axes[2], 2), 1e-18);
    EXPECT_EQ(w[i].part, g.part);
    EXPECT_EQ(w[i].bone, g.bone);
  }
  const HandModel iso = MakeModel(GaussianKind::kIsotropic, 6);
  PoseGaussians(iso, kin, &w);
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_DOUBLE_EQ(w[i].sigma, iso.gaussians[i].sigma);
    EXPECT_LT((w[i].covariance - std::pow(iso.gaussians[i].sigma, 2) * Eigen::Matrix3d::Identity())
                  .norm(), 1e-18);
  }
}

TEST(HandModel, ScaleScalesEverything) {
  const HandModel m = MakeModel(GaussianKind::kIsotropic, 7);
  const HandModel s = ScaleModel(m, 0.9);
  EXPECT_NEAR(WristToMiddleTipLength(s.skeleton), 0.9 * WristToMiddleTipLength(m.skeleton), 1e-12);
  EXPECT_DOUBLE_EQ(s.gaussians[3].sigma, 0.9 * m.gaussians[3].sigma);
  EXPECT_DOUBLE_EQ(s.joint_radii[0], 0.9 * m.joint_radii[0]);
}

// A finger's factor lengthens that finger's phalanges and nothing else: its tip moves out
// along the finger by (factor - 1) times the MCP-to-tip length at rest, the other tips and
// all sizes stay.
TEST(HandModel, ScaleFingerLengthensOneFinger) {
  const HandModel m = MakeModel(GaussianKind::kIsotropic, 7);
  for (int f = 0; f < kNumFingers; ++f) {
    const HandModel s = ScaleFingerModel(m, f, 1.1);
    const HandJoints a = ComputeJoints(Skeleton(m.skeleton), Dofs::Zero());
    const HandJoints b = ComputeJoints(Skeleton(s.skeleton), Dofs::Zero());
    const int tip = FingertipJoints()[f];
    const int base = f == 0 ? tip - 2 : tip - 3;  // the MCP joint
    EXPECT_LT((b.positions[base] - a.positions[base]).norm(), 1e-12) << f;
    // Straight fingers at rest: the chain from the MCP lengthens by 10 %.
    double la = 0, lb = 0;
    for (int j = base; j < tip; ++j) {
      la += (a.positions[j + 1] - a.positions[j]).norm();
      lb += (b.positions[j + 1] - b.positions[j]).norm();
    }
    EXPECT_NEAR(lb, 1.1 * la, 1e-9) << f;
    for (int g = 0; g < kNumFingers; ++g) {
      if (g == f) continue;
      EXPECT_LT((b.positions[FingertipJoints()[g]] - a.positions[FingertipJoints()[g]]).norm(), 1e-12);
    }
    for (size_t i = 0; i < m.gaussians.size(); ++i) EXPECT_EQ(s.gaussians[i].sigma, m.gaussians[i].sigma);
    EXPECT_EQ(s.joint_radii, m.joint_radii);
  }
  const HandModel same = ScaleFingerModel(m, 2, 1.0);
  EXPECT_EQ(SerializeHandModel(same), SerializeHandModel(m));
}

// Malformed input: each case edits a valid document and checks the error names the source
// and the field.
struct BadCase {
  std::string find;
  std::string replace;
  std::string expected;  // substring of the error
};

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the document";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Each case applied to `good` fails to parse as `source`, with an error naming the source
// and the case's field.
void ExpectEachRejected(const std::string& good, const std::vector<BadCase>& cases,
                        const std::string& source) {
  for (const BadCase& c : cases) {
    HandModel m;
    const Status s = ParseHandModel(Replace(good, c.find, c.replace), source, &m);
    ASSERT_FALSE(s.ok()) << c.replace;
    EXPECT_NE(s.message().find(source + ": "), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(c.expected), std::string::npos)
        << "expected '" << c.expected << "' in: " << s.message();
  }
}

TEST(HandModel, RejectsMalformedIsotropic) {
  const std::string good = SerializeHandModel(MakeModel(GaussianKind::kIsotropic, 8));
  HandModel out;
  ASSERT_TRUE(ParseHandModel(good, "models/x.json", &out).ok());
  const std::vector<BadCase> cases = {
      {"\"format\": \"gausshand.hand_model\"", "\"format\": \"other\"", "format: must be"},
      {"\"version\": 1", "\"version\": 2", "version: unsupported"},
      {"\"version\": 1", "\"version\": \"1\"", "version: must be an integer"},
      {"\"kind\": \"sog\"", "\"kind\": \"xyz\"", "kind: must be"},
      {"\"handedness\": \"right\"", "\"handedness\": 3", "handedness: must be a string"},
      {"\"name\": \"wrist\"", "\"name\": \"wrust\"", "skeleton.bones[0].name: must be \"wrist\""},
      {"\"parent_from_bone_translation\": [", "\"parent_from_bone_translation\": [1, ",
       "skeleton.bones[0].parent_from_bone_translation: must be an array of 3 numbers"},
      {"\"parent_from_bone_rotation\": [", "\"parent_from_bone_rotation\": [0.5, ",
       "skeleton.bones[0].parent_from_bone_rotation: must be an array of 4"},
      {"\"tip_offsets\": [", "\"tip_offsets\": [[0, 0, -0.01], ", "skeleton.tip_offsets: must have 5"},
      {"\"thumb_cmc_flexion\": [", "\"thumb_cmc_flexion\": [1e999, ",
       "not valid JSON"},  // overflow is a parse error in nlohmann
      {"\"thumb_cmc_flexion\"", "\"thumb_cmc_flexon\"", "skeleton.limits.thumb_cmc_flexon: unknown DOF"},
      {"\"joint_radii\": [", "\"joint_radii\": [0.01, ", "joint_radii: must have 26 entries"},
      {"\"bone\": \"wrist\"", "\"bone\": \"elbow\"", "gaussians[0].bone: unknown bone name"},
      {"\"bone\": \"wrist\"", "\"bone\": 0", "gaussians[0].bone: must be a string"},
      {"\"sigma\": ", "\"sigma\": -", "gaussians[0].sigma: must be positive and finite"},
      {"\"sigma\": ", "\"sigma\": 1e300 * 0 + ", "not valid JSON"},
      {"\"sigma\": ", "\"sigma\": NaN, \"x\": ", "not valid JSON"},
      {"\"sigma\": ", "\"sigma\": 5e2, \"x\": ", "gaussians[0].sigma: must be positive and finite"},
      {"\"sigma\": ", "\"s\": ", "gaussians[0].sigma: missing"},
      {"\"part\": 1", "\"part\": 1.5", "gaussians[0].part: must be an integer"},
      {"\"part\": 1", "\"part\": 99", "gaussians[0].part: must be a hand-part id"},
      {"\"offset\": [", "\"offset\": [\"a\", ", "gaussians[0].offset: must be an array of 3"},
      {"\"color\": [", "\"color\": [2, 0, ", "gaussians[0].color: must be an array of 3"},
      {"\"gaussians\": [", "\"gaussians\": 7, \"x\": [", "gaussians: must be an array"},
  };
  ExpectEachRejected(good, cases, "models/x.json");
}

TEST(HandModel, RejectsMalformedAnisotropic) {
  const std::string good = SerializeHandModel(MakeModel(GaussianKind::kAnisotropic, 9));
  const std::vector<BadCase> cases = {
      {"\"rotation\": [", "\"rotation\": [0.9, 0.9, 0.9, 0.9], \"x\": [",
       "gaussians[0].rotation: must be a unit quaternion"},
      {"\"axes\": [", "\"axes\": [0, 0.01, 0.01], \"x\": [", "gaussians[0].axes[0]: must be positive"},
      {"\"axes\": [", "\"axes\": [0.01, 0.01], \"x\": [", "gaussians[0].axes: must be an array of 3"},
      {"\"axes\": [", "\"sigma\": 0.01, \"axes\": [", "gaussians[0].sigma: anisotropic"},
      {"\"rotation\": [", "\"rot\": [", "gaussians[0].rotation: missing"},
  };
  ExpectEachRejected(good, cases, "models/y.json");
  // A non-unit bone rotation.
  HandModel bad = MakeModel(GaussianKind::kAnisotropic, 9);
  std::string text = SerializeHandModel(bad);
  bad.skeleton.bones[5].parent_from_bone_rotation.coeffs() *= 1.01;
  HandModel m;
  Status s = ParseHandModel(SerializeHandModel(bad), "models/y.json", &m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("skeleton.bones[5].parent_from_bone_rotation: must be a unit"),
            std::string::npos) << s.message();
}

TEST(HandModel, RejectsTruncatedAndMissing) {
  const std::string good = SerializeHandModel(MakeModel(GaussianKind::kIsotropic, 10));
  HandModel m;
  m.name = "untouched";
  for (size_t len : {size_t{0}, size_t{1}, good.size() / 3, good.size() / 2, good.size() - 3}) {
    const Status s = ParseHandModel(good.substr(0, len), "cut.json", &m);
    ASSERT_FALSE(s.ok()) << len;
    EXPECT_EQ(s.message().rfind("cut.json: ", 0), 0u) << s.message();
  }
  EXPECT_EQ(m.name, "untouched");  // output left alone on failure
  for (const char* field : {"\"format\"", "\"kind\"", "\"handedness\"", "\"skeleton\"",
                            "\"gaussians\"", "\"bones\"", "\"tip_offsets\""}) {
    const std::string text = Replace(good, field, "\"renamed\"");
    const Status s = ParseHandModel(text, "miss.json", &m);
    ASSERT_FALSE(s.ok()) << field;
    EXPECT_NE(s.message().find(std::string(field).substr(1, std::string(field).size() - 2) +
                               ": missing"), std::string::npos) << s.message();
  }
  EXPECT_FALSE(ParseHandModel("[1, 2]", "arr.json", &m).ok());
  EXPECT_FALSE(ParseHandModel("{\"format\": \"gausshand.hand_model\", \"version\": 1, \"kind\": "
                              "\"sog\", \"handedness\": \"right\", \"skeleton\": {}, "
                              "\"gaussians\": []}", "empty.json", &m).ok());
  const Status s = LoadHandModel("/nonexistent/model.json", &m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/model.json"), std::string::npos);
}

TEST(HandModel, SaveRefusesInvalidAndKeepsOldFile) {
  const std::string path = TempPath("keep.json");
  const HandModel good = MakeModel(GaussianKind::kIsotropic, 11);
  ASSERT_TRUE(SaveHandModel(path, good).ok());
  HandModel bad = good;
  bad.gaussians[2].sigma = std::nan("");
  const Status s = SaveHandModel(path, bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("gaussians[2].sigma"), std::string::npos) << s.message();
  HandModel loaded;
  ASSERT_TRUE(LoadHandModel(path, &loaded).ok());
  ExpectBitExact(good, loaded);
  std::filesystem::remove(path);
}

// Values that parse as JSON but are out of range: huge, infinite-like, bad colour.
TEST(HandModel, RejectsOutOfRangeValues) {
  struct Edit {
    std::function<void(HandModel*)> apply;
    std::string expected;
  };
  const std::vector<Edit> edits = {
      {[](HandModel* m) { m->gaussians[4].offset.x() = 1e200; }, "gaussians[4].offset: must be finite"},
      {[](HandModel* m) { m->gaussians[4].color.y() = 1.5; }, "gaussians[4].color[1]: must be in [0, 1]"},
      {[](HandModel* m) { m->joint_radii[7] = 0.0; }, "joint_radii[7]: must be positive"},
      {[](HandModel* m) { m->skeleton.bones[3].parent_from_bone_translation.z() = 1e30; },
       "skeleton"},
      {[](HandModel* m) { m->skeleton.limits.lower[10] = 2.0; }, "skeleton.limits.index_mcp_flexion"},
  };
  for (const Edit& e : edits) {
    HandModel m = MakeModel(GaussianKind::kIsotropic, 12);
    e.apply(&m);
    HandModel out;
    const Status s = ParseHandModel(SerializeHandModel(m), "models/z.json", &out);
    ASSERT_FALSE(s.ok()) << e.expected;
    EXPECT_EQ(s.message().rfind("models/z.json: ", 0), 0u) << s.message();
    EXPECT_NE(s.message().find(e.expected), std::string::npos)
        << "expected '" << e.expected << "' in: " << s.message();
  }
}

// Random byte edits never crash the parser; every failure names the source.
TEST(HandModel, SurvivesRandomCorruption) {
  const std::string good = SerializeHandModel(MakeModel(GaussianKind::kAnisotropic, 13));
  std::mt19937 rng(42);
  const std::string alphabet = "{}[],:\"0123456789.-eE ntrufalsx";
  int rejected = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string text = good;
    const int edits = 1 + trial % 4;
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % text.size();
      text[at] = alphabet[rng() % alphabet.size()];
    }
    HandModel m;
    const Status s = ParseHandModel(text, "fuzz.json", &m);
    if (!s.ok()) {
      ++rejected;
      EXPECT_EQ(s.message().rfind("fuzz.json: ", 0), 0u) << s.message();
    } else {
      std::string error;
      EXPECT_TRUE(m.IsValid(&error)) << error;
    }
  }
  EXPECT_GT(rejected, 200);
}

// The shipped defaults load, have the documented sizes and cover an adult hand.
TEST(HandModel, ShippedModelsLoad) {
  for (const char* file : {"hand_sog.json", "hand_sag.json"}) {
    const std::string path = testing_support::ModelsDir() + "/" + file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not generated yet";
    HandModel m;
    const Status s = LoadHandModel(path, &m);
    ASSERT_TRUE(s.ok()) << s.message();
    if (m.kind == GaussianKind::kIsotropic) {
      EXPECT_GE(m.gaussians.size(), 25u);
      EXPECT_LE(m.gaussians.size(), 40u);
    } else {
      EXPECT_GE(m.gaussians.size(), 16u);
      EXPECT_LE(m.gaussians.size(), 22u);
    }
    const double len = WristToMiddleTipLength(m.skeleton);
    EXPECT_GT(len, 0.17);
    EXPECT_LT(len, 0.21);
    // Every finger part appears.
    std::array<int, kNumParts> count{};
    for (const ModelGaussian& g : m.gaussians) ++count[g.part];
    for (int p = kPartPalm; p < kNumParts; ++p) EXPECT_GT(count[p], 0) << PartNames()[p];
    // Saving reproduces the file byte for byte.
    std::string text;
    ASSERT_TRUE(ReadFile(path, &text).ok());
    EXPECT_EQ(SerializeHandModel(m), text) << file;
  }
}

}  // namespace
}  // namespace gausshand
