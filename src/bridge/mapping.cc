#include "gausshand/bridge/mapping.h"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "gestures/gesture_file.h"

namespace gausshand {
namespace {

using gestures_internal::FieldError;
using gestures_internal::ReadNumber;
using nlohmann::json;

constexpr const char* kFormat = "gausshand.bridge_mapping";
constexpr GestureEventType kEventTypes[] = {GestureEventType::kStart, GestureEventType::kEnd,
                                            GestureEventType::kTrajectory,
                                            GestureEventType::kDynamic};

bool ParseEventType(const std::string& name, GestureEventType* type) {
  for (GestureEventType t : kEventTypes) {
    if (name == GestureEventTypeName(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

Status ReadString(const json& object, const char* key, const std::string& source,
                  const std::string& field, bool required, std::string* out) {
  if (!object.contains(key)) {
    return required ? FieldError(source, field + key, "missing") : Status::Ok();
  }
  if (!object[key].is_string() || object[key].get<std::string>().empty())
    return FieldError(source, field + key, "must be a non-empty string");
  *out = object[key].get<std::string>();
  return Status::Ok();
}

Status ReadInt(const json& object, const char* key, const std::string& source,
               const std::string& field, int lo, int hi, int* out) {
  if (!object.contains(key)) return Status::Ok();
  const json& v = object[key];
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    return FieldError(source, field + key,
                      "must be an integer " + std::to_string(lo) + ".." + std::to_string(hi));
  *out = static_cast<int>(v.get<int64_t>());
  return Status::Ok();
}

Status ReadOptionalNumber(const json& object, const char* key, const std::string& source,
                          const std::string& field, double* out) {
  if (!object.contains(key)) return Status::Ok();
  return ReadNumber(object[key], source, field + key, out);
}

Status CheckKeys(const json& object, std::initializer_list<const char*> keys,
                 const std::string& source, const std::string& field) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) return FieldError(source, field + it.key(), "unknown field");
  }
  return Status::Ok();
}

Status ParseTarget(const json& j, const std::string& source, BridgeTarget* target) {
  if (!j.is_object()) return FieldError(source, "target", "must be an object");
  const std::string f = "target.";
  GH_RETURN_IF_ERROR(CheckKeys(j,
                               {"protocol", "host", "port", "ack", "ack_timeout_s",
                                "connect_timeout_s", "reconnect_min_s", "reconnect_max_s",
                                "osc_address"},
                               source, f));
  BridgeTarget t;
  std::string protocol;
  GH_RETURN_IF_ERROR(ReadString(j, "protocol", source, f, true, &protocol));
  if (protocol == "tcp") t.protocol = BridgeProtocol::kTcp;
  else if (protocol == "osc") t.protocol = BridgeProtocol::kOsc;
  else return FieldError(source, f + "protocol", "must be \"tcp\" or \"osc\", not \"" + protocol + "\"");
  GH_RETURN_IF_ERROR(ReadString(j, "host", source, f, true, &t.host));
  if (!j.contains("port")) return FieldError(source, f + "port", "missing");
  GH_RETURN_IF_ERROR(ReadInt(j, "port", source, f, 1, 65535, &t.port));
  if (j.contains("ack")) {
    if (!j["ack"].is_boolean()) return FieldError(source, f + "ack", "must be true or false");
    t.ack = j["ack"].get<bool>();
  }
  GH_RETURN_IF_ERROR(ReadOptionalNumber(j, "ack_timeout_s", source, f, &t.ack_timeout_s));
  GH_RETURN_IF_ERROR(ReadOptionalNumber(j, "connect_timeout_s", source, f, &t.connect_timeout_s));
  GH_RETURN_IF_ERROR(ReadOptionalNumber(j, "reconnect_min_s", source, f, &t.reconnect_min_s));
  GH_RETURN_IF_ERROR(ReadOptionalNumber(j, "reconnect_max_s", source, f, &t.reconnect_max_s));
  GH_RETURN_IF_ERROR(ReadString(j, "osc_address", source, f, false, &t.osc_address));
  std::string error;
  if (!t.IsValid(&error)) return FieldError(source, "target", error);
  *target = t;
  return Status::Ok();
}

Status ParseRule(const json& j, const std::string& source, const std::string& field,
                 BridgeRule* rule) {
  if (!j.is_object()) return FieldError(source, field, "must be an object");
  const std::string f = field + ".";
  GH_RETURN_IF_ERROR(CheckKeys(j, {"event", "gesture", "hand", "min_score", "command", "arguments"},
                               source, f));
  BridgeRule r;
  std::string event;
  GH_RETURN_IF_ERROR(ReadString(j, "event", source, f, true, &event));
  if (!ParseEventType(event, &r.event))
    return FieldError(source, f + "event",
                      "must be one of gesture_start, gesture_end, trajectory_gesture, "
                      "dynamic_gesture, not \"" + event + "\"");
  GH_RETURN_IF_ERROR(ReadString(j, "gesture", source, f, true, &r.gesture));
  GH_RETURN_IF_ERROR(ReadInt(j, "hand", source, f, -1, std::numeric_limits<int>::max(), &r.hand));
  GH_RETURN_IF_ERROR(ReadOptionalNumber(j, "min_score", source, f, &r.min_score));
  GH_RETURN_IF_ERROR(ReadString(j, "command", source, f, true, &r.command));
  if (j.contains("arguments")) {
    if (!j["arguments"].is_object()) return FieldError(source, f + "arguments", "must be an object");
    // Arguments are passed through; dump() fails on invalid UTF-8 in a string.
    try {
      r.arguments_json = j["arguments"].dump();
    } catch (const json::exception& e) {
      return FieldError(source, f + "arguments", e.what());
    }
  }
  *rule = r;
  return Status::Ok();
}

json EventJson(const GestureEngineEvent& e) {
  return {{"type", GestureEventTypeName(e.type)}, {"name", e.name},     {"hand", e.hand},
          {"frame", e.frame},                      {"time_s", e.time_s}, {"score", e.score}};
}

Status ParseJsonLine(const std::string& line, const char* what, json* j) {
  try {
    *j = json::parse(line);
  } catch (const json::exception& e) {
    return Status::Error("bridge " + std::string(what) + ": not valid JSON: " + e.what());
  }
  if (!j->is_object()) return Status::Error("bridge " + std::string(what) + ": must be a JSON object");
  return Status::Ok();
}

Status ReadSequence(const json& j, const char* key, const char* what, uint64_t* sequence) {
  if (!j.contains(key) || !j[key].is_number_unsigned() || j[key].get<uint64_t>() == 0)
    return Status::Error("bridge " + std::string(what) + ": " + key + ": must be a positive integer");
  *sequence = j[key].get<uint64_t>();
  return Status::Ok();
}

}  // namespace

const char* BridgeProtocolName(BridgeProtocol protocol) {
  return protocol == BridgeProtocol::kTcp ? "tcp" : "osc";
}

bool BridgeTarget::IsValid(std::string* error) const {
  if (host.empty()) return Invalid(error, "host must not be empty");
  if (port < 1 || port > 65535) return Invalid(error, "port must be 1..65535");
  const double kMaxS = 3600.0;  // a bound that keeps std::chrono conversions finite
  if (!(ack_timeout_s > 0 && ack_timeout_s <= kMaxS))
    return Invalid(error, "ack_timeout_s must be > 0 and <= 3600");
  if (!(connect_timeout_s > 0 && connect_timeout_s <= kMaxS))
    return Invalid(error, "connect_timeout_s must be > 0 and <= 3600");
  if (!(reconnect_min_s > 0 && reconnect_min_s <= kMaxS))
    return Invalid(error, "reconnect_min_s must be > 0 and <= 3600");
  if (!(reconnect_max_s >= reconnect_min_s && reconnect_max_s <= kMaxS))
    return Invalid(error, "reconnect_max_s must be >= reconnect_min_s and <= 3600");
  if (osc_address.empty() || osc_address[0] != '/')
    return Invalid(error, "osc_address must start with '/'");
  return true;
}

Status ParseBridgeMapping(const std::string& text, const std::string& source,
                          BridgeMapping* mapping) {
  GH_CHECK(mapping != nullptr, "mapping output is null");
  json root;
  GH_RETURN_IF_ERROR(gestures_internal::ParseVersionedJson(text, source, kFormat, &root));
  GH_RETURN_IF_ERROR(CheckKeys(root, {"format", "version", "description", "target", "commands"},
                               source, ""));
  if (root.contains("description") && !root["description"].is_string())
    return FieldError(source, "description", "must be a string");
  BridgeMapping out;
  if (!root.contains("target")) return FieldError(source, "target", "missing");
  GH_RETURN_IF_ERROR(ParseTarget(root["target"], source, &out.target));
  if (!root.contains("commands") || !root["commands"].is_array())
    return FieldError(source, "commands", "must be an array");
  const json& commands = root["commands"];
  for (size_t i = 0; i < commands.size(); ++i) {
    BridgeRule rule;
    GH_RETURN_IF_ERROR(
        ParseRule(commands[i], source, "commands[" + std::to_string(i) + "]", &rule));
    out.rules.push_back(rule);
  }
  *mapping = std::move(out);
  return Status::Ok();
}

Status LoadBridgeMapping(const std::string& path, BridgeMapping* mapping) {
  return gestures_internal::LoadFile(path, ParseBridgeMapping, mapping);
}

std::string SerializeBridgeMapping(const BridgeMapping& mapping) {
  json root = gestures_internal::VersionedJson(kFormat);
  const BridgeTarget& t = mapping.target;
  root["target"] = {{"protocol", BridgeProtocolName(t.protocol)},
                    {"host", t.host},
                    {"port", t.port},
                    {"ack", t.ack},
                    {"ack_timeout_s", t.ack_timeout_s},
                    {"connect_timeout_s", t.connect_timeout_s},
                    {"reconnect_min_s", t.reconnect_min_s},
                    {"reconnect_max_s", t.reconnect_max_s},
                    {"osc_address", t.osc_address}};
  json commands = json::array();
  for (const BridgeRule& r : mapping.rules) {
    json jr = {{"event", GestureEventTypeName(r.event)}, {"gesture", r.gesture}};
    if (r.hand >= 0) jr["hand"] = r.hand;
    if (r.min_score != 0.0) jr["min_score"] = r.min_score;
    jr["command"] = r.command;
    jr["arguments"] = json::parse(r.arguments_json, nullptr, /*allow_exceptions=*/false);
    commands.push_back(jr);
  }
  root["commands"] = commands;
  return root.dump(2) + "\n";
}

const BridgeRule* MatchBridgeRule(const BridgeMapping& mapping, const GestureEngineEvent& event) {
  for (const BridgeRule& r : mapping.rules) {
    if (r.event != event.type) continue;
    if (r.gesture != "*" && r.gesture != event.name) continue;
    if (r.hand >= 0 && r.hand != event.hand) continue;
    if (!(event.score >= r.min_score)) continue;
    return &r;
  }
  return nullptr;
}

bool CommandForEvent(const BridgeMapping& mapping, const GestureEngineEvent& event,
                     BridgeCommand* command) {
  const BridgeRule* rule = MatchBridgeRule(mapping, event);
  if (!rule) return false;
  command->name = rule->command;
  command->arguments_json = rule->arguments_json;
  command->event = event;
  command->sequence = 0;
  return true;
}

std::string FormatCommandLine(const BridgeCommand& c) {
  json j;
  j["seq"] = c.sequence;
  j["command"] = c.name;
  j["arguments"] = json::parse(c.arguments_json, nullptr, /*allow_exceptions=*/false);
  if (j["arguments"].is_discarded()) j["arguments"] = json::object();
  j["event"] = EventJson(c.event);
  // Non-finite numbers become null rather than invalid JSON; replaced bytes keep one line.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

Status ParseCommandLine(const std::string& line, BridgeCommand* command) {
  json j;
  GH_RETURN_IF_ERROR(ParseJsonLine(line, "command", &j));
  BridgeCommand c;
  GH_RETURN_IF_ERROR(ReadSequence(j, "seq", "command", &c.sequence));
  if (!j.contains("command") || !j["command"].is_string() || j["command"].get<std::string>().empty())
    return Status::Error("bridge command: command: must be a non-empty string");
  c.name = j["command"].get<std::string>();
  if (!j.contains("arguments") || !j["arguments"].is_object())
    return Status::Error("bridge command: arguments: must be an object");
  c.arguments_json = j["arguments"].dump();
  if (!j.contains("event") || !j["event"].is_object())
    return Status::Error("bridge command: event: must be an object");
  const json& e = j["event"];
  if (!e.contains("type") || !e["type"].is_string() ||
      !ParseEventType(e["type"].get<std::string>(), &c.event.type))
    return Status::Error("bridge command: event.type: must be an event type");
  if (!e.contains("name") || !e["name"].is_string())
    return Status::Error("bridge command: event.name: must be a string");
  c.event.name = e["name"].get<std::string>();
  for (const char* key : {"hand", "frame"}) {
    if (!e.contains(key) || !e[key].is_number_integer() ||
        e[key].get<int64_t>() < std::numeric_limits<int>::min() ||
        e[key].get<int64_t>() > std::numeric_limits<int>::max())
      return Status::Error(std::string("bridge command: event.") + key + ": must be an integer");
  }
  c.event.hand = static_cast<int>(e["hand"].get<int64_t>());
  c.event.frame = static_cast<int>(e["frame"].get<int64_t>());
  for (const char* key : {"time_s", "score"}) {
    if (!e.contains(key) || !e[key].is_number())
      return Status::Error(std::string("bridge command: event.") + key + ": must be a number");
  }
  c.event.time_s = e["time_s"].get<double>();
  c.event.score = e["score"].get<double>();
  *command = c;
  return Status::Ok();
}

std::string FormatAckLine(uint64_t sequence, bool ok, const std::string& error) {
  json j = {{"ack", sequence}};
  if (!ok) {
    j["ok"] = false;
    j["error"] = error;
  }
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

Status ParseAckLine(const std::string& line, uint64_t* sequence, bool* ok, std::string* error) {
  json j;
  GH_RETURN_IF_ERROR(ParseJsonLine(line, "ack", &j));
  GH_RETURN_IF_ERROR(ReadSequence(j, "ack", "ack", sequence));
  *ok = true;
  error->clear();
  if (j.contains("ok")) {
    if (!j["ok"].is_boolean()) return Status::Error("bridge ack: ok: must be true or false");
    *ok = j["ok"].get<bool>();
  }
  if (j.contains("error")) {
    if (!j["error"].is_string()) return Status::Error("bridge ack: error: must be a string");
    *error = j["error"].get<std::string>();
  }
  if (!*ok && error->empty()) *error = "refused";
  return Status::Ok();
}

}  // namespace gausshand
