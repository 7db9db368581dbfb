#include "omniloc/io/dataset_import.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/input_file.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/yaml_config.hpp"

namespace omniloc::io {

namespace {

namespace fs = std::filesystem;

// The iRobot Create's commanded-velocity log, as every MRCLAM robot records it, not one run:
// `omniloc calibrate twist` over dataset 6's five robots pooled (docs/accuracy.md). The
// commands are larger than the motion (true = scale x logged: per robot 0.908-0.953 linear,
// 0.920-0.943 angular) and lead it by 0.22 s (per robot 0.21-0.27 s, std 0.026 s); one
// robot's angular scale differs from the pooled one by 1 % (std), a filter state.
const TwistParameters kMrclamCreateTwist{.scale_linear = 0.9322,
                                         .scale_angular = 0.9302,
                                         .scale_angular_std = 0.0098,
                                         .latency_s = 0.2246,
                                         .latency_std_s = 0.026,
                                         .noise = {.variance_long_m2_per_m = 1.929e-3,
                                                   .variance_lat_m2_per_m = 9.746e-5,
                                                   .variance_heading_per_rad = 7.559e-3,
                                                   .variance_heading_per_m = 1.73e-3}};

// The LITW robot's wheel odometry: `omniloc calibrate twist` against the truth (omega 4.7 %
// too large, v right, latency 5 ms, i.e. none at the log's 0.1 s); its noise from the data
// set's own figures (litwTwist below).
constexpr double kLitwScaleAngular = 0.953;

/// MRCLAM's monocular camera at the robot's centre: `omniloc calibrate landmark-sensor` over
/// dataset 6's five robots (docs/accuracy.md): the sightings are stamped 40 ms after the
/// image, the range noise grows with the range (a range from the tube's apparent size:
/// 0.07 m at 1.5 m, 0.2 m at 4.5 m), the bearing's is 0.01 rad; tails within 5 robust stds
/// included, the rest left to the gate and the Huber weight.
RangeBearingSensor mrclamCamera() {
  RangeBearingSensor sensor;
  sensor.range_std_m = 0.0421;
  sensor.range_std_per_m = 0.04146;
  sensor.bearing_std_rad = 0.01038;
  sensor.delay_s = 0.04;
  return sensor;
}

constexpr int kMrclamRobots = 5;  // subjects 1..5 are robots, 6..20 landmarks

/// A data set's numeric table: one row per data line, with the file line of each.
struct Table {
  std::string path;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
};

InputError errorAt(const Table& table, std::size_t r, int column, const std::string& what) {
  return InputError(table.path, table.lines[r], column + 1, table.columns[column], what);
}

/// A finite number, the whole field (an optional leading '+' allowed).
double parseFinite(const std::string& text, const std::string& path, int line, int column,
                   const std::string& name) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
  }
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) {
    throw InputError(path, line, column, name, "expected a number, got '" + text + "'");
  }
  if (!std::isfinite(value)) {
    throw InputError(path, line, column, name, "non-finite value '" + text + "'");
  }
  return value;
}

/// MRCLAM times are Unix epoch seconds to the millisecond (1.2e9 s). Read as a double they are
/// off by up to 1.2e-7 s, and the offset would show in every written time (12.052999973 s).
/// Read as integer nanoseconds, the difference to the origin is exact, and so is its text.
/// Epoch times are not negative, and at most kMaxSeconds: then any two of them differ by less
/// than int64 nanoseconds hold (9.2e9 s), so the difference to the origin cannot overflow.
std::optional<std::int64_t> decimalNanoseconds(const std::string& text) {
  std::size_t i = !text.empty() && text[0] == '+' ? 1 : 0;
  constexpr std::size_t kMaxDigits = 10;
  std::int64_t seconds = 0;
  std::size_t digits = 0;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++digits) {
    if (digits == kMaxDigits) {
      return std::nullopt;  // checked digit by digit: more would overflow `seconds`
    }
    seconds = seconds * 10 + (text[i] - '0');
  }
  constexpr std::int64_t kMaxSeconds = 9000000000;
  if (digits == 0 || seconds > kMaxSeconds) {
    return std::nullopt;
  }
  std::int64_t fraction_ns = 0;
  if (i < text.size() && text[i] == '.') {
    std::int64_t scale = 100000000;
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i) {
      if (scale == 0) {
        return std::nullopt;  // more than 9 decimals
      }
      fraction_ns += (text[i] - '0') * scale;
      scale /= 10;
    }
  }
  if (i != text.size()) {
    return std::nullopt;
  }
  return seconds * 1000000000 + fraction_ns;
}

