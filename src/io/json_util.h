// Private helpers of the io module for reading JSON with errors that name the file (or
// file:line) and the field, e.g. "SEQ/sequence.json: cameras[0].fx: must be a number".
#pragma once

#include <array>
#include <cmath>
#include <exception>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/core/status.h"

namespace gausshand::io_internal {

// ordered_json keeps the key order of the format pages (docs/sequences.md) in written files.
using Json = nlohmann::ordered_json;

inline Status FieldError(const std::string& where, const std::string& field,
                         const std::string& problem) {
  return Status::Error(where + ": " + (field.empty() ? "" : field + ": ") + problem);
}

// Parses `text`; errors name `where` and the parser's position.
inline Status ParseJson(const std::string& text, const std::string& where, Json* out) {
  try {
    *out = Json::parse(text);
  } catch (const Json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("parse error");
    if (pos != std::string::npos) what = what.substr(pos);
    return Status::Error(where + ": invalid JSON (" + what + ")");
  } catch (const nlohmann::json::exception& e) {  // e.g. number overflow ("1e999")
    return Status::Error(where + ": invalid JSON (" + std::string(e.what()) + ")");
  }
  return Status::Ok();
}

inline std::string Sub(const std::string& field, const std::string& key) {
  return field.empty() ? key : field + "." + key;
}
inline std::string Sub(const std::string& field, size_t index) {
  return field + "[" + std::to_string(index) + "]";
}

// The member `key` of object `obj`, or nullptr when absent.
inline const Json* Find(const Json& obj, const std::string& key) {
  if (!obj.is_object()) return nullptr;
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

inline Status RequireMember(const Json& obj, const std::string& key, const std::string& where,
                            const std::string& field, const Json** value) {
  *value = Find(obj, key);
  if (*value == nullptr) return FieldError(where, Sub(field, key), "missing");
  return Status::Ok();
}

inline Status ToDouble(const Json& v, const std::string& where, const std::string& field,
                       double* out) {
  if (!v.is_number()) return FieldError(where, field, "must be a number");
  *out = v.get<double>();
  if (!std::isfinite(*out)) return FieldError(where, field, "must be finite");
  return Status::Ok();
}

inline Status ToInt(const Json& v, const std::string& where, const std::string& field, int* out) {
  if (v.is_number_integer()) {
    const auto value = v.get<long long>();
    if (value < -2147483647LL || value > 2147483647LL)
      return FieldError(where, field, "integer out of range");
    *out = static_cast<int>(value);
    return Status::Ok();
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 2147483647.0) {
      *out = static_cast<int>(d);
      return Status::Ok();
    }
  }
  return FieldError(where, field, "must be an integer");
}

inline Status ToString(const Json& v, const std::string& where, const std::string& field,
                       std::string* out) {
  if (!v.is_string()) return FieldError(where, field, "must be a string");
  *out = v.get<std::string>();
  return Status::Ok();
}

inline Status ToBool(const Json& v, const std::string& where, const std::string& field, bool* out) {
  if (!v.is_boolean()) return FieldError(where, field, "must be true or false");
  *out = v.get<bool>();
  return Status::Ok();
}

// An array of exactly `n` finite numbers.
inline Status ToDoubles(const Json& v, const std::string& where, const std::string& field,
                        size_t n, double* out) {
  if (!v.is_array()) return FieldError(where, field, "must be an array");
  if (v.size() != n)
    return FieldError(where, field, "must have " + std::to_string(n) + " entries, has " +
                                        std::to_string(v.size()));
  for (size_t i = 0; i < n; ++i) GH_RETURN_IF_ERROR(ToDouble(v[i], where, Sub(field, i), &out[i]));
  return Status::Ok();
}

// An array of `N` arrays of 3 finite numbers.
template <size_t N>
Status ToVec3Array(const Json& v, const std::string& where, const std::string& field,
                   std::array<Eigen::Vector3d, N>* out) {
  if (!v.is_array()) return FieldError(where, field, "must be an array");
  if (v.size() != N)
    return FieldError(where, field, "must have " + std::to_string(N) + " entries, has " +
                                        std::to_string(v.size()));
  for (size_t i = 0; i < N; ++i) {
    double xyz[3];
    GH_RETURN_IF_ERROR(ToDoubles(v[i], where, Sub(field, i), 3, xyz));
    (*out)[i] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  }
  return Status::Ok();
}

// Reads the member `key` of object `obj` with `convert` (ToInt, ToDouble, ToString, ToBool or
// a reader of that signature) into `*out`; errors name `field.key`. ReadRequired: a missing
// member is an error; ReadOptional: a missing member leaves `*out` as it is.
template <typename T, typename Convert>
Status ReadRequired(const Json& obj, const std::string& key, const std::string& where,
                    const std::string& field, Convert&& convert, T* out) {
  const Json* v = nullptr;
  GH_RETURN_IF_ERROR(RequireMember(obj, key, where, field, &v));
  return convert(*v, where, Sub(field, key), out);
}
template <typename T, typename Convert>
Status ReadOptional(const Json& obj, const std::string& key, const std::string& where,
                    const std::string& field, Convert&& convert, T* out) {
  const Json* v = Find(obj, key);
  return v == nullptr ? Status::Ok() : convert(*v, where, Sub(field, key), out);
}

// Parses `text` (named `where` in errors), which must hold a JSON object.
inline Status ParseJsonObject(const std::string& text, const std::string& where, Json* out) {
  GH_RETURN_IF_ERROR(ParseJson(text, where, out));
  if (!out->is_object()) return FieldError(where, "", "must be a JSON object");
  return Status::Ok();
}

// Reads and parses the file `path`, which must hold a JSON object.
inline Status ReadJsonObject(const std::string& path, Json* out) {
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(path, &text));
  return ParseJsonObject(text, path, out);
}

// Serializes `j` (indent < 0: one line). Invalid UTF-8 in strings (e.g. a gesture name
// from a caller) is replaced by U+FFFD instead of throwing.
inline std::string Dump(const Json& j, int indent = -1) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

// Shortest text that reads back as the same double (JSON number).
inline Json Number(double v) { return Json(v); }

inline bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Reads the JSON-lines file `path` and calls `parse_line(line, where)` for each line that is
// not blank, `where` being "path:LINE" (1-based) for error messages; stops at the first
// error and returns it.
template <typename ParseLine>
Status ForEachJsonLine(const std::string& path, ParseLine&& parse_line) {
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(path, &text));
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    GH_RETURN_IF_ERROR(parse_line(line, path + ":" + std::to_string(line_number)));
  }
  return Status::Ok();
}

// Runs `read` (a loader's body) and turns an exception escaping it, a JSON access its checks
// missed or memory exhaustion, into an error naming `path` and `format`: loaders return
// errors, they never throw into the application.
template <typename Read>
Status ReadWithoutThrowing(const std::string& path, const std::string& format, Read&& read) {
  try {
    return read();
  } catch (const std::exception& e) {
    return Status::Error(path + ": cannot read " + format + ": " + e.what());
  }
}

}  // namespace gausshand::io_internal
