#include "omniloc/commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/experiments/table_2_1.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"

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

int fail(const std::string& message) {
  std::cerr << "omniloc: error: " << message << "\n";
  return 1;
}

template <typename Fn>
int guarded(Fn&& fn) {
  try {
    return fn();
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

SimulatorConfig simulatorConfig(const SimulateOptions& o) {
  // Only what the user gives is parsed, over the built-in defaults, so a `platform:` in the
  // file replaces the default platform instead of merging into it.
  YAML::Node tree(YAML::NodeType::Map);
  std::string source = "simulator defaults";
  if (!o.config.empty()) {
    tree = io::loadYamlFile(o.config);
    source = o.config;
  }
  for (const std::string& assignment : o.sets) {
    io::applySet(tree, assignment);
    source = o.config.empty() ? "--set" : o.config + " with --set";
  }
  SimulatorConfig config = io::simulatorConfigFromYaml(tree, source);
  const std::vector<std::string> sensors = parseSensorList(o.sensors, "--sensors");
  const auto has = [&](const char* s) {
    return std::find(sensors.begin(), sensors.end(), s) != sensors.end();
  };
  if (has("twist") || has("landmarks")) {
    throw std::invalid_argument(
        "--sensors: the simulator has the thesis's sensors only (odometry, gyro, tracker, stereo, "
        "images)");
  }
  config.simulate_odometry = has("odometry");
  config.simulate_gyro = has("gyro");
  config.simulate_tracker = has("tracker");
  config.simulate_stereo = has("stereo") || has("images");
  config.simulate_images = has("images");
  config.wheels = parseWheelMode(o.wheels);
  config.noise = parseNoiseLevel(o.noise);
  config.seed = o.seed;
  return config;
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
    throw std::invalid_argument(option + ": '" + text + "' is not a number");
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
      throw std::invalid_argument("--waypoints expects X,Y;X,Y;..., got '" + item + "'");
    }
    points.emplace_back(parseNumber(xy[0], "--waypoints"), parseNumber(xy[1], "--waypoints"));
  }
  if (points.empty()) {
    throw std::invalid_argument("--waypoints: no points in '" + text + "'");
  }
  return points;
}

ScenarioSpec scenarioSpec(const SimulateOptions& o) {
  ScenarioSpec spec;
  spec.kind = o.scenario;
  if (o.direction != "ccw" && o.direction != "cw") {
    throw std::invalid_argument("--direction must be ccw or cw, not '" + o.direction + "'");
  }
  spec.ccw = o.direction == "ccw";
  spec.length_m = o.length.value_or(spec.length_m);
  spec.radius_m = o.radius.value_or(spec.radius_m);
  spec.turns = o.turns.value_or(spec.turns);
  spec.speed_mps = o.speed.value_or(spec.speed_mps);
  if (o.standstill) {
    spec.standstill_s = *o.standstill;
  }
  if (o.duration) {
    if (o.scenario != "standstill") {
      throw std::invalid_argument("--duration applies to --scenario standstill");
    }
    spec.standstill_s = *o.duration;
  }
  if ((o.scenario == "waypoints") != o.waypoints.has_value()) {
    throw std::invalid_argument("--scenario waypoints and --waypoints go together");
  }
  if (o.waypoints) {
    spec.waypoints = parseWaypoints(*o.waypoints);
  }
  return spec;
}

Pose2 parsePose(const std::string& text) {
  const std::vector<std::string> parts = splitList(text);
  if (parts.size() != 3) {
    throw std::invalid_argument("--initial-pose expects X,Y,PSI, got '" + text + "'");
  }
  return {parseNumber(parts[0], "--initial-pose"), parseNumber(parts[1], "--initial-pose"),
          parseNumber(parts[2], "--initial-pose")};
}

/// With --strict a non-finite reading is an error naming its line and column.
void rejectNonFinite(const std::string& path, const std::vector<OdometrySample>& samples,
                     const std::vector<int>& lines) {
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const OdometrySample& s = samples[k];
    if (!std::isfinite(s.t_s)) {
      throw io::InputError(path, lines[k], 1, "t", "non-finite value (--strict)");
    }
    for (int i = 0; i < s.module_count; ++i) {
      if (!std::isfinite(s.drive_rad[i]) || !std::isfinite(s.steer_rad[i])) {
        const bool drive = !std::isfinite(s.drive_rad[i]);
        throw io::InputError(path, lines[k], 2 + 2 * i + (drive ? 0 : 1),
                             (drive ? "drive_" : "steer_") + std::to_string(i + 1),
                             "non-finite value (--strict)");
      }
    }
  }
}

