// gausshand live --source SEQ|kinect1|openni2[:FILE]|pngdir:DIR [--headless] [--record DIR]
// [--bridge FILE] [--out DIR]: tracks a FrameSource (sources/frame_source.h) as it delivers
// frames, shows the depth with the fitted model, fingertips, active gestures and the frame
// rate in a window (OpenCV highgui), and optionally records the frames as a sequence
// folder, writes poses.jsonl and sends gesture commands to a robot (bridge/).
//
// Threads (docs/live.md, "Threads and dropping"): a capture thread reads the source into a
// one-frame mailbox; the tracking thread takes the newest frame; the window (the main
// thread), the recorder and the poses writer get their work through queues of their own.
// Nothing the tracker does waits for a consumer: on a live source (or with --real-time) a
// full queue drops its OLDEST entry, and the mailbox replaces a frame the tracker has not
// taken (counted as dropped). A recording played as fast as possible is lossless instead:
// the capture waits for the tracker, so that every frame is tracked and recorded.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "commands.h"
#include "drop_queue.h"
#include "gausshand/bridge/command_queue.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/statistics.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/sources/frame_source.h"
#include "gausshand/tracker/tracker.h"
#include "gesture_cli_util.h"
#include "overlay.h"
#include "tracking_switches.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "live",
    "Track a camera or a recording as it plays: a window with the model over the depth, "
    "optional recording, poses.jsonl and robot commands",
    "Print only errors"};

using Clock = std::chrono::steady_clock;

struct LiveCliOptions {
  std::string source;
  bool headless = false;
  bool real_time = false;
  std::string record;
  std::string out;
  std::string bridge;
  std::string screenshot;
  int screenshot_frame = 0;
  int max_frames = -1;
  std::string hand = "right";
  double timeout_s = FrameSourceOptions().timeout_s;
  int window_scale = 2;
  TrackerFlags tracker;
  GestureFlags gestures;
  bool quiet = false;
};

// Ctrl-C ends a run the way q does: the outputs are finished, not left half-written.
volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

// The first error of any thread; the run stops at it.
class RunState {
 public:
  void Fail(const Status& status) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_.ok()) error_ = status;
    stop_ = true;
  }
  void Stop() { stop_ = true; }
  bool stopping() const { return stop_ || g_interrupted; }
  Status error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  mutable std::mutex mutex_;
  Status error_;
  std::atomic<bool> stop_{false};
};

// Sources whose frames come at the device's pace whether or not anyone reads them.
bool IsLiveSourceName(const std::string& name) {
  return name == "kinect1" || name.rfind("kinect1:", 0) == 0 || name == "openni2" ||
         name.rfind("pngdir:", 0) == 0;
}

// What the window shows of one tracked frame.
struct WindowFrame {
  TrackedFrameView view;
  std::string caption;
};

// A consumer thread: takes items from its queue and hands them to `consume` until the
// queue is closed; the first error stops the run (and the consumer).
template <typename T>
class Consumer {
 public:
  template <typename F>
  Consumer(size_t capacity, bool lossless, RunState* run, F consume) : queue_(capacity, lossless) {
    thread_ = std::thread([this, run, consume]() mutable {
      T item;
      while (queue_.Pop(&item)) {
        const Status s = consume(item);
        if (!s.ok()) {
          run->Fail(s);
          queue_.Close();  // a producer waiting for room returns
          break;
        }
      }
    });
  }
  ~Consumer() { Finish(); }
  DropQueue<T>& queue() { return queue_; }
  // Lets the thread write what is queued, then joins it.
  void Finish() {
    queue_.Close();
    if (thread_.joinable()) thread_.join();
  }

 private:
  DropQueue<T> queue_;
  std::thread thread_;
};

