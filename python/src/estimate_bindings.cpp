// omniloc.estimate (a whole run from arrays, through estimateRun) and omniloc.Estimator (sample
// by sample). Both build their settings with the functions `omniloc estimate` builds its own
// with from a run and its --config files (omniloc/experiments/run_options.hpp), so the same
// inputs give the same numbers as the CLI.

#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "bindings.hpp"
#include "convert.hpp"
#include "omniloc/experiments/run_options.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/io/yaml_config.hpp"

namespace omniloc::python {

namespace {

/// What the settings are built from: a run's description (platform, initial pose, its
/// sections) and what `omniloc estimate` takes as options.
struct SetupArgs {
  std::vector<std::string> available;  ///< the sensors the inputs have
  py::object sensors = py::none();     ///< asked for; None: every available one
  bool twist = false;                  ///< the increments come from a twist, not wheels
  py::object platform = py::none();    ///< run.yaml's platform: None (thesis), preset or dict
  py::object config = py::none();
  py::object run_initial_pose = py::none();  ///< run.yaml's; None: not known
  py::object initial_pose = py::none();      ///< --initial-pose
  py::object kinematics = py::none();
  py::object tracker_calibration = py::none();  ///< the run's table: dict or path
  py::object tracker_rate = py::none();
  bool delay_compensation = true;
  py::object landmark_filter = py::none();  ///< --landmarks
  py::object twist_parameters = py::none();
  py::object landmark_sensor = py::none();
  py::object stereo_camera = py::none();
  std::optional<std::vector<Landmark>> map;
};

struct Setup {
  Platform platform;
  EstimateOptions options;
  std::optional<TrackerCalibration> calibration;
  std::vector<std::string> sensors;
  KinematicsMethod kinematics = KinematicsMethod::kLeastSquares;
};

Platform platformArgument(const py::handle& value) {
  if (value.is_none()) {
    return thesisPlatform();
  }
  YAML::Node node;
  if (py::isinstance<py::str>(value)) {
    node["preset"] = value.cast<std::string>();
  } else {
    node = toYaml(value, "platform");
  }
  return io::platformFromYaml(node, "platform argument");
}

/// The run's tracker table: None, a dict (as read_run gives it) or a tracker_calibration.yaml
/// path.
std::optional<io::TrackerCalibrationFile> trackerTable(const py::handle& table) {
  if (table.is_none()) {
    return std::nullopt;
  }
  if (py::isinstance<py::str>(table) || py::hasattr(table, "__fspath__")) {
    return io::readTrackerCalibration(pathString(table, "tracker_calibration"));
  }
  return io::trackerCalibrationFromYaml(toYaml(table, "tracker_calibration"),
                                        "tracker_calibration argument");
}

/// What the arguments say of the run, as run.yaml says it of a run directory: the sensors the
/// inputs have, the platform, the initial pose (its sections: readSections).
io::RunInfo runInfo(const SetupArgs& a) {
  io::RunInfo run;
  run.sensors = a.available;
  run.odometry = a.twist ? "twist" : "wheels";
  run.platform = platformArgument(a.platform);
  run.initial_pose_known = !a.run_initial_pose.is_none();
  if (run.initial_pose_known) {
    run.initial_pose = poseArgument(a.run_initial_pose, "run initial_pose");
  }
  return run;
}

/// run.yaml's sections of the sensors used, from their dicts (read over the defaults, as
/// io::readRunInfo reads them), so that a section of a sensor not used is not read.
void readSections(const SetupArgs& a, const std::vector<std::string>& sensors, io::RunInfo& run) {
  if (a.twist && !a.twist_parameters.is_none()) {
    TwistParameters& twist = run.twist.emplace();
    io::twistParametersFromYaml(toYaml(a.twist_parameters, "twist_parameters"),
                                "twist_parameters argument", twist);
  }
  if (contains(sensors, "landmarks") && !a.landmark_sensor.is_none()) {
    RangeBearingSensor& sensor = run.landmark_sensor.emplace();
    io::rangeBearingSensorFromYaml(toYaml(a.landmark_sensor, "landmark_sensor"),
                                   "landmark_sensor argument", sensor);
  }
  if (contains(sensors, "stereo") && !a.stereo_camera.is_none()) {
    StereoCamera& camera = run.stereo_camera.emplace();
    io::stereoCameraFromYaml(toYaml(a.stereo_camera, "stereo_camera"), "stereo_camera argument",
                             camera);
  }
}

/// The arguments that are the user's choices (the CLI's options), parsed as the CLI parses them.
EstimateChoices estimateChoices(const SetupArgs& a, const OptionSpelling& spelling) {
  EstimateChoices c;
  if (const std::optional<std::string> asked = sensorList(a.sensors, "sensors")) {
    c.sensors = parseSensorList(*asked, "sensors");  // the CLI's names and message
  }
  if (!a.kinematics.is_none()) {
    const std::string text = stringArgument(a.kinematics, "kinematics");
    c.kinematics =
        parseOption(spelling.name("kinematics"), [&] { return parseKinematicsMethod(text); });
  }
  if (!a.initial_pose.is_none()) {
    c.initial_pose = poseArgument(a.initial_pose, "initial_pose");
  }
  if (!a.landmark_filter.is_none()) {
    const std::string text = stringArgument(a.landmark_filter, "landmark_filter");
    c.landmarks =
        parseOption(spelling.name("landmarks"), [&] { return parseStereoLandmarkFilter(text); });
  }
  if (!a.tracker_rate.is_none()) {
    c.tracker_rate_hz = numberArgument(a.tracker_rate, "tracker_rate");
  }
  c.delay_compensation = a.delay_compensation;
  return c;
}

/// runEstimate's settings, from arguments instead of a run directory and command line.
Setup buildSetup(const SetupArgs& a) {
  const KeywordSpelling keywords;
  const EstimateChoices choices = estimateChoices(a, keywords);
  io::RunInfo run = runInfo(a);
  Setup s;
  s.sensors = estimateSensors(run, choices, keywords);
  readSections(a, s.sensors, run);
  io::EstimatorConfig config;
  if (!a.config.is_none()) {
    std::string source;
    const YAML::Node tree = configTree(a.config, source);
    config = io::estimatorConfigFromYaml(tree, source);
  }
  s.platform = config.platform.value_or(run.platform);
  s.options = estimateOptions(run, config, s.sensors, choices, keywords);
  FusionSettings& fusion = s.options.fusion;
  if (fusion.landmarks.use || fusion.stereo.use) {
    if (!a.map) {
      throw py::value_error(std::string("landmarks: the map (an (N, 3) array of id, x, y) is "
                                        "needed with the ") +
                            (fusion.stereo.use ? "stereo" : "landmarks") + " sensor");
    }
    const LandmarkMap map(*a.map);
    if (fusion.landmarks.use) {
      fusion.landmarks.map = map;
    }
    if (fusion.stereo.use) {
      fusion.stereo.map = map;
    }
  }
  if (fusion.use_tracker) {
    s.calibration = trackerCalibration(config, [&] { return trackerTable(a.tracker_calibration); });
  }
  s.kinematics = s.options.kinematics.value_or(defaultKinematics(s.platform));
  return s;
}

const std::vector<std::string> kGyroColumns{"t", "rate"};
const std::vector<std::string> kTrackerColumns{"t", "x", "y"};
const std::vector<std::string> kTwistColumns{"t", "vx", "vy", "omega"};
const std::vector<std::string> kLandmarkObsColumns{"t", "id", "range", "bearing"};
const std::vector<std::string> kMapColumns{"id", "x", "y"};
const std::vector<std::string> kStereoColumns{"t",      "frame",   "landmark_id", "u_left",
                                              "v_left", "u_right", "v_right"};

std::vector<std::string> odometryColumns(int modules) {
  std::vector<std::string> columns{"t"};
  for (int i = 1; i <= modules; ++i) {
    columns.push_back("drive_" + std::to_string(i));
    columns.push_back("steer_" + std::to_string(i));
  }
  return columns;
}

std::vector<OdometrySample> odometrySamples(const py::handle& value, int modules, bool strict) {
  const std::vector<std::string> columns = odometryColumns(modules);
  const DoubleArray a =
      table(value, "odometry (the platform has " + std::to_string(modules) + " modules)", columns);
  requireIncreasingTime(a, "odometry", "t", false);
  if (strict) {
    rejectNonFinite(a, "odometry", columns);
  }
  const auto r = a.unchecked<2>();
  std::vector<OdometrySample> samples(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    OdometrySample& s = samples[static_cast<std::size_t>(i)];
    s.t_s = r(i, 0);
    s.module_count = modules;
    for (int m = 0; m < modules; ++m) {
      s.drive_rad[m] = r(i, 1 + 2 * m);
      s.steer_rad[m] = r(i, 2 + 2 * m);
    }
  }
  return samples;
}

std::vector<GyroSample> gyroSamples(const py::handle& value, bool strict) {
  const DoubleArray a = table(value, "gyro", kGyroColumns);
  if (strict) {
    rejectNonFinite(a, "gyro", kGyroColumns);
  }
  const auto r = a.unchecked<2>();
  std::vector<GyroSample> samples;
  samples.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    samples.push_back({r(i, 0), r(i, 1)});
  }
  return samples;
}

std::vector<TrackerSample> trackerSamples(const py::handle& value, bool strict) {
  const DoubleArray a = table(value, "tracker", kTrackerColumns);
  if (strict) {
    rejectNonFinite(a, "tracker", kTrackerColumns);
  }
  const auto r = a.unchecked<2>();
  std::vector<TrackerSample> samples;
  samples.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    samples.push_back({r(i, 0), Eigen::Vector2d(r(i, 1), r(i, 2))});
  }
  return samples;
}

