#include "omniloc/io/run_directory.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/estimate_writer.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"
#include "omniloc/io/sample_reader.hpp"
#include "omniloc/io/text_file_writer.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "omniloc/io/yaml_file.hpp"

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

const std::vector<std::string> kGroundtruthColumns{"t", "x", "y", "psi"};
const std::vector<std::string> kEstimateColumns{
    "t", "x", "y", "psi", "cov_xx", "cov_xy", "cov_xpsi", "cov_yy", "cov_ypsi", "cov_psipsi"};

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
    throw ConfigError(path, yamlKeyLine(root, "odometry"), "odometry",
                      "expected wheels (odometry.csv) or twist (twist.csv), got '" +
                          (node.IsScalar() ? printable(kind)
                           : node.IsNull() ? std::string("nothing")
                                           : std::string("a list or mapping")) +
                          "'");
  }
  return kind;
}

/// A twist run has no wheel modules, so `odometry` (odometry.csv) cannot be one of its sensors.
void requireTwistRunSensors(const std::vector<std::string>& sensors, const YAML::Node& root,
                            const std::string& path) {
  static const std::vector<std::string> kKnown{"twist", "landmarks", "gyro", "tracker"};
  for (std::size_t k = 0; k < sensors.size(); ++k) {
    if (std::find(kKnown.begin(), kKnown.end(), sensors[k]) == kKnown.end()) {
      const YAML::Node listed = root["sensors"];
      throw ConfigError(path, listed ? yamlLine(root, listed[k]) : 0, "sensors",
                        "unknown sensor '" + printable(sensors[k]) +
                            "' for a twist run (known: twist, landmarks, gyro, tracker)");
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
  // A scalar or list would make every key lookup below throw yaml-cpp's BadSubscript.
  if (!root.IsMap()) {
    throw ConfigError(path, yamlLine(root, root), "(root)",
                      "expected a mapping of run.yaml's keys");
  }
  RunInfo info;
  info.odometry = readOdometryKind(root, path);
  const bool twist_run = info.odometry == "twist";
  if (root["platform"]) {
    info.platform = platformFromYaml(root["platform"], path);
  } else if (!twist_run) {
    throw ConfigError(path, "platform", "required: the platform that recorded the run");
  }
  const int pose_line = yamlKeyLine(root, "initial_pose");
  info.initial_pose_known = static_cast<bool>(root["initial_pose"]);
  if (root["initial_pose"]) {
    const YAML::Node p = root["initial_pose"];
    if (!p.IsSequence() || p.size() != 3) {
      throw ConfigError(path, pose_line, "initial_pose", "expected [x, y, psi]");
    }
    double x = 0.0;
    double y = 0.0;
    double psi = 0.0;
    try {
      x = p[0].as<double>();
      y = p[1].as<double>();
      psi = p[2].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(path, pose_line, "initial_pose", "expected three numbers [x, y, psi]");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(psi)) {
      throw ConfigError(path, pose_line, "initial_pose",
                        "must be three finite numbers [x, y, psi]");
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
      throw ConfigError(path, yamlKeyLine(root, "sensors"), "sensors",
                        "expected a list of sensor names");
    }
  } else if (twist_run) {
    info.sensors = {"twist"};
    if (info.landmark_sensor) {
      info.sensors.push_back("landmarks");
    }
  }
  if (twist_run) {
    requireTwistRunSensors(info.sensors, root, path);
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
  OdometryReader reader(path, module_count);
  return readAll(reader, &line_numbers);
}

std::vector<OdometrySample> readOdometry(const std::string& path, int module_count) {
  std::vector<int> lines;
  return readOdometry(path, module_count, lines);
}

void writeOdometry(const std::string& path, const std::vector<OdometrySample>& samples) {
  const int n = samples.empty() ? 0 : samples.front().module_count;
  TextFileWriter out(path);
  out.text(odometryHeader(n)).character('\n');
  for (const OdometrySample& s : samples) {
    out.number(s.t_s);
    for (int i = 0; i < n; ++i) {
      out.character(',').number(s.drive_rad[i]).character(',').number(s.steer_rad[i]);
    }
    out.character('\n');
  }
  out.commit();
}

std::vector<TimedPose> readGroundtruth(const std::string& path) {
  const CsvTable table = readCsv(path);
  requireHeader(table, kGroundtruthColumns);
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
  TextFileWriter out(path);
  out.text(join(kGroundtruthColumns)).character('\n');
  for (const TimedPose& p : poses) {
    const Pose2& T = p.T_world_platform;
    out.row({p.t_s, T.x(), T.y(), T.heading()});
  }
  out.commit();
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

void writeTumTrajectory(const std::string& path, const std::vector<TimedPose>& poses) {
  EstimateWriter out(path, EstimateFormat::kTum);
  for (const TimedPose& p : poses) {
    out.write({p.t_s, p.T_world_platform, Eigen::Matrix3d::Zero()});
  }
  out.commit();
}

void writeEstimate(const std::string& path, const std::vector<EstimateRow>& rows,
                   EstimateFormat format) {
  EstimateWriter out(path, format);
  for (const EstimateRow& r : rows) {
    out.write(r);
  }
  out.commit();
}

}  // namespace omniloc::io
