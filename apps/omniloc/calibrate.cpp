// `omniloc calibrate WHAT INPUTS...`: the thesis's Chapter 3 procedures as tools. Each prints a
// report laid out like the thesis's tables, writes an estimator YAML (--out) that
// `omniloc estimate --config` reads, and with --json prints one JSON object.

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "omniloc/calibration/camera_calibration.hpp"
#include "omniloc/calibration/landmark_sensor_calibration.hpp"
#include "omniloc/calibration/tracker_delay.hpp"
#include "omniloc/calibration/twist_calibration.hpp"
#include "omniloc/commands.hpp"
#include "omniloc/experiments/calibration_runs.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/io/yaml_file.hpp"
#include "omniloc/json_output.hpp"
#include "omniloc/sim/camera_pattern.hpp"
#include "omniloc/vision/image_files.hpp"
#include "omniloc/vision/pattern_extraction.hpp"

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

/// For the report people read: four significant digits.
std::string readable(double v) {
  return std::isfinite(v) ? io::formatForReading(v) : "n/a";
}

std::string line(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string line(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

struct Output {
  YAML::Node yaml{YAML::NodeType::Map};
  Json json = Json::object();
  std::string report;  ///< markdown
};

void requireInputs(const CalibrateOptions& o, std::size_t at_least, const char* what) {
  if (o.inputs.size() < at_least) {
    throw UsageError("calibrate " + o.what + ": needs at least " + std::to_string(at_least) + " " +
                     what + ", got " + std::to_string(o.inputs.size()));
  }
}

Output calibrateOdometryRuns(const CalibrateOptions& o) {
  requireInputs(o, 2, "run directories");
  std::optional<KinematicsMethod> kinematics;
  if (!o.kinematics.empty()) {
    kinematics = parseKinematicsMethod(o.kinematics);
  }
  std::vector<OdometryRun> runs;
  int modules = 4;
  for (const std::string& dir : o.inputs) {
    runs.push_back(odometryRunFromDirectory(dir, kinematics));
    modules = io::readRunInfo(dir).platform.moduleCount();
  }
  const OdometryCalibration c = calibrateOdometry(runs, modules);
  Output out;
  std::ostringstream r;
  r << "# Odometry calibration (thesis Tables 3.1, 3.2)\n\n"
    << "End-pose errors, true minus dead reckoning, in the platform frame (Appendix A).\n\n"
    << "| series | runs | axis | mean | variance | std | m2 | Vo from axis |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (const OdometrySeriesResult& s : c.series) {
    const ErrorMoments* m[] = {&s.e_long, &s.e_lat, &s.e_psi};
    const char* axis[] = {"e_long [m]", "e_lat [m]", "e_psi [rad]"};
    for (int a = 0; a < 3; ++a) {
      r << line("| %s | %d | %s | %.4g | %.4g | %.4g | %.4g | %.4g |\n", s.series.c_str(), s.runs,
                axis[a], m[a]->mean, m[a]->variance, m[a]->std, m[a]->m2, s.Vo_axis(a));
    }
  }
  r << "\nMeasured m2 against the model's variance: diagonal model (3.5) with Vo = "
    << readable(c.Vo)
    << ", and the correlated model fitted to all axes (Vo = " << readable(c.Vo_correlated)
    << ", wheel correlation rho = " << readable(c.wheel_correlation) << ").\n\n"
    << "| series | axis | measured m2 | diagonal model | ratio | correlated model | ratio |\n"
       "|---|---|---|---|---|---|---|\n";
  for (const OdometrySeriesResult& s : c.series) {
    const char* axis[] = {"long", "lat", "psi"};
    for (int a = 0; a < 3; ++a) {
      r << line("| %s | %s | %.4g | %.4g | %.3g | %.4g | %.3g |\n", s.series.c_str(), axis[a],
                s.measured_m2(a), s.model_independent(a), s.model_independent(a) / s.measured_m2(a),
                s.model_correlated(a), s.model_correlated(a) / s.measured_m2(a));
    }
  }
  r << "\nVo pooled over all runs: from e_long " << readable(c.Vo_long) << ", from e_lat "
    << readable(c.Vo_lat) << ", from e_psi " << readable(c.Vo_psi)
    << " m^2/m. The thesis chose the lateral value; so does this tool.\n";
  out.report = r.str();
  const bool correlated = o.model == "correlated";
  if (!correlated && o.model != "independent") {
    throw UsageError("--model must be independent or correlated");
  }
  out.yaml["odometry"]["variance_basis"] = correlated ? c.Vo_correlated : c.Vo;
  out.yaml["odometry"]["wheel_correlation"] = correlated ? c.wheel_correlation : 0.0;
  out.json = {{"Vo", jsonNumber(c.Vo)},
              {"Vo_long", jsonNumber(c.Vo_long)},
              {"Vo_lat", jsonNumber(c.Vo_lat)},
              {"Vo_psi", jsonNumber(c.Vo_psi)},
              {"Vo_correlated", jsonNumber(c.Vo_correlated)},
              {"wheel_correlation", jsonNumber(c.wheel_correlation)},
              {"runs", runs.size()}};
  return out;
}

Output calibrateGyroStaticLog(const CalibrateOptions& o) {
  requireInputs(o, 1, "run directory");
  std::vector<GyroSample> samples = io::readGyro((fs::path(o.inputs[0]) / "gyro.csv").string());
  const GyroStaticCalibration c = calibrateGyroStatic(samples, o.segment_s, o.warmup_s);
  Output out;
  std::ostringstream r;
  r << "# Gyro standstill (thesis eq. 3.17)\n\nOmega = alpha + beta t + eps per segment of "
    << readable(o.segment_s) << " s after a warm-up of " << readable(o.warmup_s)
    << " s; dt_g = " << readable(c.sample_interval_s)
    << " s.\n\n| segment | start [s] | samples | alpha [deg/h] | "
       "beta [deg/h^2] | sigma^2 [(rad/s)^2] |\n|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < c.segments.size(); ++k) {
    const GyroSegment& s = c.segments[k];
    r << line("| %zu | %.0f | %zu | %.2f | %.3g | %.4g |\n", k + 1, s.t_start_s, s.samples,
              radToDeg(s.alpha_radps) * 3600.0, radToDeg(s.beta_radps2) * 3600.0 * 3600.0,
              s.sigma2);
  }
  r << "\nDrift " << readable(radToDeg(c.drift_radps) * 3600.0) << " deg/h ("
    << readable(c.drift_radps)
    << " rad/s); Vdot_g = sigma^2 dt_g = " << readable(c.time_variance_rad2_per_s) << " rad^2/s.\n";
  out.report = r.str();
  out.yaml["gyro"]["drift"] = c.drift_radps;
  out.yaml["gyro"]["time_variance"] = c.time_variance_rad2_per_s;
  out.json = {{"drift", jsonNumber(c.drift_radps)},
              {"time_variance", jsonNumber(c.time_variance_rad2_per_s)},
              {"segments", c.segments.size()}};
  return out;
}

