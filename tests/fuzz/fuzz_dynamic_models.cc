// libFuzzer harness: dynamic-gesture HMM files (ParseDynamicModels). Parsed models must
// classify a short symbol sequence without crashing and serialize and parse again.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "gausshand/gestures/dynamic.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string source = "fuzz_dynamic.json";
  DynamicGestureModelSet set;
  if (!fuzz::ParseInput(data, size, source, ParseDynamicModels, &set)) return 0;
  fuzz::ParseAgain<DynamicGestureModelSet>(SerializeDynamicModels(set), source, ParseDynamicModels);
  std::vector<int> symbols = {0, 0, 1, 1, 2};
  const int m = set.symbols.num_symbols();
  for (int& s : symbols) s = m > 0 ? s % m : 0;
  if (m > 0) {
    const DynamicRecognition r = ClassifyDynamicSegment(set, symbols);
    if (std::isnan(r.score) || std::isnan(r.log_likelihood)) fuzz::FuzzFail("NaN score");
  }
  return 0;
}
