#include "omniloc/commands.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "omniloc/experiments/run_options.hpp"
#include "omniloc/experiments/table_2_1.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/io/trajectory_files.hpp"
#include "omniloc/json_output.hpp"

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) {
      items.push_back(item);
    }
  }
  return items;
}

int fail(const std::string& message, int status = kInputErrorStatus) {
  std::cerr << "omniloc: error: " << message << "\n";
  return status;
}

void warn(const char* command, const std::string& message) {
  std::cerr << "omniloc " << command << ": warning: " << message << "\n";
}

template <typename Fn>
int guarded(Fn&& fn) {
  try {
    return fn();
  } catch (const UsageError& e) {
    return fail(e.what(), kUsageErrorStatus);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

/// `build()` with the OptionError of a library builder (a value it refuses, named as the CLI
/// spells it) turned into a UsageError; what else it throws is the input's fault.
template <typename Build>
auto usage(Build&& build) {
  try {
    return build();
  } catch (const OptionError& e) {
    throw UsageError(e.what());
  }
}

/// `parse()` of an option's value, with its std::invalid_argument turned into a UsageError
/// that names the option (the library's parsers know the value, not the option).
template <typename Parse>
auto usage(const std::string& option, Parse&& parse) {
  return usage([&] { return parseOption(option, parse); });
}

/// The simulator's options as the library takes them (omniloc::simulatorConfig).
SimulatorChoices simulatorChoices(const SimulateOptions& o) {
  SimulatorChoices choices;
  if (!o.config.empty()) {
    choices.config = io::loadYamlFile(o.config);
    choices.config_source = o.config;
  }
  choices.sets = o.sets;
  choices.sensors = o.sensors;
  choices.wheels = o.wheels;
  choices.noise = o.noise;
  choices.seed = o.seed;
  return choices;
}

/// A finite number, the whole of `text`; else an error naming the option.
double parseNumber(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) {
    throw UsageError(option + ": '" + text + "' is not a number");
  }
  return value;
}

/// "X,Y;X,Y;..." [m] -> points.
std::vector<Eigen::Vector2d> parseWaypoints(const std::string& text) {
  std::vector<Eigen::Vector2d> points;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ';')) {
    const std::vector<std::string> xy = splitList(item);
    if (xy.size() != 2) {
      throw UsageError("--waypoints expects X,Y;X,Y;..., got '" + item + "'");
    }
    points.emplace_back(parseNumber(xy[0], "--waypoints"), parseNumber(xy[1], "--waypoints"));
  }
  if (points.empty()) {
    throw UsageError("--waypoints: no points in '" + text + "'");
  }
  return points;
}

/// The scenario's options as the library takes them (omniloc::scenarioSpec), --waypoints read.
ScenarioChoices scenarioChoices(const SimulateOptions& o) {
  ScenarioChoices choices;
  choices.scenario = o.scenario;
  choices.length_m = o.length;
  choices.radius_m = o.radius;
  choices.turns = o.turns;
  choices.speed_mps = o.speed;
  choices.standstill_s = o.standstill;
  choices.duration_s = o.duration;
  choices.direction = o.direction;
  if (o.waypoints) {
    choices.waypoints = parseWaypoints(*o.waypoints);
  }
  return choices;
}

Pose2 parsePose(const std::string& text) {
  const std::vector<std::string> parts = splitList(text);
  if (parts.size() != 3) {
    throw UsageError("--initial-pose expects X,Y,PSI, got '" + text + "'");
  }
  return {parseNumber(parts[0], "--initial-pose"), parseNumber(parts[1], "--initial-pose"),
          parseNumber(parts[2], "--initial-pose")};
}

}  // namespace

namespace {

/// The files a run directory holds (docs/run-format.md): what simulate and import write, and
/// the estimates and TUM exports that the README's examples put beside them. `simulate
/// --force` removes these (and rendered images) and nothing else.
constexpr std::array<const char*, 17> kRunFiles{
    "run.yaml",         "odometry.csv",         "groundtruth.csv",
    "gyro.csv",         "tracker.csv",          "tracker_calibration.yaml",
    "survey.csv",       "landmarks.csv",        "stereo.csv",
    "stereo_truth.csv", io::kCameraPatternFile, "stereo_frames.csv",
    "twist.csv",        "landmark_obs.csv",     "estimate.csv",
    "estimate.tum",     "groundtruth.tum"};

/// images/left_N.png or images/right_N.png, as the stereo renderer names them.
bool isRenderedImage(const std::string& name) {
  for (const std::string_view prefix : {std::string_view("left_"), std::string_view("right_")}) {
    if (name.size() > prefix.size() + 4 && name.starts_with(prefix) && name.ends_with(".png")) {
      const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - 4);
      return std::all_of(digits.begin(), digits.end(),
                         [](unsigned char c) { return std::isdigit(c) != 0; });
    }
  }
  return false;
}