// --record DIR: the frames as they were read, renumbered from 0 (frames dropped on the way
// are missing, not blank); sequence.json last, with the fps of the frames' time stamps.
class Recorder {
 public:
  Status Create(const std::string& folder, const Camera& depth_camera, const std::string& hand) {
    SequenceInfo info;
    info.cameras = {depth_camera};
    info.cameras[0].world_from_camera = Eigen::Isometry3d::Identity();
    info.frame_patterns = {DefaultFramePattern(depth_camera)};
    info.handedness = hand;
    folder_ = folder;
    return writer_.Create(folder, info);
  }
  Status Write(const Frame& frame) {
    GH_RETURN_IF_ERROR(writer_.WriteFrame(written_, frame.depth, nullptr, {}));
    if (written_ == 0) first_time_s_ = frame.time_s;
    last_time_s_ = frame.time_s;
    ++written_;
    return Status::Ok();
  }
  // Writes sequence.json (SequenceWriter::Finish), then sets its fps from the time stamps
  // (the sequence source's are i / fps; 30 when they say nothing), which only the last frame
  // tells.
  Status Finish() {
    GH_RETURN_IF_ERROR(writer_.Finish({}));
    const double span = last_time_s_ - first_time_s_;
    if (written_ < 2 || !(span > 0)) return Status::Ok();
    SequenceInfo info;
    GH_RETURN_IF_ERROR(ReadSequenceInfo(folder_, &info));
    info.fps = std::round((written_ - 1) / span * 1e6) / 1e6;
    return WriteSequenceInfo(folder_, info);
  }
  int written() const { return written_; }
  const std::string& folder() const { return folder_; }

 private:
  SequenceWriter writer_;
  std::string folder_;
  int written_ = 0;
  double first_time_s_ = 0.0, last_time_s_ = 0.0;
};

// The window's caption: the frame, its confidence and time, the frame rate of the last
// second, and the active gestures.
std::string Caption(const Frame& frame, const TrackResult& r, double fps, const PoseRecord& record) {
  char text[200];
  std::snprintf(text, sizeof(text), "frame %d  %s  conf %.2f  %.1f ms  %.1f fps", frame.index,
                r.hand_found ? (r.tracked ? "tracked" : "lost") : "no hand", r.confidence,
                r.timing_ms.total, fps);
  std::string caption = text;
  std::string active;
  for (const TrackedHand& hand : record.hands)
    for (const GestureScore& g : hand.gestures)
      if (g.active) active += (active.empty() ? "" : ", ") + g.name;
  caption += "|gestures: " + (active.empty() ? std::string("-") : active);
  for (const GestureEvent& e : record.events)
    if (e.type != "gesture_start" && e.type != "gesture_end") caption += "|" + e.type + ": " + e.name;
  return caption;
}

// The frame rate over the last second of tracked frames.
class RateMeter {
 public:
  double Tick(Clock::time_point now) {
    times_.push_back(now);
    while (times_.size() > 1 && now - times_.front() > std::chrono::seconds(1)) times_.pop_front();
    if (times_.size() < 2) return 0.0;
    return (times_.size() - 1) / std::chrono::duration<double>(times_.back() - times_.front()).count();
  }

 private:
  std::deque<Clock::time_point> times_;
};

struct LiveCounts {
  std::atomic<int> read{0};
  std::atomic<int> tracked{0};     // frames the tracker processed
  std::atomic<int> with_hand{0};   // ... with a tracked hand
  std::atomic<int> commands{0};    // bridge commands pushed
  std::vector<double> frame_ms;    // tracking thread only
  std::vector<double> frame_cpu_ms;
};

// Everything the threads share.
struct LiveRun {
  const LiveCliOptions* options = nullptr;
  RunState state;
  LiveCounts counts;
  std::unique_ptr<FrameSource> source;
  HandModel model;
  std::unique_ptr<Tracker> tracker;
  std::unique_ptr<GestureEngine> gestures;
  std::unique_ptr<CommandBridge> bridge;
  bool lossless = false;
  bool draw = false;  // the window or --screenshot wants pictures
};

// The capture thread: reads the source until it ends, --frames, q or an error; paces a
// recording to its time stamps with --real-time.
void Capture(LiveRun* run, DropQueue<Frame>* mailbox, DropQueue<Frame>* recording) {
  const LiveCliOptions& o = *run->options;
  std::optional<double> first_time_s;
  const Clock::time_point start = Clock::now();
  while (!run->state.stopping() && !run->source->finished()) {
    if (o.max_frames >= 0 && run->counts.read >= o.max_frames) break;
    Frame frame;
    const Status s = run->source->Next(&frame);
    if (!s.ok()) {
      run->state.Fail(s.WithContext(run->source->description()));
      break;
    }
    if (frame.depth.empty()) continue;  // no frame this time (a finished source leaves it untouched)
    if (o.real_time) {
      if (!first_time_s) first_time_s = frame.time_s;
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<Clock::duration>(
                      std::chrono::duration<double>(std::max(0.0, frame.time_s - *first_time_s))));
    }
    ++run->counts.read;
    if (recording) recording->Push(frame);
    mailbox->Push(std::move(frame));
  }
  mailbox->Close();
}

