// gausshand info [MODEL] [--picture out.png [--skeleton]] [--pose rest|fist] [--compare-mesh [MESH]]:
// describes a hand model file (default: the shipped models/hand_sog.json).
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <string>

#include <unistd.h>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/parts.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"
#include "model_picture.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {"info",
                              "Describe a hand model file: DOFs with limits, bones, Gaussians",
                              "Print only the comparison (if asked) and errors"};

struct InfoOptions {
  std::string model_path;
  std::string picture_path;
  std::string pose = "rest";
  bool compare_mesh = false;
  bool skeleton = false;
  std::string mesh_path;  // empty: the shipped mesh of the model's handedness
  bool quiet = false;
  // --pose is rest or fist; error names the flag.
  bool IsValid(std::string* error) const {
    if (pose == "rest" || pose == "fist") return true;
    *error = "--pose: must be rest or fist, is \"" + pose + "\"";
    return false;
  }
};

constexpr double kRadToDeg = 180.0 / M_PI;

// printf into a string: the summary is written with one call at the end, after the
// picture, so `gausshand info | head` neither loses the picture nor dies of SIGPIPE.
void Appendf(std::string* out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void Appendf(std::string* out, const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  if (n > 0) out->append(buffer, std::min<size_t>(static_cast<size_t>(n), sizeof(buffer) - 1));
}

Status RunInfo(const InfoOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) return Status::Error(error);
  const std::string path = PathOrShipped(o.model_path, "hand_sog.json");
  HandModel model;
  GH_RETURN_IF_ERROR(LoadHandModel(path, &model));

  std::string text;
  if (!o.quiet) {
    Appendf(&text, "model       %s\n", path.c_str());
    Appendf(&text, "name        %s\n", model.name.c_str());
    Appendf(&text, "kind        %s (%s)\n", GaussianKindName(model.kind),
                model.kind == GaussianKind::kIsotropic ? "isotropic" : "anisotropic");
    Appendf(&text, "handedness  %s\n", HandednessName(model.skeleton.handedness));
    Appendf(&text, "length      %.1f mm wrist to middle fingertip\n",
                WristToMiddleTipLength(model.skeleton) * 1e3);
    Appendf(&text, "\nDOFs (%d)          lower     upper\n", kNumDofs);
    for (int k = 0; k < kNumDofs; ++k) {
      if (k < 3) Appendf(&text, "  %2d %-22s  free (metres)\n", k, DofNames()[k].c_str());
      else if (k < 6) Appendf(&text, "  %2d %-22s  free (rotation vector)\n", k, DofNames()[k].c_str());
      else
        Appendf(&text, "  %2d %-22s %6.1f deg %6.1f deg\n", k, DofNames()[k].c_str(),
                    model.skeleton.limits.lower[k] * kRadToDeg,
                    model.skeleton.limits.upper[k] * kRadToDeg);
    }
    Appendf(&text, "\nbones (%d)            parent               length\n", kNumBones);
    for (int b = 0; b < kNumBones; ++b) {
      double length = 0.0;
      for (int f = 0; f < kNumFingers; ++f)
        if (DistalBone(f) == b) length = model.skeleton.tip_offsets[f].norm();
      for (int c = 0; c < kNumBones; ++c)
        if (BoneParent(c) == b && b != 0)
          length = model.skeleton.bones[c].parent_from_bone_translation.norm();
      const int parent = BoneParent(b);
      if (b == 0)
        Appendf(&text, "  %2d %-20s %-20s   (root)\n", b, BoneNames()[b].c_str(), "-");
      else
        Appendf(&text, "  %2d %-20s %-20s %6.1f mm\n", b, BoneNames()[b].c_str(),
                    BoneNames()[parent].c_str(), length * 1e3);
    }
    Appendf(&text, "\nGaussians (%zu)\n", model.gaussians.size());
    if (model.kind == GaussianKind::kIsotropic)
      Appendf(&text, "   # bone                 part          sigma\n");
    else
      Appendf(&text, "   # bone                 part          axes (std devs)\n");
    for (size_t i = 0; i < model.gaussians.size(); ++i) {
      const ModelGaussian& g = model.gaussians[i];
      if (model.kind == GaussianKind::kIsotropic)
        Appendf(&text, "  %2zu %-20s %-12s %5.1f mm\n", i, BoneNames()[g.bone].c_str(),
                    PartNames()[g.part].c_str(), g.sigma * 1e3);
      else
        Appendf(&text, "  %2zu %-20s %-12s %5.1f x %4.1f x %4.1f mm\n", i, BoneNames()[g.bone].c_str(),
                    PartNames()[g.part].c_str(), g.axes[0] * 1e3, g.axes[1] * 1e3, g.axes[2] * 1e3);
    }
  }

  std::unique_ptr<HandMesh> mesh;
  if (o.compare_mesh || !o.picture_path.empty()) {
    const std::string mesh_path = o.mesh_path.empty()
                                      ? DefaultHandMeshPath(ModelsDir(), model.skeleton.handedness)
                                      : o.mesh_path;
    mesh = std::make_unique<HandMesh>();
    const Status s = LoadHandMesh(mesh_path, mesh.get());
    if (!s.ok()) {
      if (o.compare_mesh) return s;
      std::fprintf(stderr, "gausshand info: %s (picture without the mesh)\n", s.message().c_str());
      mesh.reset();
    } else if (mesh->handedness != model.skeleton.handedness) {
      return Status::Error(mesh_path + ": a " + HandednessName(mesh->handedness) + " hand mesh for a " +
                           HandednessName(model.skeleton.handedness) + " model");
    }
    if (o.compare_mesh && mesh) {
      const ModelMeshFit rest = CompareModelToMesh(model, *mesh, Dofs::Zero());
      const ModelMeshFit fist = CompareModelToMesh(model, *mesh, FistPose(model));
      Appendf(&text, "\ncompared with %s\n", mesh_path.c_str());
      Appendf(&text, "  joints (26, rest pose): mean distance %.3f mm, max %.3f mm\n",
                  rest.mean_joint_distance_m * 1e3, rest.max_joint_distance_m * 1e3);
      Appendf(&text, "  mesh vertices within 1.5 sigma of a Gaussian: rest %.1f %%, fist %.1f %%\n",
                  100 * rest.fraction_within_1_5_sigma, 100 * fist.fraction_within_1_5_sigma);
      Appendf(&text, "  mean distance outside the 1-sigma surfaces: rest %.2f mm, fist %.2f mm\n",
                  rest.mean_distance_outside_m * 1e3, fist.mean_distance_outside_m * 1e3);
      Appendf(&text, "  mean distance to the nearest 1-sigma surface: rest %.2f mm, fist %.2f mm\n",
                  rest.mean_surface_distance_m * 1e3, fist.mean_surface_distance_m * 1e3);
    }
  }
  if (!o.picture_path.empty()) {
    ModelPictureOptions popt;
    popt.skeleton = o.skeleton;
    popt.title = o.skeleton ? model.name + ", 26 joints, axes X red Y green Z blue, " + o.pose
                            : model.name + ", " + std::to_string(model.gaussians.size()) + " Gaussians, " + o.pose;
    GH_RETURN_IF_ERROR(WriteModelPicture(o.picture_path, model, mesh.get(),
                                         o.pose == "fist" ? FistPose(model) : Dofs::Zero(), popt));
    if (!o.quiet) Appendf(&text, "\nwrote %s\n", o.picture_path.c_str());
  }
  // One write(2): the whole summary fits a pipe's buffer, so a reader that stops early
  // (`| head`) does not turn the exit code into SIGPIPE.
  std::fflush(stdout);
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(1, text.data() + done, text.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

void AddInfoFlags(CLI::App* sub, InfoOptions* opts) {
  sub->add_option("model", opts->model_path,
                  "Hand model JSON (default: the shipped models/hand_sog.json)");
  sub->add_option("--picture", opts->picture_path,
                  "Write a PNG of the model's Gaussians over the WebXR hand mesh");
  sub->add_option("--pose", opts->pose, "Pose of the picture: rest or fist")->capture_default_str();
  sub->add_flag("--skeleton", opts->skeleton,
                "--picture draws the skeleton (bones, 26 joints, local axes) instead of the Gaussians");
  sub->add_flag("--compare-mesh", opts->compare_mesh,
                "Report joint distances and coverage against the hand mesh");
  sub->add_option("--mesh", opts->mesh_path,
                  "Hand mesh (.glb) for --picture/--compare-mesh (default: the shipped WebXR hand)");
}

}  // namespace

void AddInfoCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddInfoFlags, RunInfo);
}

}  // namespace gausshand::cli