GyroScaleCalibration gyroTurns(const CalibrateOptions& o, double time_variance, int min_runs) {
  std::vector<GyroTurn> turns;
  for (const std::string& dir : o.inputs) {
    turns.push_back(gyroTurnFromDirectory(dir));
  }
  return calibrateGyroScale(turns, time_variance, min_runs);
}

Output calibrateGyroScaleRuns(const CalibrateOptions& o) {
  requireInputs(o, 1, "circle run");
  const GyroScaleCalibration c = gyroTurns(o, GyroParameters{}.time_variance_rad2_per_s, 1);
  Output out;
  std::ostringstream r;
  r << "# Gyro scale (thesis eq. 3.18, Table 3.3)\n\nKg = gyro heading change (drift removed, "
       "drift from the standstill before each run) / true heading change.\n\n"
       "| series | runs | Kg mean | Kg std |\n|---|---|---|---|\n";
  for (const GyroScaleSeries& s : c.series) {
    r << line("| %s | %d | %.5f | %.2g |\n", s.label.c_str(), s.runs, s.mean_scale, s.std_scale);
  }
  r << "\nKg = " << readable(c.scale)
    << ", correction factor CF = 1/Kg = " << readable(c.correction_factor) << ".\n";
  out.report = r.str();
  out.yaml["gyro"]["scale"] = c.scale;
  out.json = {{"scale", jsonNumber(c.scale)},
              {"correction_factor", jsonNumber(c.correction_factor)}};
  return out;
}

