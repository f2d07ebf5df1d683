// "kinect1[:N]": a Kinect v1 through libfreenect's asynchronous API. A thread runs
// libfreenect's event loop; the depth callback converts nothing, it copies the frame into a
// small queue that Next() takes from. The same code runs on libfreenect's playback library
// (fakenect), which replaces libfreenect.so at run time; see docs/sources.md, "kinect1".
#include <dlfcn.h>
#include <libfreenect.h>
#include <libfreenect_registration.h>
#include <sys/time.h>

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "sources/backends.h"
#include "sources/kinect_depth.h"

namespace gausshand {
namespace sources_internal {
namespace {

constexpr size_t kQueueFrames = 4;

struct RawFrame {
  std::vector<uint16_t> values;  // kinect::kWidth x kinect::kHeight, row-major
  uint32_t timestamp = 0;        // device clock, kinect::kTicksPerSecond
};

// fakenect (libfreenect's playback library) reads FAKENECT_PATH/INDEX.txt and the files it
// lists, and on a missing file or a header without a newline it calls exit(1); on a short
// depth file it reads past its buffer. So before fakenect sees a recording, this checks
// what fakenect relies on (record.c's format): each line "<d|r|a>-<time>-<timestamp>..."
// names a file in the folder; a depth file is one header line and 640x480 16-bit values,
// an RGB file one header line and 640x480x3 bytes.
Status CheckFakenectRecording(const std::string& folder) {
  const std::string index_path = (std::filesystem::path(folder) / "INDEX.txt").string();
  std::ifstream index(index_path, std::ios::binary);
  if (!index) return Status::Error("kinect1: fakenect recording " + index_path + ": cannot open");
  std::string line;
  int line_number = 0;
  int depth_frames = 0;
  while (std::getline(index, line)) {
    ++line_number;
    const std::string where = index_path + ":" + std::to_string(line_number);
    char type = 0;
    double record_time = 0;
    unsigned timestamp = 0;
    if (line.empty() ||
        std::sscanf(line.c_str(), "%c-%lf-%u", &type, &record_time, &timestamp) != 3 ||
        (type != 'd' && type != 'r' && type != 'a') || line.find('/') != std::string::npos)
      return Status::Error(where +
                           ": not a fakenect index line (<d|r|a>-<time>-<timestamp>.<ext>): '" +
                           line.substr(0, 80) + "'");
    const std::string path = (std::filesystem::path(folder) / line).string();
    std::ifstream file(path, std::ios::binary);
    if (!file) return Status::Error(where + ": " + path + ": missing");
    if (type == 'a') continue;
    std::string header;
    std::getline(file, header);
    if (!file || file.eof() || header.size() > 64)  // eof: the header line has no newline
      return Status::Error(path + ": no PGM/PPM header line");
    const std::streamoff start = file.tellg();
    file.seekg(0, std::ios::end);
    const std::streamoff payload = file.tellg() - start;
    const std::streamoff expected =
        static_cast<std::streamoff>(kinect::kWidth) * kinect::kHeight * (type == 'd' ? 2 : 3);
    if (payload < expected)
      return Status::Error(path + ": truncated: " + std::to_string(payload) + " bytes of " +
                           (type == 'd' ? "depth" : "colour") + " data, expected " +
                           std::to_string(expected));
    if (type == 'd') ++depth_frames;
  }
  if (depth_frames == 0)
    return Status::Error("kinect1: fakenect recording " + index_path + ": no depth frames");
  return Status::Ok();
}

// The zero-plane data of the device's registration, when this libfreenect has it (the
// playback library does not export the registration functions, hence the run-time look-up).
bool DeviceZeroPlane(freenect_device* device, double* reference_distance_mm,
                     double* reference_pixel_size_mm) {
  using CopyFn = freenect_registration (*)(freenect_device*);
  using DestroyFn = int (*)(freenect_registration*);
  auto copy = reinterpret_cast<CopyFn>(dlsym(RTLD_DEFAULT, "freenect_copy_registration"));
  auto destroy = reinterpret_cast<DestroyFn>(dlsym(RTLD_DEFAULT, "freenect_destroy_registration"));
  if (copy == nullptr || destroy == nullptr) return false;
  freenect_registration registration = copy(device);
  *reference_distance_mm = registration.zero_plane_info.reference_distance;
  *reference_pixel_size_mm = registration.zero_plane_info.reference_pixel_size;
  destroy(&registration);
  return *reference_distance_mm > 0 && *reference_pixel_size_mm > 0;
}

class FreenectSource final : public SourceBase {
 public:
  ~FreenectSource() override { Close(); }

