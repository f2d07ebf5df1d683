// gausshand classify INPUT... --out PNG [--forest FILE] [--frame I] [--with-truth]
//   [--depth-unit U --fx F --fy F --cx C --cy C] [--downsample N] [--columns N]
//
// Runs the hand-part forest and the fingertip detection on depth frames and writes a
// picture: per input, the part map (parts coloured, shaded by depth) with the detected
// fingertips (circles in the finger's colour) and palm (cross); with --with-truth and a
// labelled sequence also the ground-truth labels beside it. INPUT is a sequence folder
// (frame --frame) or a 16-bit depth PNG, whose intrinsics are given by the flags.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "commands.h"
#include "overlay.h"
#include "gausshand/core/parts.h"
#include "gausshand/detection/fingertips.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/image/resample.h"
#include "gausshand/io/png.h"
#include "gausshand/io/sequence.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {"classify",
                              "Hand-part map and fingertips of depth frames, as a picture",
                              "No output except errors"};

struct ClassifyArgs {
  std::vector<std::string> inputs;
  std::string out;
  std::string forest;
  int frame = 0;
  bool with_truth = false;
  double depth_unit_m = 0.001;
  double fx = 0, fy = 0, cx = -1, cy = -1;
  int downsample = 1;
  int columns = 4;
  bool quiet = false;
  // Inputs given, --out, --downsample and --columns in range; error names the flag.
  bool IsValid(std::string* error) const;
};

bool ClassifyArgs::IsValid(std::string* error) const {
  if (inputs.empty()) *error = "no input given";
  else if (out.empty()) *error = "--out PNG is required";
  else if (downsample < 1 || downsample > 8) *error = "--downsample must be in 1..8";
  else if (columns < 1) *error = "--columns must be >= 1";
  else return true;
  return false;
}

// BGR colours of the 13 parts (background, forearm, palm, then base/tip per finger with
// the tip a lighter shade of the finger's colour).
const std::array<cv::Vec3b, kNumParts> kPalette = {{{60, 60, 60},    {140, 110, 90},  {200, 200, 200},
                                                    {0, 0, 200},     {120, 120, 255}, {0, 160, 0},
                                                    {120, 255, 120}, {200, 0, 0},     {255, 160, 100},
                                                    {0, 170, 200},   {120, 240, 255}, {170, 0, 170},
                                                    {255, 130, 255}}};

// The part map (parts coloured, shaded over 0.2 m from the region's nearest depth) with the
// detections (fingertips: circles in the finger's tip colour; palm: a cross) and a caption.
cv::Mat RenderLabels(const DepthImage& depth, const LabelImage& labels, const Image<uint8_t>& labelled,
                     double near_m, const HandDetections* det, const std::string& caption) {
  OverlayPicture picture;
  picture.depth = &depth;
  picture.labels = &labels;
  picture.labelled = &labelled;
  picture.part_colours = &kPalette;
  picture.near_m = near_m;
  picture.band_m = 0.2;
  picture.caption = caption;
  if (det) {
    OverlayLayer& detections = picture.layers.emplace_back();
    detections.kind = OverlayLayer::Kind::kDetections;
    detections.detections = *det;
    for (int f = 0; f < kNumFingers; ++f) {
      const cv::Vec3b c = kPalette[TipPart(f)];
      detections.finger_colours[f] = cv::Scalar(c[0], c[1], c[2]);
    }
    detections.radius = 6;
    detections.outlined = true;
    detections.antialiased = false;
  }
  OverlayOptions options;
  options.caption_origin = cv::Point(4, 14);
  options.caption_font_scale = 0.4;
  options.caption_outlined = true;
  options.caption_antialiased = false;
  return DrawOverlay(picture, options);
}

Status LoadInput(const ClassifyArgs& a, const std::string& input, DepthImage* depth, Camera* camera,
                 LabelImage* labels, std::string* name) {
  std::error_code ec;
  *name = std::filesystem::path(input).filename().string();
  if (std::filesystem::is_directory(input, ec)) {
    SequenceReader r;
    GH_RETURN_IF_ERROR(r.Open(input));
    if (a.frame < 0 || a.frame >= r.frame_count())
      return Status::Error(input + ": --frame " + std::to_string(a.frame) + " out of range");
    GH_RETURN_IF_ERROR(r.ReadDepth(a.frame, depth));
    *camera = r.info().depth_camera();
    if (r.HasLabels()) GH_RETURN_IF_ERROR(r.ReadLabels(a.frame, labels));
    *name += " #" + std::to_string(a.frame);
  } else {
    if (!(a.fx > 0)) return Status::Error(input + ": a depth PNG needs --fx (and --fy, --cx, --cy, --depth-unit)");
    GH_RETURN_IF_ERROR(ReadDepthPng(input, a.depth_unit_m, depth));
    camera->width = depth->width;
    camera->height = depth->height;
    camera->fx = a.fx;
    camera->fy = a.fy > 0 ? a.fy : a.fx;
    camera->cx = a.cx >= 0 ? a.cx : depth->width / 2.0;
    camera->cy = a.cy >= 0 ? a.cy : depth->height / 2.0;
    camera->depth_unit_m = a.depth_unit_m;
  }
  if (a.downsample > 1) {
    DepthImage small;
    Camera small_camera;
    GH_RETURN_IF_ERROR(DownsampleDepth(*depth, *camera, a.downsample, DownsampleOptions(), &small, &small_camera)
                           .WithContext(input));
    *depth = std::move(small);
    *camera = small_camera;
    labels->data.clear();
    labels->width = labels->height = 0;
  }
  return Status::Ok();
}

