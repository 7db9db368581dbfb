// The omniloc CLI driven as a user would: simulate, estimate, evaluate, bad input.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli_json.hpp"
#include "apps/cli_support.hpp"

namespace {

namespace fs = std::filesystem;

using Result = omniloc::test::CliResult;
using omniloc::test::jsonLine;

Result run(const std::string& args) {
  return omniloc::test::runCli(args);
}

fs::path scratch(const std::string& name) {
  return omniloc::test::scratchFolder(name);
}

double jsonValue(const std::string& json, const std::string& key) {
  return omniloc::test::jsonNumber(json, key);
}

void replaceLine(const fs::path& file, int line_number, const std::string& text) {
  std::ifstream in(file);
  std::stringstream out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    out << (n == line_number ? text : line) << "\n";
  }
  in.close();
  std::ofstream(file) << out.str();
}

/// A fresh scratch folder holding a 1 m straight run in DIR/run; returns DIR.
fs::path scratchWithStraightRun(const std::string& name) {
  const fs::path dir = scratch(name);
  const Result r = run("simulate --scenario straight --length 1 --out " + (dir / "run").string());
  EXPECT_EQ(r.status, 0) << r.output;
  return dir;
}

TEST(Cli, FusedRunFromSimulateToEvaluateWithDelayOptions) {
  const fs::path dir = scratch("fused");
  const std::string runDir = (dir / "run").string();
  ASSERT_EQ(run("simulate --scenario circle --radius 1.75 --sensors odometry,gyro,tracker "
                "--set gyro.scale=0.9835 --set tracker.delay=0.18 --set tracker.rate=33 --out " +
                runDir)
                .status,
            0);
  for (const char* file : {"gyro.csv", "tracker.csv", "tracker_calibration.yaml"}) {
    EXPECT_TRUE(fs::exists(dir / "run" / file)) << file;
  }
  const std::string est = (dir / "e.csv").string();
  const Result e = run("estimate " + runDir + " --out " + est);  // every sensor of the run
  ASSERT_EQ(e.status, 0) << e.output;
  EXPECT_NE(e.output.find("tracker"), std::string::npos);
  const Result j = run("evaluate " + runDir + " " + est + " --json");
  const double rmse = jsonValue(j.output, "rmse_position");
  EXPECT_LT(rmse, 0.01);
  const Result naive =
      run("estimate " + runDir + " --no-delay-compensation --tracker-rate 10 --out " + est);
  EXPECT_EQ(naive.status, 0) << naive.output;
  EXPECT_NE(naive.output.find("skipped (rate)"), std::string::npos);
  const Result missing = run("estimate " + runDir + " --sensors odometry,sonar --out " + est);
  EXPECT_NE(missing.status, 0);
}

TEST(Cli, GridSurveyWritesTheSurveyAndItsTable) {
  const fs::path dir = scratch("survey");
  const Result r = run("simulate --scenario grid-survey --out " + (dir / "s").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "s" / "survey.csv"));
  EXPECT_TRUE(fs::exists(dir / "s" / "tracker_calibration.yaml"));
}

