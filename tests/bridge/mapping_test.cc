// The bridge mapping file and the TCP protocol's lines: round trips, the shipped mapping,
// rule matching, and malformed input failing with the file (or line) and the field.
#include "gausshand/bridge/mapping.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/test_paths.h"

namespace gausshand {
namespace {

BridgeMapping SampleMapping() {
  BridgeMapping m;
  m.target.protocol = BridgeProtocol::kOsc;
  m.target.host = "robot.local";
  m.target.port = 9100;
  m.target.ack = false;
  m.target.ack_timeout_s = 3.5;
  m.target.connect_timeout_s = 0.25;
  m.target.reconnect_min_s = 0.2;
  m.target.reconnect_max_s = 4.0;
  m.target.osc_address = "/arm/cmd";
  BridgeRule a;
  a.event = GestureEventType::kDynamic;
  a.gesture = "closed_open_forward";
  a.command = "move";
  a.arguments_json = R"({"direction":"forward","speed":0.5})";
  BridgeRule b;
  b.event = GestureEventType::kStart;
  b.gesture = "*";
  b.hand = 1;
  b.min_score = 0.75;
  b.command = "stop";
  m.rules = {a, b};
  return m;
}

TEST(BridgeMapping, RoundTrip) {
  const BridgeMapping m = SampleMapping();
  const std::string text = SerializeBridgeMapping(m);
  BridgeMapping back;
  ASSERT_TRUE(ParseBridgeMapping(text, "m.json", &back).ok());
  // Every field is written (the serializer's own test is that its text parses back to it).
  EXPECT_EQ(SerializeBridgeMapping(back), text);
  EXPECT_EQ(back.target.protocol, BridgeProtocol::kOsc);
  EXPECT_EQ(back.target.osc_address, "/arm/cmd");
  EXPECT_FALSE(back.target.ack);
  EXPECT_EQ(back.target.connect_timeout_s, 0.25);
  ASSERT_EQ(back.rules.size(), 2u);
  EXPECT_EQ(back.rules[0].arguments_json, m.rules[0].arguments_json);
  EXPECT_EQ(back.rules[1].gesture, "*");
  EXPECT_EQ(back.rules[1].hand, 1);
  EXPECT_EQ(back.rules[1].min_score, 0.75);
  EXPECT_EQ(back.rules[1].event, GestureEventType::kStart);
  // The defaults are not written: a mapping without them reads back the same.
  BridgeMapping plain;
  plain.rules = {m.rules[0]};
  ASSERT_TRUE(ParseBridgeMapping(SerializeBridgeMapping(plain), "plain.json", &back).ok());
  EXPECT_EQ(back.rules[0].hand, -1);
  EXPECT_EQ(back.rules[0].min_score, 0.0);
}

TEST(BridgeMapping, ShippedMappingHasTheFiveRobotCommands) {
  BridgeMapping m;
  const Status s = LoadBridgeMapping(testing_support::ModelsDir() + "/bridge/robot_commands.json", &m);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(m.target.protocol, BridgeProtocol::kTcp);
  for (const char* gesture : {"closed_open_forward", "closed_open_right", "closed_open_left",
                              "open_closed_right", "open_closed_left"}) {
    GestureEngineEvent e;
    e.type = GestureEventType::kDynamic;
    e.name = gesture;
    EXPECT_NE(MatchBridgeRule(m, e), nullptr) << gesture;
  }
}

TEST(BridgeMapping, FirstMatchingRuleWins) {
  const BridgeMapping m = SampleMapping();
  GestureEngineEvent e;
  e.type = GestureEventType::kDynamic;
  e.name = "closed_open_forward";
  BridgeCommand c;
  ASSERT_TRUE(CommandForEvent(m, e, &c));
  EXPECT_EQ(c.name, "move");
  EXPECT_EQ(c.arguments_json, R"({"direction":"forward","speed":0.5})");
  EXPECT_EQ(c.event.name, "closed_open_forward");
  e.name = "closed_open_left";
  EXPECT_FALSE(CommandForEvent(m, e, &c));
  // The wildcard rule: any start event of hand 1 with a score >= 0.75.
  e.type = GestureEventType::kStart;
  e.name = "fist";
  e.hand = 1;
  e.score = 0.8;
  ASSERT_TRUE(CommandForEvent(m, e, &c));
  EXPECT_EQ(c.name, "stop");
  EXPECT_EQ(c.arguments_json, "{}");
  e.score = 0.7;
  EXPECT_FALSE(CommandForEvent(m, e, &c));
  e.score = 0.8;
  e.hand = 0;
  EXPECT_FALSE(CommandForEvent(m, e, &c));
  e.hand = 1;
  e.type = GestureEventType::kEnd;
  EXPECT_FALSE(CommandForEvent(m, e, &c));
}

const char* kValid = R"({"format": "gausshand.bridge_mapping", "version": 1,
  "target": {"protocol": "tcp", "host": "127.0.0.1", "port": 5555},
  "commands": [{"event": "gesture_start", "gesture": "fist", "command": "stop"}]})";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(BridgeMapping, MalformedFilesNameTheFieldAndTheFile) {
  BridgeMapping m;
  ASSERT_TRUE(ParseBridgeMapping(kValid, "robot.json", &m).ok());
  EXPECT_TRUE(m.target.ack);  // defaults
  EXPECT_EQ(m.rules[0].arguments_json, "{}");
  const std::string valid = kValid;
  struct Case {
    std::string text;
    std::string expected;  // part of the message
  };
  const std::vector<Case> cases = {
      {"", "not valid JSON"},
      {valid.substr(0, valid.size() / 2), "not valid JSON"},
      {"[1, 2]", "top level must be an object"},
      {Replace(valid, "gausshand.bridge_mapping", "gausshand.gesture_rules"), "format"},
      {Replace(valid, "\"version\": 1", "\"version\": 2"), "version: must be 1"},
      {Replace(valid, "\"target\"", "\"tarjet\""), "tarjet: unknown field"},
      {Replace(valid, "\"protocol\": \"tcp\"", "\"protocol\": \"udp\""), "target.protocol"},
      {Replace(valid, "\"host\": \"127.0.0.1\"", "\"host\": 3"), "target.host: must be a non-empty string"},
      {Replace(valid, "\"port\": 5555", "\"port\": 0"), "target.port: must be an integer 1..65535"},
      {Replace(valid, "\"port\": 5555", "\"port\": \"5555\""), "target.port"},
      {Replace(valid, ", \"port\": 5555", ""), "target.port: missing"},
      {Replace(valid, "\"port\": 5555", "\"port\": 5555, \"ack\": 1"), "target.ack: must be true or false"},
      {Replace(valid, "\"port\": 5555", "\"port\": 5555, \"ack_timeout_s\": -1"), "ack_timeout_s must be > 0"},
      {Replace(valid, "\"port\": 5555", "\"port\": 5555, \"ack_timeout_s\": 1e300"), "ack_timeout_s must be > 0"},
      {Replace(valid, "\"port\": 5555", "\"port\": 5555, \"reconnect_min_s\": 2, \"reconnect_max_s\": 1"),
       "reconnect_max_s must be >= reconnect_min_s"},
      {Replace(valid, "\"port\": 5555", "\"port\": 5555, \"osc_address\": \"cmd\""), "osc_address must start with '/'"},
      {Replace(valid, "\"commands\": [", "\"commands\": {\"a\": ["), "not valid JSON"},
      {Replace(valid, "\"commands\": [{\"event\": \"gesture_start\", \"gesture\": \"fist\", \"command\": \"stop\"}]",
               "\"commands\": 3"),
       "commands: must be an array"},
      {Replace(valid, "\"event\": \"gesture_start\"", "\"event\": \"gesture_begin\""),
       "commands[0].event: must be one of gesture_start"},
      {Replace(valid, "\"gesture\": \"fist\", ", ""), "commands[0].gesture: missing"},
      {Replace(valid, "\"command\": \"stop\"", "\"command\": \"\""), "commands[0].command: must be a non-empty string"},
      {Replace(valid, "\"command\": \"stop\"", "\"command\": \"stop\", \"arguments\": [1]"),
       "commands[0].arguments: must be an object"},
      {Replace(valid, "\"command\": \"stop\"", "\"command\": \"stop\", \"hand\": -2"), "commands[0].hand"},
      {Replace(valid, "\"command\": \"stop\"", "\"command\": \"stop\", \"min_score\": \"high\""),
       "commands[0].min_score: must be a number"},
      {Replace(valid, "\"command\": \"stop\"", "\"command\": \"stop\", \"speed\": 1"), "commands[0].speed: unknown field"},
      {Replace(valid, "{\"event\"", "7, {\"event\""), "commands[0]: must be an object"},
  };
  for (const Case& c : cases) {
    const Status s = ParseBridgeMapping(c.text, "robot.json", &m);
    ASSERT_FALSE(s.ok()) << c.text;
    EXPECT_EQ(s.message().rfind("robot.json: ", 0), 0u) << s.message();
    EXPECT_NE(s.message().find(c.expected), std::string::npos) << s.message() << "\n" << c.text;
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
  }
  const Status missing = LoadBridgeMapping("/nonexistent/robot.json", &m);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/robot.json"), std::string::npos) << missing.message();
}

