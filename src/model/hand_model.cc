#include "gausshand/model/hand_model.h"

#include <cmath>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/core/parts.h"
#include "gausshand/core/rotation.h"

namespace gausshand {
namespace {

using Json = nlohmann::json;

constexpr char kFormat[] = "gausshand.hand_model";
constexpr int kVersion = 1;
// Plausibility bounds (a human hand, metres): anything outside is a broken file.
constexpr double kMaxOffsetM = 0.3;
constexpr double kMaxSigmaM = 0.1;
constexpr double kMaxRadiusM = 0.1;
constexpr double kUnitTolerance = 1e-6;

// Error with the field path, e.g. "gaussians[3].sigma: must be positive and finite".
struct FieldError {
  std::string path;
  std::string what;
};

// Reads typed values out of a parsed JSON document; the first problem is kept with its
// field path and every later read is a no-op, so parsing code reads straight through.
class Reader {
 public:
  bool failed() const { return failed_; }
  const FieldError& error() const { return error_; }

  void Fail(const std::string& path, const std::string& what) {
    if (failed_) return;
    failed_ = true;
    error_ = {path, what};
  }

  const Json* Field(const Json& object, const std::string& object_path, const char* key,
                    bool required = true) {
    if (failed_) return nullptr;
    if (!object.is_object()) {
      Fail(object_path.empty() ? "(top level)" : object_path, "must be an object");
      return nullptr;
    }
    auto it = object.find(key);
    if (it == object.end()) {
      if (required) Fail(Join(object_path, key), "missing");
      return nullptr;
    }
    return &*it;
  }

  double Number(const Json* value, const std::string& path) {
    if (failed_ || value == nullptr) return 0.0;
    if (!value->is_number()) {
      Fail(path, "must be a number");
      return 0.0;
    }
    const double v = value->get<double>();
    if (!std::isfinite(v)) Fail(path, "must be finite");
    return v;
  }

  int Integer(const Json* value, const std::string& path) {
    if (failed_ || value == nullptr) return 0;
    if (!value->is_number_integer()) {
      Fail(path, "must be an integer");
      return 0;
    }
    const int64_t v = value->get<int64_t>();
    if (v < -1000000 || v > 1000000) {
      Fail(path, "integer out of range");
      return 0;
    }
    return static_cast<int>(v);
  }

  std::string String(const Json* value, const std::string& path) {
    if (failed_ || value == nullptr) return {};
    if (!value->is_string()) {
      Fail(path, "must be a string");
      return {};
    }
    return value->get<std::string>();
  }

  // A fixed-length array of finite numbers.
  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const Json* value, const std::string& path) {
    Eigen::Matrix<double, N, 1> out = Eigen::Matrix<double, N, 1>::Zero();
    if (failed_ || value == nullptr) return out;
    if (!value->is_array() || value->size() != static_cast<size_t>(N)) {
      Fail(path, "must be an array of " + std::to_string(N) + " numbers");
      return out;
    }
    for (int i = 0; i < N; ++i) out[i] = Number(&(*value)[i], path + "[" + std::to_string(i) + "]");
    return out;
  }

  Eigen::Quaterniond UnitQuaternion(const Json* value, const std::string& path) {
    const Eigen::Vector4d xyzw = Vector<4>(value, path);
    if (failed_ || value == nullptr) return Eigen::Quaterniond::Identity();
    if (std::abs(xyzw.norm() - 1.0) > kUnitTolerance) {
      Fail(path, "must be a unit quaternion [x, y, z, w] (norm " + std::to_string(xyzw.norm()) +
                     ")");
      return Eigen::Quaterniond::Identity();
    }
    return QuaternionFromXyzw(xyzw);
  }

