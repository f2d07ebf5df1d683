// gausshand track SEQ --out DIR [--model FILE] [--overlay] [--init-pose-from-gt]: tracks a
// sequence folder with gausshand::Tracker and writes DIR/poses.jsonl (poses, and the
// gestures and events of the shipped gesture models unless --gestures off) and
// DIR/summary.json (docs/sequences.md), optionally DIR/overlay/NNNNNN.png pictures of the
// projected model over the depth image (at the tracker's working resolution).
// --method classic runs the classical contour mode instead (track_classic.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "commands.h"
#include "overlay.h"
#include "track_classic.h"
#include "tracking_switches.h"
#include "gesture_cli_util.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/rotation.h"
#include "gausshand/core/statistics.h"
#include "gausshand/detection/pose_fit.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/io/png.h"
#include "gausshand/projection/projection.h"
#include "gausshand/synth/synthesizer.h"
#include "gausshand/tracker/multi_hand.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "track",
    "Track the hand through a sequence folder: writes DIR/poses.jsonl and DIR/summary.json",
    "Print only errors"};

struct TrackCliOptions {
  std::string sequence;
  std::string out;
  bool overlay = false;
  bool candidates = false;  // DIR/candidates/NNNNNN.png: hand-finding candidates and scores
  bool init_from_gt = false;
  bool independent = false;  // every frame a fresh start (unrelated snapshots)
  int max_frames = -1;
  int hands = 1;  // > 1: MultiHandTracker (docs/two_hands.md)
  TrackerFlags tracker;   // --model, --guidance, --forest, --guide-interval, switches, --evaluations
  GestureFlags gestures;  // --gestures, --gesture-rules
  bool quiet = false;
  std::string method = "model";  // model | classic (the contour pipeline, track_classic.h)
};

// A pose for ground-truth joints without DOFs (sequences from other generators): rigid
// alignment of the rest pose's palm joints (Kabsch), then IK on all 26 joints.
Status PoseFromJoints(const Skeleton& skeleton, const std::array<Eigen::Vector3d, kNumJoints>& joints,
                      Dofs* dofs) {
  const HandJoints rest = ComputeJoints(skeleton, Dofs::Zero());
  const int palm_joints[] = {kWrist, kPalm, kIndexMetacarpal, kMiddleMetacarpal, kRingMetacarpal,
                             kLittleMetacarpal, kIndexProximal, kMiddleProximal, kRingProximal,
                             kLittleProximal};
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int j : palm_joints) {
    ca += rest.positions[j];
    cb += joints[j];
  }
  ca /= 10.0;
  cb /= 10.0;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int j : palm_joints) H += (rest.positions[j] - ca) * (joints[j] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixV() * svd.matrixU().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d V = svd.matrixV();
    V.col(2) *= -1;
    R = V * svd.matrixU().transpose();
  }
  Dofs d = Dofs::Zero();
  d.segment<3>(3) = LogSO3(R);
  d.head<3>() = cb - R * ca;  // the rest wrist is at the origin
  std::vector<PointTarget> targets;
  for (int j = 0; j < kNumJoints; ++j) targets.push_back(JointTarget(skeleton, j, joints[j]));
  PoseFitOptions fit;
  fit.max_iterations = 100;
  PoseFitSummary summary;
  GH_RETURN_IF_ERROR(FitPoseToPoints(skeleton, targets, fit, &d, &summary));
  *dofs = d;
  return Status::Ok();
}

// Depth in grey (near bright, hand pixels full, the rest dimmed), image Gaussians in
// green, model Gaussians in red (1 sigma), the skeleton in yellow; cropped around the hand
// (the whole frame when there is none) and upscaled 3x.
Status WriteOverlay(const std::string& path, const Frame& input, const Tracker& tracker,
                    const TrackResult& result, bool draw_model = true) {
  // The tracker's data (segmentation, image Gaussians, projection) is in working-resolution
  // pixels: draw over the depth at that resolution.
  TrackedFrameView view;
  GH_RETURN_IF_ERROR(CaptureTrackedFrame(input, tracker, result, &view));
  const HandSegmentation& seg = view.segmentation;
  OverlayOptions options;
  options.scale = 3;
  if (seg.found) {
    const int m = 30;
    options.x_begin = seg.x_begin - m;
    options.y_begin = seg.y_begin - m;
    options.x_end = seg.x_end + m;  // DrawOverlay clips the crop to the image
    options.y_end = seg.y_end + m;
  }
  OverlayPicture picture = TrackedFramePicture(view, draw_model, /*fingertips=*/false);
  char text[160];
  std::snprintf(text, sizeof(text), "frame %d  conf %.2f  %s  %.2f ms  %d image Gaussians", view.frame.index,
                result.confidence, result.tracked ? "tracked" : "lost", result.timing_ms.total,
                result.num_image_gaussians);
  picture.caption = text;
  return WritePng(path, DrawOverlay(picture, options));
}

