// libFuzzer harness: gesture rule files (ParseRules). Parsed rules must be resolved,
// serialize and parse again, and evaluate to scores in [0, 1].
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "gausshand/gestures/rules.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string source = "fuzz_rules.json";
  RuleSet rules;
  const Status status = ParseRules(fuzz::ToString(data, size), source, &rules);
  fuzz::CheckStatus(status, source);
  if (!status.ok()) return 0;
  RuleSet again;
  const Status round_trip = ParseRules(SerializeRules(rules), source, &again);
  if (!round_trip.ok()) fuzz::FuzzFail("round trip failed: " + round_trip.message());
  PoseFeatures features;
  features.values.assign(FeatureNames().size(), 0.5);
  for (const RuleScore& s : EvaluateRules(rules, features))
    if (!(s.score >= 0.0 && s.score <= 1.0)) fuzz::FuzzFail("score outside [0, 1]");
  return 0;
}
