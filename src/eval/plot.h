// Line plots as PNG (internal to eval): axes with a grid and ticks, axis labels, a title,
// curves with optional markers and a legend box in the bottom right corner, drawn with
// OpenCV. The one plotting routine of the project: the error curves of evaluation.h and
// the ROC curves of roc.h use it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"

namespace gausshand::eval_internal {

// The plot area's horizontal margins together (pixels): the plot is width - kPlotMarginX
// pixels wide, one column per pixel.
constexpr int kPlotMarginX = 90;

struct PlotCurve {
  std::vector<Eigen::Vector2d> points;   // data units, drawn as a polyline
  std::vector<Eigen::Vector2d> markers;  // filled circles
  std::string legend;
};

struct PlotAxes {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_max = 1.0;   // x from 0 to x_max
  double x_step = 0.1;  // grid and ticks
  double y_max = 1.0;   // y from 0 to y_max, ticks every tenth
  bool diagonal = false;  // a grey y = x line (chance, for ROC curves)
};

// Writes the plot atomically; error when the size is outside 200x150..8192x8192 or the
// axes are empty.
Status WriteLinePlotPng(const std::string& path, const PlotAxes& axes, const std::vector<PlotCurve>& curves,
                        int width, int height);

// "10" for 10, "0.5" for 0.5 (a tick label or a JSON key).
std::string FormatTick(double value);

}  // namespace gausshand::eval_internal
