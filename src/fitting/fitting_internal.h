// Internal to the fitting module: the pieces of FitHandModel (model_fitting.h) shared by its
// files. shape.cc: the shape parameters; surface.cc: the skinned template surface;
// fit_data.cc: frames to points, silhouettes and fingertip targets; residuals.cc: one
// frame's residuals; fit_solver.cc: the costs and the least-squares fits (one frame's pose,
// the joint shape-and-poses fit); scale_search.cc: the search over the global scale;
// model_fitting.cc: options, data preparation and FitHandModel itself.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/fitting/model_fitting.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/projection/projection.h"

namespace gausshand {

// ---- shape.cc ----

// Child bone of b (-1 for the wrist, which has five, and for distal bones).
int ChildBone(int bone);
// Finger of a distal bone (-1 otherwise).
int FingerOfDistal(int bone);
// Bone direction in its own frame: unit vector towards its child (or tip); zero for the wrist.
Eigen::Vector3d BoneDirection(const SkeletonDefinition& s, int bone);
// Index into length_factors of bone b, -1 for the wrist.
inline int LengthIndexOfBone(int bone) { return bone == 0 ? -1 : bone - 1; }
// The wrist and the four finger metacarpals (FitOptions::palm_surface).
inline bool IsPalmBone(int bone) { return bone == 0 || IsFingerMetacarpal(bone); }

// ---- residuals ----

// Curl prior residuals per frame: PIP and DIP of index..little.
constexpr int kNumCurlResiduals = 8;

// Robust residual: ~d for |d| << tau, saturating at tau (Cauchy-like, smooth).
inline double Robust(double d, double tau) { return d / std::sqrt(1.0 + (d / tau) * (d / tau)); }

// The skinned template surface of FitOptions::surface_mesh: per vertex its influences,
// each offset split into its components along and across the bone in the bone's rest frame
// (of the initial model's skeleton), so that a shape stretches them by the bone's factors.
struct SurfaceTemplate {
  struct Influence {
    int bone = 0;
    double weight = 0;
    Eigen::Vector3d along = Eigen::Vector3d::Zero();   // offset component along the bone
    Eigen::Vector3d across = Eigen::Vector3d::Zero();  // the rest of the offset
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // rest normal in the bone's frame
  };
  std::vector<int> begin;  // per vertex, into influences (size vertices + 1)
  std::vector<Influence> influences;
  std::vector<std::array<int, 3>> triangles;
  std::vector<uint8_t> triangle_labels;            // all 1 (the rasterizer wants labels)
  std::vector<std::vector<int>> vertex_triangles;  // triangles around each vertex
  SkeletonDefinition rest;                         // the initial model's skeleton
  std::array<double, kNumBones> rest_radius{};     // mean Gaussian radius per bone (initial)
  int num_vertices() const { return static_cast<int>(begin.size()) - 1; }
};

// Per-frame data of the 3D fitting term: sampled back-projected hand points, and the
// silhouette's distance transform for model Gaussians that land off the hand.
struct PointFrame {
  Camera camera;
  DepthImage depth;
  Image<uint8_t> mask;
  Image<float> distance_px;  // signed distance to the silhouette's edge (pixels, < 0 inside)
  std::vector<Eigen::Vector3d> points;
  // Fingertip targets (pixels): where the finger's silhouette ends along the projected
  // last phalanges of the current pose; refreshed by FindTipTargets (ICP-like).
  std::array<Eigen::Vector2d, kNumFingers> tip_target_px;
  std::array<bool, kNumFingers> tip_valid{};
  // Template surface (FitOptions::surface_mesh; null: the model's Gaussians), refreshed with
  // the fingertip targets: `posed` holds the template vertices the residuals need, the
  // `num_visible` the camera sees in the current pose first; per point, its nearest surface
  // point as a triangle (indices into `posed`, -1: none) with barycentric weights.
  const SurfaceTemplate* surface = nullptr;
  std::vector<int> posed;
  int num_visible = 0;
  std::vector<std::array<int, 3>> point_triangle;
  std::vector<Eigen::Vector3d> point_barycentric;
};

// ---- fit_data.cc ----

// Model tip of finger f in the pose, and the base of its last two phalanges (the PIP joint;
// the thumb's MCP joint), where the fingertip search starts.
void TipAndBase(const SkeletonDefinition& def, const PoseKinematics& kin, int f,
                Eigen::Vector3d* tip, Eigen::Vector3d* base);

// For each finger, marches in the image from the model's PIP joint (thumb: MCP) towards the
// model's fingertip until the pixel leaves the hand silhouette or jumps in depth by more than
// `jump_m` from the depth expected along the bone: that point is the finger's data tip. A
// finger is skipped when its last phalanges are foreshortened (pointing at the camera: less
// than half their length in the image), the start is off the silhouette, the march
// leaves the image or runs more than `reach_m` beyond the model's tip (finger over the palm).
void FindTipTargets(const HandModel& model, const Skeleton& skeleton, const Dofs& dofs,
                    PointFrame* pf);

// Samples back-projected hand points of `seg` (at most about `max_points`) and the signed
// distance to its silhouette into `out` (camera, depth and mask from `frame`).
void BuildPointFrame(const Frame& frame, const HandSegmentation& seg, int max_points,
                     PointFrame* out);

// ---- surface.cc ----

// OK when `mesh` is the one `model` was built from: same handedness, and its 26 rest joints
// within 1 mm of the model's.
Status CheckMeshIsModels(const HandMesh& mesh, const HandModel& model);
// Mean radius of the Gaussians on each bone (0 for a bone without one).
std::array<double, kNumBones> MeanRadiusPerBone(const HandModel& model);
// Builds the template from a mesh whose rest joints are `model`'s; the mesh's boundary loop
// farthest towards the elbow (+z of the wrist frame) is extruded by `forearm_m` in rings of
// 5 mm, rigid to the wrist bone.
Status BuildSurfaceTemplate(const HandMesh& mesh, const HandModel& model, double forearm_m,
                            SurfaceTemplate* out);
// 0, 1, ..., n - 1 for the template's n vertices.
std::vector<int> AllVertices(const SurfaceTemplate& t);
// Posed positions (and unit normals, when `normals` is not null) of the template vertices
// `which` for `model` in pose `kin` (camera frame).
void PoseSurfaceVertices(const SurfaceTemplate& t, const HandModel& model,
                         const PoseKinematics& kin, const std::vector<int>& which,
                         std::vector<Eigen::Vector3d>* positions,
                         std::vector<Eigen::Vector3d>* normals);
// Re-finds the template vertices the camera sees in the pose (front-facing and not behind
// the rendered template surface by more than 3 mm) and each point's nearest triangle.
void FindSurfaceTargets(const HandModel& model, const PoseKinematics& kin, PointFrame* pf);

// ---- residuals.cc ----

// Residuals of one frame for a posed model: points to the nearest 1-sigma sphere or to the
// template surface (data -> model), model surface points in observed free space
// (model -> data), fingertips, joint limits and the curl prior; robust and normalised so
// that the sum of squares is a mean. `work` is a buffer.
void FrameResiduals(const HandModel& model, const Skeleton& skeleton, const Dofs& dofs,
                    const PointFrame& pf, const FitOptions& o, std::vector<WorldGaussian>* work,
                    Eigen::VectorXd* r);

// Signed distance (metres) of x from the 1-sigma surface of g, measured along the ray from
// its centre: |q| - sigma for a sphere; |q| (1 - 1 / m), m = sqrt(q^T S^-1 q) (the Mahalanobis
// norm, `information` = S^-1) for an ellipsoid. Negative inside.
double SurfaceDistance(const WorldGaussian& g, double radius, const Eigen::Matrix3d& information,
                       const Eigen::Vector3d& x);

// ---- fit_solver.cc ----

// The prepared data of a fit and its costs: per frame with a hand its points (`data`), the
// frame's index (`frame_of_data`) and the current pose (`poses`), which the fits update.
// Counts residual evaluations. One per fit; not thread-safe.
class FitContext {
 public:
  FitContext(const std::vector<Frame>& frames, const HandModel& initial, const HandModel& fit_base,
             const Dofs* initial_pose, const FitOptions& options)
      : frames(frames), initial(initial), fit_base(fit_base), initial_pose(initial_pose),
        options(options) {}