// The hand-finding candidates of the last frame (docs/hand_finding.md): the depth at the
// working resolution (x2), the chosen hand's pixels white, every candidate's box with its
// score (green: the hand; red: rejected), palm radius and finger count.
Status WriteCandidates(const std::string& path, const Frame& input, const Tracker& tracker) {
  const Frame* working = tracker.last_working_frame();
  const Frame& frame = working != nullptr ? *working : input;
  const HandSegmentation& seg = tracker.last_segmentation();
  const int w = frame.depth.width, h = frame.depth.height, k = 2;
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float z = frame.depth.at(x, y);
      const int v = z > 0 ? std::clamp(static_cast<int>(240 - (z - 0.25) * 250), 40, 240) : 0;
      const bool hand = seg.found && seg.mask.width == w && seg.mask.at(x, y);
      img.at<cv::Vec3b>(y, x) = hand ? cv::Vec3b(255, 255, 255) : cv::Vec3b(v / 2, v / 2, v / 2);
    }
  cv::resize(img, img, cv::Size(), k, k, cv::INTER_NEAREST);
  for (const HandCandidate& c : seg.candidates) {
    const cv::Scalar colour = c.chosen ? cv::Scalar(60, 220, 60) : cv::Scalar(60, 60, 230);
    cv::rectangle(img, cv::Point(k * c.x_begin, k * c.y_begin), cv::Point(k * c.x_end - 1, k * c.y_end - 1), colour, 2);
    char text[96];
    if (std::isfinite(c.evidence.score))
      std::snprintf(text, sizeof(text), "%.2f r%.1f f%d", c.evidence.score, 100 * c.evidence.palm_radius_m,
                    c.evidence.fingers);
    else
      std::snprintf(text, sizeof(text), "size");
    const cv::Point at(k * c.x_begin + 3, std::max(14, k * c.y_begin - 4));
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
  }
  char text[96];
  std::snprintf(text, sizeof(text), "frame %d  %s", frame.index,
                seg.found ? ("hand, score " + std::to_string(seg.hand_score).substr(0, 4)).c_str() : "no hand");
  cv::putText(img, text, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return WritePng(path, img);
}

// --init-pose-from-gt: frame 0's ground-truth pose, in the tracker's (depth camera) frame.
Status InitializeFromGroundTruth(const SequenceReader& reader, const HandModel& model, Tracker* tracker) {
  std::vector<GroundTruthFrame> gt;
  GH_RETURN_IF_ERROR(reader.ReadGroundTruth(&gt));
  GroundTruthToDepthCamera(reader.info().depth_camera(), &gt);
  if (gt.empty() || gt[0].hands.empty())
    return Status::Error(reader.folder() + "/groundtruth.jsonl: frame 0 has no hand");
  const GroundTruthHand& hand = gt[0].hands[0];
  Dofs init = hand.dofs;
  if (!hand.has_dofs)
    GH_RETURN_IF_ERROR(PoseFromJoints(Skeleton(model.skeleton), hand.joints, &init)
                           .WithContext(reader.folder() + "/groundtruth.jsonl: frame 0"));
  return tracker->Initialize(init);
}

// DIR/candidates/NNNNNN.png and DIR/overlay/NNNNNN.png of frame i, as asked.
Status WritePictures(const TrackCliOptions& o, int i, const Frame& frame, const Tracker& tracker,
                     const TrackResult& r) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", i);
  const std::filesystem::path out_dir(o.out);
  if (o.candidates) GH_RETURN_IF_ERROR(WriteCandidates((out_dir / "candidates" / name).string(), frame, tracker));
  if (o.overlay) GH_RETURN_IF_ERROR(WriteOverlay((out_dir / "overlay" / name).string(), frame, tracker, r));
  return Status::Ok();
}