Output calibrateGyroNoiseRuns(const CalibrateOptions& o, const io::EstimatorConfig& config) {
  requireInputs(o, 2, "circle runs");
  const double vdot = config.fusion.gyro.time_variance_rad2_per_s;
  const GyroScaleCalibration c = gyroTurns(o, vdot, 2);
  bool any = false;
  for (const GyroScaleSeries& s : c.series) {
    any = any || s.runs >= 2;
  }
  if (!any) {
    throw std::invalid_argument(
        "calibrate gyro-noise: every series has a single run; a variance "
        "needs at least 2 runs of one direction and yaw rate");
  }
  Output out;
  std::ostringstream r;
  r << "# Gyro rate noise (thesis eqs. 3.19-3.20, Table 3.4)\n\nEnd-heading error of the gyro "
       "alone, scale corrected by each series' mean Kg; Vbar_g = (V_g - Vdot_g (T + T^2 / "
       "T_standstill)) / |dpsi| with Vdot_g = "
    << readable(vdot)
    << " rad^2/s.\n\n| series | runs | mean [rad] | variance | std [rad] | Vbar_g |\n"
       "|---|---|---|---|---|---|\n";
  for (const GyroScaleSeries& s : c.series) {
    r << line("| %s | %d | %.4g | %.4g | %.4g | %.4g |\n", s.label.c_str(), s.runs,
              s.mean_heading_error_rad, s.heading_error_variance, s.heading_error_std,
              s.rate_variance_rad2_per_rad);
  }
  r << "\nVbar_g = " << readable(c.rate_variance_rad2_per_rad) << " rad^2/rad.\n";
  out.report = r.str();
  out.yaml["gyro"]["rate_variance"] = c.rate_variance_rad2_per_rad;
  out.json = {{"rate_variance", jsonNumber(c.rate_variance_rad2_per_rad)}};
  return out;
}

Output calibrateTrackerSurvey(const CalibrateOptions& o) {
  requireInputs(o, 1, "survey run directory");
  const io::SurveyFile survey = io::readSurvey((fs::path(o.inputs[0]) / "survey.csv").string());
  TrackerSurveyCalibration c =
      calibrateTrackerSurvey(survey.xs, survey.ys, survey.grid_points, survey.check_points);
  if (o.survey_rate_hz > 0.0) {
    c.noise_correlation_time_s =
        noiseCorrelationTime(c.noise_lag1_correlation, c.noise_pairs, 1.0 / o.survey_rate_hz);
  }
  Output out;
  std::ostringstream r;
  r << "# Tracker calibration table (thesis 3.3)\n\n"
    << survey.xs.size() << " x " << survey.ys.size() << " grid, " << survey.check_points.size()
    << " check points. RMS error of the readings: raw " << readable(c.rms_raw_m) << " m, corrected "
    << readable(c.rms_corrected_m) << " m; residual systematic error per axis "
    << readable(c.residual_std_m) << " m; survey placement error per axis "
    << readable(c.placement_std_m) << " m. The noise correlates by "
    << readable(c.noise_lag1_correlation) << " from one reading to the next ("
    << (o.survey_rate_hz > 0.0 ? "correlation time " + readable(c.noise_correlation_time_s) + " s"
                               : std::string("give --survey-rate for its correlation time"))
    << ").\n\nResidual error map (mean corrected reading minus true position at each check "
       "point, mm):\n\n| x [m] | y [m] | dx [mm] | dy [mm] |\n|---|---|---|---|\n";
  for (std::size_t k = 0; k < c.check_residuals.size(); ++k) {
    r << line("| %.2f | %.2f | %.2f | %.2f |\n", survey.check_points[k].p_true.x(),
              survey.check_points[k].p_true.y(), c.check_residuals[k].x() * 1e3,
              c.check_residuals[k].y() * 1e3);
  }
  out.report = r.str();
  out.yaml["tracker"]["calibration"] = io::trackerCalibrationToYaml(c);
  out.json = {{"rms_raw", jsonNumber(c.rms_raw_m)},
              {"rms_corrected", jsonNumber(c.rms_corrected_m)},
              {"residual_std", jsonNumber(c.residual_std_m)},
              {"placement_std", jsonNumber(c.placement_std_m)},
              {"noise_lag1_correlation", jsonNumber(c.noise_lag1_correlation)},
              {"noise_correlation_time", jsonNumber(c.noise_correlation_time_s)}};
  return out;
}