/// The run files (kRunFiles and rendered images) in `dir`, in a fixed order.
std::vector<fs::path> earlierRunFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) {
    return files;
  }
  for (const char* name : kRunFiles) {
    if (fs::is_regular_file(dir / name)) {
      files.push_back(dir / name);
    }
  }
  if (fs::is_directory(dir / "images")) {
    std::vector<fs::path> images;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir / "images")) {
      if (entry.is_regular_file() && isRenderedImage(entry.path().filename().string())) {
        images.push_back(entry.path());
      }
    }
    std::sort(images.begin(), images.end());
    files.insert(files.end(), images.begin(), images.end());
  }
  return files;
}

/// Removes the earlier run's files, and images/ when that leaves it empty.
void removeRunFiles(const fs::path& dir, const std::vector<fs::path>& files) {
  for (const fs::path& file : files) {
    fs::remove(file);
  }
  std::error_code ec;
  if (fs::is_directory(dir / "images") && fs::is_empty(dir / "images", ec)) {
    fs::remove(dir / "images");
  }
}

std::string listed(const std::vector<std::string>& items) {
  std::string list;
  for (const std::string& item : items) {
    list += (list.empty() ? "" : ", ") + item;
  }
  return list;
}

/// Options that the scenario or the sensors chosen make meaningless, said on stderr.
void warnIneffectiveOptions(const SimulateOptions& o, const SimulatorConfig& config) {
  const std::string& kind = o.scenario;
  if (o.length && kind != "straight") {
    warn("simulate", "--length applies to --scenario straight; ignored");
  }
  if (o.radius && kind != "circle" && kind != "figure8") {
    warn("simulate", "--radius applies to --scenario circle and figure8; ignored");
  }
  if (o.turns && kind != "circle") {
    warn("simulate", "--turns applies to --scenario circle; ignored");
  }
  if (o.speed && (kind == "standstill" || kind == "grid-survey" || kind == "stereo-demo")) {
    warn("simulate", "--speed: --scenario " + kind + " has a motion of its own; ignored");
  }
  for (const std::string& assignment : o.sets) {
    const std::string section = assignment.substr(0, assignment.find('.'));
    // The survey is a tracker's, whatever --sensors says.
    const bool simulated = section == "gyro"      ? config.simulate_gyro
                           : section == "tracker" ? config.simulate_tracker || kind == "grid-survey"
                           : section == "stereo"  ? config.simulate_stereo
                                                  : true;
    if (!simulated) {
      warn("simulate", "--set " + assignment + ": no " + section + " is simulated (--sensors " +
                           o.sensors + "); ignored");
    }
  }
}

void printSimulated(const SimulatedRunFiles& files, const std::string& out) {
  if (files.run.odometry.empty() && !files.survey) {
    std::cerr << "omniloc simulate: gyro standstill, " << files.gyro.size() << " readings, "
              << files.gyro.back().t_s << " s -> " << out << "\n";
    return;
  }
  if (files.run.odometry.empty()) {
    std::cerr << "omniloc simulate: tracker survey, " << files.survey->grid_points.size()
              << " grid points and " << files.survey->check_points.size() << " check points -> "
              << out << "\n";
    return;
  }
  std::cerr << "omniloc simulate: " << files.run.odometry.size() << " odometry samples";
  if (!files.gyro.empty()) {
    std::cerr << ", " << files.gyro.size() << " gyro";
  }
  if (!files.tracker.empty()) {
    std::cerr << ", " << files.tracker.size() << " tracker";
  }
  if (files.stereo) {
    std::cerr << ", " << files.stereo->frames.size() << " stereo frames ("
              << files.stereo->readings.size() << " landmark readings"
              << (files.config.simulate_images ? ", images rendered" : "") << ")";
  }
  std::cerr << ", " << files.run.odometry.back().t_s << " s -> " << out << "\n";
}

}  // namespace