  int num_frames() const { return static_cast<int>(data.size()); }
  // Sum of squared residuals of data frame f in pose d.
  double FrameCost(const HandModel& model, const Skeleton& sk, int f, const Dofs& d);
  // Weight of the prior on log shape parameter k (0 for the scale, which is free).
  double PriorWeight(int k) const;
  // Prior residuals sqrt(w_k) x_k on the log parameters.
  Eigen::VectorXd PriorResiduals(const HandShape& shape) const;
  // Mean over frames of FrameCost, plus the prior (minimized).
  double TotalCost(const HandShape& shape, const std::vector<Dofs>& poses);
  // Cost by which the scale search compares candidates: the mean over the lowest
  // `search_frame_fraction` of the frames' costs (tip targets of the current poses), plus
  // the prior. A candidate's poses come from tracking with its scale and a few steps, and
  // a frame or two often stay in a pose's local minimum; the full mean then ranks the
  // candidates by that luck more than by their scale (docs/model_fitting.md).
  double SearchCost(const HandShape& shape, const std::vector<Dofs>& poses);
  // Fingertip targets (and surface correspondences) of every frame for `shape` and `poses`.
  void FindAllTargets(const HandShape& shape, const std::vector<Dofs>& poses);
  // `steps` Levenberg-Marquardt steps on poses[f] alone (RefineFramePose).
  void RefinePose(const HandModel& model, const Skeleton& sk, int f, int steps);
  // poses = `from` with the wrist translations scaled by `factor` about the camera centre
  // (so the projection is kept), each refined on `model` by pose_steps.
  void RescaleAndRefine(const HandModel& model, const Skeleton& sk, const std::vector<Dofs>& from,
                        double factor);
  // Runs `iterations` joint steps over the shape and all poses from (shape, poses);
  // `current` is the cost at the end; returns how it ended.
  std::string JointSteps(int iterations, HandShape* shape, std::vector<Dofs>* poses,
                         double* current, std::vector<FitIteration>* records);