Output calibrateTrackerDelayRun(const CalibrateOptions& o, const io::EstimatorConfig& config) {
  requireInputs(o, 1, "run directory with odometry, gyro and tracker");
  const fs::path dir(o.inputs[0]);
  const io::RunInfo info = io::readRunInfo(dir.string());
  RunSamples samples;
  samples.odometry = io::readOdometry((dir / "odometry.csv").string(), info.platform.moduleCount());
  samples.gyro = io::readGyro((dir / "gyro.csv").string());
  samples.tracker = io::readTracker((dir / "tracker.csv").string());
  const std::optional<TrackerCalibration> table = loadTrackerCalibration(dir.string(), config);
  const TrackerDelayEstimate d =
      trackerDelayFromRun(info, samples, table, o.delay_min_s, o.delay_max_s);
  Output out;
  std::ostringstream r;
  r << "# Tracker delay\n\nThe calibrated tracker track aligned with the odometry + gyro dead "
       "reckoning around each start and stop of the platform, under the best similarity "
       "transform per window (which absorbs drift, heading and scale errors); tau scanned over ["
    << readable(o.delay_min_s) << ", " << readable(o.delay_max_s)
    << "] s: tau = " << readable(d.delay_s) << " s (" << d.windows_used << " windows, "
    << d.fixes_used << " fixes, RMS residual " << readable(d.rms_residual_m) << " m).\n";
  out.report = r.str();
  out.yaml["tracker"]["delay"] = d.delay_s;
  out.json = {{"delay", jsonNumber(d.delay_s)}};
  return out;
}

Output calibrateTwistRuns(const CalibrateOptions& o) {
  requireInputs(o, 1, "run directories with twist.csv and groundtruth.csv");
  std::vector<TwistRun> runs;
  for (const std::string& input : o.inputs) {
    const fs::path dir(input);
    runs.push_back({io::readTwist((dir / "twist.csv").string()),
                    io::readGroundtruth((dir / "groundtruth.csv").string())});
  }
  TwistCalibrationOptions options;
  options.window_s = o.window_s;
  options.latency_min_s = o.latency_min_s;
  options.latency_max_s = o.latency_max_s;
  const TwistCalibration c = calibrateTwist(runs, options);
  const TwistParameters& p = c.parameters;
  Output out;
  std::ostringstream r;
  r << "# Twist odometry\n\nThe logged twist integrated over " << c.windows << " windows of "
    << readable(o.window_s) << " s (" << runs.size()
    << " runs) against the ground truth's increments over the same windows.\n\n"
    << "- latency " << readable(p.latency_s)
    << " s (the log's stamp plus this is the motion's time; scanned over ["
    << readable(o.latency_min_s) << ", " << readable(o.latency_max_s)
    << "] s for the smallest heading residual); one run's against the pooled, std "
    << readable(p.latency_std_s) << " s (0 with one run)\n"
    << "- scale: linear " << readable(p.scale_linear) << ", angular " << readable(p.scale_angular)
    << " (true = scale x logged); one run's angular scale against the pooled, std "
    << readable(p.scale_angular_std) << " (relative; 0 with one run)\n"
    << "- variance per window: long " << readable(p.noise.variance_long_m2_per_m) << " m^2/m, lat "
    << readable(p.noise.variance_lat_m2_per_m) << " m^2/m, heading "
    << readable(p.noise.variance_heading_per_rad) << " rad^2/rad + "
    << readable(p.noise.variance_heading_per_m) << " rad^2/m\n"
    << "- residual per window at the fit: heading " << readable(c.rms_heading_rad)
    << " rad RMS, forward " << readable(c.rms_forward_m) << " m RMS\n";
  out.report = r.str();
  out.yaml["twist"] = io::twistParametersToYaml(p);
  out.json = {{"scale_linear", jsonNumber(p.scale_linear)},
              {"scale_angular", jsonNumber(p.scale_angular)},
              {"scale_angular_std", jsonNumber(p.scale_angular_std)},
              {"latency", jsonNumber(p.latency_s)},
              {"variance_long", jsonNumber(p.noise.variance_long_m2_per_m)},
              {"variance_lat", jsonNumber(p.noise.variance_lat_m2_per_m)},
              {"variance_heading_per_rad", jsonNumber(p.noise.variance_heading_per_rad)},
              {"variance_heading_per_m", jsonNumber(p.noise.variance_heading_per_m)},
              {"rms_heading", jsonNumber(c.rms_heading_rad)},
              {"windows", c.windows}};
  return out;
}

