#include "gausshand/io/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/skeleton/joints.h"
#include "io/json_util.h"

namespace gausshand {
namespace {

using io_internal::Json;

constexpr double kInf = std::numeric_limits<double>::infinity();
const char* const kFingerNames[kNumFingers] = {"thumb", "index", "middle", "ring", "little"};

double MeanJointDistance(const std::array<Eigen::Vector3d, kNumJoints>& a,
                         const std::array<Eigen::Vector3d, kNumJoints>& b) {
  double sum = 0;
  for (int k = 0; k < kNumJoints; ++k) sum += (a[k] - b[k]).norm();
  return sum / kNumJoints;
}

// The active gesture with the highest score, or "" for none.
std::string PredictedGesture(const TrackedHand* hand) {
  if (hand == nullptr) return "";
  const GestureScore* best = nullptr;
  for (const GestureScore& g : hand->gestures)
    if (g.active && (best == nullptr || g.score > best->score)) best = &g;
  return best == nullptr ? "" : best->name;
}

std::string ThresholdKey(double mm) {
  char buffer[32];
  if (mm == std::floor(mm) && std::abs(mm) < 1e9)
    std::snprintf(buffer, sizeof(buffer), "%.0f", mm);
  else
    std::snprintf(buffer, sizeof(buffer), "%g", mm);
  return buffer;
}

Json NumberOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

std::vector<double> EvalOptions::DefaultThresholdsMm() {
  std::vector<double> t;
  for (int mm = 10; mm <= 100; mm += 5) t.push_back(mm);
  return t;
}

bool EvalOptions::IsValid(std::string* error) const {
  if (thresholds_mm.empty()) {
    if (error) *error = "thresholds_mm: must not be empty";
    return false;
  }
  for (size_t i = 0; i < thresholds_mm.size(); ++i) {
    if (!(std::isfinite(thresholds_mm[i]) && thresholds_mm[i] > 0) ||
        (i > 0 && thresholds_mm[i] <= thresholds_mm[i - 1])) {
      if (error) *error = "thresholds_mm: must be positive and increasing";
      return false;
    }
  }
  return true;
}

Status Evaluate(const std::vector<GroundTruthFrame>& ground_truth,
                const std::vector<PoseRecord>& predictions, const EvalOptions& options,
                EvalReport* report) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("evaluation options: " + error);
  std::map<int, const PoseRecord*> by_frame;
  for (const PoseRecord& r : predictions) {
    if (!by_frame.emplace(r.frame, &r).second)
      return Status::Error("predictions: frame " + std::to_string(r.frame) + " appears twice");
  }
  EvalReport out;
  out.thresholds_mm = options.thresholds_mm;
  const auto& tips = FingertipJoints();
  std::vector<double> evaluated_errors;
  double joint_error_sum = 0;
  std::array<double, kNumFingers> finger_sum{};
  std::array<double, kNumJoints> joint_sum{};
  int hands_evaluated = 0;

