// "openni2" / "openni2:FILE.oni": the first OpenNI2 device, or a recording played through
// OpenNI2's file driver. OpenNI2's C++ API is header-only over its C API and throws
// nothing; every call's status is checked here.
#include <OpenNI.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "sources/backends.h"

namespace gausshand {
namespace sources_internal {
namespace {

std::string OpenNIError() {
  std::string error = openni::OpenNI::getExtendedError();
  while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
  for (char& c : error)
    if (c == '\n' || c == '\t') c = ' ';
  while (!error.empty() && error.front() == ' ') error.erase(error.begin());
  return error.empty() ? "no details" : error;
}

// An .oni file starts with the magic "NIR" (or the older "NI10") that OpenNI2's file driver
// checks; anything else is refused here with a message that says so, where OpenNI2 would
// only say it "couldn't open device".
Status CheckOniFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status::Error("openni2 " + path + ": file not found");
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, sizeof(magic));
  if (in.gcount() < static_cast<std::streamsize>(sizeof(magic)))
    return Status::Error("openni2 " + path + ": truncated (" + std::to_string(in.gcount()) +
                         " bytes)");
  const bool nir = magic[0] == 'N' && magic[1] == 'I' && magic[2] == 'R';
  const bool ni10 = magic[0] == 'N' && magic[1] == 'I' && magic[2] == '1' && magic[3] == '0';
  if (!in || !(nir || ni10))
    return Status::Error("openni2 " + path + ": not an .oni recording (no NIR header)");
  return Status::Ok();
}

class OpenNI2Source final : public SourceBase {
 public:
  ~OpenNI2Source() override { Close(); }

  Status Open(const std::string& file, const FrameSourceOptions& options) {
    options_ = options;
    description_ = file.empty() ? "openni2 device" : "openni2 " + file;
    if (!file.empty()) GH_RETURN_IF_ERROR(CheckOniFile(file));
    if (openni::OpenNI::initialize() != openni::STATUS_OK)
      return Status::Error(description_ + ": OpenNI2 cannot start: " + OpenNIError());
    initialized_ = true;
    if (file.empty()) {
      openni::Array<openni::DeviceInfo> devices;
      openni::OpenNI::enumerateDevices(&devices);
      if (devices.getSize() == 0)
        return Status::Error(description_ + ": no OpenNI2 device connected");
    }
    if (device_.open(file.empty() ? openni::ANY_DEVICE : file.c_str()) != openni::STATUS_OK)
      return Status::Error(description_ + ": cannot open: " + OpenNIError());
    if (!device_.hasSensor(openni::SENSOR_DEPTH))
      return Status::Error(description_ + ": has no depth stream");
    if (depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK)
      return Status::Error(description_ + ": cannot create the depth stream: " + OpenNIError());
    if (openni::PlaybackControl* playback = device_.getPlaybackControl()) {
      playback->setRepeatEnabled(false);
      // -1: "manual", a frame whenever the reader asks; 1: the recording's rate.
      playback->setSpeed(options.real_time ? 1.0f : -1.0f);
      frame_count_ = playback->getNumberOfFrames(depth_);
      if (frame_count_ <= 0)
        return Status::Error(description_ + ": the recording has no depth frames");
    }
    const openni::VideoMode mode = depth_.getVideoMode();
    GH_RETURN_IF_ERROR(CheckPixelFormat(mode.getPixelFormat()));
    camera_.name = "openni2";
    camera_.kind = CameraKind::kDepth;
    camera_.width = mode.getResolutionX();
    camera_.height = mode.getResolutionY();
    // Pinhole intrinsics from the fields of view, as OpenNI2's CoordinateConverter uses them.
    const double hfov = depth_.getHorizontalFieldOfView();
    const double vfov = depth_.getVerticalFieldOfView();
    if (camera_.width <= 0 || camera_.height <= 0 || !(hfov > 0 && hfov < 3.1) ||
        !(vfov > 0 && vfov < 3.1))
      return Status::Error(description_ +
                           ": the depth stream reports no usable size or field of view");
    camera_.fx = camera_.width / (2.0 * std::tan(hfov / 2.0));
    camera_.fy = camera_.height / (2.0 * std::tan(vfov / 2.0));
    camera_.cx = camera_.width / 2.0;
    camera_.cy = camera_.height / 2.0;
    camera_.depth_unit_m = unit_m_;
    if (depth_.start() != openni::STATUS_OK)
      return Status::Error(description_ + ": cannot start the depth stream: " + OpenNIError());
    started_ = true;
    return Status::Ok();
  }

