// libFuzzer harness: hand model JSON (ParseHandModel). A parsed model must be valid and
// survive a Serialize -> Parse round trip.
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/model/hand_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string source = "fuzz_model.json";
  HandModel model;
  const Status status = ParseHandModel(fuzz::ToString(data, size), source, &model);
  fuzz::CheckStatus(status, source);
  if (!status.ok()) return 0;
  std::string error;
  if (!model.IsValid(&error)) fuzz::FuzzFail("parsed model is invalid: " + error);
  HandModel again;
  const Status round_trip = ParseHandModel(SerializeHandModel(model), source, &again);
  if (!round_trip.ok()) fuzz::FuzzFail("round trip failed: " + round_trip.message());
  if (again.gaussians.size() != model.gaussians.size()) fuzz::FuzzFail("round trip lost Gaussians");
  return 0;
}