int runSimulate(const SimulateOptions& o) {
  return guarded([&] {
    // A stale file of an earlier run (an estimate.csv) would be read as this run's.
    const std::vector<fs::path> earlier = earlierRunFiles(o.out);
    if (!earlier.empty() && !o.force) {
      const std::string more =
          earlier.size() > 1 ? " and " + std::to_string(earlier.size() - 1) + " more" : "";
      return fail(o.out + ": holds the files of an earlier run (" + earlier.front().string() +
                  more + "); give --force to replace them, or another --out");
    }
    const ScenarioSpec spec = usage([&] { return scenarioSpec(scenarioChoices(o)); });
    const SimulatorConfig config = usage([&] { return simulatorConfig(simulatorChoices(o)); });
    warnIneffectiveOptions(o, config);
    const SimulatedRunFiles files = simulateScenario(spec, config);
    if (!earlier.empty()) {
      removeRunFiles(o.out, earlier);
      std::cerr << "omniloc simulate: --force: removed " << earlier.size()
                << " files of the earlier run in " << o.out << "\n";
    }
    writeRunDirectory(o.out, files);
    printSimulated(files, o.out);
    return 0;
  });
}

namespace {

bool contains(const std::vector<std::string>& list, const char* item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

/// With --strict a non-finite reading of a sensor stream is an error naming line and column.
template <typename Sample, typename Values>
void rejectNonFiniteRows(const std::string& path, const std::vector<Sample>& samples,
                         const std::vector<int>& lines, const std::vector<std::string>& columns,
                         Values values) {
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::vector<double> v = values(samples[k]);
    for (std::size_t c = 0; c < v.size(); ++c) {
      if (!std::isfinite(v[c])) {
        throw io::InputError(path, lines[k], static_cast<int>(c) + 1, columns[c],
                             "non-finite value (--strict)");
      }
    }
  }
}

/// The counts of every sample kind, a line per sensor, on stderr.
void printCounters(const EstimatorCounters& c, KinematicsMethod kinematics,
                   const std::string& out) {
  std::cerr << "omniloc estimate -> " << out << "\n";
  if (c.odometry.accepted + c.odometry.rejected_non_finite + c.odometry.rejected_time +
          c.implausible.wheel_speed + c.implausible.steering_rate >
      0) {
    std::cerr << "  kinematics " << toString(kinematics) << "\n  odometry " << c.odometry.accepted
              << " used, " << c.odometry.rejected_non_finite << " rejected (non-finite), "
              << c.odometry.rejected_time << " rejected (time), " << c.implausible.wheel_speed
              << " rejected (wheel speed), " << c.implausible.steering_rate
              << " rejected (steering rate), " << c.implausible.odometry_jumps
              << " jumps in the readings bridged\n";
  }
  if (c.gyro.accepted + c.gyro.rejected_non_finite + c.gyro.rejected_time + c.gyro.rejected_range >
      0) {
    std::cerr << "  gyro " << c.gyro.accepted << " used, " << c.gyro.rejected_non_finite
              << " rejected (non-finite), " << c.gyro.rejected_time << " rejected (time), "
              << c.gyro.rejected_range << " rejected (range), " << c.gyro.gaps
              << " gaps in the readings; drift "
              << io::formatForReading(radToDeg(c.drift_radps) * 3600.0) << " deg/h "
              << (c.drift_measured ? "(measured over " + io::formatForReading(c.standstill_s) +
                                         " s of standstill"
                                   : std::string("(configured"))
              << ", std " << io::formatForReading(radToDeg(c.drift_std_radps) * 3600.0)
              << " deg/h); " << c.odometry_heading_from_gyro
              << " intervals with the heading from the gyro alone (wheels fighting)\n";
  }
  if (c.tracker_delay_estimated) {
    std::cerr << "  tracker delay " << io::formatForReading(c.tracker_delay_s) << " s, std "
              << io::formatForReading(c.tracker_delay_std_s) << " s (estimated)\n";
  }
  if (c.twist.accepted + c.twist.rejected_non_finite + c.twist.rejected_time +
          c.implausible.twist_speed >
      0) {
    std::cerr << "  twist " << c.twist.accepted << " used, " << c.twist.rejected_non_finite
              << " rejected (non-finite), " << c.twist.rejected_time << " rejected (time), "
              << c.implausible.twist_speed << " rejected (speed)\n";
  }
  if (c.odometry.accepted + c.twist.accepted > 0) {
    const RecoveryCounters& r = c.recovery;
    std::cerr << "  recovery " << r.odometry_gaps << " odometry gaps past max_gap, "
              << r.reinitialised_after_gap << " re-initialisations after a gap, "
              << r.reinitialised_after_divergence << " after a divergence, "
              << r.reinitialisations_completed << " completed\n";
  }
  for (std::size_t k = 0; k < kAbsoluteSensorCount; ++k) {
    const auto sensor = static_cast<AbsoluteSensor>(k);
    const MeasurementCounters& t = c.of(sensor);
    if (t.applied + t.gated + t.outside_calibration + t.unknown_landmark + t.ambiguous + t.entered +
            t.initialisation + t.too_old + t.future + t.skipped_rate + t.rejected_non_finite +
            t.rejected_range + t.implausible + t.duplicate + t.step_full + t.queue_full +
            t.degenerate + t.pending ==
        0) {
      continue;
    }
    std::cerr << "  " << toString(sensor) << " " << t.applied << " used, ";
    if (sensor == AbsoluteSensor::kTracker) {
      std::cerr << t.gated << " gated, " << t.outside_calibration << " outside calibration, "
                << t.implausible << " outside the working area, " << t.duplicate << " duplicate, "
                << t.initialisation << " for a re-initialisation, ";
    } else {
      std::cerr << t.downweighted << " of them downweighted, " << t.gated << " gated, "
                << t.unknown_landmark << " not on the map, " << t.initialisation
                << " for the initial pose, ";
      if (sensor == AbsoluteSensor::kStereo) {
        std::cerr << t.ambiguous << " ambiguous, " << t.entered << " entered the state, ";
      }
    }
    std::cerr << t.too_old << " too old, " << t.future << " future, " << t.skipped_rate
              << " skipped (rate), " << t.rejected_non_finite << " rejected (non-finite), ";
    if (sensor == AbsoluteSensor::kLandmarks) {
      std::cerr << t.rejected_range << " rejected (range <= 0), ";
    }
    if (sensor == AbsoluteSensor::kStereo) {
      std::cerr << t.rejected_range << " rejected (disparity or range), ";
    }
    if (t.step_full + t.queue_full > 0) {
      std::cerr << t.step_full << " dropped (step full), " << t.queue_full
                << " dropped (queue full), ";
    }
    std::cerr << t.degenerate << " degenerate, " << t.pending << " pending at end\n";
  }
}

}  // namespace

