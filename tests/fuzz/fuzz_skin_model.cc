// libFuzzer harness: skin colour model JSON (SkinModel::FromJson, docs/multiview.md "Skin
// colour model"). A parsed model must give probabilities in [0, 1] and survive a ToJson ->
// FromJson round trip with the same histograms.
#include <cmath>
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/image/skin_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string source = "fuzz_skin.json";
  SkinModel model;
  if (!fuzz::ParseInput(data, size, source, SkinModel::FromJson, &model)) return 0;
  for (const Rgb c : {Rgb{0, 0, 0}, Rgb{200, 140, 110}, Rgb{255, 255, 255}, Rgb{30, 200, 40}}) {
    const float p = model.SkinProbability(c);
    if (!(p >= 0.0f && p <= 1.0f)) fuzz::FuzzFail("skin probability outside [0, 1]");
    const double exact = model.SkinProbabilityExact(c.r / 255.0, c.g / 255.0, c.b / 255.0);
    if (!(exact >= 0.0 && exact <= 1.0)) fuzz::FuzzFail("exact skin probability outside [0, 1]");
  }
  const SkinModel again = fuzz::ParseAgain<SkinModel>(model.ToJson(), source, SkinModel::FromJson);
  if (again.skin_histogram() != model.skin_histogram() ||
      again.background_histogram() != model.background_histogram() || again.bins() != model.bins())
    fuzz::FuzzFail("round trip changed the histograms");
  return 0;
}