TEST(Cli, CalibrateWritesConfigsThatEstimateReads) {
  const fs::path dir = scratch("calibrate");
  std::string runs;
  for (int s = 1; s <= 6; ++s) {
    const std::string run_dir = (dir / ("r" + std::to_string(s))).string();
    ASSERT_EQ(
        run("simulate --scenario circle --radius 1 --wheels awc --noise random --sensors "
            "odometry,gyro,tracker --seed " +
            std::to_string(s) + " --direction " + (s % 2 ? "ccw" : "cw") + " --out " + run_dir)
            .status,
        0);
    runs += " " + run_dir;
  }
  const std::string odo = (dir / "odometry.yaml").string();
  const Result o = run("calibrate odometry" + runs + " --json --out " + odo + " --report " +
                       (dir / "odometry.md").string());
  ASSERT_EQ(o.status, 0) << o.output;
  EXPECT_NE(o.output.find("\"Vo_lat\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "odometry.md"));
  const std::string scale = (dir / "scale.yaml").string();
  const Result g = run("calibrate gyro-scale" + runs + " --json --out " + scale);
  ASSERT_EQ(g.status, 0) << g.output;
  EXPECT_NE(g.output.find("\"correction_factor\""), std::string::npos);
  const std::string noise = (dir / "noise.yaml").string();
  ASSERT_EQ(run("calibrate gyro-noise" + runs + " --json --out " + noise).status, 0);
  const std::string delay = (dir / "delay.yaml").string();
  const Result d =
      run("calibrate tracker-delay " + (dir / "r1").string() + " --json --out " + delay);
  ASSERT_EQ(d.status, 0) << d.output;
  // The lab's survey of the same tracker (random errors: noise, no distortion).
  ASSERT_EQ(run("simulate --scenario grid-survey --noise random --out " + (dir / "survey").string())
                .status,
            0);
  const std::string table = (dir / "tracker.yaml").string();
  const Result t = run("calibrate tracker " + (dir / "survey").string() + " --json --out " + table);
  ASSERT_EQ(t.status, 0) << t.output;
  EXPECT_NE(t.output.find("\"rms_corrected\""), std::string::npos);
  EXPECT_NE(t.output.find("\"placement_std\""), std::string::npos);
  // Every file at once, merged, into an estimate.
  const std::string est = (dir / "e.csv").string();
  const Result e =
      run("estimate " + (dir / "r2").string() + " --config " + odo + " --config " + scale +
          " --config " + noise + " --config " + delay + " --config " + table + " --out " + est);
  ASSERT_EQ(e.status, 0) << e.output;
  const auto rmse = [&](const std::string& estimate) {
    const Result j = run("evaluate " + (dir / "r2").string() + " " + estimate + " --json");
    return jsonValue(j.output, "rmse_position");
  };
  const std::string reference = (dir / "e_true.csv").string();
  ASSERT_EQ(run("estimate " + (dir / "r2").string() + " --out " + reference).status, 0);
  // Parameters from six runs are rough; the estimate must stay close to the true-parameter one.
  EXPECT_LT(rmse(est), 2.0 * rmse(reference) + 0.001);
}

TEST(Cli, CalibrationInputsThatCannotSupportAnEstimateAreErrors) {
  const fs::path dir = scratch("calibrate_bad");
  const std::string one = (dir / "one").string();
  ASSERT_EQ(run("simulate --scenario straight --noise random --out " + one).status, 0);
  const Result single =
      run("calibrate odometry " + one + " " + one + "_missing --out " + (dir / "x.yaml").string());
  EXPECT_NE(single.status, 0);
  const Result r1 = run("calibrate odometry " + one + " --out " + (dir / "x.yaml").string());
  EXPECT_NE(r1.status, 0);
  EXPECT_NE(r1.output.find("at least 2"), std::string::npos) << r1.output;
  const std::string still = (dir / "still").string();
  ASSERT_EQ(
      run("simulate --scenario standstill --duration 600 --sensors gyro --out " + still).status, 0);
  const Result short_log =
      run("calibrate gyro-static " + still + " --out " + (dir / "g.yaml").string());
  EXPECT_NE(short_log.status, 0);
  EXPECT_NE(short_log.output.find("segment"), std::string::npos) << short_log.output;
  const std::string survey = (dir / "survey").string();
  ASSERT_EQ(
      run("simulate --scenario grid-survey --set tracker.survey_duration=1 --out " + survey).status,
      0);
  {
    // Drop every reading of one grid point.
    std::ifstream in(survey + "/survey.csv");
    std::string text;
    std::string l;
    while (std::getline(in, l)) {
      if (l.rfind("3,0,", 0) != 0) {
        text += l + "\n";
      }
    }
    in.close();
    std::ofstream(survey + "/survey.csv") << text;
  }
  const Result hole = run("calibrate tracker " + survey + " --out " + (dir / "t.yaml").string());
  EXPECT_NE(hole.status, 0);
  EXPECT_NE(hole.output.find("grid point"), std::string::npos) << hole.output;
}

}  // namespace

TEST(Cli, SimulateEstimateEvaluateNoiseFreeCircle) {
  const fs::path dir = scratch("circle");
  const fs::path runDir = dir / "run";
  ASSERT_EQ(run("simulate --scenario circle --radius 1 --wheels awc --noise none --out " +
                runDir.string())
                .status,
            0);
  for (const char* k : {"lsq", "averaging"}) {
    const fs::path est = dir / (std::string(k) + ".csv");
    const Result e =
        run("estimate " + runDir.string() + " --kinematics " + k + " --out " + est.string());
    ASSERT_EQ(e.status, 0) << e.output;
    const Result j = run("evaluate " + runDir.string() + " " + est.string() + " --json");
    ASSERT_EQ(j.status, 0) << j.output;
    EXPECT_LT(std::abs(jsonValue(j.output, "e_long")), 1e-3);
    EXPECT_LT(std::abs(jsonValue(j.output, "e_lat")), 1e-3);
    EXPECT_LT(std::abs(jsonValue(j.output, "e_psi")), 1.7e-4);
    jsonValue(j.output, "rmse_position");
    jsonValue(j.output, "rmse_heading");
    jsonValue(j.output, "nees_mean");
  }
  ASSERT_EQ(
      run("estimate " + runDir.string() + " --format tum --out " + (dir / "e.tum").string()).status,
      0);
  std::ifstream tum(dir / "e.tum");
  std::string header;
  std::getline(tum, header);
  EXPECT_EQ(header.rfind("#", 0), 0u);
}

TEST(Cli, SetOverridesATrueParameterAndUnknownPathsFail) {
  const fs::path dir = scratch("set");
  EXPECT_EQ(
      run("simulate --scenario straight --length 1 --set odometry.variance_basis=2e-4 --out " +
          (dir / "a").string())
          .status,
      0);
  std::ifstream yaml(dir / "a" / "run.yaml");
  std::stringstream text;
  text << yaml.rdbuf();
  EXPECT_NE(text.str().find("variance_basis: 0.0002"), std::string::npos) << text.str();
  const Result bad =
      run("simulate --scenario straight --set odometry.varianse=2 --out " + (dir / "b").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("odometry.varianse"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "odometry.csv"));
}

TEST(Cli, BadOdometryIsAnErrorNamingFileLineAndColumnAndWritesNothing) {
  const fs::path dir = scratchWithStraightRun("bad");
  const fs::path runDir = dir / "run";
  ASSERT_TRUE(fs::exists(runDir / "odometry.csv"));
  replaceLine(runDir / "odometry.csv", 5, "0.032,1.0,0,abc,0,1,0,1,0");
  const fs::path est = dir / "est.csv";
  const Result r = run("estimate " + runDir.string() + " --out " + est.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("odometry.csv:5:4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("drive_2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(est));

  replaceLine(runDir / "odometry.csv", 5, "0.001,1.0,0,1,0,1,0,1,0");  // time goes backwards
  const Result t = run("estimate " + runDir.string() + " --out " + est.string());
  EXPECT_NE(t.status, 0);
  EXPECT_NE(t.output.find("odometry.csv:5:1"), std::string::npos) << t.output;

  const Result missing = run("estimate " + (dir / "nothing").string() + " --out " + est.string());
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("run.yaml"), std::string::npos) << missing.output;
}

TEST(Cli, NonFiniteSampleIsCountedOrWithStrictAnError) {
  const fs::path dir = scratchWithStraightRun("nan");
  const fs::path runDir = dir / "run";
  ASSERT_TRUE(fs::exists(runDir / "odometry.csv"));
  replaceLine(runDir / "odometry.csv", 6, "0.032,nan,0,1,0,1,0,1,0");
  const fs::path est = dir / "est.csv";
  const Result r = run("estimate " + runDir.string() + " --out " + est.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("1 rejected (non-finite)"), std::string::npos) << r.output;
  std::ifstream in(est);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content.find("nan"), std::string::npos);

  const Result strict =
      run("estimate " + runDir.string() + " --strict --out " + (dir / "strict.csv").string());
  EXPECT_NE(strict.status, 0);
  EXPECT_NE(strict.output.find("odometry.csv:6:2"), std::string::npos) << strict.output;
  EXPECT_FALSE(fs::exists(dir / "strict.csv"));
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"simulate", "estimate", "evaluate", "report", "export-tum"}) {
    const Result r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.output.find("--"), std::string::npos) << sub;
  }
}

