// gausshand gesture-eval --gt SEQ... [--pred poses.jsonl...] [--orders 24,42,100] [--rules FILE]
//   [--on T] [--off T] [--start-window W] [--groups on|off] [--plot FILE --plot-gesture NAME]
//   [--out table.md]
//   [--features-csv FILE]: per static
// gesture, the frames the ground truth labels it held, the frames the spotted (FIR-filtered)
// state is on during them ("positive detections") and their ratio, for each filter order,
// in the form of the source system's table. Poses: tracked (--pred) or, without --pred, the
// ground-truth joints. Several --gt (and as many --pred) sum their counts in one table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "commands.h"
#include "overlay.h"
#include "gausshand/core/file_util.h"
#include "gausshand/io/sequence.h"
#include "gesture_cli_util.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "gesture-eval",
    "Static gesture table against ground-truth labels: frames held, positive detections "
    "and accuracy per FIR order (tracked or ground-truth poses)",
    "Print only errors"};

struct GestureEvalCliOptions {
  std::vector<std::string> gt;    // one or more labelled sequences; counts are summed
  std::vector<std::string> pred;  // none (ground-truth joints) or one per --gt
  std::string orders = "24,42,100";
  GestureModelFiles files;
  double on = SpottingFilterOptions().on_threshold;
  double off = SpottingFilterOptions().off_threshold;
  int start_window = SpottingFilterOptions().start_window;
  std::string groups = "on";
  std::string features_csv;
  std::string plot;
  std::string plot_gesture = "open";
  std::string out;
  bool quiet = false;
  // --pred counts and --orders; error names the flag.
  bool IsValid(std::string* error) const;
};

struct Counts {
  int held = 0, positive = 0, raw = 0, false_positive = 0, instances = 0, instances_hit = 0;
  // Frames of a hold after the integrator's start latency (the first floor(on * N) + 1
  // frames of each hold, in which a causal filter of order N cannot be on yet).
  int settled_held = 0, settled_positive = 0;
};

bool IsCount(const std::string& name) { return name.rfind("count_", 0) == 0; }