  for (const GroundTruthFrame& gt : ground_truth) {
    const auto it = by_frame.find(gt.frame);
    const PoseRecord* record = it == by_frame.end() ? nullptr : it->second;
    // Match every ground-truth hand to a distinct tracked predicted hand.
    std::vector<const TrackedHand*> matched(gt.hands.size(), nullptr);
    bool all_matched = record != nullptr;
    if (record != nullptr) {
      std::vector<bool> used(record->hands.size(), false);
      for (size_t h = 0; h < gt.hands.size(); ++h) {
        double best = kInf;
        int best_index = -1;
        for (size_t p = 0; p < record->hands.size(); ++p) {
          const TrackedHand& candidate = record->hands[p];
          if (used[p] || !candidate.tracked) continue;
          if (options.match_handedness && candidate.handedness != gt.hands[h].handedness) continue;
          const double d = MeanJointDistance(candidate.joints, gt.hands[h].joints);
          if (d < best) {
            best = d;
            best_index = static_cast<int>(p);
          }
        }
        if (best_index < 0) {
          all_matched = false;
        } else {
          used[best_index] = true;
          matched[h] = &record->hands[best_index];
        }
      }
    }
    // Gesture label.
    if (gt.gesture.has_value()) {
      const TrackedHand* hand = nullptr;
      if (!gt.hands.empty()) {
        hand = matched[0];
      } else if (record != nullptr) {
        for (const TrackedHand& p : record->hands)
          if (p.tracked) {
            hand = &p;
            break;
          }
      }
      ++out.gesture_frames;
      const bool correct = PredictedGesture(hand) == *gt.gesture;
      if (correct) ++out.gesture_correct;
      EvalReport::LabelCount& count = out.gesture_by_label[gt.gesture->empty() ? "none" : *gt.gesture];
      ++count.frames;
      if (correct) ++count.correct;
    }
    if (gt.hands.empty()) {
      ++out.frames_without_hand;
      if (record != nullptr && std::any_of(record->hands.begin(), record->hands.end(),
                                           [](const TrackedHand& p) { return p.tracked; }))
        ++out.false_hand_frames;
      continue;
    }
    ++out.frames;
    out.frame_numbers.push_back(gt.frame);
    if (!all_matched) {
      ++out.failed_frames;
      ++(record == nullptr ? out.missing_frames : out.untracked_frames);
      out.frame_fingertip_error_mm.push_back(kInf);
      continue;
    }
    double tip_sum = 0, joint_frame_sum = 0;
    for (size_t h = 0; h < gt.hands.size(); ++h) {
      const auto& g = gt.hands[h].joints;
      const auto& p = matched[h]->joints;
      for (int f = 0; f < kNumFingers; ++f) {
        const double d_mm = 1000.0 * (p[tips[f]] - g[tips[f]]).norm();
        tip_sum += d_mm;
        finger_sum[f] += d_mm;
      }
      for (int k = 0; k < kNumJoints; ++k) {
        const double d_mm = 1000.0 * (p[k] - g[k]).norm();
        joint_frame_sum += d_mm;
        joint_sum[k] += d_mm;
      }
      ++hands_evaluated;
    }
    const double frame_tip_mm = tip_sum / (kNumFingers * gt.hands.size());
    out.frame_fingertip_error_mm.push_back(frame_tip_mm);
    evaluated_errors.push_back(frame_tip_mm);
    joint_error_sum += joint_frame_sum / (kNumJoints * gt.hands.size());
  }

