// omniloc command-line tool: argument parsing only; the work is in commands.cpp.
// Exit status (README, "Exit status"): 0 success, 1 an input error, 2 a usage error.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <exception>
#include <iostream>
#include <limits>
#include <optional>

#include "omniloc/commands.hpp"

#ifndef OMNILOC_VERSION
#define OMNILOC_VERSION "unknown"  // set by CMakeLists.txt from project(VERSION)
#endif
#ifndef OMNILOC_GIT_COMMIT
#define OMNILOC_GIT_COMMIT "unknown"  // set by CMakeLists.txt at configure time
#endif

namespace omniloc::cli {
/// `extract RUN_DIR` (apps/omniloc/extract.cpp); sets `status` when it runs.
void addExtract(CLI::App& app, int& status);
}  // namespace omniloc::cli

namespace {

using namespace omniloc::cli;

int g_status = 0;  // set by the subcommand that ran

// CLI11 converts "-5" into an unsigned option as 2^64 - 5, and takes "inf" or "nan" for a
// length: the values are checked as text, before the conversion, by these validators.

/// The whole text as a finite number (a leading '+' allowed); nullopt otherwise.
std::optional<double> finiteNumber(const std::string& text) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || begin == end || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

CLI::Validator numberCheck(const std::string& description, bool (*accept)(double)) {
  return CLI::Validator(
      [description, accept](std::string& text) -> std::string {
        const std::optional<double> value = finiteNumber(text);
        return value && accept(*value)
                   ? std::string()
                   : "expected a " + description + " number, got '" + text + "'";
      },
      "", description);
}

const CLI::Validator kPositive = numberCheck("positive", [](double v) { return v > 0.0; });
const CLI::Validator kNonNegative = numberCheck("non-negative", [](double v) { return v >= 0.0; });
const CLI::Validator kFinite = numberCheck("finite", [](double) { return true; });

/// An integer from lo to hi, the whole text in decimal digits (with a '-' where lo < 0).
template <typename Int>
CLI::Validator integerIn(Int lo, Int hi) {
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        Int value{};
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (ec == std::errc() && ptr == end && value >= lo && value <= hi) {
          return {};
        }
        return "expected an integer from " + range + ", got '" + text + "'";
      },
      "", "integer " + range);
}

void addSimulate(CLI::App& app, SimulateOptions& o) {
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate the platform and write a run directory");
  cmd->add_option(
         "--scenario", o.scenario,
         "straight | circle | figure8 | waypoints | standstill | grid-survey | stereo-demo")
      ->capture_default_str();
  cmd->add_option("--waypoints", o.waypoints,
                  "waypoints: X,Y;X,Y;... [m], each faced on the spot then driven to in a "
                  "straight line, from (2.5, 2.5) heading +x");
  cmd->add_option("--length", o.length, "straight: length [m] (default 4)")->check(kPositive);
  cmd->add_option("--radius", o.radius, "circle, figure8: radius [m] (default 1)")
      ->check(kPositive);
  cmd->add_option("--turns", o.turns, "circle: number of turns (default 1)")->check(kPositive);
  cmd->add_option("--speed", o.speed, "cruise speed [m/s] (default 0.3)")->check(kPositive);
  cmd->add_option("--direction", o.direction, "circle: ccw | cw")->capture_default_str();
  cmd->add_option("--wheels", o.wheels,
                  "iwc: steering by the servo controllers; awc: steering preset and held")
      ->capture_default_str();
  cmd->add_option("--duration", o.duration, "standstill: duration [s]")->check(kPositive);
  cmd->add_option("--standstill", o.standstill,
                  "standstill before the motion [s] (default 0; 20 with a gyro)")
      ->check(kNonNegative);
  cmd->add_option("--sensors", o.sensors,
                  "comma-separated: odometry, gyro, tracker, stereo, images")
      ->capture_default_str();
  cmd->add_option("--noise", o.noise, "default | realistic | random | none")->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed")
      ->check(integerIn<unsigned long long>(0, std::numeric_limits<unsigned long long>::max()))
      ->capture_default_str();
  cmd->add_option("--set", o.sets, "override a true parameter, PATH=VALUE (repeatable)");
  cmd->add_option("--config", o.config, "YAML file of true simulator parameters");
  cmd->add_option("--out", o.out, "run directory to write")->required();
  cmd->add_flag("--force", o.force,
                "write into --out even if it holds an earlier run: its run files are removed "
                "first (other files are kept; docs/run-format.md)");
  cmd->callback([&o] { g_status = runSimulate(o); });
}

