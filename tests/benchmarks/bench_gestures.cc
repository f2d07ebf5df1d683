// Cost of the gesture layer per frame (one hand): pose features, the 13 shipped rules, their
// spotting filters, and optionally the $1 trajectory recorder and the robot-command HMM
// spotter, on a synthetic static-gesture sequence (gestures/synthetic.h) replayed in a loop.
// The source system's whole pipeline took 7.62 ms a frame.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "gausshand/gestures/dollar.h"
#include "gausshand/gestures/dynamic.h"
#include "gausshand/gestures/engine.h"
#include "gausshand/gestures/synthetic.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

const std::string kModels = testing_support::ModelsDir();

std::vector<HandJoints> Sequence() {
  PerformanceOptions po;
  std::vector<HandJoints> joints;
  std::vector<std::string> labels;
  MakeStaticGestureSequence({"open", "fist", "point", "v_sign", "pinch", "thumbs_up", "ok"}, 40, 12,
                            po, &joints, &labels);
  return joints;
}

void Run(benchmark::State& state, bool with_dollar_and_hmms) {
  RuleSet rules;
  if (!LoadRules(kModels + "/gestures/rules.json", &rules).ok()) {
    state.SkipWithError("cannot load rules.json");
    return;
  }
  GestureEngineOptions options;
  options.filter.order = static_cast<int>(state.range(0));
  GestureEngine engine(rules, options);
  if (with_dollar_and_hmms) {
    std::vector<NamedStroke> templates;
    DynamicGestureModelSet hmms;
    if (!LoadDollarTemplates(kModels + "/gestures/dollar_templates.json", &templates).ok() ||
        !engine.SetTrajectoryTemplates(templates).ok() ||
        !LoadDynamicModels(kModels + "/gestures/robot_hmms.json", &hmms).ok() ||
        !engine.SetDynamicModels(hmms).ok()) {
      state.SkipWithError("cannot load the $1 templates or the HMMs");
      return;
    }
  }
  const std::vector<HandJoints> joints = Sequence();
  std::vector<HandFrameInput> input(1);
  int frame = 0;
  for (auto _ : state) {
    input[0].joints = joints[frame % joints.size()];
    const GestureFrameOutput out = engine.ProcessFrame(frame, frame / 30.0, input);
    benchmark::DoNotOptimize(out.hands.data());
    ++frame;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_GestureEngineRules(benchmark::State& state) { Run(state, false); }
void BM_GestureEngineAll(benchmark::State& state) { Run(state, true); }
BENCHMARK(BM_GestureEngineRules)->Arg(24)->Arg(100);
BENCHMARK(BM_GestureEngineAll)->Arg(24)->Arg(100);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();