std::string jsonNumber(double v) {
  return std::isfinite(v) ? io::formatNumber(v) : "null";
}

}  // namespace

int runSimulate(const SimulateOptions& o) {
  return guarded([&] {
    const SimulatedRunFiles files = simulateScenario(scenarioSpec(o), simulatorConfig(o));
    writeRunDirectory(o.out, files);
    if (files.run.odometry.empty() && !files.survey) {
      std::cerr << "omniloc simulate: gyro standstill, " << files.gyro.size() << " readings, "
                << files.gyro.back().t_s << " s -> " << o.out << "\n";
      return 0;
    }
    if (files.run.odometry.empty()) {
      std::cerr << "omniloc simulate: tracker survey, " << files.survey->grid_points.size()
                << " grid points and " << files.survey->check_points.size() << " check points -> "
                << o.out << "\n";
      return 0;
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
    std::cerr << ", " << files.run.odometry.back().t_s << " s -> " << o.out << "\n";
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
void printCounters(const EstimateResult& result, const std::string& out) {
  const EstimatorCounters& c = result.counters;
  std::cerr << "omniloc estimate -> " << out << "\n";
  if (c.odometry.accepted + c.odometry.rejected_non_finite + c.odometry.rejected_time > 0) {
    std::cerr << "  kinematics " << toString(result.kinematics) << "\n  odometry "
              << c.odometry.accepted << " used, " << c.odometry.rejected_non_finite
              << " rejected (non-finite), " << c.odometry.rejected_time << " rejected (time)\n";
  }
  if (c.gyro.accepted + c.gyro.rejected_non_finite + c.gyro.rejected_time > 0) {
    std::cerr << "  gyro " << c.gyro.accepted << " used, " << c.gyro.rejected_non_finite
              << " rejected (non-finite), " << c.gyro.rejected_time << " rejected (time); drift "
              << io::formatForReading(radToDeg(c.drift_radps) * 3600.0) << " deg/h "
              << (c.drift_measured ? "(measured over " + io::formatForReading(c.standstill_s) +
                                         " s of standstill"
                                   : std::string("(configured"))
              << ", std " << io::formatForReading(radToDeg(c.drift_std_radps) * 3600.0)
              << " deg/h); " << c.odometry_heading_from_gyro
              << " intervals with the heading from the gyro alone (wheels fighting)\n";
  }
  if (c.twist.accepted + c.twist.rejected_non_finite + c.twist.rejected_time > 0) {
    std::cerr << "  twist " << c.twist.accepted << " used, " << c.twist.rejected_non_finite
              << " rejected (non-finite), " << c.twist.rejected_time << " rejected (time)\n";
  }
  for (std::size_t k = 0; k < kAbsoluteSensorCount; ++k) {
    const auto sensor = static_cast<AbsoluteSensor>(k);
    const MeasurementCounters& t = c.of(sensor);
    if (t.applied + t.gated + t.outside_calibration + t.unknown_landmark + t.ambiguous +
            t.entered + t.initialisation +
            t.too_old + t.future + t.skipped_rate + t.rejected_non_finite + t.rejected_range +
            t.step_full + t.queue_full + t.degenerate + t.pending ==
        0) {
      continue;
    }
    std::cerr << "  " << toString(sensor) << " " << t.applied << " used, ";
    if (sensor == AbsoluteSensor::kTracker) {
      std::cerr << t.gated << " gated, " << t.outside_calibration << " outside calibration, ";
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

int runEstimate(const EstimateCliOptions& o) {
  return guarded([&] {
    const io::RunInfo run = io::readRunInfo(o.run_dir);
    const std::vector<std::string> sensors =
        o.sensors.empty() ? run.sensors : parseSensorList(o.sensors, "--sensors");
    for (const std::string& s : sensors) {
      if (!contains(run.sensors, s.c_str())) {
        throw std::invalid_argument("--sensors: the run has no '" + s + "' (it has: " + [&] {
          std::string list;
          for (const std::string& r : run.sensors) {
            list += (list.empty() ? "" : ", ") + r;
          }
          return list;
        }() + ")");
      }
    }
    const bool twist_run = run.odometry == "twist";
    const char* increments = twist_run ? "twist" : "odometry";
    if (!contains(sensors, increments)) {
      throw std::invalid_argument(std::string("--sensors: ") + increments +
                                  " is required (it drives the filter)");
    }
    io::EstimatorConfig config;
    if (!o.config.empty()) {
      // Several files merge in order (later keys win): e.g. one per calibration.
      YAML::Node merged(YAML::NodeType::Map);
      std::string source;
      for (const std::string& file : o.config) {
        const YAML::Node tree = io::loadYamlFile(file);
        if (!tree.IsNull()) {
          io::mergeYaml(merged, tree);
        }
        source += (source.empty() ? "" : " + ") + file;
      }
      config = io::estimatorConfigFromYaml(merged, source);
    }
    const Platform platform = config.platform.value_or(run.platform);
    EstimateOptions options;
    options.kinematics = config.kinematics;
    if (!o.kinematics.empty()) {
      options.kinematics = parseKinematicsMethod(o.kinematics);
    }
    options.odometry = config.odometry;
    options.initial_pose = config.initial_pose.value_or(run.initial_pose);
    // Without a pose from the command line, the config or run.yaml, landmarks give it.
    const bool pose_given =
        !o.initial_pose.empty() || config.initial_pose || run.initial_pose_known;
    if (!o.initial_pose.empty()) {
      options.initial_pose = parsePose(o.initial_pose);
    }
    options.initial_covariance = config.initial_covariance;
    options.fusion = config.fusion;
    options.fusion.use_gyro = contains(sensors, "gyro");
    options.fusion.use_tracker = contains(sensors, "tracker");
    options.fusion.landmarks.use = contains(sensors, "landmarks");
    StereoSettings& stereo = options.fusion.stereo;
    stereo.use = contains(sensors, "stereo");
    if (stereo.use && config.stereo_section["landmarks"].IsNull() && o.landmarks.empty() &&
        (options.fusion.use_tracker || options.fusion.landmarks.use)) {
      stereo.filter = StereoLandmarkFilter::kMap;  // the augmented filter takes no other sensor
    }
    if (!o.landmarks.empty()) {
      stereo.filter = parseStereoLandmarkFilter(o.landmarks);
      if (!stereo.use) {
        throw std::invalid_argument("--landmarks " + o.landmarks +
                                    " chooses the filter of the stereo landmarks, and the "
                                    "sensors used have no stereo camera");
      }
    }
    options.initial_pose_from_landmarks =
        (options.fusion.landmarks.use || (stereo.use && stereo.initialise_from_landmarks)) &&
        !pose_given;
    if (stereo.use) {
      stereo.camera = run.stereo_camera.value_or(StereoCamera{});
      io::applyStereoSection(config, stereo.camera);
    }
    if (twist_run) {
      // run.yaml's figures (the recording's), then the config's keys over them.
      TwistParameters twist = run.twist.value_or(TwistParameters{});
      io::applyTwistSection(config, twist);
      options.twist = twist;
    }
    if (options.fusion.landmarks.use) {
      RangeBearingSensor& sensor = options.fusion.landmarks.sensor;
      sensor = run.landmark_sensor.value_or(RangeBearingSensor{});
      io::applyLandmarkSensorSection(config, sensor);
    }
    if (o.tracker_rate) {
      if (!(*o.tracker_rate > 0.0)) {
        throw std::invalid_argument("--tracker-rate must be > 0 [Hz]");
      }
      options.fusion.tracker_min_interval_s = 1.0 / *o.tracker_rate;
    }
    if (o.no_delay_compensation) {
      options.fusion.delay_compensation = false;
    }
    const io::EstimateFormat format = io::parseEstimateFormat(o.format);

    const fs::path dir(o.run_dir);
    const std::string odometry_path = (dir / (twist_run ? "twist.csv" : "odometry.csv")).string();
    std::vector<int> lines;
    RunSamples samples;
    if (twist_run) {
      samples.twist = io::readTwist(odometry_path, &lines);
      if (o.strict) {
        rejectNonFiniteRows(odometry_path, samples.twist, lines, {"t", "vx", "vy", "omega"},
                            [](const TwistSample& v) {
                              return std::vector{v.t_s, v.vx_mps, v.vy_mps, v.omega_radps};
                            });
      }
    } else {
      samples.odometry = io::readOdometry(odometry_path, platform.moduleCount(), lines);
      if (o.strict) {
        rejectNonFinite(odometry_path, samples.odometry, lines);
      }
    }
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
    if (stereo.use) {
      stereo.map = LandmarkMap(io::readLandmarkMap((dir / "landmarks.csv").string()));
      const std::string path = (dir / "stereo.csv").string();
      samples.stereo = io::readStereoReadings(path, &lines);
      if (o.strict) {
        rejectNonFiniteRows(path, samples.stereo, lines,
                            {"t", "frame", "landmark_id", "u_left", "v_left", "u_right", "v_right"},
                            [](const StereoReading& r) {
                              return std::vector{r.t_s, 0.0, 0.0, r.pixels.u_left, r.pixels.v_left,
                                                 r.pixels.u_right, r.pixels.v_right};
                            });
      }
    }
    if (options.fusion.use_gyro) {
      const std::string path = (dir / "gyro.csv").string();
      samples.gyro = io::readGyro(path, &lines);
      if (o.strict) {
        rejectNonFiniteRows(path, samples.gyro, lines, {"t", "rate"}, [](const GyroSample& g) {
          return std::vector{g.t_s, g.rate_radps};
        });
      }
    }
    std::optional<TrackerCalibration> calibration;
    if (options.fusion.use_tracker) {
      const std::string path = (dir / "tracker.csv").string();
      samples.tracker = io::readTracker(path, &lines);
      if (o.strict) {
        rejectNonFiniteRows(path, samples.tracker, lines, {"t", "x", "y"},
                            [](const TrackerSample& f) {
                              return std::vector{f.t_s, f.p_raw.x(), f.p_raw.y()};
                            });
      }
      calibration = loadTrackerCalibration(o.run_dir, config);
    }
    const EstimateResult result = estimateRun(platform, samples, std::move(calibration), options);
    if (result.rows.empty()) {
      if (options.initial_pose_from_landmarks && stereo.use) {
        return fail(o.run_dir + ": the initial pose was never found: no stereo frame saw " +
                    std::to_string(stereo.init_min_landmarks) +
                    " identified landmarks of the map (give --initial-pose X,Y,PSI)");
      }
      if (options.initial_pose_from_landmarks) {
        return fail(o.run_dir + ": the initial pose was never found: no " +
                    std::to_string(options.fusion.landmarks.init_min_landmarks) +
                    " landmarks on the map seen within " +
                    io::formatForReading(options.fusion.landmarks.init_window_s) +
                    " s that agree (give --initial-pose X,Y,PSI)");
      }
      return fail(odometry_path + ": no usable odometry sample");
    }
    io::writeEstimate(o.out, result.rows, format);
    printCounters(result, o.out);
    return 0;
  });
}

int runEvaluate(const EvaluateOptions& o) {
  return guarded([&] {
    const std::vector<TimedPose> truth =
        io::readGroundtruth((fs::path(o.run_dir) / "groundtruth.csv").string());
    const std::vector<EstimateRow> estimate = io::readEstimate(o.estimate);
    const TrajectoryEvaluation e = evaluateTrajectory(truth, estimate);
    if (o.json) {
      std::cout << "{\"e_long\": " << jsonNumber(e.end_error.longitudinal_m)
                << ", \"e_lat\": " << jsonNumber(e.end_error.lateral_m)
                << ", \"e_psi\": " << jsonNumber(e.end_error.heading_rad)
                << ", \"rmse_position\": " << jsonNumber(e.rmse_position_m)
                << ", \"rmse_heading\": " << jsonNumber(e.rmse_heading_rad)
                << ", \"nees_mean\": " << jsonNumber(e.nees_mean)
                << ", \"rows_matched\": " << e.rows_matched
                << ", \"rows_unmatched\": " << e.rows_unmatched
                << ", \"nees_rows\": " << e.nees_rows << "}\n";
    } else {
      std::printf("end pose error (true - estimate, platform frame):\n");
      std::printf("  e_long %+.4f m   e_lat %+.4f m   e_psi %+.3f deg\n",
                  e.end_error.longitudinal_m, e.end_error.lateral_m,
                  radToDeg(e.end_error.heading_rad));
      std::printf("RMSE position %.4f m, heading %.3f deg; mean NEES %.3f (3 dof, %d rows)\n",
                  e.rmse_position_m, radToDeg(e.rmse_heading_rad), e.nees_mean, e.nees_rows);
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
    io::writeFileAtomically(o.out, io::tumTrajectory(poses));
    return 0;
  });
}

std::optional<TrackerCalibration> loadTrackerCalibration(const std::string& run_dir,
                                                         const io::EstimatorConfig& config) {
  const fs::path path = fs::path(run_dir) / "tracker_calibration.yaml";
  if (!config.tracker_calibration && !fs::exists(path)) {
    return std::nullopt;
  }
  const io::TrackerCalibrationFile file = config.tracker_calibration
                                              ? *config.tracker_calibration
                                              : io::readTrackerCalibration(path.string());
  // A configured std replaces the table's own (and, measured nowhere, is the same everywhere).
  const TableResidual residual =
      config.tracker_systematic_std_m
          ? TableResidual{*config.tracker_systematic_std_m, ResidualShape::kUniform}
          : defaultTableResidual(file.residual_std_m);
  const ResidualShape shape = config.tracker_residual_shape.value_or(residual.shape);
  return TrackerCalibration(file.grid, residual.std_m, {shape, file.interpolation});
}

}  // namespace omniloc::cli