  std::string description() const override { return description_; }
  const Camera& depth_camera() const override { return camera_; }

  Status Next(Frame* frame) override {
    if (finished()) return Status::Ok();
    if (!started_) return Finish("closed");
    // Recordings number their frames from 1: the last one delivered (or as many as the
    // file has, should a recording number them otherwise) is the end.
    if (frame_count_ > 0 && delivered() > 0 &&
        (delivered() >= frame_count_ || last_frame_index_ >= frame_count_))
      return Finish("end of the recording");
    openni::VideoStream* streams[] = {&depth_};
    int ready = -1;
    const int timeout_ms = static_cast<int>(std::ceil(options_.timeout_s * 1000.0));
    const openni::Status waited = openni::OpenNI::waitForAnyStream(streams, 1, &ready, timeout_ms);
    if (waited == openni::STATUS_TIME_OUT)
      return Status::Error(description_ + ": no depth frame within " +
                           SecondsText(options_.timeout_s));
    if (waited != openni::STATUS_OK)
      return Finish("the device stopped sending frames: " + OpenNIError());
    openni::VideoFrameRef ref;
    if (depth_.readFrame(&ref) != openni::STATUS_OK || !ref.isValid())
      return Status::Error(description_ + ": cannot read a depth frame: " + OpenNIError());
    GH_RETURN_IF_ERROR(CheckPixelFormat(ref.getVideoMode().getPixelFormat()));
    const int width = ref.getWidth(), height = ref.getHeight();
    if (width != camera_.width || height != camera_.height || ref.getStrideInBytes() < width * 2 ||
        ref.getDataSize() < ref.getStrideInBytes() * height)
      return Status::Error(description_ + ": depth frame " + std::to_string(ref.getFrameIndex()) +
                           " is " + std::to_string(width) + "x" + std::to_string(height) +
                           ", expected " + std::to_string(camera_.width) + "x" +
                           std::to_string(camera_.height));
    DepthImage depth(width, height, 0.0f);
    const auto* bytes = static_cast<const unsigned char*>(ref.getData());
    for (int y = 0; y < height; ++y) {
      const auto* row = reinterpret_cast<const uint16_t*>(bytes + static_cast<size_t>(y) *
                                                                      ref.getStrideInBytes());
      for (int x = 0; x < width; ++x) depth.at(x, y) = static_cast<float>(row[x] * unit_m_);
    }
    const uint64_t timestamp_us = ref.getTimestamp();
    const int frame_index = ref.getFrameIndex();
    if (delivered() > 0) {
      AddDropped(FramesLostInGap(frame_index - last_frame_index_, 1.0));
    } else {
      first_timestamp_us_ = timestamp_us;
    }
    last_frame_index_ = frame_index;
    Deliver(timestamp_us >= first_timestamp_us_ ? (timestamp_us - first_timestamp_us_) * 1e-6 : 0.0,
            camera_, std::move(depth), frame);
    return Status::Ok();
  }

  void Close() override {
    if (started_) depth_.stop();
    started_ = false;
    if (depth_.isValid()) depth_.destroy();
    if (device_.isValid()) device_.close();
    if (initialized_) openni::OpenNI::shutdown();
    initialized_ = false;
  }

 private:
  Status CheckPixelFormat(openni::PixelFormat format) {
    if (format == openni::PIXEL_FORMAT_DEPTH_1_MM) {
      unit_m_ = 0.001;
    } else if (format == openni::PIXEL_FORMAT_DEPTH_100_UM) {
      unit_m_ = 0.0001;
    } else {
      return Status::Error(description_ + ": depth pixel format " +
                           std::to_string(static_cast<int>(format)) +
                           " is not depth in 1 mm or 100 um");
    }
    return Status::Ok();
  }

  FrameSourceOptions options_;
  std::string description_;
  Camera camera_;
  openni::Device device_;
  openni::VideoStream depth_;
  bool initialized_ = false;
  bool started_ = false;
  double unit_m_ = 0.001;
  int frame_count_ = 0;  // recordings: depth frames in the file; 0 for a live device
  int last_frame_index_ = 0;
  uint64_t first_timestamp_us_ = 0;
};

}  // namespace

Status OpenOpenNI2Source(const std::string& file, const FrameSourceOptions& options,
                         std::unique_ptr<FrameSource>* source) {
  return OpenAs<OpenNI2Source>(source, file, options);
}

}  // namespace sources_internal
}  // namespace gausshand
