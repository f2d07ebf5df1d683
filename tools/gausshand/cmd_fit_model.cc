// gausshand fit-model SEQ --out model.json [--model BASE] [--frames N] [--stride K]
//   [--iterations K] [--init-pose-from-gt] [--mesh M.glb] [--surface-forearm M] [--tip-weight W]
//   [--gaussian-cost [--mesh-tips] [--palm-surface SAG.json]] [--guidance auto|on|off]
//   [--forest F] [--compare TRUTH.json]
// gausshand fit-model --proportions S,T,I,M,R,L --out model.json [--model BASE]
// Fits a user-specific hand model (global scale, bone lengths, Gaussian sizes) to a short
// depth sequence (docs/model_fitting.md), or writes the base model with given proportions.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/fitting/model_fitting.h"
#include "gausshand/forest/forest.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "fit-model",
    "Fit a user-specific hand model (scale, bone lengths, Gaussian sizes) to a depth sequence",
    "print nothing on success"};

struct FitModelFlags {
  std::string sequence;
  std::string out_path;
  std::string model_path;
  int max_frames = 16;
  int stride = 2;
  int iterations = 12;
  bool init_from_gt = false;
  std::string compare_path;
  std::string proportions;
  bool no_sizes = false;
  std::string mesh_path;
  bool mesh_tips = false;
  bool gaussian_cost = false;
  double surface_forearm_m = -1;
  double tip_weight = -1;
  std::string guidance = "auto";
  std::string forest;
  std::string palm_surface_path;
  std::string poses_out;
  double curl_prior = -1;
  double curl_scale = -1;
  bool quiet = false;
};

// The fit's per-frame poses with the fitted model's joints, as gausshand track writes them
// (frames whose initial tracking found no hand are written untracked).
std::vector<PoseRecord> FittedPoseRecords(const std::vector<Frame>& frames,
                                          const FitSummary& summary) {
  const Skeleton skeleton(summary.model.skeleton);
  std::vector<PoseRecord> records;
  for (size_t k = 0; k < frames.size() && k < summary.poses.size(); ++k) {
    PoseRecord r;
    r.frame = frames[k].index;
    r.time_s = frames[k].time_s;
    TrackedHand hand;
    hand.handedness = HandednessName(summary.model.skeleton.handedness);
    hand.tracked = k < summary.tracked.size() && summary.tracked[k];
    hand.confidence = hand.tracked ? 1.0 : 0.0;
    PoseKinematics kinematics;
    skeleton.Compute(summary.poses[k], &kinematics);
    SetTrackedPose(summary.poses[k], ComputeJoints(skeleton, kinematics, summary.model.joint_radii),
                   frames[k].depth_camera, &hand);
    r.hands.push_back(hand);
    records.push_back(std::move(r));
  }
  return records;
}

// "S,T,I,M,R,L" (scale and phalanx factors thumb..little, as gausshand synth's
// --hand-scale / --finger-scale) -> a shape.
Status ParseProportions(const std::string& text, HandShape* shape) {
  std::vector<double> v;
  for (const std::string& item : SplitCommas(text)) {
    double x = 0;
    if (!ParseFiniteNumber(item, &x)) return Status::Error("--proportions: \"" + item + "\" is not a number");
    v.push_back(x);
  }
  if (v.size() != 1 && v.size() != 6)
    return Status::Error("--proportions: need SCALE or SCALE,THUMB,INDEX,MIDDLE,RING,LITTLE");
  HandShape s;
  s.scale = v[0];
  if (v.size() == 6) {
    for (int f = 0; f < kNumFingers; ++f) s.finger_factors[f] = v[1 + f];  // phalanx lengths
    for (int g = 1; g < kNumSizeGroups; ++g) s.size_factors[g] = v[g];
  }
  std::string error;
  if (!s.IsValid(&error)) return Status::Error("--proportions: " + error);
  *shape = s;
  return Status::Ok();
}

