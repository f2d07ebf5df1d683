// gausshand train-forest --data SEQ [SEQ...] --out FILE [--trees 3 --depth 20
//   --pixels-per-image N --seed S ...] [--eval SEQ...]
// gausshand train-forest --eval SEQ [SEQ...] [--forest FILE] [--report FILE]
//
// Trains the hand-part random forest (forest/trainer.h) from synthetic sequences with part
// labels (`gausshand synth` writes labels/), and/or evaluates a forest on held-out
// sequences: per-part and overall pixel accuracy over the hand region, fingertip
// detection precision and recall at a distance threshold, and classification time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/parts.h"
#include "gausshand/core/statistics.h"
#include "gausshand/detection/fingertips.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/forest/trainer.h"
#include "gausshand/io/sequence.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "train-forest", "Train the hand-part random forest from labelled sequences and/or evaluate one",
    "No output except errors"};

struct TrainForestArgs {
  std::vector<std::string> data;
  std::vector<std::string> eval;
  std::string out;
  std::string forest;  // for --eval without --data
  std::string report;
  int trees = 3;
  int depth = 20;
  int pixels_per_image = 0;  // 0: pixels_per_part default
  int pixels_per_part = 0;
  int candidates = 0;
  int thresholds = 0;
  double max_offset_m = 0;
  int frame_step = 1;
  int eval_frame_step = 1;
  uint64_t seed = 1;
  int threads = 0;
  bool natural_prior = false;
  int stride = 1;
  double tip_threshold_mm = 20.0;
  bool quiet = false;
  const CLI::App* sub = nullptr;  // the parsed subcommand: its command line goes into the forest
  // The flags' combinations and ranges; error names the flag.
  bool IsValid(std::string* error) const;
};

Status LoadTrainingImages(const TrainForestArgs& a, const HandRegionOptions& region_options, int margin_px,
                          std::vector<ForestTrainingImage>* images, int* skipped) {
  *skipped = 0;
  int total = 0;
  std::vector<SequenceReader> readers(a.data.size());
  for (size_t s = 0; s < a.data.size(); ++s) {
    GH_RETURN_IF_ERROR(readers[s].Open(a.data[s]));
    if (!readers[s].HasLabels())
      return Status::Error(a.data[s] + ": no labels/ folder (training needs part labels, e.g. from gausshand synth)");
    total += (readers[s].frame_count() + a.frame_step - 1) / a.frame_step;
  }
  Progress progress("loading", total, a.quiet);
  int done = 0;
  for (size_t s = 0; s < readers.size(); ++s) {
    const SequenceReader& r = readers[s];
    for (int i = 0; i < r.frame_count(); i += a.frame_step) {
      DepthImage depth;
      LabelImage labels;
      GH_RETURN_IF_ERROR(r.ReadDepth(i, &depth));
      GH_RETURN_IF_ERROR(r.ReadLabels(i, &labels));
      ForestTrainingImage image;
      const Status st = MakeForestTrainingImage(depth, labels, r.info().depth_camera(), region_options, margin_px, &image);
      if (st.ok())
        images->push_back(std::move(image));
      else
        ++*skipped;
      progress.Update(++done);
    }
  }
  return Status::Ok();
}

struct EvalResult {
  PartConfusion confusion;
  int frames = 0;
  int frames_without_region = 0;
  std::vector<double> classify_ms;
  // Fingertips: detections within the threshold of the same finger's ground-truth tip.
  int tips_detected = 0, tips_correct = 0, tips_visible = 0, tips_visible_found = 0, tips_total = 0;
  double tip_error_sum_mm = 0;
  // Correct detections' mean offset from the truth along the finger (distal joint -> tip;
  // negative: short of the end of the finger) and along the viewing ray (positive: behind).
  double tip_along_finger_sum_mm = 0, tip_along_ray_sum_mm = 0;
  std::array<int, kNumFingers> per_finger_detected{}, per_finger_correct{}, per_finger_visible{};
  int palms_detected = 0, palms_correct = 0;
};