Status CreateOutputFolders(const TrackCliOptions& o) {
  GH_RETURN_IF_ERROR(CreateDirectories(o.out));
  const std::filesystem::path out_dir(o.out);
  if (o.candidates) GH_RETURN_IF_ERROR(CreateDirectories((out_dir / "candidates").string()));
  if (o.overlay) GH_RETURN_IF_ERROR(CreateDirectories((out_dir / "overlay").string()));
  return Status::Ok();
}

void PrintSummary(const TrackCliOptions& o, const Tracker& tracker, int tracked, int frames,
                  const TrackSummary& summary, const std::vector<double>& frame_cpu_ms) {
  // CPU time of the tracking thread (guidance included): what an idle core needs.
  const double cpu_median = frame_cpu_ms.empty() ? 0.0 : Median(frame_cpu_ms);
  std::printf("tracked %d/%d frames, %.2f ms/frame mean, %.2f ms median (%.0f fps), %.2f ms CPU median -> %s\n",
              tracked, frames, summary.mean_ms_per_frame, summary.median_ms_per_frame, summary.fps, cpu_median,
              o.out.c_str());
  const std::array<double, kNumFingers> fingers = tracker.finger_lengths();
  std::printf("hand scale %.3f (relative to the model%s); finger lengths %.3f %.3f %.3f %.3f %.3f\n",
              tracker.hand_scale(), tracker.options().online_scale.enabled ? ", estimated online" : ", pinned",
              fingers[0], fingers[1], fingers[2], fingers[3], fingers[4]);
}

// What every run of `track` writes: the output folders, poses.jsonl (the gestures and
// events of the gesture engine added to each record) and summary.json.
struct TrackOutputs {
  std::unique_ptr<GestureEngine> gestures;  // null with --gestures off
  PosesWriter writer;
  int frames = 0;  // frames to track (--frames)
};

Status OpenTrackOutputs(const TrackCliOptions& o, const SequenceReader& reader, TrackOutputs* out) {
  // Gestures above the pose (docs/gestures.md): rules + spotting, $1 and HMMs.
  GH_RETURN_IF_ERROR(o.gestures.MakeEngine(&out->gestures));
  GH_RETURN_IF_ERROR(CreateOutputFolders(o));
  GH_RETURN_IF_ERROR(out->writer.Open((std::filesystem::path(o.out) / "poses.jsonl").string()));
  out->frames = o.max_frames >= 0 ? std::min(o.max_frames, reader.frame_count()) : reader.frame_count();
  return Status::Ok();
}

Status AppendTrackRecord(const Frame& frame, PoseRecord* record, TrackOutputs* out) {
  if (out->gestures)
    AnnotateRecord(out->gestures->ProcessFrame(record->frame, record->time_s,
                                               InputsFromRecord(*record, frame.depth_camera.world_from_camera)),
                   record);
  return out->writer.Append(*record);
}

Status CloseTrackOutputs(const TrackCliOptions& o, const std::vector<double>& frame_ms, TrackOutputs* out,
                         TrackSummary* summary) {
  GH_RETURN_IF_ERROR(out->writer.Close());
  *summary = SummarizeFrameTimes(frame_ms);
  return WriteTrackSummary((std::filesystem::path(o.out) / "summary.json").string(), *summary);
}

// --hands N > 1, --overlay: the depth colourised with each tracked hand's joints and its id
// and label at the palm (the input resolution).
Status WriteHandsOverlay(const std::string& path, const Frame& frame, const PoseRecord& record) {
  ColorImage picture = ColorizeDepth(frame.depth, 0.25, 0.85);
  for (const TrackedHand& hand : record.hands) {
    if (!hand.tracked) continue;
    HandJoints joints;
    joints.positions = hand.joints;
    DrawJoints(frame.depth_camera, joints, &picture);
    const Eigen::Vector3d palm = frame.depth_camera.world_from_camera.inverse() * hand.joints[kPalm];
    if (palm.z() <= 0) continue;
    const Eigen::Vector2d u = frame.depth_camera.Project(palm);
    DrawLabel(std::to_string(hand.id) + " " + hand.handedness, static_cast<int>(u.x()) - 20,
              static_cast<int>(u.y()) + 40, &picture);
  }
  return WriteColorPng(path, picture);
}

