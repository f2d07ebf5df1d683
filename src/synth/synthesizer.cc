#include "gausshand/synth/synthesizer.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/parts.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/sequence.h"
#include "gausshand/skeleton/frames.h"
#include "gausshand/synth/two_hands.h"

namespace gausshand {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

constexpr uint8_t kPalette[kNumParts][3] = {
    {0, 0, 0},       {120, 120, 120}, {230, 200, 60},  {220, 60, 60},  {255, 150, 150},
    {60, 180, 60},   {150, 240, 150}, {60, 90, 220},   {150, 180, 255}, {200, 80, 200},
    {240, 170, 240}, {40, 190, 200},  {160, 240, 240}};

// The scene is posed in front of the depth camera, where the motions are defined, and moved
// with the camera into the world: a camera pose moves the whole rig (hand, forearm,
// clutter), so the depth images are those of the identity camera up to float rounding.
void MoveSceneToWorld(const Eigen::Isometry3d& world_from_camera, PosedScene* posed) {
  const Eigen::Isometry3f T = world_from_camera.cast<float>();
  for (Eigen::Vector3f& v : posed->vertices) v = T * v;
  for (Eigen::Vector3f& n : posed->normals) n = T.linear() * n;
  posed->world_from_scene = T;
  posed->joints = HandJointsToWorld(world_from_camera, posed->joints);
}

// --hands 2, one colour view: where the left hand is nearer than what `right` drew (or
// `right` drew nothing but background), its colour replaces the right scene's.
void MergeLeftHandColor(const HandScene& left, const PosedScene& left_posed, const HandScene& right,
                        const PosedScene& right_posed, const Camera& camera, const ColorLighting& lighting,
                        ColorImage* image) {
  RenderBuffers l, r;
  left.Render(camera, left_posed, nullptr, &l);
  right.Render(camera, right_posed, nullptr, &r);
  ColorImage left_image;
  left.RenderColor(camera, left_posed, lighting, &left_image);
  for (size_t p = 0; p < image->data.size(); ++p) {
    const float zl = l.raster.depth.data[p], zr = r.raster.depth.data[p];
    if (zl > 0.0f && (zr <= 0.0f || zl < zr)) image->data[p] = left_image.data[p];
  }
}

}  // namespace

bool SynthOptions::IsValid(std::string* error) const {
  if (out_folder.empty()) return Invalid(error, "out_folder: no output folder");
  if (mesh_path.empty()) return Invalid(error, "mesh_path: no hand mesh path");
  if (frames < 1 || frames > 10000000) return Invalid(error, "frames must be in 1..10000000");
  if (!(fps > 0.0 && fps <= 1000.0)) return Invalid(error, "fps must be in (0, 1000]");
  if (color_cameras < 0 || color_cameras > 16)
    return Invalid(error, "color_cameras must be in 0..16");
  if (hands != 1 && hands != 2) return Invalid(error, "hands must be 1 or 2");
  if (!(left_hand_scale == 0.0 || (left_hand_scale >= 0.5 && left_hand_scale <= 2.0)))
    return Invalid(error, "left_hand_scale must be 0 (the first hand's) or in [0.5, 2]");
  if (draw_hands != "both" && draw_hands != "right" && draw_hands != "left")
    return Invalid(error, "draw_hands must be both, right or left");
  if (!(two_hand_phase_s > 0.1 && two_hand_phase_s < 60.0)) return Invalid(error, "two_hand_phase_s must be in (0.1, 60) s");
  std::string e;
  if (!depth_camera.IsValid(&e)) return Invalid(error, "depth camera: " + e);
  if (!noise.IsValid(&e)) return Invalid(error, "noise: " + e);
  if (!scene.IsValid(&e)) return Invalid(error, "scene: " + e);
  if (!lighting.IsValid(&e)) return Invalid(error, e);
  if (!color_noise.IsValid(&e)) return Invalid(error, e);
  MotionOptions m;
  m.motion = motion;
  m.fps = fps;
  m.gesture_hold_min_s = gesture_hold_min_s;
  m.gesture_hold_max_s = gesture_hold_max_s;
  if (!m.IsValid(&e)) return Invalid(error, e);
  return true;
}

