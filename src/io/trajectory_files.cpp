#include "omniloc/io/trajectory_files.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/input_file.hpp"
#include "omniloc/io/run_directory.hpp"

namespace omniloc::io {

namespace {

const std::vector<std::string> kPoseColumns{"t", "x", "y", "psi"};
/// The header writeEstimate writes (run_directory.cpp); a test round-trips it.
const std::vector<std::string> kEstimateHeader{
    "t", "x", "y", "psi", "cov_xx", "cov_xy", "cov_xpsi", "cov_yy", "cov_ypsi", "cov_psipsi"};
constexpr std::array<const char*, 8> kTumColumns{"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
constexpr const char* kTumLayout = "t tx ty tz qx qy qz qw";

struct DataLine {
  std::string text;
  int number = 0;  ///< 1-based; 0: the file has no data line
};

/// The first line that is not blank or a '#' comment (a byte-order mark skipped).
DataLine firstDataLine(const std::string& path) {
  std::ifstream in = openInput(path);
  DataLine line;
  while (std::getline(in, line.text)) {
    if (++line.number == 1) {
      skipByteOrderMark(line.text);
    }
    if (!blankOrComment(line.text)) {
      line.text = trim(line.text);
      return line;
    }
  }
  return {};
}

std::vector<std::string> splitBlanks(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t at = line.find_first_not_of(" \t\r");
  while (at != std::string_view::npos) {
    const std::size_t end = line.find_first_of(" \t\r", at);
    fields.emplace_back(line.substr(at, end - at));
    at = line.find_first_not_of(" \t\r", end);
  }
  return fields;
}

std::vector<std::string> splitCommas(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) {
      return fields;
    }
    start = comma + 1;
  }
}

/// The whole of `text` as a number (a leading '+' allowed, as in every omniloc file).
bool parseWhole(const std::string& text, double& value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
  }
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  return ec == std::errc() && ptr == end && begin != end;
}

std::string shortened(const std::string& text) {
  constexpr std::size_t kShown = 60;
  return text.size() <= kShown ? text : text.substr(0, kShown) + "...";
}

TrajectoryFormat csvFormatOf(const std::string& path, const DataLine& line) {
  const std::vector<std::string> header = splitCommas(line.text);
  if (header == kEstimateHeader) {
    return TrajectoryFormat::kOmniloc;
  }
  if (header.size() < kPoseColumns.size() ||
      !std::equal(kPoseColumns.begin(), kPoseColumns.end(), header.begin())) {
    throw InputError(path, line.number, 0, "",
                     "not a trajectory: '" + shortened(line.text) +
                         "' (a CSV trajectory needs a header starting t,x,y,psi; a TUM file has "
                         "rows '" +
                         kTumLayout + "' separated by blanks)");
  }
  for (std::size_t c = kPoseColumns.size(); c < header.size(); ++c) {
    if (header[c].rfind("cov_", 0) == 0) {
      // Dropping a covariance that the file means to give would hide an inconsistent filter.
      throw InputError(path, line.number, static_cast<int>(c) + 1, header[c],
                       "a covariance column, but the header is not omniloc's estimate header "
                       "(t,x,y,psi,cov_xx,cov_xy,cov_xpsi,cov_yy,cov_ypsi,cov_psipsi); write "
                       "that header, or read the file as format csv to score the poses alone");
    }
  }
  return TrajectoryFormat::kCsv;
}

bool isTumRow(const std::string& text) {
  const std::vector<std::string> fields = splitBlanks(text);
  double value = 0.0;
  return fields.size() == kTumColumns.size() &&
         std::all_of(fields.begin(), fields.end(),
                     [&](const std::string& f) { return parseWhole(f, value); });
}

TimedPose parseTumRow(const std::string& path, int line, const std::string& text) {
  const std::vector<std::string> fields = splitBlanks(text);
  const std::size_t expected = kTumColumns.size();
  if (fields.size() != expected) {
    const int column = static_cast<int>(std::min(fields.size(), expected)) + 1;
    throw InputError(path, line, column, fields.size() < expected ? kTumColumns[column - 1] : "",
                     "row has " + std::to_string(fields.size()) + " fields, a TUM row has " +
                         std::to_string(expected) + " (" + kTumLayout + ")");
  }
  std::array<double, 8> v{};
  for (std::size_t c = 0; c < expected; ++c) {
    const int column = static_cast<int>(c) + 1;
    if (!parseWhole(fields[c], v[c])) {
      throw InputError(path, line, column, kTumColumns[c],
                       "expected a number, got '" + shortened(fields[c]) + "'");
    }
    if (!std::isfinite(v[c])) {
      throw InputError(path, line, column, kTumColumns[c], "non-finite value");
    }
  }
  const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
  if (!(std::abs(norm - 1.0) <= 0.01)) {
    throw InputError(path, line, 5, "qx",
                     "quaternion (qx qy qz qw) has norm " + formatForReading(norm) +
                         ", not 1: no rotation, or its components are in another order");
  }
  return {v[0], Pose2(v[1], v[2], yawFromQuaternion(v[4], v[5], v[6], v[7]))};
}