TEST(Cli, ReportKeepsTheRunsAskedFor) {
  const fs::path dir = scratch("report");
  const fs::path out = dir / "report";
  // --no-figures: tables only (the figures have their own test, ReportPageMatchesResults).
  ASSERT_EQ(run("report --quick --no-figures --out " + out.string()).status, 0);
  int kept = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(out / "runs")) {
    EXPECT_TRUE(fs::exists(entry.path() / "run.yaml")) << entry.path();
    EXPECT_EQ(entry.path().filename().string().substr(entry.path().filename().string().size() - 2),
              "-1");  // the first run of its case
    ++kept;
  }
  EXPECT_EQ(kept, 4);  // Table 2.1's four cases
  // A second report into the same folder leaves nothing of the first that it does not
  // describe: with --keep-runs none no runs/, and no stale figure; other files are the user's.
  fs::create_directories(out / "figures");
  std::ofstream(out / "figures" / "stale.png") << "old";
  std::ofstream(out / "notes.txt") << "mine";
  // --quick runs 3 per case, whatever --runs says, and says so.
  const Result none =
      run("report --quick --no-figures --runs 5 --keep-runs none --out " + out.string());
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("--runs 5 is ignored"), std::string::npos) << none.output;
  EXPECT_FALSE(fs::exists(out / "runs"));
  EXPECT_FALSE(fs::exists(out / "figures" / "stale.png"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "index.html"));
  // results.json is valid JSON with the sections, in the order, that docs and scripts name.
  std::ifstream results(out / "results.json");
  const auto json = nlohmann::ordered_json::parse(results);  // throws (a failure) if invalid
  std::vector<std::string> sections;
  for (const auto& item : json.items()) {
    sections.push_back(item.key());
  }
  EXPECT_EQ(sections, (std::vector<std::string>{"table_2_1", "findings", "chapter_3", "chapter_6",
                                                "figure_6_1", "chapter_5", "chapter_2_figures",
                                                "chapter_3_figures", "beyond_thesis",
                                                "reproduction", "units", "provenance"}));
  EXPECT_EQ(json["table_2_1"].size(), 8u);  // four cases, two methods each
  EXPECT_TRUE(json["chapter_5"]["table_6_3"]["whole"].is_number());
  EXPECT_EQ(json["provenance"]["figures"]["drawn"], false);
  EXPECT_NE(json["provenance"]["command_line"].get<std::string>().find("--keep-runs none"),
            std::string::npos);
  // Tables only: the page says so, and every figure keeps its caption.
  std::ifstream page_file(out / "index.html");
  const std::string page((std::istreambuf_iterator<char>(page_file)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("Figures not drawn: not asked for (--no-figures)"), std::string::npos);
  EXPECT_NE(page.find("<figcaption>Fig. 6.1:"), std::string::npos);
  EXPECT_NE(run("report --keep-runs some --out " + (dir / "bad").string()).status, 0);
  EXPECT_NE(run("report --jobs 0 --out " + (dir / "bad").string()).status, 0);
}