void PrintBones(const HandModel& initial, const HandModel& fitted, const HandModel* truth) {
  std::printf("\nbone                  initial   fitted%s\n", truth ? "    truth  |error|" : "");
  double worst = 0, sum = 0;
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int b = LengthBone(i);
    const double a = BoneLength(initial.skeleton, b) * 1e3,
                 f = BoneLength(fitted.skeleton, b) * 1e3;
    std::printf("%-20s %7.1f mm %6.1f mm", BoneNames()[b].c_str(), a, f);
    if (truth) {
      const double t = BoneLength(truth->skeleton, b) * 1e3;
      std::printf(" %6.1f mm %5.2f mm", t, std::abs(f - t));
      worst = std::max(worst, std::abs(f - t));
      sum += std::abs(f - t);
    }
    std::printf("\n");
  }
  if (truth)
    std::printf("bone length error: mean %.2f mm, max %.2f mm (%d bones)\n", sum / kNumLengthBones,
                worst, kNumLengthBones);
}

// --proportions: the base model with a shape applied, no fit.
Status WriteProportions(const FitModelFlags& f, const HandModel& base, const std::string& base_path) {
  HandShape shape;
  GH_RETURN_IF_ERROR(ParseProportions(f.proportions, &shape));
  HandModel model = ApplyHandShape(base, shape);
  model.name = base.name + "_proportions_" + f.proportions;
  GH_RETURN_IF_ERROR(SaveHandModel(f.out_path, model));
  if (!f.quiet)
    std::printf("wrote %s: %s with proportions %s\n", f.out_path.c_str(), base_path.c_str(), f.proportions.c_str());
  return Status::Ok();
}

// The frames to fit (every --stride-th, up to --frames) and, with --init-pose-from-gt, frame
// 0's pose in the fit's (depth camera) frame.
Status ReadFitData(const FitModelFlags& f, const SequenceReader& reader, std::vector<Frame>* frames,
                   Dofs* initial_pose, bool* have_pose) {
  for (int i = 0; i < reader.frame_count() && static_cast<int>(frames->size()) < f.max_frames; i += f.stride) {
    Frame frame;
    GH_RETURN_IF_ERROR(reader.ReadFrame(i, &frame));
    frames->push_back(std::move(frame));
  }
  *have_pose = false;
  if (!f.init_from_gt) return Status::Ok();
  std::vector<GroundTruthFrame> gt;
  GH_RETURN_IF_ERROR(reader.ReadGroundTruth(&gt));
  GroundTruthToDepthCamera(reader.info().depth_camera(), &gt);
  if (gt.empty() || gt[0].hands.empty() || !gt[0].hands[0].has_dofs)
    return Status::Error(f.sequence + "/groundtruth.jsonl: frame 0 has no hand with dofs");
  *initial_pose = gt[0].hands[0].dofs;
  *have_pose = true;
  return Status::Ok();
}