namespace {

/// The options of estimate that need no file, parsed before any file is read so that a wrong
/// command line is a usage error whatever the run holds.
struct EstimateArguments {
  EstimateChoices choices;
  io::EstimateFormat format = io::EstimateFormat::kCsv;
};

EstimateArguments parseEstimateArguments(const EstimateCliOptions& o) {
  EstimateArguments a;
  EstimateChoices& c = a.choices;
  if (!o.sensors.empty()) {
    c.sensors = usage("--sensors", [&] { return parseSensorList(o.sensors, "--sensors"); });
  }
  if (!o.kinematics.empty()) {
    c.kinematics = usage("--kinematics", [&] { return parseKinematicsMethod(o.kinematics); });
  }
  if (!o.initial_pose.empty()) {
    c.initial_pose = parsePose(o.initial_pose);
  }
  if (!o.landmarks.empty()) {
    c.landmarks = usage("--landmarks", [&] { return parseStereoLandmarkFilter(o.landmarks); });
  }
  c.tracker_rate_hz = o.tracker_rate;
  c.delay_compensation = !o.no_delay_compensation;
  a.format = usage("--format", [&] { return io::parseEstimateFormat(o.format); });
  return a;
}

/// The --config files merged in order (later keys win): e.g. one per calibration.
io::EstimatorConfig estimatorConfig(const std::vector<std::string>& files) {
  if (files.empty()) {
    return {};
  }
  if (files.size() == 1) {
    // As loaded, so that errors name the key's line (a merge copies the nodes, without lines).
    return io::estimatorConfigFromYaml(io::loadYamlFile(files.front()), files.front());
  }
  YAML::Node merged(YAML::NodeType::Map);
  std::string source;
  for (const std::string& file : files) {
    const YAML::Node tree = io::loadYamlFile(file);
    if (!tree.IsNull()) {
      io::mergeYaml(merged, tree);
    }
    source += (source.empty() ? "" : " + ") + file;
  }
  return io::estimatorConfigFromYaml(merged, source);
}

/// Options that the sensors used make meaningless, said on stderr. --landmarks without stereo
/// stays an error (fusionOptions): it asks for a filter that the estimate would not run.
void warnIneffectiveOptions(const EstimateCliOptions& o, const std::vector<std::string>& sensors,
                            bool twist_run) {
  const std::string used = " (the sensors used: " + listed(sensors) + "); ignored";
  if (o.tracker_rate && !contains(sensors, "tracker")) {
    warn("estimate", "--tracker-rate: no tracker" + used);
  }
  if (o.no_delay_compensation && !contains(sensors, "tracker")) {
    warn("estimate", "--no-delay-compensation applies to the tracker's fixes: no tracker" + used);
  }
  if (!o.kinematics.empty() && twist_run) {
    warn("estimate", "--kinematics: a twist run has no wheel modules to solve; ignored");
  }
}

/// The increments' file: odometry.csv, or twist.csv for a twist run.
std::string incrementsPath(const std::string& run_dir, const io::RunInfo& run) {
  return (fs::path(run_dir) / (run.odometry == "twist" ? "twist.csv" : "odometry.csv")).string();
}

/// The run's high-rate files, streamed by the replay (only those of the sensors used).
RunFiles runFiles(const EstimateCliOptions& o, const io::RunInfo& run,
                  const EstimateOptions& options) {
  const fs::path dir(o.run_dir);
  RunFiles files;
  (run.odometry == "twist" ? files.twist : files.odometry) = incrementsPath(o.run_dir, run);
  if (options.fusion.use_gyro) {
    files.gyro = (dir / "gyro.csv").string();
  }
  if (options.fusion.use_tracker) {
    files.tracker = (dir / "tracker.csv").string();
  }
  files.reading.reject_non_finite = o.strict;
  return files;
}

/// The low-rate readings (landmarks, stereo), read whole, and their maps into `options`.
RunSamples readLandmarkSamples(const EstimateCliOptions& o, EstimateOptions& options) {
  const fs::path dir(o.run_dir);
  RunSamples samples;
  std::vector<int> lines;
  if (options.fusion.landmarks.use) {
    options.fusion.landmarks.map =
        LandmarkMap(io::readLandmarkMap((dir / "landmarks.csv").string()));
    const std::string path = (dir / "landmark_obs.csv").string();
    samples.landmarks = io::readLandmarkObservations(path, &lines);
    if (o.strict) {
      rejectNonFiniteRows(path, samples.landmarks, lines, {"t", "id", "range", "bearing"},
                          [](const LandmarkObservation& l) {
                            return std::vector{l.t_s, 0.0, l.range_m, l.bearing_rad};
                          });
    }
  }
  StereoSettings& stereo = options.fusion.stereo;
  if (stereo.use) {
    stereo.map = LandmarkMap(io::readLandmarkMap((dir / "landmarks.csv").string()));
    const std::string path = (dir / "stereo.csv").string();
    samples.stereo = io::readStereoReadings(path, &lines);
    if (o.strict) {
      rejectNonFiniteRows(
          path, samples.stereo, lines,
          {"t", "frame", "landmark_id", "u_left", "v_left", "u_right", "v_right"},
          [](const StereoReading& r) {
            return std::vector{
                r.t_s,           0.0, 0.0, r.pixels.u_left, r.pixels.v_left, r.pixels.u_right,
                r.pixels.v_right};
          });
    }
  }
  return samples;
}

/// Why an estimate from landmarks has no row: its initial pose was never found.
std::string failNoRowsReason(const EstimateCliOptions& o, const EstimateOptions& options) {
  const StereoSettings& stereo = options.fusion.stereo;
  if (stereo.use) {
    return o.run_dir + ": the initial pose was never found: no stereo frame saw " +
           std::to_string(stereo.init_min_landmarks) +
           " identified landmarks of the map (give --initial-pose X,Y,PSI)";
  }
  return o.run_dir + ": the initial pose was never found: no " +
         std::to_string(options.fusion.landmarks.init_min_landmarks) +
         " landmarks on the map seen within " +
         io::formatForReading(options.fusion.landmarks.init_window_s) +
         " s that agree (give --initial-pose X,Y,PSI)";
}

}  // namespace