void addEstimate(CLI::App& app, EstimateCliOptions& o) {
  CLI::App* cmd = app.add_subcommand("estimate", "Estimate the trajectory of a recorded run");
  cmd->add_option("run_dir", o.run_dir, "run directory")->required();
  cmd->add_option("--sensors", o.sensors, "sensors to use (default: every sensor of the run)");
  cmd->add_option("--kinematics", o.kinematics,
                  "lsq | averaging (default: averaging on the 4-module rectangle, else lsq)");
  cmd->add_option("--config", o.config,
                  "estimator YAML (docs/configuration.md); repeatable, merged in order");
  cmd->add_option("--initial-pose", o.initial_pose,
                  "X,Y,PSI [m, m, rad] (default: run.yaml's, else from the first landmark "
                  "sightings, else 0,0,0)");
  cmd->add_option("--tracker-rate", o.tracker_rate,
                  "use at most this many tracker fixes per second")
      ->check(kPositive);
  cmd->add_flag("--no-delay-compensation", o.no_delay_compensation,
                "use tracker fixes as if measured on arrival (as the thesis did)");
  cmd->add_option("--landmarks", o.landmarks,
                  "which filter takes the stereo landmarks: augmented (the thesis's augmented "
                  "EKF, 5.9; the default) or map (the known-map update; the default with a "
                  "tracker)");
  cmd->add_flag("--strict", o.strict, "treat a non-finite reading as an error");
  cmd->add_option("--format", o.format, "csv | tum")->capture_default_str();
  cmd->add_option("--out", o.out, "estimate file to write")->required();
  cmd->callback([&o] { g_status = runEstimate(o); });
}

void addEvaluate(CLI::App& app, EvaluateOptions& o) {
  CLI::App* cmd =
      app.add_subcommand("evaluate", "Score an estimate against the run's ground truth");
  cmd->add_option("run_dir", o.run_dir, "run directory with groundtruth.csv")->required();
  cmd->add_option("estimate", o.estimate,
                  "trajectory: an omniloc estimate, a TUM file or a CSV with header t,x,y,psi")
      ->required();
  cmd->add_option("--format", o.format, "auto (from the file's first line) | omniloc | tum | csv")
      ->check(CLI::IsMember({"auto", "omniloc", "tum", "csv"}))
      ->capture_default_str();
  cmd->add_flag("--json", o.json, "print one JSON object");
  cmd->callback([&o] { g_status = runEvaluate(o); });
}

void addReport(CLI::App& app, ReportOptions& o) {
  CLI::App* cmd = app.add_subcommand("report", "Reproduce the thesis's experiments in simulation");
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();
  cmd->add_flag("--quick", o.quick, "3 runs per case instead of 10");
  CLI::Option* runs = cmd->add_option("--runs", o.runs, "runs per case (--quick: 3)")
                          ->check(integerIn(1, 1000))
                          ->capture_default_str();
  cmd->add_option("--keep-runs", o.keep_runs,
                  "simulated runs written to OUT/runs: first (of each case) | all | none")
      ->check(CLI::IsMember({"first", "all", "none"}))
      ->capture_default_str();
  cmd->add_option("--jobs", o.jobs, "threads for the Monte Carlo runs (results identical for any)")
      ->check(integerIn(1, 64))
      ->capture_default_str();
  cmd->add_flag("--no-figures", o.no_figures,
                "tables only: draw no figure (the page says so); faster, for tests");
  cmd->callback([&o, runs] {
    if (o.quick && runs->count() > 0 && o.runs != 3) {
      std::cerr << "omniloc report: --quick runs 3 per case; --runs " << o.runs << " is ignored\n";
    }
    g_status = runReport(o);
  });
}