// The fit's options from the flags: the skin cost and fingertip reference from the mesh, the
// forest for guided starting poses, the palm surface and the weights.
Status MakeFitOptions(const FitModelFlags& f, const HandModel& base, bool have_pose, FitOptions* options) {
  options->iterations = f.iterations;
  options->fit_sizes = !f.no_sizes;
  if (f.guidance != "on" && f.guidance != "off" && f.guidance != "auto")
    return Status::Error("--guidance must be auto, on or off, not '" + f.guidance + "'");
  // The mesh the model was built from: the skin of the cost (unless --gaussian-cost) and the
  // reference of --mesh-tips; loaded once for both.
  const bool skin = !f.gaussian_cost && f.palm_surface_path.empty();
  const std::string mesh_path =
      f.mesh_path.empty() ? DefaultHandMeshPath(ModelsDir(), Handedness::kRight) : f.mesh_path;
  HandMesh mesh;
  if (skin || f.mesh_tips) {
    GH_RETURN_IF_ERROR(LoadHandMesh(mesh_path, &mesh).WithContext(mesh_path));
    // The other hand's mesh is mirrored, as gausshand synth renders a left hand.
    if (mesh.handedness != base.skeleton.handedness) mesh = MirrorHandMesh(mesh);
  }
  if (f.mesh_tips) {
    // The fingertip term compares the silhouette's end with the skin's tip, which lies
    // beyond the distal Gaussians' 1-sigma spheres: measured on the mesh the model was
    // built from (docs/model_fitting.md).
    GH_RETURN_IF_ERROR(MeasureTipSurface(base, mesh, &options->tip_surface_sigmas).WithContext(mesh_path));
    if (!f.quiet) {
      std::printf("fingertip surface from %s (sigmas beyond the distal Gaussians):", mesh_path.c_str());
      for (double k : options->tip_surface_sigmas) std::printf(" %.2f", k);
      std::printf("\n");
    }
  }
  if (skin) {
    // The cost on the skin, skinned with the shape; the skin's outline bounds the fingers,
    // so the fingertip term is off unless asked for.
    options->surface_mesh = std::move(mesh);
    options->tip_weight = 0.0;
  }
  // Detection guidance for the starting poses: needed when the tracker starts by itself.
  if (f.guidance == "on" || (f.guidance == "auto" && !have_pose)) {
    auto forest = std::make_shared<RandomForest>();
    GH_RETURN_IF_ERROR(RandomForest::Load(PathOrShipped(f.forest, "forest.bin"), forest.get()));
    options->forest = forest;
  }
  if (f.surface_forearm_m >= 0) options->surface_forearm_m = f.surface_forearm_m;
  if (f.tip_weight >= 0) options->tip_weight = f.tip_weight;
  if (f.curl_prior >= 0) options->curl_prior_weight = f.curl_prior;
  if (f.curl_scale >= 0) options->curl_prior_scale_rad = f.curl_scale;
  if (!f.palm_surface_path.empty()) {
    HandModel surface;
    Status s = LoadHandModel(f.palm_surface_path, &surface);
    if (s.ok()) s = PalmSurfaceFromModel(surface, &options->palm_surface);
    if (!s.ok()) return s.WithContext(f.palm_surface_path);
  }
  return Status::Ok();
}

void PrintFit(const FitModelFlags& f, const std::string& base_path, const HandModel& base, const HandModel* truth,
              size_t frames, const FitOptions& options, const FitSummary& summary) {
  std::printf("fitted %s to %zu frames of %s in %.1f s (%d energy evaluations): %s\n", base_path.c_str(), frames,
              f.sequence.c_str(), summary.seconds, summary.energy_evaluations, summary.message.c_str());
  std::printf("objective %.6g -> %.6g; scale %.4f\n", summary.initial_objective, summary.final_objective,
              summary.shape.scale);
  if (!summary.search_costs.empty()) {
    std::printf("scale search (candidate: cost):");
    for (size_t i = 0; i < summary.search_costs.size() && i < options.scale_candidates.size(); ++i)
      std::printf(" %.3g: %.4g", options.scale_candidates[i], summary.search_costs[i]);
    std::printf("\n");
  }
  for (size_t i = 0; i < summary.iterations.size(); ++i)
    std::printf("  iteration %zu: objective %.6g, step %.4f, scale %.4f\n", i + 1, summary.iterations[i].objective,
                summary.iterations[i].step, summary.iterations[i].scale);
  std::printf("finger factors (thumb..little):");
  for (double g : summary.shape.finger_factors) std::printf(" %.3f", g);
  std::printf("\n");
  std::printf("size factors (palm, thumb..little):");
  for (double g : summary.shape.size_factors) std::printf(" %.3f", g);
  std::printf("\n");
  PrintBones(base, summary.model, truth);
  std::printf("wrote %s\n", f.out_path.c_str());
}