// The tracking thread: the newest frame from the mailbox through the tracker, the gestures
// and the bridge; results to the consumers' queues.
void TrackFrames(LiveRun* run, DropQueue<Frame>* mailbox, DropQueue<PoseRecord>* poses,
                 DropQueue<WindowFrame>* window) {
  RateMeter rate;
  Frame frame;
  while (mailbox->Pop(&frame)) {
    if (run->state.stopping()) break;
    const TrackResult r = run->tracker->track(frame);
    if (!r.status.ok()) {
      run->state.Fail(r.status.WithContext(run->source->description() + ": frame " + std::to_string(frame.index)));
      break;
    }
    ++run->counts.tracked;
    run->counts.with_hand += r.hand_found && r.tracked;
    run->counts.frame_ms.push_back(r.timing_ms.total);
    run->counts.frame_cpu_ms.push_back(r.timing_ms.cpu_total);
    PoseRecord record = TrackedPoseRecord(frame.index, frame, run->model, r);
    if (run->gestures) {
      const GestureFrameOutput output = run->gestures->ProcessFrame(
          record.frame, record.time_s, InputsFromRecord(record, frame.depth_camera.world_from_camera));
      AnnotateRecord(output, &record);
      if (run->bridge)
        for (const GestureEngineEvent& e : output.events) run->counts.commands += run->bridge->OnEvent(e);
    }
    const double fps = rate.Tick(Clock::now());
    if (window) {
      WindowFrame shown;
      const Status captured = CaptureTrackedFrame(frame, *run->tracker, r, &shown.view);
      if (!captured.ok()) {
        run->state.Fail(captured);
        break;
      }
      shown.caption = Caption(frame, r, fps, record);
      window->Push(std::move(shown));
    }
    if (poses) poses->Push(std::move(record));
  }
  mailbox->Close();  // a capture waiting on a full lossless mailbox returns
  if (window) window->Close();
}

cv::Mat DrawWindow(const WindowFrame& shown, int scale) {
  OverlayPicture picture = TrackedFramePicture(shown.view, /*draw_model=*/true, /*fingertips=*/true);
  picture.caption = shown.caption;
  OverlayOptions options;
  options.scale = scale;
  options.caption_outlined = true;
  options.caption_font_scale = 0.5;
  options.caption_line_step = 18;
  options.caption_origin = cv::Point(8, 20);
  return DrawOverlay(picture, options);
}

// The main thread: the window (or, headless with --screenshot, only the picture of frame
// N) until the tracking thread is done; q or Esc stops the run.
Status ShowWindow(LiveRun* run, DropQueue<WindowFrame>* frames) {
  const LiveCliOptions& o = *run->options;
  const char* kWindow = "gausshand live";
  if (!o.headless) {
    try {
      cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE);
    } catch (const cv::Exception& e) {
      return Status::Error("cannot open a window (no display? use --headless): " + std::string(e.what()));
    }
  }
  bool shot = o.screenshot.empty();
  cv::Mat last;
  WindowFrame shown;
  while (!frames->closed_and_empty()) {
    if (frames->PopFor(std::chrono::milliseconds(10), &shown)) {
      last = DrawWindow(shown, o.window_scale);
      if (!shot && shown.view.frame.index >= o.screenshot_frame) {
        GH_RETURN_IF_ERROR(WritePng(o.screenshot, last));
        shot = true;
      }
      if (!o.headless) cv::imshow(kWindow, last);
    }
    if (!o.headless) {
      const int key = cv::waitKey(1);
      if (key == 'q' || key == 'Q' || key == 27) run->state.Stop();
    }
  }
  // Fewer frames than --screenshot-frame: the last one shown.
  if (!shot && !last.empty()) GH_RETURN_IF_ERROR(WritePng(o.screenshot, last));
  if (!o.headless) cv::destroyAllWindows();
  return Status::Ok();
}

