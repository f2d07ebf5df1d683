#include "gausshand/io/sequence.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "gausshand/core/file_util.h"
#include "gausshand/io/png.h"
#include "io/json_util.h"

namespace gausshand {
namespace {

using io_internal::FieldError;
using io_internal::Json;
using io_internal::ReadRequired;
using io_internal::Sub;
using io_internal::ToDouble;
using io_internal::ToInt;
using io_internal::ToString;

constexpr char kFormatName[] = "gausshand.sequence";
constexpr int kMaxVersion = 1;
constexpr char kLabelsPattern[] = "labels/{:06d}.png";

std::string JoinPath(const std::string& folder, const std::string& relative) {
  return (std::filesystem::path(folder) / relative).string();
}

bool FileExists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

// Parses one placeholder body (between '{' and '}'): "", ":d", ":Nd", ":0Nd".
bool ParseSpec(const std::string& spec, bool* zero_pad, int* width) {
  *zero_pad = false;
  *width = 0;
  if (spec.empty()) return true;
  if (spec[0] != ':' || spec.back() != 'd') return false;
  std::string digits = spec.substr(1, spec.size() - 2);
  if (!digits.empty() && digits[0] == '0') {
    *zero_pad = true;
    digits = digits.substr(1);
  }
  if (digits.size() > 2) return false;
  for (char c : digits)
    if (c < '0' || c > '9') return false;
  *width = digits.empty() ? 0 : std::stoi(digits);
  return !(*zero_pad && digits.empty());
}

Status ParseCamera(const Json& cj, const std::string& where, const std::string& field,
                   Camera* camera, std::string* pattern) {
  if (!cj.is_object()) return FieldError(where, field, "must be an object");
  GH_RETURN_IF_ERROR(ReadRequired(cj, "name", where, field, ToString, &camera->name));
  if (camera->name.empty() || camera->name.find('/') != std::string::npos)
    return FieldError(where, Sub(field, "name"), "must be non-empty and contain no '/'");
  std::string kind;
  GH_RETURN_IF_ERROR(ReadRequired(cj, "kind", where, field, ToString, &kind));
  if (kind == "depth")
    camera->kind = CameraKind::kDepth;
  else if (kind == "color")
    camera->kind = CameraKind::kColor;
  else
    return FieldError(where, Sub(field, "kind"), "must be \"depth\" or \"color\", is \"" + kind + "\"");
  for (const auto& [key, out] :
       {std::pair<const char*, int*>{"width", &camera->width}, {"height", &camera->height}}) {
    GH_RETURN_IF_ERROR(ReadRequired(cj, key, where, field, ToInt, out));
    if (*out <= 0 || *out > 16384) return FieldError(where, Sub(field, key), "must be in 1..16384");
  }
  for (const auto& [key, out] : {std::pair<const char*, double*>{"fx", &camera->fx},
                                 {"fy", &camera->fy},
                                 {"cx", &camera->cx},
                                 {"cy", &camera->cy}})
    GH_RETURN_IF_ERROR(ReadRequired(cj, key, where, field, ToDouble, out));
  if (!(camera->fx > 0)) return FieldError(where, Sub(field, "fx"), "must be positive");
  if (!(camera->fy > 0)) return FieldError(where, Sub(field, "fy"), "must be positive");
  if (camera->kind == CameraKind::kDepth) {
    GH_RETURN_IF_ERROR(
        ReadRequired(cj, "depth_unit_m", where, field, ToDouble, &camera->depth_unit_m));
    if (!(camera->depth_unit_m > 0 && camera->depth_unit_m < 1))
      return FieldError(where, Sub(field, "depth_unit_m"), "must be in (0, 1) metres");
  }
  camera->world_from_camera = Eigen::Isometry3d::Identity();
  const Json* v = io_internal::Find(cj, "world_from_camera");
  if (v != nullptr) {
    const std::string f = Sub(field, "world_from_camera");
    double m[16];
    GH_RETURN_IF_ERROR(io_internal::ToDoubles(*v, where, f, 16, m));
    Eigen::Matrix4d mat;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) mat(r, c) = m[4 * r + c];
    if ((mat.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
      return FieldError(where, f, "last row must be 0, 0, 0, 1 (row-major 4x4)");
    const Eigen::Matrix3d r = mat.topLeftCorner<3, 3>();
    if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-5 || r.determinant() < 0)
      return FieldError(where, f, "is not a rigid transform (rotation part not orthonormal)");
    camera->world_from_camera.matrix() = mat;
  }
  *pattern = DefaultFramePattern(*camera);
  v = io_internal::Find(cj, "frames");
  if (v != nullptr) {
    GH_RETURN_IF_ERROR(io_internal::ToString(*v, where, Sub(field, "frames"), pattern));
    std::string probe;
    Status s = FormatFramePattern(*pattern, 0, &probe);
    if (!s.ok()) return FieldError(where, Sub(field, "frames"), s.message());
  }
  std::string error;
  if (!camera->IsValid(&error)) return FieldError(where, field, error);
  return Status::Ok();
}

}  // namespace

std::string DefaultFramePattern(const Camera& camera) {
  return camera.kind == CameraKind::kDepth ? "depth/{:06d}.png" : "color/" + camera.name + "/{:06d}.png";
}

Status FormatFramePattern(const std::string& pattern, int index, std::string* out) {
  std::string result;
  int placeholders = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    const char c = pattern[i];
    if (c == '{' && i + 1 < pattern.size() && pattern[i + 1] == '{') {
      result += '{';
      ++i;
    } else if (c == '}' && i + 1 < pattern.size() && pattern[i + 1] == '}') {
      result += '}';
      ++i;
    } else if (c == '{') {
      const size_t close = pattern.find('}', i);
      if (close == std::string::npos)
        return Status::Error("frame pattern \"" + pattern + "\": unclosed '{'");
      bool zero_pad = false;
      int width = 0;
      if (!ParseSpec(pattern.substr(i + 1, close - i - 1), &zero_pad, &width))
        return Status::Error("frame pattern \"" + pattern + "\": unsupported placeholder \"" +
                             pattern.substr(i, close - i + 1) + "\" (use {}, {:d} or {:06d})");
      std::string digits = std::to_string(index < 0 ? -static_cast<long long>(index) : index);
      const size_t sign = index < 0 ? 1 : 0;
      if (digits.size() + sign < static_cast<size_t>(width)) {
        const std::string pad(width - digits.size() - sign, zero_pad ? '0' : ' ');
        digits = zero_pad ? (sign ? "-" : "") + pad + digits : pad + (sign ? "-" : "") + digits;
      } else if (sign) {
        digits = "-" + digits;
      }
      result += digits;
      ++placeholders;
      i = close;
    } else if (c == '}') {
      return Status::Error("frame pattern \"" + pattern + "\": unmatched '}'");
    } else {
      result += c;
    }
  }
  if (placeholders != 1)
    return Status::Error("frame pattern \"" + pattern + "\": must contain exactly one placeholder "
                         "such as {:06d}, has " + std::to_string(placeholders));
  *out = result;
  return Status::Ok();
}