// Plots, for one gesture, the label (green band), raw detections (grey ticks), and the
// filtered signal y_t for each order, with the thresholds.
Status Plot(const std::string& path, const std::string& gesture, const std::vector<std::string>& labels,
            const std::vector<bool>& raw, const std::vector<std::vector<double>>& filtered,
            const std::vector<int>& orders, double on, double off) {
  const int frames = static_cast<int>(labels.size());
  const int w = 900, h = 300, left = 50, right = 10, top = 30, bottom = 40;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto X = [&](int f) { return left + (w - left - right) * f / std::max(1, frames - 1); };
  auto Y = [&](double v) { return static_cast<int>(h - bottom - (h - top - bottom) * v); };
  for (int f = 0; f < frames; ++f) {
    if (labels[f] == gesture)
      cv::rectangle(img, cv::Point(X(f), Y(1.0)), cv::Point(X(f + 1 < frames ? f + 1 : f), Y(0.0)),
                    cv::Scalar(200, 240, 200), cv::FILLED);
    if (raw[f]) cv::line(img, cv::Point(X(f), Y(-0.02)), cv::Point(X(f), Y(-0.1)), cv::Scalar(90, 90, 90));
  }
  for (double t : {on, off}) {
    for (int x = left; x < w - right; x += 10)
      cv::line(img, cv::Point(x, Y(t)), cv::Point(x + 5, Y(t)), cv::Scalar(150, 150, 150));
  }
  const cv::Scalar colours[] = {cv::Scalar(200, 80, 0), cv::Scalar(0, 130, 230), cv::Scalar(60, 0, 180)};
  for (size_t k = 0; k < filtered.size(); ++k) {
    for (int f = 1; f < frames; ++f)
      cv::line(img, cv::Point(X(f - 1), Y(filtered[k][f - 1])), cv::Point(X(f), Y(filtered[k][f])),
               colours[k % 3], 2, cv::LINE_AA);
    cv::putText(img, "N=" + std::to_string(orders[k]), cv::Point(w - 330 + 90 * static_cast<int>(k), 20),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, colours[k % 3], 1, cv::LINE_AA);
  }
  cv::line(img, cv::Point(left, Y(0)), cv::Point(w - right, Y(0)), cv::Scalar(0, 0, 0));
  cv::line(img, cv::Point(left, Y(0)), cv::Point(left, Y(1)), cv::Scalar(0, 0, 0));
  cv::putText(img, "'" + gesture + "': label (green), raw rule (ticks), spotting statistic", cv::Point(left, 20),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "frame", cv::Point(w / 2, h - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  cv::putText(img, "1", cv::Point(30, Y(1) + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  cv::putText(img, "0", cv::Point(30, Y(0) + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));
  return WritePng(path, img);
}

bool GestureEvalCliOptions::IsValid(std::string* error) const {
  if (!pred.empty() && pred.size() != gt.size()) {
    *error = "--pred: give one per --gt (" + std::to_string(gt.size()) + " --gt, " + std::to_string(pred.size()) +
             " --pred)";
    return false;
  }
  std::vector<int> parsed;
  const Status s = ParsePositiveInts("--orders", orders, &parsed);
  if (!s.ok()) *error = s.message();
  return s.ok();
}

// One labelled sequence and, with --pred, its tracked poses.
struct EvalSequence {
  std::string gt_path, pred_path;  // the files
  std::vector<GroundTruthFrame> gt;
  std::map<int, PoseRecord> pred_by_frame;
  std::vector<std::string> labels;  // per frame; empty: no gesture
  // The depth camera's pose from the folder's sequence.json (identity when there is none):
  // the poses are moved into its frame for the gesture features.
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
};

Status LoadEvalSequence(const std::string& gt_arg, const std::string& pred_arg, EvalSequence* seq) {
  std::error_code ec;
  seq->gt_path = gt_arg;
  if (std::filesystem::is_directory(gt_arg, ec)) {
    seq->gt_path = (std::filesystem::path(gt_arg) / "groundtruth.jsonl").string();
    if (std::filesystem::exists(std::filesystem::path(gt_arg) / "sequence.json", ec)) {
      SequenceInfo info;
      GH_RETURN_IF_ERROR(ReadSequenceInfo(gt_arg, &info));
      seq->world_from_camera = info.depth_camera().world_from_camera;
    }
  }
  GH_RETURN_IF_ERROR(ReadGroundTruthJsonl(seq->gt_path, &seq->gt));
  seq->pred_path = pred_arg;
  if (!pred_arg.empty()) {
    if (std::filesystem::is_directory(pred_arg, ec))
      seq->pred_path = (std::filesystem::path(pred_arg) / "poses.jsonl").string();
    std::vector<PoseRecord> pred;
    GH_RETURN_IF_ERROR(ReadPosesJsonl(seq->pred_path, &pred));
    for (PoseRecord& r : pred) seq->pred_by_frame[r.frame] = std::move(r);
  }
  seq->labels.assign(seq->gt.size(), std::string());
  bool any_label = false;
  for (size_t i = 0; i < seq->gt.size(); ++i) {
    if (seq->gt[i].gesture) {
      seq->labels[i] = *seq->gt[i].gesture;
      any_label = any_label || !seq->labels[i].empty();
    }
  }
  if (!any_label) return Status::Error(seq->gt_path + ": no frame has a \"gesture\" label");
  return Status::Ok();
}

// What the first sequence leaves for the plot: the filtered signal per order and the raw rule.
struct PlotTrace {
  std::vector<std::vector<double>> filtered;  // per order, per frame
  std::vector<bool> raw;
  std::vector<std::string> labels;
};

void WriteFeaturesCsvRow(size_t frame, const std::string& label, const GestureFrameOutput& out,
                         std::ostringstream* csv) {
  if (frame == 0) {
    *csv << "frame,label,tracked";
    for (const std::string& n : FeatureNames()) *csv << "," << n;
    *csv << "\n";
  }
  const bool tracked = !out.hands.empty() && out.hands[0].tracked;
  *csv << frame << "," << label << "," << (tracked ? 1 : 0);
  for (size_t f = 0; f < FeatureNames().size(); ++f) *csv << "," << (tracked ? out.hands[0].features.values[f] : 0.0);
  *csv << "\n";
}

// Runs a fresh gesture engine with filter order `order_index` over `seq` and adds to `counts`.
// With `plot`, also records the plotted gesture's signal; with `csv`, the features per frame.
Status CountSequence(const GestureEvalCliOptions& o, const EvalSequence& seq, const std::vector<int>& orders,
                     size_t order_index, std::map<std::string, Counts>* counts, std::vector<std::string>* gesture_order,
                     PlotTrace* plot, std::ostringstream* csv) {
  const int order = orders[order_index];
  GestureEngineOptions eo;
  eo.filter.order = order;
  eo.filter.on_threshold = o.on;
  eo.filter.off_threshold = o.off;
  eo.filter.start_window = o.start_window;
  eo.exclusive_groups = o.groups == "on";
  GestureModelFiles files = o.files;
  files.templates = "none";
  files.hmms = "none";
  std::unique_ptr<GestureEngine> engine;
  GH_RETURN_IF_ERROR(MakeGestureEngine(files, eo, &engine));
  if (gesture_order->empty())
    for (const auto& g : engine->rules().gestures) gesture_order->push_back(g.name);
  std::string previous_label;
  std::set<std::string> hit_in_instance;
  int frames_in_hold = 0;
  const int start_window = o.start_window == 0 ? order : std::min(order, o.start_window);
  const int latency = static_cast<int>(std::floor(o.on * start_window)) + 1;
  for (size_t i = 0; i < seq.gt.size(); ++i) {
    std::vector<HandFrameInput> inputs;
    if (seq.pred_path.empty()) {
      inputs = InputsFromGroundTruth(seq.gt[i], seq.world_from_camera);
    } else {
      auto it = seq.pred_by_frame.find(static_cast<int>(i));
      if (it != seq.pred_by_frame.end()) inputs = InputsFromRecord(it->second, seq.world_from_camera);
    }
    if (inputs.size() > 1) inputs.resize(1);  // the first hand is the labelled one
    const GestureFrameOutput out = engine->ProcessFrame(static_cast<int>(i), i / 30.0, inputs);
    const std::string& label = seq.labels[i];
    if (csv) WriteFeaturesCsvRow(i, label, out, csv);
    frames_in_hold = label == previous_label ? frames_in_hold + 1 : 0;
    if (label != previous_label) {
      hit_in_instance.clear();
      if (!label.empty()) ++(*counts)[label].instances;
    }
    const GestureState* plot_state = nullptr;
    if (!out.hands.empty()) {
      for (const GestureState& g : out.hands[0].gestures) {
        Counts& c = (*counts)[g.name];
        if (g.name == label) {
          ++c.held;
          c.positive += g.active ? 1 : 0;
          c.raw += g.detected ? 1 : 0;
          if (frames_in_hold >= latency) {
            ++c.settled_held;
            c.settled_positive += g.active ? 1 : 0;
          }
          if (g.active && !hit_in_instance.count(label)) {
            ++c.instances_hit;
            hit_in_instance.insert(label);
          }
        } else if (g.active && !label.empty() && IsCount(g.name) == IsCount(label)) {
          ++c.false_positive;
        }
        if (g.name == o.plot_gesture) plot_state = &g;
      }
    } else if (!label.empty()) {
      ++(*counts)[label].held;
    }
    if (plot) {
      plot->filtered[order_index].push_back(plot_state ? plot_state->spotting : 0.0);
      if (plot_state) plot->raw[i] = plot_state->detected;
    }
    previous_label = label;
  }
  return Status::Ok();
}

// The accuracy table: per gesture, frames held, the raw rule's ratio and per order the
// positive frames, accuracy and accuracy after the start latency; then the averages.
void FormatAccuracyTable(const std::vector<int>& orders, const std::vector<std::map<std::string, Counts>>& results,
                         const std::vector<std::string>& gesture_order, std::ostringstream* out) {
  std::ostringstream& t = *out;
  t << "| gesture | frames held | raw rule |";
  for (int n : orders) t << " N=" << n << " positive | N=" << n << " accuracy | N=" << n << " after latency |";
  t << "\n|---|---|---|";
  for (size_t k = 0; k < orders.size(); ++k) t << "---|---|---|";
  t << "\n";
  std::vector<double> acc_sum(orders.size(), 0.0), settled_sum(orders.size(), 0.0);
  std::vector<int> settled_rows(orders.size(), 0);
  double raw_sum = 0.0;
  int rows = 0;
  char buf[128];
  for (const std::string& g : gesture_order) {
    const Counts& c0 = results[0].count(g) ? results[0].at(g) : Counts();
    if (c0.held == 0) continue;
    ++rows;
    std::snprintf(buf, sizeof(buf), "| %s | %d | %.1f %% |", g.c_str(), c0.held, 100.0 * c0.raw / c0.held);
    t << buf;
    raw_sum += static_cast<double>(c0.raw) / c0.held;
    for (size_t k = 0; k < orders.size(); ++k) {
      const Counts& c = results[k].count(g) ? results[k].at(g) : Counts();
      const double acc = c.held > 0 ? static_cast<double>(c.positive) / c.held : 0.0;
      acc_sum[k] += acc;
      std::snprintf(buf, sizeof(buf), " %d | %.1f %% |", c.positive, 100.0 * acc);
      t << buf;
      if (c.settled_held > 0) {
        const double settled = static_cast<double>(c.settled_positive) / c.settled_held;
        settled_sum[k] += settled;
        ++settled_rows[k];
        std::snprintf(buf, sizeof(buf), " %.1f %% (%d) |", 100.0 * settled, c.settled_held);
        t << buf;
      } else {
        t << " n/a |";
      }
    }
    t << "\n";
  }
  std::snprintf(buf, sizeof(buf), "| **average** | | %.1f %% |", rows ? 100.0 * raw_sum / rows : 0.0);
  t << buf;
  for (size_t k = 0; k < orders.size(); ++k) {
    std::snprintf(buf, sizeof(buf), " | **%.1f %%** |", rows ? 100.0 * acc_sum[k] / rows : 0.0);
    t << buf;
    if (settled_rows[k] > 0) {
      std::snprintf(buf, sizeof(buf), " %.1f %% (%d rows) |", 100.0 * settled_sum[k] / settled_rows[k],
                    settled_rows[k]);
      t << buf;
    } else {
      t << " n/a |";
    }
  }
}

// Held instances detected and false-positive frames per gesture and order.
void FormatInstanceTable(const std::vector<int>& orders, const std::vector<std::map<std::string, Counts>>& results,
                         const std::vector<std::string>& gesture_order, std::ostringstream* out) {
  std::ostringstream& t = *out;
  t << "| gesture | instances |";
  for (int n : orders) t << " N=" << n << " detected | N=" << n << " false-positive frames |";
  t << "\n|---|---|";
  for (size_t k = 0; k < orders.size(); ++k) t << "---|---|";
  t << "\n";
  for (const std::string& g : gesture_order) {
    if (!results[0].count(g) || results[0].at(g).held == 0) continue;
    t << "| " << g << " | " << results[0].at(g).instances << " |";
    for (size_t k = 0; k < orders.size(); ++k) {
      const Counts& c = results[k].count(g) ? results[k].at(g) : Counts();
      t << " " << c.instances_hit << " | " << c.false_positive << " |";
    }
    t << "\n";
  }
}

std::string FormatReport(const GestureEvalCliOptions& o, const std::vector<int>& orders,
                         const std::vector<std::map<std::string, Counts>>& results,
                         const std::vector<std::string>& gesture_order, const EvalSequence& first) {
  std::ostringstream t;
  const std::string more =
      o.gt.size() > 1 ? " and " + std::to_string(o.gt.size() - 1) + " more sequences, counts summed" : "";
  t << "poses: "
    << (first.pred_path.empty() ? "ground truth joints (" + first.gt_path + more + ")"
                                : "tracked (" + first.pred_path + more + ")")
    << ", filter on " << o.on << " off " << o.off << " start window "
    << (o.start_window == 0 ? std::string("= N (plain FIR)") : std::to_string(o.start_window))
    << ", exclusive groups " << o.groups << "\n\n";
  FormatAccuracyTable(orders, results, gesture_order, &t);
  t << "\n\nHeld instances detected (a start during the hold) and false-positive frames (the "
       "gesture on while another gesture of the same family - named or count - is labelled):\n\n";
  FormatInstanceTable(orders, results, gesture_order, &t);
  return t.str();
}

Status RunGestureEval(const GestureEvalCliOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) return Status::Error(error);
  std::vector<int> orders;
  GH_RETURN_IF_ERROR(ParsePositiveInts("--orders", o.orders, &orders));
  // Counts are summed over the sequences; each sequence starts with fresh filters. The plot
  // and the features CSV show the first sequence.
  std::vector<std::map<std::string, Counts>> results(orders.size());
  std::vector<std::string> gesture_order;
  PlotTrace plot;
  plot.filtered.resize(orders.size());
  EvalSequence first;
  for (size_t q = 0; q < o.gt.size(); ++q) {
    EvalSequence seq;
    GH_RETURN_IF_ERROR(LoadEvalSequence(o.gt[q], o.pred.empty() ? std::string() : o.pred[q], &seq));
    if (q == 0) {
      plot.raw.assign(seq.gt.size(), false);
      plot.labels = seq.labels;
    }
    for (size_t k = 0; k < orders.size(); ++k) {
      std::ostringstream csv;
      const bool write_csv = q == 0 && k == 0 && !o.features_csv.empty();
      GH_RETURN_IF_ERROR(CountSequence(o, seq, orders, k, &results[k], &gesture_order,
                                       q == 0 ? &plot : nullptr, write_csv ? &csv : nullptr));
      if (write_csv) GH_RETURN_IF_ERROR(WriteFileAtomically(o.features_csv, csv.str()));
    }
    if (q == 0) first = std::move(seq);
  }
  const std::string table = FormatReport(o, orders, results, gesture_order, first);
  if (!o.quiet) std::fputs(table.c_str(), stdout);
  if (!o.out.empty()) GH_RETURN_IF_ERROR(WriteFileAtomically(o.out, table));
  if (!o.plot.empty()) {
    GH_RETURN_IF_ERROR(Plot(o.plot, o.plot_gesture, plot.labels, plot.raw, plot.filtered, orders, o.on, o.off));
    if (!o.quiet) std::printf("wrote %s\n", o.plot.c_str());
  }
  return Status::Ok();
}

void AddGestureEvalFlags(CLI::App* sub, GestureEvalCliOptions* o) {
  sub->add_option("--gt", o->gt,
                  "Sequence folder with a labelled groundtruth.jsonl (or the file); repeat for several "
                  "sequences: the table sums their counts")
      ->required()
      ->take_all();
  sub->add_option("--pred", o->pred,
                  "poses.jsonl of `gausshand track` (default: use GT joints); with several --gt, one per "
                  "--gt in the same order")
      ->take_all();
  sub->add_option("--orders", o->orders, "Comma-separated FIR orders")->capture_default_str();
  sub->add_option("--rules", o->files.rules, "Gesture rules (default: models/gestures/rules.json)");
  sub->add_option("--on", o->on, "Start threshold")->capture_default_str();
  sub->add_option("--off", o->off, "End threshold")->capture_default_str();
  AddSpottingFlags(sub, &o->start_window, &o->groups);
  sub->add_option("--features-csv", o->features_csv,
                  "Write every frame's pose features (first hand) as CSV");
  sub->add_option("--plot", o->plot, "Write a PNG of one gesture's raw and filtered signal");
  sub->add_option("--plot-gesture", o->plot_gesture, "Gesture to plot")->capture_default_str();
  sub->add_option("--out", o->out, "Write the tables (Markdown)");
}

}  // namespace

void AddGestureEvalCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddGestureEvalFlags, RunGestureEval);
}

}  // namespace gausshand::cli