TEST(BridgeProtocol, CommandAndAckLinesRoundTrip) {
  BridgeCommand c;
  c.name = "move";
  c.arguments_json = R"({"direction":"left","n":[1,2]})";
  c.sequence = 42;
  c.event.type = GestureEventType::kTrajectory;
  c.event.name = "circle";
  c.event.hand = 1;
  c.event.frame = 120;
  c.event.time_s = 4.0;
  c.event.score = 0.875;
  const std::string line = FormatCommandLine(c);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  BridgeCommand back;
  ASSERT_TRUE(ParseCommandLine(line, &back).ok()) << line;
  EXPECT_EQ(back.name, c.name);
  EXPECT_EQ(back.arguments_json, c.arguments_json);
  EXPECT_EQ(back.sequence, c.sequence);
  EXPECT_EQ(back.event.type, c.event.type);
  EXPECT_EQ(back.event.name, c.event.name);
  EXPECT_EQ(back.event.hand, c.event.hand);
  EXPECT_EQ(back.event.frame, c.event.frame);
  EXPECT_EQ(back.event.time_s, c.event.time_s);
  EXPECT_EQ(back.event.score, c.event.score);

  uint64_t sequence = 0;
  bool ok = false;
  std::string error;
  ASSERT_TRUE(ParseAckLine(FormatAckLine(42, true, ""), &sequence, &ok, &error).ok());
  EXPECT_EQ(sequence, 42u);
  EXPECT_TRUE(ok);
  ASSERT_TRUE(ParseAckLine(FormatAckLine(43, false, "arm busy"), &sequence, &ok, &error).ok());
  EXPECT_EQ(sequence, 43u);
  EXPECT_FALSE(ok);
  EXPECT_EQ(error, "arm busy");
}