bool SequenceInfo::IsValid(std::string* error) const {
  if (version < 1 || version > kMaxVersion) return Invalid(error, "version: must be 1");
  if (!(std::isfinite(fps) && fps > 0)) return Invalid(error, "fps: must be a positive number");
  if (frame_count < 0) return Invalid(error, "frame_count: must be >= 0");
  if (cameras.empty()) return Invalid(error, "cameras: must list at least the depth camera");
  if (frame_patterns.size() != cameras.size())
    return Invalid(error, "frames: one pattern per camera required");
  std::set<std::string> names;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string field = "cameras[" + std::to_string(i) + "]";
    std::string camera_error;
    if (!cameras[i].IsValid(&camera_error)) return Invalid(error, field + ": " + camera_error);
    if ((i == 0) != (cameras[i].kind == CameraKind::kDepth))
      return Invalid(
          error, field + ".kind: the first camera must be the depth camera and the others colour");
    if (!names.insert(cameras[i].name).second)
      return Invalid(error, field + ".name: duplicate name");
    std::string probe;
    const Status s = FormatFramePattern(frame_patterns[i], 0, &probe);
    if (!s.ok()) return Invalid(error, field + ".frames: " + s.message());
  }
  if (handedness != "right" && handedness != "left" && handedness != "unknown")
    return Invalid(error, "handedness: must be right, left or unknown");
  return true;
}

