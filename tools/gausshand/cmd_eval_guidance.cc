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

const CommandText kCommand = {"eval-guidance",
                              "Start-up without an initial pose and recovery from wrong poses, "
                              "with and without detection guidance",
                              "Print only the summary"};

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

// What every step of the command shares: its arguments, the tracker options, the forest
// (loaded once) and the trace being written.
struct EvalContext {
  const EvalGuidanceArgs& a;
  TrackerOptions options;
  std::shared_ptr<RandomForest> forest;
  std::ostringstream trace;
  explicit EvalContext(const EvalGuidanceArgs& args) : a(args) {}
};

// The sequences with their frames, ground truth (in the tracker's frame) and the model
// mirrored to each one's hand.
Status LoadSequences(const EvalGuidanceArgs& a, const HandModel& right, std::vector<LoadedSequence>* seqs) {
  for (const std::string& folder : a.sequences) {
    SequenceReader reader;
    GH_RETURN_IF_ERROR(reader.Open(folder));
    if (!reader.HasGroundTruth()) return Status::Error(folder + ": no groundtruth.jsonl");
    LoadedSequence s;
    s.folder = folder;
    s.model = right;
    MatchSequenceHand(reader.info(), &s.model);
    GH_RETURN_IF_ERROR(reader.ReadGroundTruth(&s.gt));
    GroundTruthToDepthCamera(reader.info().depth_camera(), &s.gt);  // the tracker's frame
    const int n = a.max_frames > 0 ? std::min(a.max_frames, reader.frame_count()) : reader.frame_count();
    s.frames.resize(n);
    for (int i = 0; i < n; ++i) GH_RETURN_IF_ERROR(reader.ReadFrame(i, &s.frames[i]));
    seqs->push_back(std::move(s));
  }
  return Status::Ok();
}

