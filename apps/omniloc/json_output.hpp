#pragma once
// The JSON the CLI writes (`evaluate --json`, `calibrate --json`, the report's results.json),
// built with nlohmann::json so that strings are escaped and numbers written by the library.
// Only the apps use it: the libraries under src/ return values, never JSON.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace omniloc::cli {

/// Keys stay in the order they are added: the order the outputs have always had and the docs
/// list them in (nlohmann::json would sort them).
using Json = nlohmann::ordered_json;

/// A number for the JSON: null where the data could not give one (NaN, inf), since JSON has
/// no non-finite numbers. Made explicit here rather than left to the serializer, which writes
/// null too, so the object holds what is written.
inline Json jsonNumber(double value) {
  return std::isfinite(value) ? Json(value) : Json(nullptr);
}

/// A list of numbers, each as jsonNumber writes it.
inline Json jsonNumbers(const std::vector<double>& values) {
  Json list = Json::array();
  for (double v : values) {
    list.push_back(jsonNumber(v));
  }
  return list;
}

/// nlohmann's text of `json`: numbers the shortest text that reads back as the same double,
/// strings escaped. A string that is not valid UTF-8 (a path of another encoding) gets U+FFFD
/// for its bad bytes instead of an exception with nothing printed.
inline std::string jsonDump(const Json& json, int indent) {
  return json.dump(indent, ' ', false, Json::error_handler_t::replace);
}

/// One line, what the commands print on stdout: `{"key": value, "list": [1, 2]}`. nlohmann's
/// compact form has no blank after ':' and ','; the CLI's JSON always had one, and scripts
/// and tests that look for `"key": value` in the line rely on it, so one is put back after each
/// ':' and ',' that is not inside a string.
inline std::string jsonLine(const Json& json) {
  const std::string compact = jsonDump(json, -1);
  std::string line;
  line.reserve(compact.size() + compact.size() / 4);
  bool in_string = false;
  bool escaped = false;
  for (const char c : compact) {
    line += c;
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == ':' || c == ',') {
      line += ' ';
    }
  }
  return line;
}

/// A whole file (results.json): laid out two spaces per level, and a final newline.
inline std::string jsonFile(const Json& json) {
  return jsonDump(json, 2) + "\n";
}

}  // namespace omniloc::cli
