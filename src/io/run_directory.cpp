#include "omniloc/io/run_directory.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/yaml_config.hpp"

namespace omniloc::io {

namespace {

std::string runYamlPath(const std::string& run_dir) {
  return (std::filesystem::path(run_dir) / "run.yaml").string();
}

std::string join(const std::vector<std::string>& columns) {
  std::string out;
  for (const std::string& c : columns) {
    out += (out.empty() ? "" : ",") + c;
  }
  return out;
}

const std::vector<std::string> kPoseColumns{"t", "x", "y", "psi"};
const std::vector<std::string> kEstimateColumns{
    "t", "x", "y", "psi", "cov_xx", "cov_xy", "cov_xpsi", "cov_yy", "cov_ypsi", "cov_psipsi"};

std::vector<std::string> odometryColumns(int module_count) {
  std::vector<std::string> columns{"t"};
  for (int i = 1; i <= module_count; ++i) {
    columns.push_back("drive_" + std::to_string(i));
    columns.push_back("steer_" + std::to_string(i));
  }
  return columns;
}

void requireFiniteRow(const CsvTable& table, std::size_t r) {
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    if (!std::isfinite(table.rows[r][c])) {
      throw InputError(table.path, table.line_numbers[r], static_cast<int>(c) + 1, table.header[c],
                       "value must be finite");
    }
  }
}

std::string readOdometryKind(const YAML::Node& root, const std::string& path) {
  if (!root["odometry"]) {
    return "wheels";
  }
  const YAML::Node node = root["odometry"];
  const std::string kind = node.IsScalar() ? node.Scalar() : std::string();
  if (kind != "wheels" && kind != "twist") {
    throw ConfigError(path, "odometry",
                      "expected wheels (odometry.csv) or twist (twist.csv), got '" +
                          (node.IsScalar() ? kind
                           : node.IsNull() ? std::string("nothing")
                                           : std::string("a list or mapping")) +
                          "'");
  }
  return kind;
}

/// A twist run has no wheel modules, so `odometry` (odometry.csv) cannot be one of its sensors.
void requireTwistRunSensors(const std::vector<std::string>& sensors, const std::string& path) {
  static const std::vector<std::string> kKnown{"twist", "landmarks", "gyro", "tracker"};
  for (const std::string& s : sensors) {
    if (std::find(kKnown.begin(), kKnown.end(), s) == kKnown.end()) {
      throw ConfigError(
          path, "sensors",
          "unknown sensor '" + s + "' for a twist run (known: twist, landmarks, gyro, tracker)");
    }
  }
}

template <typename T, typename ToYaml>
void setOrRemove(YAML::Node& root, const char* key, const std::optional<T>& value, ToYaml to_yaml) {
  if (value) {
    root[key] = to_yaml(*value);
  } else {
    root.remove(key);
  }
}

}  // namespace

RunInfo readRunInfo(const std::string& run_dir) {
  const std::string path = runYamlPath(run_dir);
  const YAML::Node root = loadYamlFile(path);
  RunInfo info;
  info.odometry = readOdometryKind(root, path);
  const bool twist_run = info.odometry == "twist";
  if (root["platform"]) {
    info.platform = platformFromYaml(root["platform"], path);
  } else if (!twist_run) {
    throw ConfigError(path, "platform", "required: the platform that recorded the run");
  }
  info.initial_pose_known = static_cast<bool>(root["initial_pose"]);
  if (root["initial_pose"]) {
    const YAML::Node p = root["initial_pose"];
    if (!p.IsSequence() || p.size() != 3) {
      throw ConfigError(path, "initial_pose", "expected [x, y, psi]");
    }
    double x = 0.0;
    double y = 0.0;
    double psi = 0.0;
    try {
      x = p[0].as<double>();
      y = p[1].as<double>();
      psi = p[2].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(path, "initial_pose", "expected three numbers [x, y, psi]");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(psi)) {
      throw ConfigError(path, "initial_pose", "must be three finite numbers [x, y, psi]");
    }
    info.initial_pose = Pose2(x, y, psi);
  }
  if (root["twist"]) {
    info.twist.emplace();
    twistParametersFromYaml(root["twist"], path, *info.twist);
  }
  if (root["stereo"]) {
    info.stereo_camera.emplace();
    stereoCameraFromYaml(root["stereo"], path, *info.stereo_camera);
  }
  if (root["landmark_sensor"]) {
    info.landmark_sensor.emplace();
    rangeBearingSensorFromYaml(root["landmark_sensor"], path, *info.landmark_sensor);
  }
  if (root["sensors"]) {
    try {
      info.sensors = root["sensors"].as<std::vector<std::string>>();
    } catch (const YAML::Exception&) {
      throw ConfigError(path, "sensors", "expected a list of sensor names");
    }
  } else if (twist_run) {
    info.sensors = {"twist"};
    if (info.landmark_sensor) {
      info.sensors.push_back("landmarks");
    }
  }
  if (twist_run) {
    requireTwistRunSensors(info.sensors, path);
  }
  info.extra = root;
  return info;
}

