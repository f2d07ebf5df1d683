#include "gausshand/tracker/confidence.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "gausshand/projection/projection.h"

namespace gausshand {
namespace {

constexpr const char* kCueNames[] = {"similarity",   "coverage",     "far_fraction", "unsupported_fraction",
                                     "shape_score",  "has_previous", "motion_mm"};

double Sigmoid(double x) {
  // Written for both signs so that exp never overflows.
  if (x >= 0) return 1.0 / (1.0 + std::exp(-x));
  const double e = std::exp(x);
  return e / (1.0 + e);
}

}  // namespace

bool ConfidenceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("confidence options: ") + m); };
  if (!std::isfinite(bias)) return fail("bias must be finite");
  for (double w : weights)
    if (!std::isfinite(w)) return fail("weights must be finite");
  if (!(far_distance_m > 0 && std::isfinite(far_distance_m))) return fail("far_distance_m must be > 0");
  if (!(unsupported_depth_m > 0 && std::isfinite(unsupported_depth_m)))
    return fail("unsupported_depth_m must be > 0");
  if (!(max_shape_score > 0 && std::isfinite(max_shape_score))) return fail("max_shape_score must be > 0");
  if (!(max_motion_mm > 0 && std::isfinite(max_motion_mm))) return fail("max_motion_mm must be > 0");
  return true;
}

bool ConfidenceFitOptions::IsValid(std::string* error) const {
  if (!(l2 >= 0 && std::isfinite(l2)) || max_iterations < 1) {
    if (error) *error = "confidence fit options: need l2 >= 0 and max_iterations >= 1";
    return false;
  }
  return true;
}

std::array<double, kNumConfidenceFeatures> ConfidenceFeatures(const ConfidenceCues& c, const ConfidenceOptions& o) {
  return {c.similarity,
          c.coverage,
          c.far_fraction,
          c.unsupported_fraction,
          std::clamp(c.shape_score, 0.0, o.max_shape_score) / o.max_shape_score,
          c.has_previous ? std::clamp(c.motion_mm, 0.0, o.max_motion_mm) / o.max_motion_mm : 0.0,
          c.has_previous ? 0.0 : 1.0};
}

const std::array<const char*, kNumConfidenceFeatures>& ConfidenceFeatureNames() {
  static const std::array<const char*, kNumConfidenceFeatures> names = {
      "similarity", "coverage", "far_fraction", "unsupported_fraction", "shape_score", "motion", "start"};
  return names;
}

double ConfidenceFromCues(const ConfidenceCues& cues, const ConfidenceOptions& options) {
  const std::array<double, kNumConfidenceFeatures> f = ConfidenceFeatures(cues, options);
  double x = options.bias;
  for (int k = 0; k < kNumConfidenceFeatures; ++k) x += options.weights[k] * f[k];
  return Sigmoid(x);
}

double SimilarityConfidence(double similarity, double low, double high) {
  return std::clamp((similarity - low) / (high - low), 0.0, 1.0);
}

void MeasureFitCues(const HandModel& model, const PoseKinematics& kinematics, const Camera& camera,
                    const DepthImage& depth, const ImageGaussians& image, const HandSegmentation& segmentation,
                    const ConfidenceOptions& options, std::vector<WorldGaussian>* work, ConfidenceCues* cues) {
  GH_CHECK(work != nullptr && cues != nullptr, "MeasureFitCues outputs");
  PoseGaussians(model, kinematics, work);
  const std::vector<WorldGaussian>& world = *work;
  const bool iso = model.kind == GaussianKind::kIsotropic;
  // A data point is near the model when |p - mean| <= sigma + far_distance_m for some
  // Gaussian (squared, no square roots; the first such Gaussian ends the search).
  constexpr int kMaxStackGaussians = 256;
  double reach2_stack[kMaxStackGaussians];
  std::vector<double> reach2_heap;
  double* reach2 = reach2_stack;
  if (world.size() > kMaxStackGaussians) {
    reach2_heap.resize(world.size());
    reach2 = reach2_heap.data();
  }
  for (size_t i = 0; i < world.size(); ++i) {
    const double r = (iso ? world[i].sigma : std::sqrt(world[i].covariance.trace() / 3.0)) + options.far_distance_m;
    reach2[i] = r * r;
  }

  // Data far from the model: image Gaussians' 3D points against the model's spheres.
  double far = 0.0, total = 0.0;
  for (const ImageGaussian& ig : image.gaussians) {
    const Eigen::Vector3d p = camera.Unproject(ig.mean_px.x(), ig.mean_px.y(), ig.depth_m);
    bool near = false;
    for (size_t i = 0; i < world.size() && !near; ++i) near = (p - world[i].mean).squaredNorm() <= reach2[i];
    total += ig.pixel_count;
    if (!near) far += ig.pixel_count;
  }
  cues->far_fraction = total > 0 ? far / total : 1.0;

  // Model with no data behind it.
  int visible = 0, unsupported = 0;
  for (const WorldGaussian& g : world) {
    const ProjectedGaussian q = ProjectGaussian(camera, g, model.kind);
    if (!q.visible) continue;
    ++visible;
    const int x = static_cast<int>(std::floor(q.mean_px.x())), y = static_cast<int>(std::floor(q.mean_px.y()));
    bool supported = false;
    if (depth.Contains(x, y) && depth.at(x, y) > 0) {
      const double z = depth.at(x, y);
      const bool hand = segmentation.mask.Contains(x, y) && segmentation.mask.at(x, y) != 0;
      supported = z < q.depth_m - options.unsupported_depth_m ||  // an occluder in front
                  (hand && std::abs(z - q.depth_m) <= options.unsupported_depth_m);
    }
    if (!supported) ++unsupported;
  }
  cues->unsupported_fraction = visible > 0 ? static_cast<double>(unsupported) / visible : 1.0;
}

