#include "omniloc/experiments/run_options.hpp"

#include <algorithm>
#include <filesystem>

#include "omniloc/calibration/tracker_survey_calibration.hpp"

namespace omniloc {

namespace {

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string listed(const std::vector<std::string>& items) {
  std::string list;
  for (const std::string& item : items) {
    list += (list.empty() ? "" : ", ") + item;
  }
  return list;
}

}  // namespace

std::string OptionSpelling::name(const std::string& option) const {
  return "--" + option;
}

std::string OptionSpelling::withValue(const std::string& option, const std::string& value) const {
  return name(option) + " " + value;
}

std::string OptionSpelling::missingSensor(const std::string& sensor,
                                          const std::vector<std::string>& available) const {
  return "the run has no '" + sensor + "' (it has: " + listed(available) + ")";
}

ScenarioSpec scenarioSpec(const ScenarioChoices& c, const OptionSpelling& spelling) {
  ScenarioSpec spec;
  spec.kind = c.scenario;
  if (c.direction != "ccw" && c.direction != "cw") {
    throw OptionError(spelling.name("direction") + " must be ccw or cw, not '" + c.direction + "'");
  }
  spec.ccw = c.direction == "ccw";
  spec.length_m = c.length_m.value_or(spec.length_m);
  spec.radius_m = c.radius_m.value_or(spec.radius_m);
  spec.turns = c.turns.value_or(spec.turns);
  spec.speed_mps = c.speed_mps.value_or(spec.speed_mps);
  spec.standstill_s = c.standstill_s.value_or(spec.standstill_s);
  if (c.duration_s) {
    if (c.scenario != "standstill") {
      throw OptionError(spelling.name("duration") + " applies to " +
                        spelling.withValue("scenario", "standstill"));
    }
    spec.standstill_s = *c.duration_s;
  }
  if ((c.scenario == "waypoints") != c.waypoints.has_value()) {
    throw OptionError(spelling.withValue("scenario", "waypoints") + " and " +
                      spelling.name("waypoints") + " go together");
  }
  if (c.waypoints) {
    if (c.waypoints->empty()) {
      throw OptionError(spelling.name("waypoints") + ": no points");
    }
    spec.waypoints = *c.waypoints;
  }
  // The plan depends on these choices alone, so whatever it refuses is the user's to correct,
  // before anything is simulated. The survey is planned by the simulator itself.
  if (spec.kind != "grid-survey") {
    parseOption(spelling.name("scenario"), [&] { return scenarioPlan(spec); });
  }
  return spec;
}

SimulatorConfig simulatorConfig(const SimulatorChoices& c, const OptionSpelling& spelling) {
  // A copy when there are overrides: they are written into the tree, and the caller's is its
  // own. Without, the tree as loaded, whose nodes know their lines (a copy's do not).
  YAML::Node tree = c.sets.empty() ? c.config : YAML::Clone(c.config);
  std::string source = c.config_source.empty() ? "simulator defaults" : c.config_source;
  for (const std::string& assignment : c.sets) {
    io::applySet(tree, assignment);
    const std::string set = spelling.name("set");
    source = c.config_source.empty() ? set : c.config_source + " with " + set;
  }
  const NoiseLevel noise =
      parseOption(spelling.name("noise"), [&] { return parseNoiseLevel(c.noise); });
  // The realistic truth's terms are a base that the config file and --set may change.
  SimulatorConfig config = io::simulatorConfigFromYaml(
      tree, source, noise == NoiseLevel::kRealistic ? realisticTruth({}) : SimulatorConfig{});
  const std::string option = spelling.name("sensors");
  const std::vector<std::string> sensors =
      parseOption(option, [&] { return parseSensorList(c.sensors, option.c_str()); });
  const auto has = [&](const char* s) { return contains(sensors, s); };
  if (has("twist") || has("landmarks")) {
    throw OptionError(option +
                      ": the simulator has the thesis's sensors only (odometry, gyro, tracker, "
                      "stereo, images)");
  }
  config.simulate_odometry = has("odometry");
  config.simulate_gyro = has("gyro");
  config.simulate_tracker = has("tracker");
  config.simulate_stereo = has("stereo") || has("images");
  config.simulate_images = has("images");
  config.wheels = parseOption(spelling.name("wheels"), [&] { return parseWheelMode(c.wheels); });
  config.noise = noise;
  config.seed = c.seed;
  return config;
}

std::vector<std::string> estimateSensors(const io::RunInfo& run, const EstimateChoices& c,
                                         const OptionSpelling& spelling) {
  const std::vector<std::string> sensors = c.sensors.value_or(run.sensors);
  for (const std::string& s : sensors) {
    if (!contains(run.sensors, s)) {
      throw std::invalid_argument(spelling.name("sensors") + ": " +
                                  spelling.missingSensor(s, run.sensors));
    }
  }
  const std::string increments = run.odometry == "twist" ? "twist" : "odometry";
  if (!contains(sensors, increments)) {
    const std::string what =
        spelling.name("sensors") + ": " + increments + " is required (it drives the filter)";
    // Chosen by the user it is the user's to correct; from run.yaml, the run's.
    if (c.sensors) {
      throw OptionError(what);
    }
    throw std::invalid_argument(what);
  }
  return sensors;
}

namespace {

/// Which sensors the fusion takes and how, from the run, the config and the user's choices.
void fusionOptions(const io::RunInfo& run, const io::EstimatorConfig& config,
                   const std::vector<std::string>& sensors, const EstimateChoices& c,
                   const OptionSpelling& spelling, bool pose_given, EstimateOptions& options) {
  options.fusion = config.fusion;
  options.fusion.use_gyro = contains(sensors, "gyro");
  options.fusion.use_tracker = contains(sensors, "tracker");
  options.fusion.landmarks.use = contains(sensors, "landmarks");
  StereoSettings& stereo = options.fusion.stereo;
  stereo.use = contains(sensors, "stereo");
  const bool filter_configured =
      config.stereo_section.IsMap() && static_cast<bool>(config.stereo_section["landmarks"]);
  if (stereo.use && !filter_configured && !c.landmarks &&
      (options.fusion.use_tracker || options.fusion.landmarks.use)) {
    stereo.filter = StereoLandmarkFilter::kMap;  // the augmented filter takes no other sensor
  }
  if (c.landmarks) {
    if (!stereo.use) {
      throw OptionError(spelling.withValue("landmarks", toString(*c.landmarks)) +
                        " chooses the filter of the stereo landmarks, and the sensors used have "
                        "no stereo camera");
    }
    stereo.filter = *c.landmarks;
  }
  options.initial_pose_from_landmarks =
      (options.fusion.landmarks.use || (stereo.use && stereo.initialise_from_landmarks)) &&
      !pose_given;
  if (stereo.use) {
    stereo.camera = run.stereo_camera.value_or(StereoCamera{});
    io::applyStereoSection(config, stereo.camera);
  }
  if (options.fusion.landmarks.use) {
    RangeBearingSensor& sensor = options.fusion.landmarks.sensor;
    sensor = run.landmark_sensor.value_or(RangeBearingSensor{});
    io::applyLandmarkSensorSection(config, sensor);
  }
  if (c.tracker_rate_hz) {
    if (!(*c.tracker_rate_hz > 0.0)) {
      throw OptionError(spelling.name("tracker-rate") + " must be > 0 [Hz]");
    }
    options.fusion.tracker_min_interval_s = 1.0 / *c.tracker_rate_hz;
  }
  if (!c.delay_compensation) {
    options.fusion.delay_compensation = false;
  }
}

}  // namespace

EstimateOptions estimateOptions(const io::RunInfo& run, const io::EstimatorConfig& config,
                                const std::vector<std::string>& sensors, const EstimateChoices& c,
                                const OptionSpelling& spelling) {
  EstimateOptions options;
  options.kinematics = config.kinematics;
  if (c.kinematics) {
    options.kinematics = *c.kinematics;
  }
  options.odometry = config.odometry;
  options.initial_pose = c.initial_pose.value_or(config.initial_pose.value_or(run.initial_pose));
  // Without a pose from the user, the config or run.yaml, landmarks give it.
  const bool pose_given =
      c.initial_pose.has_value() || config.initial_pose || run.initial_pose_known;
  options.initial_covariance = config.initial_covariance;
  fusionOptions(run, config, sensors, c, spelling, pose_given, options);
  if (run.odometry == "twist") {
    // run.yaml's figures (the recording's), then the config's keys over them.
    TwistParameters twist = run.twist.value_or(TwistParameters{});
    io::applyTwistSection(config, twist);
    options.twist = twist;
  }
  return options;
}

std::optional<TrackerCalibration> trackerCalibration(
    const io::EstimatorConfig& config,
    const std::function<std::optional<io::TrackerCalibrationFile>()>& run_table) {
  const std::optional<io::TrackerCalibrationFile> file =
      config.tracker_calibration ? config.tracker_calibration : run_table();
  if (!file) {
    return std::nullopt;
  }
  // A configured std replaces the table's own (and, measured nowhere, is the same everywhere).
  const TableResidual residual =
      config.tracker_systematic_std_m
          ? TableResidual{*config.tracker_systematic_std_m, ResidualShape::kUniform}
          : defaultTableResidual(file->residual_std_m);
  const ResidualShape shape = config.tracker_residual_shape.value_or(residual.shape);
  return TrackerCalibration(
      file->grid, residual.std_m,
      {shape, file->interpolation, file->placement_std_m, file->noise_correlation_time_s});
}

std::optional<TrackerCalibration> loadTrackerCalibration(const std::string& run_dir,
                                                         const io::EstimatorConfig& config) {
  return trackerCalibration(config, [&]() -> std::optional<io::TrackerCalibrationFile> {
    const std::filesystem::path path = std::filesystem::path(run_dir) / "tracker_calibration.yaml";
    if (!std::filesystem::exists(path)) {
      return std::nullopt;
    }
    return io::readTrackerCalibration(path.string());
  });
}

}  // namespace omniloc
