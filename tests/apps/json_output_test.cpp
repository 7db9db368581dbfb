// The CLI's JSON (apps/omniloc/json_output.hpp) is valid JSON whatever goes into it: strings
// with quotes and backslashes, NaN and infinity, numbers that need every digit.

#include "omniloc/json_output.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/cli_json.hpp"
#include "apps/cli_support.hpp"

namespace omniloc {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(JsonOutput, AwkwardStringsAndNonFiniteNumbersGiveValidJson) {
  const std::string path = R"(C:\runs\"quoted" run)";
  const double third = 1.0 / 3.0;
  const double sum = 0.1 + 0.2;  // 0.30000000000000004: lost with fewer than 17 digits
  const double tiny = std::numeric_limits<double>::denorm_min();
  cli::Json object = {{"path", path},
                      {"undefined", cli::jsonNumber(kNaN)},
                      {"huge", cli::jsonNumber(kInf)},
                      {"minus_huge", cli::jsonNumber(-kInf)},
                      {"list", cli::jsonNumbers({sum, kNaN, third})},
                      {"tiny", cli::jsonNumber(tiny)},
                      {"count", 7}};
  for (const bool line : {true, false}) {
    const std::string text = line ? cli::jsonLine(object) : cli::jsonFile(object);
    EXPECT_EQ(text.find('\n') == std::string::npos, line) << text;
    for (const char* non_json : {"nan", "NaN", "inf", "Infinity"}) {
      EXPECT_EQ(text.find(non_json), std::string::npos) << text;
    }
    nlohmann::json back;
    ASSERT_NO_THROW(back = nlohmann::json::parse(text)) << text;
    EXPECT_EQ(back["path"], path);
    EXPECT_TRUE(back["undefined"].is_null());
    EXPECT_TRUE(back["huge"].is_null());
    EXPECT_TRUE(back["minus_huge"].is_null());
    EXPECT_EQ(back["list"][0].get<double>(), sum);  // exactly: full round-trip precision
    EXPECT_TRUE(back["list"][1].is_null());
    EXPECT_EQ(back["list"][2].get<double>(), third);
    EXPECT_EQ(back["tiny"].get<double>(), tiny);
    EXPECT_TRUE(back["count"].is_number_integer());
  }
}

TEST(JsonOutput, ALineHasABlankAfterEachColonAndCommaOutsideStrings) {
  // Keys in the order written; ':' and ',' inside a string are the string's own.
  const cli::Json object = {{"b", "x: 1, y\\\""}, {"a", cli::jsonNumbers({1.5, 2.0})}, {"n", 3}};
  EXPECT_EQ(cli::jsonLine(object), R"({"b": "x: 1, y\\\"", "a": [1.5, 2.0], "n": 3})");
}

TEST(JsonOutput, BytesThatAreNotUtf8AreReplacedNotThrown) {
  const cli::Json object = {{"path", std::string("run\xff")}};
  std::string text;
  ASSERT_NO_THROW(text = cli::jsonLine(object));
  EXPECT_EQ(nlohmann::json::parse(text)["path"], "run\xEF\xBF\xBD");  // U+FFFD
}

/// `omniloc evaluate --json` on a run whose path has a quote, a backslash and a space, for an
/// estimate with a covariance and a TUM file without one (nees_mean null, with a note).
TEST(JsonOutput, EvaluateJsonIsValidForAnAwkwardPathAndAMissingNees) {
  const fs::path dir = test::scratchFolder("json_awkward") / "run \"quoted\" back\\slash";
  const auto quoted = [](const fs::path& p) {
    // For the shell; appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on
    // "'" + std::string.
    std::string text = "'";
    text += p.string();
    text += "'";
    return text;
  };
  ASSERT_EQ(test::runCli("simulate --scenario straight --length 1 --out " + quoted(dir)).status, 0);
  const fs::path estimate = dir / "e.csv";
  const fs::path tum = dir / "e.tum";
  ASSERT_EQ(test::runCli("estimate " + quoted(dir) + " --out " + quoted(estimate)).status, 0);
  ASSERT_EQ(test::runCli("export-tum " + quoted(estimate) + " --out " + quoted(tum)).status, 0);

  const test::CliResult own =
      test::runCli("evaluate " + quoted(dir) + " " + quoted(estimate) + " --json");
  ASSERT_EQ(own.status, 0) << own.output;
  const nlohmann::ordered_json scored = test::jsonObject(own.output);
  EXPECT_TRUE(scored["nees_mean"].is_number()) << own.output;
  EXPECT_EQ(scored["format"], "omniloc");
  EXPECT_FALSE(scored.contains("note"));

  const test::CliResult other =
      test::runCli("evaluate " + quoted(dir) + " " + quoted(tum) + " --json");
  ASSERT_EQ(other.status, 0) << other.output;
  const nlohmann::ordered_json unscored = test::jsonObject(other.output);
  EXPECT_TRUE(unscored["nees_mean"].is_null()) << other.output;
  EXPECT_EQ(unscored["format"], "tum");
  EXPECT_EQ(unscored["note"], "a tum trajectory has no covariance: NEES not computed");
  EXPECT_TRUE(unscored["rows_matched"].is_number_integer());
  EXPECT_TRUE(std::isnan(test::jsonNumber(other.output, "nees_mean")));
  // The keys in the order docs/run-format.md lists them.
  std::vector<std::string> keys;
  for (const auto& item : unscored.items()) {
    keys.push_back(item.key());
  }
  EXPECT_EQ(keys, (std::vector<std::string>{
                      "e_long", "e_lat", "e_psi", "rmse_position", "rmse_heading", "nees_mean",
                      "nees_final", "rows_matched", "rows_unmatched", "rows_before_truth",
                      "rows_after_truth", "rows_in_truth_gaps", "nees_rows", "format", "note"}));
}

}  // namespace
}  // namespace omniloc