  const Json* Array(const Json* value, const std::string& path, size_t min_size, size_t max_size) {
    if (failed_ || value == nullptr) return nullptr;
    if (!value->is_array()) {
      Fail(path, "must be an array");
      return nullptr;
    }
    if (value->size() < min_size || value->size() > max_size) {
      Fail(path, min_size == max_size
                     ? "must have " + std::to_string(min_size) + " entries, has " +
                           std::to_string(value->size())
                     : "must have " + std::to_string(min_size) + ".." + std::to_string(max_size) +
                           " entries, has " + std::to_string(value->size()));
      return nullptr;
    }
    return value;
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string Index(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

 private:
  bool failed_ = false;
  FieldError error_;
};

int BoneIndex(const std::string& name) {
  for (int b = 0; b < kNumBones; ++b)
    if (BoneNames()[b] == name) return b;
  return -1;
}

int DofIndex(const std::string& name) {
  for (int k = 0; k < kNumDofs; ++k)
    if (DofNames()[k] == name) return k;
  return -1;
}

// Checks everything IsValid checks, with field paths.
bool ValidateModel(const HandModel& m, FieldError* error) {
  auto fail = [&](const std::string& path, const std::string& what) {
    *error = {path, what};
    return false;
  };
  std::string skeleton_error;
  if (!m.skeleton.IsValid(&skeleton_error)) return fail("skeleton", skeleton_error);
  for (int j = 0; j < kNumJoints; ++j) {
    const double r = m.joint_radii[j];
    if (!std::isfinite(r) || r <= 0.0 || r > kMaxRadiusM)
      return fail("joint_radii[" + std::to_string(j) + "]",
                  "must be positive, finite and at most 0.1 m");
  }
  if (m.gaussians.empty()) return fail("gaussians", "must not be empty");
  for (size_t i = 0; i < m.gaussians.size(); ++i) {
    const ModelGaussian& g = m.gaussians[i];
    const std::string p = "gaussians[" + std::to_string(i) + "]";
    if (g.bone < 0 || g.bone >= kNumBones) return fail(p + ".bone", "bone index out of range");
    if (!g.offset.allFinite() || g.offset.norm() > kMaxOffsetM)
      return fail(p + ".offset", "must be finite and within 0.3 m of the bone");
    if (m.kind == GaussianKind::kIsotropic) {
      if (!std::isfinite(g.sigma) || g.sigma <= 0.0 || g.sigma > kMaxSigmaM)
        return fail(p + ".sigma", "must be positive and finite (at most 0.1 m)");
    } else {
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(g.axes[a]) || g.axes[a] <= 0.0 || g.axes[a] > kMaxSigmaM)
          return fail(p + ".axes[" + std::to_string(a) + "]",
                      "must be positive and finite (at most 0.1 m)");
      if (!g.rotation.coeffs().allFinite() || std::abs(g.rotation.norm() - 1.0) > kUnitTolerance)
        return fail(p + ".rotation", "must be a unit quaternion [x, y, z, w]");
    }
    if (g.part < 1 || g.part >= kNumParts)
      return fail(p + ".part", "must be a hand-part id 1..12 (core/parts.h)");
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(g.color[c]) || g.color[c] < 0.0 || g.color[c] > 1.0)
        return fail(p + ".color[" + std::to_string(c) + "]", "must be in [0, 1]");
  }
  return true;
}

}  // namespace

Eigen::Matrix3d ModelGaussian::CovarianceInBone(GaussianKind kind) const {
  if (kind == GaussianKind::kIsotropic) return sigma * sigma * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = rotation.normalized().toRotationMatrix();
  return R * axes.cwiseAbs2().asDiagonal() * R.transpose();
}

bool HandModel::IsValid(std::string* error) const {
  FieldError e;
  if (ValidateModel(*this, &e)) return true;
  if (error) *error = e.path + ": " + e.what;
  return false;
}

const char* GaussianKindName(GaussianKind kind) {
  return kind == GaussianKind::kIsotropic ? "sog" : "sag";
}