  const std::vector<Frame>& frames;
  const HandModel& initial;
  const HandModel& fit_base;  // the model the cost sees (initial, or with a palm surface)
  const Dofs* initial_pose;
  const FitOptions& options;
  std::unique_ptr<SurfaceTemplate> surface;  // FitOptions::surface_mesh's, or null
  SegmentationOptions point_options;         // the segmentation of the data points
  HandSegmenter segmenter;
  std::vector<PointFrame> data;
  std::vector<int> frame_of_data;
  std::vector<Dofs> poses;
  int evaluations = 0;
  std::vector<WorldGaussian> work;
};

// Levenberg-Marquardt on one frame's pose (26 DOFs, forward-difference Jacobian, rotation
// DOFs stepped as left increments), the fingertip targets re-found before every step, at
// most `steps` steps. Returns the number of residual evaluations.
int RefineFramePose(const HandModel& model, const Skeleton& sk, const FitOptions& options,
                    int steps, PointFrame* frame, Dofs* pose, std::vector<WorldGaussian>* work);

// A candidate of the scale search as compared: cost, shape and poses after its steps.
struct ScaleCandidate {
  double cost = 0.0;
  HandShape shape;
  std::vector<Dofs> poses;
};

// The joint steps (`iterations`) from `shape` and fit->poses and from the next best
// candidates of the search (final_starts in all); the lowest final cost wins: *shape,
// fit->poses, *current and the summary's objectives, iterations and message.
void FitFromStarts(FitContext* fit, std::vector<ScaleCandidate> searched, HandShape* shape,
                   double* current, FitSummary* out);

// ---- scale_search.cc ----

// One pass of the search over the global scale from *shape (the previous pass's finger,
// length and size factors): coarse candidates re-tracked, optionally pooled starts and a
// parabola between grid points, the forearm re-cut, a fine search. *shape, fit->poses and
// *current are the best candidate's; *searched every candidate as compared;
// out->search_costs the coarse candidates' costs.
Status SearchScale(FitContext* fit, HandShape* shape, double* current,
                   std::vector<ScaleCandidate>* searched, FitSummary* out);

// ---- model_fitting.cc ----

// `model` as an anisotropic model (spheres as ellipsoids with three equal axes) whose
// Gaussians on the palm bones are replaced by `palm`.
HandModel WithPalmSurface(const HandModel& model, const std::vector<ModelGaussian>& palm);

// The tracker that gives a fit its starting poses, guided by FitOptions::forest when set.
Status MakeFitTracker(const HandModel& model, const FitOptions& options, const Dofs* initial_pose,
                      std::unique_ptr<Tracker>* out);

}  // namespace gausshand
