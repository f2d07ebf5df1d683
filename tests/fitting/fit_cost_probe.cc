// Developer probe of the model-fitting cost (docs/model_fitting.md, "Where the bias comes
// from"): evaluates the three cost terms of FitHandModel per part of the hand, at the true
// shape and along the straight path (in log shape space) from the true shape to the fitted
// one, with the poses refined from ground truth at every point; and runs the fit with
// changed options. Not a test and not built by default:
//   cmake --build BUILD --target fit_cost_probe
//   BUILD/tests/fitting/fit_cost_probe SEQ SCALE[,THUMB,INDEX,MIDDLE,RING,LITTLE] [key=value...]
// keys: tip, m2d (weights), sil (outline samples), tau (robust scale, m), fingerprior,
// ktip (FitOptions::tip_surface_sigmas, all fingers), meshtips=1 (measured from the
// shipped mesh, as gausshand fit-model does), fine (fine_scale_factors, colon-separated),
// psteps (pose_steps), trim (search_frame_fraction), cutmargin (cut_margin_factor),
// recut (recut_after_search), sagpalm (palm_surface from models/hand_sag.json), sphpalm (the
// model's own palm spheres as palm_surface: the anisotropic code path must agree), pool
// (search_pooled_starts), passes (search_passes), interp (search_interpolate), save (write the
// fitted model to this path), lenprior, sizeprior, iters, siters (joint steps per scale candidate),
// cands (scale candidates, colon-separated), path (LM steps per path point; 0: no path). It
// reaches the fitting module's internal functions through fitting/fitting_internal.h.
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "fitting/fitting_internal.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/sequence.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

HandShape ParseShape(const std::string& text) {
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) v.push_back(std::atof(item.c_str()));
  HandShape s;
  s.scale = v.empty() ? 1.0 : v[0];
  if (v.size() == 6) {
    for (int f = 0; f < kNumFingers; ++f) s.finger_factors[f] = v[1 + f];
    for (int g = 1; g < kNumSizeGroups; ++g) s.size_factors[g] = v[g];
  }
  return s;
}

// 0 wrist bone (palm heel, forearm stub), 1 thumb metacarpal, 2 thumb phalanges,
// 3 finger phalanges, 4 finger metacarpals.
int GroupOfBone(int b) {
  if (b == 0) return 0;
  if (b == 1) return 1;
  if (b <= 3) return 2;
  return (b - 4) % 4 == 0 ? 4 : 3;
}
constexpr int kGroups = 5;
const char* kGroupNames[kGroups] = {"wrist", "thumb-mc", "thumb-ph", "phalanges", "metacarpals"};

struct Terms {
  double d2m = 0, m2d = 0, tip = 0, lim = 0;
  std::array<double, kGroups> d2m_group{}, signed_mm{}, count{}, outline{};
};

void AddFrameTerms(const HandModel& model, const Skeleton& sk, const Dofs& d, const PointFrame& pf,
                   const FitOptions& o, Terms* t) {
  std::vector<WorldGaussian> g;
  Eigen::VectorXd r;
  FrameResiduals(model, sk, d, pf, o, &g, &r);
  const size_t np = pf.points.size(), ng = g.size();
  const size_t ns = 1 + std::max(0, o.silhouette_samples);
  t->d2m += r.head(np).squaredNorm();
  t->m2d += r.segment(np, ng * ns).squaredNorm();
  t->tip += r.segment(np + ng * ns, kNumFingers).squaredNorm();
  t->lim += r.tail(kNumDofs).squaredNorm();
  std::vector<Eigen::Matrix3d> information(ng, Eigen::Matrix3d::Identity());
  std::vector<double> radius(ng);
  for (size_t i = 0; i < ng; ++i) {
    radius[i] = g[i].sigma > 0 ? g[i].sigma : std::sqrt(g[i].covariance.trace() / 3.0);
    if (!(g[i].sigma > 0)) information[i] = g[i].covariance.inverse();
  }
  for (size_t k = 0; k < np; ++k) {
    double best = 1e9;
    int bone = 0;
    for (size_t i = 0; i < ng; ++i) {
      const double e = SurfaceDistance(g[i], radius[i], information[i], pf.points[k]);
      if (e < best) best = e, bone = g[i].bone;
    }
    const int grp = GroupOfBone(bone);
    t->d2m_group[grp] += r[k] * r[k];
    t->signed_mm[grp] += best * 1e3;
    t->count[grp] += 1;
  }
  for (size_t i = 0; i < ng; ++i)
    for (size_t k = 1; k < ns; ++k)
      t->outline[GroupOfBone(g[i].bone)] += r[np + i * ns + k] * r[np + i * ns + k];
}

// FitHandModel's pose refinement, then the fingertip targets for the refined pose.
Dofs RefinePose(const HandModel& model, const Skeleton& sk, Dofs d, PointFrame* pf,
                const FitOptions& o, int steps) {
  std::vector<WorldGaussian> work;
  RefineFramePose(model, sk, o, steps, pf, &d, &work);
  FindTipTargets(model, sk, d, pf);
  return d;
}