std::vector<std::string> splitWhitespace(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream stream(line);
  std::string field;
  while (stream >> field) {
    fields.push_back(field);
  }
  return fields;
}

void requireFieldCount(const std::vector<std::string>& fields, const Table& table, int line) {
  const int expected = static_cast<int>(table.columns.size());
  const int got = static_cast<int>(fields.size());
  if (got < expected) {
    throw InputError(
        table.path, line, got + 1, table.columns[got],
        "missing (row has " + std::to_string(got) + " of " + std::to_string(expected) + " fields)");
  }
  if (got > expected) {
    throw InputError(
        table.path, line, expected + 1, "",
        "row has " + std::to_string(got) + " fields, expected " + std::to_string(expected));
  }
}

/// A whitespace-separated MRCLAM .dat file ('#' lines and blank lines skipped) whose first
/// column is a time. Every value must be finite; the times come back as nanoseconds.
Table readDat(const std::string& path, std::vector<std::string> columns,
              std::vector<std::int64_t>* time_ns = nullptr) {
  std::ifstream in = openInput(path);
  Table table{path, std::move(columns), {}, {}};
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (blankOrComment(line)) {
      continue;
    }
    const std::vector<std::string> fields = splitWhitespace(line);
    requireFieldCount(fields, table, line_number);
    std::vector<double> row(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      row[c] = parseFinite(fields[c], path, line_number, static_cast<int>(c) + 1, table.columns[c]);
    }
    if (time_ns != nullptr) {
      const std::optional<std::int64_t> ns = decimalNanoseconds(fields[0]);
      if (!ns) {
        throw InputError(
            path, line_number, 1, table.columns[0],
            "expected a time in decimal seconds, 0 to 9e9 with at most 9 decimals, got '" +
                fields[0] + "'");
      }
      time_ns->push_back(*ns);
    }
    table.rows.push_back(std::move(row));
    table.lines.push_back(line_number);
  }
  return table;
}

/// The time of the first data row of a .dat file; nullopt when the file does not exist.
std::optional<std::int64_t> firstTimeNs(const std::string& path) {
  if (!fs::exists(path)) {
    return std::nullopt;
  }
  std::ifstream in = openInput(path);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (blankOrComment(line)) {
      continue;
    }
    // A line of blanks that blankOrComment keeps (form feeds, vertical tabs) has no field.
    const std::vector<std::string> fields = splitWhitespace(line);
    const std::optional<std::int64_t> ns =
        fields.empty() ? std::nullopt : decimalNanoseconds(fields.front());
    if (!ns) {
      throw InputError(
          path, line_number, 1, "time",
          "expected a time in decimal seconds, 0 to 9e9 with at most 9 decimals, got '" +
              (fields.empty() ? std::string() : fields.front()) + "'");
    }
    return ns;
  }
  return std::nullopt;
}

/// A derived CSV of a data set: readCsv's rules, the header given, and every value finite.
Table readFiniteCsv(const std::string& path, const std::vector<std::string>& columns) {
  CsvTable csv = readCsv(path);
  requireHeader(csv, columns);
  Table table{path, columns, std::move(csv.rows), std::move(csv.line_numbers)};
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (!std::isfinite(table.rows[r][c])) {
        throw errorAt(table, r, static_cast<int>(c), "non-finite value");
      }
    }
  }
  return table;
}

std::int64_t integerField(const Table& table, std::size_t r, int column) {
  const double value = table.rows[r][column];
  if (value != std::floor(value) || std::abs(value) > 1e15) {
    throw errorAt(table, r, column, "expected an integer, got " + formatNumber(value));
  }
  return static_cast<std::int64_t>(value);
}

/// Times going backwards are an error at their line; equal times are allowed (sightings taken
/// together, or rows logged twice at one instant).
void requireNonDecreasingTime(const Table& table) {
  for (std::size_t r = 1; r < table.rows.size(); ++r) {
    if (table.rows[r][0] < table.rows[r - 1][0]) {
      throw errorAt(table, r, 0,
                    "time " + formatNumber(table.rows[r][0]) + " goes backwards (previous " +
                        formatNumber(table.rows[r - 1][0]) + ", line " +
                        std::to_string(table.lines[r - 1]) + ")");
    }
  }
}