EstimateSetup prepareEstimate(const EstimateCliOptions& o) {
  const EstimateArguments arguments = parseEstimateArguments(o);
  const io::RunInfo run = io::readRunInfo(o.run_dir);
  const std::vector<std::string> sensors =
      usage([&] { return estimateSensors(run, arguments.choices); });
  warnIneffectiveOptions(o, sensors, run.odometry == "twist");
  const io::EstimatorConfig config = estimatorConfig(o.config);
  EstimateSetup setup;
  setup.platform = config.platform.value_or(run.platform);
  setup.options = usage([&] { return estimateOptions(run, config, sensors, arguments.choices); });
  setup.format = arguments.format;
  setup.files = runFiles(o, run, setup.options);
  const RunSamples landmarks = readLandmarkSamples(o, setup.options);
  setup.landmarks = landmarks.landmarks;
  setup.stereo = landmarks.stereo;
  if (setup.options.fusion.use_tracker) {
    setup.calibration = loadTrackerCalibration(o.run_dir, config);
  }
  if (setup.options.initial_pose_from_landmarks) {
    setup.no_rows_reason = failNoRowsReason(o, setup.options);
  } else {
    setup.no_rows_reason = incrementsPath(o.run_dir, run) + ": no usable odometry sample";
  }
  return setup;
}

