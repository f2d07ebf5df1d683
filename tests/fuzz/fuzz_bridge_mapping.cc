// libFuzzer harness: the bridge's parsers (bridge/mapping.h) on every input: the mapping
// file (ParseBridgeMapping), and the TCP protocol's command and ack lines, which come from
// the network. A parsed mapping must serialize and parse back to the same text and give
// commands whose lines parse back; failures must name their source.
#include <limits>
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/bridge/mapping.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string text = fuzz::ToString(data, size);
  uint64_t sequence = 0;
  bool ok = false;
  std::string error;
  fuzz::CheckStatus(ParseAckLine(text, &sequence, &ok, &error), "bridge ack");
  BridgeCommand command;
  const Status line = ParseCommandLine(text, &command);
  fuzz::CheckStatus(line, "bridge command");
  if (line.ok()) {
    BridgeCommand again;
    if (!ParseCommandLine(FormatCommandLine(command), &again).ok()) fuzz::FuzzFail("command line round trip");
  }
  const std::string source = "fuzz_mapping.json";
  BridgeMapping mapping;
  if (!fuzz::ParseInput(data, size, source, ParseBridgeMapping, &mapping)) return 0;
  std::string why;
  if (!mapping.target.IsValid(&why)) fuzz::FuzzFail("parsed target is invalid: " + why);
  const std::string serialized = SerializeBridgeMapping(mapping);
  const BridgeMapping back = fuzz::ParseAgain<BridgeMapping>(serialized, source, ParseBridgeMapping);
  if (SerializeBridgeMapping(back) != serialized) fuzz::FuzzFail("mapping round trip changed the text");
  for (const BridgeRule& rule : mapping.rules) {
    GestureEngineEvent event;
    event.type = rule.event;
    event.name = rule.gesture;
    event.hand = rule.hand < 0 ? 0 : rule.hand;
    event.score = std::numeric_limits<double>::max();  // above any min_score
    BridgeCommand c;
    if (!CommandForEvent(mapping, event, &c)) fuzz::FuzzFail("a rule does not match its own event");
    c.sequence = 1;
    BridgeCommand parsed;
    if (!ParseCommandLine(FormatCommandLine(c), &parsed).ok()) fuzz::FuzzFail("command line does not parse");
  }
  return 0;
}
