// libFuzzer harness: sequence.json (ReadSequenceInfo). A parsed sequence must validate and
// format again; frame patterns must format without overflowing.
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/io/sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string& folder = fuzz::ScratchDir();
  fuzz::WriteScratchFile("sequence.json", data, size);
  SequenceInfo info;
  const Status status = ReadSequenceInfo(folder, &info);
  fuzz::CheckStatus(status, "sequence.json");
  if (!status.ok()) return 0;
  std::string error;
  if (!info.IsValid(&error)) fuzz::FuzzFail("parsed sequence is invalid: " + error);
  std::string text;
  const Status format = FormatSequenceInfo(info, &text);
  if (!format.ok()) fuzz::FuzzFail("cannot format a parsed sequence: " + format.message());
  for (const std::string& pattern : info.frame_patterns) {
    std::string path;
    (void)FormatFramePattern(pattern, 0, &path);
    (void)FormatFramePattern(pattern, 2147483647, &path);
  }
  return 0;
}