void writeRunInfo(const std::string& run_dir, const RunInfo& info) {
  YAML::Node root = info.extra ? YAML::Clone(info.extra) : YAML::Node(YAML::NodeType::Map);
  root["format_version"] = 1;
  root["odometry"] = info.odometry;
  if (info.odometry != "twist" || (info.extra && info.extra["platform"])) {
    root["platform"] = platformToYaml(info.platform);
  }
  if (info.initial_pose_known) {
    // A fresh list: the clone of a run read from file already holds one.
    YAML::Node initial_pose(YAML::NodeType::Sequence);
    initial_pose.push_back(yamlNumber(info.initial_pose.x()));
    initial_pose.push_back(yamlNumber(info.initial_pose.y()));
    initial_pose.push_back(yamlNumber(info.initial_pose.heading()));
    initial_pose.SetStyle(YAML::EmitterStyle::Flow);
    root["initial_pose"] = initial_pose;
  } else {
    root.remove("initial_pose");
  }
  root["sensors"] = info.sensors;
  root["sensors"].SetStyle(YAML::EmitterStyle::Flow);
  setOrRemove(root, "twist", info.twist, twistParametersToYaml);
  setOrRemove(root, "landmark_sensor", info.landmark_sensor, rangeBearingSensorToYaml);
  setOrRemove(root, "stereo", info.stereo_camera, stereoCameraToYaml);
  YAML::Emitter out;
  out.SetDoublePrecision(15);
  out << root;
  writeFileAtomically(runYamlPath(run_dir), std::string(out.c_str()) + "\n");
}

std::string odometryHeader(int module_count) {
  return join(odometryColumns(module_count));
}

std::vector<OdometrySample> readOdometry(const std::string& path, int module_count,
                                         std::vector<int>& line_numbers) {
  const CsvTable table = readCsv(path);
  // A well-formed header for another number of modules means the file and the platform disagree
  // (often a damaged run.yaml): say so, rather than point at the first column that differs.
  const int file_modules = static_cast<int>(table.header.size() - 1) / 2;
  if (file_modules >= 1 && file_modules != module_count &&
      table.header == odometryColumns(file_modules)) {
    throw InputError(path, table.header_line, 0, "",
                     "the header has the columns of " + std::to_string(file_modules) +
                         " modules, but the platform (run.yaml's, or the config's) has " +
                         std::to_string(module_count));
  }
  requireHeader(table, odometryColumns(module_count));
  requireIncreasingTime(table);
  std::vector<OdometrySample> samples;
  samples.reserve(table.rows.size());
  for (const std::vector<double>& row : table.rows) {
    OdometrySample s;
    s.t_s = row[0];
    s.module_count = module_count;
    for (int i = 0; i < module_count; ++i) {
      s.drive_rad[i] = row[1 + 2 * i];
      s.steer_rad[i] = row[2 + 2 * i];
    }
    samples.push_back(s);
  }
  line_numbers = table.line_numbers;
  return samples;
}