Status ReadSequenceInfo(const std::string& folder, SequenceInfo* info) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    return Status::Error(folder + ": sequence folder not found");
  const std::string where = JoinPath(folder, "sequence.json");
  if (!FileExists(where))
    return Status::Error(where + ": missing (not a sequence folder, or an unfinished one)");
  Json j;
  GH_RETURN_IF_ERROR(io_internal::ReadJsonObject(where, &j));
  SequenceInfo out;
  std::string format;
  GH_RETURN_IF_ERROR(ReadRequired(j, "format", where, "", ToString, &format));
  if (format != kFormatName)
    return FieldError(where, "format", "must be \"gausshand.sequence\", is \"" + format + "\"");
  GH_RETURN_IF_ERROR(ReadRequired(j, "version", where, "", ToInt, &out.version));
  if (out.version < 1 || out.version > kMaxVersion)
    return FieldError(where, "version", "unsupported version " + std::to_string(out.version) +
                                            " (this build reads 1)");
  GH_RETURN_IF_ERROR(ReadRequired(j, "fps", where, "", ToDouble, &out.fps));
  if (!(out.fps > 0)) return FieldError(where, "fps", "must be positive");
  GH_RETURN_IF_ERROR(ReadRequired(j, "frame_count", where, "", ToInt, &out.frame_count));
  if (out.frame_count < 0) return FieldError(where, "frame_count", "must be >= 0");
  const Json* v = nullptr;
  GH_RETURN_IF_ERROR(io_internal::RequireMember(j, "cameras", where, "", &v));
  if (!v->is_array() || v->empty())
    return FieldError(where, "cameras", "must be a non-empty array (depth camera first)");
  out.cameras.clear();
  out.frame_patterns.clear();
  std::set<std::string> names;
  for (size_t i = 0; i < v->size(); ++i) {
    Camera camera;
    std::string pattern;
    const std::string field = Sub("cameras", i);
    GH_RETURN_IF_ERROR(ParseCamera((*v)[i], where, field, &camera, &pattern));
    if ((i == 0) != (camera.kind == CameraKind::kDepth))
      return FieldError(where, Sub(field, "kind"),
                        i == 0 ? "the first camera must be the depth camera"
                               : "only the first camera may be a depth camera");
    if (!names.insert(camera.name).second)
      return FieldError(where, Sub(field, "name"), "duplicate camera name \"" + camera.name + "\"");
    out.cameras.push_back(camera);
    out.frame_patterns.push_back(pattern);
  }
  out.handedness = "unknown";
  GH_RETURN_IF_ERROR(
      io_internal::ReadOptional(j, "handedness", where, "", ToString, &out.handedness));
  if (out.handedness != "right" && out.handedness != "left" && out.handedness != "unknown")
    return FieldError(where, "handedness",
                      "must be right, left or unknown, is \"" + out.handedness + "\"");
  std::string error;
  if (!out.IsValid(&error)) return Status::Error(where + ": " + error);
  *info = std::move(out);
  return Status::Ok();
}