std::vector<Camera> ColorCameraRing(const Camera& like, int count, const Eigen::Vector3d& centre,
                                    double radius_m) {
  std::vector<Camera> cameras;
  for (int i = 0; i < count; ++i) {
    const double azimuth =
        (count == 1 ? 40.0 : -75.0 + 150.0 * i / (count - 1)) * M_PI / 180.0;
    const double elevation = (i % 2 == 0 ? 15.0 : -10.0) * M_PI / 180.0;
    const Eigen::Vector3d position =
        centre + radius_m * Eigen::Vector3d(std::sin(azimuth) * std::cos(elevation), -std::sin(elevation),
                                            -std::cos(azimuth) * std::cos(elevation));
    const Eigen::Vector3d z = (centre - position).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Camera c = like;
    c.name = "cam" + std::to_string(i + 1);
    c.kind = CameraKind::kColor;
    c.world_from_camera = Eigen::Isometry3d::Identity();
    c.world_from_camera.linear() << x, y, z;
    c.world_from_camera.translation() = position;
    cameras.push_back(c);
  }
  return cameras;
}

Status SynthesizeSequence(const SynthOptions& options,
                          const std::function<void(const SynthFrame&)>& on_frame,
                          SynthSummary* summary) {
  GH_CHECK(summary != nullptr, "summary output is null");
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("synth options: " + error);
  HandMesh mesh;
  GH_RETURN_IF_ERROR(LoadHandMesh(options.mesh_path, &mesh));
  if (mesh.handedness == Handedness::kLeft) mesh = MirrorHandMesh(mesh);
  if (!options.mesh_native_size) {
    const double factor =
        HandLength(DefaultRightHandDefinition()) / HandLength(MeshSkeletonDefinition(mesh));
    if (std::abs(factor - 1.0) > 1e-6) mesh = ScaleHandMesh(mesh, factor);  // not the WebXR hand
  }
  HandSceneOptions scene_options = options.scene;
  MotionOptions motion_options;
  motion_options.motion = options.motion;
  motion_options.seed = options.seed;
  motion_options.fps = options.fps;
  motion_options.gesture_hold_min_s = options.gesture_hold_min_s;
  motion_options.gesture_hold_max_s = options.gesture_hold_max_s;
  scene_options.anchor_m = motion_options.centre_m + Eigen::Vector3d(0, -0.03, 0);
  scene_options.seed = options.seed;
  const bool two = options.hands == 2;
  const bool draw_right = !two || options.draw_hands != "left";
  const bool draw_left = two && options.draw_hands != "right";
  if (two) {
    scene_options.handedness = Handedness::kRight;
    if (!draw_right) scene_options.draw_hand = scene_options.forearm = false;  // its clutter stays
  }
  HandScene scene;
  GH_RETURN_IF_ERROR(HandScene::Create(mesh, scene_options, &scene));
  // --hands 2: the left hand, mirrored from the same mesh, without clutter of its own.
  HandScene left_scene;
  if (two) {
    HandSceneOptions left_options = scene_options;
    left_options.handedness = Handedness::kLeft;
    left_options.clutter = ClutterOptions();
    left_options.draw_hand = options.scene.draw_hand && draw_left;
    left_options.forearm = options.scene.forearm && draw_left;
    if (options.left_hand_scale > 0) left_options.hand_scale = options.left_hand_scale;
    GH_RETURN_IF_ERROR(HandScene::Create(mesh, left_options, &left_scene));
  }

  SynthSummary s;
  if (options.motion == "poses") {
    const std::string dir = options.pose_bank_dir;
    std::error_code ec;
    if (dir.empty() || !std::filesystem::exists(dir + "/animbank.pose", ec)) {
      s.pose_source = "prior (no animbank.pose" + (dir.empty() ? std::string() : " in " + dir) + ")";
    } else {
      GH_RETURN_IF_ERROR(
          LoadAnimbankPoses(dir + "/animbank.pose", dir + "/model_hand.json", &motion_options.pose_bank));
      s.pose_source = "animbank (" + std::to_string(motion_options.pose_bank.size()) + " poses)";
    }
  }
  MotionGenerator motion;
  GH_RETURN_IF_ERROR(MotionGenerator::Create(scene.skeleton(), motion_options, &motion));
  // The left hand's fingers move on their own (another seed); its place is the pair's.
  MotionGenerator left_motion;
  if (two) {
    MotionOptions left_motion_options = motion_options;
    left_motion_options.seed = motion_options.seed + 7919;
    GH_RETURN_IF_ERROR(MotionGenerator::Create(left_scene.skeleton(), left_motion_options, &left_motion));
  }

  SequenceInfo info;
  info.fps = options.fps;
  Camera depth_camera = options.depth_camera;
  depth_camera.name = "depth";
  depth_camera.kind = CameraKind::kDepth;
  const Eigen::Isometry3d world_from_depth = depth_camera.world_from_camera;
  const bool camera_moved = !world_from_depth.matrix().isIdentity(0.0);
  info.cameras = {depth_camera};
  info.frame_patterns = {DefaultFramePattern(depth_camera)};
  // The ring is placed around the hand in front of the depth camera, and moves with it.
  std::vector<Camera> color = ColorCameraRing(depth_camera, options.color_cameras, scene_options.anchor_m, 0.5);
  for (Camera& c : color) {
    if (camera_moved) c.world_from_camera = world_from_depth * c.world_from_camera;
    info.cameras.push_back(c);
    info.frame_patterns.push_back(DefaultFramePattern(c));
  }
  info.handedness = !two ? HandednessName(options.scene.handedness)
                  : options.draw_hands == "both" ? "unknown" : options.draw_hands;
  SequenceWriter writer;
  GH_RETURN_IF_ERROR(writer.Create(options.out_folder, info));

  std::vector<GroundTruthFrame> gt(options.frames);
  PosedScene posed, left_posed;
  RenderBuffers buffers, left_buffers;
  std::vector<ColorImage> color_images(color.size());
  double hand_pixels = 0.0;
  for (int i = 0; i < options.frames; ++i) {
    const auto frame_start = std::chrono::steady_clock::now();
    MotionSample sample = motion.Sample(i);
    MotionSample left_sample;
    if (two) {
      const TwoHandPlacement place = TwoHandChoreography(i / options.fps, options.two_hand_phase_s);
      left_sample = left_motion.Sample(i);
      sample.dofs = PlaceHandInPair(sample.dofs, motion_options.centre_m, place, false);
      left_sample.dofs = PlaceHandInPair(left_sample.dofs, motion_options.centre_m, place, true);
      left_scene.Pose(left_sample.dofs, !color.empty(), &left_posed);
      if (camera_moved) MoveSceneToWorld(world_from_depth, &left_posed);
    }
    scene.Pose(sample.dofs, !color.empty(), &posed);  // in the depth camera's frame
    if (camera_moved) MoveSceneToWorld(world_from_depth, &posed);
    scene.Render(depth_camera, posed, nullptr, &buffers);  // the world seen by the camera
    if (two) {
      left_scene.Render(depth_camera, left_posed, nullptr, &left_buffers);
      MergeNearer(left_buffers.raster, 0, &buffers.raster);
    }
    DepthImage& depth = buffers.raster.depth;
    LabelImage& labels = buffers.raster.labels;
    ApplySensorNoise(options.noise, depth_camera, options.seed, i, &depth);
    int n_hand = 0;
    for (size_t p = 0; p < depth.data.size(); ++p) {
      if (depth.data[p] <= 0.0f) labels.data[p] = kPartBackground;
      if (labels.data[p] >= kPartPalm) ++n_hand;
    }
    hand_pixels += n_hand;
    ColorLighting lighting =
        options.lighting.changing ? LightingAt(options.lighting, options.seed, i / options.fps) : ColorLighting();
    lighting.towards_light = world_from_depth.linear() * lighting.towards_light;  // scene -> world
    for (size_t c = 0; c < color.size(); ++c) {
      scene.RenderColor(color[c], posed, lighting, &color_images[c]);
      if (two) MergeLeftHandColor(left_scene, left_posed, scene, posed, color[c], lighting, &color_images[c]);
      if (options.color_noise.any())
        ApplyColorNoise(options.color_noise, options.seed, i, static_cast<int>(c), &color_images[c]);
    }
    s.render_seconds += Seconds(frame_start);
    GH_RETURN_IF_ERROR(writer.WriteFrame(i, depth, options.write_labels ? &labels : nullptr, color_images));

    GroundTruthFrame& g = gt[i];
    g.frame = i;
    if (options.scene.draw_hand) {  // a no-hand frame has "hands": [] and no gesture
      GroundTruthHand hand;
      hand.has_dofs = true;
      if (draw_right) {
        hand.handedness = HandednessName(two ? Handedness::kRight : options.scene.handedness);
        hand.joints = posed.joints.positions;
        hand.dofs = DofsToWorld(world_from_depth, sample.dofs);
        g.hands.push_back(hand);
        g.gesture = sample.gesture;
      }
      if (draw_left) {
        hand.handedness = HandednessName(Handedness::kLeft);
        hand.joints = left_posed.joints.positions;
        hand.dofs = DofsToWorld(world_from_depth, left_sample.dofs);
        g.hands.push_back(hand);
        // One gesture per frame: only when both hands hold the same one.
        if (!draw_right) g.gesture = left_sample.gesture;
        else if (g.gesture != left_sample.gesture) g.gesture.reset();
      }
    }
    if (on_frame) {
      SynthFrame f;
      f.index = i;
      f.depth_camera = &depth_camera;
      f.depth = &depth;
      f.labels = &labels;
      f.color_cameras = &color;
      f.colors = &color_images;
      f.joints = options.scene.draw_hand && draw_right ? &posed.joints : nullptr;
      f.left_joints = options.scene.draw_hand && draw_left ? &left_posed.joints : nullptr;
      f.sample = &sample;
      on_frame(f);
    }
  }
  GH_RETURN_IF_ERROR(writer.Finish(gt));
  s.frames = options.frames;
  s.mean_hand_pixels = hand_pixels / options.frames;
  s.seconds = Seconds(start);
  *summary = s;
  return Status::Ok();
}