Output calibrateLandmarkSensorRuns(const CalibrateOptions& o) {
  requireInputs(o, 1, "run directories with landmarks.csv, landmark_obs.csv and groundtruth.csv");
  std::vector<LandmarkRun> runs;
  std::optional<LandmarkMap> map;
  Pose2 mount;
  for (const std::string& input : o.inputs) {
    const fs::path dir(input);
    const io::RunInfo info = io::readRunInfo(dir.string());
    if (!map) {
      map = LandmarkMap(io::readLandmarkMap((dir / "landmarks.csv").string()));
      mount = info.landmark_sensor.value_or(RangeBearingSensor{}).T_platform_sensor;
    }
    runs.push_back({io::readLandmarkObservations((dir / "landmark_obs.csv").string()),
                    io::readGroundtruth((dir / "groundtruth.csv").string())});
  }
  const LandmarkSensorCalibration c = calibrateLandmarkSensor(runs, *map, mount);
  const RangeBearingSensor& s = c.sensor;
  Output out;
  std::ostringstream r;
  r << "# Landmark sensor\n\n"
    << c.sightings << " sightings of mapped landmarks (" << runs.size()
    << " runs; the map and the mount of the first) against the ground truth at "
    << "their time less the delay; spreads within 5 robust stds (1.4826 x MAD) of the median.\n\n"
    << "- delay " << readable(s.delay_s)
    << " s (the smallest bearing spread; the truth's time = the stamp - delay)\n"
    << "- bearing std " << readable(s.bearing_std_rad) << " rad (median residual "
    << readable(c.bearing_bias_rad) << " rad, not corrected)\n"
    << "- range std sqrt(" << readable(s.range_std_m) << "^2 + (" << readable(s.range_std_per_m)
    << " r)^2) m (median residual " << readable(c.range_bias_m) << " m, not corrected)\n\n"
    << "| range (RMS in the bin) [m] | std [m] | sightings |\n|---|---|---|\n";
  for (const LandmarkSensorCalibration::RangeBin& b : c.range_bins) {
    r << "| " << readable(b.range_m) << " | " << readable(b.std_m) << " | " << b.count << " |\n";
  }
  out.report = r.str();
  YAML::Node sensor;
  sensor["range_std"] = s.range_std_m;
  sensor["range_std_per_m"] = s.range_std_per_m;
  sensor["bearing_std"] = s.bearing_std_rad;
  sensor["delay"] = s.delay_s;
  out.yaml["landmark_sensor"] = sensor;
  out.json = {{"delay", jsonNumber(s.delay_s)},
              {"range_std", jsonNumber(s.range_std_m)},
              {"range_std_per_m", jsonNumber(s.range_std_per_m)},
              {"bearing_std", jsonNumber(s.bearing_std_rad)},
              {"bearing_bias", jsonNumber(c.bearing_bias_rad)},
              {"range_bias", jsonNumber(c.range_bias_m)},
              {"sightings", c.sightings}};
  return out;
}