/// Of rows sharing a time keeps the last, so that twist.csv and groundtruth.csv have increasing
/// times: a twist held from t until t holds for no time, and the later row is the one that holds.
/// Returns how many rows were dropped.
std::size_t keepLastOfEqualTimes(Table& table) {
  std::size_t kept = 0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const bool next_same = r + 1 < table.rows.size() && table.rows[r + 1][0] == table.rows[r][0];
    if (next_same) {
      continue;
    }
    if (kept != r) {  // a vector moved onto itself would be left empty
      table.rows[kept] = std::move(table.rows[r]);
      table.lines[kept] = table.lines[r];
    }
    ++kept;
  }
  const std::size_t dropped = table.rows.size() - kept;
  table.rows.resize(kept);
  table.lines.resize(kept);
  return dropped;
}

/// Landmarks from a table whose first three columns are id, x, y.
LandmarkMap landmarkMap(const Table& table) {
  std::vector<Landmark> landmarks;
  std::map<std::int64_t, int> line_of_id;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::int64_t id = integerField(table, r, 0);
    if (const auto [it, inserted] = line_of_id.emplace(id, table.lines[r]); !inserted) {
      throw errorAt(table, r, 0,
                    "landmark " + std::to_string(id) + " appears twice (first on line " +
                        std::to_string(it->second) + ")");
    }
    landmarks.push_back({id, {table.rows[r][1], table.rows[r][2]}});
  }
  return LandmarkMap(std::move(landmarks));
}

std::vector<TwistSample> forwardTwist(const Table& table) {
  std::vector<TwistSample> twist;
  twist.reserve(table.rows.size());
  for (const std::vector<double>& row : table.rows) {
    twist.push_back({row[0], row[1], 0.0, row[2]});  // differential drive: no lateral velocity
  }
  return twist;
}

std::vector<TimedPose> poses(const Table& table) {
  std::vector<TimedPose> truth;
  truth.reserve(table.rows.size());
  for (const std::vector<double>& row : table.rows) {
    truth.push_back({row[0], Pose2(row[1], row[2], wrapAngle(row[3]))});
  }
  return truth;
}

/// run.yaml of an imported run: the estimator's keys, and the import's record under `import:`.
RunInfo importedRunInfo(const ImportedRun& run, const TwistParameters& twist,
                        const RangeBearingSensor& sensor) {
  RunInfo info;
  info.odometry = "twist";
  info.sensors = {"twist", "landmarks"};
  info.twist = twist;
  info.landmark_sensor = sensor;
  // The recording does not say where the robot starts (only the motion capture knows): the
  // estimator finds it from the first landmark sightings, or from --initial-pose.
  info.initial_pose_known = false;
  const ImportReport& r = run.report;
  YAML::Node extra(YAML::NodeType::Map);
  extra["producer"] = "omniloc import " + r.dataset;
  YAML::Node record = extra["import"];
  record["dataset"] = r.dataset;
  record["source"] = r.source;
  if (r.robot > 0) {
    record["robot"] = r.robot;
  }
  record["time_origin_s"] = yamlNumber(r.time_origin_s);
  record["twist_rows"] = r.twist_rows;
  record["twist_same_time_dropped"] = r.twist_same_time_dropped;
  record["landmarks"] = r.landmarks;
  record["observations"] = r.observations;
  record["dropped_robot_sightings"] = r.dropped_robot_sightings;
  record["dropped_unknown_barcodes"] = r.dropped_unknown_barcodes;
  record["dropped_unmapped_landmarks"] = r.dropped_unmapped_landmarks;
  record["groundtruth_rows"] = r.groundtruth_rows;
  record["dropped_invalid_truth"] = r.dropped_invalid_truth;
  record["dropped_same_time_truth"] = r.dropped_same_time_truth;
  info.extra = extra;
  return info;
}

std::string inDir(const std::string& dir, const std::string& file) {
  return (fs::path(dir) / file).string();
}

std::string absoluteSource(const std::string& dir) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(dir, ec);
  return (ec ? fs::path(dir) : absolute).lexically_normal().string();
}

// ---------------------------------------------------------------- MRCLAM

/// barcode -> subject, from Barcodes.dat.
std::map<std::int64_t, std::int64_t> readBarcodes(const std::string& path) {
  const Table table = readDat(path, {"subject", "barcode"});
  std::map<std::int64_t, std::int64_t> subject_of_barcode;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::int64_t subject = integerField(table, r, 0);
    const std::int64_t barcode = integerField(table, r, 1);
    if (!subject_of_barcode.emplace(barcode, subject).second) {
      throw errorAt(table, r, 1, "barcode " + std::to_string(barcode) + " appears twice");
    }
  }
  return subject_of_barcode;
}