Frame FrameFromSynth(const SynthFrame& f, double fps) {
  Frame frame;
  frame.index = f.index;
  frame.time_s = f.index / fps;
  frame.depth_camera = *f.depth_camera;
  frame.depth = *f.depth;
  if (f.color_cameras != nullptr && f.colors != nullptr)
    for (size_t c = 0; c < f.color_cameras->size(); ++c) frame.color_views.push_back({(*f.color_cameras)[c], (*f.colors)[c]});
  return frame;
}

ColorImage ColorizeDepth(const DepthImage& depth, double near_m, double far_m) {
  ColorImage out(depth.width, depth.height);
  cv::Mat grey(depth.height, depth.width, CV_8UC1);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.at(x, y);
      const double t = (z - near_m) / (far_m - near_m);
      grey.at<uint8_t>(y, x) = z > 0 ? static_cast<uint8_t>(std::clamp(255.0 * (1.0 - t), 1.0, 255.0)) : 0;
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const cv::Vec3b bgr = colour.at<cv::Vec3b>(y, x);
      out.at(x, y) = grey.at<uint8_t>(y, x) == 0 ? Rgb{0, 0, 0} : Rgb{bgr[2], bgr[1], bgr[0]};
    }
  return out;
}

ColorImage ColorizeLabels(const LabelImage& labels) {
  ColorImage out(labels.width, labels.height);
  for (size_t i = 0; i < labels.data.size(); ++i) {
    const int l = labels.data[i] < kNumParts ? labels.data[i] : 0;
    out.data[i] = {kPalette[l][0], kPalette[l][1], kPalette[l][2]};
  }
  return out;
}