std::map<std::string, double> ConfidenceCuesToMap(const ConfidenceCues& c) {
  return {{kCueNames[0], c.similarity},           {kCueNames[1], c.coverage},
          {kCueNames[2], c.far_fraction},         {kCueNames[3], c.unsupported_fraction},
          {kCueNames[4], c.shape_score},           {kCueNames[5], c.has_previous ? 1.0 : 0.0},
          {kCueNames[6], c.motion_mm}};
}

Status ConfidenceCuesFromMap(const std::map<std::string, double>& map, ConfidenceCues* c) {
  double v[7];
  for (int k = 0; k < 7; ++k) {
    const auto it = map.find(kCueNames[k]);
    if (it == map.end()) return Status::Error(std::string("confidence cues: \"") + kCueNames[k] + "\" missing");
    if (!std::isfinite(it->second))
      return Status::Error(std::string("confidence cues: \"") + kCueNames[k] + "\" must be finite");
    v[k] = it->second;
  }
  c->similarity = v[0];
  c->coverage = v[1];
  c->far_fraction = v[2];
  c->unsupported_fraction = v[3];
  c->shape_score = v[4];
  c->has_previous = v[5] != 0.0;
  c->motion_mm = v[6];
  return Status::Ok();
}

Status FitConfidenceModel(const std::vector<std::array<double, kNumConfidenceFeatures>>& features,
                          const std::vector<bool>& labels, const ConfidenceFitOptions& fit,
                          ConfidenceOptions* options, ConfidenceFitSummary* summary) {
  GH_CHECK(options != nullptr && summary != nullptr, "FitConfidenceModel outputs");
  *summary = ConfidenceFitSummary();
  std::string error;
  if (!fit.IsValid(&error)) return Status::Error(error);
  if (features.size() != labels.size())
    return Status::Error("confidence fit: " + std::to_string(features.size()) + " feature rows, " +
                         std::to_string(labels.size()) + " labels");
  const size_t positives = std::count(labels.begin(), labels.end(), true);
  if (positives == 0 || positives == labels.size())
    return Status::Error("confidence fit: need both positive and negative samples");
  constexpr int n = kNumConfidenceFeatures + 1;  // bias first
  using Vec = Eigen::Matrix<double, n, 1>;
  using Mat = Eigen::Matrix<double, n, n>;
  for (const auto& row : features)
    for (double f : row)
      if (!std::isfinite(f)) return Status::Error("confidence fit: a feature is not finite");
  const double m = static_cast<double>(features.size());
  Vec beta = Vec::Zero();
  auto row_of = [&](size_t i) {
    Vec x;
    x[0] = 1.0;
    for (int k = 0; k < kNumConfidenceFeatures; ++k) x[k + 1] = features[i][k];
    return x;
  };
  // Maximizes (1/m) sum log p(label) - l2/2 |w|^2 (IRLS: Newton steps on a concave objective).
  for (int it = 0; it < fit.max_iterations; ++it) {
    Vec g = Vec::Zero();
    Mat H = Mat::Zero();
    for (size_t i = 0; i < features.size(); ++i) {
      const Vec x = row_of(i);
      const double p = Sigmoid(beta.dot(x));
      g += ((labels[i] ? 1.0 : 0.0) - p) / m * x;
      H += std::max(p * (1 - p), 1e-12) / m * x * x.transpose();
    }
    for (int k = 1; k < n; ++k) {
      g[k] -= fit.l2 * beta[k];
      H(k, k) += fit.l2;
    }
    H(0, 0) += 1e-12;
    const Vec step = H.ldlt().solve(g);
    if (!step.allFinite()) return Status::Error("confidence fit: singular system (features collinear?)");
    beta += step;
    summary->iterations = it + 1;
    if (step.norm() < 1e-9) {
      summary->converged = true;
      break;
    }
  }
  double ll = 0;
  for (size_t i = 0; i < features.size(); ++i) {
    const double p = Sigmoid(beta.dot(row_of(i)));
    ll += std::log(std::max(labels[i] ? p : 1 - p, 1e-300));
  }
  summary->log_likelihood = ll / m;
  summary->message = summary->converged ? "converged" : "iteration limit reached";
  options->bias = beta[0];
  for (int k = 0; k < kNumConfidenceFeatures; ++k) options->weights[k] = beta[k + 1];
  return Status::Ok();
}

}  // namespace gausshand
