#include "gausshand/sources/frame_source.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "gausshand/io/sequence.h"
#include "sources/backends.h"

namespace gausshand {

bool FrameSourceOptions::IsValid(std::string* error) const {
  if (!std::isfinite(timeout_s) || timeout_s <= 0.0) return Invalid(error, "timeout_s must be > 0");
  if (!std::isfinite(fps) || fps <= 0.0) return Invalid(error, "fps must be > 0");
  if (camera.has_value()) {
    std::string camera_error;
    if (!camera->IsValid(&camera_error)) return Invalid(error, "camera: " + camera_error);
    if (camera->kind != CameraKind::kDepth) return Invalid(error, "camera: must be a depth camera");
  }
  return true;
}

namespace sources_internal {

std::string SecondsText(double seconds) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f s", seconds);
  return text;
}

}  // namespace sources_internal

namespace {

// Frames of a sequence folder in order. Decoding happens in Next(), one frame at a time.
class SequenceSource final : public sources_internal::SourceBase {
 public:
  Status Open(const std::string& folder) {
    GH_RETURN_IF_ERROR(reader_.Open(folder));
    return Status::Ok();
  }
  std::string description() const override { return "sequence " + reader_.folder(); }
  const Camera& depth_camera() const override { return reader_.info().depth_camera(); }
  Status Next(Frame* frame) override {
    if (finished()) return Status::Ok();
    if (closed_) return Finish("closed");
    if (next_ >= reader_.frame_count()) return Finish("end of the sequence");
    Frame next;
    GH_RETURN_IF_ERROR(reader_.ReadFrame(next_, &next));
    *frame = std::move(next);
    ++next_;
    return Status::Ok();
  }
  void Close() override { closed_ = true; }

 private:
  SequenceReader reader_;
  int next_ = 0;
  bool closed_ = false;
};

// "kinect1", "kinect1:N" -> N (default 0); false when N is not a small number.
bool ParseDeviceIndex(const std::string& name, int* index) {
  *index = 0;
  const size_t colon = name.find(':');
  if (colon == std::string::npos) return true;
  const std::string digits = name.substr(colon + 1);
  if (digits.empty() || digits.size() > 3) return false;
  for (char c : digits)
    if (c < '0' || c > '9') return false;
  *index = std::stoi(digits);
  return true;
}

}  // namespace

Status OpenSequenceSource(const std::string& folder, const FrameSourceOptions& options,
                          std::unique_ptr<FrameSource>* source) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("frame source " + folder + ": " + error);
  return sources_internal::OpenAs<SequenceSource>(source, folder);
}

Status OpenFrameSource(const std::string& name, const FrameSourceOptions& options,
                       std::unique_ptr<FrameSource>* source) {
  const size_t colon = name.find(':');
  const std::string kind = name.substr(0, colon);
  const std::string argument = colon == std::string::npos ? "" : name.substr(colon + 1);
  if (kind != "kinect1" && kind != "openni2" && kind != "pngdir")
    return OpenSequenceSource(name, options, source);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("frame source " + name + ": " + error);
  if (kind == "pngdir") {
    if (argument.empty())
      return Status::Error("frame source pngdir: give the folder, pngdir:FOLDER");
    return sources_internal::OpenPngDirSource(argument, options, source);
  }
  if (kind == "kinect1") {
    int index = 0;
    if (!ParseDeviceIndex(name, &index))
      return Status::Error("frame source " + name +
                           ": expected kinect1 or kinect1:N (N a device number)");
#ifdef GAUSSHAND_WITH_FREENECT
    return sources_internal::OpenFreenectSource(index, options, source);
#endif
  }
  if (kind == "openni2") {
    if (colon != std::string::npos && argument.empty())
      return Status::Error("frame source openni2: give the recording, openni2:FILE.oni");
#ifdef GAUSSHAND_WITH_OPENNI2
    return sources_internal::OpenOpenNI2Source(argument, options, source);
#endif
  }
  return Status::Error("frame source " + name + ": the " + kind +
                       " backend is not available in this build (built without " +
                       (kind == "kinect1" ? "libfreenect" : "OpenNI2") + "; see docs/sources.md)");
}

std::vector<std::string> AvailableFrameSources() {
  std::vector<std::string> kinds = {"sequence", "pngdir"};
#ifdef GAUSSHAND_WITH_FREENECT
  kinds.push_back("kinect1");
#endif
#ifdef GAUSSHAND_WITH_OPENNI2
  kinds.push_back("openni2");
#endif
  return kinds;
}

}  // namespace gausshand
