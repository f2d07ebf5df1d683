// libFuzzer harness: $1 template files (ParseDollarTemplates). Parsed templates must be
// usable by the recognizer, which must return a finite score.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "gausshand/gestures/dollar.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string source = "fuzz_templates.json";
  std::vector<NamedStroke> templates;
  if (!fuzz::ParseInput(data, size, source, ParseDollarTemplates, &templates)) return 0;
  DollarRecognizer recognizer;
  int added = 0;
  for (const NamedStroke& t : templates) {
    if (!recognizer.AddTemplate(t.name, t.points).ok()) continue;
    if (++added == 8) break;  // keep each input fast
  }
  const Stroke candidate = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0.5}};
  const DollarResult result = recognizer.Recognize(candidate);
  if (added > 0 && !std::isfinite(result.score)) fuzz::FuzzFail("non-finite score");
  return 0;
}
