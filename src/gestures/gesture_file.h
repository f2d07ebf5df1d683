// Shared by the gesture data files (rules.json, dollar_templates.json, robot_hmms.json, and
// the bridge module's mapping file, which is read the same way):
// each is a JSON object {"format": "gausshand.<kind>", "version": 1, ...} whose errors
// name the file and the field ("rules.json: gestures[2].name: ..."). Internal to the
// gestures module (nlohmann types stay out of include/).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "gausshand/core/file_util.h"
#include "gausshand/core/status.h"

namespace gausshand::gestures_internal {

// "source: field: what".
Status FieldError(const std::string& source, const std::string& field, const std::string& what);

// A finite number at `field` (the rules' thresholds, the bridge mapping's timeouts).
Status ReadNumber(const nlohmann::json& j, const std::string& source, const std::string& field,
                  double* out);

// Parses `text` into `root` and checks that it is an object with "format": `format` (a
// string) and "version": 1 (an integer). Errors start with `source` (a file name).
Status ParseVersionedJson(const std::string& text, const std::string& source, const char* format,
                          nlohmann::json* root);

// Reads the file `path` and parses its text with `parse` (ParseRules, ...), whose errors
// name `path`.
template <typename T>
Status LoadFile(const std::string& path,
                Status (*parse)(const std::string& text, const std::string& source, T* out),
                T* out) {
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(path, &text));
  return parse(text, path, out);
}

// {"format": `format`, "version": 1}: the object a file's serializer fills in, which
// ParseVersionedJson accepts.
nlohmann::json VersionedJson(const char* format);

}  // namespace gausshand::gestures_internal
