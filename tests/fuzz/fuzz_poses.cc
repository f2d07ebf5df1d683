// libFuzzer harness: poses.jsonl (ReadPosesJsonl and ParsePoseRecord). Parsed records must
// be in increasing frame order, finite, and format again.
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "gausshand/io/poses.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  std::vector<PoseRecord> records;
  if (fuzz::LoadScratchFile("poses.jsonl", data, size, ReadPosesJsonl, &records)) {
    for (size_t i = 0; i < records.size(); ++i) {
      if (i > 0 && records[i].frame <= records[i - 1].frame) fuzz::FuzzFail("frame order");
      for (const TrackedHand& hand : records[i].hands) {
        if (!hand.dofs.allFinite()) fuzz::FuzzFail("non-finite dofs accepted");
        for (const auto& j : hand.joints)
          if (!j.allFinite()) fuzz::FuzzFail("non-finite joint accepted");
      }
      std::string line;
      const Status format = FormatPoseRecord(records[i], &line);
      if (!format.ok()) fuzz::FuzzFail("cannot format a parsed record: " + format.message());
    }
  }
  // The whole input as one line, too.
  PoseRecord record;
  fuzz::CheckStatus(ParsePoseRecord(fuzz::ToString(data, size), "line", &record), "line");
  return 0;
}
