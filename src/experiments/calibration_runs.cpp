#include "omniloc/experiments/calibration_runs.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"

namespace omniloc {

namespace fs = std::filesystem;

namespace {

/// A scalar of run.yaml as text; numbers in their shortest form (0.2, not 0.20000000000000001).
std::string scalar(const YAML::Node& node, const char* key) {
  if (!node || !node[key]) {
    return {};
  }
  try {
    return io::formatNumber(node[key].as<double>());
  } catch (const YAML::Exception&) {
    return node[key].as<std::string>();
  }
}

Pose2 measuredEndPose(const std::string& run_dir) {
  const fs::path end_pose = fs::path(run_dir) / "end_pose.csv";
  if (fs::exists(end_pose)) {
    const io::CsvTable t = io::readCsv(end_pose.string());
    io::requireHeader(t, {"x", "y", "psi"});
    if (t.rows.size() != 1) {
      throw io::InputError(end_pose.string(), 2, 1, "x", "expected exactly one end pose row");
    }
    return {t.rows[0][0], t.rows[0][1], t.rows[0][2]};
  }
  const std::vector<TimedPose> truth =
      io::readGroundtruth((fs::path(run_dir) / "groundtruth.csv").string());
  if (truth.empty()) {
    throw std::invalid_argument(run_dir + ": groundtruth.csv has no rows");
  }
  return truth.back().T_world_platform;
}

/// Whether any wheel turned between two readings: the motion starts and stops these tools need.
bool wheelsTurned(const OdometrySample& previous, const OdometrySample& current) {
  for (int i = 0; i < current.module_count; ++i) {
    if (current.drive_rad[i] != previous.drive_rad[i]) {
      return true;
    }
  }
  return false;
}

double pathLength(const std::vector<EstimateRow>& rows) {
  double s = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    s += (rows[k].T_world_platform.translation() - rows[k - 1].T_world_platform.translation())
             .norm();
  }
  return s;
}

}  // namespace

std::string seriesLabel(const io::RunInfo& info) {
  const YAML::Node scenario = info.extra ? info.extra["scenario"] : YAML::Node();
  if (!scenario || !scenario["kind"]) {
    return "recorded";
  }
  std::ostringstream label;
  const std::string kind = scalar(scenario, "kind");
  label << kind;
  if (kind == "straight") {
    label << " " << scalar(scenario, "length") << " m";
  } else if (kind == "circle") {
    label << " R " << scalar(scenario, "radius") << " m " << scalar(scenario, "direction");
  }
  label << " at " << scalar(scenario, "speed") << " m/s";
  if (info.extra["wheels"]) {
    label << " " << info.extra["wheels"].as<std::string>();
  }
  return label.str();
}

OdometryRun odometryRunFromDirectory(const std::string& run_dir,
                                     std::optional<KinematicsMethod> kinematics) {
  const io::RunInfo info = io::readRunInfo(run_dir);
  const std::vector<OdometrySample> samples = io::readOdometry(
      (fs::path(run_dir) / "odometry.csv").string(), info.platform.moduleCount());
  return odometryRun(info, samples, measuredEndPose(run_dir), kinematics, run_dir);
}

OdometryRun odometryRun(const io::RunInfo& info, const std::vector<OdometrySample>& samples,
                        const Pose2& measured_end_pose, std::optional<KinematicsMethod> kinematics,
                        const std::string& source) {
  EstimateOptions options;
  options.kinematics = kinematics;
  options.initial_pose = info.initial_pose;
  options.odometry = {1.0, 0.0};
  const EstimateResult independent = estimateOdometry(info.platform, samples, options);
  options.odometry = {1.0, 1.0};
  const EstimateResult common = estimateOdometry(info.platform, samples, options);
  if (independent.rows.empty()) {
    throw std::invalid_argument(source + ": no usable odometry sample");
  }
  const EstimateRow& end = independent.rows.back();
  const PlatformFrameError e = platformFrameError(measured_end_pose, end.T_world_platform);
  OdometryRun run;
  run.series = seriesLabel(info);
  run.straight = run.series.rfind("straight", 0) == 0;
  run.distance_m = pathLength(independent.rows);
  run.end_error = {e.longitudinal_m, e.lateral_m, e.heading_rad};
  const double heading = end.T_world_platform.heading();
  run.P_independent = covarianceInPlatformFrame(end.covariance, heading);
  run.P_common = covarianceInPlatformFrame(common.rows.back().covariance, heading);
  return run;
}

GyroTurn gyroTurnFromDirectory(const std::string& run_dir) {
  const fs::path dir(run_dir);
  const io::RunInfo info = io::readRunInfo(run_dir);
  const std::vector<OdometrySample> odometry =
      io::readOdometry((dir / "odometry.csv").string(), info.platform.moduleCount());
  const std::vector<GyroSample> gyro = io::readGyro((dir / "gyro.csv").string());
  const std::vector<TimedPose> truth = io::readGroundtruth((dir / "groundtruth.csv").string());
  return gyroTurn(info, odometry, gyro, truth, run_dir);
}