int runEstimate(const EstimateCliOptions& o) {
  return guarded([&] {
    EstimateSetup setup = prepareEstimate(o);
    // Streamed: the rows go to the file as the replay produces them, and the file replaces
    // --out only once the whole run went through.
    io::EstimateWriter out(o.out, setup.format);
    const StreamedEstimate result =
        estimateRunFiles(setup.platform, setup.files, setup.landmarks, setup.stereo,
                         std::move(setup.calibration), setup.options, out);
    if (result.rows == 0) {
      return fail(setup.no_rows_reason);
    }
    out.commit();
    printCounters(result.counters, result.kinematics, o.out);
    return 0;
  });
}

namespace {

/// The rows evaluateTrajectory did not score (rows_unmatched), by why.
struct UnscoredRows {
  int before = 0;   ///< before the truth's first sample
  int after = 0;    ///< after its last
  int in_gaps = 0;  ///< within an interval of it longer than typicalTruthGap
};

UnscoredRows unscoredRows(const std::vector<TimedPose>& truth, const io::Trajectory& estimate,
                          const TrajectoryEvaluation& e) {
  UnscoredRows u;
  for (const EstimateRow& row : estimate.rows) {
    u.before += row.t_s < truth.front().t_s ? 1 : 0;
    u.after += row.t_s > truth.back().t_s ? 1 : 0;
  }
  u.in_gaps = e.rows_unmatched - u.before - u.after;
  return u;
}

std::string timeSpan(double first_s, double last_s) {
  return "t " + io::formatForReading(first_s) + " to " + io::formatForReading(last_s) + " s";
}

/// evaluateTrajectory, with a refusal that says where both trajectories lie in time.
TrajectoryEvaluation scoreTrajectory(const std::vector<TimedPose>& truth,
                                     const io::Trajectory& estimate, const std::string& path) {
  try {
    return evaluateTrajectory(truth, estimate.rows);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(
        path + ": no row lies within the ground truth's time span outside its gaps (truth " +
        timeSpan(truth.front().t_s, truth.back().t_s) + ", " + path + " " +
        timeSpan(estimate.rows.front().t_s, estimate.rows.back().t_s) + ")");
  }
}

/// Why there is no NEES (empty when there is one).
std::string neesNote(const io::Trajectory& estimate, const TrajectoryEvaluation& e) {
  if (!estimate.has_covariance) {
    return std::string("a ") + io::toString(estimate.format) +
           " trajectory has no covariance: NEES not computed";
  }
  if (e.nees_rows == 0) {
    return "no scored row has a positive definite covariance: NEES not computed";
  }
  return {};
}

/// What was read and what was left out, on stderr: nothing is dropped silently.
void printUnscored(const std::string& path, const std::vector<TimedPose>& truth,
                   const io::Trajectory& estimate, const TrajectoryEvaluation& e) {
  if (!estimate.ignored_columns.empty()) {
    std::cerr << "omniloc evaluate: " << path << ": columns " << listed(estimate.ignored_columns)
              << " ignored (a csv trajectory is scored on t,x,y,psi)\n";
  }
  if (e.rows_unmatched == 0) {
    return;
  }
  const UnscoredRows u = unscoredRows(truth, estimate, e);
  std::cerr << "omniloc evaluate: " << e.rows_unmatched << " of " << estimate.rows.size()
            << " rows of " << path << " not scored (truth "
            << timeSpan(truth.front().t_s, truth.back().t_s) << "): " << u.before
            << " before its start, " << u.after << " after its end, " << u.in_gaps
            << " within its gaps (intervals over " << io::formatForReading(typicalTruthGap(truth))
            << " s)\n";
}

void printEvaluationJson(const std::vector<TimedPose>& truth, const io::Trajectory& estimate,
                         const TrajectoryEvaluation& e) {
  const std::string note = neesNote(estimate, e);
  const UnscoredRows u = unscoredRows(truth, estimate, e);
  Json json = {{"e_long", jsonNumber(e.end_error.longitudinal_m)},
               {"e_lat", jsonNumber(e.end_error.lateral_m)},
               {"e_psi", jsonNumber(e.end_error.heading_rad)},
               {"rmse_position", jsonNumber(e.rmse_position_m)},
               {"rmse_heading", jsonNumber(e.rmse_heading_rad)},
               {"nees_mean", note.empty() ? jsonNumber(e.nees_mean) : Json(nullptr)},
               {"nees_final", e.nees_final >= 0.0 ? jsonNumber(e.nees_final) : Json(nullptr)},
               {"rows_matched", e.rows_matched},
               {"rows_unmatched", e.rows_unmatched},
               {"rows_before_truth", u.before},
               {"rows_after_truth", u.after},
               {"rows_in_truth_gaps", u.in_gaps},
               {"nees_rows", e.nees_rows},
               {"format", io::toString(estimate.format)}};
  if (!note.empty()) {
    json["note"] = note;
  }
  std::cout << jsonLine(json) << "\n";
}

void printEvaluationText(const io::Trajectory& estimate, const TrajectoryEvaluation& e) {
  std::printf("end pose error (true - estimate, platform frame):\n");
  std::printf("  e_long %+.4f m   e_lat %+.4f m   e_psi %+.3f deg\n", e.end_error.longitudinal_m,
              e.end_error.lateral_m, radToDeg(e.end_error.heading_rad));
  std::printf("RMSE position %.4f m, heading %.3f deg", e.rmse_position_m,
              radToDeg(e.rmse_heading_rad));
  const std::string note = neesNote(estimate, e);
  if (note.empty()) {
    std::printf("; mean NEES %.3f (3 dof, %d rows)\n", e.nees_mean, e.nees_rows);
  } else {
    std::printf("; %s\n", note.c_str());
  }
}

}  // namespace

