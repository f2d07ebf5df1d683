// eval, fit_quality and export_gltf of the Python module (docs/python.md, "Evaluation and
// export"): the library calls behind `gausshand eval` and `gausshand export-gltf`, on a
// poses.jsonl file or on tracked results. Reports are returned as the dicts of their
// report.json (eval/evaluation.h, eval/fit_quality.h).
#include <pybind11/stl.h>

#include "bindings.h"
#include "gausshand/core/shipped_models.h"
#include "gausshand/eval/evaluation.h"
#include "gausshand/eval/fit_quality.h"
#include "gausshand/io/gltf_export.h"
#include "gausshand/io/sequence.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "py_util.h"

namespace gausshand::python {
namespace {

py::object JsonLoads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// Ground truth of a sequence folder or of a groundtruth.jsonl file.
std::vector<GroundTruthFrame> GroundTruthFrom(const py::object& gt) {
  const std::string path = PathString(gt);
  RequireExists(path, "sequence folder or groundtruth.jsonl");
  std::vector<GroundTruthFrame> frames;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    SequenceReader reader;
    ThrowIfError(reader.Open(path));
    RequireExists(path + "/groundtruth.jsonl", "file (the sequence has no ground truth)");
    ThrowIfError(reader.ReadGroundTruth(&frames));
  } else {
    ThrowIfError(ReadGroundTruthJsonl(path, &frames));
  }
  return frames;
}

py::dict Eval(const py::object& gt, const py::object& pred, const py::object& thresholds_mm, bool match_handedness) {
  const std::vector<GroundTruthFrame> ground_truth = GroundTruthFrom(gt);
  const std::vector<PoseRecord> records = RecordsFrom(pred, "pred");
  EvalOptions options;
  if (!thresholds_mm.is_none()) options.thresholds_mm = thresholds_mm.cast<std::vector<double>>();
  options.match_handedness = match_handedness;
  std::string error;
  if (!options.IsValid(&error)) throw py::value_error("eval: " + error);
  EvalReport report;
  ThrowIfError(Evaluate(ground_truth, records, options, &report));
  py::dict out = JsonLoads(EvalReportToJson(report));
  out["frame_numbers"] = report.frame_numbers;
  out["frame_fingertip_error_mm"] = report.frame_fingertip_error_mm;
  out["table"] = FormatEvalTable(report);
  return out;
}

py::dict FitQuality(const py::object& seq, const py::object& pred) {
  const std::string folder = PathString(seq);
  RequireExists(folder, "sequence folder");
  SequenceReader reader;
  ThrowIfError(reader.Open(folder));
  std::string name;
  const std::vector<PoseRecord> records = RecordsFrom(pred, "pred", &name);
  FitQualityReport report;
  Status status;
  {
    py::gil_scoped_release release;
    status = EvaluateSequenceFitQuality(reader, records, name, FitQualityOptions(), &report);
  }
  ThrowIfError(status);
  return JsonLoads(FitQualityReportJson(report));
}

py::dict ExportGltfFile(const py::object& poses, const py::object& out, const py::object& model_path,
                        const std::string& surface, const py::object& mesh_path, int hand) {
  GltfExportOptions options;
  if (surface == "mesh") options.surface = GltfSurface::kMesh;
  else if (surface == "gaussians") options.surface = GltfSurface::kGaussians;
  else if (surface == "skeleton") options.surface = GltfSurface::kSkeletonOnly;
  else throw py::value_error("surface: must be \"mesh\", \"gaussians\" or \"skeleton\", not \"" + surface + "\"");
  const std::string out_path = PathString(out);
  std::string source;
  const std::vector<PoseRecord> records = RecordsFrom(poses, "poses", &source);
  const std::string model_file = model_path.is_none() ? ShippedModelPath("hand_sog.json") : PathString(model_path);
  RequireExists(model_file, "hand model file");
  HandModel model;
  ThrowIfError(LoadHandModel(model_file, &model));
  std::vector<GltfPoseFrame> frames;
  ThrowIfError(GltfFramesFromPoses(records, hand, &model, &frames).WithContext(source));
  HandMesh mesh;
  if (options.surface == GltfSurface::kMesh) {
    const std::string mesh_file = mesh_path.is_none() ? DefaultHandMeshPath(ShippedModelsDir(), model.skeleton.handedness)
                                                      : PathString(mesh_path);
    RequireExists(mesh_file, "hand mesh file");
    ThrowIfError(LoadHandMesh(mesh_file, &mesh));
  }
  GltfExportSummary summary;
  Status status;
  {
    py::gil_scoped_release release;
    status = ExportGltf(out_path, model, &mesh, frames, options, &summary);
  }
  ThrowIfError(status, ErrorKind::kWrite);
  using namespace pybind11::literals;
  return py::dict("path"_a = out_path, "frames"_a = summary.frames, "tracked_frames"_a = summary.tracked_frames,
                  "held_frames"_a = summary.held_frames, "vertices"_a = summary.vertices,
                  "triangles"_a = summary.triangles, "duration_s"_a = summary.duration_s, "bytes"_a = summary.bytes);
}

}  // namespace

void BindFiles(py::module_& m) {
  m.def("eval", &Eval, py::arg("gt"), py::arg("pred"), py::kw_only(), py::arg("thresholds_mm") = py::none(),
        py::arg("match_handedness") = true,
        "Fingertip and joint errors of poses against ground truth, as `gausshand eval`: gt a sequence folder or "
        "groundtruth.jsonl, pred a poses.jsonl path or a list of TrackResult / PoseRecord. Returns the dict of "
        "report.json (mean_fingertip_error_mm, mean_joint_error_mm, fraction_below_mm, ...) plus frame_numbers, "
        "frame_fingertip_error_mm (inf for a failed frame) and table (the printed table).");
  m.def("fit_quality", &FitQuality, py::arg("seq"), py::arg("pred"),
        "Fit quality without ground truth (E3D mm, E2D), as `gausshand eval --fit-quality`: the dict of its "
        "report.json.");
  m.def("export_gltf", &ExportGltfFile, py::arg("poses"), py::arg("out"), py::kw_only(), py::arg("model") = py::none(),
        py::arg("surface") = "mesh", py::arg("mesh") = py::none(), py::arg("hand") = 0,
        "Writes poses (a poses.jsonl path or a list of TrackResult / PoseRecord) as an animated glTF hand (.glb or "
        ".gltf), as `gausshand export-gltf`; surface \"mesh\", \"gaussians\" or \"skeleton\". Returns a summary "
        "dict.");
}

}  // namespace gausshand::python