  Status Open(int index, const FrameSourceOptions& options) {
    options_ = options;
    description_ = "kinect1 #" + std::to_string(index);
    if (const char* fakenect_path = std::getenv("FAKENECT_PATH"))
      GH_RETURN_IF_ERROR(CheckFakenectRecording(fakenect_path));
    if (freenect_init(&context_, nullptr) < 0) {
      context_ = nullptr;
      return Status::Error(description_ + ": libfreenect cannot start (no USB access?)");
    }
    freenect_set_log_level(context_, FREENECT_LOG_ERROR);
    freenect_select_subdevices(context_, FREENECT_DEVICE_CAMERA);
    const int devices = freenect_num_devices(context_);
    if (devices <= index)
      return Status::Error(description_ + ": no such Kinect v1 (" +
                           std::to_string(devices < 0 ? 0 : devices) + " connected)");
    if (freenect_open_device(context_, &device_, index) < 0) {
      device_ = nullptr;
      return Status::Error(
          description_ +
          ": cannot open the device (in use, or no permission: see docs/sources.md)");
    }
    GH_RETURN_IF_ERROR(ChooseDepthMode());
    freenect_set_user(device_, this);
    freenect_set_depth_callback(device_, &FreenectSource::OnDepth);
    if (freenect_start_depth(device_) < 0)
      return Status::Error(description_ + ": cannot start the depth stream");
    depth_started_ = true;
    thread_ = std::thread([this] { RunEvents(); });
    return Status::Ok();
  }

  std::string description() const override { return description_; }
  const Camera& depth_camera() const override { return camera_; }

  Status Next(Frame* frame) override {
    if (finished()) return Status::Ok();
    RawFrame raw;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      const bool ready = arrived_.wait_until(lock, DeadlineAfter(options_.timeout_s), [this] {
        return !queue_.empty() || events_ended_ || closing_;
      });
      if (queue_.empty()) {
        if (closing_) return Finish("closed");
        if (events_ended_)
          return Finish(
              "the device stopped sending frames (unplugged, or the end of a fakenect recording)");
        if (!ready)
          return Status::Error(description_ + ": no depth frame within " +
                               SecondsText(options_.timeout_s));
      }
      raw = std::move(queue_.front());
      queue_.pop_front();
    }
    taken_.notify_all();
    Convert(raw, frame);
    return Status::Ok();
  }

  void Close() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    taken_.notify_all();
    arrived_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (device_ != nullptr) {
      if (depth_started_) freenect_stop_depth(device_);
      freenect_close_device(device_);
      device_ = nullptr;
    }
    if (context_ != nullptr) {
      freenect_shutdown(context_);
      context_ = nullptr;
    }
  }

 private:
  // Registered depth in mm when the library offers it, else unregistered mm, else the raw
  // 11-bit values (all fakenect of Debian's libfreenect 0.5 can replay) converted here.
  Status ChooseDepthMode() {
    const freenect_depth_format preferred[] = {FREENECT_DEPTH_REGISTERED, FREENECT_DEPTH_MM,
                                               FREENECT_DEPTH_11BIT};
    const int count = freenect_get_depth_mode_count();
    bool found = false;
    freenect_frame_mode mode{};
    for (freenect_depth_format format : preferred) {
      for (int i = 0; i < count && !found; ++i) {
        const freenect_frame_mode candidate = freenect_get_depth_mode(i);
        if (candidate.is_valid && candidate.depth_format == format &&
            candidate.resolution == FREENECT_RESOLUTION_MEDIUM) {
          mode = candidate;
          found = true;
        }
      }
      if (found) break;
    }
    if (!found)
      return Status::Error(description_ +
                           ": the device offers no 640x480 depth mode gausshand reads");
    if (mode.width != kinect::kWidth || mode.height != kinect::kHeight ||
        mode.bytes != kinect::kWidth * kinect::kHeight * 2)
      return Status::Error(description_ + ": unexpected depth frame layout " +
                           std::to_string(mode.width) + "x" + std::to_string(mode.height) + ", " +
                           std::to_string(mode.bytes) + " bytes");
    if (freenect_set_depth_mode(device_, mode) < 0)
      return Status::Error(description_ + ": cannot set the depth mode");
    format_ = mode.depth_format;
    double reference_distance_mm = kinect::kDefaultReferenceDistanceMm;
    double reference_pixel_size_mm = kinect::kDefaultReferencePixelSizeMm;
    intrinsics_from_device_ =
        format_ != FREENECT_DEPTH_11BIT &&
        DeviceZeroPlane(device_, &reference_distance_mm, &reference_pixel_size_mm);
    if (!intrinsics_from_device_) {
      reference_distance_mm = kinect::kDefaultReferenceDistanceMm;
      reference_pixel_size_mm = kinect::kDefaultReferencePixelSizeMm;
    }
    camera_.name = "kinect1";
    camera_.kind = CameraKind::kDepth;
    camera_.width = kinect::kWidth;
    camera_.height = kinect::kHeight;
    camera_.fx = camera_.fy = kinect::FocalLengthPx(reference_distance_mm, reference_pixel_size_mm);
    camera_.cx = kinect::kCx;
    camera_.cy = kinect::kCy;
    camera_.depth_unit_m = 0.001;
    description_ += format_ == FREENECT_DEPTH_REGISTERED ? " (registered depth"
                    : format_ == FREENECT_DEPTH_MM       ? " (depth in mm"
                                                         : " (raw 11-bit depth";
    description_ +=
        intrinsics_from_device_ ? ", intrinsics from the device)" : ", default intrinsics)";
    for (int raw = 0; raw < static_cast<int>(raw_to_m_.size()); ++raw)
      raw_to_m_[raw] = static_cast<float>(kinect::RawToMetres(raw));
    return Status::Ok();
  }