TEST(Cli, SimulatesAWaypointRoute) {
  const fs::path dir = scratch("waypoints");
  // AWC: the wheels are steered exactly (with IWC's servos the route ends a few cm off).
  const Result r =
      run("simulate --scenario waypoints --waypoints '3.5,2.5;3.5,3.5' --noise none --wheels awc "
          "--out " +
          (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream truth(dir / "run" / "groundtruth.csv");
  std::string line;
  std::string last;
  while (std::getline(truth, line)) {
    last = line;
  }
  double t = 0.0;
  double x = 0.0;
  double y = 0.0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf", &t, &x, &y), 3) << last;
  EXPECT_NEAR(x, 3.5, 1e-4);  // the last waypoint, from (2.5, 2.5)
  EXPECT_NEAR(y, 3.5, 1e-4);
  const Result bad =
      run("simulate --scenario waypoints --waypoints '3.5,x' --out " + (dir / "bad").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("'x' is not a number"), std::string::npos) << bad.output;
  EXPECT_NE(run("simulate --scenario waypoints --out " + (dir / "none").string()).status, 0);
  EXPECT_NE(run("simulate --waypoints '1,1' --out " + (dir / "circle").string()).status, 0);
}

TEST(Cli, UnsupportedSensorIsAClearError) {
  const Result r = run("simulate --sensors odometry,sonar --out " + scratch("sonar").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("sonar"), std::string::npos);
}

TEST(Cli, SimulatesADifferentialDriveFromAPreset) {
  const fs::path dir = scratch("diff");
  { std::ofstream(dir / "sim.yaml") << "platform: {preset: differential, half_track: 0.25}\n"; }
  const Result s =
      run("simulate --scenario circle --radius 1 --config " + (dir / "sim.yaml").string() +
          " --noise none --out " + (dir / "run").string());
  ASSERT_EQ(s.status, 0) << s.output;
  const Result e = run("estimate " + (dir / "run").string() + " --out " + (dir / "e.csv").string());
  ASSERT_EQ(e.status, 0) << e.output;
  EXPECT_NE(e.output.find("kinematics lsq"), std::string::npos) << e.output;
  const Result j =
      run("evaluate " + (dir / "run").string() + " " + (dir / "e.csv").string() + " --json");
  EXPECT_LT(std::abs(jsonValue(j.output, "e_long")), 1e-6) << j.output;
}

namespace {

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeFile(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

/// `status` and every one of `words` in the output.
void expectOutcome(const std::string& args, int status, const std::vector<std::string>& words) {
  const Result r = run(args);
  EXPECT_EQ(r.status, status) << args << "\n" << r.output;
  for (const std::string& w : words) {
    EXPECT_NE(r.output.find(w), std::string::npos) << args << ": no '" << w << "' in\n" << r.output;
  }
}

}  // namespace

TEST(Cli, VersionNamesTheVersionAndTheCommit) {
  const Result r = run("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(std::regex_match(
      r.output,
      std::regex(R"(omniloc [0-9]+\.[0-9]+\.[0-9]+ \(commit ([0-9a-f]{4,}|unknown)\)\n)")))
      << r.output;
}

TEST(Cli, ExitStatusIsOneForInputAndTwoForUsageErrors) {
  const fs::path dir = scratch("exit_status");
  const std::string out = " --out " + (dir / "run").string();
  // CLI11's refusals: its message and the hint stay, the status is 2, an unknown one is named.
  expectOutcome(
      "simulate --frobnicate 3" + out, 2,
      {"unknown option '--frobnicate' for 'omniloc simulate'", "not expected", "simulate --help"});
  expectOutcome("--frobnicate", 2, {"unknown option '--frobnicate'"});
  expectOutcome("simulat" + out, 2, {"unknown command 'simulat'", "simulate, estimate"});
  expectOutcome("estimate " + dir.string(), 2, {"--out is required"});
  expectOutcome("simulate --seed abc" + out, 2, {"--seed"});
  // Numbers out of range, refused before anything is converted or written.
  expectOutcome("simulate --seed -5" + out, 2, {"--seed", "'-5'", "0 to 18446744073709551615"});
  expectOutcome("simulate --seed 18446744073709551616" + out, 2, {"--seed"});
  expectOutcome("simulate --turns 0" + out, 2, {"--turns", "positive"});
  expectOutcome("simulate --length nan --scenario straight" + out, 2, {"--length"});
  expectOutcome("simulate --standstill -1" + out, 2, {"--standstill", "non-negative"});
  expectOutcome("estimate " + dir.string() + " --tracker-rate -2" + out, 2, {"--tracker-rate"});
  expectOutcome("report --runs 0 --out " + dir.string(), 2, {"--runs", "1 to 1000"});
  expectOutcome("import mrclam " + dir.string() + " --robot 6" + out, 2, {"--robot", "1 to 5"});
  expectOutcome("calibrate gyro-static " + dir.string() + " --segment 0" + out, 2, {"--segment"});
  // Values the command refuses after parsing, and options that do not go together.
  expectOutcome("simulate --wheels diagonal" + out, 2, {"--wheels", "diagonal"});
  expectOutcome("simulate --sensors odometry,sonar" + out, 2, {"--sensors", "sonar"});
  expectOutcome("simulate --scenario straight --duration 5" + out, 2, {"--duration"});
  expectOutcome("estimate " + dir.string() + " --kinematics magic" + out, 2, {"--kinematics"});
  expectOutcome("calibrate magic " + dir.string() + out, 2, {"unknown calibration 'magic'"});
  expectOutcome("calibrate odometry " + dir.string() + " --model shared" + out, 2,
                {"needs at least"});
  expectOutcome("import mrclam " + dir.string() + out, 2, {"--robot N"});
  expectOutcome("import hovercraft " + dir.string() + out, 2, {"hovercraft"});
  EXPECT_FALSE(fs::exists(dir / "run"));
  // Input errors: the command line is right, the files are not.
  expectOutcome("estimate " + (dir / "missing").string() + out, 1, {"run.yaml"});
  expectOutcome("evaluate " + dir.string() + " " + (dir / "e.csv").string(), 1,
                {"groundtruth.csv"});
  // The largest seed is in range.
  expectOutcome("simulate --scenario straight --length 0.1 --seed 18446744073709551615" + out, 0,
                {});
  EXPECT_NE(readFile(dir / "run" / "run.yaml").find("18446744073709551615"), std::string::npos);
}

TEST(Cli, SimulateRefusesAFolderWithAnEarlierRunUnlessForced) {
  const fs::path dir = scratchWithStraightRun("force");
  const fs::path runDir = dir / "run";
  const std::string simulate = "simulate --scenario straight --length 0.5 --out " + runDir.string();
  ASSERT_EQ(
      run("estimate " + runDir.string() + " --out " + (runDir / "estimate.csv").string()).status,
      0);
  fs::create_directories(runDir / "images");
  writeFile(runDir / "images" / "left_000001.png", "an earlier rendering");
  writeFile(runDir / "images" / "holiday.png", "the user's");
  writeFile(runDir / "notes.txt", "the user's");
  writeFile(runDir / "e.csv", "the user's");
  const std::string before = readFile(runDir / "odometry.csv");

  const Result refused = run(simulate);
  EXPECT_EQ(refused.status, 1) << refused.output;
  EXPECT_NE(refused.output.find(runDir.string() + ": holds the files of an earlier run"),
            std::string::npos)
      << refused.output;
  EXPECT_NE(refused.output.find((runDir / "run.yaml").string()), std::string::npos);
  EXPECT_NE(refused.output.find("--force"), std::string::npos);
  EXPECT_EQ(readFile(runDir / "odometry.csv"), before);  // nothing touched

  const Result forced = run(simulate + " --force");
  ASSERT_EQ(forced.status, 0) << forced.output;
  EXPECT_NE(readFile(runDir / "odometry.csv"), before);  // the new run
  EXPECT_FALSE(fs::exists(runDir / "estimate.csv"));     // the stale estimate is gone
  EXPECT_FALSE(fs::exists(runDir / "images" / "left_000001.png"));
  for (const char* kept : {"notes.txt", "e.csv", "images/holiday.png"}) {
    EXPECT_EQ(readFile(runDir / kept), "the user's") << kept;
  }
  // A folder with no run files in it needs no --force.
  const fs::path mine = dir / "mine";
  fs::create_directories(mine);
  writeFile(mine / "notes.txt", "the user's");
  EXPECT_EQ(run("simulate --scenario straight --length 0.5 --out " + mine.string()).status, 0);
  EXPECT_TRUE(fs::exists(mine / "odometry.csv"));
}

TEST(Cli, EvaluateScoresTumAndPlainCsvTrajectoriesOfOtherTools) {
  const fs::path dir = scratch("evaluate_any");
  const fs::path runDir = dir / "run";
  ASSERT_EQ(
      run("simulate --scenario circle --radius 1 --turns 0.5 --out " + runDir.string()).status, 0);
  const fs::path csv = dir / "e.csv";
  const fs::path tum = dir / "e.tum";
  ASSERT_EQ(run("estimate " + runDir.string() + " --out " + csv.string()).status, 0);
  ASSERT_EQ(run("estimate " + runDir.string() + " --format tum --out " + tum.string()).status, 0);
  const auto evaluate = [&](const fs::path& file, const std::string& options = "") {
    const Result r = run("evaluate " + runDir.string() + " " + file.string() + " --json" + options);
    EXPECT_EQ(r.status, 0) << r.output;
    return r;
  };
  const std::string own = jsonLine(evaluate(csv).output);
  EXPECT_NE(own.find("\"format\": \"omniloc\""), std::string::npos) << own;
  EXPECT_GT(jsonValue(own, "nees_mean"), 0.0);
  const double rmse = jsonValue(own, "rmse_position");

  // TUM: the same poses, no covariance, so no NEES (null, and a note).
  const std::string from_tum = jsonLine(evaluate(tum).output);
  EXPECT_NE(from_tum.find("\"format\": \"tum\""), std::string::npos) << from_tum;
  EXPECT_NE(from_tum.find("\"nees_mean\": null"), std::string::npos) << from_tum;
  EXPECT_NE(from_tum.find("\"note\": \"a tum trajectory has no covariance"), std::string::npos);
  EXPECT_NEAR(jsonValue(from_tum, "rmse_position"), rmse, 1e-12);
  EXPECT_NEAR(jsonValue(from_tum, "e_psi"), jsonValue(own, "e_psi"), 1e-12);

  // Another tool's CSV: a comment, spaces, an extra column, and rows outside the truth's span.
  std::istringstream rows(readFile(csv));
  std::string line;
  std::getline(rows, line);  // the estimate's header
  std::string other = "# written by another tool\nt, x, y, psi, speed\n-1, 0, 0, 0, 0\n";
  int count = 1;
  double last_t = 0.0;
  while (std::getline(rows, line)) {
    std::istringstream fields(line);
    std::string t, x, y, psi;
    std::getline(fields, t, ',');
    std::getline(fields, x, ',');
    std::getline(fields, y, ',');
    std::getline(fields, psi, ',');
    other += t + ", " + x + ", " + y + ", " + psi + ", 0.3\n";
    last_t = std::stod(t);
    ++count;
  }
  other += std::to_string(last_t + 100.0) + ", 0, 0, 0, 0\n";
  ++count;
  const fs::path plain = dir / "other.csv";
  writeFile(plain, other);
  const Result scored = evaluate(plain);
  const std::string from_csv = jsonLine(scored.output);
  EXPECT_NE(from_csv.find("\"format\": \"csv\""), std::string::npos) << from_csv;
  EXPECT_NE(from_csv.find("\"nees_mean\": null"), std::string::npos) << from_csv;
  EXPECT_NEAR(jsonValue(from_csv, "rmse_position"), rmse, 1e-12);
  EXPECT_EQ(jsonValue(from_csv, "rows_unmatched"), 2.0);
  EXPECT_EQ(jsonValue(from_csv, "rows_before_truth"), 1.0);
  EXPECT_EQ(jsonValue(from_csv, "rows_after_truth"), 1.0);
  EXPECT_EQ(jsonValue(from_csv, "rows_matched"), count - 2.0);
  EXPECT_NE(scored.output.find("2 of " + std::to_string(count) + " rows of " + plain.string() +
                               " not scored"),
            std::string::npos)
      << scored.output;
  EXPECT_NE(scored.output.find("columns speed ignored"), std::string::npos) << scored.output;

  // --format takes the file as asked: the estimate as a plain CSV drops its covariance.
  const std::string forced = jsonLine(evaluate(csv, " --format csv").output);
  EXPECT_NE(forced.find("\"nees_mean\": null"), std::string::npos) << forced;
  expectOutcome("evaluate " + runDir.string() + " " + csv.string() + " --format tum", 1,
                {csv.string() + ":1:2: field 'tx'", "TUM row"});
  expectOutcome("evaluate " + runDir.string() + " " + csv.string() + " --format kitti", 2,
                {"--format"});
  // Not one row in the truth's span: an error that says where both lie in time.
  writeFile(dir / "late.tum", "1000 0 0 0 0 0 0 1\n1001 0 0 0 0 0 0 1\n");
  expectOutcome("evaluate " + runDir.string() + " " + (dir / "late.tum").string(), 1,
                {"no row lies within the ground truth's time span", "t 1000 to 1001 s"});
  // The human-readable form says why there is no NEES.
  expectOutcome("evaluate " + runDir.string() + " " + tum.string(), 0,
                {"RMSE position", "no covariance: NEES not computed"});
}

TEST(Cli, ByteOrderMarksAreSkippedInCsvAndYamlFiles) {
  const fs::path dir = scratchWithStraightRun("bom");
  const fs::path runDir = dir / "run";
  const std::string bom = "\xEF\xBB\xBF";
  for (const char* file : {"run.yaml", "odometry.csv", "groundtruth.csv"}) {
    writeFile(runDir / file, bom + readFile(runDir / file));
  }
  writeFile(dir / "config.yaml", bom + "odometry:\n  variance_basis: 2e-4\n");
  const fs::path est = dir / "e.csv";
  const Result e = run("estimate " + runDir.string() + " --config " +
                       (dir / "config.yaml").string() + " --out " + est.string());
  ASSERT_EQ(e.status, 0) << e.output;
  const Result j = run("evaluate " + runDir.string() + " " + est.string() + " --json");
  ASSERT_EQ(j.status, 0) << j.output;
  EXPECT_LT(jsonValue(jsonLine(j.output), "rmse_position"), 0.05);
}

TEST(Cli, OptionsTheSensorsMakeMeaninglessAreWarnedAbout) {
  const fs::path dir = scratch("meaningless");
  const fs::path odometry = dir / "odometry";
  expectOutcome(
      "simulate --scenario straight --length 0.5 --set gyro.scale=0.98 --radius 2 --out " +
          odometry.string(),
      0, {"warning: --set gyro.scale=0.98: no gyro is simulated", "warning: --radius"});
  const std::string est = " --out " + (dir / "e.csv").string();
  expectOutcome("estimate " + odometry.string() + " --tracker-rate 5 --no-delay-compensation" + est,
                0, {"warning: --tracker-rate: no tracker", "warning: --no-delay-compensation"});
  // Asking for the stereo filter without stereo stays an error: that filter would not run.
  expectOutcome("estimate " + odometry.string() + " --landmarks augmented" + est, 2,
                {"--landmarks augmented", "no stereo camera"});
  // With a tracker the same options mean something, and nothing is said.
  const fs::path tracked = dir / "tracked";
  const Result s =
      run("simulate --scenario straight --length 0.5 --sensors odometry,tracker "
          "--set tracker.rate=20 --out " +
          tracked.string());
  ASSERT_EQ(s.status, 0) << s.output;
  EXPECT_EQ(s.output.find("warning"), std::string::npos) << s.output;
  const Result e =
      run("estimate " + tracked.string() + " --tracker-rate 5 --no-delay-compensation" + est);
  ASSERT_EQ(e.status, 0) << e.output;
  EXPECT_EQ(e.output.find("warning"), std::string::npos) << e.output;
}