int runEvaluate(const EvaluateOptions& o) {
  return guarded([&] {
    const io::TrajectoryFormat format =
        usage("--format", [&] { return io::parseTrajectoryFormat(o.format); });
    const std::string truth_path = (fs::path(o.run_dir) / "groundtruth.csv").string();
    const std::vector<TimedPose> truth = io::readGroundtruth(truth_path);
    if (truth.empty()) {
      return fail(truth_path + ": no rows: nothing to score against");
    }
    const io::Trajectory estimate = io::readTrajectory(o.estimate, format);
    const TrajectoryEvaluation e = scoreTrajectory(truth, estimate, o.estimate);
    printUnscored(o.estimate, truth, estimate, e);
    if (o.json) {
      printEvaluationJson(truth, estimate, e);
    } else {
      printEvaluationText(estimate, e);
    }
    return 0;
  });
}

int runExportTum(const ExportOptions& o) {
  return guarded([&] {
    const io::CsvTable table = io::readCsv(o.input);
    io::CsvTable leading_columns;  // the pose columns; covariance columns may follow
    leading_columns.path = table.path;
    leading_columns.header_line = table.header_line;
    leading_columns.header.assign(
        table.header.begin(), table.header.begin() + std::min<std::size_t>(4, table.header.size()));
    io::requireHeader(leading_columns, {"t", "x", "y", "psi"});
    std::vector<TimedPose> poses;
    for (const std::vector<double>& row : table.rows) {
      poses.push_back({row[0], Pose2(row[1], row[2], row[3])});
    }
    io::writeTumTrajectory(o.out, poses);
    return 0;
  });
}

}  // namespace omniloc::cli