namespace {

Status ParseDocument(const Json& doc, const std::string& source, HandModel* model) {
  Reader r;
  HandModel m;
  m.gaussians.clear();

  const std::string format = r.String(r.Field(doc, "", "format"), "format");
  if (!r.failed() && format != kFormat)
    r.Fail("format", "must be \"" + std::string(kFormat) + "\", is \"" + format + "\"");
  const int version = r.Integer(r.Field(doc, "", "version"), "version");
  if (!r.failed() && version != kVersion)
    r.Fail("version", "unsupported version " + std::to_string(version) + " (this build reads 1)");
  if (const Json* name = r.Field(doc, "", "name", false)) m.name = r.String(name, "name");
  const std::string kind = r.String(r.Field(doc, "", "kind"), "kind");
  if (!r.failed()) {
    if (kind == "sog") m.kind = GaussianKind::kIsotropic;
    else if (kind == "sag") m.kind = GaussianKind::kAnisotropic;
    else r.Fail("kind", "must be \"sog\" or \"sag\", is \"" + kind + "\"");
  }
  const std::string hand = r.String(r.Field(doc, "", "handedness"), "handedness");
  if (!r.failed()) {
    if (hand == "right") m.skeleton.handedness = Handedness::kRight;
    else if (hand == "left") m.skeleton.handedness = Handedness::kLeft;
    else r.Fail("handedness", "must be \"right\" or \"left\", is \"" + hand + "\"");
  }

  // Skeleton.
  const Json* skel = r.Field(doc, "", "skeleton");
  if (skel && !r.failed()) {
    const Json* bones = r.Array(r.Field(*skel, "skeleton", "bones"), "skeleton.bones", kNumBones,
                                kNumBones);
    for (int b = 0; bones && b < kNumBones && !r.failed(); ++b) {
      const std::string p = Reader::Index("skeleton.bones", b);
      const Json& jb = (*bones)[b];
      const std::string name = r.String(r.Field(jb, p, "name"), p + ".name");
      if (!r.failed() && name != BoneNames()[b])
        r.Fail(p + ".name", "must be \"" + BoneNames()[b] + "\" (bones in BoneNames() order), is \"" +
                                name + "\"");
      m.skeleton.bones[b].parent_from_bone_translation = r.Vector<3>(
          r.Field(jb, p, "parent_from_bone_translation"), p + ".parent_from_bone_translation");
      const Json* rot = r.Field(jb, p, "parent_from_bone_rotation");
      if (rot)
        m.skeleton.bones[b].parent_from_bone_rotation =
            r.UnitQuaternion(rot, p + ".parent_from_bone_rotation");
    }
    const Json* tips = r.Array(r.Field(*skel, "skeleton", "tip_offsets"), "skeleton.tip_offsets",
                               kNumFingers, kNumFingers);
    for (int f = 0; tips && f < kNumFingers; ++f)
      m.skeleton.tip_offsets[f] = r.Vector<3>(&(*tips)[f], Reader::Index("skeleton.tip_offsets", f));
    if (const Json* limits = r.Field(*skel, "skeleton", "limits", false)) {
      if (!limits->is_object()) r.Fail("skeleton.limits", "must be an object {dof_name: [lo, hi]}");
      for (auto it = limits->begin(); !r.failed() && it != limits->end(); ++it) {
        const std::string p = "skeleton.limits." + it.key();
        const int k = DofIndex(it.key());
        if (k < 6) {
          r.Fail(p, k < 0 ? "unknown DOF name" : "global DOFs have no limits");
          break;
        }
        const Eigen::Vector2d lh = r.Vector<2>(&it.value(), p);
        if (!r.failed() && !(lh[0] <= lh[1])) r.Fail(p, "lower limit must be <= upper limit");
        m.skeleton.limits.lower[k] = lh[0];
        m.skeleton.limits.upper[k] = lh[1];
      }
    }
  }

  // Joint radii (optional; defaults when absent).
  if (const Json* radii = r.Array(r.Field(doc, "", "joint_radii", false), "joint_radii", kNumJoints,
                                  kNumJoints)) {
    for (int j = 0; j < kNumJoints; ++j)
      m.joint_radii[j] = r.Number(&(*radii)[j], Reader::Index("joint_radii", j));
  }

  // Gaussians.
  const Json* gs = r.Array(r.Field(doc, "", "gaussians"), "gaussians", 1, 10000);
  for (size_t i = 0; gs && i < gs->size() && !r.failed(); ++i) {
    const std::string p = Reader::Index("gaussians", i);
    const Json& jg = (*gs)[i];
    ModelGaussian g;
    const std::string bone = r.String(r.Field(jg, p, "bone"), p + ".bone");
    if (!r.failed()) {
      g.bone = BoneIndex(bone);
      if (g.bone < 0) r.Fail(p + ".bone", "unknown bone name \"" + bone + "\"");
    }
    g.offset = r.Vector<3>(r.Field(jg, p, "offset"), p + ".offset");
    if (m.kind == GaussianKind::kIsotropic) {
      g.sigma = r.Number(r.Field(jg, p, "sigma"), p + ".sigma");
      if (!r.failed() && jg.contains("axes"))
        r.Fail(p + ".axes", "isotropic (sog) models take \"sigma\", not \"axes\"");
    } else {
      g.axes = r.Vector<3>(r.Field(jg, p, "axes"), p + ".axes");
      g.rotation = r.UnitQuaternion(r.Field(jg, p, "rotation"), p + ".rotation");
      if (!r.failed() && jg.contains("sigma"))
        r.Fail(p + ".sigma", "anisotropic (sag) models take \"axes\" and \"rotation\", not \"sigma\"");
    }
    g.part = r.Integer(r.Field(jg, p, "part"), p + ".part");
    if (const Json* color = r.Field(jg, p, "color", false)) g.color = r.Vector<3>(color, p + ".color");
    m.gaussians.push_back(g);
  }

  if (r.failed()) return Status::Error(source + ": " + r.error().path + ": " + r.error().what);
  FieldError e;
  if (!ValidateModel(m, &e)) return Status::Error(source + ": " + e.path + ": " + e.what);
  *model = std::move(m);
  return Status::Ok();
}

}  // namespace