/// The earliest first time of every robot's files: one origin for the whole data set, whichever
/// robot is imported, so that the runs of its robots share a clock.
std::int64_t mrclamTimeOriginNs(const std::string& dir) {
  std::optional<std::int64_t> origin;
  for (int k = 1; k <= kMrclamRobots; ++k) {
    for (const char* kind : {"Odometry", "Measurement", "Groundtruth"}) {
      const std::optional<std::int64_t> first =
          firstTimeNs(inDir(dir, "Robot" + std::to_string(k) + "_" + kind + ".dat"));
      if (first && (!origin || *first < *origin)) {
        origin = first;
      }
    }
  }
  return origin.value_or(0);
}

/// Epoch nanoseconds exceed 2^53, so a cast to double would round before the division does: go
/// through the decimal text, which from_chars rounds once.
double secondsFromNs(std::int64_t ns) {
  const bool negative = ns < 0;
  const std::uint64_t magnitude =
      negative ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  std::string fraction = std::to_string(magnitude % 1000000000);
  fraction.insert(0, 9 - fraction.size(), '0');
  const std::string text = std::to_string(magnitude / 1000000000) + "." + fraction;
  double seconds = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), seconds);
  return negative ? -seconds : seconds;
}

void setRelativeTimes(Table& table, const std::vector<std::int64_t>& time_ns,
                      std::int64_t origin_ns) {
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    // An exact integer over 1e9: the double nearest the decimal time, "12.053" not 12.05299997.
    table.rows[r][0] = static_cast<double>(time_ns[r] - origin_ns) / 1e9;
  }
}

std::vector<LandmarkObservation> mrclamSightings(
    const Table& table, const std::map<std::int64_t, std::int64_t>& subject_of_barcode,
    const LandmarkMap& map, ImportReport& report) {
  std::vector<LandmarkObservation> out;
  out.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    const auto subject = subject_of_barcode.find(integerField(table, r, 1));
    if (subject == subject_of_barcode.end()) {
      ++report.dropped_unknown_barcodes;
    } else if (subject->second >= 1 && subject->second <= kMrclamRobots) {
      ++report.dropped_robot_sightings;
    } else if (!map.find(subject->second)) {
      ++report.dropped_unmapped_landmarks;
    } else {
      out.push_back({row[0], subject->second, row[2], row[3]});
    }
  }
  return out;
}

// ---------------------------------------------------------------- Lost in the Woods

struct LitwParams {
  double d_m = 0.0;  ///< the laser sits d ahead of the robot centre, along its heading
  double r_var_m2 = 0.0;
  double b_var_rad2 = 0.0;
  double v_var = 0.0;   ///< of each speed sample [(m/s)^2]
  double om_var = 0.0;  ///< of each yaw-rate sample [(rad/s)^2]
};

/// litw_params.csv: `name,value` rows (d, r_var, b_var, v_var, om_var).
LitwParams readLitwParams(const std::string& path) {
  std::ifstream in = openInput(path);
  std::map<std::string, double> values;
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (blankOrComment(line)) {
      continue;
    }
    const std::string text = trim(line);
    const auto comma = text.find(',');
    if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) {
      throw InputError(path, line_number, 0, "", "expected two fields: name,value");
    }
    const std::string name = trim(std::string_view(text).substr(0, comma));
    const std::string value = trim(std::string_view(text).substr(comma + 1));
    if (!header_seen) {
      if (name != "name" || value != "value") {
        throw InputError(path, line_number, 1, "", "expected the header name,value");
      }
      header_seen = true;
      continue;
    }
    values[name] = parseFinite(value, path, line_number, 2, "value");
  }
  const auto required = [&](const char* name) {
    const auto it = values.find(name);
    if (it == values.end()) {
      throw InputError(path, 0, 0, "", std::string("no row '") + name + "'");
    }
    return it->second;
  };
  return {required("d"), required("r_var"), required("b_var"), required("v_var"),
          required("om_var")};
}

