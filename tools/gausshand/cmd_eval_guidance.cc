// gausshand eval-guidance SEQ... [--forest FILE] [--model FILE] [--trials 50]
//   [--recovery-frames 10] [--recovered-mm 20] [--seed S] [--report FILE] [--warmup 5]
//   [--interval N] [--trace FILE] [--pictures DIR]
//
// Measures detection-guided tracking (tracker/guidance.h) against plain
// model-based tracking on sequences with ground truth, side by side:
//  1. start-up: every sequence tracked from frame 0 with no initial pose; mean fingertip
//     error (mm, over frames with a pose) and per-frame time (median, ms);
//  2. recovery: `trials` times, a random wrong pose (random rotation of 45-180 degrees,
//     a few cm of translation, random fingers) is forced into the tracker at a random
//     frame in the middle of a sequence, after --warmup frames tracked normally (from the
//     true pose) so that the guide's schedule and loss state are those of a running track;
//     a trial recovers when the mean fingertip error drops below --recovered-mm within
//     --recovery-frames frames. --trace writes every start-up and trial frame as JSON lines
//     (errors per fingertip, of the detections and of the detection hypothesis, winning
//     hypothesis, energy); --pictures draws the failed trials (and the first recovered).
// Median wall and CPU time per frame (the tracking thread's, guide included) are printed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "commands.h"
#include "overlay.h"
#include "tracking_switches.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/rotation.h"
#include "gausshand/core/statistics.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand::cli {
namespace {

struct EvalGuidanceArgs {
  std::vector<std::string> sequences;
  std::string forest;
  std::string model;
  std::string report;
  int trials = 50;
  int recovery_frames = 10;
  double recovered_mm = 20.0;
  uint64_t seed = 1;
  int max_frames = -1;
  std::string modes = "both";
  int stride = 2;  // forest classification stride of the guidance
  int interval = -1;  // -1: GuidanceOptions default (confident_interval)
  int max_hypotheses = -1;  // -1: GuidanceOptions default
  bool fit_when_doubtful = GuidanceOptions().fit_only_when_doubtful;
  int warmup = 5;     // frames tracked (from the true pose) before the wrong pose is injected
  int loss_frames = -1;  // -1: GuidanceOptions default
  TrackingSwitches switches;  // --finger-resets, --contact-interval, --detection-reset
  std::string trace;     // JSON lines, one per recovery trial and frame
  std::string pictures;  // folder: a strip of frames per failed recovery trial (+ the first recovered)
  std::vector<int> picture_trials;  // also draw these trials
  bool quiet = false;
};

struct LoadedSequence {
  std::string folder;
  HandModel model;  // mirrored to the sequence's handedness
  std::vector<Frame> frames;
  std::vector<GroundTruthFrame> gt;
};

double TipErrorMm(const TrackResult& r, const GroundTruthFrame& gt) {
  if (gt.hands.empty()) return NAN;
  double e = 0;
  for (int f = 0; f < kNumFingers; ++f) e += (r.fingertips[f] - gt.hands[0].joints[FingertipJoints()[f]]).norm();
  return 1e3 * e / kNumFingers;
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? NAN : sum / v.size();
}

struct ModeResult {
  std::string name;
  std::vector<double> seq_mean_mm;
  std::vector<int> seq_frames_without_pose;
  std::vector<double> frame_ms;
  std::vector<double> frame_cpu_ms;
  double all_mean_mm = 0;
  int all_frames = 0;
  int recovered = 0;
  int trials = 0;
  std::vector<int> recovery_frame;  // per trial, -1 = not recovered
};

// A tracker with the command's options, guided or not; the forest is loaded once and shared.
Status MakeTracker(const HandModel& model, const TrackerOptions& options, bool guided,
                   const std::shared_ptr<const RandomForest>& forest, std::unique_ptr<Tracker>* tracker) {
  TrackerOptions o = options;
  o.guidance.enabled = guided;
  return Tracker::Create(model, o, guided ? forest : nullptr, tracker);
}

double PoseTipErrorMm(const Skeleton& skeleton, const Dofs& dofs, const GroundTruthFrame& gt) {
  if (gt.hands.empty()) return NAN;
  const HandJoints j = ComputeJoints(skeleton, dofs);
  double e = 0;
  for (int f = 0; f < kNumFingers; ++f)
    e += (j.positions[FingertipJoints()[f]] - gt.hands[0].joints[FingertipJoints()[f]]).norm();
  return 1e3 * e / kNumFingers;
}

// One panel of a recovery strip: the depth (hand pixels bright), the model's projected
// Gaussians (red, 1 sigma) and skeleton (yellow), the ground-truth skeleton (green) and
// the detected fingertips (circles, thumb to little: magenta, orange, cyan, blue, white),
// cropped around the ground truth and upscaled 2x.
cv::Mat RecoveryPanel(const Frame& frame, const Tracker& tracker, const TrackResult& r, bool guided,
                      const GroundTruthFrame& gt, const std::string& caption) {
  const Camera& c = frame.depth_camera;  // gt and r both in its frame
  double gx0 = 1e9, gy0 = 1e9, gx1 = -1e9, gy1 = -1e9;
  if (!gt.hands.empty())
    for (const Eigen::Vector3d& p : gt.hands[0].joints) {
      const Eigen::Vector2d u = c.Project(p);
      gx0 = std::min(gx0, u.x());
      gy0 = std::min(gy0, u.y());
      gx1 = std::max(gx1, u.x());
      gy1 = std::max(gy1, u.y());
    }
  const int w = frame.depth.width, h = frame.depth.height, k = 2, side = 110;
  const int cx = gx1 > gx0 ? static_cast<int>(0.5 * (gx0 + gx1)) : w / 2;
  const int cy = gy1 > gy0 ? static_cast<int>(0.5 * (gy0 + gy1)) : h / 2;
  const int x0 = std::clamp(cx - side / 2, 0, std::max(0, w - side)), y0 = std::clamp(cy - side / 2, 0, std::max(0, h - side));
  OverlayOptions options;
  options.scale = k;
  options.x_begin = x0;
  options.y_begin = y0;
  options.x_end = x0 + side;  // DrawOverlay clips the crop to the image
  options.y_end = y0 + side;
  options.caption_origin = cv::Point(4, 13);
  options.caption_font_scale = 0.4;
  OverlayPicture picture;
  picture.depth = &frame.depth;
  picture.segmentation = &tracker.last_segmentation();
  picture.camera = &c;
  picture.caption = caption;
  if (!gt.hands.empty()) {
    OverlayLayer& truth = picture.layers.emplace_back();
    truth.kind = OverlayLayer::Kind::kSkeleton;
    truth.colour = cv::Scalar(60, 210, 60);
    truth.joints = gt.hands[0].joints;  // converted to the depth camera frame at load
  }
  if (r.best_hypothesis >= 0) {
    OverlayLayer& model = picture.layers.emplace_back();
    model.colour = cv::Scalar(40, 40, 230);
    tracker.LastModelProjection(&model.means_px, &model.sigmas_px);
    OverlayLayer& skeleton = picture.layers.emplace_back();
    skeleton.kind = OverlayLayer::Kind::kSkeleton;
    skeleton.colour = cv::Scalar(0, 220, 255);
    skeleton.joints = r.joints.positions;
  }
  if (guided) {
    OverlayLayer& detections = picture.layers.emplace_back();
    detections.kind = OverlayLayer::Kind::kDetections;
    detections.detections = r.guidance.detections;
    detections.finger_colours = {cv::Scalar(230, 60, 230), cv::Scalar(0, 140, 255), cv::Scalar(230, 230, 0),
                                 cv::Scalar(255, 90, 40), cv::Scalar(255, 255, 255)};
  }
  return DrawOverlay(picture, options);
}

int RunEvalGuidance(const EvalGuidanceArgs& a) {
  const char* cmd = "eval-guidance";
  TrackerOptions options;
  a.switches.Apply(&options);
  GuidanceOptions& guide_options = options.guidance;
  guide_options.classify.stride = a.stride;
  if (a.interval > 0) guide_options.confident_interval = a.interval;
  if (a.max_hypotheses > 0) guide_options.max_hypotheses = a.max_hypotheses;
  guide_options.fit_only_when_doubtful = a.fit_when_doubtful;
  if (a.loss_frames >= 0) guide_options.loss_frames = a.loss_frames;
  if (a.sequences.empty()) return Fail(cmd, Status::Error("no sequence given"));
  if (a.modes != "both" && a.modes != "guided" && a.modes != "unguided")
    return Fail(cmd, Status::Error("--modes must be both, guided or unguided"));
  const std::string forest_path = a.forest.empty() ? DefaultModelPath("forest.bin") : a.forest;
  auto forest = std::make_shared<RandomForest>();
  Status st = RandomForest::Load(forest_path, forest.get());
  if (!st.ok()) return Fail(cmd, st);
  const std::string model_path = a.model.empty() ? DefaultModelPath("hand_sog.json") : a.model;
  HandModel right;
  st = LoadHandModel(model_path, &right);
  if (!st.ok()) return Fail(cmd, st);

  std::vector<LoadedSequence> seqs;
  for (const std::string& folder : a.sequences) {
    SequenceReader reader;
    st = reader.Open(folder);
    if (!st.ok()) return Fail(cmd, st);
    if (!reader.HasGroundTruth()) return Fail(cmd, Status::Error(folder + ": no groundtruth.jsonl"));
    LoadedSequence s;
    s.folder = folder;
    s.model = right;
    const Handedness wanted = reader.info().handedness == "left" ? Handedness::kLeft : Handedness::kRight;
    if (s.model.skeleton.handedness != wanted) s.model = MirrorModel(s.model);
    st = reader.ReadGroundTruth(&s.gt);
    if (!st.ok()) return Fail(cmd, st);
    GroundTruthToDepthCamera(reader.info().depth_camera(), &s.gt);  // the tracker's frame
    const int n = a.max_frames > 0 ? std::min(a.max_frames, reader.frame_count()) : reader.frame_count();
    s.frames.resize(n);
    for (int i = 0; i < n; ++i) {
      st = reader.ReadFrame(i, &s.frames[i]);
      if (!st.ok()) return Fail(cmd, st);
    }
    seqs.push_back(std::move(s));
  }

  std::vector<bool> guided_modes;
  if (a.modes != "guided") guided_modes.push_back(false);
  if (a.modes != "unguided") guided_modes.push_back(true);
  std::vector<ModeResult> results;
  std::ostringstream trace;
  bool wrote_recovered[2] = {false, false};
  if (!a.pictures.empty()) {
    st = CreateDirectories(a.pictures);
    if (!st.ok()) return Fail(cmd, st);
  }
  for (bool guided : guided_modes) {
    ModeResult m;
    m.name = guided ? "with guidance" : "without guidance";
    double sum_all = 0;
    // 1. Start-up without an initial pose.
    for (const LoadedSequence& s : seqs) {
      std::unique_ptr<Tracker> tracker;
      st = MakeTracker(s.model, options, guided, forest, &tracker);
      if (!st.ok()) return Fail(cmd, st);
      double sum = 0;
      int count = 0, without = 0;
      for (size_t i = 0; i < s.frames.size(); ++i) {
        const TrackResult r = tracker->Track(s.frames[i]);
        if (!r.status.ok()) return Fail(cmd, r.status.WithContext(s.folder));
        m.frame_ms.push_back(r.timing_ms.total);
        m.frame_cpu_ms.push_back(r.timing_ms.cpu_total);
        const double e = TipErrorMm(r, s.gt[i]);
        if (!a.trace.empty())
          trace << nlohmann::ordered_json{{"mode", guided ? "guided" : "unguided"}, {"trial", -1},
                                          {"sequence", s.folder}, {"frame", i},
                                          {"error_mm", std::isfinite(e) ? e : -1.0},
                                          {"source", r.best_hypothesis_source}, {"similarity", r.energy.similarity},
                                          {"energy", r.energy.total}, {"ms", r.timing_ms.total},
                                          {"cpu_ms", r.timing_ms.cpu_total}, {"guide_ms", r.timing_ms.guidance}}
                           .dump()
                    << "\n";
        if (!r.hand_found || r.best_hypothesis < 0 || !std::isfinite(e)) {
          ++without;
          continue;
        }
        sum += e;
        ++count;
      }
      m.seq_mean_mm.push_back(count ? sum / count : NAN);
      m.seq_frames_without_pose.push_back(without);
      sum_all += sum;
      m.all_frames += count;
      if (!a.quiet)
        std::printf("[%s] %s: mean fingertip error %.1f mm over %d frames (%d without a pose)\n", m.name.c_str(),
                    s.folder.c_str(), count ? sum / count : NAN, count, without);
    }
    m.all_mean_mm = m.all_frames ? sum_all / m.all_frames : NAN;

    // 2. Recovery from a forced wrong pose.
    std::mt19937_64 rng(a.seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    for (int t = 0; t < a.trials; ++t) {
      const LoadedSequence& s = seqs[t % seqs.size()];
      const int n = static_cast<int>(s.frames.size());
      if (n < a.recovery_frames + 4) return Fail(cmd, Status::Error(s.folder + ": too few frames for a recovery trial"));
      const int lo = n / 4, hi = std::max(lo, n - a.recovery_frames - 1);
      const int k = lo + static_cast<int>(U(rng) * (hi - lo));
      const Skeleton skeleton(s.model.skeleton);
      const GroundTruthFrame& g = s.gt[k];
      if (g.hands.empty()) continue;
      Dofs truth = g.hands[0].has_dofs ? g.hands[0].dofs : Dofs::Zero();
      Dofs wrong;
      for (int attempt = 0; attempt < 100; ++attempt) {
        wrong = truth;
        const Eigen::Vector3d axis = Eigen::Vector3d(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
        const double angle = (45.0 + 135.0 * U(rng)) * M_PI / 180.0;
        wrong.segment<3>(3) = LeftIncrement(truth.segment<3>(3), axis * angle);
        for (int c = 0; c < 3; ++c) wrong[c] += 0.04 * (U(rng) - 0.5);
        const DofLimits& lim = skeleton.definition().limits;
        for (int d = 6; d < kNumDofs; ++d) wrong[d] = lim.lower[d] + (lim.upper[d] - lim.lower[d]) * U(rng);
        const HandJoints j = ComputeJoints(skeleton, wrong);
        double e = 0;
        for (int f = 0; f < kNumFingers; ++f)
          e += (j.positions[FingertipJoints()[f]] - g.hands[0].joints[FingertipJoints()[f]]).norm();
        if (1e3 * e / kNumFingers > 2 * a.recovered_mm) break;
      }
      std::unique_ptr<Tracker> tracker;
      st = MakeTracker(s.model, options, guided, forest, &tracker);
      if (!st.ok()) return Fail(cmd, st);
      // Warm-up: the tracker (and the guide's schedule and loss state) run normally on the
      // frames before the injection, started from the true pose, as in a loss mid-sequence.
      if (a.warmup > 0) {
        const int k0 = std::max(0, k - a.warmup);
        if (!s.gt[k0].hands.empty() && s.gt[k0].hands[0].has_dofs) {
          st = tracker->Initialize(s.gt[k0].hands[0].dofs);
          if (!st.ok()) return Fail(cmd, st);
          for (int j = k0; j < k; ++j) {
            const TrackResult r = tracker->Track(s.frames[j]);
            if (!r.status.ok()) return Fail(cmd, r.status.WithContext(s.folder));
          }
        }
      }
      st = tracker->Initialize(wrong);
      if (!st.ok()) return Fail(cmd, st);
      int recovered_at = -1;
      std::vector<cv::Mat> panels;
      for (int j = 0; j < a.recovery_frames && k + j < n; ++j) {
        const TrackResult r = tracker->Track(s.frames[k + j]);
        const GuidanceSummary& gs = r.guidance;
        if (!r.status.ok()) return Fail(cmd, r.status.WithContext(s.folder));
        const double e = TipErrorMm(r, s.gt[k + j]);
        if (!a.pictures.empty()) {
          char caption[96];
          std::snprintf(caption, sizeof(caption), "%s+%d: %.0f mm|%s%s", j == 0 ? "wrong pose " : "", j, e,
                        r.best_hypothesis_source.c_str(), r.message.find("reset") != std::string::npos ? ", reset" : "");
          panels.push_back(RecoveryPanel(s.frames[k + j], *tracker, r, guided, s.gt[k + j], caption));
        }
        if (!a.trace.empty()) {
          const double he = gs.hypothesis ? PoseTipErrorMm(skeleton, gs.hypothesis_dofs, s.gt[k + j]) : -1.0;
          std::vector<double> tip_errors, detected_errors, detected_confidence;
          for (int f = 0; f < kNumFingers; ++f) {
            const Eigen::Vector3d& truth = s.gt[k + j].hands[0].joints[FingertipJoints()[f]];
            const PartDetection& d = gs.detections.fingertips[f];
            tip_errors.push_back(1e3 * (r.fingertips[f] - truth).norm());
            detected_errors.push_back(d.found ? 1e3 * (d.position_m - truth).norm() : -1.0);
            detected_confidence.push_back(d.confidence);
          }
          trace << nlohmann::ordered_json{{"mode", guided ? "guided" : "unguided"}, {"trial", t},
                                          {"sequence", s.folder}, {"frame", k + j}, {"step", j},
                                          {"error_mm", std::isfinite(e) ? e : -1.0},
                                          {"source", r.best_hypothesis_source}, {"similarity", r.energy.similarity},
                                          {"energy", r.energy.total}, {"fingertips", gs.num_fingertips},
                                          {"palm", gs.palm_found ? 1 : 0}, {"skipped", gs.skipped ? 1 : 0},
                                          {"hypothesis_error_mm", he}, {"fit_rms_mm", 1e3 * gs.fit_rms_m},
                                          {"tip_errors_mm", tip_errors}, {"detected_tip_errors_mm", detected_errors},
                                          {"detected_confidence", detected_confidence},
                                          {"message", r.message + " | " + gs.message}}
                           .dump()
                    << "\n";
        }
        if (r.best_hypothesis >= 0 && std::isfinite(e) && e < a.recovered_mm) {
          recovered_at = j;
          break;
        }
      }
      const bool listed = std::find(a.picture_trials.begin(), a.picture_trials.end(), t) != a.picture_trials.end();
      if (!a.pictures.empty() && !panels.empty() && (recovered_at < 0 || !wrote_recovered[guided] || listed)) {
        if (recovered_at >= 0 && !listed) wrote_recovered[guided] = true;
        // The injected frame, the next one and the last (recovered or not), side by side.
        std::vector<cv::Mat> chosen = {panels.front()};
        if (panels.size() > 2) chosen.push_back(panels[1]);
        if (panels.size() > 1) chosen.push_back(panels.back());
        panels.swap(chosen);
        const int cols = 5;
        while (panels.size() % cols != 0 && panels.size() > cols)
          panels.push_back(cv::Mat::zeros(panels[0].size(), panels[0].type()));
        std::vector<cv::Mat> rows;
        for (size_t p0 = 0; p0 < panels.size(); p0 += cols) {
          cv::Mat row;
          cv::hconcat(std::vector<cv::Mat>(panels.begin() + p0, panels.begin() + std::min(panels.size(), p0 + cols)), row);
          rows.push_back(row);
        }
        cv::Mat strip;
        cv::vconcat(rows, strip);
        char name[96];
        std::snprintf(name, sizeof(name), "/%s_trial%02d_%s.png", guided ? "guided" : "unguided", t,
                      recovered_at >= 0 ? "recovered" : "failed");
        st = WritePng(a.pictures + name, strip);
        if (!st.ok()) return Fail(cmd, st);
      }
      ++m.trials;
      if (recovered_at >= 0) ++m.recovered;
      m.recovery_frame.push_back(recovered_at);
    }
    results.push_back(m);
  }

  std::printf("\n%-20s %14s %14s %14s %18s\n", "", "mean tip (mm)", "median ms", "median CPU ms", "recovered");
  for (const ModeResult& m : results)
    std::printf("%-20s %14.1f %14.2f %14.2f %11d/%d (%.0f %%)\n", m.name.c_str(), m.all_mean_mm, Median(m.frame_ms),
                Median(m.frame_cpu_ms), m.recovered, m.trials, 100.0 * m.recovered / std::max(1, m.trials));
  std::printf("\nper sequence, mean fingertip error (mm) with no initial pose:\n");
  for (size_t i = 0; i < seqs.size(); ++i) {
    std::printf("  %-40s", seqs[i].folder.c_str());
    for (const ModeResult& m : results) std::printf(" %s %6.1f", m.name == "with guidance" ? "guided" : "unguided", m.seq_mean_mm[i]);
    std::printf("\n");
  }
  if (!a.trace.empty()) {
    st = WriteFileAtomically(a.trace, trace.str());
    if (!st.ok()) return Fail(cmd, st);
  }
  if (!a.report.empty()) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const ModeResult& m : results)
      j[m.name == "with guidance" ? "guided" : "unguided"] = {
          {"mean_fingertip_error_mm", m.all_mean_mm},
          {"median_ms_per_frame", Median(m.frame_ms)},
          {"median_cpu_ms_per_frame", Median(m.frame_cpu_ms)},
          {"mean_cpu_ms_per_frame", Mean(m.frame_cpu_ms)},
          {"p90_cpu_ms_per_frame", Quantile(m.frame_cpu_ms, 0.9)},
          {"recovered", m.recovered},
          {"trials", m.trials},
          {"per_sequence_mm", m.seq_mean_mm},
          {"recovery_frame", m.recovery_frame}};
    st = WriteFileAtomically(a.report, j.dump(2) + "\n");
    if (!st.ok()) return Fail(cmd, st);
  }
  return 0;
}

}  // namespace