Status FitModel(const FitModelFlags& f) {
  const std::string base_path = PathOrShipped(f.model_path, "hand_sog.json");
  HandModel base;
  GH_RETURN_IF_ERROR(LoadHandModel(base_path, &base));
  if (!f.proportions.empty()) return WriteProportions(f, base, base_path);
  if (f.sequence.empty()) return Status::Error("SEQ is required (or --proportions)");
  if (f.max_frames < 2 || f.stride < 1) return Status::Error("--frames must be >= 2 and --stride >= 1");

  SequenceReader reader;
  GH_RETURN_IF_ERROR(reader.Open(f.sequence));
  // A left-hand sequence is fitted with the mirrored model (and its mesh), as gausshand
  // track tracks it.
  MatchSequenceHand(reader.info(), &base);
  std::vector<Frame> frames;
  Dofs initial_pose;
  bool have_pose = false;
  GH_RETURN_IF_ERROR(ReadFitData(f, reader, &frames, &initial_pose, &have_pose));
  HandModel truth;
  if (!f.compare_path.empty()) GH_RETURN_IF_ERROR(LoadHandModel(f.compare_path, &truth));
  FitOptions options;
  GH_RETURN_IF_ERROR(MakeFitOptions(f, base, have_pose, &options));
  FitSummary summary;
  GH_RETURN_IF_ERROR(
      FitHandModel(frames, base, have_pose ? &initial_pose : nullptr, options, &summary).WithContext(f.sequence));
  GH_RETURN_IF_ERROR(SaveHandModel(f.out_path, summary.model));
  if (!f.poses_out.empty()) GH_RETURN_IF_ERROR(WritePosesJsonl(f.poses_out, FittedPoseRecords(frames, summary)));
  if (!f.quiet)
    PrintFit(f, base_path, base, f.compare_path.empty() ? nullptr : &truth, frames.size(), options, summary);
  return Status::Ok();
}

void AddFitModelFlags(CLI::App* sub, FitModelFlags* flags) {
  sub->add_option("sequence", flags->sequence,
                  "sequence folder of one user's hand (open hand and a few poses)");
  sub->add_option("--out", flags->out_path, "fitted model JSON")->required();
  sub->add_option(
         "--curl-prior", flags->curl_prior,
         "weight of the curl prior on the fitted poses' PIP and DIP flexion (default 2e-6; 0: off)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--curl-scale", flags->curl_scale,
                  "robust scale of the curl prior (radians, default 0.5; 0: quadratic)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--poses-out", flags->poses_out,
                  "also write the fitted per-frame poses (poses.jsonl, as gausshand track; for "
                  "eval or export-gltf)");
  sub->add_option("--model", flags->model_path, "starting model (default: models/hand_sog.json)");
  sub->add_option("--frames", flags->max_frames, "use at most N frames (default 16)");
  sub->add_option("--stride", flags->stride, "use every K-th frame (default 2)");
  sub->add_option("--iterations", flags->iterations, "shape steps (default 12)");
  sub->add_flag("--init-pose-from-gt", flags->init_from_gt,
                "start the tracker at frame 0 from groundtruth.jsonl (else it starts by itself)");
  sub->add_flag("--no-sizes", flags->no_sizes,
                "keep the Gaussian sizes (fit scale and lengths only)");
  sub->add_flag("--mesh-tips", flags->mesh_tips,
                "fingertip term on the skin's tips measured on --mesh (default: 1-sigma spheres)");
  sub->add_option("--mesh", flags->mesh_path,
                  "mesh the model was built from: the skin of the fitting cost, and for "
                  "--mesh-tips (default: the shipped right WebXR hand; mirrored for a left hand)");
  sub->add_flag("--gaussian-cost", flags->gaussian_cost,
                "fitting cost on the model's Gaussians (before session 6) instead of the skinned "
                "mesh (--mesh)");
  sub->add_option("--surface-forearm", flags->surface_forearm_m,
                  "forearm extruded from the skin mesh's wrist opening (metres, default 0.06)");
  sub->add_option("--tip-weight", flags->tip_weight,
                  "weight of the fingertip term (default 0 on the skin, 1 with --gaussian-cost)");
  sub->add_option("--palm-surface", flags->palm_surface_path,
                  "anisotropic model whose palm Gaussians the fitting cost uses instead of the "
                  "model's (e.g. models/hand_sag.json; the fitted model keeps its own)");
  sub->add_option("--guidance", flags->guidance,
                  "detection guidance of the starting trackings: auto (on unless "
                  "--init-pose-from-gt), on, off");
  sub->add_option("--forest", flags->forest,
                  "forest for the guidance (default: the shipped models/forest.bin)");
  sub->add_option("--compare", flags->compare_path,
                  "a model with the true proportions: print bone errors");
  sub->add_option(
      "--proportions", flags->proportions,
      "no fitting: write the model with SCALE[,THUMB,INDEX,MIDDLE,RING,LITTLE] proportions "
      "(as gausshand synth --hand-scale/--finger-scale)");
}

}  // namespace

void AddFitModelCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddFitModelFlags, FitModel);
}

}  // namespace gausshand::cli