// --hands N > 1: every hand found, each with its id and handedness, by MultiHandTracker.
Status RunTrackHands(const TrackCliOptions& o) {
  SequenceReader reader;
  GH_RETURN_IF_ERROR(reader.Open(o.sequence));
  HandModel model;
  MultiHandOptions options;
  GH_RETURN_IF_ERROR(o.tracker.MakeOptions(Handedness::kRight, &model, &options.tracker));
  options.max_hands = o.hands;
  std::unique_ptr<MultiHandTracker> tracker;
  GH_RETURN_IF_ERROR(MultiHandTracker::Create(model, options, nullptr, &tracker));
  TrackOutputs outputs;
  GH_RETURN_IF_ERROR(OpenTrackOutputs(o, reader, &outputs));
  const int frames = outputs.frames;
  Progress progress("track", frames, o.quiet);
  std::vector<double> frame_ms, frame_cpu_ms;
  int hand_frames = 0;
  Frame frame;
  for (int i = 0; i < frames; ++i) {
    GH_RETURN_IF_ERROR(reader.ReadFrame(i, &frame));
    if (o.independent && i > 0) tracker->Reset();
    const MultiTrackResult r = tracker->track(frame);
    if (!r.status.ok()) return r.status.WithContext(reader.FramePath(0, i));
    frame_ms.push_back(r.total_ms);
    frame_cpu_ms.push_back(r.cpu_ms);
    PoseRecord record;
    record.frame = i;
    record.time_s = frame.time_s;
    for (const HandTrackResult& h : r.hands) {
      if (!h.result.hand_found) continue;
      TrackedHand hand;
      hand.id = h.id;
      hand.handedness = HandednessName(h.handedness);
      hand.tracked = h.result.tracked;
      hand.confidence = h.result.confidence;
      SetTrackedPose(h.result.dofs, h.result.joints, frame.depth_camera, &hand);
      record.hands.push_back(hand);
      hand_frames += h.result.tracked;
    }
    record.timing_ms = {{"total", r.total_ms}, {"cpu", r.cpu_ms}, {"finding", r.finding_ms}};
    GH_RETURN_IF_ERROR(AppendTrackRecord(frame, &record, &outputs));
    if (o.overlay) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", i);
      GH_RETURN_IF_ERROR(WriteHandsOverlay((std::filesystem::path(o.out) / "overlay" / name).string(), frame, record));
    }
    progress.Update(i + 1);
  }
  TrackSummary summary;
  GH_RETURN_IF_ERROR(CloseTrackOutputs(o, frame_ms, &outputs, &summary));
  if (!o.quiet)
    std::printf("%d tracked hands over %d frames, %.2f ms/frame mean, %.2f ms median, %.2f ms CPU median -> %s\n",
                hand_frames, frames, summary.mean_ms_per_frame, summary.median_ms_per_frame,
                frame_cpu_ms.empty() ? 0.0 : Median(frame_cpu_ms), o.out.c_str());
  return Status::Ok();
}

// --method classic: the flags that only the model-based tracker reads are refused, not ignored.
Status RunClassic(const TrackCliOptions& o) {
  if (o.init_from_gt || o.candidates || !o.gestures.files.rules.empty())
    return Status::Error(
        "--method classic: --init-pose-from-gt, --candidates and --gesture-rules are for --method "
        "model");
  if (o.gestures.gestures != "on" && o.gestures.gestures != "off")
    return Status::Error("--gestures: must be on or off, not '" + o.gestures.gestures + "'");
  ClassicTrackRun run;
  run.sequence = o.sequence;
  run.out = o.out;
  run.overlay = o.overlay;
  run.independent = o.independent;
  run.gestures = o.gestures.gestures != "off";
  run.max_frames = o.max_frames;
  run.hands = o.hands;
  run.quiet = o.quiet;
  return RunClassicTrack(run);
}