void addCalibrate(CLI::App& app, CalibrateOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Estimate a sensor model's parameters from recorded runs (thesis Chapter 3)");
  cmd->add_option("what", o.what,
                  "odometry | gyro-static | gyro-scale | gyro-noise | tracker | tracker-delay | "
                  "camera | twist | landmark-sensor")
      ->required();
  cmd->add_option("inputs", o.inputs, "run directories")->required();
  cmd->add_option("--out", o.out, "estimator YAML to write (estimate --config reads it)")
      ->required();
  cmd->add_option("--report", o.report, "also write the report as Markdown");
  cmd->add_flag("--json", o.json, "print one JSON object instead of the report");
  cmd->add_option("--config", o.config,
                  "estimator YAML with known parameters (gyro-noise: Vdot_g)");
  cmd->add_option("--kinematics", o.kinematics, "odometry: lsq | averaging (default as estimate)");
  cmd->add_option("--model", o.model,
                  "odometry: write the independent (thesis) or the correlated wheel model")
      ->capture_default_str();
  cmd->add_option("--segment", o.segment_s, "gyro-static: segment length [s]")
      ->check(kPositive)
      ->capture_default_str();
  cmd->add_option("--warmup", o.warmup_s, "gyro-static: warm-up to discard [s]")
      ->check(kNonNegative)
      ->capture_default_str();
  cmd->add_option("--survey-rate", o.survey_rate_hz,
                  "tracker: the survey's reading rate [Hz] (measures the noise's correlation time)")
      ->check(kPositive);
  cmd->add_option("--delay-min", o.delay_min_s, "tracker-delay: search from [s]")
      ->check(kNonNegative)
      ->capture_default_str();
  cmd->add_option("--delay-max", o.delay_max_s, "tracker-delay: search to [s]")
      ->check(kPositive)
      ->capture_default_str();
  cmd->add_option("--latency-min", o.latency_min_s, "twist: latency search from [s]")
      ->check(kFinite)
      ->capture_default_str();
  cmd->add_option("--latency-max", o.latency_max_s, "twist: latency search to [s]")
      ->check(kFinite)
      ->capture_default_str();
  cmd->add_option("--window", o.window_s, "twist: window the increments are compared over [s]")
      ->check(kPositive)
      ->capture_default_str();
  cmd->add_flag("--from-images", o.from_images,
                "camera: extract the pattern from its images (pattern_frames.csv), not "
                "camera_pattern.csv");
  cmd->add_option("--pattern", o.pattern,
                  "camera: YAML of the pattern's markers for its images (default: the nine-marker "
                  "row, docs/stereo-camera.md)");
  cmd->callback([&o] { g_status = runCalibrate(o); });
}

void addExport(CLI::App& app, ExportOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "export-tum", "Convert groundtruth.csv or an estimate CSV to a TUM trajectory (for evo)");
  cmd->add_option("input", o.input, "CSV file starting with t,x,y,psi")->required();
  cmd->add_option("--out", o.out, "TUM file to write")->required();
  cmd->callback([&o] { g_status = runExportTum(o); });
}

void addImport(CLI::App& app, ImportOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "import", "Convert a public data set of a robot that logs v and omega to a run directory");
  cmd->add_option("dataset", o.dataset,
                  "mrclam: UTIAS MRCLAM (a MRCLAM_DatasetK directory of .dat files); litw: UTIAS "
                  "Lost in the Woods (the directory of its litw_*.csv files)")
      ->required()
      ->check(CLI::IsMember({"mrclam", "litw"}));
  cmd->add_option("input", o.input, "the data set's directory")->required();
  cmd->add_option("--robot", o.robot, "mrclam: the robot to import, 1 to 5")
      ->check(integerIn(1, 5));
  cmd->add_option("--out", o.out, "run directory to write")->required();
  cmd->footer(
      "Writes run.yaml, twist.csv, landmarks.csv, landmark_obs.csv and groundtruth.csv, and prints "
      "what was dropped (sightings of robots, unknown barcodes, landmarks not in the map, invalid "
      "truth). Times start at the data set's time origin, recorded as import.time_origin_s in "
      "run.yaml. Examples:\n  omniloc import mrclam MRCLAM_Dataset6 --robot 3 --out run3/\n"
      "  omniloc import litw utias-lost-in-the-woods --out litw/");
  cmd->callback([&o] { g_status = runImport(o); });
}

