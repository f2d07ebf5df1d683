// gausshand export-gltf DIR/poses.jsonl [--model MODEL] --out hand.glb|hand.gltf
//   [--surface mesh|gaussians] [--skeleton-only] [--mesh MESH.glb] [--hand ID]
//   [--preview PNG [--preview-key K] [--preview-width W --preview-height H]]
// Writes tracked poses as animated, skinned glTF hands: every hand id of poses.jsonl in one
// file, or the one given by --hand (docs/gltf_export.md).
#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/io/gltf_export.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/png.h"
#include "gausshand/io/poses.h"
#include "gausshand/model/hand_model.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "export-gltf", "Export tracked poses (poses.jsonl) as an animated, skinned glTF 2.0 hand",
    "print nothing on success"};

struct ExportGltfFlags {
  std::string poses_path;
  std::string model_path;
  std::string out_path;
  std::string surface = "mesh";
  bool skeleton_only = false;
  std::string mesh_path;  // empty: the shipped WebXR mesh of the model's handedness
  int hand_id = -1;  // -1: every hand of poses.jsonl
  std::string preview_path;
  int preview_key = -1;  // -1: the middle key
  int preview_width = 480;
  int preview_height = 360;
  bool quiet = false;
};

Status RunExportGltf(const ExportGltfFlags& f) {
  GltfExportOptions options;
  if (f.skeleton_only) options.surface = GltfSurface::kSkeletonOnly;
  else if (f.surface == "mesh") options.surface = GltfSurface::kMesh;
  else if (f.surface == "gaussians") options.surface = GltfSurface::kGaussians;
  else return Status::Error("--surface: must be mesh or gaussians, is \"" + f.surface + "\"");

  std::vector<PoseRecord> records;
  GH_RETURN_IF_ERROR(ReadPosesJsonl(f.poses_path, &records));
  HandModel model;
  GH_RETURN_IF_ERROR(LoadHandModel(PathOrShipped(f.model_path, "hand_sog.json"), &model));
  GltfExportSummary summary;

  // Every tracked hand id unless --hand names one; a file with one hand id (or none, which
  // fails as --hand 0 does) is written as a one-hand file.
  std::vector<int> ids;
  std::vector<Handedness> handedness;
  TrackedHandIds(records, &ids, &handedness);
  if (f.hand_id >= 0 || ids.size() <= 1) {
    const int id = f.hand_id >= 0 ? f.hand_id : (ids.empty() ? 0 : ids[0]);
    std::vector<GltfPoseFrame> frames;
    GH_RETURN_IF_ERROR(GltfFramesFromPoses(records, id, &model, &frames).WithContext(f.poses_path));
    HandMesh mesh;
    if (options.surface == GltfSurface::kMesh) {
      const std::string mesh_path =
          f.mesh_path.empty() ? DefaultHandMeshPath(ModelsDir(), model.skeleton.handedness) : f.mesh_path;
      GH_RETURN_IF_ERROR(LoadHandMesh(mesh_path, &mesh));
    }
    GH_RETURN_IF_ERROR(ExportGltf(f.out_path, model, &mesh, frames, options, &summary));
  } else {
    // Each hand gets the model and mesh of its handedness: --model's, or its mirror image;
    // --mesh for the hands of its handedness, the shipped mesh for the others.
    const HandModel mirrored = MirrorModel(model);
    std::array<HandMesh, 2> meshes;  // right, left
    if (options.surface == GltfSurface::kMesh) {
      for (Handedness h : {Handedness::kRight, Handedness::kLeft})
        GH_RETURN_IF_ERROR(LoadHandMesh(DefaultHandMeshPath(ModelsDir(), h), &meshes[h == Handedness::kLeft]));
      if (!f.mesh_path.empty()) {
        HandMesh given;
        GH_RETURN_IF_ERROR(LoadHandMesh(f.mesh_path, &given));
        meshes[given.handedness == Handedness::kLeft] = given;
      }
    }
    std::vector<GltfHandTrack> hands(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) {
      hands[i].id = ids[i];
      hands[i].model = handedness[i] == model.skeleton.handedness ? &model : &mirrored;
      hands[i].mesh = &meshes[handedness[i] == Handedness::kLeft];
      GH_RETURN_IF_ERROR(
          GltfFramesFromPoses(records, ids[i], hands[i].model, &hands[i].frames).WithContext(f.poses_path));
    }
    GH_RETURN_IF_ERROR(ExportGltfHands(f.out_path, hands, options, &summary));
    if (!f.quiet) {
      std::printf("hands:");
      for (size_t i = 0; i < ids.size(); ++i) {
        int tracked = 0;
        for (const GltfPoseFrame& frame : hands[i].frames) tracked += frame.tracked;
        std::printf("%s %d (%s, %d tracked)", i ? "," : "", ids[i], HandednessName(handedness[i]), tracked);
      }
      std::printf("\n");
    }
  }
  if (!f.quiet) {
    std::printf("wrote %s: %d frames (%d tracked, %d %s), %.3f s, %d vertices, %d triangles, %zu bytes\n",
                f.out_path.c_str(), summary.frames, summary.tracked_frames, summary.held_frames,
                summary.hands > 1 ? "hidden (hand-frames over all hands)" : "holding the last pose",
                summary.duration_s, summary.vertices, summary.triangles, summary.bytes);
  }
  if (!f.preview_path.empty()) {
    std::vector<GltfHandAnimation> animations;
    GH_RETURN_IF_ERROR(ReadGltfHandAnimations(f.out_path, &animations));
    const int keys = static_cast<int>(animations[0].times_s.size());
    const int key = f.preview_key < 0 ? keys / 2 : f.preview_key;
    if (key >= keys)
      return Status::Error("--preview-key: " + std::to_string(key) + " but the file has " + std::to_string(keys) +
                           " keys");
    if (f.preview_width < 16 || f.preview_height < 16 || f.preview_width > 4096 || f.preview_height > 4096)
      return Status::Error("--preview-width/--preview-height: must be in 16..4096");
    ColorImage image(f.preview_width, f.preview_height);
    const bool skeleton = options.surface == GltfSurface::kSkeletonOnly;
    if (animations.size() == 1) RenderGltfHandFrame(animations[0], key, skeleton, &image);
    else RenderGltfHandsFrame(animations, key, skeleton, &image);
    GH_RETURN_IF_ERROR(WriteColorPng(f.preview_path, image));
    if (!f.quiet)
      std::printf("preview %s: key %d at %.3f s (read back from %s)\n", f.preview_path.c_str(), key,
                  animations[0].times_s[key], f.out_path.c_str());
  }
  return Status::Ok();
}

