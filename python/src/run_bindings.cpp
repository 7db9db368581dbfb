// omniloc.simulate (simulateScenario, and writeRunDirectory with out=), omniloc.read_run (the
// io readers), read_estimate / write_estimate, and evaluate (evaluateTrajectory). A run is a
// dict of arrays in the run files' column order plus what run.yaml says (docs/python.md).

#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>

#include "bindings.hpp"
#include "convert.hpp"
#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/experiments/run_options.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/io/yaml_config.hpp"

namespace omniloc::python {

namespace {

namespace fs = std::filesystem;

/// Rows of `columns` values each, filled by `row(sample, out)`.
template <typename Sample, typename Fill>
py::array_t<double> rowsArray(const std::vector<Sample>& samples, py::ssize_t columns, Fill row) {
  py::array_t<double> a({static_cast<py::ssize_t>(samples.size()), columns});
  double* out = a.mutable_data();
  for (const Sample& s : samples) {
    row(s, out);
    out += columns;
  }
  return a;
}

py::array_t<double> odometryArray(const std::vector<OdometrySample>& samples, int modules) {
  return rowsArray(samples, 1 + 2 * modules, [modules](const OdometrySample& s, double* out) {
    out[0] = s.t_s;
    for (int m = 0; m < modules; ++m) {
      out[1 + 2 * m] = s.drive_rad[m];
      out[2 + 2 * m] = s.steer_rad[m];
    }
  });
}

py::array_t<double> posesArray(const std::vector<TimedPose>& poses) {
  return rowsArray(poses, 4, [](const TimedPose& p, double* out) {
    out[0] = p.t_s;
    out[1] = p.T_world_platform.x();
    out[2] = p.T_world_platform.y();
    out[3] = p.T_world_platform.heading();
  });
}

py::array_t<double> gyroArray(const std::vector<GyroSample>& samples) {
  return rowsArray(samples, 2, [](const GyroSample& s, double* out) {
    out[0] = s.t_s;
    out[1] = s.rate_radps;
  });
}

py::array_t<double> trackerArray(const std::vector<TrackerSample>& samples) {
  return rowsArray(samples, 3, [](const TrackerSample& s, double* out) {
    out[0] = s.t_s;
    out[1] = s.p_raw.x();
    out[2] = s.p_raw.y();
  });
}

py::array_t<double> twistArray(const std::vector<TwistSample>& samples) {
  return rowsArray(samples, 4, [](const TwistSample& s, double* out) {
    out[0] = s.t_s;
    out[1] = s.vx_mps;
    out[2] = s.vy_mps;
    out[3] = s.omega_radps;
  });
}

py::array_t<double> landmarkObsArray(const std::vector<LandmarkObservation>& samples) {
  return rowsArray(samples, 4, [](const LandmarkObservation& s, double* out) {
    out[0] = s.t_s;
    out[1] = static_cast<double>(s.id);
    out[2] = s.range_m;
    out[3] = s.bearing_rad;
  });
}

py::array_t<double> mapArray(const LandmarkMap& map) {
  return rowsArray(map.landmarks(), 3, [](const Landmark& l, double* out) {
    out[0] = static_cast<double>(l.id);
    out[1] = l.p_world.x();
    out[2] = l.p_world.y();
  });
}

py::array_t<double> stereoArray(const std::vector<StereoReading>& readings) {
  return rowsArray(readings, 7, [](const StereoReading& r, double* out) {
    out[0] = r.t_s;
    out[1] = static_cast<double>(r.frame);
    out[2] = static_cast<double>(r.landmark_id);
    out[3] = r.pixels.u_left;
    out[4] = r.pixels.v_left;
    out[5] = r.pixels.u_right;
    out[6] = r.pixels.v_right;
  });
}

/// Every key of a run dict, None until filled.
py::dict emptyRun() {
  py::dict run;
  for (const char* key :
       {"dir", "info", "source", "platform", "initial_pose", "sensors", "odometry", "twist", "gyro",
        "tracker", "landmark_obs", "landmarks", "stereo", "stereo_truth", "groundtruth",
        "tracker_calibration", "twist_parameters", "landmark_sensor", "stereo_camera"}) {
    run[key] = py::none();
  }
  return run;
}

/// What io::writeRunInfo writes into run.yaml for `info` (the simulator's runs have no twist
/// or landmark_sensor section).
YAML::Node runYaml(const io::RunInfo& info) {
  YAML::Node root = info.extra ? YAML::Clone(info.extra) : YAML::Node(YAML::NodeType::Map);
  root["format_version"] = 1;
  root["odometry"] = info.odometry;
  if (info.odometry != "twist" || (info.extra && info.extra["platform"])) {
    root["platform"] = io::platformToYaml(info.platform);
  }
  if (info.initial_pose_known) {
    YAML::Node pose(YAML::NodeType::Sequence);
    pose.push_back(io::yamlNumber(info.initial_pose.x()));
    pose.push_back(io::yamlNumber(info.initial_pose.y()));
    pose.push_back(io::yamlNumber(info.initial_pose.heading()));
    root["initial_pose"] = pose;
  }
  root["sensors"] = info.sensors;
  if (info.twist) {
    root["twist"] = io::twistParametersToYaml(*info.twist);
  }
  if (info.landmark_sensor) {
    root["landmark_sensor"] = io::rangeBearingSensorToYaml(*info.landmark_sensor);
  }
  if (info.stereo_camera) {
    root["stereo"] = io::stereoCameraToYaml(*info.stereo_camera);
  }
  return root;
}

/// The parts of a run dict that come from run.yaml.
void fillInfo(py::dict& run, const io::RunInfo& info, const YAML::Node& yaml) {
  run["info"] = fromYaml(yaml);
  run["source"] = info.odometry;
  if (info.odometry != "twist" || static_cast<bool>(yaml["platform"])) {
    run["platform"] = fromYaml(io::platformToYaml(info.platform));
  }
  if (info.initial_pose_known) {
    run["initial_pose"] = poseArray(info.initial_pose);
  }
  run["sensors"] = info.sensors;
  // The sections as written: estimate() reads them over the defaults as the CLI does.
  const auto section = [&](const char* key) {
    return yaml[key] ? fromYaml(yaml[key]) : py::object(py::none());
  };
  run["twist_parameters"] = section("twist");
  run["landmark_sensor"] = section("landmark_sensor");
  run["stereo_camera"] = section("stereo");
}

/// omniloc.simulate's scenario keywords as scenarioSpec takes them (the CLI's options do too).
ScenarioChoices scenarioChoices(const std::string& scenario, const py::object& length,
                                const py::object& radius, const py::object& turns,
                                const py::object& speed, const std::string& direction,
                                const py::object& waypoints, const py::object& standstill,
                                const py::object& duration) {
  ScenarioChoices c;
  c.scenario = scenario;
  c.direction = direction;
  const auto number = [](const py::object& value, const char* name) -> std::optional<double> {
    if (value.is_none()) {
      return std::nullopt;
    }
    return numberArgument(value, name);
  };
  c.length_m = number(length, "length");
  c.radius_m = number(radius, "radius");
  c.turns = number(turns, "turns");
  c.speed_mps = number(speed, "speed");
  c.standstill_s = number(standstill, "standstill");
  c.duration_s = number(duration, "duration");
  if (!waypoints.is_none()) {
    const DoubleArray points = table(waypoints, "waypoints", {"x", "y"});
    rejectNonFinite(points, "waypoints", {"x", "y"});
    const auto p = points.unchecked<2>();
    c.waypoints.emplace();
    for (py::ssize_t i = 0; i < p.shape(0); ++i) {
      c.waypoints->emplace_back(p(i, 0), p(i, 1));
    }
  }
  return c;
}

/// An integer (numpy's too) in [0, 2^64), as the CLI's --seed: -5 must not wrap around.
unsigned long long seedArgument(const py::object& seed) {
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(seed.ptr()));
  if (!index) {
    PyErr_Clear();
    throw py::type_error("seed must be an integer");
  }
  const unsigned long long value = PyLong_AsUnsignedLongLong(index.ptr());
  if (value == ~0ULL && PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error("seed must be an integer in [0, 2^64), not " +
                          py::str(index).cast<std::string>());
  }
  return value;
}

/// omniloc.simulate's simulator keywords as simulatorConfig takes them: config a dict, a path
/// or a list of them; set a "PATH=VALUE", a list of them or a dict {PATH: value}.
SimulatorChoices simulatorChoices(const py::object& config, const py::object& sets,
                                  const py::object& sensors, const std::string& wheels,
                                  const std::string& noise, const py::object& seed) {
  SimulatorChoices c;
  c.config = configTree(config, c.config_source);
  if (py::isinstance<py::str>(sets)) {
    c.sets.push_back(sets.cast<std::string>());
  } else if (py::isinstance<py::dict>(sets)) {
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(sets)) {
      YAML::Emitter text;
      text << YAML::Flow << toYaml(value, py::str(key).cast<std::string>());
      c.sets.push_back(py::str(key).cast<std::string>() + "=" + text.c_str());
    }
  } else if (!sets.is_none()) {
    for (const py::handle item : sets) {
      c.sets.push_back(stringArgument(item, "set"));
    }
  }
  c.sensors = sensorList(sensors, "sensors").value_or("odometry");
  c.wheels = wheels;
  c.noise = noise;
  c.seed = seedArgument(seed);
  return c;
}

