// Damaged input through the CLI: the files of a run, and of a tracker survey, damaged at random
// (fixed seed) as a broken logger or a careless edit would leave them. Whatever the damage,
// omniloc must exit 0 with finite numbers or 1 with a message naming the damaged file: never
// crash, never write NaN.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli_support.hpp"

namespace {

namespace fs = std::filesystem;
using omniloc::test::CliResult;
using omniloc::test::jsonLine;
using omniloc::test::runCli;

/// What a damaged field or character becomes: non-numbers, overflow, underflow, separators,
/// YAML syntax.
constexpr auto kTokens = std::to_array<const char*>(
    {"nan", "inf", "-inf", "1e400", "",  "x", ",", ",,", "\n", "-0", "1e-400", "#",
     "\"",  "\t",  "-1",   "0",     "[", "]", "{", "}",  ":",  "~",  "null",   "999999999999"});

std::vector<std::string> readLines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

void writeLines(const fs::path& file, const std::vector<std::string>& lines) {
  std::ofstream out(file);
  for (const std::string& line : lines) {
    out << line << "\n";
  }
}

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Whether printed numbers include a NaN or an infinity ("nan", "inf", as printf and iostreams
/// write them, in any case).
bool hasNonFinite(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text.find("nan") != std::string::npos || text.find("inf") != std::string::npos;
}

/// One to four damages to a file's lines, each one of: a comma-separated field replaced by a
/// token, a line deleted, a line copied elsewhere, a character replaced by a token, a line cut
/// short.
void damage(std::vector<std::string>& lines, std::mt19937& rng) {
  auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  auto token = [&] { return std::string(kTokens[pick(kTokens.size())]); };
  const int damages = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int d = 0; d < damages && !lines.empty(); ++d) {
    const std::size_t i = pick(lines.size());
    std::string& line = lines[i];
    switch (pick(5)) {
      case 0: {
        std::vector<std::size_t> commas{0};
        for (std::size_t k = 0; k < line.size(); ++k) {
          if (line[k] == ',') {
            commas.push_back(k + 1);
          }
        }
        const std::size_t begin = commas[pick(commas.size())];
        const std::size_t end = std::min(line.find(',', begin), line.size());
        line.replace(begin, end - begin, token());
        break;
      }
      case 1:
        lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(i));
        break;
      case 2:
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size())), line);
        break;
      case 3:
        if (!line.empty()) {
          line.replace(pick(line.size()), 1, token());
        }
        break;
      default:
        line.resize(pick(line.size() + 1));
        break;
    }
  }
}

/// Copies `base` to `trial`, damages one of `files` there, and returns its name.
std::string damagedCopy(const fs::path& base, const fs::path& trial,
                        const std::vector<std::string>& files, std::mt19937& rng) {
  fs::remove_all(trial);
  fs::copy(base, trial, fs::copy_options::recursive);
  const std::string& file =
      files[std::uniform_int_distribution<std::size_t>(0, files.size() - 1)(rng)];
  std::vector<std::string> lines = readLines(trial / file);
  damage(lines, rng);
  writeLines(trial / file, lines);
  return file;
}

/// Exit 0, or exit 1 with a message naming the damaged file. False (and a failure) otherwise.
bool cleanOutcome(const CliResult& r, const std::string& file, const std::string& what) {
  if (r.status != 0 && r.status != 1) {
    ADD_FAILURE() << what << ": exit " << r.status << "\n" << r.output;
    return false;
  }
  if (r.status == 1) {
    EXPECT_NE(r.output.find(file), std::string::npos)
        << what << ": the error does not name " << file << "\n"
        << r.output;
  }
  return true;
}

/// A tenth of a turn after the 20 s standstill, every sensor of a fused run: small files.
bool simulateShortFusedRun(const fs::path& out) {
  return runCli(
             "simulate --scenario circle --radius 1.75 --turns 0.1 --sensors "
             "odometry,gyro,tracker --out " +
             out.string())
             .status == 0;
}

TEST(CliDamagedInput, RunFilesGiveAnErrorNamingTheFileOrAFiniteEstimate) {
  const fs::path dir = omniloc::test::scratchFolder("damaged_run");
  const fs::path base = dir / "base";
  ASSERT_TRUE(simulateShortFusedRun(base));
  // Every file estimate reads (groundtruth.csv is evaluate's).
  const std::vector<std::string> files = {"run.yaml", "odometry.csv", "gyro.csv", "tracker.csv",
                                          "tracker_calibration.yaml"};
  std::mt19937 rng(20261213);
  int errors = 0;
  constexpr int kTrials = 60;
  for (int trial = 0; trial < kTrials; ++trial) {
    const fs::path run = dir / "trial";
    const std::string file = damagedCopy(base, run, files, rng);
    for (const char* strict : {"", " --strict"}) {
      const fs::path estimate = dir / "e.csv";
      fs::remove(estimate);
      const std::string what = "trial " + std::to_string(trial) + ", " + file + strict;
      const CliResult r =
          runCli("estimate " + run.string() + strict + " --out " + estimate.string());
      if (!cleanOutcome(r, file, what)) {
        continue;
      }
      if (r.status == 0) {
        ASSERT_TRUE(fs::exists(estimate)) << what << ": success without an estimate";
        EXPECT_FALSE(hasNonFinite(readText(estimate))) << what;
      } else {
        ++errors;
        EXPECT_FALSE(fs::exists(estimate)) << what << ": an error still wrote the estimate";
      }
    }
  }
  // The damage is real: most trials are refused, and some (a deleted or copied sample, a
  // comment) are still read.
  EXPECT_GT(errors, 0);
  EXPECT_LT(errors, 2 * kTrials);
}