void AddExportGltfFlags(CLI::App* sub, ExportGltfFlags* flags) {
  sub->add_option("poses", flags->poses_path, "poses.jsonl written by gausshand track")->required();
  sub->add_option("--model", flags->model_path,
                  "hand model JSON giving the rest (bind) pose and Gaussians (default: models/hand_sog.json)");
  sub->add_option("--out", flags->out_path, "output .glb (binary) or .gltf (JSON, embedded buffer)")
      ->required();
  sub->add_option("--surface", flags->surface,
                  "skinned surface: mesh (the WebXR hand mesh) or gaussians (one ellipsoid per Gaussian)");
  sub->add_flag("--skeleton-only", flags->skeleton_only, "joint nodes and animation only, no surface");
  sub->add_option("--mesh", flags->mesh_path,
                  "skinned hand mesh .glb (default: models/webxr-generic-hand/<handedness>.glb)");
  sub->add_option("--hand", flags->hand_id,
                  "export only this hand id of poses.jsonl (default: every hand id, each its own "
                  "skinned, animated hand)");
  sub->add_option("--preview", flags->preview_path,
                  "also render one key of the written file (read back) to this PNG");
  sub->add_option("--preview-key", flags->preview_key, "animation key to render (default: the middle)");
  sub->add_option("--preview-width", flags->preview_width, "preview width in pixels (default 480)");
  sub->add_option("--preview-height", flags->preview_height, "preview height in pixels (default 360)");
}

}  // namespace

void AddExportGltfCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddExportGltfFlags, RunExportGltf);
}

}  // namespace gausshand::cli