/// A YAML flow list of numbers, as the estimator's config writes corrections.
YAML::Node flowList(std::initializer_list<double> values) {
  YAML::Node node(YAML::NodeType::Sequence);
  for (double v : values) {
    node.push_back(v);
  }
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

/// A correction as the JSON gives it: [a2, a1, a0].
Json jsonCorrection(const PixelCorrection& c) {
  return Json::array({jsonNumber(c.a2), jsonNumber(c.a1), jsonNumber(c.a0)});
}

/// The file a run directory lists the calibration session's images in (stereo_frames.csv's
/// format).
constexpr const char* kPatternFramesFile = "pattern_frames.csv";

/// --pattern FILE: `markers:`, a list of [x, y, z] in the camera frame [m], and optionally
/// `disk_radius:` [m] (docs/stereo-camera.md). Without a file, defaultCameraPattern().
CameraPattern cameraPatternFromYaml(const std::string& path) {
  CameraPattern pattern;
  if (path.empty()) {
    return defaultCameraPattern();
  }
  const YAML::Node root = io::loadYamlFile(path);
  if (!root.IsMap()) {
    throw io::ConfigError(path, io::yamlLine(root, root), "markers",
                          "the pattern file must be a map with 'markers:'");
  }
  for (const auto& entry : root) {
    // loadYamlFile refuses a key that is no name (a list, a mapping, null).
    const std::string key = entry.first.Scalar();
    if (key != "markers" && key != "disk_radius") {
      throw io::ConfigError(path, io::yamlLine(root, entry.first), key,
                            "unknown key (known: disk_radius, markers)");
    }
  }
  const YAML::Node markers = root["markers"];
  if (!markers || !markers.IsSequence() || markers.size() == 0) {
    throw io::ConfigError(path, io::yamlKeyLine(root, "markers"), "markers",
                          "expected a list of [x, y, z] [m]");
  }
  for (std::size_t k = 0; k < markers.size(); ++k) {
    const std::string key = "markers[" + std::to_string(k) + "]";
    const YAML::Node m = markers[k];
    const int line = io::yamlLine(root, m);
    if (!m.IsSequence() || m.size() != 3) {
      throw io::ConfigError(path, line, key, "expected [x, y, z] [m]");
    }
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) {
      try {
        p[i] = m[static_cast<std::size_t>(i)].as<double>();
      } catch (const YAML::Exception&) {
        throw io::ConfigError(path, line, key, "expected three numbers [x, y, z] [m]");
      }
    }
    if (!p.allFinite() || !(p.x() > 0.0)) {
      throw io::ConfigError(path, line, key, "must be finite, with x (the depth) > 0");
    }
    pattern.markers_camera.push_back(p);
  }
  if (const YAML::Node radius = root["disk_radius"]) {
    const int line = io::yamlKeyLine(root, "disk_radius");
    try {
      pattern.disk_radius_m = radius.as<double>();
    } catch (const YAML::Exception&) {
      throw io::ConfigError(path, line, "disk_radius", "expected a number [m]");
    }
    if (!(pattern.disk_radius_m > 0.0) || !std::isfinite(pattern.disk_radius_m)) {
      throw io::ConfigError(path, line, "disk_radius", "must be > 0 [m]");
    }
  }
  return pattern;
}

/// One input of `calibrate camera` and what became of its frames.
struct PatternSource {
  static PatternSource readings(const std::string& path) {
    PatternSource source;
    source.recording = io::readCameraPattern(path);
    return source;
  }

  CameraPatternRecording recording;
  bool images = false;
  int frames_used = 0;
  int frames_skipped = 0;
  std::vector<std::string> skipped;  ///< "frame N: why", for the report
};

/// The pattern's readings extracted from the images listed in `frames_file` (names relative to
/// its folder). A frame that does not show every marker is skipped and counted; none usable
/// is an error naming the file.
PatternSource patternFromImages(const fs::path& frames_file, const StereoCamera& nominal,
                                const CameraPattern& pattern) {
  const fs::path run = frames_file.parent_path();
  const std::vector<io::StereoFrameFiles> frames = io::readStereoFrames(frames_file.string());
  const vision::ExtractionConfig config = vision::patternExtractionConfig(pattern.disk_radius_m);
  const int width = nominal.intrinsics.width_px;
  const int height = nominal.intrinsics.height_px;
  PatternSource source;
  source.images = true;
  for (const io::StereoFrameFiles& f : frames) {
    const GreyImage left = vision::readGreyImage((run / f.left_file).string(), width, height);
    const GreyImage right = vision::readGreyImage((run / f.right_file).string(), width, height);
    vision::PatternFrame frame =
        vision::extractPatternFrame(left, right, nominal, pattern.markers_camera, f.frame, config);
    if (frame.readings.empty()) {
      ++source.frames_skipped;
      source.skipped.push_back("frame " + std::to_string(f.frame) + ": " + frame.skipped_because);
      continue;
    }
    ++source.frames_used;
    source.recording.insert(source.recording.end(), frame.readings.begin(), frame.readings.end());
  }
  if (source.frames_used == 0) {
    std::string why;
    for (std::size_t k = 0; k < source.skipped.size() && k < 3; ++k) {
      why += (k > 0 ? "; " : "") + source.skipped[k];
    }
    throw io::InputError(frames_file.string(), 0, 0, "",
                         "none of its " + std::to_string(frames.size()) +
                             " frames shows the pattern's " +
                             std::to_string(pattern.markers_camera.size()) + " markers" +
                             (why.empty() ? std::string() : " (" + why + ")"));
  }
  return source;
}