Status RunClassify(const ClassifyArgs& a) {
  std::string error;
  if (!a.IsValid(&error)) return Status::Error(error);
  RandomForest forest;
  GH_RETURN_IF_ERROR(RandomForest::Load(PathOrShipped(a.forest, "forest.bin"), &forest));

  std::vector<cv::Mat> cells;
  for (const std::string& input : a.inputs) {
    DepthImage depth;
    Camera camera;
    LabelImage labels;
    std::string name;
    GH_RETURN_IF_ERROR(LoadInput(a, input, &depth, &camera, &labels, &name));
    HandRegion region;
    const auto t0 = std::chrono::steady_clock::now();
    GH_RETURN_IF_ERROR(FindHandRegion(depth, camera, HandRegionOptions(), &region).WithContext(input));
    PartMap map;
    GH_RETURN_IF_ERROR(forest.Classify(depth, camera, region, ClassifyOptions(), &map).WithContext(input));
    const auto t1 = std::chrono::steady_clock::now();
    HandDetections det;
    GH_RETURN_IF_ERROR(DetectHandParts(depth, camera, map, FingertipDetectionOptions(), &det).WithContext(input));
    const auto t2 = std::chrono::steady_clock::now();
    if (!a.quiet) {
      std::array<int, kNumParts> count{};
      for (size_t i = 0; i < map.labels.data.size(); ++i)
        if (map.classified.data[i]) ++count[map.labels.data[i]];
      std::printf("%s: %dx%d, %d region pixels, classify %.2f ms, detect %.2f ms, %d fingertips, palm %s\n",
                  input.c_str(), depth.width, depth.height, region.num_pixels,
                  std::chrono::duration<double, std::milli>(t1 - t0).count(),
                  std::chrono::duration<double, std::milli>(t2 - t1).count(), det.NumFingertips(),
                  det.palm.found ? "found" : "not found");
      std::printf("  parts:");
      for (int p = 0; p < kNumParts; ++p)
        if (count[p]) std::printf(" %s %.0f%%", PartNames()[p].c_str(), 100.0 * count[p] / std::max(1, region.num_pixels));
      std::printf("\n");
    }
    if (a.with_truth && !labels.empty())
      cells.push_back(RenderLabels(depth, labels, region.mask, region.nearest_depth_m, nullptr, name + " truth"));
    cells.push_back(RenderLabels(depth, map.labels, map.classified, region.nearest_depth_m, &det, name + " forest"));
  }
  // Grid of cells, each resized to the first cell's size.
  const cv::Size size = cells.front().size();
  const int cols = std::min<int>(a.columns, static_cast<int>(cells.size()));
  const int rows = (static_cast<int>(cells.size()) + cols - 1) / cols;
  cv::Mat grid(rows * size.height, cols * size.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (size_t i = 0; i < cells.size(); ++i) {
    cv::Mat c = cells[i];
    if (c.size() != size) cv::resize(c, c, size, 0, 0, cv::INTER_NEAREST);
    c.copyTo(grid(cv::Rect(static_cast<int>(i % cols) * size.width, static_cast<int>(i / cols) * size.height,
                           size.width, size.height)));
  }
  GH_RETURN_IF_ERROR(WritePng(a.out, grid));
  if (!a.quiet) std::printf("wrote %s\n", a.out.c_str());
  return Status::Ok();
}

void AddClassifyFlags(CLI::App* sub, ClassifyArgs* args) {
  sub->add_option("inputs", args->inputs, "Sequence folders or 16-bit depth PNGs")->required();
  sub->add_option("--out", args->out, "PNG to write")->required();
  sub->add_option("--forest", args->forest, "Forest file (default: models/forest.bin)");
  sub->add_option("--frame", args->frame, "Frame of a sequence input")->capture_default_str();
  sub->add_flag("--with-truth", args->with_truth, "Also draw the ground-truth labels of labelled sequences");
  sub->add_option("--depth-unit", args->depth_unit_m, "Metres per depth unit of PNG inputs")->capture_default_str();
  sub->add_option("--fx", args->fx, "Focal length (pixels) of PNG inputs");
  sub->add_option("--fy", args->fy, "Focal length y (default fx)");
  sub->add_option("--cx", args->cx, "Principal point x (default width/2)");
  sub->add_option("--cy", args->cy, "Principal point y (default height/2)");
  sub->add_option("--downsample", args->downsample, "Average NxN blocks first (e.g. 2: 640x480 -> 320x240)")
      ->capture_default_str();
  sub->add_option("--columns", args->columns, "Cells per row of the picture")->capture_default_str();
}

}  // namespace

void AddClassifyCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddClassifyFlags, RunClassify);
}

}  // namespace gausshand::cli