// 1. Start-up: each sequence tracked from its first frame without an initial pose.
Status RunStartUp(EvalContext* c, const std::vector<LoadedSequence>& seqs, bool guided, ModeResult* m) {
  double sum_all = 0;
  for (const LoadedSequence& s : seqs) {
    std::unique_ptr<Tracker> tracker;
    GH_RETURN_IF_ERROR(MakeTracker(s.model, c->options, guided, c->forest, &tracker));
    double sum = 0;
    int count = 0, without = 0;
    for (size_t i = 0; i < s.frames.size(); ++i) {
      const TrackResult r = tracker->Track(s.frames[i]);
      if (!r.status.ok()) return r.status.WithContext(s.folder);
      m->frame_ms.push_back(r.timing_ms.total);
      m->frame_cpu_ms.push_back(r.timing_ms.cpu_total);
      const double e = TipErrorMm(r, s.gt[i]);
      if (!c->a.trace.empty())
        c->trace << nlohmann::ordered_json{{"mode", guided ? "guided" : "unguided"}, {"trial", -1},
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
    m->seq_mean_mm.push_back(count ? sum / count : NAN);
    m->seq_frames_without_pose.push_back(without);
    sum_all += sum;
    m->all_frames += count;
    if (!c->a.quiet)
      std::printf("[%s] %s: mean fingertip error %.1f mm over %d frames (%d without a pose)\n", m->name.c_str(),
                  s.folder.c_str(), count ? sum / count : NAN, count, without);
  }
  m->all_mean_mm = m->all_frames ? sum_all / m->all_frames : NAN;
  return Status::Ok();
}

// A wrong pose for a recovery trial: the true one turned by 45-180 degrees about a random
// axis, moved by up to 2 cm, the fingers at random within their limits, with fingertips on
// average more than twice `recovered_mm` from the truth (up to 100 draws).
Dofs DrawWrongPose(const Skeleton& skeleton, const GroundTruthHand& truth_hand, double recovered_mm,
                   std::mt19937_64* rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const Dofs truth = truth_hand.has_dofs ? truth_hand.dofs : Dofs::Zero();
  Dofs wrong;
  for (int attempt = 0; attempt < 100; ++attempt) {
    wrong = truth;
    const Eigen::Vector3d axis = Eigen::Vector3d(U(*rng) - 0.5, U(*rng) - 0.5, U(*rng) - 0.5).normalized();
    const double angle = (45.0 + 135.0 * U(*rng)) * M_PI / 180.0;
    wrong.segment<3>(3) = LeftIncrement(truth.segment<3>(3), axis * angle);
    for (int c = 0; c < 3; ++c) wrong[c] += 0.04 * (U(*rng) - 0.5);
    const DofLimits& lim = skeleton.definition().limits;
    for (int d = 6; d < kNumDofs; ++d) wrong[d] = lim.lower[d] + (lim.upper[d] - lim.lower[d]) * U(*rng);
    const HandJoints j = ComputeJoints(skeleton, wrong);
    double e = 0;
    for (int f = 0; f < kNumFingers; ++f)
      e += (j.positions[FingertipJoints()[f]] - truth_hand.joints[FingertipJoints()[f]]).norm();
    if (1e3 * e / kNumFingers > 2 * recovered_mm) break;
  }
  return wrong;
}

// The trace record of one recovery frame.
nlohmann::ordered_json RecoveryRecord(bool guided, int t, const LoadedSequence& s, int frame, int step, double e,
                                      const Skeleton& skeleton, const TrackResult& r) {
  const GuidanceSummary& gs = r.guidance;
  const double he = gs.hypothesis ? PoseTipErrorMm(skeleton, gs.hypothesis_dofs, s.gt[frame]) : -1.0;
  std::vector<double> tip_errors, detected_errors, detected_confidence;
  for (int f = 0; f < kNumFingers; ++f) {
    const Eigen::Vector3d& truth = s.gt[frame].hands[0].joints[FingertipJoints()[f]];
    const PartDetection& d = gs.detections.fingertips[f];
    tip_errors.push_back(1e3 * (r.fingertips[f] - truth).norm());
    detected_errors.push_back(d.found ? 1e3 * (d.position_m - truth).norm() : -1.0);
    detected_confidence.push_back(d.confidence);
  }
  return {{"mode", guided ? "guided" : "unguided"}, {"trial", t}, {"sequence", s.folder}, {"frame", frame},
          {"step", step}, {"error_mm", std::isfinite(e) ? e : -1.0}, {"source", r.best_hypothesis_source},
          {"similarity", r.energy.similarity}, {"energy", r.energy.total}, {"fingertips", gs.num_fingertips},
          {"palm", gs.palm_found ? 1 : 0}, {"skipped", gs.skipped ? 1 : 0}, {"hypothesis_error_mm", he},
          {"fit_rms_mm", 1e3 * gs.fit_rms_m}, {"tip_errors_mm", tip_errors},
          {"detected_tip_errors_mm", detected_errors}, {"detected_confidence", detected_confidence},
          {"message", r.message + " | " + gs.message}};
}

// The injected frame, the next one and the last (recovered or not) of a trial, side by side.
Status WriteRecoveryStrip(const std::string& folder, bool guided, int t, int recovered_at,
                          std::vector<cv::Mat> panels) {
  std::vector<cv::Mat> chosen = {panels.front()};
  if (panels.size() > 2) chosen.push_back(panels[1]);
  if (panels.size() > 1) chosen.push_back(panels.back());
  cv::Mat strip;
  cv::hconcat(chosen, strip);
  char name[96];
  std::snprintf(name, sizeof(name), "/%s_trial%02d_%s.png", guided ? "guided" : "unguided", t,
                recovered_at >= 0 ? "recovered" : "failed");
  return WritePng(folder + name, strip);
}

// One recovery trial on sequence s from frame k: warm-up from the true pose, the wrong pose
// injected, tracked until the error falls below recovered_mm (*recovered_at: the step, or -1).
Status RunRecoveryTrial(EvalContext* c, const LoadedSequence& s, bool guided, int t, int k, const Dofs& wrong,
                        int* recovered_at, std::vector<cv::Mat>* panels) {
  const EvalGuidanceArgs& a = c->a;
  std::unique_ptr<Tracker> tracker;
  GH_RETURN_IF_ERROR(MakeTracker(s.model, c->options, guided, c->forest, &tracker));
  // Warm-up: the tracker (and the guidance's schedule and loss state) run normally on the
  // frames before the injection, started from the true pose, as in a loss mid-sequence.
  const int k0 = std::max(0, k - a.warmup);
  if (a.warmup > 0 && !s.gt[k0].hands.empty() && s.gt[k0].hands[0].has_dofs) {
    GH_RETURN_IF_ERROR(tracker->Initialize(s.gt[k0].hands[0].dofs));
    for (int j = k0; j < k; ++j) {
      const TrackResult r = tracker->Track(s.frames[j]);
      if (!r.status.ok()) return r.status.WithContext(s.folder);
    }
  }
  GH_RETURN_IF_ERROR(tracker->Initialize(wrong));
  const Skeleton skeleton(s.model.skeleton);
  const int n = static_cast<int>(s.frames.size());
  *recovered_at = -1;
  for (int j = 0; j < a.recovery_frames && k + j < n; ++j) {
    const TrackResult r = tracker->Track(s.frames[k + j]);
    if (!r.status.ok()) return r.status.WithContext(s.folder);
    const double e = TipErrorMm(r, s.gt[k + j]);
    if (!a.pictures.empty()) {
      char caption[96];
      std::snprintf(caption, sizeof(caption), "%s+%d: %.0f mm|%s%s", j == 0 ? "wrong pose " : "", j, e,
                    r.best_hypothesis_source.c_str(), r.message.find("reset") != std::string::npos ? ", reset" : "");
      panels->push_back(RecoveryPanel(s.frames[k + j], *tracker, r, guided, s.gt[k + j], caption));
    }
    if (!a.trace.empty()) c->trace << RecoveryRecord(guided, t, s, k + j, j, e, skeleton, r).dump() << "\n";
    if (r.best_hypothesis >= 0 && std::isfinite(e) && e < a.recovered_mm) {
      *recovered_at = j;
      break;
    }
  }
  return Status::Ok();
}

// 2. Recovery from a forced wrong pose: a.trials trials over the sequences in turn, each at
// a random frame in the sequence's middle half; strips of failed trials (and the first
// recovered one, and those listed) drawn into a.pictures.
Status RunRecovery(EvalContext* c, const std::vector<LoadedSequence>& seqs, bool guided, bool* wrote_recovered,
                   ModeResult* m) {
  const EvalGuidanceArgs& a = c->a;
  std::mt19937_64 rng(a.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int t = 0; t < a.trials; ++t) {
    const LoadedSequence& s = seqs[t % seqs.size()];
    const int n = static_cast<int>(s.frames.size());
    if (n < a.recovery_frames + 4) return Status::Error(s.folder + ": too few frames for a recovery trial");
    const int lo = n / 4, hi = std::max(lo, n - a.recovery_frames - 1);
    const int k = lo + static_cast<int>(U(rng) * (hi - lo));
    if (s.gt[k].hands.empty()) continue;
    const Dofs wrong = DrawWrongPose(Skeleton(s.model.skeleton), s.gt[k].hands[0], a.recovered_mm, &rng);
    int recovered_at = -1;
    std::vector<cv::Mat> panels;
    GH_RETURN_IF_ERROR(RunRecoveryTrial(c, s, guided, t, k, wrong, &recovered_at, &panels));
    const bool listed = std::find(a.picture_trials.begin(), a.picture_trials.end(), t) != a.picture_trials.end();
    if (!a.pictures.empty() && !panels.empty() && (recovered_at < 0 || !*wrote_recovered || listed)) {
      if (recovered_at >= 0 && !listed) *wrote_recovered = true;
      GH_RETURN_IF_ERROR(WriteRecoveryStrip(a.pictures, guided, t, recovered_at, std::move(panels)));
    }
    ++m->trials;
    if (recovered_at >= 0) ++m->recovered;
    m->recovery_frame.push_back(recovered_at);
  }
  return Status::Ok();
}

void PrintResults(const std::vector<LoadedSequence>& seqs, const std::vector<ModeResult>& results) {
  std::printf("\n%-20s %14s %14s %14s %18s\n", "", "mean tip (mm)", "median ms", "median CPU ms", "recovered");
  for (const ModeResult& m : results)
    std::printf("%-20s %14.1f %14.2f %14.2f %11d/%d (%.0f %%)\n", m.name.c_str(), m.all_mean_mm, Median(m.frame_ms),
                Median(m.frame_cpu_ms), m.recovered, m.trials, 100.0 * m.recovered / std::max(1, m.trials));
  std::printf("\nper sequence, mean fingertip error (mm) with no initial pose:\n");
  for (size_t i = 0; i < seqs.size(); ++i) {
    std::printf("  %-40s", seqs[i].folder.c_str());
    for (const ModeResult& m : results)
      std::printf(" %s %6.1f", m.name == "with guidance" ? "guided" : "unguided", m.seq_mean_mm[i]);
    std::printf("\n");
  }
}

Status WriteReport(const std::string& path, const std::vector<ModeResult>& results) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const ModeResult& m : results)
    j[m.name == "with guidance" ? "guided" : "unguided"] = {{"mean_fingertip_error_mm", m.all_mean_mm},
                                                            {"median_ms_per_frame", Median(m.frame_ms)},
                                                            {"median_cpu_ms_per_frame", Median(m.frame_cpu_ms)},
                                                            {"mean_cpu_ms_per_frame", Mean(m.frame_cpu_ms)},
                                                            {"p90_cpu_ms_per_frame", Quantile(m.frame_cpu_ms, 0.9)},
                                                            {"recovered", m.recovered},
                                                            {"trials", m.trials},
                                                            {"per_sequence_mm", m.seq_mean_mm},
                                                            {"recovery_frame", m.recovery_frame}};
  return WriteFileAtomically(path, j.dump(2) + "\n");
}