/// A run directory gives its camera_pattern.csv (the readings), or with --from-images or
/// without that file its pattern_frames.csv (the images); a file is read as what its name says
/// (pattern_frames.csv, or with --from-images: a frames list; else a readings file).
PatternSource patternSource(const std::string& input, bool from_images, const StereoCamera& nominal,
                            const CameraPattern& pattern) {
  fs::path frames_file;
  if (fs::is_directory(input)) {
    const fs::path readings = fs::path(input) / io::kCameraPatternFile;
    frames_file = fs::path(input) / kPatternFramesFile;
    if (!from_images && fs::exists(readings)) {
      return PatternSource::readings(readings.string());
    }
    if (!fs::exists(frames_file)) {
      throw io::InputError(
          input, 0, 0, "",
          from_images
              ? std::string("no ") + kPatternFramesFile + " (--from-images)"
              : std::string("neither ") + io::kCameraPatternFile + " nor " + kPatternFramesFile);
    }
  } else if (from_images || fs::path(input).filename() == kPatternFramesFile) {
    frames_file = input;
  } else {
    return PatternSource::readings(input);
  }
  return patternFromImages(frames_file, nominal, pattern);
}

Output calibrateCameraPatterns(const CalibrateOptions& o, const io::EstimatorConfig& config) {
  requireInputs(o, 1,
                "run directories with camera_pattern.csv or pattern_frames.csv (or those files)");
  // The head's nominal geometry gives each marker's pinhole column: the config's stereo
  // section (image_size, pixel_size, focal_length, baseline, principal_point), else defaults.
  // Its lens maps, row band and disparity limits are also what the extractor knows of the head
  // before this calibration.
  StereoCamera nominal;
  io::applyStereoSection(config, nominal);
  validate(nominal);
  const CameraPattern pattern = cameraPatternFromYaml(o.pattern);
  std::vector<CameraPatternRecording> recordings;
  int images = 0;
  int frames_used = 0;
  int frames_skipped = 0;
  std::vector<std::string> skipped;
  for (const std::string& input : o.inputs) {
    PatternSource source = patternSource(input, o.from_images, nominal, pattern);
    images += source.images ? 1 : 0;
    frames_used += source.frames_used;
    frames_skipped += source.frames_skipped;
    for (const std::string& why : source.skipped) {
      skipped.push_back(input + ": " + why);
    }
    recordings.push_back(std::move(source.recording));
  }
  if (!o.pattern.empty() && images == 0) {
    throw UsageError(
        "--pattern gives the markers of pattern images; camera_pattern.csv carries its own "
        "positions (add --from-images to calibrate from the run's pattern_frames.csv)");
  }
  const int readings_inputs = static_cast<int>(o.inputs.size()) - images;
  const std::string source_name = images == 0            ? "readings"
                                  : readings_inputs == 0 ? "images"
                                                         : "images+readings";
  const CameraCalibration c = calibrateCamera(recordings, nominal.intrinsics);
  Output out;
  std::ostringstream r;
  r << "# Camera calibration (thesis 5.6.1)\n\n";
  if (images > 0) {
    r << "From the pattern's images (" << images << " of " << o.inputs.size()
      << " inputs): " << frames_used << " frames used, " << frames_skipped << " skipped"
      << (skipped.empty() ? "" : ":") << "\n";
    for (const std::string& why : skipped) {
      r << "- " << why << "\n";
    }
    r << "\n";
  }
  r << c.markers << " markers (" << recordings.size() << " recordings), at least " << c.min_frames
    << " frames each. Per camera, the mean reading u of each marker fitted on its pinhole column "
       "u_p by least squares, u = a2 u_p^2 + a1 u_p + a0; its inverse corrects every raw reading."
       "\n\n| camera | a2 [1/px] | a1 | a0 [px] | max residual [px] | rms residual [px] | "
       "image noise V [px^2] | largest marker's V [px^2] |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, fit] :
       {std::pair<const char*, const PixelCorrectionFit*>{"left", &c.left}, {"right", &c.right}}) {
    r << line("| %s | %.5g | %.6g | %.5g | %.4f | %.4f | %.4g | %.4g |\n", name, fit->correction.a2,
              fit->correction.a1, fit->correction.a0, fit->max_residual_px, fit->rms_residual_px,
              fit->pixel_variance_px2, fit->max_marker_variance_px2);
  }
  r << "\nLargest relative depth error of a marker triangulated from its mean readings: "
    << readable(100.0 * c.max_depth_error_raw) << " % uncorrected, "
    << readable(100.0 * c.max_depth_error_corrected)
    << " % corrected.\n\npixel_variance in the YAML is the measured image noise; the thesis "
       "used 1 px^2 in (5.4) to cover the systematic error a quadratic leaves.\n";
  out.report = r.str();
  out.yaml["stereo"]["left_correction"] =
      flowList({c.left.correction.a2, c.left.correction.a1, c.left.correction.a0});
  out.yaml["stereo"]["right_correction"] =
      flowList({c.right.correction.a2, c.right.correction.a1, c.right.correction.a0});
  out.yaml["stereo"]["pixel_variance"] =
      flowList({c.left.pixel_variance_px2, c.right.pixel_variance_px2});
  out.json = {
      {"left", jsonCorrection(c.left.correction)},
      {"right", jsonCorrection(c.right.correction)},
      {"max_residual_px", jsonNumber(c.max_residual_px)},
      {"max_residual_left_px", jsonNumber(c.left.max_residual_px)},
      {"max_residual_right_px", jsonNumber(c.right.max_residual_px)},
      {"pixel_variance", jsonNumbers({c.left.pixel_variance_px2, c.right.pixel_variance_px2})},
      {"max_depth_error_raw", jsonNumber(c.max_depth_error_raw)},
      {"max_depth_error_corrected", jsonNumber(c.max_depth_error_corrected)},
      {"markers", c.markers},
      {"frames", c.min_frames},
      {"readings", c.readings},
      {"source", source_name},
      {"frames_used", frames_used},
      {"frames_skipped", frames_skipped}};
  return out;
}

}  // namespace