Status ParseHandModel(const std::string& json_text, const std::string& source, HandModel* model) {
  GH_CHECK(model != nullptr, "model output is null");
  Json doc;
  try {
    doc = Json::parse(json_text);
  } catch (const Json::exception& e) {
    return Status::Error(source + ": not valid JSON: " + e.what());
  }
  // The reader checks types before every access; this is a net for anything it missed.
  try {
    return ParseDocument(doc, source, model);
  } catch (const Json::exception& e) {
    return Status::Error(source + ": malformed model: " + e.what());
  }
}

Status LoadHandModel(const std::string& path, HandModel* model) {
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(path, &text));
  return ParseHandModel(text, path, model);
}

std::string SerializeHandModel(const HandModel& model) {
  // nlohmann::ordered_json keeps the documented field order; doubles are printed with the
  // shortest representation that reads back to the same bits.
  using OJson = nlohmann::ordered_json;
  auto vec = [](const auto& v) {
    OJson a = OJson::array();
    for (int i = 0; i < v.size(); ++i) a.push_back(static_cast<double>(v[i]));
    return a;
  };
  OJson doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  doc["name"] = model.name;
  doc["kind"] = GaussianKindName(model.kind);
  doc["handedness"] = HandednessName(model.skeleton.handedness);
  OJson skel;
  OJson bones = OJson::array();
  for (int b = 0; b < kNumBones; ++b) {
    OJson jb;
    jb["name"] = BoneNames()[b];
    jb["parent_from_bone_translation"] = vec(model.skeleton.bones[b].parent_from_bone_translation);
    jb["parent_from_bone_rotation"] =
        vec(QuaternionToXyzw(model.skeleton.bones[b].parent_from_bone_rotation));
    bones.push_back(jb);
  }
  skel["bones"] = bones;
  OJson tips = OJson::array();
  for (const auto& t : model.skeleton.tip_offsets) tips.push_back(vec(t));
  skel["tip_offsets"] = tips;
  OJson limits = OJson::object();
  for (int k = 6; k < kNumDofs; ++k)
    limits[DofNames()[k]] = {model.skeleton.limits.lower[k], model.skeleton.limits.upper[k]};
  skel["limits"] = limits;
  doc["skeleton"] = skel;
  OJson radii = OJson::array();
  for (double r : model.joint_radii) radii.push_back(r);
  doc["joint_radii"] = radii;
  OJson gs = OJson::array();
  for (const ModelGaussian& g : model.gaussians) {
    OJson jg;
    jg["bone"] = g.bone >= 0 && g.bone < kNumBones ? BoneNames()[g.bone] : std::string("?");
    jg["offset"] = vec(g.offset);
    if (model.kind == GaussianKind::kIsotropic) {
      jg["sigma"] = g.sigma;
    } else {
      jg["axes"] = vec(g.axes);
      jg["rotation"] = vec(QuaternionToXyzw(g.rotation));
    }
    jg["part"] = g.part;
    jg["color"] = vec(g.color);
    gs.push_back(jg);
  }
  doc["gaussians"] = gs;

  // Readable layout: numeric arrays on one line, each bone and Gaussian on one line.
  std::ostringstream out;
  const std::function<void(const OJson&, int, bool)> dump = [&](const OJson& j, int indent,
                                                                bool inline_objects) {
    const std::string pad(indent, ' ');
    const std::string pad_in(indent + 2, ' ');
    if (j.is_object()) {
      if (inline_objects) {
        out << "{";
        size_t n = 0;
        for (auto it = j.begin(); it != j.end(); ++it, ++n) {
          out << (n ? ", " : "") << OJson(it.key()).dump() << ": ";
          dump(it.value(), 0, true);
        }
        out << "}";
        return;
      }
      out << "{\n";
      size_t n = 0;
      for (auto it = j.begin(); it != j.end(); ++it, ++n) {
        out << pad_in << OJson(it.key()).dump() << ": ";
        dump(it.value(), indent + 2, false);
        out << (n + 1 < j.size() ? ",\n" : "\n");
      }
      out << pad << "}";
    } else if (j.is_array()) {
      bool scalars = true;
      for (const OJson& e : j) scalars = scalars && !e.is_structured();
      if (scalars || inline_objects) {
        out << "[";
        for (size_t i = 0; i < j.size(); ++i) {
          out << (i ? ", " : "");
          dump(j[i], 0, true);
        }
        out << "]";
        return;
      }
      out << "[\n";
      for (size_t i = 0; i < j.size(); ++i) {
        out << pad_in;
        dump(j[i], indent + 2, true);
        out << (i + 1 < j.size() ? ",\n" : "\n");
      }
      out << pad << "]";
    } else {
      out << j.dump();
    }
  };
  dump(doc, 0, false);
  out << "\n";
  return out.str();
}