namespace {
cv::Mat Wrap(ColorImage* image) {
  return cv::Mat(image->height, image->width, CV_8UC3, image->data.data());
}
}  // namespace

void DrawJoints(const Camera& camera, const HandJoints& joints, ColorImage* image) {
  GH_CHECK(image != nullptr && image->width == camera.width && image->height == camera.height,
           "image must have the camera's size");
  cv::Mat m = Wrap(image);  // RGB order in memory; colours below are (R, G, B)
  const Eigen::Isometry3d camera_from_world = camera.world_from_camera.inverse();
  std::array<cv::Point, kNumJoints> px;
  std::array<bool, kNumJoints> ok{};
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d p = camera_from_world * joints.positions[j];
    ok[j] = p.z() > 0.01;
    if (!ok[j]) continue;
    const Eigen::Vector2d uv = camera.Project(p);
    px[j] = cv::Point(static_cast<int>(std::lround(uv.x() * 4)), static_cast<int>(std::lround(uv.y() * 4)));
  }
  const cv::Scalar finger_colours[5] = {{255, 60, 60}, {60, 230, 60}, {70, 110, 255}, {230, 60, 230}, {40, 220, 230}};
  auto line = [&](int a, int b, const cv::Scalar& c) {
    if (ok[a] && ok[b]) cv::line(m, px[a], px[b], c, 1, cv::LINE_AA, 2);
  };
  for (int f = 0; f < kNumFingers; ++f) {
    const int first = f == 0 ? kThumbMetacarpal : kIndexMetacarpal + 5 * (f - 1);
    const int tip = FingertipJoints()[f];
    line(kWrist, first, finger_colours[f]);
    for (int j = first; j < tip; ++j) line(j, j + 1, finger_colours[f]);
  }
  for (int j = 0; j < kNumJoints; ++j)
    if (ok[j]) cv::circle(m, px[j], 2 * 4, j <= kWrist ? cv::Scalar(255, 255, 255) : cv::Scalar(255, 255, 0), -1, cv::LINE_AA, 2);
}

void DrawLabel(const std::string& text, int x, int y, ColorImage* image) {
  cv::Mat m = Wrap(image);
  cv::putText(m, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(m, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

ColorImage TileHorizontally(const std::vector<ColorImage>& images) {
  int width = 0, height = 0;
  for (const auto& im : images) {
    width += im.width;
    height = std::max(height, im.height);
  }
  ColorImage out(width, height);
  int x0 = 0;
  for (const auto& im : images) {
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) out.at(x0 + x, y) = im.at(x, y);
    x0 += im.width;
  }
  return out;
}

}  // namespace gausshand