py::dict simulateRun(const std::string& scenario, const py::object& length,
                     const py::object& radius, const py::object& turns, const py::object& speed,
                     const std::string& direction, const py::object& waypoints,
                     const py::object& standstill, const py::object& duration,
                     const std::string& wheels, const py::object& sensors, const std::string& noise,
                     const py::object& seed, const py::object& config, const py::object& sets,
                     const py::object& out) {
  const KeywordSpelling keywords;
  const ScenarioSpec spec =
      scenarioSpec(scenarioChoices(scenario, length, radius, turns, speed, direction, waypoints,
                                   standstill, duration),
                   keywords);
  const SimulatorConfig c =
      simulatorConfig(simulatorChoices(config, sets, sensors, wheels, noise, seed), keywords);
  SimulatedRunFiles files;
  {
    const py::gil_scoped_release unlocked;
    files = simulateScenario(spec, c);
  }
  py::dict run = emptyRun();
  if (!out.is_none()) {
    const std::string dir = pathString(out, "out");
    {
      const py::gil_scoped_release unlocked;
      writeRunDirectory(dir, files);
    }
    run["dir"] = dir;
  }
  fillInfo(run, files.info, runYaml(files.info));
  const auto has = [&](const char* s) { return contains(files.info.sensors, s); };
  if (!files.run.odometry.empty()) {
    run["odometry"] = odometryArray(files.run.odometry, files.info.platform.moduleCount());
    run["groundtruth"] = posesArray(files.run.groundtruth);
  }
  if (has("gyro")) {
    run["gyro"] = gyroArray(files.gyro);
  }
  if (has("tracker") && !files.run.odometry.empty()) {
    run["tracker"] = trackerArray(files.tracker);
  }
  if (files.tracker_calibration) {
    run["tracker_calibration"] = fromYaml(io::trackerCalibrationToYaml(*files.tracker_calibration));
  }
  if (files.stereo) {
    run["landmarks"] = mapArray(files.stereo->surveyed_map);
    run["stereo"] = stereoArray(files.stereo->readings);
    run["stereo_truth"] = stereoArray(files.stereo->truth);
  }
  return run;
}