Status RunTrack(const TrackCliOptions& o) {
  if (o.hands < 1 || o.hands > 8) return Status::Error("--hands must be in 1..8");
  if (o.method == "classic") {
    if (o.tracker.views != "depth") return Status::Error("--method classic: depth only (--views is for --method model)");
    return RunClassic(o);
  }
  if (o.method != "model")
    return Status::Error("--method: must be model or classic, not '" + o.method + "'");
  if (o.hands > 1) {
    if (o.init_from_gt || o.candidates)
      return Status::Error("--hands > 1: --init-pose-from-gt and --candidates are for one hand only");
    if (o.tracker.views != "depth") return Status::Error("--hands > 1: depth only for now (--views is for one hand)");
    return RunTrackHands(o);
  }
  SequenceReader reader;
  GH_RETURN_IF_ERROR(reader.Open(o.sequence));
  HandModel model;
  std::unique_ptr<Tracker> tracker;
  // The model for the sequence's hand (mirrored for a left hand), detection guidance
  // (docs/forest.md) unless --guidance off.
  GH_RETURN_IF_ERROR(o.tracker.MakeTracker(HandednessNamed(reader.info().handedness), &model, &tracker));
  if (o.init_from_gt) GH_RETURN_IF_ERROR(InitializeFromGroundTruth(reader, model, tracker.get()));
  TrackOutputs outputs;
  GH_RETURN_IF_ERROR(OpenTrackOutputs(o, reader, &outputs));
  const int frames = outputs.frames;
  Progress progress("track", frames, o.quiet);
  std::vector<double> frame_ms, frame_cpu_ms;
  frame_ms.reserve(frames);
  int tracked = 0;
  Frame frame;
  for (int i = 0; i < frames; ++i) {
    GH_RETURN_IF_ERROR(reader.ReadFrame(i, &frame));
    if (o.independent && i > 0) {
      // A fresh start: nothing of the previous frames (pose, shape, guidance state) carries over.
      tracker->Reset();
      tracker->ResetShape();
    }
    const TrackResult r = tracker->track(frame);
    if (!r.status.ok()) return r.status.WithContext(reader.FramePath(0, i));
    frame_ms.push_back(r.timing_ms.total);
    frame_cpu_ms.push_back(r.timing_ms.cpu_total);
    tracked += r.hand_found && r.tracked;
    PoseRecord record = TrackedPoseRecord(i, frame, model, r);
    GH_RETURN_IF_ERROR(AppendTrackRecord(frame, &record, &outputs));
    GH_RETURN_IF_ERROR(WritePictures(o, i, frame, *tracker, r));
    progress.Update(i + 1);
  }
  TrackSummary summary;
  GH_RETURN_IF_ERROR(CloseTrackOutputs(o, frame_ms, &outputs, &summary));
  if (!o.quiet) PrintSummary(o, *tracker, tracked, frames, summary, frame_cpu_ms);
  return Status::Ok();
}

void AddTrackFlags(CLI::App* sub, TrackCliOptions* opts) {
  sub->add_option("SEQ", opts->sequence, "Sequence folder (sequence.json, depth/...)")->required();
  sub->add_option("--out", opts->out, "Output folder")->required();
  opts->tracker.Add(sub);
  sub->add_flag("--candidates", opts->candidates,
                "Also write DIR/candidates/NNNNNN.png: the hand-finding candidates with their scores (green: the hand)");
  sub->add_flag("--overlay", opts->overlay,
                "Also write DIR/overlay/NNNNNN.png: model (red) and image (green) Gaussians over the depth");
  sub->add_flag("--independent", opts->independent,
                "Start every frame afresh, as a new tracker would (unrelated snapshots, e.g. single real frames)");
  sub->add_flag("--init-pose-from-gt", opts->init_from_gt,
                "Initialize frame 0 (only) from groundtruth.jsonl, to evaluate tracking alone");
  opts->gestures.Add(sub);
  sub->add_option("--frames", opts->max_frames, "Track only the first N frames");
  sub->add_option("--hands", opts->hands,
                  "Track up to N hands, each with its id and handedness (docs/two_hands.md); 1: the one hand")
      ->capture_default_str();
  sub->add_option(
         "--method", opts->method,
         "model: the model-based tracker; classic: the contour pipeline (palm, fingertips and "
         "gestures, no skeleton; docs/two_hands.md)")
      ->capture_default_str();
  sub->add_option("--views", opts->tracker.views,
                  "Cameras to track with: depth (default), color (the calibrated colour views alone) or all "
                  "(depth and colour; docs/multiview.md)");
  opts->tracker.AddTuning(sub);
}

}  // namespace

void AddTrackCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddTrackFlags, RunTrack);
}

}  // namespace gausshand::cli