GyroTurn gyroTurn(const io::RunInfo& info, const std::vector<OdometrySample>& odometry,
                  const std::vector<GyroSample>& gyro, const std::vector<TimedPose>& truth,
                  const std::string& run_dir) {
  if (odometry.size() < 2 || gyro.size() < 2 || truth.size() < 2) {
    throw std::invalid_argument(run_dir + ": too few samples for a gyro calibration");
  }
  // Motion starts at the first odometry interval in which a wheel turns.
  double t_motion = odometry.back().t_s;
  for (std::size_t k = 1; k < odometry.size(); ++k) {
    if (wheelsTurned(odometry[k - 1], odometry[k])) {
      t_motion = odometry[k - 1].t_s;
      break;
    }
  }
  double still_sum = 0.0;
  int still_count = 0;
  double raw = 0.0;
  for (std::size_t k = 1; k < gyro.size(); ++k) {
    if (!std::isfinite(gyro[k].rate_radps) || !(gyro[k].t_s > gyro[k - 1].t_s)) {
      throw std::invalid_argument(run_dir + ": gyro.csv reading " + std::to_string(k + 1) +
                                  " is not finite or not later than the one before");
    }
    if (gyro[k].t_s <= t_motion) {
      still_sum += gyro[k].rate_radps;
      ++still_count;
    } else {
      raw += gyro[k].rate_radps * (gyro[k].t_s - gyro[k - 1].t_s);
    }
  }
  if (still_count < 10) {
    throw std::invalid_argument(run_dir + ": no standstill before the motion to take the drift from");
  }
  GyroTurn turn;
  const double drift = still_sum / still_count;
  turn.standstill_s = t_motion - gyro.front().t_s;
  turn.motion_s = gyro.back().t_s - t_motion;
  turn.raw_change_rad = raw - drift * turn.motion_s;
  for (std::size_t k = 1; k < truth.size(); ++k) {
    turn.true_change_rad += angleDifference(truth[k].T_world_platform.heading(),
                                            truth[k - 1].T_world_platform.heading());
  }
  turn.ccw = turn.true_change_rad > 0.0;
  const YAML::Node scenario = info.extra ? info.extra["scenario"] : YAML::Node();
  if (scenario && scenario["speed"] && scenario["radius"]) {
    turn.yaw_rate_radps = scenario["speed"].as<double>() / scenario["radius"].as<double>();
  } else {
    turn.yaw_rate_radps = std::abs(turn.true_change_rad) / std::max(turn.motion_s, 1e-9);
  }
  char label[64];
  std::snprintf(label, sizeof label, "%.2f rad/s %s", turn.yaw_rate_radps, turn.ccw ? "ccw" : "cw");
  turn.label = label;
  return turn;
}

namespace {
constexpr double kWindowStill_s = 0.5;
constexpr double kWindowMoving_s = 1.2;
}  // namespace

TrackerDelayEstimate trackerDelayFromRun(const io::RunInfo& info, const RunSamples& samples,
                                         const std::optional<TrackerCalibration>& calibration,
                                         double lo_s, double hi_s) {
  EstimateOptions options;
  options.initial_pose = info.initial_pose;
  options.fusion = FusionSettings{};
  options.fusion.use_tracker = false;
  const EstimateResult dr = estimateRun(info.platform, samples, std::nullopt, options);
  std::vector<TimedPoint> reference;
  for (const EstimateRow& r : dr.rows) {
    reference.push_back({r.t_s, r.T_world_platform.translation()});
  }
  std::vector<TimedPoint> fixes;
  for (const TrackerSample& f : samples.tracker) {
    if (!std::isfinite(f.t_s) || !f.p_raw.allFinite()) {
      continue;
    }
    if (calibration) {
      if (const auto c = calibration->correct(f.p_raw)) {
        fixes.push_back({f.t_s, c->p_world});
      }
    } else {
      fixes.push_back({f.t_s, f.p_raw});
    }
  }
  // Starts and stops: where the wheels begin or cease to turn.
  std::vector<std::pair<double, double>> windows;
  const std::vector<OdometrySample>& odo = samples.odometry;
  bool moving = false;
  for (std::size_t k = 1; k < odo.size(); ++k) {
    const bool moved = wheelsTurned(odo[k - 1], odo[k]);
    if (moved != moving) {
      const double t = odo[k - 1].t_s;
      // Short windows: the speed change holds the information; longer cruise only adds the
      // dead reckoning's random walk.
      windows.push_back(moved ? std::pair{t - kWindowStill_s + lo_s, t + kWindowMoving_s + hi_s}
                              : std::pair{t - kWindowMoving_s + lo_s, t + kWindowStill_s + hi_s});
      moving = moved;
    }
  }
  return estimateTrackerDelay(reference, fixes, windows, lo_s, hi_s);
}

}  // namespace omniloc
