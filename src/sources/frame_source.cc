#include "gausshand/sources/frame_source.h"

#include <cmath>
#include <utility>

#include "gausshand/io/sequence.h"

namespace gausshand {

bool FrameSourceOptions::IsValid(std::string* error) const {
  if (!std::isfinite(timeout_s) || timeout_s <= 0.0) return Invalid(error, "timeout_s must be > 0");
  return true;
}

namespace {

// Frames of a sequence folder in order. Decoding happens in Next(), one frame at a time.
class SequenceSource final : public FrameSource {
 public:
  Status Open(const std::string& folder) {
    GH_RETURN_IF_ERROR(reader_.Open(folder));
    return Status::Ok();
  }
  std::string description() const override { return "sequence " + reader_.folder(); }
  const Camera& depth_camera() const override { return reader_.info().depth_camera(); }
  Status Next(Frame* frame) override {
    if (finished()) return Status::Ok();
    Frame next;
    GH_RETURN_IF_ERROR(reader_.ReadFrame(next_, &next));
    *frame = std::move(next);
    ++next_;
    return Status::Ok();
  }
  bool finished() const override { return next_ >= reader_.frame_count(); }

 private:
  SequenceReader reader_;
  int next_ = 0;
};

}  // namespace

Status OpenSequenceSource(const std::string& folder, const FrameSourceOptions& options,
                          std::unique_ptr<FrameSource>* source) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("frame source " + folder + ": " + error);
  auto sequence = std::make_unique<SequenceSource>();
  GH_RETURN_IF_ERROR(sequence->Open(folder));
  *source = std::move(sequence);
  return Status::Ok();
}

Status OpenFrameSource(const std::string& name, const FrameSourceOptions& options,
                       std::unique_ptr<FrameSource>* source) {
  const std::string kind = name.substr(0, name.find(':'));
  if (kind == "kinect1" || kind == "openni2" || kind == "pngdir") {
    return Status::Error("frame source " + name + ": the " + kind +
                         " backend is not available in this build");
  }
  return OpenSequenceSource(name, options, source);
}

std::vector<std::string> AvailableFrameSources() { return {"sequence"}; }

}  // namespace gausshand