Status FormatSequenceInfo(const SequenceInfo& info, std::string* json_text) {
  std::string error;
  if (!info.IsValid(&error)) return Status::Error("sequence.json: " + error);
  Json j;
  j["format"] = kFormatName;
  j["version"] = info.version;
  j["fps"] = info.fps;
  j["frame_count"] = info.frame_count;
  Json cameras = Json::array();
  for (size_t i = 0; i < info.cameras.size(); ++i) {
    const Camera& c = info.cameras[i];
    Json cj;
    cj["name"] = c.name;
    cj["kind"] = c.kind == CameraKind::kDepth ? "depth" : "color";
    cj["width"] = c.width;
    cj["height"] = c.height;
    cj["fx"] = c.fx;
    cj["fy"] = c.fy;
    cj["cx"] = c.cx;
    cj["cy"] = c.cy;
    if (c.kind == CameraKind::kDepth) cj["depth_unit_m"] = c.depth_unit_m;
    // Placeholder, replaced below by the matrix written four numbers per row.
    cj["world_from_camera"] = "@world_from_camera_" + std::to_string(i) + "@";
    cj["frames"] = info.frame_patterns[i];
    cameras.push_back(std::move(cj));
  }
  j["cameras"] = std::move(cameras);
  j["handedness"] = info.handedness;
  std::string text = io_internal::Dump(j, 2) + "\n";
  for (size_t i = 0; i < info.cameras.size(); ++i) {
    const Eigen::Matrix4d& m = info.cameras[i].world_from_camera.matrix();
    std::string rows = "[";
    for (int r = 0; r < 4; ++r)
      for (int col = 0; col < 4; ++col)
        rows += io_internal::Dump(Json(m(r, col))) + (col < 3 ? ", " : (r < 3 ? ",  " : "]"));
    const std::string key = "\"@world_from_camera_" + std::to_string(i) + "@\"";
    text.replace(text.find(key), key.size(), rows);
  }
  *json_text = text;
  return Status::Ok();
}

Status WriteSequenceInfo(const std::string& folder, const SequenceInfo& info) {
  const std::string path = JoinPath(folder, "sequence.json");
  std::string text;
  Status s = FormatSequenceInfo(info, &text);
  if (!s.ok()) return Status::Error(path + ": " + s.message().substr(s.message().find(": ") + 2));
  return WriteFileAtomically(path, text);
}

// --- SequenceReader ---

std::string SequenceReader::FramePath(int camera, int i) const {
  std::string relative;
  const Status s = FormatFramePattern(info_.frame_patterns[camera], i, &relative);
  GH_CHECK(s.ok(), s.message());  // patterns were validated on Open
  return JoinPath(folder_, relative);
}

std::string SequenceReader::LabelsPath(int i) const {
  std::string relative;
  const Status s = FormatFramePattern(kLabelsPattern, i, &relative);
  GH_CHECK(s.ok(), s.message());
  return JoinPath(folder_, relative);
}

Status SequenceReader::Open(const std::string& folder) {
  SequenceInfo info;
  GH_RETURN_IF_ERROR(ReadSequenceInfo(folder, &info));
  folder_ = folder;
  info_ = info;
  const std::string where = JoinPath(folder, "sequence.json");
  for (size_t c = 0; c < info_.cameras.size(); ++c) {
    for (int i = 0; i < info_.frame_count; ++i) {
      const std::string path = FramePath(static_cast<int>(c), i);
      if (!FileExists(path)) {
        const Status s = FieldError(where, "frame_count", "is " + std::to_string(info_.frame_count) +
                                                        " but " + path + " is missing");
        info_ = SequenceInfo();
        folder_.clear();
        return s;
      }
    }
  }
  const std::string beyond = FramePath(0, info_.frame_count);
  if (FileExists(beyond)) {
    const Status s = FieldError(where, "frame_count", "is " + std::to_string(info_.frame_count) +
                                                    " but " + beyond + " exists too");
    info_ = SequenceInfo();
    folder_.clear();
    return s;
  }
  return Status::Ok();
}

Status SequenceReader::ReadDepth(int i, DepthImage* depth) const {
  if (folder_.empty()) return Status::Error("SequenceReader: not open");
  if (i < 0 || i >= info_.frame_count)
    return Status::Error(folder_ + ": frame " + std::to_string(i) + " out of range 0.." +
                         std::to_string(info_.frame_count - 1));
  const Camera& camera = info_.depth_camera();
  return ReadDepthPng(FramePath(0, i), camera.depth_unit_m, depth, camera.width, camera.height);
}