int runCalibrate(const CalibrateOptions& o) {
  try {
    io::EstimatorConfig config;
    if (!o.config.empty()) {
      config = io::estimatorConfigFromYaml(io::loadYamlFile(o.config), o.config);
    }
    Output out;
    if (o.what == "odometry") {
      out = calibrateOdometryRuns(o);
    } else if (o.what == "gyro-static") {
      out = calibrateGyroStaticLog(o);
    } else if (o.what == "gyro-scale") {
      out = calibrateGyroScaleRuns(o);
    } else if (o.what == "gyro-noise") {
      out = calibrateGyroNoiseRuns(o, config);
    } else if (o.what == "tracker") {
      out = calibrateTrackerSurvey(o);
    } else if (o.what == "tracker-delay") {
      out = calibrateTrackerDelayRun(o, config);
    } else if (o.what == "twist") {
      out = calibrateTwistRuns(o);
    } else if (o.what == "landmark-sensor") {
      out = calibrateLandmarkSensorRuns(o);
    } else if (o.what == "camera") {
      out = calibrateCameraPatterns(o, config);
    } else {
      throw UsageError("unknown calibration '" + o.what +
                       "' (odometry, gyro-static, gyro-scale, gyro-noise, tracker, "
                       "tracker-delay, twist, landmark-sensor, camera)");
    }
    YAML::Emitter emitter;
    emitter << YAML::Comment("omniloc calibrate " + o.what + ": read by omniloc estimate --config")
            << out.yaml;
    io::writeFileAtomically(o.out, std::string(emitter.c_str()) + "\n");
    if (!o.report.empty()) {
      io::writeFileAtomically(o.report, out.report);
    }
    if (o.json) {
      std::cout << jsonLine(out.json) << "\n";
    } else {
      std::cout << out.report;
    }
    std::cerr << "omniloc calibrate " << o.what << " -> " << o.out << "\n";
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return kUsageErrorStatus;
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return kInputErrorStatus;
  }
}

}  // namespace omniloc::cli