Status Evaluate(const RandomForest& forest, const TrainForestArgs& a, const HandRegionOptions& region_options,
                EvalResult* result) {
  ClassifyOptions classify;
  classify.stride = a.stride;
  const FingertipDetectionOptions detect;
  const double threshold_m = a.tip_threshold_mm * 1e-3;
  int total = 0;
  std::vector<SequenceReader> readers(a.eval.size());
  for (size_t s = 0; s < a.eval.size(); ++s) {
    GH_RETURN_IF_ERROR(readers[s].Open(a.eval[s]));
    if (!readers[s].HasLabels()) return Status::Error(a.eval[s] + ": no labels/ folder (evaluation needs part labels)");
    total += (readers[s].frame_count() + a.eval_frame_step - 1) / a.eval_frame_step;
  }
  Progress progress("evaluating", total, a.quiet);
  int done = 0;
  for (size_t s = 0; s < readers.size(); ++s) {
    const SequenceReader& r = readers[s];
    std::vector<GroundTruthFrame> gt;
    const Camera& camera = r.info().depth_camera();
    if (r.HasGroundTruth()) GH_RETURN_IF_ERROR(r.ReadGroundTruth(&gt));
    GroundTruthToDepthCamera(camera, &gt);  // the detections' frame
    for (int i = 0; i < r.frame_count(); i += a.eval_frame_step) {
      DepthImage depth;
      LabelImage labels;
      GH_RETURN_IF_ERROR(r.ReadDepth(i, &depth));
      GH_RETURN_IF_ERROR(r.ReadLabels(i, &labels));
      ++result->frames;
      progress.Update(++done);
      HandRegion region;
      const auto t0 = std::chrono::steady_clock::now();
      if (!FindHandRegion(depth, camera, region_options, &region).ok()) {
        ++result->frames_without_region;
        continue;
      }
      PartMap map;
      GH_RETURN_IF_ERROR(forest.Classify(depth, camera, region, classify, &map));
      const auto t1 = std::chrono::steady_clock::now();
      result->classify_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      AccumulateConfusion(map, labels, &result->confusion);
      if (gt.empty() || gt[i].hands.empty()) continue;
      HandDetections det;
      GH_RETURN_IF_ERROR(DetectHandParts(depth, camera, map, detect, &det));
      const GroundTruthHand& hand = gt[i].hands.front();
      std::array<int, kNumParts> label_count{};
      for (uint8_t l : labels.data)
        if (l < kNumParts) ++label_count[l];
      for (int f = 0; f < kNumFingers; ++f) {
        const Eigen::Vector3d truth = hand.joints[FingertipJoints()[f]];
        const bool visible = label_count[TipPart(f)] >= 10;
        ++result->tips_total;
        if (visible) {
          ++result->tips_visible;
          ++result->per_finger_visible[f];
        }
        const PartDetection& d = det.fingertips[f];
        if (!d.found) continue;
        ++result->tips_detected;
        ++result->per_finger_detected[f];
        const double e = (d.position_m - truth).norm();
        result->tip_error_sum_mm += e * 1e3;
        if (e <= threshold_m) {
          const int distal_joint = FingertipJoints()[f] - 1;
          const Eigen::Vector3d along = (truth - hand.joints[distal_joint]).normalized();
          result->tip_along_finger_sum_mm += 1e3 * (d.position_m - truth).dot(along);
          result->tip_along_ray_sum_mm += 1e3 * (d.position_m - truth).dot(truth.normalized());
          ++result->tips_correct;
          ++result->per_finger_correct[f];
          if (visible) ++result->tips_visible_found;
        }
      }
      if (det.palm.found) {
        ++result->palms_detected;
        if ((det.palm.position_m - hand.joints[kPalm]).norm() <= threshold_m) ++result->palms_correct;
      }
    }
  }
  return Status::Ok();
}

// report.json (docs/forest.md): NaN (no frames of a kind) is written as null.
std::string FormatReport(const EvalResult& r, const TrainForestArgs& a) {
  const auto ratio = [](double num, double den) { return den ? num / den : NAN; };
  nlohmann::ordered_json j;
  j["frames"] = r.frames;
  j["frames_without_region"] = r.frames_without_region;
  j["overall_accuracy"] = r.confusion.OverallAccuracy(true);
  j["hand_accuracy"] = r.confusion.OverallAccuracy(false);
  nlohmann::ordered_json& accuracy = j["part_accuracy"] = nlohmann::ordered_json::object();
  for (int p = 0; p < kNumParts; ++p) accuracy[PartNames()[p]] = r.confusion.PartAccuracy(p);
  nlohmann::ordered_json& pixels = j["part_pixels"] = nlohmann::ordered_json::object();
  for (int p = 0; p < kNumParts; ++p) pixels[PartNames()[p]] = r.confusion.PartPixels(p);
  j["fingertip_threshold_mm"] = a.tip_threshold_mm;
  j["fingertip_precision"] = ratio(r.tips_correct, r.tips_detected);
  j["fingertip_recall_visible"] = ratio(r.tips_visible_found, r.tips_visible);
  j["fingertip_recall_all"] = ratio(r.tips_correct, r.tips_total);
  j["fingertip_mean_error_mm"] = ratio(r.tip_error_sum_mm, r.tips_detected);
  j["fingertip_offset_along_finger_mm"] = ratio(r.tip_along_finger_sum_mm, r.tips_correct);
  j["fingertip_offset_along_ray_mm"] = ratio(r.tip_along_ray_sum_mm, r.tips_correct);
  j["palm_precision"] = ratio(r.palms_correct, r.palms_detected);
  j["classify_median_ms"] = r.classify_ms.empty() ? 0.0 : Median(r.classify_ms);
  return j.dump(2) + "\n";
}