void AddEvalGuidanceCommand(CLI::App* app, int* exit_code) {
  auto args = std::make_shared<EvalGuidanceArgs>();
  CLI::App* sub = app->add_subcommand(
      "eval-guidance", "Start-up without an initial pose and recovery from wrong poses, with and without detection guidance");
  sub->add_option("sequences", args->sequences, "Sequence folders with groundtruth.jsonl")->required();
  sub->add_option("--forest", args->forest, "Forest file (default: models/forest.bin)");
  sub->add_option("--model", args->model, "Hand model (default: models/hand_sog.json)");
  sub->add_option("--report", args->report, "Write the figures as JSON");
  sub->add_option("--trials", args->trials, "Recovery trials")->capture_default_str();
  sub->add_option("--recovery-frames", args->recovery_frames, "Frames allowed to recover")->capture_default_str();
  sub->add_option("--recovered-mm", args->recovered_mm, "Recovered below this mean fingertip error")->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the injected poses")->capture_default_str();
  sub->add_option("--frames", args->max_frames, "Use only the first N frames of each sequence");
  sub->add_option("--modes", args->modes, "both, guided or unguided")->capture_default_str();
  sub->add_option("--loss-frames", args->loss_frames, "Frames of detection disagreement before a reset (0 = off)");
  sub->add_option("--interval", args->interval, "Guide every N-th frame while the track is confident (default: the library's)");
  sub->add_option("--detection-hypotheses", args->max_hypotheses,
                  "Detection hypotheses per frame (IK local minima; default: the library's)");
  sub->add_option("--fit-when-doubtful", args->fit_when_doubtful,
                  "Fit the IK hypothesis only when the track is doubtful (true/false)")
      ->capture_default_str();
  args->switches.Add(sub);
  sub->add_option("--warmup", args->warmup, "Frames tracked before a wrong pose is injected")->capture_default_str();
  sub->add_option("--stride", args->stride, "Forest classification stride of the guidance")->capture_default_str();
  sub->add_option("--pictures", args->pictures,
                  "Folder for pictures (injected, next and last frame) of failed recovery trials and the first recovered one");
  sub->add_option("--picture-trials", args->picture_trials, "Trials to draw in any case (with --pictures)");
  sub->add_option("--trace", args->trace, "Write every recovery trial's frames as JSON lines");
  sub->add_flag("--quiet", args->quiet, "Print only the summary");
  sub->callback([args, exit_code]() { *exit_code = RunEvalGuidance(*args); });
}

}  // namespace gausshand::cli
