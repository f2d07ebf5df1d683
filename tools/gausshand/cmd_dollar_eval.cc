// gausshand dollar-eval [--data DIR] [--repetitions R] [--templates 1,3] [--seed S]
//   [--out table.md] [--plot FILE]: evaluates the $1 recognizer on the logs of its paper
// (Wobbrock, Wilson, Li, UIST 2007), user-dependent as in the paper: per subject and speed,
// E random templates per gesture, one further random sample of each gesture recognized.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "commands.h"
#include "gesture_cli_util.h"
#include "overlay.h"
#include "gausshand/core/file_util.h"
#include "gausshand/gestures/dollar_eval.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "dollar-eval",
    "Accuracy of the $1 unistroke recognizer on the $1 paper's logs (user-dependent, "
    "per subject; Wobbrock et al. UIST 2007)",
    "Print only errors"};

struct DollarEvalCliOptions {
  std::string data = std::string(GAUSSHAND_SOURCE_MODELS_DIR) + "/../../shared/data/gestures/dollar1";
  int repetitions = 20;
  std::string templates = "1,3";
  uint32_t seed = 1;
  std::string out;
  std::string plot;
  std::string plot_sample = "s02/medium/pigtail03.xml";
  bool quiet = false;
};

// Draws a candidate (raw, left) and, normalized, the candidate over its matched template.
Status PlotMatch(const std::string& path, const Stroke& raw, const Stroke& candidate,
                 const Stroke& matched, const std::string& caption) {
  const int w = 600, h = 320;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto draw = [&](const Stroke& s, cv::Rect box, cv::Scalar colour, double lo_x, double lo_y,
                  double scale) {
    for (size_t i = 0; i < s.size(); ++i) {
      const cv::Point p(box.x + static_cast<int>((s[i].x() - lo_x) * scale),
                        box.y + static_cast<int>((s[i].y() - lo_y) * scale));
      cv::circle(img, p, 2, colour, cv::FILLED, cv::LINE_AA);
      if (i == 0) cv::circle(img, p, 6, colour, 2, cv::LINE_AA);
    }
  };
  auto bounds = [](const Stroke& s, double* lo_x, double* lo_y, double* span) {
    Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& p : s) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    *lo_x = lo.x();
    *lo_y = lo.y();
    *span = std::max(1e-9, (hi - lo).maxCoeff());
  };
  double lx, ly, span;
  bounds(raw, &lx, &ly, &span);
  draw(raw, cv::Rect(20, 50, 250, 250), cv::Scalar(40, 40, 40), lx, ly, 250 / span);
  Stroke both = candidate;
  both.insert(both.end(), matched.begin(), matched.end());
  bounds(both, &lx, &ly, &span);
  draw(matched, cv::Rect(320, 50, 250, 250), cv::Scalar(0, 160, 0), lx, ly, 250 / span);
  draw(candidate, cv::Rect(320, 50, 250, 250), cv::Scalar(200, 60, 0), lx, ly, 250 / span);
  cv::putText(img, "raw stroke (pixels)", cv::Point(20, 30), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const size_t nl = caption.find('\n');
  cv::putText(img, caption.substr(0, nl), cv::Point(320, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (nl != std::string::npos)
    cv::putText(img, caption.substr(nl + 1), cv::Point(320, 40), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return WritePng(path, img);
}

Status RunDollarEval(const DollarEvalCliOptions& o) {
  DollarEvalOptions options;
  options.repetitions = o.repetitions;
  options.seed = o.seed;
  GH_RETURN_IF_ERROR(ParsePositiveInts("--templates", o.templates, &options.templates_per_gesture));
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  std::vector<DollarLogSample> samples;
  GH_RETURN_IF_ERROR(LoadDollarLogs(o.data, &samples));
  const DollarEvalReport report = EvaluateDollarUserDependent(samples, options);
  std::ostringstream t;
  t << "$1 unistroke recognizer (Wobbrock, Wilson, Li, UIST 2007), user-dependent: " << samples.size()
    << " logs from " << o.data << ", " << o.repetitions
    << " random draws per subject, speed and template count; one test per gesture per draw\n\n"
    << report.Table();
  if (!o.quiet) std::fputs(t.str().c_str(), stdout);
  if (!o.out.empty()) GH_RETURN_IF_ERROR(WriteFileAtomically(o.out, t.str()));
  if (!o.plot.empty()) {
    // One template per gesture (first repetition of each, same subject and speed as the
    // plotted sample), then the plotted sample recognized against them.
    const DollarLogSample* target = nullptr;
    for (const auto& x : samples)
      if (x.path.size() >= o.plot_sample.size() &&
          x.path.compare(x.path.size() - o.plot_sample.size(), o.plot_sample.size(), o.plot_sample) == 0)
        target = &x;
    if (!target) return Status::Error("--plot: sample " + o.plot_sample + " not found");
    DollarRecognizer recognizer;
    std::map<std::string, bool> have;
    for (const auto& x : samples) {
      if (x.subject != target->subject || x.speed != target->speed || &x == target || have[x.gesture])
        continue;
      have[x.gesture] = true;
      (void)recognizer.AddTemplate(x.gesture, x.points);
    }
    const DollarResult r = recognizer.Recognize(target->points);
    Stroke candidate = DollarNormalize(target->points, DollarOptions());
    const Stroke& matched = recognizer.templates()[r.template_index].points;
    // Show the candidate at the best angle against the match.
    double best_angle = 0, best = 1e18;
    for (double a = -0.785; a <= 0.785; a += 0.01) {
      const double d = DollarPathDistance(DollarRotateBy(candidate, a), matched);
      if (d < best) best = d, best_angle = a;
    }
    candidate = DollarRotateBy(candidate, best_angle);
    char caption[160];
    std::snprintf(caption, sizeof(caption),
                  "normalized candidate (blue), matched template (green)\n%s -> '%s', score %.3f",
                  target->gesture.c_str(), r.name.c_str(), r.score);
    GH_RETURN_IF_ERROR(PlotMatch(o.plot, target->points, candidate, matched, caption));
    if (!o.quiet) std::printf("wrote %s\n", o.plot.c_str());
  }
  return Status::Ok();
}

void AddDollarEvalFlags(CLI::App* sub, DollarEvalCliOptions* o) {
  sub->add_option("--data", o->data, "Folder of the $1 XML logs (sXX/speed/*.xml)")->capture_default_str();
  sub->add_option("--repetitions", o->repetitions, "Random draws per subject, speed and E")
      ->capture_default_str();
  sub->add_option("--templates", o->templates, "Comma-separated templates per gesture (E)")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  sub->add_option("--out", o->out, "Write the table (Markdown)");
  sub->add_option("--plot", o->plot, "Write a PNG of one stroke and its matched template");
  sub->add_option("--plot-sample", o->plot_sample, "Log file (path suffix) to plot")->capture_default_str();
}

}  // namespace

void AddDollarEvalCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddDollarEvalFlags, RunDollarEval);
}

}  // namespace gausshand::cli