Status SaveHandModel(const std::string& path, const HandModel& model) {
  std::string error;
  if (!model.IsValid(&error)) return Status::Error(path + ": refusing to write an invalid model: " + error);
  return WriteFileAtomically(path, SerializeHandModel(model));
}

HandModel MirrorModel(const HandModel& model) {
  HandModel out = model;
  out.skeleton = MirrorDefinition(model.skeleton);
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  for (ModelGaussian& g : out.gaussians) {
    g.offset = S * g.offset;
    g.rotation = Eigen::Quaterniond(S * g.rotation.toRotationMatrix() * S).normalized();
  }
  return out;
}

HandModel ScaleModel(const HandModel& model, double scale) {
  GH_CHECK(std::isfinite(scale) && scale > 0.0, "scale must be positive and finite");
  HandModel out = model;
  out.skeleton = ScaleDefinition(model.skeleton, scale);
  for (ModelGaussian& g : out.gaussians) {
    g.offset *= scale;
    g.sigma *= scale;
    g.axes *= scale;
  }
  for (double& r : out.joint_radii) r *= scale;
  return out;
}

HandModel ScaleFingerModel(const HandModel& model, int finger, double factor) {
  GH_CHECK(finger >= 0 && finger < kNumFingers, "finger out of range");
  GH_CHECK(std::isfinite(factor) && factor > 0.0, "factor must be positive and finite");
  HandModel out = model;
  const int distal = DistalBone(finger);
  const int first = finger == 0 ? 2 : distal - 2;  // the proximal phalanx
  for (int b = first + 1; b <= distal; ++b) out.skeleton.bones[b].parent_from_bone_translation *= factor;
  out.skeleton.tip_offsets[finger] *= factor;
  for (ModelGaussian& g : out.gaussians)
    if (g.bone >= first && g.bone <= distal) g.offset.z() *= factor;
  return out;
}

void PoseGaussians(const HandModel& model, const PoseKinematics& kinematics,
                   std::vector<WorldGaussian>* out) {
  GH_CHECK(out != nullptr, "output is null");
  out->resize(model.gaussians.size());
  const bool iso = model.kind == GaussianKind::kIsotropic;
  for (size_t i = 0; i < model.gaussians.size(); ++i) {
    const ModelGaussian& g = model.gaussians[i];
    const Eigen::Isometry3d& T = kinematics.world_from_bone[g.bone];
    WorldGaussian& w = (*out)[i];
    w.mean = T * g.offset;
    if (iso) {
      w.sigma = g.sigma;
      w.covariance = g.sigma * g.sigma * Eigen::Matrix3d::Identity();
    } else {
      w.sigma = 0.0;
      const Eigen::Matrix3d R = T.linear() * g.rotation.toRotationMatrix();
      w.covariance = R * g.axes.cwiseAbs2().asDiagonal() * R.transpose();
    }
    w.part = g.part;
    w.bone = g.bone;
  }
}

double WristToMiddleTipLength(const SkeletonDefinition& skeleton) {
  const Skeleton sk(skeleton);
  PoseKinematics kin;
  sk.Compute(Dofs::Zero(), &kin);
  return (sk.Fingertip(kin, 2) - kin.world_from_bone[0].translation()).norm();
}

}  // namespace gausshand