Status EvalGuidance(const EvalGuidanceArgs& a) {
  EvalContext c(a);
  a.switches.Apply(&c.options);
  GuidanceOptions& guide_options = c.options.guidance;
  guide_options.classify.stride = a.stride;
  if (a.interval > 0) guide_options.confident_interval = a.interval;
  if (a.max_hypotheses > 0) guide_options.max_hypotheses = a.max_hypotheses;
  guide_options.fit_only_when_doubtful = a.fit_when_doubtful;
  if (a.loss_frames >= 0) guide_options.loss_frames = a.loss_frames;
  if (a.sequences.empty()) return Status::Error("no sequence given");
  if (a.modes != "both" && a.modes != "guided" && a.modes != "unguided")
    return Status::Error("--modes must be both, guided or unguided");
  c.forest = std::make_shared<RandomForest>();
  GH_RETURN_IF_ERROR(RandomForest::Load(PathOrShipped(a.forest, "forest.bin"), c.forest.get()));
  HandModel right;
  GH_RETURN_IF_ERROR(LoadHandModel(PathOrShipped(a.model, "hand_sog.json"), &right));
  std::vector<LoadedSequence> seqs;
  GH_RETURN_IF_ERROR(LoadSequences(a, right, &seqs));
  if (!a.pictures.empty()) GH_RETURN_IF_ERROR(CreateDirectories(a.pictures));

  std::vector<ModeResult> results;
  bool wrote_recovered[2] = {false, false};
  for (bool guided : {false, true}) {
    if ((guided && a.modes == "unguided") || (!guided && a.modes == "guided")) continue;
    ModeResult m;
    m.name = guided ? "with guidance" : "without guidance";
    GH_RETURN_IF_ERROR(RunStartUp(&c, seqs, guided, &m));
    GH_RETURN_IF_ERROR(RunRecovery(&c, seqs, guided, &wrote_recovered[guided], &m));
    results.push_back(m);
  }
  PrintResults(seqs, results);
  if (!a.trace.empty()) GH_RETURN_IF_ERROR(WriteFileAtomically(a.trace, c.trace.str()));
  if (!a.report.empty()) GH_RETURN_IF_ERROR(WriteReport(a.report, results));
  return Status::Ok();
}

void AddEvalGuidanceFlags(CLI::App* sub, EvalGuidanceArgs* args) {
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
}

}  // namespace

void AddEvalGuidanceCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddEvalGuidanceFlags, EvalGuidance);
}

}  // namespace gausshand::cli