/// An option that looks like one: "-x", "--name", not a negative number.
bool looksLikeOption(const std::string& arg) {
  return arg.size() > 1 && arg[0] == '-' &&
         !(std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.');
}

/// The first of `args` that looks like an option, else the first ("--foo 3" leaves both).
std::string firstUnplaced(const std::vector<std::string>& args) {
  const auto option = std::find_if(args.begin(), args.end(), looksLikeOption);
  return option != args.end() ? *option : args.front();
}

std::string describeUnplaced(const std::string& arg, const std::string& where) {
  return (looksLikeOption(arg) ? "unknown option '" : "unexpected argument '") + arg + "'" + where;
}

/// What CLI11 could not place, named as such: an unknown option of the command given, an
/// unknown command, or a surplus argument. Nullopt when everything was placed.
std::optional<std::string> unplacedArgument(const CLI::App& app) {
  for (const CLI::App* command : app.get_subcommands()) {
    const std::vector<std::string> left = command->remaining();
    if (!left.empty()) {
      return describeUnplaced(firstUnplaced(left), " for 'omniloc " + command->get_name() + "'");
    }
  }
  const std::vector<std::string> left = app.remaining();
  if (left.empty()) {
    return std::nullopt;
  }
  // Without a command, a word is a mistyped command ("simulat --out run/" leaves both).
  const auto word = std::find_if_not(left.begin(), left.end(), looksLikeOption);
  if (word != left.end() && app.get_subcommands().empty()) {
    std::string names;
    for (const CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + command->get_name();
    }
    return "unknown command '" + *word + "' (commands: " + names + ")";
  }
  return describeUnplaced(firstUnplaced(left), "");
}

/// CLI11's message and its hint, the hint naming the command's own --help.
std::string failureMessage(const CLI::App* app, const CLI::Error& e) {
  const std::vector<CLI::App*> commands = app->get_subcommands();
  const std::string help =
      commands.empty() ? "omniloc --help" : "omniloc " + commands.front()->get_name() + " --help";
  return std::string("omniloc: error: ") + e.what() + "\nRun '" + help +
         "' for more information.\n";
}

/// A command line CLI11 refused: what it could not place, its own message and its hint to
/// --help, and the usage status instead of CLI11's 104-109.
int usageError(const CLI::App& app, const CLI::ParseError& e) {
  if (const std::optional<std::string> unplaced = unplacedArgument(app)) {
    std::cerr << "omniloc: error: " << *unplaced << "\n";
  }
  app.exit(e);
  return kUsageErrorStatus;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"omniloc: pose estimation for wheeled mobile platforms"};
  app.set_version_flag("--version", std::string("omniloc ") + OMNILOC_VERSION + " (commit " +
                                        OMNILOC_GIT_COMMIT + ")");
  app.footer(
      "Exit status: 0 success, 1 an input error (a file missing or malformed, a run that "
      "cannot support the command), 2 a usage error (the command line).");
  app.require_subcommand(1);
  app.failure_message(failureMessage);
  SimulateOptions simulate;
  EstimateCliOptions estimate;
  EvaluateOptions evaluate;
  ReportOptions report;
  ExportOptions export_tum;
  CalibrateOptions calibrate;
  ImportOptions import_options;
  addSimulate(app, simulate);
  addEstimate(app, estimate);
  addEvaluate(app, evaluate);
  addReport(app, report);
  addExport(app, export_tum);
  addCalibrate(app, calibrate);
  addImport(app, import_options);
  addExtract(app, g_status);
  report.version = OMNILOC_VERSION;
  report.commit = OMNILOC_GIT_COMMIT;
  for (int k = 0; k < argc; ++k) {  // results.json records how it was made
    report.command_line += (k ? " " : "") + std::string(argv[k]);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return e.get_exit_code() == 0 ? app.exit(e) : usageError(app, e);  // 0: --help, --version
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return 1;
  }
  return g_status;
}