  static void OnDepth(freenect_device* device, void* depth, uint32_t timestamp) {
    static_cast<FreenectSource*>(freenect_get_user(device))->Queue(depth, timestamp);
  }

  void Queue(const void* depth, uint32_t timestamp) {
    RawFrame raw;
    raw.values.resize(static_cast<size_t>(kinect::kWidth) * kinect::kHeight);
    std::memcpy(raw.values.data(), depth, raw.values.size() * sizeof(uint16_t));
    raw.timestamp = timestamp;
    std::unique_lock<std::mutex> lock(mutex_);
    if (options_.real_time) {
      if (queue_.size() >= kQueueFrames) queue_.pop_front();  // shows as a timestamp gap
    } else {
      taken_.wait(lock, [this] { return queue_.size() < kQueueFrames || closing_; });
      if (closing_) return;
    }
    queue_.push_back(std::move(raw));
    lock.unlock();
    arrived_.notify_all();
  }

  void RunEvents() {
    while (true) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (closing_) return;
      }
      timeval timeout{0, 100000};  // to look at closing_ every 0.1 s on a quiet device
      if (freenect_process_events_timeout(context_, &timeout) < 0) break;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      events_ended_ = true;
    }
    arrived_.notify_all();
  }

  void Convert(const RawFrame& raw, Frame* frame) {
    if (delivered() > 0) {
      const uint32_t ticks = raw.timestamp - last_timestamp_;  // unsigned: the clock wraps
      elapsed_ticks_ += ticks;
      AddDropped(FramesLostInGap(ticks, kinect::kTicksPerSecond / kinect::kFramesPerSecond));
    }
    last_timestamp_ = raw.timestamp;
    DepthImage depth(kinect::kWidth, kinect::kHeight, 0.0f);
    for (size_t i = 0; i < raw.values.size(); ++i) {
      const uint16_t value = raw.values[i];
      depth.data[i] = format_ == FREENECT_DEPTH_11BIT ? raw_to_m_[value & 2047] : value * 0.001f;
    }
    Deliver(static_cast<double>(elapsed_ticks_) / kinect::kTicksPerSecond, camera_,
            std::move(depth), frame);
  }

  FrameSourceOptions options_;
  std::string description_;
  Camera camera_;
  freenect_context* context_ = nullptr;
  freenect_device* device_ = nullptr;
  bool depth_started_ = false;
  freenect_depth_format format_ = FREENECT_DEPTH_11BIT;
  bool intrinsics_from_device_ = false;
  std::vector<float> raw_to_m_ = std::vector<float>(2048, 0.0f);
  std::thread thread_;

  // Shared with the event thread.
  std::mutex mutex_;
  std::condition_variable arrived_;  // a frame was queued, or the events ended
  std::condition_variable taken_;    // a frame was taken, or closing
  std::deque<RawFrame> queue_;
  bool events_ended_ = false;
  bool closing_ = false;

  // Reader only.
  uint32_t last_timestamp_ = 0;
  uint64_t elapsed_ticks_ = 0;
};

}  // namespace

Status OpenFreenectSource(int device_index, const FrameSourceOptions& options,
                          std::unique_ptr<FrameSource>* source) {
  return OpenAs<FreenectSource>(source, device_index, options);
}

}  // namespace sources_internal
}  // namespace gausshand