std::vector<TwistSample> twistSamples(const py::handle& value, bool strict) {
  const DoubleArray a = table(value, "twist", kTwistColumns);
  requireIncreasingTime(a, "twist", "t", false);
  if (strict) {
    rejectNonFinite(a, "twist", kTwistColumns);
  }
  const auto r = a.unchecked<2>();
  std::vector<TwistSample> samples;
  samples.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    samples.push_back({r(i, 0), r(i, 1), r(i, 2), r(i, 3)});
  }
  return samples;
}

std::vector<LandmarkObservation> landmarkSamples(const py::handle& value, bool strict) {
  const DoubleArray a = table(value, "landmark_obs", kLandmarkObsColumns);
  requireIncreasingTime(a, "landmark_obs", "t", true);
  if (strict) {
    rejectNonFinite(a, "landmark_obs", kLandmarkObsColumns, {true, false, true, true});
  }
  const auto r = a.unchecked<2>();
  std::vector<LandmarkObservation> samples;
  samples.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    samples.push_back({r(i, 0), integerField(r(i, 1), "landmark_obs", i, "id"), r(i, 2), r(i, 3)});
  }
  return samples;
}

std::vector<Landmark> landmarkMap(const py::handle& value) {
  const DoubleArray a = table(value, "landmarks", kMapColumns);
  rejectNonFinite(a, "landmarks", kMapColumns);  // the map reader's rule: every value finite
  const auto r = a.unchecked<2>();
  std::vector<Landmark> map;
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    map.push_back({integerField(r(i, 0), "landmarks", i, "id"), Eigen::Vector2d(r(i, 1), r(i, 2))});
  }
  return map;
}

