// gausshand synth --out SEQ --motion NAME --frames N --seed S [...]: renders a synthetic
// sequence (skinned WebXR hand mesh, z-buffer rasterizer, sensor noise) with ground truth.
// See docs/synth.md.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/rotation.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/png.h"
#include "gausshand/synth/synthesizer.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {"synth", "Render a synthetic depth sequence with ground truth",
                              "No progress bar or summary"};

struct SynthCliOptions {
  std::string out;
  std::string motion = "random";
  int frames = 100;
  uint64_t seed = 0;
  int width = 320, height = 240;
  double fx = 0, fy = 0, cx = -1, cy = -1;  // 0 / -1: Dexter 1 intrinsics scaled to the size
  double depth_unit_m = 0.0001;
  std::string camera_pose;  // "X,Y,Z,RX,RY,RZ": world_from_camera of the depth camera
  std::string noise = "none";
  double hand_scale = 1.0;
  std::string finger_scale = "1,1,1,1,1";
  std::string hand = "right";
  std::string forearm = "on";
  std::string clutter = "none";
  bool no_hand = false;
  int cameras = 0;
  double skin_tone = -1.0;  // negative: the seed's light tone
  std::string lighting = "fixed";
  double color_noise = 0.0, color_blur = 0.0;
  std::string color_background = "plain";
  double fps = 30.0;
  std::string gesture_hold = "1,2";
  bool no_labels = false;
  std::string mesh;
  std::string mesh_size = "default";
  std::string pose_bank;
  std::string preview;
  int preview_every = 30;
  double preview_near_m = 0.25, preview_far_m = 0.85;
  std::string preview_real;
  double preview_real_unit_m = 0.000125;
  bool quiet = false;
};

Status ParseFingerScales(const std::string& text, std::array<double, kNumFingers>* out) {
  std::vector<double> v;
  GH_RETURN_IF_ERROR(ParseNumberList("--finger-scale", text, &v));
  if (v.size() != kNumFingers)
    return Status::Error("--finger-scale: need 5 comma-separated factors (thumb,index,middle,ring,little)");
  std::copy(v.begin(), v.end(), out->begin());
  return Status::Ok();
}