/// The rows of an estimate CSV (header skipped), each as its numbers.
std::vector<std::vector<double>> estimateRows(const fs::path& file) {
  std::vector<std::vector<double>> rows;
  const std::vector<std::string> lines = readLines(file);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<double> row;
    std::istringstream fields(lines[i]);
    for (std::string field; std::getline(fields, field, ',');) {
      row.push_back(std::stod(field));
    }
    rows.push_back(row);
  }
  return rows;
}

/// The line of estimate's summary that starts with `sensor` (e.g. "odometry").
std::string summaryLine(const std::string& output, const std::string& sensor) {
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  " + sensor + " ", 0) == 0) {
      return line;
    }
  }
  return {};
}

TEST(CliDamagedInput, AnOdometryRowStampedFarAheadIsRejectedAsATimeGlitch) {
  // One row of odometry.csv 1000 s late, its readings ordinary (a logger's clock glitch), in
  // the motion. The estimate holds it, sees the next row go back to the time line, rejects it
  // and goes on: every other sample is used, and the estimate is the clean one's but for it.
  const fs::path dir = omniloc::test::scratchFolder("time_glitch");
  const fs::path clean = dir / "clean";
  ASSERT_TRUE(simulateShortFusedRun(clean));
  const fs::path glitched = dir / "glitched";
  fs::copy(clean, glitched, fs::copy_options::recursive);
  std::vector<std::string> lines = readLines(glitched / "odometry.csv");
  const auto row = std::find_if(lines.begin() + 1, lines.end(), [](const std::string& line) {
    return std::stod(line.substr(0, line.find(','))) >= 22.0;  // 2 s into the motion
  });
  ASSERT_NE(row, lines.end());
  const std::size_t comma = row->find(',');
  std::ostringstream stamp;
  stamp.precision(17);
  stamp << std::stod(row->substr(0, comma)) + 1000.0;
  *row = stamp.str() + row->substr(comma);
  writeLines(glitched / "odometry.csv", lines);

  for (const char* sensors : {"", " --sensors odometry"}) {
    const std::string what = std::string("estimate") + sensors;
    const fs::path clean_estimate = dir / "clean.csv";
    const fs::path glitched_estimate = dir / "glitched.csv";
    const CliResult c =
        runCli("estimate " + clean.string() + sensors + " --out " + clean_estimate.string());
    ASSERT_EQ(c.status, 0) << what << "\n" << c.output;
    const CliResult g =
        runCli("estimate " + glitched.string() + sensors + " --out " + glitched_estimate.string());
    ASSERT_EQ(g.status, 0) << what << "\n" << g.output;
    const std::string odometry = summaryLine(g.output, "odometry");
    EXPECT_NE(odometry.find(" 0 rejected (non-finite), 1 rejected (time)"), std::string::npos)
        << what << "\n"
        << g.output;
    EXPECT_NE(summaryLine(c.output, "odometry").find(" 0 rejected (time)"), std::string::npos)
        << what << "\n"
        << c.output;
    EXPECT_FALSE(hasNonFinite(readText(glitched_estimate))) << what;
    const std::vector<std::vector<double>> clean_rows = estimateRows(clean_estimate);
    const std::vector<std::vector<double>> rows = estimateRows(glitched_estimate);
    ASSERT_EQ(rows.size() + 1, clean_rows.size()) << what;  // a row for every other sample
    EXPECT_NEAR(rows.back()[0], clean_rows.back()[0], 1e-9) << what;
    for (std::size_t k = 1; k < rows.size(); ++k) {
      ASSERT_LT(rows[k - 1][0], rows[k][0]) << what << ", row " << k;
    }
    // The end pose (x, y, psi: 2e-7 m apart, and 8e-7 rad with the gyro) and its covariance's
    // diagonal (4e-6 of itself apart).
    for (const std::size_t i : {1, 2, 3, 4, 7, 9}) {
      const double tolerance = i <= 3 ? 1e-5 : 1e-4 * std::abs(clean_rows.back()[i]);
      EXPECT_NEAR(rows.back()[i], clean_rows.back()[i], tolerance) << what << ", column " << i;
    }
  }
}

TEST(CliDamagedInput, SurveyFilesGiveAnErrorNamingTheFileOrAFiniteTable) {
  const fs::path dir = omniloc::test::scratchFolder("damaged_survey");
  const fs::path base = dir / "base";
  ASSERT_EQ(runCli("simulate --scenario grid-survey --set tracker.survey_duration=2 --out " +
                   base.string())
                .status,
            0);
  std::mt19937 rng(1213);
  int errors = 0;
  constexpr int kTrials = 30;
  for (int trial = 0; trial < kTrials; ++trial) {
    const fs::path survey = dir / "trial";
    // survey.csv is all that calibrate tracker reads.
    const std::string file = damagedCopy(base, survey, {"survey.csv"}, rng);
    const fs::path table = dir / "table.yaml";
    fs::remove(table);
    const std::string what = "trial " + std::to_string(trial);
    const CliResult r =
        runCli("calibrate tracker " + survey.string() + " --json --out " + table.string());
    if (!cleanOutcome(r, file, what)) {
      continue;
    }
    if (r.status == 0) {
      ASSERT_TRUE(fs::exists(table)) << what << ": success without a table";
      const std::string json = jsonLine(r.output);
      EXPECT_FALSE(json.empty()) << what << "\n" << r.output;
      // The JSON writes a non-finite number as null.
      EXPECT_EQ(json.find("null"), std::string::npos) << what << "\n" << json;
      EXPECT_FALSE(hasNonFinite(json)) << what << "\n" << json;
      EXPECT_FALSE(hasNonFinite(readText(table))) << what;
    } else {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
  EXPECT_LT(errors, kTrials);
}

}  // namespace