/// stereo.csv's rules (io::readStereoReadings) on an array: frame an integer >= 0, landmark_id
/// one >= -1, finite times and frames not decreasing, the rows of a frame sharing its time.
std::vector<StereoReading> stereoReadings(const py::handle& value, const std::string& name,
                                          bool strict) {
  const DoubleArray a = table(value, name, kStereoColumns);
  requireIncreasingTime(a, name, "t", true);
  if (strict) {
    rejectNonFinite(a, name, kStereoColumns, {true, false, false, true, true, true, true});
  }
  const auto r = a.unchecked<2>();
  std::vector<StereoReading> readings;
  readings.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    StereoReading reading;
    reading.t_s = r(i, 0);
    reading.frame = integerField(r(i, 1), name, i, "frame");
    reading.landmark_id = integerField(r(i, 2), name, i, "landmark_id");
    if (reading.frame < 0) {
      throw py::value_error(name + ": row " + std::to_string(i) + " (frame): must be >= 0");
    }
    if (reading.landmark_id < -1) {
      throw py::value_error(name + ": row " + std::to_string(i) +
                            " (landmark_id): must be >= -1 (-1: not identified)");
    }
    if (!readings.empty()) {
      const StereoReading& previous = readings.back();
      if (reading.frame < previous.frame) {
        throw py::value_error(name + ": row " + std::to_string(i) + " (frame): frame " +
                              std::to_string(reading.frame) + " goes back (previous " +
                              std::to_string(previous.frame) + ")");
      }
      if (reading.frame == previous.frame && std::isfinite(reading.t_s) &&
          std::isfinite(previous.t_s) && reading.t_s != previous.t_s) {
        throw py::value_error(name + ": row " + std::to_string(i) + " (t): the rows of frame " +
                              std::to_string(reading.frame) + " must share its time");
      }
    }
    reading.pixels = {r(i, 3), r(i, 4), r(i, 5), r(i, 6)};
    readings.push_back(reading);
  }
  return readings;
}