int Run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fit_cost_probe SEQ SCALE[,T,I,M,R,L] [key=value...]\n");
    return 2;
  }
  const HandShape truth_shape = ParseShape(argv[2]);
  FitOptions o;
  int path_steps = 0;
  bool mesh_tips = false;
  std::string save_path;
  bool sag_palm = false, sph_palm = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    const size_t eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "expected key=value: %s\n", a.c_str());
      return 2;
    }
    const std::string k = a.substr(0, eq);
    const double x = std::atof(a.c_str() + eq + 1);
    if (k == "tip")
      o.tip_weight = x;
    else if (k == "m2d")
      o.model_to_data_weight = x;
    else if (k == "sil")
      o.silhouette_samples = static_cast<int>(x);
    else if (k == "tau")
      o.robust_scale_m = x;
    else if (k == "fingerprior")
      o.finger_prior_weight = x;
    else if (k == "lenprior")
      o.length_prior_weight = x;
    else if (k == "sizeprior")
      o.size_prior_weight = x;
    else if (k == "iters")
      o.iterations = static_cast<int>(x);
    else if (k == "siters")
      o.search_iterations = static_cast<int>(x);
    else if (k == "psteps")
      o.pose_steps = static_cast<int>(x);
    else if (k == "trim")
      o.search_frame_fraction = x;
    else if (k == "cutmargin")
      o.cut_margin_factor = x;
    else if (k == "recut")
      o.recut_after_search = x != 0;
    else if (k == "sagpalm")
      sag_palm = x != 0;
    else if (k == "sphpalm")  // check: the model's own palm spheres as ellipsoids
      sph_palm = x != 0;
    else if (k == "passes")
      o.search_passes = static_cast<int>(x);
    else if (k == "pool")
      o.search_pooled_starts = x != 0;
    else if (k == "interp")
      o.search_interpolate = x != 0;
    else if (k == "save")
      save_path = a.substr(eq + 1);
    else if (k == "ktip")
      o.tip_surface_sigmas.fill(x);
    else if (k == "meshtips")
      mesh_tips = x != 0;
    else if (k == "fine") {
      std::stringstream cs(a.substr(eq + 1));
      std::string c;
      o.fine_scale_factors.clear();
      while (std::getline(cs, c, ':')) o.fine_scale_factors.push_back(std::atof(c.c_str()));
    } else if (k == "path")
      path_steps = static_cast<int>(x);
    else if (k == "cands") {
      std::stringstream cs(a.substr(eq + 1));
      std::string c;
      o.scale_candidates.clear();
      while (std::getline(cs, c, ':')) o.scale_candidates.push_back(std::atof(c.c_str()));
    } else {
      std::fprintf(stderr, "unknown key %s\n", k.c_str());
      return 2;
    }
  }
  HandModel base;
  Status s = LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &base);
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  const HandModel truth = ApplyHandShape(base, truth_shape);
  if (sag_palm) {
    HandModel sag;
    s = LoadHandModel(testing_support::ModelsDir() + "/hand_sag.json", &sag);
    if (s.ok()) s = PalmSurfaceFromModel(sag, &o.palm_surface);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  }
  if (sph_palm)
    for (ModelGaussian g : base.gaussians)
      if (IsPalmBone(g.bone)) {
        g.axes = Eigen::Vector3d::Constant(g.sigma);
        o.palm_surface.push_back(g);
      }
  // The model the cost sees (evaluations below): the palm replaced when sagpalm=1.
  const HandModel cost_base = o.palm_surface.empty() ? base : WithPalmSurface(base, o.palm_surface);
  if (mesh_tips) {
    HandMesh mesh;
    s = LoadHandMesh(DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight), &mesh);
    if (s.ok()) s = MeasureTipSurface(base, mesh, &o.tip_surface_sigmas);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
    std::printf("tip surface sigmas:");
    for (double k : o.tip_surface_sigmas) std::printf(" %.3f", k);
    std::printf("\n");
  }
  SequenceReader reader;
  std::vector<GroundTruthFrame> gt;
  s = reader.Open(argv[1]);
  if (s.ok()) s = reader.ReadGroundTruth(&gt);
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  // The fitting protocol's frames: 16, stride 2.
  std::vector<Frame> frames;
  std::vector<Dofs> gt_dofs;
  for (int i = 0; i < reader.frame_count() && frames.size() < 16; i += 2) {
    Frame frame;
    s = reader.ReadFrame(i, &frame);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
    frames.push_back(std::move(frame));
    gt_dofs.push_back(gt[i].hands[0].dofs);
  }
  // Data as FitHandModel builds it, the forearm cut at the true model's true wrist.
  const Skeleton truth_sk(truth.skeleton);
  std::vector<PointFrame> data;
  HandSegmenter segmenter;
  for (size_t i = 0; i < frames.size(); ++i) {
    PoseKinematics kin;
    truth_sk.Compute(gt_dofs[i], &kin);
    WristHint hint;
    hint.wrist_m = kin.world_from_bone[0].translation();
    hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
    HandSegmentation seg, uncut;
    s = segmenter.Segment(frames[i].depth, frames[i].depth_camera, o.tracker.segmentation, &hint,
                          &seg);
    SegmentationOptions uncut_options = o.tracker.segmentation;
    uncut_options.cut_forearm = false;
    uncut_options.score_candidates = false;  // as FitHandModel: the whole blob
    if (s.ok())
      s = segmenter.Segment(frames[i].depth, frames[i].depth_camera, uncut_options, nullptr,
                            &uncut);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
    PointFrame pf, whole;
    BuildPointFrame(frames[i], seg, o.points_per_frame, &pf);
    BuildPointFrame(frames[i], uncut, 20, &whole);
    pf.mask = std::move(whole.mask);
    pf.distance_px = std::move(whole.distance_px);
    data.push_back(std::move(pf));
  }
  auto evaluate = [&](const char* label, const HandShape& shape, std::vector<Dofs> poses,
                      int steps) {
    const HandModel m = ApplyHandShape(cost_base, shape);
    const Skeleton sk(m.skeleton);
    Terms t;
    for (size_t f = 0; f < data.size(); ++f) {
      if (steps > 0)
        poses[f] = RefinePose(m, sk, poses[f], &data[f], o, steps);
      else
        FindTipTargets(m, sk, poses[f], &data[f]);
      AddFrameTerms(m, sk, poses[f], data[f], o, &t);
    }
    const double n = static_cast<double>(data.size());
    std::printf("%-26s scale %.3f  data->model %.4e  model->data %.4e  tip %.4e  total %.4e\n",
                label, shape.scale, t.d2m / n, t.m2d / n, t.tip / n,
                (t.d2m + t.m2d + t.tip + t.lim) / n);
    std::printf("  data->model by nearest part (cost, mean signed distance mm, share):");
    for (int g = 0; g < kGroups; ++g)
      std::printf(" %s %.2e %.2f %.2f", kGroupNames[g], t.d2m_group[g] / n,
                  t.count[g] > 0 ? t.signed_mm[g] / t.count[g] : 0.0,
                  t.count[g] / (t.count[0] + t.count[1] + t.count[2] + t.count[3] + t.count[4]));
    std::printf("\n  outline samples by part:");
    for (int g = 0; g < kGroups; ++g) std::printf(" %s %.2e", kGroupNames[g], t.outline[g] / n);
    std::printf("\n");
  };
  evaluate("truth, true poses", truth_shape, gt_dofs, 0);
  FitSummary summary;
  const Dofs p0 = gt_dofs[0];
  s = FitHandModel(frames, base, &p0, o, &summary);
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  std::vector<Dofs> fitted_poses(summary.poses.begin(), summary.poses.end());
  evaluate("fitted, fitted poses", summary.shape, fitted_poses, 0);
  if (path_steps > 0) {
    const Eigen::VectorXd a = truth_shape.ToLogVector(), b = summary.shape.ToLogVector();
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0, 1.25}) {
      char label[64];
      std::snprintf(label, sizeof label, "path t=%.2f", t);
      evaluate(label, HandShape::FromLogVector(a + t * (b - a)), gt_dofs, path_steps);
    }
  }
  double worst = 0, mean = 0;
  std::printf("fit: cost after the scale search %.5e, final %.5e\n", summary.initial_objective,
              summary.final_objective);
  std::printf("fit: search costs");
  for (size_t c = 0; c < summary.search_costs.size(); ++c)
    std::printf(" %.2f:%.4e", o.scale_candidates[c], summary.search_costs[c]);
  std::printf("\n");
  if (!save_path.empty()) {
    s = SaveHandModel(save_path, summary.model);
    if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  }
  std::printf("fit: scale %.4f, finger factors", summary.shape.scale);
  for (double g : summary.shape.finger_factors) std::printf(" %.3f", g);
  std::printf(", size factors");
  for (double g : summary.shape.size_factors) std::printf(" %.3f", g);
  std::printf("\nsigned bone length errors (mm):");
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int b = LengthBone(i);
    const double e = (BoneLength(summary.model.skeleton, b) - BoneLength(truth.skeleton, b)) * 1e3;
    std::printf(" %+.1f", e);
    worst = std::max(worst, std::abs(e));
    mean += std::abs(e) / kNumLengthBones;
  }
  std::printf("\nbone length error: mean %.2f mm, max %.2f mm; %.1f s\n", mean, worst,
              summary.seconds);
  return 0;
}

}  // namespace
}  // namespace gausshand

int main(int argc, char** argv) { return gausshand::Run(argc, argv); }
