// libFuzzer harness: hand model JSON (ParseHandModel). A parsed model must be valid and
// survive a Serialize -> Parse round trip.
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/model/hand_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string source = "fuzz_model.json";
  HandModel model;
  if (!fuzz::ParseInput(data, size, source, ParseHandModel, &model)) return 0;
  std::string error;
  if (!model.IsValid(&error)) fuzz::FuzzFail("parsed model is invalid: " + error);
  const HandModel again =
      fuzz::ParseAgain<HandModel>(SerializeHandModel(model), source, ParseHandModel);
  if (again.gaussians.size() != model.gaussians.size()) fuzz::FuzzFail("round trip lost Gaussians");
  return 0;
}