py::dict sampleCountersDict(const SampleCounters& c, bool modules) {
  py::dict d;
  d["accepted"] = c.accepted;
  d["rejected_non_finite"] = c.rejected_non_finite;
  d["rejected_time"] = c.rejected_time;
  if (modules) {
    d["rejected_module_count"] = c.rejected_module_count;
  }
  return d;
}

py::dict measurementCountersDict(const MeasurementCounters& c) {
  py::dict d;
  d["applied"] = c.applied;
  d["downweighted"] = c.downweighted;
  d["gated"] = c.gated;
  d["outside_calibration"] = c.outside_calibration;
  d["unknown_landmark"] = c.unknown_landmark;
  d["ambiguous"] = c.ambiguous;
  d["entered"] = c.entered;
  d["initialisation"] = c.initialisation;
  d["too_old"] = c.too_old;
  d["future"] = c.future;
  d["skipped_rate"] = c.skipped_rate;
  d["rejected_non_finite"] = c.rejected_non_finite;
  d["rejected_range"] = c.rejected_range;
  d["step_full"] = c.step_full;
  d["queue_full"] = c.queue_full;
  d["degenerate"] = c.degenerate;
  d["ignored"] = c.ignored;
  d["pending"] = c.pending;
  d["duplicate"] = c.duplicate;
  d["implausible"] = c.implausible;
  return d;
}

const char* outcomeName(SampleOutcome o) {
  switch (o) {
    case SampleOutcome::kInitialised:
      return "initialised";
    case SampleOutcome::kPropagated:
      return "propagated";
    case SampleOutcome::kRejectedNonFinite:
      return "rejected_non_finite";
    case SampleOutcome::kRejectedTime:
      return "rejected_time";
    case SampleOutcome::kRejectedModuleCount:
      return "rejected_module_count";
    case SampleOutcome::kRejectedImplausible:
      return "rejected_implausible";
    case SampleOutcome::kHeld:
      return "held";
  }
  return "unknown";
}

const char* outcomeName(AbsoluteOutcome o) {
  switch (o) {
    case AbsoluteOutcome::kApplied:
      return "applied";
    case AbsoluteOutcome::kDownweighted:
      return "downweighted";
    case AbsoluteOutcome::kPending:
      return "pending";
    case AbsoluteOutcome::kGated:
      return "gated";
    case AbsoluteOutcome::kOutsideCalibration:
      return "outside_calibration";
    case AbsoluteOutcome::kUnknownLandmark:
      return "unknown_landmark";
    case AbsoluteOutcome::kAmbiguous:
      return "ambiguous";
    case AbsoluteOutcome::kInitialisation:
      return "initialisation";
    case AbsoluteOutcome::kTooOld:
      return "too_old";
    case AbsoluteOutcome::kFuture:
      return "future";
    case AbsoluteOutcome::kSkippedRate:
      return "skipped_rate";
    case AbsoluteOutcome::kRejectedNonFinite:
      return "rejected_non_finite";
    case AbsoluteOutcome::kRejectedRange:
      return "rejected_range";
    case AbsoluteOutcome::kStepFull:
      return "step_full";
    case AbsoluteOutcome::kQueueFull:
      return "queue_full";
    case AbsoluteOutcome::kDegenerate:
      return "degenerate";
    case AbsoluteOutcome::kIgnored:
      return "ignored";
    case AbsoluteOutcome::kDuplicate:
      return "duplicate";
    case AbsoluteOutcome::kImplausible:
      return "implausible";
  }
  return "unknown";
}

py::dict estimateDict(const PoseEstimate& e) {
  py::dict d;
  d["t"] = e.t_s;
  d["pose"] = poseArray(e.T_world_platform);
  d["covariance"] = matrixArray(e.covariance);
  return d;
}