Status SequenceReader::ReadFrame(int i, Frame* frame) const {
  GH_RETURN_IF_ERROR(ReadDepth(i, &frame->depth));
  frame->index = i;
  frame->time_s = i / info_.fps;
  frame->depth_camera = info_.depth_camera();
  frame->color_views.resize(info_.cameras.size() - 1);
  for (size_t c = 1; c < info_.cameras.size(); ++c) {
    ColorView& view = frame->color_views[c - 1];
    view.camera = info_.cameras[c];
    GH_RETURN_IF_ERROR(ReadColorPng(FramePath(static_cast<int>(c), i), &view.image,
                                    view.camera.width, view.camera.height));
  }
  return Status::Ok();
}

bool SequenceReader::HasLabels() const { return !folder_.empty() && FileExists(LabelsPath(0)); }

Status SequenceReader::ReadLabels(int i, LabelImage* labels) const {
  if (folder_.empty()) return Status::Error("SequenceReader: not open");
  if (i < 0 || i >= info_.frame_count)
    return Status::Error(folder_ + ": frame " + std::to_string(i) + " out of range");
  const Camera& camera = info_.depth_camera();
  return ReadLabelPng(LabelsPath(i), labels, camera.width, camera.height);
}

bool SequenceReader::HasGroundTruth() const {
  return !folder_.empty() && FileExists(JoinPath(folder_, "groundtruth.jsonl"));
}

Status SequenceReader::ReadGroundTruth(std::vector<GroundTruthFrame>* frames) const {
  if (folder_.empty()) return Status::Error("SequenceReader: not open");
  const std::string path = JoinPath(folder_, "groundtruth.jsonl");
  GH_RETURN_IF_ERROR(ReadGroundTruthJsonl(path, frames));
  if (static_cast<int>(frames->size()) != info_.frame_count)
    return Status::Error(path + ": has " + std::to_string(frames->size()) +
                         " frames, sequence.json's frame_count is " +
                         std::to_string(info_.frame_count));
  return Status::Ok();
}

// --- SequenceWriter ---

Status SequenceWriter::Create(const std::string& folder, const SequenceInfo& info) {
  SequenceInfo checked = info;
  checked.frame_count = 0;
  std::string error;
  if (!checked.IsValid(&error)) return Status::Error(JoinPath(folder, "sequence.json") + ": " + error);
  GH_RETURN_IF_ERROR(CreateDirectories(folder));
  const std::string info_path = JoinPath(folder, "sequence.json");
  std::error_code ec;
  if (std::filesystem::exists(info_path, ec) && !std::filesystem::remove(info_path, ec))
    return Status::Error(info_path + ": cannot remove the old file: " + ec.message());
  for (size_t c = 0; c < checked.cameras.size(); ++c) {
    std::string relative;
    GH_RETURN_IF_ERROR(FormatFramePattern(checked.frame_patterns[c], 0, &relative));
    GH_RETURN_IF_ERROR(CreateDirectories(JoinPath(folder, std::filesystem::path(relative).parent_path().string())));
  }
  folder_ = folder;
  info_ = checked;
  written_.clear();
  created_ = true;
  return Status::Ok();
}