std::vector<OdometrySample> readOdometry(const std::string& path, int module_count) {
  std::vector<int> lines;
  return readOdometry(path, module_count, lines);
}

void writeOdometry(const std::string& path, const std::vector<OdometrySample>& samples) {
  const int n = samples.empty() ? 0 : samples.front().module_count;
  std::string text = odometryHeader(n) + "\n";
  for (const OdometrySample& s : samples) {
    text += formatNumber(s.t_s);
    for (int i = 0; i < n; ++i) {
      text.append(",").append(formatNumber(s.drive_rad[i]));
      text.append(",").append(formatNumber(s.steer_rad[i]));
    }
    text += "\n";
  }
  writeFileAtomically(path, text);
}

std::vector<TimedPose> readGroundtruth(const std::string& path) {
  const CsvTable table = readCsv(path);
  requireHeader(table, kPoseColumns);
  requireIncreasingTime(table);
  std::vector<TimedPose> poses;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    requireFiniteRow(table, r);
    const std::vector<double>& row = table.rows[r];
    poses.push_back({row[0], Pose2(row[1], row[2], row[3])});
  }
  return poses;
}

void writeGroundtruth(const std::string& path, const std::vector<TimedPose>& poses) {
  std::string text = join(kPoseColumns) + "\n";
  for (const TimedPose& p : poses) {
    const Pose2& T = p.T_world_platform;
    text += formatNumber(p.t_s) + "," + formatNumber(T.x()) + "," + formatNumber(T.y()) + "," +
            formatNumber(T.heading()) + "\n";
  }
  writeFileAtomically(path, text);
}

EstimateFormat parseEstimateFormat(const std::string& text) {
  if (text == "csv") {
    return EstimateFormat::kCsv;
  }
  if (text == "tum") {
    return EstimateFormat::kTum;
  }
  throw std::invalid_argument("unknown format '" + text + "' (expected csv or tum)");
}

std::vector<EstimateRow> readEstimate(const std::string& path) {
  const CsvTable table = readCsv(path);
  requireHeader(table, kEstimateColumns);
  requireIncreasingTime(table);
  std::vector<EstimateRow> rows;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    requireFiniteRow(table, r);
    const std::vector<double>& v = table.rows[r];
    EstimateRow row;
    row.t_s = v[0];
    row.T_world_platform = Pose2(v[1], v[2], v[3]);
    row.covariance << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
    rows.push_back(row);
  }
  return rows;
}

std::string tumTrajectory(const std::vector<TimedPose>& poses) {
  std::string text = "# t tx ty tz qx qy qz qw\n";
  for (const TimedPose& p : poses) {
    const double half = 0.5 * p.T_world_platform.heading();
    text += formatNumber(p.t_s) + " " + formatNumber(p.T_world_platform.x()) + " " +
            formatNumber(p.T_world_platform.y()) + " 0 0 0 " + formatNumber(std::sin(half)) + " " +
            formatNumber(std::cos(half)) + "\n";
  }
  return text;
}

void writeEstimate(const std::string& path, const std::vector<EstimateRow>& rows,
                   EstimateFormat format) {
  if (format == EstimateFormat::kTum) {
    std::vector<TimedPose> poses;
    poses.reserve(rows.size());
    for (const EstimateRow& r : rows) {
      poses.push_back({r.t_s, r.T_world_platform});
    }
    writeFileAtomically(path, tumTrajectory(poses));
    return;
  }
  std::string text = join(kEstimateColumns) + "\n";
  for (const EstimateRow& r : rows) {
    const Pose2& T = r.T_world_platform;
    const Eigen::Matrix3d& P = r.covariance;
    for (double v :
         {r.t_s, T.x(), T.y(), T.heading(), P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2), P(2, 2)}) {
      text += formatNumber(v);
      text += ',';
    }
    text.back() = '\n';
  }
  writeFileAtomically(path, text);
}

}  // namespace omniloc::io