TEST(BridgeProtocol, MalformedLinesAreErrors) {
  uint64_t sequence = 0;
  bool ok = false;
  std::string error;
  for (const char* line : {"", "ok", "[1]", "{}", R"({"ack": 0})", R"({"ack": -3})", R"({"ack": "7"})",
                           R"({"ack": 7, "ok": "yes"})", R"({"ack": 7, "error": 3})", R"({"ack": 1.5})"}) {
    const Status s = ParseAckLine(line, &sequence, &ok, &error);
    EXPECT_FALSE(s.ok()) << line;
    EXPECT_EQ(s.message().rfind("bridge ack: ", 0), 0u) << s.message();
  }
  BridgeCommand c;
  c.name = "move";
  c.sequence = 1;
  const std::string good = FormatCommandLine(c);
  ASSERT_TRUE(ParseCommandLine(good, &c).ok());
  for (const std::string& line :
       {std::string("{"), std::string(R"({"seq": 1})"), Replace(good, "\"seq\":1", "\"seq\":0"),
        Replace(good, "\"command\":\"move\"", "\"command\":\"\""),
        Replace(good, "\"arguments\":{}", "\"arguments\":3"),
        Replace(good, "\"type\":\"gesture_start\"", "\"type\":\"wave\""),
        Replace(good, "\"frame\":0", "\"frame\":1e20"), Replace(good, "\"score\":1.0", "\"score\":\"x\"")}) {
    const Status s = ParseCommandLine(line, &c);
    EXPECT_FALSE(s.ok()) << line;
    EXPECT_EQ(s.message().rfind("bridge command: ", 0), 0u) << s.message();
  }
}

}  // namespace
}  // namespace gausshand