/// The whole run from arrays: estimateRun over the samples, rows out as arrays.
py::dict estimateArrays(const py::object& odometry, const py::object& gyro,
                        const py::object& tracker, const py::object& twist,
                        const py::object& landmark_obs, const py::object& landmarks,
                        const py::object& stereo, SetupArgs args, bool strict) {
  args.twist = !twist.is_none();
  if (args.twist == !odometry.is_none()) {
    throw py::value_error(args.twist ? "give odometry (wheel encoders) or twist, not both"
                                     : "odometry (an (N, 1 + 2M) array: t, drive_1, steer_1, ...) "
                                       "or twist ((N, 4): t, vx, vy, omega) is required");
  }
  args.available = {args.twist ? "twist" : "odometry"};
  const std::pair<const py::object*, const char*> optional_streams[] = {
      {&gyro, "gyro"}, {&tracker, "tracker"}, {&landmark_obs, "landmarks"}, {&stereo, "stereo"}};
  for (const auto& [stream, sensor] : optional_streams) {
    if (!stream->is_none()) {
      args.available.emplace_back(sensor);
    }
  }
  if (!landmarks.is_none()) {
    args.map = landmarkMap(landmarks);
  }
  const Setup setup = buildSetup(args);
  const auto used = [&](const char* sensor) { return contains(setup.sensors, sensor); };
  RunSamples samples;
  if (args.twist) {
    samples.twist = twistSamples(twist, strict);
  } else {
    samples.odometry = odometrySamples(odometry, setup.platform.moduleCount(), strict);
  }
  if (used("gyro")) {
    samples.gyro = gyroSamples(gyro, strict);
  }
  if (used("tracker")) {
    samples.tracker = trackerSamples(tracker, strict);
  }
  if (used("landmarks")) {
    samples.landmarks = landmarkSamples(landmark_obs, strict);
  }
  if (used("stereo")) {
    samples.stereo = stereoReadings(stereo, "stereo", strict);
  }
  EstimateResult result;
  {
    const py::gil_scoped_release unlocked;
    result = estimateRun(setup.platform, samples, setup.calibration, setup.options);
  }
  if (result.rows.empty()) {
    const EstimateOptions& o = setup.options;
    if (o.initial_pose_from_landmarks && o.fusion.stereo.use) {
      throw py::value_error("the initial pose was never found: no stereo frame saw " +
                            std::to_string(o.fusion.stereo.init_min_landmarks) +
                            " identified landmarks of the map (give initial_pose)");
    }
    if (o.initial_pose_from_landmarks) {
      throw py::value_error("the initial pose was never found: no " +
                            std::to_string(o.fusion.landmarks.init_min_landmarks) +
                            " landmarks on the map seen within " +
                            io::formatForReading(o.fusion.landmarks.init_window_s) +
                            " s that agree (give initial_pose)");
    }
    throw py::value_error(std::string(args.twist ? "twist" : "odometry") + ": no usable sample");
  }
  py::dict out = estimateRowsDict(result.rows);
  out["counters"] = countersDict(result.counters);
  out["kinematics"] = std::string(toString(result.kinematics));
  out["sensors"] = setup.sensors;
  return out;
}

/// The Estimator fed one sample at a time, with the settings estimate() would use.
class PyEstimator {
 public:
  PyEstimator(SetupArgs args, const py::object& source, const py::object& landmarks) {
    const std::string kind = stringArgument(source, "source");
    if (kind != "wheels" && kind != "twist") {
      throw py::value_error("source must be 'wheels' or 'twist', not '" + kind + "'");
    }
    args.twist = kind == "twist";
    if (!landmarks.is_none()) {
      args.map = landmarkMap(landmarks);
    }
    args.available = {args.twist ? "twist" : "odometry", "gyro", "tracker", "landmarks", "stereo"};
    if (args.sensors.is_none()) {
      args.sensors = args.twist
                         ? (args.map ? py::cast(std::vector<std::string>{"twist", "landmarks"})
                                     : py::cast(std::vector<std::string>{"twist"}))
                         : py::cast(std::vector<std::string>{"odometry", "gyro", "tracker"});
    }
    setup_ = buildSetup(args);
    const EstimateOptions& o = setup_.options;
    // As estimateRun constructs it.
    const IncrementSource increments =
        o.twist ? IncrementSource(*o.twist)
                : IncrementSource(OdometryModel(setup_.platform, setup_.kinematics, o.odometry));
    std::optional<PoseEstimate> initial;
    if (!o.initial_pose_from_landmarks) {
      initial = PoseEstimate{0.0, o.initial_pose, o.initial_covariance};
    }
    estimator_ = std::make_unique<Estimator>(increments, o.fusion, setup_.calibration, initial);
  }

