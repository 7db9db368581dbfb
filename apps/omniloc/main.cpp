// omniloc command-line tool: argument parsing only; the work is in commands.cpp.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "omniloc/commands.hpp"

namespace omniloc::cli {
/// `extract RUN_DIR` (apps/omniloc/extract.cpp); sets `status` when it runs.
void addExtract(CLI::App& app, int& status);
}  // namespace omniloc::cli

namespace {

using namespace omniloc::cli;

int g_status = 0;  // set by the subcommand that ran

void addSimulate(CLI::App& app, SimulateOptions& o) {
  CLI::App* cmd = app.add_subcommand("simulate", "Simulate the platform and write a run directory");
  cmd->add_option("--scenario", o.scenario,
                  "straight | circle | figure8 | waypoints | standstill | grid-survey")
      ->capture_default_str();
  cmd->add_option("--waypoints", o.waypoints,
                  "waypoints: X,Y;X,Y;... [m], each faced on the spot then driven to in a "
                  "straight line, from (2.5, 2.5) heading +x");
  cmd->add_option("--length", o.length, "straight: length [m] (default 4)");
  cmd->add_option("--radius", o.radius, "circle, figure8: radius [m] (default 1)");
  cmd->add_option("--turns", o.turns, "circle: number of turns (default 1)");
  cmd->add_option("--speed", o.speed, "cruise speed [m/s] (default 0.3)");
  cmd->add_option("--direction", o.direction, "circle: ccw | cw")->capture_default_str();
  cmd->add_option("--wheels", o.wheels,
                  "iwc: steering by the servo controllers; awc: steering preset and held")
      ->capture_default_str();
  cmd->add_option("--duration", o.duration, "standstill: duration [s]");
  cmd->add_option("--standstill", o.standstill,
                  "standstill before the motion [s] (default 0; 20 with a gyro)");
  cmd->add_option("--sensors", o.sensors, "comma-separated: odometry, gyro, tracker")
      ->capture_default_str();
  cmd->add_option("--noise", o.noise, "default | random | none")->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed")->capture_default_str();
  cmd->add_option("--set", o.sets, "override a true parameter, PATH=VALUE (repeatable)");
  cmd->add_option("--config", o.config, "YAML file of true simulator parameters");
  cmd->add_option("--out", o.out, "run directory to write")->required();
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
                  "use at most this many tracker fixes per second");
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
  cmd->add_option("estimate", o.estimate, "estimate file (CSV)")->required();
  cmd->add_flag("--json", o.json, "print one JSON object");
  cmd->callback([&o] { g_status = runEvaluate(o); });
}

void addReport(CLI::App& app, ReportOptions& o) {
  CLI::App* cmd = app.add_subcommand("report", "Reproduce the thesis's experiments in simulation");
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();
  cmd->add_flag("--quick", o.quick, "3 runs per case instead of 10");
  cmd->add_option("--runs", o.runs, "runs per case")->capture_default_str();
  cmd->add_option("--keep-runs", o.keep_runs,
                  "simulated runs written to OUT/runs: first (of each case) | all | none")
      ->check(CLI::IsMember({"first", "all", "none"}))
      ->capture_default_str();
  cmd->callback([&o] { g_status = runReport(o); });
}

void addCalibrate(CLI::App& app, CalibrateOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Estimate a sensor model's parameters from recorded runs (thesis Chapter 3)");
  cmd->add_option("what", o.what,
                  "odometry | gyro-static | gyro-scale | gyro-noise | tracker | tracker-delay | "
                  "twist | landmark-sensor")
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
      ->capture_default_str();
  cmd->add_option("--warmup", o.warmup_s, "gyro-static: warm-up to discard [s]")
      ->capture_default_str();
  cmd->add_option("--delay-min", o.delay_min_s, "tracker-delay: search from [s]")
      ->capture_default_str();
  cmd->add_option("--delay-max", o.delay_max_s, "tracker-delay: search to [s]")
      ->capture_default_str();
  cmd->add_option("--latency-min", o.latency_min_s, "twist: latency search from [s]")
      ->capture_default_str();
  cmd->add_option("--latency-max", o.latency_max_s, "twist: latency search to [s]")
      ->capture_default_str();
  cmd->add_option("--window", o.window_s, "twist: window the increments are compared over [s]")
      ->capture_default_str();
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
  cmd->add_option("--robot", o.robot, "mrclam: the robot to import, 1 to 5");
  cmd->add_option("--out", o.out, "run directory to write")->required();
  cmd->footer(
      "Writes run.yaml, twist.csv, landmarks.csv, landmark_obs.csv and groundtruth.csv, and prints "
      "what was dropped (sightings of robots, unknown barcodes, landmarks not in the map, invalid "
      "truth). Times start at the data set's time origin, recorded as import.time_origin_s in "
      "run.yaml. Examples:\n  omniloc import mrclam MRCLAM_Dataset6 --robot 3 --out run3/\n"
      "  omniloc import litw utias-lost-in-the-woods --out litw/");
  cmd->callback([&o] { g_status = runImport(o); });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"omniloc: pose estimation for wheeled mobile platforms"};
  app.require_subcommand(1);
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return 1;
  }
  return g_status;
}