/// The data set states the noise of each 10 Hz speed sample (v_var, om_var). Held over dt it
/// is an increment variance v_var dt^2 per sample, i.e. v_var dt / v per metre driven at the
/// log's mean speed v: the error model's per-metre bases (the same for the lateral axis, for
/// which no figure is given). dt is the log's median interval.
TwistParameters litwTwist(const LitwParams& params, const std::vector<TwistSample>& twist) {
  TwistParameters p;
  p.scale_angular = kLitwScaleAngular;
  std::vector<double> intervals;
  double speed_sum = 0.0;
  for (std::size_t k = 0; k < twist.size(); ++k) {
    speed_sum += std::abs(twist[k].vx_mps);
    if (k > 0) {
      intervals.push_back(twist[k].t_s - twist[k - 1].t_s);
    }
  }
  if (intervals.empty() || !(speed_sum > 0.0)) {
    return p;  // no motion logged: the defaults
  }
  std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
  const double dt = intervals[intervals.size() / 2];
  const double speed = speed_sum / static_cast<double>(twist.size());
  p.noise.variance_long_m2_per_m = params.v_var * dt / speed;
  p.noise.variance_lat_m2_per_m = params.v_var * dt / speed;
  p.noise.variance_heading_per_rad = 0.0;
  p.noise.variance_heading_per_m = params.om_var * dt / speed;
  return p;
}

RangeBearingSensor litwLaser(const LitwParams& params, const std::string& path) {
  RangeBearingSensor sensor;
  sensor.T_platform_sensor = Pose2(params.d_m, 0.0, 0.0);
  sensor.range_std_m = std::sqrt(std::max(params.r_var_m2, 0.0));
  sensor.bearing_std_rad = std::sqrt(std::max(params.b_var_rad2, 0.0));
  // The scans are stamped 65 ms after the poses they were taken from: `omniloc calibrate
  // landmark-sensor` against the truth (the delay with the smallest bearing spread).
  sensor.delay_s = 0.065;
  try {
    validate(sensor);
  } catch (const std::invalid_argument& e) {
    throw InputError(path, 0, 0, "", e.what());
  }
  return sensor;
}

}  // namespace

ImportedRun importMrclam(const std::string& dir, int robot) {
  if (robot < 1 || robot > kMrclamRobots) {
    throw std::invalid_argument("--robot: MRCLAM has robots 1 to 5, got " + std::to_string(robot));
  }
  const std::string prefix = "Robot" + std::to_string(robot) + "_";
  std::vector<std::int64_t> odometry_ns;
  std::vector<std::int64_t> measurement_ns;
  std::vector<std::int64_t> truth_ns;
  Table odometry =
      readDat(inDir(dir, prefix + "Odometry.dat"), {"time", "v", "omega"}, &odometry_ns);
  Table measurements = readDat(inDir(dir, prefix + "Measurement.dat"),
                               {"time", "barcode", "range", "bearing"}, &measurement_ns);
  Table truth =
      readDat(inDir(dir, prefix + "Groundtruth.dat"), {"time", "x", "y", "orientation"}, &truth_ns);
  const auto subject_of_barcode = readBarcodes(inDir(dir, "Barcodes.dat"));
  const Table landmark_table =
      readDat(inDir(dir, "Landmark_Groundtruth.dat"), {"subject", "x", "y", "x_std", "y_std"});

  // The robot's own files were read whole above, so an error in them is reported first.
  const std::int64_t origin_ns = mrclamTimeOriginNs(dir);
  setRelativeTimes(odometry, odometry_ns, origin_ns);
  setRelativeTimes(measurements, measurement_ns, origin_ns);
  setRelativeTimes(truth, truth_ns, origin_ns);
  for (const Table* table : {&odometry, &measurements, &truth}) {
    requireNonDecreasingTime(*table);
  }

  ImportedRun run;
  ImportReport& report = run.report;
  report.dataset = "mrclam";
  report.source = absoluteSource(dir);
  report.robot = robot;
  report.time_origin_s = secondsFromNs(origin_ns);
  report.twist_same_time_dropped = keepLastOfEqualTimes(odometry);
  report.dropped_same_time_truth = keepLastOfEqualTimes(truth);
  run.landmarks = landmarkMap(landmark_table);
  run.twist = forwardTwist(odometry);
  run.observations = mrclamSightings(measurements, subject_of_barcode, run.landmarks, report);
  run.groundtruth = poses(truth);
  report.twist_rows = run.twist.size();
  report.landmarks = run.landmarks.size();
  report.observations = run.observations.size();
  report.groundtruth_rows = run.groundtruth.size();
  run.info = importedRunInfo(run, kMrclamCreateTwist, mrclamCamera());
  return run;
}

