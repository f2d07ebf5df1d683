// gausshand eval-guidance SEQ... [--forest FILE] [--model FILE] [--trials 50]
//   [--recovery-frames 10] [--recovered-mm 20] [--seed S] [--report FILE]
//
// Measures detection-guided tracking (tracker/detection_guide.h) against plain
// model-based tracking on sequences with ground truth, side by side:
//  1. start-up: every sequence tracked from frame 0 with no initial pose; mean fingertip
//     error (mm, over frames with a pose) and per-frame time (median, ms);
//  2. recovery: `trials` times, a random wrong pose (random rotation of 45-180 degrees,
//     a few cm of translation, random fingers) is forced into the tracker at a random
//     frame in the middle of a sequence; a trial recovers when the mean fingertip error
//     drops below --recovered-mm within --recovery-frames frames.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/rotation.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/detection_guide.h"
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
  int loss_frames = -1;  // -1: DetectionGuideOptions default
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

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct ModeResult {
  std::string name;
  std::vector<double> seq_mean_mm;
  std::vector<int> seq_frames_without_pose;
  std::vector<double> frame_ms;
  double all_mean_mm = 0;
  int all_frames = 0;
  int recovered = 0;
  int trials = 0;
  std::vector<int> recovery_frame;  // per trial, -1 = not recovered
};

Status MakeTracker(const HandModel& model, std::unique_ptr<Tracker>* tracker) {
  return Tracker::Create(model, TrackerOptions(), tracker);
}

TrackResult Step(Tracker* tracker, DetectionGuide* guide, const Frame& frame) {
  if (guide) return GuidedTrack(tracker, guide, frame, nullptr);
  return tracker->Track(frame);
}

int RunEvalGuidance(const EvalGuidanceArgs& a) {
  const char* cmd = "eval-guidance";
  DetectionGuideOptions guide_options;
  guide_options.classify.stride = a.stride;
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
  for (bool guided : guided_modes) {
    ModeResult m;
    m.name = guided ? "with guidance" : "without guidance";
    double sum_all = 0;
    // 1. Start-up without an initial pose.
    for (const LoadedSequence& s : seqs) {
      std::unique_ptr<Tracker> tracker;
      st = MakeTracker(s.model, &tracker);
      if (!st.ok()) return Fail(cmd, st);
      std::unique_ptr<DetectionGuide> guide;
      if (guided) {
        st = DetectionGuide::Create(forest, Skeleton(s.model.skeleton), guide_options, &guide);
        if (!st.ok()) return Fail(cmd, st);
      }
      double sum = 0;
      int count = 0, without = 0;
      for (size_t i = 0; i < s.frames.size(); ++i) {
        const TrackResult r = Step(tracker.get(), guide.get(), s.frames[i]);
        if (!r.status.ok()) return Fail(cmd, r.status.WithContext(s.folder));
        m.frame_ms.push_back(r.timing_ms.total);
        const double e = TipErrorMm(r, s.gt[i]);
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
      st = MakeTracker(s.model, &tracker);
      if (!st.ok()) return Fail(cmd, st);
      std::unique_ptr<DetectionGuide> guide;
      if (guided) {
        st = DetectionGuide::Create(forest, skeleton, guide_options, &guide);
        if (!st.ok()) return Fail(cmd, st);
      }
      st = tracker->Initialize(wrong);
      if (!st.ok()) return Fail(cmd, st);
      int recovered_at = -1;
      for (int j = 0; j < a.recovery_frames && k + j < n; ++j) {
        const TrackResult r = Step(tracker.get(), guide.get(), s.frames[k + j]);
        if (!r.status.ok()) return Fail(cmd, r.status.WithContext(s.folder));
        const double e = TipErrorMm(r, s.gt[k + j]);
        if (r.best_hypothesis >= 0 && std::isfinite(e) && e < a.recovered_mm) {
          recovered_at = j;
          break;
        }
      }
      ++m.trials;
      if (recovered_at >= 0) ++m.recovered;
      m.recovery_frame.push_back(recovered_at);
    }
    results.push_back(m);
  }

  std::printf("\n%-20s %14s %14s %18s\n", "", "mean tip (mm)", "median ms", "recovered");
  for (const ModeResult& m : results)
    std::printf("%-20s %14.1f %14.2f %11d/%d (%.0f %%)\n", m.name.c_str(), m.all_mean_mm, Median(m.frame_ms),
                m.recovered, m.trials, 100.0 * m.recovered / std::max(1, m.trials));
  std::printf("\nper sequence, mean fingertip error (mm) with no initial pose:\n");
  for (size_t i = 0; i < seqs.size(); ++i) {
    std::printf("  %-40s", seqs[i].folder.c_str());
    for (const ModeResult& m : results) std::printf(" %s %6.1f", m.name == "with guidance" ? "guided" : "unguided", m.seq_mean_mm[i]);
    std::printf("\n");
  }
  if (!a.report.empty()) {
    std::ostringstream j;
    j << "{\n";
    for (size_t r = 0; r < results.size(); ++r) {
      const ModeResult& m = results[r];
      j << "  \"" << (m.name == "with guidance" ? "guided" : "unguided") << "\": {\"mean_fingertip_error_mm\": "
        << m.all_mean_mm << ", \"median_ms_per_frame\": " << Median(m.frame_ms) << ", \"recovered\": " << m.recovered
        << ", \"trials\": " << m.trials << ", \"per_sequence_mm\": [";
      for (size_t i = 0; i < m.seq_mean_mm.size(); ++i) j << (i ? ", " : "") << m.seq_mean_mm[i];
      j << "], \"recovery_frame\": [";
      for (size_t i = 0; i < m.recovery_frame.size(); ++i) j << (i ? ", " : "") << m.recovery_frame[i];
      j << "]}" << (r + 1 < results.size() ? "," : "") << "\n";
    }
    j << "}\n";
    st = WriteFileAtomically(a.report, j.str());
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
  sub->add_option("--stride", args->stride, "Forest classification stride of the guidance")->capture_default_str();
  sub->add_flag("--quiet", args->quiet, "Print only the summary");
  sub->callback([args, exit_code]() { *exit_code = RunEvalGuidance(*args); });
}

}  // namespace gausshand::cli