py::dict readRun(const py::object& run_dir) {
  const std::string dir_text = pathString(run_dir, "run_dir");
  const fs::path dir(dir_text);
  const io::RunInfo info = io::readRunInfo(dir_text);
  const YAML::Node yaml = io::loadYamlFile((dir / "run.yaml").string());
  py::dict run = emptyRun();
  run["dir"] = dir_text;
  fillInfo(run, info, yaml);
  const auto file = [&](const char* name) { return (dir / name).string(); };
  const auto present = [&](const char* name) { return fs::exists(dir / name); };
  if (info.odometry == "twist") {
    if (present("twist.csv")) {
      run["twist"] = twistArray(io::readTwist(file("twist.csv")));
    }
  } else if (present("odometry.csv")) {
    const int modules = info.platform.moduleCount();
    run["odometry"] = odometryArray(io::readOdometry(file("odometry.csv"), modules), modules);
  }
  if (present("gyro.csv")) {
    run["gyro"] = gyroArray(io::readGyro(file("gyro.csv")));
  }
  if (present("tracker.csv")) {
    run["tracker"] = trackerArray(io::readTracker(file("tracker.csv")));
  }
  if (present("landmark_obs.csv")) {
    run["landmark_obs"] = landmarkObsArray(io::readLandmarkObservations(file("landmark_obs.csv")));
  }
  if (present("landmarks.csv")) {
    run["landmarks"] = mapArray(LandmarkMap(io::readLandmarkMap(file("landmarks.csv"))));
  }
  if (present("stereo.csv")) {
    run["stereo"] = stereoArray(io::readStereoReadings(file("stereo.csv")));
  }
  if (present("stereo_truth.csv")) {
    run["stereo_truth"] = stereoArray(io::readStereoReadings(file("stereo_truth.csv")));
  }
  if (present("groundtruth.csv")) {
    run["groundtruth"] = posesArray(io::readGroundtruth(file("groundtruth.csv")));
  }
  if (present("tracker_calibration.yaml")) {
    const std::string path = file("tracker_calibration.yaml");
    io::readTrackerCalibration(path);  // checked as the estimator would read it
    run["tracker_calibration"] = fromYaml(io::loadYamlFile(path));
  }
  return run;
}

