// gausshand wrap-depth INPUT --out SEQ --unit-m U --fx F --cx X --cy Y --width W --height H:
// turns a folder of 16-bit depth PNGs (a recording in any depth unit) into a sequence
// folder (io/sequence.h WrapDepthFolder). Defaults: the Intel RealSense SR305 frames in
// ../shared/data/depth/ (640x480, 0.125 mm, fx = fy = 476.007, principal point
// (313.683, 242.755)).
#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/io/sequence.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "wrap-depth",
    "Wrap a folder of 16-bit depth PNGs (any depth unit) as a sequence folder; "
    "defaults describe the Intel RealSense SR305",
    "Print only errors"};

struct WrapCliOptions {
  std::string input;
  std::string out;
  WrapDepthOptions wrap;
  double fy = 0.0;  // 0: same as fx
  bool quiet = false;

  WrapCliOptions() {
    wrap.camera.width = 640;
    wrap.camera.height = 480;
    wrap.camera.fx = 476.007;
    wrap.camera.cx = 313.683;
    wrap.camera.cy = 242.755;
    wrap.camera.depth_unit_m = 0.000125;
  }
};

Status RunWrapDepth(const WrapCliOptions& o) {
  WrapDepthOptions wrap = o.wrap;
  wrap.camera.fy = o.fy > 0 ? o.fy : wrap.camera.fx;
  int frames = 0;
  GH_RETURN_IF_ERROR(WrapDepthFolder(o.input, wrap, o.out, &frames));
  if (!o.quiet)
    std::printf("wrote %s: %d frames, %dx%d, depth_unit_m %g, fx %g fy %g cx %g cy %g\n", o.out.c_str(),
                frames, wrap.camera.width, wrap.camera.height, wrap.camera.depth_unit_m,
                wrap.camera.fx, wrap.camera.fy, wrap.camera.cx, wrap.camera.cy);
  return Status::Ok();
}

void AddWrapDepthFlags(CLI::App* sub, WrapCliOptions* opts) {
  sub->add_option("input", opts->input, "Folder of depth PNGs, taken in natural order (2.png < 10.png)")
      ->required();
  sub->add_option("--out", opts->out, "Sequence folder to write")->required();
  sub->add_option("--unit-m", opts->wrap.camera.depth_unit_m, "Metres per depth unit")->capture_default_str();
  sub->add_option("--width", opts->wrap.camera.width, "Image width (px)")->capture_default_str();
  sub->add_option("--height", opts->wrap.camera.height, "Image height (px)")->capture_default_str();
  sub->add_option("--fx", opts->wrap.camera.fx, "Focal length x (px)")->capture_default_str();
  sub->add_option("--fy", opts->fy, "Focal length y (px; default: fx)");
  sub->add_option("--cx", opts->wrap.camera.cx, "Principal point x (px)")->capture_default_str();
  sub->add_option("--cy", opts->wrap.camera.cy, "Principal point y (px)")->capture_default_str();
  sub->add_option("--fps", opts->wrap.fps, "Frame rate")->capture_default_str();
  sub->add_option("--handedness", opts->wrap.handedness, "right, left or unknown")->capture_default_str();
  sub->add_flag("--symlink", opts->wrap.symlink, "Link the frames instead of copying them");
}

}  // namespace

void AddWrapDepthCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddWrapDepthFlags, RunWrapDepth);
}

}  // namespace gausshand::cli
