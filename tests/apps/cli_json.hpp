#pragma once
// Reading the one JSON object that `omniloc evaluate --json` or `omniloc calibrate ... --json`
// prints. Parsed with nlohmann::json, so a test also fails on output that is not valid JSON.

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace omniloc::test {

/// The JSON object on the first line of `output` (stdout and stderr) that starts with '{', its
/// keys in the order printed. Not there, or not valid JSON: a test failure, and an empty object.
inline nlohmann::ordered_json jsonObject(const std::string& output) {
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.front() != '{') {
      continue;
    }
    try {
      return nlohmann::ordered_json::parse(line);
    } catch (const nlohmann::ordered_json::parse_error& e) {
      ADD_FAILURE() << "not valid JSON (" << e.what() << "): " << line;
      return nlohmann::ordered_json::object();
    }
  }
  ADD_FAILURE() << "no JSON object in:\n" << output;
  return nlohmann::ordered_json::object();
}

/// The number at KEY of the JSON object in `output`, or the index-th number of the list there.
/// null (what the CLI writes for a value it could not compute) reads as NaN.
inline double jsonNumber(const std::string& output, const std::string& key, int index = 0) {
  const nlohmann::ordered_json object = jsonObject(output);
  if (!object.contains(key)) {
    ADD_FAILURE() << key << " not in " << output;
    return 0.0;
  }
  nlohmann::ordered_json value = object.at(key);
  if (value.is_array()) {
    value = value.at(static_cast<std::size_t>(index));
  }
  if (value.is_null()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  EXPECT_TRUE(value.is_number()) << key << " in " << output;
  return value.is_number() ? value.get<double>() : 0.0;
}

/// The string at KEY of the JSON object in `output`.
inline std::string jsonString(const std::string& output, const std::string& key) {
  const nlohmann::ordered_json object = jsonObject(output);
  if (!object.contains(key) || !object.at(key).is_string()) {
    ADD_FAILURE() << key << " is not a string in " << output;
    return {};
  }
  return object.at(key).get<std::string>();
}

}  // namespace omniloc::test