void PrintEval(const EvalResult& r, const TrainForestArgs& a) {
  std::printf("evaluated %d frames (%d without a hand region), %zu classified\n", r.frames,
              r.frames_without_region, r.classify_ms.size());
  std::printf("%-12s %10s %9s\n", "part", "pixels", "accuracy");
  for (int p = 0; p < kNumParts; ++p)
    std::printf("%-12s %10lld %8.1f %%\n", PartNames()[p].c_str(), static_cast<long long>(r.confusion.PartPixels(p)),
                100.0 * r.confusion.PartAccuracy(p));
  std::printf("overall pixel accuracy (hand region, background included): %.1f %%\n",
              100.0 * r.confusion.OverallAccuracy(true));
  std::printf("overall pixel accuracy (hand and forearm pixels only):      %.1f %%\n",
              100.0 * r.confusion.OverallAccuracy(false));
  if (r.tips_total > 0) {
    std::printf("fingertips at %.0f mm: precision %.1f %% (%d/%d detections), recall %.1f %% of visible tips "
                "(%d/%d), %.1f %% of all; mean error of detections %.1f mm\n",
                a.tip_threshold_mm, 100.0 * r.tips_correct / std::max(1, r.tips_detected), r.tips_correct,
                r.tips_detected, 100.0 * r.tips_visible_found / std::max(1, r.tips_visible), r.tips_visible_found,
                r.tips_visible, 100.0 * r.tips_correct / r.tips_total, r.tip_error_sum_mm / std::max(1, r.tips_detected));
    std::printf("  correct detections' mean offset: %.1f mm along the finger (negative: short of its end), "
                "%.1f mm along the viewing ray (positive: behind)\n",
                r.tip_along_finger_sum_mm / std::max(1, r.tips_correct), r.tip_along_ray_sum_mm / std::max(1, r.tips_correct));
    const char* names[kNumFingers] = {"thumb", "index", "middle", "ring", "little"};
    for (int f = 0; f < kNumFingers; ++f)
      std::printf("  %-7s precision %5.1f %%  detected %d, visible %d\n", names[f],
                  100.0 * r.per_finger_correct[f] / std::max(1, r.per_finger_detected[f]), r.per_finger_detected[f],
                  r.per_finger_visible[f]);
    std::printf("palm at %.0f mm: precision %.1f %% (%d detections)\n", a.tip_threshold_mm,
                100.0 * r.palms_correct / std::max(1, r.palms_detected), r.palms_detected);
  }
  std::printf("classification (region + forest) median %.3f ms per frame\n",
              r.classify_ms.empty() ? 0.0 : Median(r.classify_ms));
}

bool TrainForestArgs::IsValid(std::string* error) const {
  if (data.empty() && eval.empty()) *error = "give --data SEQ... to train and/or --eval SEQ...";
  else if (!data.empty() && out.empty()) *error = "--out FILE is required with --data";
  else if (frame_step < 1) *error = "--frame-step must be >= 1";
  else if (eval_frame_step < 1) *error = "--eval-frame-step must be >= 1";
  else return true;
  return false;
}

