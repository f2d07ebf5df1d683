#include "gausshand/gestures/dynamic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gesture_file.h"
#include "gausshand/gestures/features.h"
#include "gausshand/gestures/synthetic.h"

namespace gausshand {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "gausshand.dynamic_gestures";
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

json MatrixToJson(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (int i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

bool NestingWithin(const json& j, int levels) {
  if (!j.is_structured()) return true;
  if (levels == 0) return false;
  for (const auto& v : j)
    if (!NestingWithin(v, levels - 1)) return false;
  return true;
}

Status MatrixFromJson(const json& j, const std::string& where, Eigen::MatrixXd* m) {
  if (!j.is_array() || j.empty() || !j[0].is_array() || j[0].empty())
    return Status::Error(where + ": must be a non-empty array of rows");
  const size_t cols = j[0].size();
  m->resize(static_cast<int>(j.size()), static_cast<int>(cols));
  for (size_t r = 0; r < j.size(); ++r) {
    if (!j[r].is_array() || j[r].size() != cols)
      return Status::Error(where + "[" + std::to_string(r) + "]: must have " +
                           std::to_string(cols) + " numbers");
    for (size_t c = 0; c < cols; ++c) {
      if (!j[r][c].is_number())
        return Status::Error(where + "[" + std::to_string(r) + "][" + std::to_string(c) +
                             "]: must be a number");
      (*m)(static_cast<int>(r), static_cast<int>(c)) = j[r][c].get<double>();
    }
  }
  return Status::Ok();
}

json HmmToJson(const DiscreteHmm& h) {
  json v = json::array();
  for (int i = 0; i < h.pi().size(); ++i) v.push_back(h.pi()[i]);
  return {{"end_in_last_state", h.end_in_last_state()}, {"pi", v}, {"a", MatrixToJson(h.a())},
          {"b", MatrixToJson(h.b())}};
}

Status HmmFromJson(const json& j, const std::string& where, int num_symbols, DiscreteHmm* h) {
  if (!j.is_object()) return Status::Error(where + ": must be an object");
  if (!j.contains("pi") || !j["pi"].is_array() || j["pi"].empty())
    return Status::Error(where + ".pi: must be a non-empty array");
  Eigen::VectorXd pi(static_cast<int>(j["pi"].size()));
  for (size_t i = 0; i < j["pi"].size(); ++i) {
    if (!j["pi"][i].is_number()) return Status::Error(where + ".pi: must hold numbers");
    pi[static_cast<int>(i)] = j["pi"][i].get<double>();
  }
  Eigen::MatrixXd a, b;
  if (!j.contains("a")) return Status::Error(where + ".a: missing");
  GH_RETURN_IF_ERROR(MatrixFromJson(j["a"], where + ".a", &a));
  if (!j.contains("b")) return Status::Error(where + ".b: missing");
  GH_RETURN_IF_ERROR(MatrixFromJson(j["b"], where + ".b", &b));
  if (b.cols() != num_symbols)
    return Status::Error(where + ".b: must have " + std::to_string(num_symbols) +
                         " columns (the symbol count)");
  bool end_last = false;
  if (j.contains("end_in_last_state")) {
    if (!j["end_in_last_state"].is_boolean())
      return Status::Error(where + ".end_in_last_state: must be a boolean");
    end_last = j["end_in_last_state"].get<bool>();
  }
  return h->SetParameters(pi, a, b, end_last).WithContext(where);
}

// Initial emissions from an equal split of each sequence over the states (a segmental
// start for Baum-Welch; the uniform start converges more slowly and to worse optima).
void SegmentalInit(const std::vector<std::vector<int>>& sequences, double floor, DiscreteHmm* h) {
  const int N = h->num_states(), M = h->num_symbols();
  Eigen::MatrixXd b = Eigen::MatrixXd::Constant(N, M, floor);
  for (const auto& s : sequences) {
    const int T = static_cast<int>(s.size());
    for (int t = 0; t < T; ++t) b(std::min(N - 1, t * N / std::max(1, T)), s[t]) += 1.0;
  }
  for (int i = 0; i < N; ++i) b.row(i) /= b.row(i).sum();
  const Status st = h->SetParameters(h->pi(), h->a(), b, h->end_in_last_state());
  GH_CHECK(st.ok(), st.message());
}

std::vector<DynamicSegment> SpotSegments(const DynamicGestureModelSet& set, const RuleSet& rules,
                                         const std::vector<HandJoints>& joints,
                                         const std::vector<double>& time_s, Handedness h) {
  DynamicGestureSpotter spotter(set.symbols, set.spotting);
  std::vector<DynamicSegment> out;
  for (size_t i = 0; i < joints.size(); ++i) {
    PoseFeatures f;
    int shape = static_cast<int>(set.symbols.shapes.size());
    if (ComputePoseFeatures(joints[i], h, rules.feature_options, &f).ok())
      shape = ShapeIndex(set.symbols, rules, EvaluateRules(rules, f));
    DynamicSegment seg;
    if (spotter.Push(static_cast<int>(i), time_s[i], shape, PalmCentroid(joints[i]), &seg))
      out.push_back(seg);
  }
  DynamicSegment seg;
  if (spotter.Flush(&seg)) out.push_back(seg);
  return out;
}

// Performance i of robot command c, drawn from the series starting at `first_seed`: speed
// in [speed_min, speed_min + speed_span), hand scale in [scale_min, scale_min + scale_span).
// `rng`, seeded with the performance's seed, is left for further draws.
PerformanceOptions DrawPerformance(uint32_t first_seed, size_t c, int i, double speed_min,
                                   double speed_span, double scale_min, double scale_span,
                                   std::mt19937* rng) {
  PerformanceOptions po;
  po.seed = first_seed + static_cast<uint32_t>(c * 100000 + i);
  rng->seed(po.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  po.speed = speed_min + speed_span * u(*rng);
  po.hand_scale = scale_min + scale_span * u(*rng);
  return po;
}

}  // namespace

const char* MotionSymbolName(int motion) {
  static const char* kNames[kNumMotionSymbols] = {"still", "right", "left",    "up",
                                                  "down",  "forward", "backward"};
  return motion >= 0 && motion < kNumMotionSymbols ? kNames[motion] : "?";
}

bool DynamicSymbolOptions::IsValid(std::string* error) const {
  if (frames_per_symbol < 1) return Invalid(error, "frames_per_symbol must be >= 1");
  if (!(still_speed_mps > 0) || !std::isfinite(still_speed_mps))
    return Invalid(error, "still_speed_mps must be > 0");
  for (const auto& s : shapes)
    if (s.empty()) return Invalid(error, "shape names must not be empty");
  return true;
}

bool DynamicSpottingOptions::IsValid(std::string* error) const {
  if (pre_roll_symbols < 0) return Invalid(error, "pre_roll_symbols must be >= 0");
  if (end_rest_symbols < 1) return Invalid(error, "end_rest_symbols must be >= 1");
  if (min_active_symbols < 1) return Invalid(error, "min_active_symbols must be >= 1");
  if (max_symbols < min_active_symbols + 1)
    return Invalid(error, "max_symbols must be > min_active_symbols");
  if (!std::isfinite(min_margin)) return Invalid(error, "min_margin must be finite");
  return true;
}

int MotionSymbol(const Eigen::Vector3d& d, double dt_s, double still_speed_mps) {
  if (!(dt_s > 0) || !d.allFinite()) return 0;
  if (d.norm() / dt_s < still_speed_mps) return 0;
  int axis = 0;
  d.cwiseAbs().maxCoeff(&axis);
  static const int kPositive[3] = {1, 4, 6};  // +x right, +y down, +z backward
  static const int kNegative[3] = {2, 3, 5};  // -x left, -y up, -z forward
  return d[axis] >= 0 ? kPositive[axis] : kNegative[axis];
}

Eigen::Vector3d PalmCentroid(const HandJoints& j) {
  static const int kRigid[] = {kWrist, kPalm, kIndexMetacarpal, kMiddleMetacarpal,
                               kRingMetacarpal, kLittleMetacarpal, kIndexProximal,
                               kMiddleProximal, kRingProximal, kLittleProximal};
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k : kRigid) c += j.positions[k];
  return c / static_cast<double>(std::size(kRigid));
}

DynamicGestureSpotter::DynamicGestureSpotter(const DynamicSymbolOptions& symbols,
                                             const DynamicSpottingOptions& spotting)
    : symbol_options_(symbols), spotting_options_(spotting) {
  std::string error;
  GH_CHECK(symbols.IsValid(&error), error);
  GH_CHECK(spotting.IsValid(&error), error);
  Reset();
}

void DynamicGestureSpotter::Reset() {
  shape_votes_.assign(symbol_options_.shapes.size() + 1, 0);
  frames_in_symbol_ = 0;
  have_anchor_ = false;
  previous_shape_ = -1;
  history_.clear();
  recent_.clear();
  in_segment_ = false;
  current_ = DynamicSegment();
  active_count_ = 0;
  rest_run_ = 0;
}

bool DynamicGestureSpotter::EndSegment(DynamicSegment* segment) {
  in_segment_ = false;
  const int keep = std::min<int>(spotting_options_.pre_roll_symbols,
                                 static_cast<int>(current_.symbols.size()));
  recent_.assign(current_.symbols.end() - keep, current_.symbols.end());
  const bool ok = active_count_ >= spotting_options_.min_active_symbols;
  if (ok && segment) *segment = current_;
  return ok;
}

bool DynamicGestureSpotter::Flush(DynamicSegment* segment) {
  if (!in_segment_) return false;
  return EndSegment(segment);
}

bool DynamicGestureSpotter::Push(int frame, double time_s, int shape,
                                 const Eigen::Vector3d& palm_m, DynamicSegment* segment) {
  const int num_shapes = static_cast<int>(symbol_options_.shapes.size());
  GH_CHECK(shape >= 0 && shape <= num_shapes, "shape index out of range");
  if (!have_anchor_) {
    have_anchor_ = true;
    anchor_palm_ = palm_m;
    anchor_time_s_ = time_s;
    symbol_start_frame_ = frame;
    symbol_start_time_s_ = time_s;
  }
  ++shape_votes_[shape];
  if (++frames_in_symbol_ < symbol_options_.frames_per_symbol) return false;
  // One symbol is complete.
  const int sh = static_cast<int>(
      std::max_element(shape_votes_.begin(), shape_votes_.end()) - shape_votes_.begin());
  const int motion = palm_m.allFinite() && anchor_palm_.allFinite()
                         ? MotionSymbol(palm_m - anchor_palm_, time_s - anchor_time_s_,
                                        symbol_options_.still_speed_mps)
                         : 0;
  const int symbol = sh * kNumMotionSymbols + motion;
  const bool rest = motion == 0 && (previous_shape_ < 0 || sh == previous_shape_);
  previous_shape_ = sh;
  history_.push_back(symbol);
  std::fill(shape_votes_.begin(), shape_votes_.end(), 0);
  frames_in_symbol_ = 0;
  anchor_palm_ = palm_m;
  anchor_time_s_ = time_s;
  const int start_frame = symbol_start_frame_;
  const double start_time = symbol_start_time_s_;
  symbol_start_frame_ = frame + 1;
  symbol_start_time_s_ = time_s;
  if (!in_segment_) {
    if (rest) {
      recent_.push_back(symbol);
      if (static_cast<int>(recent_.size()) > spotting_options_.pre_roll_symbols)
        recent_.erase(recent_.begin());
      return false;
    }
    in_segment_ = true;
    current_ = DynamicSegment();
    current_.symbols = recent_;
    current_.symbols.push_back(symbol);
    current_.start_frame = start_frame;
    current_.start_time_s = start_time;
    recent_.clear();
    active_count_ = 1;
    rest_run_ = 0;
  } else {
    current_.symbols.push_back(symbol);
    if (rest) {
      ++rest_run_;
    } else {
      rest_run_ = 0;
      ++active_count_;
    }
  }
  current_.end_frame = frame;
  current_.end_time_s = time_s;
  if (rest_run_ >= spotting_options_.end_rest_symbols ||
      static_cast<int>(current_.symbols.size()) >= spotting_options_.max_symbols)
    return EndSegment(segment);
  return false;
}

DynamicRecognition ClassifyDynamicSegment(const DynamicGestureModelSet& set,
                                          const std::vector<int>& symbols) {
  DynamicRecognition r;
  r.log_likelihood = kNegInf;
  for (size_t m = 0; m < set.models.size(); ++m) {
    const double ll = set.models[m].LogLikelihood(symbols);
    if (ll > r.log_likelihood) {
      r.log_likelihood = ll;
      r.model = static_cast<int>(m);
    }
  }
  r.garbage_log_likelihood =
      set.garbage.num_states() > 0 ? set.garbage.LogLikelihood(symbols) : kNegInf;
  if (r.model < 0 || !std::isfinite(r.log_likelihood)) {
    r.model = -1;
    return r;
  }
  r.name = set.names[r.model];
  const double margin = std::isfinite(r.garbage_log_likelihood)
                            ? r.log_likelihood - r.garbage_log_likelihood
                            : std::numeric_limits<double>::infinity();
  r.accepted = margin > set.spotting.min_margin;
  r.score = std::isfinite(margin)
                ? 1.0 / (1.0 + std::exp(-margin / std::max<size_t>(1, symbols.size())))
                : 1.0;
  return r;
}

int ShapeIndex(const DynamicSymbolOptions& options, const RuleSet& rules,
               const std::vector<RuleScore>& scores) {
  for (size_t i = 0; i < options.shapes.size(); ++i) {
    const int g = rules.Find(options.shapes[i]);
    if (g >= 0 && g < static_cast<int>(scores.size()) && scores[g].active)
      return static_cast<int>(i);
  }
  return static_cast<int>(options.shapes.size());
}

Status ParseDynamicModels(const std::string& text, const std::string& source,
                          DynamicGestureModelSet* set) {
  GH_CHECK(set != nullptr, "model set output is null");
  json root;
  GH_RETURN_IF_ERROR(gestures_internal::ParseVersionedJson(text, source, kFormat, &root));
  auto err = [&](const std::string& field, const std::string& what) {
    return gestures_internal::FieldError(source, field, what);
  };
  DynamicGestureModelSet out;
  try {
    if (root.contains("symbols")) {
      const json& s = root["symbols"];
      if (!s.is_object()) return err("symbols", "must be an object");
      if (s.contains("frames_per_symbol")) {
        if (!s["frames_per_symbol"].is_number_integer())
          return err("symbols.frames_per_symbol", "must be an integer");
        out.symbols.frames_per_symbol = s["frames_per_symbol"].get<int>();
      }
      if (s.contains("still_speed_mps")) {
        if (!s["still_speed_mps"].is_number())
          return err("symbols.still_speed_mps", "must be a number");
        out.symbols.still_speed_mps = s["still_speed_mps"].get<double>();
      }
      if (s.contains("shapes")) {
        if (!s["shapes"].is_array()) return err("symbols.shapes", "must be an array of names");
        out.symbols.shapes.clear();
        for (const auto& n : s["shapes"]) {
          if (!n.is_string()) return err("symbols.shapes", "must be an array of names");
          out.symbols.shapes.push_back(n.get<std::string>());
        }
      }
      std::string e;
      if (!out.symbols.IsValid(&e)) return err("symbols", e);
    }
    if (root.contains("spotting")) {
      const json& s = root["spotting"];
      if (!s.is_object()) return err("spotting", "must be an object");
      for (const char* key : {"pre_roll_symbols", "end_rest_symbols", "min_active_symbols",
                              "max_symbols"}) {
        if (!s.contains(key)) continue;
        if (!s[key].is_number_integer()) return err(std::string("spotting.") + key, "must be an integer");
        const int v = s[key].get<int>();
        if (std::string(key) == "pre_roll_symbols") out.spotting.pre_roll_symbols = v;
        if (std::string(key) == "end_rest_symbols") out.spotting.end_rest_symbols = v;
        if (std::string(key) == "min_active_symbols") out.spotting.min_active_symbols = v;
        if (std::string(key) == "max_symbols") out.spotting.max_symbols = v;
      }
      if (s.contains("min_margin")) {
        if (!s["min_margin"].is_number()) return err("spotting.min_margin", "must be a number");
        out.spotting.min_margin = s["min_margin"].get<double>();
      }
      std::string e;
      if (!out.spotting.IsValid(&e)) return err("spotting", e);
    }
    const int M = out.symbols.num_symbols();
    if (!root.contains("models") || !root["models"].is_array() || root["models"].empty())
      return err("models", "must be a non-empty array");
    for (size_t i = 0; i < root["models"].size(); ++i) {
      const std::string field = "models[" + std::to_string(i) + "]";
      const json& jm = root["models"][i];
      if (!jm.is_object() || !jm.contains("name") || !jm["name"].is_string() ||
          jm["name"].get<std::string>().empty())
        return err(field + ".name", "must be a non-empty string");
      DiscreteHmm h;
      GH_RETURN_IF_ERROR(HmmFromJson(jm, source + ": " + field, M, &h));
      out.names.push_back(jm["name"].get<std::string>());
      out.models.push_back(h);
    }
    if (root.contains("garbage"))
      GH_RETURN_IF_ERROR(HmmFromJson(root["garbage"], source + ": garbage", M, &out.garbage));
    if (root.contains("training")) {
      // dump() recurses once per level: refuse absurd nesting instead of overflowing the stack.
      if (!NestingWithin(root["training"], 64)) return err("training", "nested deeper than 64 levels");
      out.training_note = root["training"].dump();
    }
  } catch (const json::exception& e) {
    return Status::Error(source + ": " + e.what());
  }
  *set = std::move(out);
  return Status::Ok();
}

Status LoadDynamicModels(const std::string& path, DynamicGestureModelSet* set) {
  return gestures_internal::LoadFile(path, ParseDynamicModels, set);
}

std::string SerializeDynamicModels(const DynamicGestureModelSet& set) {
  json root = gestures_internal::VersionedJson(kFormat);
  root["symbols"] = {{"frames_per_symbol", set.symbols.frames_per_symbol},
                     {"still_speed_mps", set.symbols.still_speed_mps},
                     {"shapes", set.symbols.shapes}};
  root["spotting"] = {{"pre_roll_symbols", set.spotting.pre_roll_symbols},
                      {"end_rest_symbols", set.spotting.end_rest_symbols},
                      {"min_active_symbols", set.spotting.min_active_symbols},
                      {"max_symbols", set.spotting.max_symbols},
                      {"min_margin", set.spotting.min_margin}};
  json models = json::array();
  for (size_t i = 0; i < set.models.size(); ++i) {
    json m = HmmToJson(set.models[i]);
    m["name"] = set.names[i];
    models.push_back(m);
  }
  root["models"] = models;
  if (set.garbage.num_states() > 0) root["garbage"] = HmmToJson(set.garbage);
  if (!set.training_note.empty()) {
    json note = json::parse(set.training_note, nullptr, false);
    root["training"] = note.is_discarded() ? json(set.training_note) : note;
  }
  return root.dump() + "\n";
}

Status SaveDynamicModels(const std::string& path, const DynamicGestureModelSet& set) {
  return WriteFileAtomically(path, SerializeDynamicModels(set));
}

bool RobotTrainingOptions::IsValid(std::string* error) const {
  if (train_per_command < 1) return Invalid(error, "train_per_command must be >= 1");
  if (test_per_command < 0) return Invalid(error, "test_per_command must be >= 0");
  if (states < 1) return Invalid(error, "states must be >= 1");
  if (out_degree < 1) return Invalid(error, "out_degree must be >= 1");
  std::string e;
  if (!train.IsValid(&e)) return Invalid(error, "train." + e);
  if (!symbols.IsValid(&e)) return Invalid(error, "symbols." + e);
  if (!spotting.IsValid(&e)) return Invalid(error, "spotting." + e);
  return true;
}

std::vector<DynamicRecognition> RecognizeDynamicStream(const DynamicGestureModelSet& set,
                                                       const RuleSet& rules,
                                                       const std::vector<HandJoints>& joints,
                                                       const std::vector<double>& time_s,
                                                       Handedness handedness) {
  GH_CHECK(joints.size() == time_s.size(), "joints and times differ in length");
  std::vector<DynamicRecognition> out;
  for (const DynamicSegment& s : SpotSegments(set, rules, joints, time_s, handedness)) {
    const DynamicRecognition r = ClassifyDynamicSegment(set, s.symbols);
    if (r.accepted) out.push_back(r);
  }
  return out;
}

Status TrainRobotCommandModels(const RobotTrainingOptions& options, const RuleSet& rules,
                               DynamicGestureModelSet* set, RobotTrainingReport* report) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("robot command training: " + error);
  for (const auto& s : options.symbols.shapes)
    if (rules.Find(s) < 0)
      return Status::Error("robot command training: the rules have no gesture '" + s + "'");
  const auto& names = RobotCommandNames();
  DynamicGestureModelSet out;
  out.symbols = options.symbols;
  out.spotting = options.spotting;
  out.names = names;
  const int M = out.symbols.num_symbols();
  std::vector<std::vector<int>> all;
  int training_segments = 0;
  for (size_t c = 0; c < names.size(); ++c) {
    std::vector<std::vector<int>> sequences;
    for (int i = 0; i < options.train_per_command; ++i) {
      std::mt19937 rng;
      const PerformanceOptions po =
          DrawPerformance(options.train_seed, c, i, 0.7, 0.7, 0.85, 0.3, &rng);
      const SyntheticPerformance p = MakeRobotCommandPerformance(names[c], po);
      const auto segments = SpotSegments(out, rules, p.joints, p.time_s, po.handedness);
      const DynamicSegment* longest = nullptr;
      for (const auto& s : segments)
        if (!longest || s.symbols.size() > longest->symbols.size()) longest = &s;
      if (longest) sequences.push_back(longest->symbols);
    }
    if (sequences.empty())
      return Status::Error("robot command training: no segment spotted for " + names[c]);
    training_segments += static_cast<int>(sequences.size());
    DiscreteHmm h = DiscreteHmm::LeftRight(options.states, M, options.out_degree, true);
    SegmentalInit(sequences, options.train.min_emission, &h);
    HmmTrainSummary summary;
    GH_RETURN_IF_ERROR(h.Train(sequences, options.train, &summary).WithContext(names[c]));
    out.models.push_back(h);
    all.insert(all.end(), sequences.begin(), sequences.end());
  }
  out.garbage = DiscreteHmm::Unigram(M, all, options.train.min_emission);
  std::ostringstream note;
  note << "{\"source\": \"gausshand train-gesture-hmms (synthetic robot-command performances)\", "
       << "\"train_per_command\": " << options.train_per_command
       << ", \"train_seed\": " << options.train_seed << ", \"states\": " << options.states
       << ", \"out_degree\": " << options.out_degree << "}";
  out.training_note = note.str();

  RobotTrainingReport rep;
  rep.names = names;
  rep.training_segments = training_segments;
  rep.confusion.assign(names.size(), std::vector<int>(names.size() + 1, 0));
  for (size_t c = 0; c < names.size(); ++c) {
    for (int i = 0; i < options.test_per_command; ++i) {
      std::mt19937 rng;
      PerformanceOptions po = DrawPerformance(options.test_seed, c, i, 0.6, 1.1, 0.75, 0.55, &rng);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      po.handedness = u(rng) < 0.5 ? Handedness::kRight : Handedness::kLeft;
      po.joint_jitter_m = 0.0015;
      po.dof_jitter_rad = 0.06;
      const SyntheticPerformance p = MakeRobotCommandPerformance(names[c], po);
      const auto found = RecognizeDynamicStream(out, rules, p.joints, p.time_s, po.handedness);
      int predicted = static_cast<int>(names.size());  // none
      if (found.size() == 1) predicted = found[0].model;
      if (found.size() > 1) {
        // Several accepted segments: count the performance as wrong unless all agree.
        predicted = found[0].model;
        for (const auto& r : found)
          if (r.model != predicted) predicted = static_cast<int>(names.size());
      }
      ++rep.confusion[c][predicted];
      ++rep.tests;
      if (predicted == static_cast<int>(c)) ++rep.correct;
    }
  }
  *set = std::move(out);
  if (report) *report = rep;
  return Status::Ok();
}

std::string RobotTrainingReport::Table() const {
  std::ostringstream out;
  out << "| true \\ recognized |";
  for (const auto& n : names) out << " " << n << " |";
  out << " none |\n|---|";
  for (size_t i = 0; i <= names.size(); ++i) out << "---|";
  out << "\n";
  for (size_t r = 0; r < names.size(); ++r) {
    out << "| " << names[r] << " |";
    for (int v : confusion[r]) out << " " << v << " |";
    out << "\n";
  }
  char buf[96];
  std::snprintf(buf, sizeof(buf), "recognition rate: %.2f %% (%d/%d)\n", 100.0 * recognition_rate(),
                correct, tests);
  out << buf;
  return out.str();
}

}  // namespace gausshand