/// Estimate rows from t (N,), pose (N, 3) and covariance (N, 3, 3) or None (zeros: no NEES),
/// with the estimate file's rules: finite values, increasing time.
std::vector<EstimateRow> estimateRows(const py::object& t_arg, const py::object& pose_arg,
                                      const py::object& covariance_arg) {
  const DoubleArray t = floatArray(t_arg);
  if (!t || t.ndim() != 1) {
    throw py::value_error("estimate t: expected an array of shape (N,) [s]");
  }
  const py::ssize_t n = t.shape(0);
  const DoubleArray pose = table(pose_arg, "estimate pose", {"x", "y", "psi"});
  if (pose.shape(0) != n) {
    throw py::value_error("estimate pose: " + std::to_string(pose.shape(0)) + " rows for " +
                          std::to_string(n) + " times");
  }
  std::optional<DoubleArray> covariance;
  if (!covariance_arg.is_none()) {
    covariance = floatArray(covariance_arg);
    if (!*covariance || covariance->ndim() != 3 || covariance->shape(0) != n ||
        covariance->shape(1) != 3 || covariance->shape(2) != 3) {
      throw py::value_error("estimate covariance: expected an array of shape (" +
                            std::to_string(n) + ", 3, 3) over (x, y, psi)");
    }
  }
  std::vector<EstimateRow> rows(static_cast<std::size_t>(n));
  const auto tv = t.unchecked<1>();
  const auto pv = pose.unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    EstimateRow& row = rows[static_cast<std::size_t>(i)];
    row.t_s = tv(i);
    row.T_world_platform = Pose2(pv(i, 0), pv(i, 1), pv(i, 2));
    bool finite = std::isfinite(tv(i)) && std::isfinite(pv(i, 0)) && std::isfinite(pv(i, 1)) &&
                  std::isfinite(pv(i, 2));
    if (covariance) {
      const auto cv = covariance->unchecked<3>();
      for (py::ssize_t r = 0; r < 3; ++r) {
        for (py::ssize_t c = 0; c < 3; ++c) {
          row.covariance(r, c) = cv(i, r, c);
          finite = finite && std::isfinite(cv(i, r, c));
        }
      }
    }
    if (!finite) {
      throw py::value_error("estimate: row " + std::to_string(i) + ": non-finite value");
    }
    if (i > 0 && !(row.t_s > rows[static_cast<std::size_t>(i - 1)].t_s)) {
      throw py::value_error("estimate: row " + std::to_string(i) + " (t): time " +
                            io::formatNumber(row.t_s) + " does not increase");
    }
  }
  return rows;
}

