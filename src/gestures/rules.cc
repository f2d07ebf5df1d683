#include "gausshand/gestures/rules.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gesture_file.h"

namespace gausshand {
namespace {

using gestures_internal::FieldError;
using gestures_internal::ReadNumber;
using nlohmann::json;

constexpr const char* kFormat = "gausshand.gesture_rules";

bool ParseOp(const std::string& s, CompareOp* op) {
  static const std::pair<const char*, CompareOp> kOps[] = {
      {"<", CompareOp::kLess},   {"<=", CompareOp::kLessEqual}, {">", CompareOp::kGreater},
      {">=", CompareOp::kGreaterEqual}, {"==", CompareOp::kEqual}, {"!=", CompareOp::kNotEqual}};
  for (const auto& [name, value] : kOps) {
    if (s == name) {
      *op = value;
      return true;
    }
  }
  return false;
}

Status ValidatePredicate(const FeaturePredicate& p, const std::string& source,
                         const std::string& field, FeaturePredicate* resolved) {
  *resolved = p;
  resolved->feature_index = FeatureIndex(p.feature);
  if (resolved->feature_index < 0)
    return FieldError(source, field + ".feature", "unknown feature '" + p.feature + "'");
  if (!std::isfinite(p.value)) return FieldError(source, field + ".value", "must be finite");
  if (!(p.softness > 0) || !std::isfinite(p.softness))
    return FieldError(source, field + ".softness", "must be positive and finite");
  return Status::Ok();
}

}  // namespace

const char* CompareOpName(CompareOp op) {
  switch (op) {
    case CompareOp::kLess: return "<";
    case CompareOp::kLessEqual: return "<=";
    case CompareOp::kGreater: return ">";
    case CompareOp::kGreaterEqual: return ">=";
    case CompareOp::kEqual: return "==";
    case CompareOp::kNotEqual: return "!=";
  }
  return "?";
}

int RuleSet::Find(const std::string& name) const {
  for (size_t i = 0; i < gestures.size(); ++i)
    if (gestures[i].name == name) return static_cast<int>(i);
  return -1;
}

Status ParseRules(const std::string& text, const std::string& source, RuleSet* rules) {
  GH_CHECK(rules != nullptr, "rules output is null");
  json root;
  GH_RETURN_IF_ERROR(gestures_internal::ParseVersionedJson(text, source, kFormat, &root));
  RuleSet out;
  if (root.contains("feature_options")) {
    const json& fo = root["feature_options"];
    if (!fo.is_object()) return FieldError(source, "feature_options", "must be an object");
    for (auto it = fo.begin(); it != fo.end(); ++it) {
      const std::string field = "feature_options." + it.key();
      double* target = nullptr;
      if (it.key() == "extended_threshold") target = &out.feature_options.extended_threshold;
      else if (it.key() == "thumb_extended_threshold")
        target = &out.feature_options.thumb_extended_threshold;
      else if (it.key() == "thumb_lateral_threshold")
        target = &out.feature_options.thumb_lateral_threshold;
      else if (it.key() == "thumb_max_bend_rad") target = &out.feature_options.thumb_max_bend_rad;
      else if (it.key() == "finger_max_bend_rad")
        target = &out.feature_options.finger_max_bend_rad;
      else return FieldError(source, field, "unknown option");
      GH_RETURN_IF_ERROR(ReadNumber(it.value(), source, field, target));
    }
    std::string error;
    if (!out.feature_options.IsValid(&error))
      return FieldError(source, "feature_options", error);
  }
  if (!root.contains("gestures") || !root["gestures"].is_array())
    return FieldError(source, "gestures", "must be an array");
  std::set<std::string> names;
  const json& gestures = root["gestures"];
  for (size_t g = 0; g < gestures.size(); ++g) {
    const std::string field = "gestures[" + std::to_string(g) + "]";
    const json& jg = gestures[g];
    if (!jg.is_object()) return FieldError(source, field, "must be an object");
    GestureRule rule;
    if (!jg.contains("name") || !jg["name"].is_string() || jg["name"].get<std::string>().empty())
      return FieldError(source, field + ".name", "must be a non-empty string");
    rule.name = jg["name"].get<std::string>();
    if (!names.insert(rule.name).second)
      return FieldError(source, field + ".name", "duplicate gesture '" + rule.name + "'");
    if (jg.contains("description")) {
      if (!jg["description"].is_string())
        return FieldError(source, field + ".description", "must be a string");
      rule.description = jg["description"].get<std::string>();
    }
    if (jg.contains("group")) {
      if (!jg["group"].is_string()) return FieldError(source, field + ".group", "must be a string");
      rule.group = jg["group"].get<std::string>();
    }
    for (auto it = jg.begin(); it != jg.end(); ++it) {
      if (it.key() != "name" && it.key() != "description" && it.key() != "group" &&
          it.key() != "all")
        return FieldError(source, field + "." + it.key(), "unknown field");
    }
    if (!jg.contains("all") || !jg["all"].is_array() || jg["all"].empty())
      return FieldError(source, field + ".all", "must be a non-empty array of predicates");
    for (size_t k = 0; k < jg["all"].size(); ++k) {
      const std::string pf = field + ".all[" + std::to_string(k) + "]";
      const json& jp = jg["all"][k];
      if (!jp.is_object()) return FieldError(source, pf, "must be an object");
      for (auto it = jp.begin(); it != jp.end(); ++it) {
        if (it.key() != "feature" && it.key() != "op" && it.key() != "value" &&
            it.key() != "softness")
          return FieldError(source, pf + "." + it.key(), "unknown field");
      }
      FeaturePredicate p;
      if (!jp.contains("feature") || !jp["feature"].is_string())
        return FieldError(source, pf + ".feature", "must be a string");
      p.feature = jp["feature"].get<std::string>();
      if (!jp.contains("op") || !jp["op"].is_string() ||
          !ParseOp(jp["op"].get<std::string>(), &p.op))
        return FieldError(source, pf + ".op", "must be one of < <= > >= == !=");
      if (!jp.contains("value")) return FieldError(source, pf + ".value", "missing");
      GH_RETURN_IF_ERROR(ReadNumber(jp["value"], source, pf + ".value", &p.value));
      if (jp.contains("softness"))
        GH_RETURN_IF_ERROR(ReadNumber(jp["softness"], source, pf + ".softness", &p.softness));
      FeaturePredicate resolved;
      GH_RETURN_IF_ERROR(ValidatePredicate(p, source, pf, &resolved));
      rule.all.push_back(resolved);
    }
    out.gestures.push_back(std::move(rule));
  }
  *rules = std::move(out);
  return Status::Ok();
}

Status LoadRules(const std::string& path, RuleSet* rules) {
  return gestures_internal::LoadFile(path, ParseRules, rules);
}

std::string SerializeRules(const RuleSet& rules) {
  json root = gestures_internal::VersionedJson(kFormat);
  root["feature_options"] = {
      {"extended_threshold", rules.feature_options.extended_threshold},
      {"thumb_extended_threshold", rules.feature_options.thumb_extended_threshold},
      {"thumb_lateral_threshold", rules.feature_options.thumb_lateral_threshold},
      {"thumb_max_bend_rad", rules.feature_options.thumb_max_bend_rad},
      {"finger_max_bend_rad", rules.feature_options.finger_max_bend_rad}};
  json gestures = json::array();
  for (const GestureRule& r : rules.gestures) {
    json jg;
    jg["name"] = r.name;
    if (!r.description.empty()) jg["description"] = r.description;
    if (!r.group.empty()) jg["group"] = r.group;
    json all = json::array();
    for (const FeaturePredicate& p : r.all) {
      json jp = {{"feature", p.feature}, {"op", CompareOpName(p.op)}, {"value", p.value}};
      if (p.softness != FeaturePredicate().softness) jp["softness"] = p.softness;
      all.push_back(jp);
    }
    jg["all"] = all;
    gestures.push_back(jg);
  }
  root["gestures"] = gestures;
  return root.dump(2) + "\n";
}

Status SaveRules(const std::string& path, const RuleSet& rules) {
  return WriteFileAtomically(path, SerializeRules(rules));
}

Status ResolveRules(RuleSet* rules) {
  GH_CHECK(rules != nullptr, "rules is null");
  for (size_t g = 0; g < rules->gestures.size(); ++g) {
    for (size_t k = 0; k < rules->gestures[g].all.size(); ++k) {
      FeaturePredicate& p = rules->gestures[g].all[k];
      FeaturePredicate resolved;
      GH_RETURN_IF_ERROR(ValidatePredicate(
          p, "rules", "gestures[" + std::to_string(g) + "].all[" + std::to_string(k) + "]",
          &resolved));
      p = resolved;
    }
  }
  return Status::Ok();
}

RuleScore EvaluateRule(const GestureRule& rule, const PoseFeatures& features) {
  RuleScore s;
  s.active = !rule.all.empty();
  s.score = rule.all.empty() ? 0.0 : 1.0;
  for (const FeaturePredicate& p : rule.all) {
    GH_CHECK(p.feature_index >= 0 && p.feature_index < static_cast<int>(features.values.size()),
             "unresolved rule predicate '" + p.feature + "'");
    const double v = features.values[p.feature_index];
    bool holds = false;
    double margin = 0.0;
    switch (p.op) {
      case CompareOp::kLess: holds = v < p.value; margin = p.value - v; break;
      case CompareOp::kLessEqual: holds = v <= p.value; margin = p.value - v; break;
      case CompareOp::kGreater: holds = v > p.value; margin = v - p.value; break;
      case CompareOp::kGreaterEqual: holds = v >= p.value; margin = v - p.value; break;
      case CompareOp::kEqual:
        holds = v == p.value;
        margin = holds ? p.softness : -std::abs(v - p.value);
        break;
      case CompareOp::kNotEqual:
        holds = v != p.value;
        margin = holds ? std::abs(v - p.value) : -p.softness;
        break;
    }
    double score = std::clamp(0.5 + margin / (2.0 * p.softness), 0.0, 1.0);
    // Keep the score on the right side of 0.5 at the exact threshold.
    if (holds && score <= 0.5) score = std::nextafter(0.5, 1.0);
    if (!holds && score > 0.5) score = 0.5;
    if (!holds) s.active = false;
    s.score = std::min(s.score, score);
  }
  return s;
}

std::vector<RuleScore> EvaluateRules(const RuleSet& rules, const PoseFeatures& features) {
  std::vector<RuleScore> out;
  out.reserve(rules.gestures.size());
  for (const GestureRule& r : rules.gestures) out.push_back(EvaluateRule(r, features));
  return out;
}

}  // namespace gausshand
