#pragma once
// Reading the one JSON object `omniloc calibrate ... --json` prints, in the camera tests.

#include <gtest/gtest.h>

#include <string>

namespace omniloc::test {

/// The number after "KEY": in a JSON text, or the index-th number of the list after it.
inline double jsonNumber(const std::string& json, const std::string& key, int index = 0) {
  std::size_t at = json.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << key << " in " << json;
  if (at == std::string::npos) {
    return 0.0;
  }
  at += key.size() + 4;
  if (json[at] == '[') {
    ++at;
    for (int k = 0; k < index; ++k) {
      at = json.find(',', at) + 1;
    }
  }
  return std::stod(json.substr(at));
}

/// The string after "KEY": in a JSON text.
inline std::string jsonString(const std::string& json, const std::string& key) {
  std::size_t at = json.find("\"" + key + "\": \"");
  EXPECT_NE(at, std::string::npos) << key << " in " << json;
  if (at == std::string::npos) {
    return {};
  }
  at += key.size() + 5;
  return json.substr(at, json.find('"', at) - at);
}

}  // namespace omniloc::test