std::vector<TimedPose> truthPoses(const py::object& truth) {
  const std::vector<std::string> columns{"t", "x", "y", "psi"};
  const DoubleArray a = table(truth, "truth", columns);
  rejectNonFinite(a, "truth", columns);
  requireIncreasingTime(a, "truth", "t", false);
  const auto r = a.unchecked<2>();
  std::vector<TimedPose> poses;
  poses.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    poses.push_back({r(i, 0), Pose2(r(i, 1), r(i, 2), r(i, 3))});
  }
  return poses;
}

py::dict evaluateArrays(const py::object& truth, const py::object& t, const py::object& pose,
                        const py::object& covariance, const py::object& max_truth_gap) {
  const std::vector<TimedPose> poses = truthPoses(truth);
  const std::vector<EstimateRow> rows = estimateRows(t, pose, covariance);
  std::optional<double> gap;
  if (!max_truth_gap.is_none()) {
    gap = numberArgument(max_truth_gap, "max_truth_gap");
  }
  const TrajectoryEvaluation e = evaluateTrajectory(poses, rows, gap);
  // The keys of `omniloc evaluate --json`.
  py::dict d;
  d["e_long"] = e.end_error.longitudinal_m;
  d["e_lat"] = e.end_error.lateral_m;
  d["e_psi"] = e.end_error.heading_rad;
  d["rmse_position"] = e.rmse_position_m;
  d["rmse_heading"] = e.rmse_heading_rad;
  d["nees_mean"] = e.nees_mean;
  d["rows_matched"] = e.rows_matched;
  d["rows_unmatched"] = e.rows_unmatched;
  d["nees_rows"] = e.nees_rows;
  return d;
}

}  // namespace

void registerRun(py::module_& m) {
  m.def("_simulate", &simulateRun, py::kw_only(), py::arg("scenario") = "circle",
        py::arg("length") = py::none(), py::arg("radius") = py::none(),
        py::arg("turns") = py::none(), py::arg("speed") = py::none(), py::arg("direction") = "ccw",
        py::arg("waypoints") = py::none(), py::arg("standstill") = py::none(),
        py::arg("duration") = py::none(), py::arg("wheels") = "iwc",
        py::arg("sensors") = py::none(), py::arg("noise") = "default", py::arg("seed") = 1,
        py::arg("config") = py::none(), py::arg("set") = py::none(), py::arg("out") = py::none(),
        "simulateScenario (the CLI's simulate); see omniloc.simulate.");
  m.def("_read_run", &readRun, py::arg("run_dir"), "A run directory as a dict of arrays.");
  m.def(
      "_read_estimate",
      [](const py::object& path) {
        return estimateRowsDict(io::readEstimate(pathString(path, "path")));
      },
      py::arg("path"), "An estimate file (omniloc's CSV) as a dict t, pose, covariance.");
  m.def(
      "_write_estimate",
      [](const py::object& path, const py::object& t, const py::object& pose,
         const py::object& covariance, const std::string& format) {
        io::writeEstimate(pathString(path, "path"), estimateRows(t, pose, covariance),
                          io::parseEstimateFormat(format));
      },
      py::arg("path"), py::arg("t"), py::arg("pose"), py::arg("covariance"),
      py::arg("format") = "csv", "Writes an estimate file (csv or tum).");
  m.def("_evaluate", &evaluateArrays, py::kw_only(), py::arg("truth"), py::arg("t"),
        py::arg("pose"), py::arg("covariance") = py::none(), py::arg("max_truth_gap") = py::none(),
        "evaluateTrajectory; see omniloc.evaluate.");
}

}  // namespace omniloc::python