  std::string addOdometry(double t, const py::handle& drive, const py::handle& steer) {
    const int modules = setup_.platform.moduleCount();
    OdometrySample s;
    s.t_s = t;
    s.module_count = modules;
    const auto fill = [&](const py::handle& values, const char* name, auto& into) {
      const DoubleArray a = floatArray(values);
      if (!a || a.ndim() != 1 || a.shape(0) != modules) {
        throw py::value_error(std::string(name) + ": expected " + std::to_string(modules) +
                              " values (one per module of the platform) [rad]");
      }
      for (int m = 0; m < modules; ++m) {
        into[m] = a.at(m);
      }
    };
    fill(drive, "drive", s.drive_rad);
    fill(steer, "steer", s.steer_rad);
    return outcomeName(estimator_->addOdometry(s));
  }
  std::string addGyro(double t, double rate) { return outcomeName(estimator_->addGyro({t, rate})); }
  std::string addTracker(double t, double x, double y) {
    return outcomeName(estimator_->addTracker({t, Eigen::Vector2d(x, y)}));
  }
  std::string addTwist(double t, double vx, double vy, double omega) {
    return outcomeName(estimator_->addTwist({t, vx, vy, omega}));
  }
  std::string addLandmark(double t, double id, double range, double bearing) {
    return outcomeName(
        estimator_->addLandmark({t, integerField(id, "add_landmark", 0, "id"), range, bearing}));
  }
  std::size_t addStereoFrame(const py::handle& readings) {
    const std::vector<StereoReading> frame = stereoReadings(readings, "add_stereo_frame", false);
    for (const StereoReading& r : frame) {
      if (r.frame != frame.front().frame) {
        throw py::value_error("add_stereo_frame: the readings of one frame (rows " +
                              std::string("with frame ") + std::to_string(frame.front().frame) +
                              " and " + std::to_string(r.frame) + " given)");
      }
    }
    return estimator_->addStereoFrame(frame.data(), frame.size());
  }
  void finish() { estimator_->finish(); }

  py::array_t<double> pose() const { return poseArray(estimator_->pose()); }
  py::array_t<double> covariance() const { return matrixArray(estimator_->covariance()); }
  double time() const { return estimator_->time(); }
  std::uint64_t stepCount() const { return estimator_->stepCount(); }
  py::dict recentStep(std::size_t age) const {
    if (age > estimator_->stepCount()) {
      throw py::index_error("recent_step: age " + std::to_string(age) +
                            " is past the first step (" + std::to_string(estimator_->stepCount()) +
                            " steps)");
    }
    return estimateDict(estimator_->recentStep(age));
  }
  py::object estimateAt(double t) const {
    const std::optional<PoseEstimate> e = estimator_->estimateAt(t);
    return e ? py::object(estimateDict(*e)) : py::object(py::none());
  }
  bool started() const { return estimator_->started(); }
  bool initialised() const { return estimator_->initialised(); }
  py::dict counters() const { return countersDict(estimator_->counters()); }
  std::string kinematics() const { return std::string(toString(setup_.kinematics)); }
  const std::vector<std::string>& sensors() const { return setup_.sensors; }
  int moduleCount() const { return setup_.platform.moduleCount(); }

 private:
  Setup setup_;
  std::unique_ptr<Estimator> estimator_;
};

}  // namespace