ImportedRun importLostInTheWoods(const std::string& dir) {
  Table odometry = readFiniteCsv(inDir(dir, "litw_odometry.csv"), {"t_s", "v_mps", "omega_radps"});
  const Table measurements = readFiniteCsv(inDir(dir, "litw_measurements.csv"),
                                           {"t_s", "landmark_id", "range_m", "bearing_rad"});
  const Table landmark_table =
      readFiniteCsv(inDir(dir, "litw_landmarks.csv"), {"landmark_id", "x_m", "y_m"});
  Table truth = readFiniteCsv(inDir(dir, "litw_groundtruth.csv"),
                              {"t_s", "x_m", "y_m", "theta_rad", "valid"});
  const std::string params_path = inDir(dir, "litw_params.csv");
  const LitwParams params = readLitwParams(params_path);
  const RangeBearingSensor laser = litwLaser(params, params_path);
  for (const Table* table : {&std::as_const(odometry), &measurements, &std::as_const(truth)}) {
    requireNonDecreasingTime(*table);
  }

  ImportedRun run;
  ImportReport& report = run.report;
  report.dataset = "litw";
  report.source = absoluteSource(dir);
  run.landmarks = landmarkMap(landmark_table);
  report.twist_same_time_dropped = keepLastOfEqualTimes(odometry);
  run.twist = forwardTwist(odometry);
  for (std::size_t r = 0; r < measurements.rows.size(); ++r) {
    const std::vector<double>& row = measurements.rows[r];
    const std::int64_t id = integerField(measurements, r, 1);
    if (!run.landmarks.find(id)) {
      ++report.dropped_unmapped_landmarks;
      continue;
    }
    run.observations.push_back({row[0], id, row[2], row[3]});
  }
  // Vicon lost the robot where valid is 0: those poses are not truth, so they are left out.
  Table valid_truth{truth.path, truth.columns, {}, {}};
  for (std::size_t r = 0; r < truth.rows.size(); ++r) {
    const double valid = truth.rows[r][4];
    if (valid != 0.0 && valid != 1.0) {
      throw errorAt(truth, r, 4, "expected 0 or 1, got " + formatNumber(valid));
    }
    if (valid == 0.0) {
      ++report.dropped_invalid_truth;
      continue;
    }
    valid_truth.rows.push_back(truth.rows[r]);
    valid_truth.lines.push_back(truth.lines[r]);
  }
  report.dropped_same_time_truth = keepLastOfEqualTimes(valid_truth);
  run.groundtruth = poses(valid_truth);
  report.twist_rows = run.twist.size();
  report.landmarks = run.landmarks.size();
  report.observations = run.observations.size();
  report.groundtruth_rows = run.groundtruth.size();
  run.info = importedRunInfo(run, litwTwist(params, run.twist), laser);
  return run;
}

void writeImportedRun(const std::string& run_dir, const ImportedRun& run) {
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) {
    throw std::runtime_error(run_dir + ": cannot be created (" + ec.message() + ")");
  }
  writeTwist(inDir(run_dir, "twist.csv"), run.twist);
  writeLandmarkMap(inDir(run_dir, "landmarks.csv"), run.landmarks);
  writeLandmarkObservations(inDir(run_dir, "landmark_obs.csv"), run.observations);
  writeGroundtruth(inDir(run_dir, "groundtruth.csv"), run.groundtruth);
  writeRunInfo(run_dir, run.info);  // last: a directory with run.yaml is complete
}

std::string importSummary(const ImportReport& r) {
  std::ostringstream out;
  out << "omniloc import " << r.dataset << " " << r.source;
  if (r.robot > 0) {
    out << " (robot " << r.robot << ")";
  }
  out << "\n  twist.csv: " << r.twist_rows << " rows (" << r.twist_same_time_dropped
      << " dropped: same time as the next row)\n  landmarks.csv: " << r.landmarks
      << " landmarks\n  landmark_obs.csv: " << r.observations << " sightings; dropped "
      << r.dropped_robot_sightings << " of robots, " << r.dropped_unknown_barcodes
      << " with unknown barcodes, " << r.dropped_unmapped_landmarks
      << " of landmarks not in the map\n  groundtruth.csv: " << r.groundtruth_rows
      << " poses (dropped " << r.dropped_invalid_truth << " invalid, " << r.dropped_same_time_truth
      << " with the same time as the next)\n  times: seconds since "
      << formatNumber(r.time_origin_s) << " s of the data set's clock (import.time_origin_s)\n";
  return out.str();
}

}  // namespace omniloc::io
