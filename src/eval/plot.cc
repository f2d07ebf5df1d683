#include "eval/plot.h"

#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/file_util.h"

namespace gausshand::eval_internal {

std::string FormatTick(double value) {
  char buffer[32];
  if (value == std::floor(value) && std::abs(value) < 1e9)
    std::snprintf(buffer, sizeof(buffer), "%.0f", value);
  else
    std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

Status WriteLinePlotPng(const std::string& path, const PlotAxes& axes, const std::vector<PlotCurve>& curves,
                        int width, int height) {
  if (width < 200 || height < 150 || width > 8192 || height > 8192)
    return Status::Error(path + ": plot size must be between 200x150 and 8192x8192");
  if (!(axes.x_max > 0 && axes.y_max > 0 && axes.x_step > 0))
    return Status::Error(path + ": the plot's axes are empty");
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = kPlotMarginX - 70, top = 40, bottom = 60;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  auto px = [&](double x) { return left + static_cast<int>(std::lround(x / axes.x_max * plot_w)); };
  auto py = [&](double y) { return top + static_cast<int>(std::lround((1.0 - y / axes.y_max) * plot_h)); };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  // BGR: blue, orange, green, red, purple, brown (cycled).
  const cv::Scalar palette[] = {{180, 90, 20}, {14, 127, 255}, {44, 160, 44},
                                {40, 39, 214}, {189, 103, 148}, {75, 86, 140}};

  for (double x = 0; x <= axes.x_max + 1e-9; x += axes.x_step) {
    cv::line(image, {px(x), top}, {px(x), top + plot_h}, grid, 1);
    cv::line(image, {px(x), top + plot_h}, {px(x), top + plot_h + 5}, black, 1);
    const std::string text = FormatTick(std::round(x * 10) / 10);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, font, 0.4, 1, &baseline);
    cv::putText(image, text, {px(x) - size.width / 2, top + plot_h + 20}, font, 0.4, black, 1, cv::LINE_AA);
  }
  for (int i = 0; i <= 10; ++i) {
    const double y = axes.y_max * i / 10.0;
    cv::line(image, {left, py(y)}, {left + plot_w, py(y)}, grid, 1);
    cv::line(image, {left - 5, py(y)}, {left, py(y)}, black, 1);
    char text[16];
    std::snprintf(text, sizeof(text), "%.1f", y);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, font, 0.4, 1, &baseline);
    cv::putText(image, text, {left - 9 - size.width, py(y) + size.height / 2}, font, 0.4, black, 1, cv::LINE_AA);
  }
  if (axes.diagonal) cv::line(image, {px(0), py(0)}, {px(axes.x_max), py(axes.y_max)}, cv::Scalar(170, 170, 170), 1);
  cv::rectangle(image, {left, top}, {left + plot_w, top + plot_h}, black, 1);

  // Axis labels and title.
  {
    int baseline = 0;
    const cv::Size size = cv::getTextSize(axes.x_label, font, 0.5, 1, &baseline);
    cv::putText(image, axes.x_label, {left + plot_w / 2 - size.width / 2, height - 15}, font, 0.5, black, 1,
                cv::LINE_AA);
    const cv::Size ys = cv::getTextSize(axes.y_label, font, 0.5, 1, &baseline);
    cv::Mat text_image(ys.height + baseline + 4, ys.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text_image, axes.y_label, {2, ys.height + 2}, font, 0.5, black, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(text_image, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x0 = 8, y0 = top + plot_h / 2 - rotated.rows / 2;
    if (y0 >= 0 && y0 + rotated.rows <= height && x0 + rotated.cols <= width)
      rotated.copyTo(image(cv::Rect(x0, y0, rotated.cols, rotated.rows)));
    const cv::Size ts = cv::getTextSize(axes.title, font, 0.55, 1, &baseline);
    cv::putText(image, axes.title, {width / 2 - ts.width / 2, 25}, font, 0.55, black, 1, cv::LINE_AA);
  }

  for (size_t r = 0; r < curves.size(); ++r) {
    const cv::Scalar colour = palette[r % (sizeof(palette) / sizeof(palette[0]))];
    std::vector<cv::Point> points;
    for (const Eigen::Vector2d& p : curves[r].points) points.push_back({px(p.x()), py(p.y())});
    cv::polylines(image, points, false, colour, 2, cv::LINE_AA);
    for (const Eigen::Vector2d& m : curves[r].markers)
      cv::circle(image, {px(m.x()), py(m.y())}, 3, colour, cv::FILLED, cv::LINE_AA);
  }

  // Legend, bottom right inside the plot.
  if (curves.empty()) {
    std::vector<uchar> buffer;
    if (!cv::imencode(".png", image, buffer)) return Status::Error(path + ": PNG encoding failed");
    return WriteFileAtomically(path, std::string(buffer.begin(), buffer.end()));
  }
  int baseline = 0, text_w = 0, text_h = 0;
  for (const PlotCurve& curve : curves) {
    const cv::Size ls = cv::getTextSize(curve.legend, font, 0.45, 1, &baseline);
    text_w = std::max(text_w, ls.width);
    text_h = std::max(text_h, ls.height);
  }
  const int row_h = text_h + 10;
  const int box_w = std::min(plot_w - 20, text_w + 45), box_h = row_h * static_cast<int>(curves.size()) + 6;
  const cv::Point box0(left + plot_w - box_w - 10, top + plot_h - box_h - 10);
  cv::rectangle(image, box0, box0 + cv::Point(box_w, box_h), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, box0, box0 + cv::Point(box_w, box_h), black, 1);
  for (size_t r = 0; r < curves.size(); ++r) {
    const cv::Scalar colour = palette[r % (sizeof(palette) / sizeof(palette[0]))];
    const int ly = box0.y + 3 + row_h * static_cast<int>(r) + row_h / 2;
    cv::line(image, {box0.x + 8, ly}, {box0.x + 33, ly}, colour, 2, cv::LINE_AA);
    cv::circle(image, {box0.x + 20, ly}, 3, colour, cv::FILLED, cv::LINE_AA);
    cv::putText(image, curves[r].legend, {box0.x + 40, ly + text_h / 2}, font, 0.45, black, 1, cv::LINE_AA);
  }

  std::vector<uchar> buffer;
  if (!cv::imencode(".png", image, buffer)) return Status::Error(path + ": PNG encoding failed");
  return WriteFileAtomically(path, std::string(buffer.begin(), buffer.end()));
}

}  // namespace gausshand::eval_internal