py::dict countersDict(const EstimatorCounters& c) {
  py::dict d;
  d["odometry"] = sampleCountersDict(c.odometry, true);
  d["odometry_with_gyro"] = c.odometry_with_gyro;
  d["odometry_without_gyro"] = c.odometry_without_gyro;
  d["odometry_heading_from_gyro"] = c.odometry_heading_from_gyro;
  d["twist"] = sampleCountersDict(c.twist, false);
  py::dict gyro;
  gyro["accepted"] = c.gyro.accepted;
  gyro["rejected_non_finite"] = c.gyro.rejected_non_finite;
  gyro["rejected_time"] = c.gyro.rejected_time;
  gyro["ignored"] = c.gyro.ignored;
  gyro["rejected_range"] = c.gyro.rejected_range;
  gyro["gaps"] = c.gyro.gaps;
  d["gyro"] = gyro;
  py::dict implausible;
  implausible["wheel_speed"] = c.implausible.wheel_speed;
  implausible["steering_rate"] = c.implausible.steering_rate;
  implausible["odometry_jumps"] = c.implausible.odometry_jumps;
  implausible["twist_speed"] = c.implausible.twist_speed;
  d["implausible"] = implausible;
  py::dict recovery;
  recovery["odometry_gaps"] = c.recovery.odometry_gaps;
  recovery["reinitialised_after_gap"] = c.recovery.reinitialised_after_gap;
  recovery["reinitialised_after_divergence"] = c.recovery.reinitialised_after_divergence;
  recovery["reinitialisations_completed"] = c.recovery.reinitialisations_completed;
  d["recovery"] = recovery;
  for (std::size_t k = 0; k < kAbsoluteSensorCount; ++k) {
    const auto sensor = static_cast<AbsoluteSensor>(k);
    d[toString(sensor)] = measurementCountersDict(c.of(sensor));
  }
  d["drift_measured"] = c.drift_measured;
  d["drift_radps"] = c.drift_radps;
  d["standstill_s"] = c.standstill_s;
  d["drift_std_radps"] = c.drift_std_radps;
  return d;
}

