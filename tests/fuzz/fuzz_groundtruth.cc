// libFuzzer harness: groundtruth.jsonl (ReadGroundTruthJsonl). Parsed frames must be
// numbered 0..n-1, hold finite joints and format again.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "gausshand/io/groundtruth.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  std::vector<GroundTruthFrame> frames;
  if (!fuzz::LoadScratchFile("groundtruth.jsonl", data, size, ReadGroundTruthJsonl, &frames))
    return 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].frame != static_cast<int>(i)) fuzz::FuzzFail("frame numbers out of order");
    for (const GroundTruthHand& hand : frames[i].hands) {
      for (const auto& j : hand.joints)
        if (!j.allFinite()) fuzz::FuzzFail("non-finite joint accepted");
      if (hand.has_dofs && !hand.dofs.allFinite()) fuzz::FuzzFail("non-finite dofs accepted");
    }
    std::string line;
    const Status format = FormatGroundTruthLine(frames[i], &line);
    if (!format.ok()) fuzz::FuzzFail("cannot format a parsed frame: " + format.message());
  }
  return 0;
}
