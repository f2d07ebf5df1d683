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
  if (!fuzz::ParseInput(data, size, source, ParseRules, &rules)) return 0;
  fuzz::ParseAgain<RuleSet>(SerializeRules(rules), source, ParseRules);
  PoseFeatures features;
  features.values.assign(FeatureNames().size(), 0.5);
  for (const RuleScore& s : EvaluateRules(rules, features))
    if (!(s.score >= 0.0 && s.score <= 1.0)) fuzz::FuzzFail("score outside [0, 1]");
  return 0;
}
