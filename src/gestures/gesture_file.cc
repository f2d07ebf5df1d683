#include "gesture_file.h"

#include <cmath>

namespace gausshand::gestures_internal {

Status FieldError(const std::string& source, const std::string& field, const std::string& what) {
  return Status::Error(source + ": " + field + ": " + what);
}

Status ReadNumber(const nlohmann::json& j, const std::string& source, const std::string& field,
                  double* out) {
  if (!j.is_number()) return FieldError(source, field, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) return FieldError(source, field, "must be finite");
  *out = v;
  return Status::Ok();
}

Status ParseVersionedJson(const std::string& text, const std::string& source, const char* format,
                          nlohmann::json* root) {
  GH_CHECK(root != nullptr && format != nullptr, "null argument");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Status::Error(source + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) return Status::Error(source + ": top level must be an object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"] != format)
    return FieldError(source, "format", std::string("must be \"") + format + "\"");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != 1)
    return FieldError(source, "version", "must be 1");
  *root = std::move(j);
  return Status::Ok();
}

nlohmann::json VersionedJson(const char* format) { return {{"format", format}, {"version", 1}}; }

}  // namespace gausshand::gestures_internal