Status CheckOptions(const LiveCliOptions& o) {
  if (o.hand != "right" && o.hand != "left") return Status::Error("--hand must be right or left, not '" + o.hand + "'");
  if (o.screenshot_frame < 0) return Status::Error("--screenshot-frame must be >= 0");
  if (o.window_scale < 1 || o.window_scale > 8) return Status::Error("--window-scale must be 1..8");
  if (!(o.timeout_s > 0)) return Status::Error("--timeout must be > 0");
  if (o.tracker.guidance != "on" && o.tracker.guidance != "off")
    return Status::Error("--guidance must be on or off, not '" + o.tracker.guidance + "'");
  if (o.gestures.gestures != "on" && o.gestures.gestures != "off")
    return Status::Error("--gestures must be on or off, not '" + o.gestures.gestures + "'");
  // Without a display the GUI toolkit would abort the program rather than fail.
  if (!o.headless && !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY"))
    return Status::Error("cannot open a window: no display (DISPLAY is not set); use --headless");
  if (!o.bridge.empty() && o.gestures.gestures == "off")
    return Status::Error("--bridge needs the gesture events: not with --gestures off");
  return Status::Ok();
}

void PrintSummary(const LiveRun& run, double wall_s, int64_t mailbox_dropped, const Recorder* recorder,
                  int64_t recording_dropped, int64_t poses_dropped) {
  const LiveCliOptions& o = *run.options;
  const LiveCounts& c = run.counts;
  const double median = c.frame_ms.empty() ? 0.0 : Median(c.frame_ms);
  const double cpu_median = c.frame_cpu_ms.empty() ? 0.0 : Median(c.frame_cpu_ms);
  std::printf("live %s: %d frames read, %d tracked (%d with the hand), %lld dropped by the tracker, "
              "%d lost by the source; %.1f fps over %.2f s; %.2f ms median per frame (%.2f ms CPU)\n",
              run.source->description().c_str(), c.read.load(), c.tracked.load(), c.with_hand.load(),
              static_cast<long long>(mailbox_dropped), run.source->dropped_frames(),
              wall_s > 0 ? c.tracked / wall_s : 0.0, wall_s, median, cpu_median);
  std::printf("mode: %s\n", run.lossless ? "every frame (a recording, no --real-time)"
                                          : "real time (the newest frame; older ones dropped)");
  if (recorder)
    std::printf("recorded %d frames (%lld dropped by the recorder) -> %s\n", recorder->written(),
                static_cast<long long>(recording_dropped), recorder->folder().c_str());
  if (!o.out.empty())
    std::printf("poses -> %s/poses.jsonl (%lld records dropped by the writer)\n", o.out.c_str(),
                static_cast<long long>(poses_dropped));
  if (run.bridge) {
    const CommandQueueStats b = run.bridge->stats();
    std::printf("bridge %s: %lld commands, %lld sent, %lld superseded, %lld refused, %lld failed, "
                "%lld unsent at the end, %lld connections%s%s\n",
                run.bridge->description().c_str(), static_cast<long long>(b.pushed),
                static_cast<long long>(b.sent), static_cast<long long>(b.superseded),
                static_cast<long long>(b.rejected), static_cast<long long>(b.failed),
                static_cast<long long>(b.unsent_at_close), static_cast<long long>(b.connects),
                b.last_error.empty() ? "" : "; last error: ", b.last_error.c_str());
  }
}

Status RunLive(const LiveCliOptions& o) {
  GH_RETURN_IF_ERROR(CheckOptions(o));
  LiveRun run;
  run.options = &o;
  // Everything that can fail on a file is checked before the source is opened.
  if (!o.bridge.empty()) {
    BridgeMapping mapping;
    GH_RETURN_IF_ERROR(LoadBridgeMapping(o.bridge, &mapping));
    GH_RETURN_IF_ERROR(CommandBridge::Create(mapping, &run.bridge).WithContext(o.bridge));
  }
  GH_RETURN_IF_ERROR(o.tracker.MakeTracker(HandednessNamed(o.hand), &run.model, &run.tracker));
  GH_RETURN_IF_ERROR(o.gestures.MakeEngine(&run.gestures));
  FrameSourceOptions source_options;
  source_options.timeout_s = o.timeout_s;
  source_options.real_time = o.real_time;
  GH_RETURN_IF_ERROR(OpenFrameSource(o.source, source_options, &run.source));
  run.lossless = !o.real_time && !IsLiveSourceName(o.source);
  run.draw = !o.headless || !o.screenshot.empty();

  std::unique_ptr<Recorder> recorder;
  if (!o.record.empty()) {
    recorder = std::make_unique<Recorder>();
    GH_RETURN_IF_ERROR(recorder->Create(o.record, run.source->depth_camera(), o.hand));
  }
  PosesWriter poses_writer;
  if (!o.out.empty()) {
    GH_RETURN_IF_ERROR(CreateDirectories(o.out));
    GH_RETURN_IF_ERROR(poses_writer.Open((std::filesystem::path(o.out) / "poses.jsonl").string()));
  }

  // Queue sizes: the mailbox holds one frame (the newest); the recorder may fall a second or
  // two behind before it drops; poses are small.
  DropQueue<Frame> mailbox(1, run.lossless);
  DropQueue<WindowFrame> window(1, /*lossless=*/false);
  std::optional<Consumer<Frame>> recording;
  if (recorder)
    recording.emplace(64, run.lossless, &run.state, [&](const Frame& f) { return recorder->Write(f); });
  std::optional<Consumer<PoseRecord>> poses;
  if (!o.out.empty())
    poses.emplace(256, run.lossless, &run.state, [&](const PoseRecord& r) { return poses_writer.Append(r); });

  g_interrupted = 0;
  const auto previous_handler = std::signal(SIGINT, OnInterrupt);
  const Clock::time_point start = Clock::now();
  std::thread capture(Capture, &run, &mailbox, recording ? &recording->queue() : nullptr);
  std::thread tracking(TrackFrames, &run, &mailbox, poses ? &poses->queue() : nullptr,
                       run.draw ? &window : nullptr);
  Status shown = Status::Ok();
  if (run.draw) shown = ShowWindow(&run, &window);
  if (!shown.ok()) run.state.Fail(shown);
  if (run.state.stopping()) mailbox.Close();
  tracking.join();
  window.Close();
  capture.join();
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::signal(SIGINT, previous_handler);
  run.source->Close();
  int64_t recording_dropped = 0, poses_dropped = 0;
  if (recording) {
    recording->Finish();
    recording_dropped = recording->queue().dropped();
  }
  if (poses) {
    poses->Finish();
    poses_dropped = poses->queue().dropped();
  }
  if (run.bridge) run.bridge->Close(/*drain_timeout_s=*/2.0);
  GH_RETURN_IF_ERROR(run.state.error());
  if (recorder) GH_RETURN_IF_ERROR(recorder->Finish());
  if (!o.out.empty()) {
    GH_RETURN_IF_ERROR(poses_writer.Close());
    TrackSummary summary = SummarizeFrameTimes(run.counts.frame_ms);
    GH_RETURN_IF_ERROR(WriteTrackSummary((std::filesystem::path(o.out) / "summary.json").string(), summary));
  }
  if (!o.quiet)
    PrintSummary(run, wall_s, mailbox.dropped(), recorder.get(), recording_dropped, poses_dropped);
  return Status::Ok();
}

void AddLiveFlags(CLI::App* sub, LiveCliOptions* opts) {
  sub->add_option("--source", opts->source,
                  "Where frames come from: a sequence folder, kinect1[:N], openni2[:FILE.oni] or "
                  "pngdir:DIR (docs/sources.md)")
      ->required();
  sub->add_flag("--headless", opts->headless, "No window (servers); the same processing");
  sub->add_flag("--real-time", opts->real_time,
                "Play a recording at its own rate and drop the frames the tracker has no time for, "
                "as with a camera (default for a recording: every frame, as fast as possible)");
  const struct {
    const char* flag;
    std::string* path;
    const char* help;
  } files[] = {
      {"--record", &opts->record, "Also write the frames read to this sequence folder"},
      {"--out", &opts->out, "Also write DIR/poses.jsonl and DIR/summary.json, as track does"},
      {"--bridge", &opts->bridge, "Send the commands of this mapping file's gesture events to a robot (docs/live.md)"},
      {"--screenshot", &opts->screenshot, "Write the window's picture of frame --screenshot-frame (or the last) to this PNG"},
  };
  for (const auto& file : files) sub->add_option(file.flag, *file.path, file.help);
  sub->add_option("--screenshot-frame", opts->screenshot_frame, "The frame of --screenshot")
      ->capture_default_str();
  sub->add_option("--frames", opts->max_frames, "Stop after N frames read");
  sub->add_option("--hand", opts->hand, "The hand in front of the camera: right or left")->capture_default_str();
  sub->add_option("--timeout", opts->timeout_s, "Seconds to wait for a frame from a live source")
      ->capture_default_str();
  sub->add_option("--window-scale", opts->window_scale, "Window pixels per depth pixel (1..8)")
      ->capture_default_str();
  opts->tracker.Add(sub);
  opts->gestures.Add(sub);
  opts->tracker.AddTuning(sub);
}

}  // namespace

void AddLiveCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddLiveFlags, RunLive);
}

}  // namespace gausshand::cli