void registerEstimate(py::module_& m) {
  m.def(
      "_estimate",
      [](const py::object& odometry, const py::object& gyro, const py::object& tracker,
         const py::object& twist, const py::object& landmark_obs, const py::object& landmarks,
         const py::object& stereo, const py::object& platform, const py::object& config,
         const py::object& run_initial_pose, const py::object& initial_pose,
         const py::object& sensors, const py::object& kinematics,
         const py::object& tracker_calibration, const py::object& tracker_rate,
         bool delay_compensation, const py::object& landmark_filter,
         const py::object& twist_parameters, const py::object& landmark_sensor,
         const py::object& stereo_camera, bool strict) {
        SetupArgs a;
        a.platform = platform;
        a.config = config;
        a.run_initial_pose = run_initial_pose;
        a.initial_pose = initial_pose;
        a.sensors = sensors;
        a.kinematics = kinematics;
        a.tracker_calibration = tracker_calibration;
        a.tracker_rate = tracker_rate;
        a.delay_compensation = delay_compensation;
        a.landmark_filter = landmark_filter;
        a.twist_parameters = twist_parameters;
        a.landmark_sensor = landmark_sensor;
        a.stereo_camera = stereo_camera;
        return estimateArrays(odometry, gyro, tracker, twist, landmark_obs, landmarks, stereo, a,
                              strict);
      },
      py::kw_only(), py::arg("odometry") = py::none(), py::arg("gyro") = py::none(),
      py::arg("tracker") = py::none(), py::arg("twist") = py::none(),
      py::arg("landmark_obs") = py::none(), py::arg("landmarks") = py::none(),
      py::arg("stereo") = py::none(), py::arg("platform") = py::none(),
      py::arg("config") = py::none(), py::arg("run_initial_pose") = py::none(),
      py::arg("initial_pose") = py::none(), py::arg("sensors") = py::none(),
      py::arg("kinematics") = py::none(), py::arg("tracker_calibration") = py::none(),
      py::arg("tracker_rate") = py::none(), py::arg("delay_compensation") = true,
      py::arg("landmark_filter") = py::none(), py::arg("twist_parameters") = py::none(),
      py::arg("landmark_sensor") = py::none(), py::arg("stereo_camera") = py::none(),
      py::arg("strict") = false,
      "A whole run from arrays through estimateRun (the CLI's estimate); see omniloc.estimate.");

  py::class_<PyEstimator>(m, "Estimator", R"doc(
The estimator fed one sample at a time, in arrival order (docs/python.md).

Estimator(*, source="wheels", platform=None, config=None, sensors=None, initial_pose=None,
          kinematics=None, tracker_calibration=None, tracker_rate=None,
          delay_compensation=True, landmark_filter=None, twist_parameters=None,
          landmark_sensor=None, stereo_camera=None, landmarks=None)

The settings are those omniloc.estimate (and `omniloc estimate`) builds from the same
arguments. sensors defaults to odometry, gyro, tracker (source "wheels"), or twist (with
landmarks when a map is given).
)doc")
      .def(py::init([](const py::object& source, const py::object& platform,
                       const py::object& config, const py::object& sensors,
                       const py::object& initial_pose, const py::object& kinematics,
                       const py::object& tracker_calibration, const py::object& tracker_rate,
                       bool delay_compensation, const py::object& landmark_filter,
                       const py::object& twist_parameters, const py::object& landmark_sensor,
                       const py::object& stereo_camera, const py::object& landmarks) {
             SetupArgs a;
             a.platform = platform;
             a.config = config;
             a.sensors = sensors;
             a.initial_pose = initial_pose;
             a.kinematics = kinematics;
             a.tracker_calibration = tracker_calibration;
             a.tracker_rate = tracker_rate;
             a.delay_compensation = delay_compensation;
             a.landmark_filter = landmark_filter;
             a.twist_parameters = twist_parameters;
             a.landmark_sensor = landmark_sensor;
             a.stereo_camera = stereo_camera;
             return std::make_unique<PyEstimator>(a, source, landmarks);
           }),
           py::kw_only(), py::arg("source") = "wheels", py::arg("platform") = py::none(),
           py::arg("config") = py::none(), py::arg("sensors") = py::none(),
           py::arg("initial_pose") = py::none(), py::arg("kinematics") = py::none(),
           py::arg("tracker_calibration") = py::none(), py::arg("tracker_rate") = py::none(),
           py::arg("delay_compensation") = true, py::arg("landmark_filter") = py::none(),
           py::arg("twist_parameters") = py::none(), py::arg("landmark_sensor") = py::none(),
           py::arg("stereo_camera") = py::none(), py::arg("landmarks") = py::none())
      .def("add_odometry", &PyEstimator::addOdometry, py::arg("t"), py::arg("drive"),
           py::arg("steer"),
           "Wheel encoders at t [s]: cumulative drive angles and steering angles, one per module "
           "[rad]. Returns the outcome ('initialised', 'propagated', 'rejected_non_finite', ...).")
      .def("add_gyro", &PyEstimator::addGyro, py::arg("t"), py::arg("rate"),
           "A raw yaw rate [rad/s] at t [s]. Returns the outcome.")
      .def("add_tracker", &PyEstimator::addTracker, py::arg("t"), py::arg("x"), py::arg("y"),
           "A raw tracker fix [m], t its arrival time [s]. Returns the outcome ('applied', "
           "'pending', 'gated', ...).")
      .def("add_twist", &PyEstimator::addTwist, py::arg("t"), py::arg("vx"), py::arg("vy"),
           py::arg("omega"), "A logged platform twist [m/s, m/s, rad/s] (source 'twist').")
      .def("add_landmark", &PyEstimator::addLandmark, py::arg("t"), py::arg("id"), py::arg("range"),
           py::arg("bearing"),
           "A range-bearing sighting of mapped landmark id [m, rad]. Returns the outcome.")
      .def("add_stereo_frame", &PyEstimator::addStereoFrame, py::arg("readings"),
           "One stereo frame's readings, a (K, 7) array of t, frame, landmark_id, u_left, "
           "v_left, u_right, v_right. Returns how many readings were used.")
      .def("finish", &PyEstimator::finish,
           "Processes odometry still waiting for a gyro reading (the end of a replay).")
      .def("pose", &PyEstimator::pose, "The current pose (x, y, psi) [m, m, rad].")
      .def("covariance", &PyEstimator::covariance, "The current 3x3 covariance over (x, y, psi).")
      .def("time", &PyEstimator::time, "The filter's time [s].")
      .def("step_count", &PyEstimator::stepCount, "Odometry intervals processed so far.")
      .def("recent_step", &PyEstimator::recentStep, py::arg("age") = 0,
           "The estimate of the step `age` steps back (0: the newest): dict t, pose, covariance.")
      .def("estimate_at", &PyEstimator::estimateAt, py::arg("t"),
           "The estimate at a past time within the history (dict), or None.")
      .def("started", &PyEstimator::started)
      .def("initialised", &PyEstimator::initialised)
      .def("counters", &PyEstimator::counters, "Every sensor's counters (as estimate() gives).")
      .def_property_readonly("kinematics", &PyEstimator::kinematics)
      .def_property_readonly("sensors", &PyEstimator::sensors)
      .def_property_readonly("module_count", &PyEstimator::moduleCount);
}

}  // namespace omniloc::python