// "X,Y,Z,RX,RY,RZ" (metres, rotation vector in radians) -> world_from_camera.
Status ParseCameraPose(const std::string& text, Eigen::Isometry3d* world_from_camera) {
  std::vector<double> v;
  GH_RETURN_IF_ERROR(ParseNumberList("--camera-pose", text, &v));
  if (v.size() != 6) return Status::Error("--camera-pose: need X,Y,Z,RX,RY,RZ (metres, rotation vector in radians)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  T.linear() = ExpSO3(Eigen::Vector3d(v[3], v[4], v[5]));
  *world_from_camera = T;
  return Status::Ok();
}

Status MakeOptions(const SynthCliOptions& o, SynthOptions* s) {
  s->out_folder = o.out;
  s->motion = o.motion;
  s->frames = o.frames;
  s->seed = o.seed;
  Camera& c = s->depth_camera;
  c.width = o.width;
  c.height = o.height;
  c.fx = o.fx > 0 ? o.fx : 224.502 * o.width / 320.0;
  c.fy = o.fy > 0 ? o.fy : 230.494 * o.height / 240.0;
  c.cx = o.cx >= 0 ? o.cx : o.width / 2.0;
  c.cy = o.cy >= 0 ? o.cy : o.height / 2.0;
  c.depth_unit_m = o.depth_unit_m;
  if (!o.camera_pose.empty()) GH_RETURN_IF_ERROR(ParseCameraPose(o.camera_pose, &c.world_from_camera));
  GH_RETURN_IF_ERROR(ParseNoiseModel(o.noise, &s->noise.model).WithContext("--noise"));
  s->scene.hand_scale = o.hand_scale;
  GH_RETURN_IF_ERROR(ParseFingerScales(o.finger_scale, &s->scene.finger_scales));
  if (o.hand != "right" && o.hand != "left") return Status::Error("--hand: must be left or right");
  s->scene.handedness = o.hand == "left" ? Handedness::kLeft : Handedness::kRight;
  if (o.forearm != "on" && o.forearm != "off") return Status::Error("--forearm: must be on or off");
  s->scene.forearm = o.forearm == "on";
  GH_RETURN_IF_ERROR(ParseClutter(o.clutter, &s->scene.clutter).WithContext("--clutter"));
  s->scene.draw_hand = !o.no_hand;
  if (o.no_hand) s->scene.forearm = false;
  s->color_cameras = o.cameras;
  if (!(o.skin_tone <= 1.0) || (o.skin_tone < 0.0 && o.skin_tone != -1.0))
    return Status::Error("--skin-tone: must be in [0, 1] (0 light .. 1 dark)");
  s->scene.skin_tone = o.skin_tone;
  if (o.lighting != "fixed" && o.lighting != "changing") return Status::Error("--lighting: must be fixed or changing");
  s->lighting.changing = o.lighting == "changing";
  if (o.color_background != "plain" && o.color_background != "clutter")
    return Status::Error("--color-background: must be plain or clutter");
  s->scene.color_backdrop = o.color_background == "clutter";
  s->color_noise.sigma = o.color_noise;
  s->color_noise.blur_sigma_px = o.color_blur;
  s->fps = o.fps;
  {
    const size_t comma = o.gesture_hold.find(',');
    try {
      if (comma == std::string::npos) throw std::invalid_argument(o.gesture_hold);
      s->gesture_hold_min_s = std::stod(o.gesture_hold.substr(0, comma));
      s->gesture_hold_max_s = std::stod(o.gesture_hold.substr(comma + 1));
    } catch (const std::exception&) {
      return Status::Error("--gesture-hold: need MIN,MAX seconds, got '" + o.gesture_hold + "'");
    }
  }
  s->write_labels = !o.no_labels;
  s->mesh_path = o.mesh.empty() ? DefaultHandMeshPath(ModelsDir(), Handedness::kRight) : o.mesh;
  s->mesh_native_size = o.mesh_size == "file";
  s->pose_bank_dir = o.pose_bank.empty()
                         ? (std::filesystem::path(ModelsDir()) / ".." / ".." / "shared" / "data" / "poses" /
                            "intel-animbank")
                               .lexically_normal()
                               .string()
                         : o.pose_bank;
  std::string error;
  if (!s->IsValid(&error)) return Status::Error(error);
  return Status::Ok();
}

// depth | labels | depth with ground-truth joints | colour views.
ColorImage PreviewTile(const SynthFrame& f, const ColorImage* real, double near_m, double far_m) {
  std::vector<ColorImage> tiles;
  if (real) tiles.push_back(*real);
  ColorImage depth = ColorizeDepth(*f.depth, near_m, far_m);
  tiles.push_back(depth);
  tiles.push_back(ColorizeLabels(*f.labels));
  ColorImage joints = depth;
  for (Rgb& p : joints.data) p = {static_cast<uint8_t>(p.r / 3), static_cast<uint8_t>(p.g / 3), static_cast<uint8_t>(p.b / 3)};
  if (f.joints) DrawJoints(*f.depth_camera, *f.joints, &joints);
  tiles.push_back(joints);
  for (size_t c = 0; c < f.colors->size(); ++c) {
    ColorImage view = (*f.colors)[c];
    DrawLabel((*f.color_cameras)[c].name, 4, 14, &view);
    tiles.push_back(view);
  }
  ColorImage out = TileHorizontally(tiles);
  std::string caption = "frame " + std::to_string(f.index);
  if (f.sample->gesture) caption += "  gesture: " + (f.sample->gesture->empty() ? std::string("null") : *f.sample->gesture);
  DrawLabel(caption, 4 + (real ? real->width : 0), 14, &out);
  return out;
}

Status RunSynth(const SynthCliOptions& o) {
  SynthOptions options;
  GH_RETURN_IF_ERROR(MakeOptions(o, &options));
  ColorImage real_tile;
  bool have_real = false;
  if (!o.preview.empty()) {
    if (!(o.preview_far_m > o.preview_near_m))
      return Status::Error("--preview-far must be larger than --preview-near");
    GH_RETURN_IF_ERROR(CreateDirectories(o.preview));
    if (!o.preview_real.empty()) {
      DepthImage real;
      GH_RETURN_IF_ERROR(ReadDepthPng(o.preview_real, o.preview_real_unit_m, &real));
      // Nearest-neighbour resample to the synthetic size, then colourise the same way.
      DepthImage resized(options.depth_camera.width, options.depth_camera.height);
      for (int y = 0; y < resized.height; ++y)
        for (int x = 0; x < resized.width; ++x)
          resized.at(x, y) = real.at(x * real.width / resized.width, y * real.height / resized.height);
      real_tile = ColorizeDepth(resized, o.preview_near_m, o.preview_far_m);
      DrawLabel("real " + std::filesystem::path(o.preview_real).filename().string(), 4, resized.height - 6, &real_tile);
      have_real = true;
    }
  }
  Progress progress("synth", o.frames, o.quiet);
  Status preview_status;
  auto on_frame = [&](const SynthFrame& f) {
    progress.Update(f.index + 1);
    if (o.preview.empty() || o.preview_every <= 0 || f.index % o.preview_every != 0) return;
    const ColorImage tile =
        PreviewTile(f, have_real ? &real_tile : nullptr, o.preview_near_m, o.preview_far_m);
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", f.index);
    const Status w = WriteColorPng((std::filesystem::path(o.preview) / name).string(), tile);
    if (!w.ok() && preview_status.ok()) preview_status = w;
  };
  SynthSummary summary;
  GH_RETURN_IF_ERROR(SynthesizeSequence(options, on_frame, &summary));
  GH_RETURN_IF_ERROR(preview_status);
  if (!o.quiet) {
    std::printf("wrote %s: %d frames (%s, %s noise, %s hand), %.1f s total, render %.2f ms/frame, "
                "%.0f hand pixels/frame\n",
                o.out.c_str(), summary.frames, o.motion.c_str(), o.noise.c_str(), o.hand.c_str(),
                summary.seconds, 1000.0 * summary.render_seconds / summary.frames, summary.mean_hand_pixels);
    if (!summary.pose_source.empty()) std::printf("poses from %s\n", summary.pose_source.c_str());
  }
  return Status::Ok();
}

void AddSynthFlags(CLI::App* sub, SynthCliOptions* o) {
  sub->add_option("--out", o->out, "Output sequence folder")->required();
  std::string motions;
  for (const auto& m : MotionNames()) motions += (motions.empty() ? "" : ", ") + m;
  sub->add_option("--motion", o->motion, "Motion: " + motions)->capture_default_str();
  sub->add_option("--frames", o->frames, "Number of frames")->capture_default_str();
  sub->add_option("--seed", o->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  sub->add_option("--width", o->width, "Depth image width")->capture_default_str();
  sub->add_option("--height", o->height, "Depth image height")->capture_default_str();
  sub->add_option("--fx", o->fx, "Focal length x (px); default Dexter 1's 224.502 scaled to the width");
  sub->add_option("--fy", o->fy, "Focal length y (px); default 230.494 scaled to the height");
  sub->add_option("--cx", o->cx, "Principal point x (px); default width / 2");
  sub->add_option("--cy", o->cy, "Principal point y (px); default height / 2");
  sub->add_option("--depth-unit", o->depth_unit_m, "Metres per depth PNG unit")->capture_default_str();
  sub->add_option("--camera-pose", o->camera_pose,
                  "Depth camera's pose in the world X,Y,Z,RX,RY,RZ (metres, rotation vector in radians); the "
                  "scene moves with it, ground truth is in the world frame (default: identity)");
  sub->add_option("--noise", o->noise, "Sensor noise: none, kinect1, tof")->capture_default_str();
  sub->add_option("--hand-scale", o->hand_scale, "Uniform hand scale")->capture_default_str();
  sub->add_option("--finger-scale", o->finger_scale, "Phalanx length factors thumb,index,middle,ring,little")
      ->capture_default_str();
  sub->add_option("--hand", o->hand, "left or right")->capture_default_str();
  sub->add_option("--forearm", o->forearm, "on or off")->capture_default_str();
  sub->add_option("--clutter", o->clutter,
                  "none, all (wall, table, object), or a comma list of wall, table, object, near-box, cup, head")
      ->capture_default_str();
  sub->add_flag("--no-hand", o->no_hand,
                "Clutter only: no hand or forearm drawn; groundtruth.jsonl has \"hands\": [] on every frame");
  sub->add_option("--cameras", o->cameras, "Colour cameras on a ring around the hand")->capture_default_str();
  sub->add_option("--skin-tone", o->skin_tone, "Colour views: skin tone 0 (light) .. 1 (dark); default the seed's light tone");
  sub->add_option("--lighting", o->lighting, "Colour views: fixed, or changing (intensity, colour temperature, direction)")
      ->capture_default_str();
  sub->add_option("--color-noise", o->color_noise, "Colour views: Gaussian noise sigma, 8-bit levels")->capture_default_str();
  sub->add_option("--color-blur", o->color_blur, "Colour views: Gaussian blur sigma, pixels")->capture_default_str();
  sub->add_option("--color-background", o->color_background,
                  "Colour views: plain (smooth texture) or clutter (wood, orange, face-coloured and other patches)")
      ->capture_default_str();
  sub->add_option("--fps", o->fps, "Frames per second of the motion and sequence.json")->capture_default_str();
  sub->add_option("--gesture-hold", o->gesture_hold, "gestures: hold duration range MIN,MAX seconds")
      ->capture_default_str();
  sub->add_flag("--no-labels", o->no_labels, "Do not write labels/");
  sub->add_option("--mesh", o->mesh,
                  "Skinned hand mesh (.glb, a WebXR or Leap Motion rig; a left hand is mirrored); "
                  "default the shipped WebXR hand");
  sub->add_option("--mesh-size", o->mesh_size,
                  "default: scale the mesh to the default hand's length (0.19 m), so --hand-scale "
                  "is relative to it; file: the mesh's own size")
      ->check(CLI::IsMember({"default", "file"}));
  sub->add_option("--pose-bank", o->pose_bank, "Folder with animbank.pose and model_hand.json (motion poses)");
  sub->add_option("--preview", o->preview, "Write preview PNGs (depth, labels, joints, colour) to this folder");
  sub->add_option("--preview-every", o->preview_every, "Preview every k-th frame")->capture_default_str();
  sub->add_option("--preview-near", o->preview_near_m, "Depth colour map: nearest depth (m)")->capture_default_str();
  sub->add_option("--preview-far", o->preview_far_m, "Depth colour map: farthest depth (m)")->capture_default_str();
  sub->add_option("--preview-real", o->preview_real, "A real 16-bit depth PNG shown beside the previews");
  sub->add_option("--preview-real-unit", o->preview_real_unit_m, "Metres per unit of --preview-real")
      ->capture_default_str();
}

}  // namespace

void AddSynthCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddSynthFlags, RunSynth);
}

}  // namespace gausshand::cli