Status SequenceWriter::WriteFrame(int i, const DepthImage& depth, const LabelImage* labels,
                                  const std::vector<ColorImage>& colors) {
  if (!created_) return Status::Error("SequenceWriter: Create() was not called");
  if (i < 0 || i > 10000000) return Status::Error(folder_ + ": frame index " + std::to_string(i) + " out of range");
  const Camera& camera = info_.depth_camera();
  auto frame_path = [&](const std::string& pattern) {
    std::string relative;
    GH_CHECK(FormatFramePattern(pattern, i, &relative).ok(), "pattern validated in Create");
    return JoinPath(folder_, relative);
  };
  const std::string depth_path = frame_path(info_.frame_patterns[0]);
  if (depth.width != camera.width || depth.height != camera.height)
    return Status::Error(depth_path + ": depth image is " + std::to_string(depth.width) + "x" +
                         std::to_string(depth.height) + ", camera is " + std::to_string(camera.width) +
                         "x" + std::to_string(camera.height));
  if (colors.size() + 1 != info_.cameras.size())
    return Status::Error(folder_ + ": frame " + std::to_string(i) + ": " + std::to_string(colors.size()) +
                         " colour images for " + std::to_string(info_.cameras.size() - 1) +
                         " colour cameras");
  GH_RETURN_IF_ERROR(WriteDepthPng(depth_path, depth, camera.depth_unit_m));
  if (labels != nullptr) {
    const std::string path = frame_path(kLabelsPattern);
    if (labels->width != camera.width || labels->height != camera.height)
      return Status::Error(path + ": label image size differs from the depth camera's");
    GH_RETURN_IF_ERROR(CreateDirectories(JoinPath(folder_, "labels")));
    GH_RETURN_IF_ERROR(WriteLabelPng(path, *labels));
  }
  for (size_t c = 0; c < colors.size(); ++c) {
    const Camera& cc = info_.cameras[c + 1];
    const std::string path = frame_path(info_.frame_patterns[c + 1]);
    if (colors[c].width != cc.width || colors[c].height != cc.height)
      return Status::Error(path + ": colour image size differs from camera '" + cc.name + "'");
    GH_RETURN_IF_ERROR(WriteColorPng(path, colors[c]));
  }
  if (static_cast<size_t>(i) >= written_.size()) written_.resize(i + 1, false);
  written_[i] = true;
  return Status::Ok();
}

Status SequenceWriter::Finish(const std::vector<GroundTruthFrame>& gt) {
  if (!created_) return Status::Error("SequenceWriter: Create() was not called");
  const int n = static_cast<int>(written_.size());
  for (int i = 0; i < n; ++i)
    if (!written_[i])
      return Status::Error(folder_ + ": frame " + std::to_string(i) + " was never written (frames " +
                           "0.." + std::to_string(n - 1) + " must all be written)");
  if (!gt.empty()) {
    if (static_cast<int>(gt.size()) != n)
      return Status::Error(JoinPath(folder_, "groundtruth.jsonl") + ": " + std::to_string(gt.size()) +
                           " ground-truth frames for " + std::to_string(n) + " frames written");
    GH_RETURN_IF_ERROR(WriteGroundTruthJsonl(JoinPath(folder_, "groundtruth.jsonl"), gt));
  }
  // Leftovers of an earlier, longer sequence in the same folder would contradict
  // frame_count: remove frame files beyond n (only those named by this sequence's patterns).
  std::vector<std::string> patterns = info_.frame_patterns;
  patterns.push_back(kLabelsPattern);
  for (const std::string& pattern : patterns) {
    for (int i = n;; ++i) {
      std::string relative;
      GH_CHECK(FormatFramePattern(pattern, i, &relative).ok(), "pattern validated in Create");
      const std::string path = JoinPath(folder_, relative);
      if (!FileExists(path)) break;
      std::error_code ec;
      if (!std::filesystem::remove(path, ec))
        return Status::Error(path + ": cannot remove a stale frame: " + ec.message());
    }
  }
  if (gt.empty()) {
    std::error_code ec;
    std::filesystem::remove(JoinPath(folder_, "groundtruth.jsonl"), ec);
  }
  info_.frame_count = n;
  GH_RETURN_IF_ERROR(WriteSequenceInfo(folder_, info_));
  created_ = false;
  return Status::Ok();
}

}  // namespace gausshand