Status RunTrainForest(const TrainForestArgs& a) {
  std::string error;
  if (!a.IsValid(&error)) return Status::Error(error);
  const HandRegionOptions region_options;
  RandomForest forest;
  if (!a.data.empty()) {
    ForestTrainingOptions o;
    o.num_trees = a.trees;
    o.max_depth = a.depth;
    if (a.pixels_per_part > 0) o.pixels_per_part = a.pixels_per_part;
    if (a.pixels_per_image > 0) o.pixels_per_part = std::max(1, (a.pixels_per_image + kNumParts - 1) / kNumParts);
    if (a.candidates > 0) o.num_candidate_features = a.candidates;
    if (a.thresholds > 0) o.num_candidate_thresholds = a.thresholds;
    if (a.max_offset_m > 0) o.max_offset_m = a.max_offset_m;
    o.natural_prior_leaves = a.natural_prior;
    o.seed = a.seed;
    o.num_threads = a.threads;
    std::string error;
    if (!o.IsValid(&error)) return Status::Error(error);
    std::vector<ForestTrainingImage> images;
    int skipped = 0;
    // Crop to the region's box: probes outside it read background anyway (no margin needed).
    GH_RETURN_IF_ERROR(LoadTrainingImages(a, region_options, 0, &images, &skipped));
    if (images.empty()) return Status::Error("no training frame has a hand region");
    if (!a.quiet) std::printf("training on %zu frames (%d skipped without a hand region)\n", images.size(), skipped);
    ForestMetadata metadata;
    metadata.description = "gausshand forest trained by: " + CommandLine(*a.sub);
    ForestTrainingSummary summary;
    Progress progress("training trees", o.num_trees, a.quiet);
    GH_RETURN_IF_ERROR(
        TrainForest(images, o, metadata, &forest, &summary, [&](int done, int) { progress.Update(done); }));
    GH_RETURN_IF_ERROR(forest.Save(a.out));
    if (!a.quiet) {
      std::printf("%s\n", summary.BriefReport().c_str());
      std::printf("wrote %s (%zu bytes)\n", a.out.c_str(), forest.Serialize().size());
    }
  } else {
    GH_RETURN_IF_ERROR(RandomForest::Load(PathOrShipped(a.forest, "forest.bin"), &forest));
  }
  if (!a.eval.empty()) {
    EvalResult result;
    GH_RETURN_IF_ERROR(Evaluate(forest, a, region_options, &result));
    if (!a.quiet) PrintEval(result, a);
    if (!a.report.empty()) GH_RETURN_IF_ERROR(WriteFileAtomically(a.report, FormatReport(result, a)));
  }
  return Status::Ok();
}

void AddTrainForestFlags(CLI::App* sub, TrainForestArgs* args) {
  args->sub = sub;
  sub->add_option("--data", args->data, "Training sequence folders (with labels/)");
  sub->add_option("--out", args->out, "Forest file to write (with --data)");
  sub->add_option("--eval", args->eval, "Held-out sequence folders to evaluate on");
  sub->add_option("--forest", args->forest, "Forest to evaluate without --data (default: models/forest.bin)");
  sub->add_option("--report", args->report, "Write the evaluation as JSON to this file");
  sub->add_option("--trees", args->trees, "Number of trees")->capture_default_str();
  sub->add_option("--depth", args->depth, "Maximum tree depth")->capture_default_str();
  sub->add_option("--pixels-per-image", args->pixels_per_image,
                  "Pixels sampled per image and tree, spread evenly over the 13 parts");
  sub->add_option("--pixels-per-part", args->pixels_per_part, "Pixels sampled per part, image and tree (default 40)");
  sub->add_option("--candidates", args->candidates, "Candidate offset pairs per node (default 200)");
  sub->add_option("--thresholds", args->thresholds, "Candidate thresholds per offset pair (default 16)");
  sub->add_option("--max-offset", args->max_offset_m, "Largest probe offset, metres (default 0.10)");
  sub->add_option("--frame-step", args->frame_step, "Use every N-th training frame")->capture_default_str();
  sub->add_option("--eval-frame-step", args->eval_frame_step, "Evaluate every N-th frame")->capture_default_str();
  sub->add_option("--seed", args->seed, "Random seed (training is deterministic given it)")->capture_default_str();
  sub->add_option("--threads", args->threads, "OpenMP threads for training (0 = all)")->capture_default_str();
  sub->add_flag("--natural-prior", args->natural_prior, "Reweight leaves to the parts' natural frequencies");
  sub->add_option("--stride", args->stride, "Classification stride for evaluation")->capture_default_str();
  sub->add_option("--tip-threshold-mm", args->tip_threshold_mm, "Fingertip distance threshold")->capture_default_str();
}

}  // namespace

void AddTrainForestCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddTrainForestFlags, RunTrainForest);
}

}  // namespace gausshand::cli