void requireRows(const std::string& path, std::size_t rows) {
  if (rows == 0) {
    throw InputError(path, 0, 0, "", "no trajectory rows");
  }
}

/// A CSV whose header starts t,x,y,psi; the columns after psi are ignored.
Trajectory readPoseCsv(const std::string& path) {
  const CsvTable table = readCsv(path);
  for (std::size_t c = 0; c < kPoseColumns.size(); ++c) {
    if (c >= table.header.size() || table.header[c] != kPoseColumns[c]) {
      throw InputError(path, table.header_line, static_cast<int>(c) + 1, kPoseColumns[c],
                       "a CSV trajectory's header starts t,x,y,psi");
    }
  }
  Trajectory trajectory;
  trajectory.format = TrajectoryFormat::kCsv;
  trajectory.ignored_columns.assign(table.header.begin() + 4, table.header.end());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& v = table.rows[r];
    for (std::size_t c = 0; c < kPoseColumns.size(); ++c) {
      if (!std::isfinite(v[c])) {
        throw InputError(path, table.line_numbers[r], static_cast<int>(c) + 1, kPoseColumns[c],
                         "non-finite value");
      }
    }
    EstimateRow row;
    row.t_s = v[0];
    row.T_world_platform = Pose2(v[1], v[2], v[3]);
    trajectory.rows.push_back(row);
  }
  requireIncreasingTime(table);
  return trajectory;
}

Trajectory readTumTrajectory(const std::string& path) {
  Trajectory trajectory;
  trajectory.format = TrajectoryFormat::kTum;
  for (const TimedPose& pose : readTum(path)) {
    EstimateRow row;
    row.t_s = pose.t_s;
    row.T_world_platform = pose.T_world_platform;
    trajectory.rows.push_back(row);
  }
  return trajectory;
}

}  // namespace

TrajectoryFormat parseTrajectoryFormat(const std::string& text) {
  for (const TrajectoryFormat format : {TrajectoryFormat::kAuto, TrajectoryFormat::kOmniloc,
                                        TrajectoryFormat::kTum, TrajectoryFormat::kCsv}) {
    if (text == toString(format)) {
      return format;
    }
  }
  throw std::invalid_argument("unknown trajectory format '" + text +
                              "' (expected auto, omniloc, tum or csv)");
}

const char* toString(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kOmniloc:
      return "omniloc";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kCsv:
      return "csv";
  }
  return "auto";
}

double yawFromQuaternion(double qx, double qy, double qz, double qw) {
  // Row 0 and 1 of the rotation matrix times |q|^2, so that the norm cancels in atan2.
  return std::atan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz);
}

TrajectoryFormat detectTrajectoryFormat(const std::string& path) {
  const DataLine first = firstDataLine(path);
  if (first.number == 0) {
    throw InputError(path, 0, 0, "", "empty file: no header and no trajectory row");
  }
  if (first.text.find(',') != std::string::npos) {
    return csvFormatOf(path, first);
  }
  if (isTumRow(first.text)) {
    return TrajectoryFormat::kTum;
  }
  throw InputError(path, first.number, 0, "",
                   "not a trajectory: '" + shortened(first.text) + "' (a TUM row is '" +
                       kTumLayout +
                       "', eight numbers separated by blanks; a CSV trajectory has a header "
                       "starting t,x,y,psi)");
}

Trajectory readTrajectory(const std::string& path, TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto) {
    format = detectTrajectoryFormat(path);
  }
  Trajectory trajectory;
  if (format == TrajectoryFormat::kOmniloc) {
    trajectory.rows = readEstimate(path);
    trajectory.has_covariance = true;
  } else if (format == TrajectoryFormat::kTum) {
    trajectory = readTumTrajectory(path);
  } else {
    trajectory = readPoseCsv(path);
  }
  trajectory.format = format;
  requireRows(path, trajectory.rows.size());
  return trajectory;
}

std::vector<TimedPose> readTum(const std::string& path) {
  std::ifstream in = openInput(path);
  std::vector<TimedPose> poses;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    if (++line_number == 1) {
      skipByteOrderMark(line);
    }
    if (blankOrComment(line)) {
      continue;
    }
    const TimedPose pose = parseTumRow(path, line_number, line);
    if (!poses.empty() && !(pose.t_s > poses.back().t_s)) {
      throw InputError(path, line_number, 1, "t",
                       "time " + formatNumber(pose.t_s) + " does not increase (previous " +
                           formatNumber(poses.back().t_s) + ")");
    }
    poses.push_back(pose);
  }
  requireRows(path, poses.size());
  return poses;
}

}  // namespace omniloc::io
