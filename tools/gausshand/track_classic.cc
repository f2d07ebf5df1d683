#include "track_classic.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "cli_common.h"
#include "gausshand/classic/classic_hands.h"
#include "gausshand/classic/classic_tracker.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/statistics.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gesture_cli_util.h"
#include "overlay.h"

namespace gausshand::cli {
namespace {

// One hand of a frame in the output: its id, label and the contour mode's result.
struct ClassicHandOutput {
  int id = 0;
  Handedness handedness = Handedness::kRight;
  const ClassicResult* result = nullptr;
};

// The depth in grey (DrawOverlay's background; inside the contours bright), each hand's
// contour in green, the k-curvature candidates in orange, the palm circle and centre in
// blue, the wrist direction in grey up to the cut and the fingertips in red with their
// finger's initial (T, I, M, R, L; ? unnamed), with several hands each one's id and label at
// its palm; cropped around the hands, upscaled 3x.
Status WriteClassicOverlay(const std::string& path, const Frame& frame,
                           const std::vector<ClassicHandOutput>& hands, bool labels, double ms) {
  // The hands bright: the inside of their contours as the background's segmentation.
  HandSegmentation seg;
  seg.mask = Image<uint8_t>(frame.depth.width, frame.depth.height, 0);
  int fingers = 0, found = 0;
  std::string why;
  for (const ClassicHandOutput& h : hands) {
    const ContourHand& hand = h.result->hand;
    if (!hand.found) {
      why = hand.message;
      continue;
    }
    ++found;
    fingers += h.result->finger_count;
    seg.found = true;
    seg.near_depth_m = found == 1 ? hand.near_depth_m : std::min(seg.near_depth_m, hand.near_depth_m);
    cv::Mat mask(seg.mask.height, seg.mask.width, CV_8U, seg.mask.data.data());
    std::vector<std::vector<cv::Point>> polygon(1);
    for (const Eigen::Vector2i& p : hand.contour) polygon[0].emplace_back(p.x(), p.y());
    cv::fillPoly(mask, polygon, cv::Scalar(1));
  }
  OverlayPicture picture;
  picture.depth = &frame.depth;
  picture.segmentation = &seg;
  char text[160];
  if (labels)
    std::snprintf(text, sizeof(text), "frame %d  %d hands  %d fingers  %.2f ms", frame.index, found, fingers, ms);
  else
    std::snprintf(text, sizeof(text), "frame %d  %s  %d fingers  %.2f ms", frame.index,
                  found > 0 ? "hand" : ("no hand: " + why).c_str(), fingers, ms);
  picture.caption = text;
  OverlayOptions options;
  options.scale = 3;
  int x0 = frame.depth.width, y0 = frame.depth.height, x1 = 0, y1 = 0;
  for (const ClassicHandOutput& h : hands)
    for (const Eigen::Vector2i& p : h.result->hand.contour)
      x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()),
      y1 = std::max(y1, p.y());
  if (x1 >= x0 && y1 >= y0) {
    const int widen = std::max(0, 110 - (x1 - x0 + 41)) / 2;  // room for the caption
    x0 -= widen, x1 += widen;
    options.x_begin = std::max(0, x0 - 20);
    options.y_begin = std::max(0, y0 - 20);
    options.x_end = x1 + 21;  // DrawOverlay clips the crop to the image
    options.y_end = y1 + 21;
  }
  cv::Mat img = DrawOverlay(picture, options);
  const int s = options.scale;
  auto at = [&](const Eigen::Vector2d& u) {
    return cv::Point(static_cast<int>(s * (u.x() + 0.5 - options.x_begin)),
                     static_cast<int>(s * (u.y() + 0.5 - options.y_begin)));
  };
  for (const ClassicHandOutput& h : hands) {
    const ContourHand& hand = h.result->hand;
    if (!hand.found) continue;
    std::vector<cv::Point> contour;
    for (const Eigen::Vector2i& p : hand.contour) contour.push_back(at(p.cast<double>()));
    cv::polylines(img, contour, true, cv::Scalar(0, 170, 0), 2, cv::LINE_AA);
    for (int i : hand.candidates)
      cv::circle(img, contour[i], 2, cv::Scalar(0, 140, 255), cv::FILLED);
    const cv::Point palm = at(hand.palm_px);
    cv::circle(img, palm, static_cast<int>(s * hand.palm_radius_px), cv::Scalar(255, 160, 60), 2,
               cv::LINE_AA);
    cv::drawMarker(img, palm, cv::Scalar(255, 160, 60), cv::MARKER_CROSS, 12, 2);
    cv::line(img, palm, at(hand.palm_px + 1.3 * hand.palm_radius_px * hand.wrist_direction),
             cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
    const char* const initials = "TIMRL";
    for (const ContourFingertip& t : hand.fingertips) {
      const cv::Point p = at(t.tip_px);
      cv::circle(img, p, 7, cv::Scalar(40, 40, 240), 2, cv::LINE_AA);
      const std::string name =
          t.finger == kUnnamedFinger ? "?" : std::string(1, initials[t.finger]);
      cv::putText(img, name, p + cv::Point(9, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(40, 40, 240), 1, cv::LINE_AA);
    }
    if (labels)
      cv::putText(img, std::to_string(h.id) + " " + HandednessName(h.handedness),
                  palm + cv::Point(-24, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 2,
                  cv::LINE_AA);
  }
  return WritePng(path, img);
}

}  // namespace

Status RunClassicTrack(const ClassicTrackRun& run) {
  SequenceReader reader;
  GH_RETURN_IF_ERROR(reader.Open(run.sequence));
  // One hand: the slab behind the nearest depth, labelled with the sequence's handedness.
  // Several: ClassicHandsTracker finds, identifies and labels them.
  ClassicTrackerOptions options;
  options.contour.handedness = HandednessNamed(reader.info().handedness);
  std::unique_ptr<ClassicTracker> tracker;
  std::unique_ptr<ClassicHandsTracker> hands_tracker;
  if (run.hands > 1) {
    ClassicHandsOptions hands_options;
    hands_options.tracker = options;
    hands_options.finder.max_hands = run.hands;
    GH_RETURN_IF_ERROR(ClassicHandsTracker::Create(hands_options, &hands_tracker));
  } else {
    GH_RETURN_IF_ERROR(ClassicTracker::Create(options, &tracker));
  }
  const std::filesystem::path out_dir(run.out);
  GH_RETURN_IF_ERROR(CreateDirectories(run.out));
  if (run.overlay) GH_RETURN_IF_ERROR(CreateDirectories((out_dir / "overlay").string()));
  PosesWriter writer;
  GH_RETURN_IF_ERROR(writer.Open((out_dir / "poses.jsonl").string()));

  const int frames =
      run.max_frames >= 0 ? std::min(run.max_frames, reader.frame_count()) : reader.frame_count();
  Progress progress("track", frames, run.quiet);
  std::vector<double> frame_ms;
  int found = 0;
  Frame frame;
  ClassicResult r;
  ClassicHandsResult rs;
  for (int i = 0; i < frames; ++i) {
    GH_RETURN_IF_ERROR(reader.ReadFrame(i, &frame));
    if (run.independent) {
      if (tracker) tracker->Reset();
      if (hands_tracker) hands_tracker->Reset();
    }
    const auto start = std::chrono::steady_clock::now();
    const Status s = tracker ? tracker->Track(frame, &r) : hands_tracker->Track(frame, &rs);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!s.ok()) return s.WithContext(reader.FramePath(0, i));
    frame_ms.push_back(ms);
    std::vector<ClassicHandOutput> hands;
    if (tracker) hands.push_back({0, options.contour.handedness, &r});
    for (const ClassicHandResult& h : rs.hands) hands.push_back({h.id, h.handedness, &h.result});
    PoseRecord record;
    record.frame = i;
    record.time_s = frame.time_s;
    record.timing_ms = {{"total", ms}};
    GestureFrameOutput output;
    output.hands.resize(hands.size());
    for (size_t k = 0; k < hands.size(); ++k) {
      const ClassicHandOutput& h = hands[k];
      if (h.result->hand.found) {
        ++found;
        TrackedHand hand;
        hand.id = h.id;
        hand.handedness = HandednessName(h.handedness);
        // The classical mode has no confidence measure: 1 for a hand found.
        hand.confidence = 1.0;
        std::vector<Eigen::Vector3d> tips;
        for (const ContourFingertip& t : h.result->hand.fingertips) tips.push_back(t.tip_m);
        SetContourHand(h.result->hand.palm_m, tips, frame.depth_camera, &hand);  // to the world frame
        record.hands.push_back(hand);
      }
      HandGestureOutput& hand_output = output.hands[k];
      hand_output.id = h.id;
      hand_output.tracked = h.result->hand.found;
      hand_output.gestures = h.result->gestures;
      output.events.insert(output.events.end(), h.result->events.begin(), h.result->events.end());
    }
    if (run.gestures) AnnotateRecord(output, &record);
    GH_RETURN_IF_ERROR(writer.Append(record));
    if (run.overlay) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", i);
      GH_RETURN_IF_ERROR(
          WriteClassicOverlay((out_dir / "overlay" / name).string(), frame, hands, run.hands > 1, ms));
    }
    progress.Update(i + 1);
  }
  GH_RETURN_IF_ERROR(writer.Close());
  const TrackSummary summary = SummarizeFrameTimes(frame_ms);
  GH_RETURN_IF_ERROR(WriteTrackSummary((out_dir / "summary.json").string(), summary));
  if (!run.quiet)
    std::printf(
        "classic: %s %d/%d frames, %.3f ms/frame mean, %.3f ms median (%.0f fps) -> "
        "%s\n",
        run.hands > 1 ? "hands found (hand-frames) over" : "hand found in", found, frames,
        summary.mean_ms_per_frame, summary.median_ms_per_frame, summary.fps, run.out.c_str());
  return Status::Ok();
}

}  // namespace gausshand::cli