  out.evaluated_frames = static_cast<int>(evaluated_errors.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (out.evaluated_frames > 0) {
    double sum = 0;
    for (double e : evaluated_errors) sum += e;
    out.mean_fingertip_error_mm = sum / out.evaluated_frames;
    std::vector<double> sorted = evaluated_errors;
    std::sort(sorted.begin(), sorted.end());
    const size_t n = sorted.size();
    out.median_fingertip_error_mm = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    out.mean_joint_error_mm = joint_error_sum / out.evaluated_frames;
    for (int f = 0; f < kNumFingers; ++f) out.per_finger_error_mm[f] = finger_sum[f] / hands_evaluated;
    for (int k = 0; k < kNumJoints; ++k) out.per_joint_error_mm[k] = joint_sum[k] / hands_evaluated;
  } else {
    out.mean_fingertip_error_mm = out.median_fingertip_error_mm = out.mean_joint_error_mm = nan;
    out.per_finger_error_mm.fill(nan);
    out.per_joint_error_mm.fill(nan);
  }
  for (double t : out.thresholds_mm) {
    int below = 0;
    for (double e : out.frame_fingertip_error_mm) below += e <= t ? 1 : 0;
    out.fraction_below.push_back(out.frames > 0 ? static_cast<double>(below) / out.frames : 0.0);
  }
  if (out.gesture_frames > 0)
    out.gesture_accuracy = static_cast<double>(out.gesture_correct) / out.gesture_frames;
  *report = std::move(out);
  return Status::Ok();
}

std::string EvalReportToJson(const EvalReport& report) {
  Json j;
  j["mean_fingertip_error_mm"] = NumberOrNull(report.mean_fingertip_error_mm);
  j["median_fingertip_error_mm"] = NumberOrNull(report.median_fingertip_error_mm);
  j["mean_joint_error_mm"] = NumberOrNull(report.mean_joint_error_mm);
  Json fingers = Json::object();
  for (int f = 0; f < kNumFingers; ++f) fingers[kFingerNames[f]] = NumberOrNull(report.per_finger_error_mm[f]);
  j["per_finger_error_mm"] = std::move(fingers);
  Json fractions = Json::object();
  for (size_t i = 0; i < report.thresholds_mm.size(); ++i)
    fractions[ThresholdKey(report.thresholds_mm[i])] = report.fraction_below[i];
  j["fraction_below_mm"] = std::move(fractions);
  j["frames"] = report.frames;
  j["evaluated_frames"] = report.evaluated_frames;
  j["failed_frames"] = report.failed_frames;
  j["missing_frames"] = report.missing_frames;
  j["untracked_frames"] = report.untracked_frames;
  j["frames_without_hand"] = report.frames_without_hand;
  j["false_hand_frames"] = report.false_hand_frames;
  j["gesture_frames"] = report.gesture_frames;
  j["gesture_accuracy"] = report.gesture_accuracy ? Json(*report.gesture_accuracy) : Json(nullptr);
  Json by_label = Json::object();
  for (const auto& [label, count] : report.gesture_by_label)
    by_label[label] = {{"frames", count.frames}, {"correct", count.correct}};
  j["gesture_by_label"] = std::move(by_label);
  Json joints = Json::object();
  for (int k = 0; k < kNumJoints; ++k) joints[JointNames()[k]] = NumberOrNull(report.per_joint_error_mm[k]);
  j["per_joint_error_mm"] = std::move(joints);
  return io_internal::Dump(j, 2) + "\n";
}

Status WriteEvalReport(const std::string& path, const EvalReport& report) {
  return WriteFileAtomically(path, EvalReportToJson(report));
}

std::string FormatEvalTable(const EvalReport& report) {
  std::ostringstream s;
  char line[160];
  auto mm = [](double v) {
    char b[32];
    if (std::isfinite(v))
      std::snprintf(b, sizeof(b), "%8.2f mm", v);
    else
      std::snprintf(b, sizeof(b), "%11s", "n/a");
    return std::string(b);
  };
  std::snprintf(line, sizeof(line), "frames with a hand   %6d  (evaluated %d, failed %d: %d missing, %d untracked)\n",
                report.frames, report.evaluated_frames, report.failed_frames, report.missing_frames,
                report.untracked_frames);
  s << line;
  if (report.frames_without_hand > 0)
    s << "frames without hand  " << report.frames_without_hand << "  (a hand reported on " << report.false_hand_frames
      << ")\n";
  s << "fingertip error  mean " << mm(report.mean_fingertip_error_mm) << "   median "
    << mm(report.median_fingertip_error_mm) << "\n";
  s << "joint error (26) mean " << mm(report.mean_joint_error_mm) << "\n";
  s << "per fingertip   ";
  for (int f = 0; f < kNumFingers; ++f) {
    std::snprintf(line, sizeof(line), " %s %.2f", kFingerNames[f], report.per_finger_error_mm[f]);
    s << line;
  }
  s << "  (mm)\nframes within threshold (mean fingertip error):\n";
  for (size_t i = 0; i < report.thresholds_mm.size(); ++i) {
    std::snprintf(line, sizeof(line), "  <= %5s mm  %6.1f %%\n", ThresholdKey(report.thresholds_mm[i]).c_str(),
                  100.0 * report.fraction_below[i]);
    s << line;
  }
  if (report.gesture_accuracy) {
    std::snprintf(line, sizeof(line), "gesture accuracy     %.1f %% (%d of %d labelled frames)\n",
                  100.0 * *report.gesture_accuracy, report.gesture_correct, report.gesture_frames);
    s << line;
    for (const auto& [label, count] : report.gesture_by_label) {
      std::snprintf(line, sizeof(line), "  %-18s %5.1f %% (%d of %d)\n", label.c_str(),
                    100.0 * count.correct / std::max(1, count.frames), count.correct, count.frames);
      s << line;
    }
  } else {
    s << "gesture accuracy     n/a (no gesture labels)\n";
  }
  return s.str();
}

Status WriteErrorCurvePng(const std::string& path, const EvalReport& report, const std::string& label,
                          int width, int height) {
  return WriteErrorCurvesPng(path, {&report}, {label}, width, height);
}

Status WriteErrorCurvesPng(const std::string& path, const std::vector<const EvalReport*>& reports,
                           const std::vector<std::string>& labels, int width, int height) {
  if (width < 200 || height < 150 || width > 8192 || height > 8192)
    return Status::Error(path + ": plot size must be between 200x150 and 8192x8192");
  if (reports.empty() || reports.size() != labels.size())
    return Status::Error(path + ": need one label per report and at least one report");
  double x_max = 0;
  for (const EvalReport* report : reports) {
    if (report == nullptr || report->thresholds_mm.empty())
      return Status::Error(path + ": a report has no thresholds");
    x_max = std::max(x_max, report->thresholds_mm.back());
  }
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 40, bottom = 60;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  auto px = [&](double mm) { return left + static_cast<int>(std::lround(mm / x_max * plot_w)); };
  auto py = [&](double fraction) { return top + static_cast<int>(std::lround((1.0 - fraction) * plot_h)); };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  // BGR: blue, orange, green, red, purple, brown (cycled).
  const cv::Scalar palette[] = {{180, 90, 20}, {14, 127, 255}, {44, 160, 44},
                                {40, 39, 214}, {189, 103, 148}, {75, 86, 140}};

  // Grid and ticks: x every 10 mm (or a tenth of the range), y every 0.1.
  const double x_step = x_max >= 50 ? 10.0 : x_max / 10.0;
  for (double mm = 0; mm <= x_max + 1e-9; mm += x_step) {
    cv::line(image, {px(mm), top}, {px(mm), top + plot_h}, grid, 1);
    cv::line(image, {px(mm), top + plot_h}, {px(mm), top + plot_h + 5}, black, 1);
    const std::string text = ThresholdKey(std::round(mm * 10) / 10);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, font, 0.4, 1, &baseline);
    cv::putText(image, text, {px(mm) - size.width / 2, top + plot_h + 20}, font, 0.4, black, 1, cv::LINE_AA);
  }
  for (int i = 0; i <= 10; ++i) {
    const double f = i / 10.0;
    cv::line(image, {left, py(f)}, {left + plot_w, py(f)}, grid, 1);
    cv::line(image, {left - 5, py(f)}, {left, py(f)}, black, 1);
    char text[8];
    std::snprintf(text, sizeof(text), "%.1f", f);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, font, 0.4, 1, &baseline);
    cv::putText(image, text, {left - 9 - size.width, py(f) + size.height / 2}, font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::rectangle(image, {left, top}, {left + plot_w, top + plot_h}, black, 1);

  // Axis labels and title.
  {
    const std::string xl = "error threshold (mm)";
    int baseline = 0;
    const cv::Size size = cv::getTextSize(xl, font, 0.5, 1, &baseline);
    cv::putText(image, xl, {left + plot_w / 2 - size.width / 2, height - 15}, font, 0.5, black, 1, cv::LINE_AA);
    const std::string yl = "fraction of frames";
    const cv::Size ys = cv::getTextSize(yl, font, 0.5, 1, &baseline);
    cv::Mat text_image(ys.height + baseline + 4, ys.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text_image, yl, {2, ys.height + 2}, font, 0.5, black, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(text_image, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = 8, y0 = top + plot_h / 2 - rotated.rows / 2;
    if (y0 >= 0 && y0 + rotated.rows <= height && x0 + rotated.cols <= width)
      rotated.copyTo(image(cv::Rect(x0, y0, rotated.cols, rotated.rows)));
    const std::string title = "Frames with mean fingertip error within threshold";
    const cv::Size ts = cv::getTextSize(title, font, 0.55, 1, &baseline);
    cv::putText(image, title, {width / 2 - ts.width / 2, 25}, font, 0.55, black, 1, cv::LINE_AA);
  }

  // The curves: the exact fraction of frames within x, one sample per pixel column (from the
  // per-frame errors), with markers at each report's thresholds.
  std::vector<std::string> legends;
  for (size_t r = 0; r < reports.size(); ++r) {
    const EvalReport& report = *reports[r];
    const cv::Scalar colour = palette[r % (sizeof(palette) / sizeof(palette[0]))];
    std::vector<cv::Point> points;
    const double denominator = std::max<size_t>(1, report.frame_fingertip_error_mm.size());
    for (int column = 0; column <= plot_w; ++column) {
      const double mm = x_max * column / plot_w;
      int within = 0;
      for (double e : report.frame_fingertip_error_mm) within += e <= mm ? 1 : 0;
      points.push_back({left + column, py(within / denominator)});
    }
    cv::polylines(image, points, false, colour, 2, cv::LINE_AA);
    for (size_t i = 0; i < report.thresholds_mm.size(); ++i)
      cv::circle(image, {px(report.thresholds_mm[i]), py(report.fraction_below[i])}, 3, colour, cv::FILLED,
                 cv::LINE_AA);
    char legend[240];
    if (std::isfinite(report.mean_fingertip_error_mm))
      std::snprintf(legend, sizeof(legend), "%s (mean %.1f mm, %d/%d failed)", labels[r].c_str(),
                    report.mean_fingertip_error_mm, report.failed_frames, report.frames);
    else
      std::snprintf(legend, sizeof(legend), "%s (%d/%d failed)", labels[r].c_str(), report.failed_frames,
                    report.frames);
    legends.push_back(legend);
  }

  // Legend, bottom right inside the plot.
  int baseline = 0, text_w = 0, text_h = 0;
  for (const std::string& legend : legends) {
    const cv::Size ls = cv::getTextSize(legend, font, 0.45, 1, &baseline);
    text_w = std::max(text_w, ls.width);
    text_h = std::max(text_h, ls.height);
  }
  const int row_h = text_h + 10;
  const int box_w = std::min(plot_w - 20, text_w + 45), box_h = row_h * static_cast<int>(legends.size()) + 6;
  const cv::Point box0(left + plot_w - box_w - 10, top + plot_h - box_h - 10);
  cv::rectangle(image, box0, box0 + cv::Point(box_w, box_h), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, box0, box0 + cv::Point(box_w, box_h), black, 1);
  for (size_t r = 0; r < legends.size(); ++r) {
    const cv::Scalar colour = palette[r % (sizeof(palette) / sizeof(palette[0]))];
    const int ly = box0.y + 3 + row_h * static_cast<int>(r) + row_h / 2;
    cv::line(image, {box0.x + 8, ly}, {box0.x + 33, ly}, colour, 2, cv::LINE_AA);
    cv::circle(image, {box0.x + 20, ly}, 3, colour, cv::FILLED, cv::LINE_AA);
    cv::putText(image, legends[r], {box0.x + 40, ly + text_h / 2}, font, 0.45, black, 1, cv::LINE_AA);
  }

  std::vector<uchar> buffer;
  if (!cv::imencode(".png", image, buffer)) return Status::Error(path + ": PNG encoding failed");
  return WriteFileAtomically(path, std::string(buffer.begin(), buffer.end()));
}

}  // namespace gausshand