namespace gausshand {

bool WrapDepthOptions::IsValid(std::string* error) const {
  if (camera.kind != CameraKind::kDepth) return Invalid(error, "camera: must be a depth camera");
  std::string camera_error;
  if (!camera.IsValid(&camera_error)) return Invalid(error, camera_error);
  if (!(std::isfinite(fps) && fps > 0)) return Invalid(error, "fps: must be positive");
  if (handedness != "right" && handedness != "left" && handedness != "unknown")
    return Invalid(error, "handedness: must be right, left or unknown");
  return true;
}

Status ListFilesByNumber(const std::string& folder, const std::string& extension,
                         std::vector<NumberedFile>* files) {
  // (number, name) orders naturally; the path rides along.
  std::vector<std::pair<std::pair<long long, std::string>, std::string>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    std::error_code entry_ec;
    if (!entry.is_regular_file(entry_ec) || entry.path().extension() != extension) continue;
    const std::string stem = entry.path().stem().string();
    long long number = -1;
    std::string digits;
    for (char c : stem)
      if (c >= '0' && c <= '9') digits += c;
    if (!digits.empty() && digits.size() < 18) number = std::stoll(digits);
    found.push_back({{number, stem}, std::filesystem::absolute(entry.path()).string()});
  }
  if (ec) return Status::Error(folder + ": cannot list: " + ec.message());
  std::sort(found.begin(), found.end());
  files->clear();
  for (auto& f : found) files->push_back({f.first.first, std::move(f.second)});
  return Status::Ok();
}

Status WrapDepthFolder(const std::string& input_folder, const WrapDepthOptions& options,
                       const std::string& out_folder, int* frame_count) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("wrap options: " + error);
  std::error_code ec;
  if (!std::filesystem::is_directory(input_folder, ec))
    return Status::Error(input_folder + ": folder not found");
  std::vector<NumberedFile> files;
  GH_RETURN_IF_ERROR(ListFilesByNumber(input_folder, ".png", &files));
  if (files.empty()) return Status::Error(input_folder + ": no .png files");

  SequenceInfo info;
  info.fps = options.fps;
  info.handedness = options.handedness;
  info.cameras = {options.camera};
  info.frame_patterns = {"depth/{:06d}.png"};
  SequenceWriter writer;
  GH_RETURN_IF_ERROR(writer.Create(out_folder, info));
  std::vector<std::string> outputs;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& source = files[i].path;
    DepthImage check;
    GH_RETURN_IF_ERROR(ReadDepthPng(source, options.camera.depth_unit_m, &check, options.camera.width,
                                    options.camera.height));
    std::string relative;
    GH_RETURN_IF_ERROR(FormatFramePattern(info.frame_patterns[0], static_cast<int>(i), &relative));
    const std::string target = JoinPath(out_folder, relative);
    std::filesystem::remove(target, ec);
    if (options.symlink) {
      std::filesystem::create_symlink(source, target, ec);
      if (ec) return Status::Error(target + ": cannot link to " + source + ": " + ec.message());
    } else {
      std::string bytes;
      GH_RETURN_IF_ERROR(ReadFile(source, &bytes));
      GH_RETURN_IF_ERROR(WriteFileAtomically(target, bytes));
    }
  }
  // The writer only tracks frames it encoded itself; write sequence.json directly.
  info.frame_count = static_cast<int>(files.size());
  for (int i = info.frame_count;; ++i) {  // stale frames of an earlier, longer wrap
    std::string relative;
    GH_RETURN_IF_ERROR(FormatFramePattern(info.frame_patterns[0], i, &relative));
    const std::string stale = JoinPath(out_folder, relative);
    if (!std::filesystem::is_regular_file(stale, ec) && !std::filesystem::is_symlink(stale, ec)) break;
    std::filesystem::remove(stale, ec);
  }
  std::filesystem::remove(JoinPath(out_folder, "groundtruth.jsonl"), ec);
  GH_RETURN_IF_ERROR(WriteSequenceInfo(out_folder, info));
  if (frame_count != nullptr) *frame_count = info.frame_count;
  return Status::Ok();
}

}  // namespace gausshand
