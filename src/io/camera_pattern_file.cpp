#include "omniloc/io/camera_pattern_file.hpp"

#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"

namespace omniloc::io {

namespace {

const std::vector<std::string> kHeader = {"frame",  "marker", "x",       "y",      "z",
                                          "u_left", "v_left", "u_right", "v_right"};

/// frame and marker are read as numbers (readCsv's rules), so 1.5 or -1 are refused here.
std::int64_t index(const CsvTable& table, std::size_t r, int column) {
  const double value = table.rows[r][column - 1];
  constexpr double kLargestExact = 9007199254740992.0;  // 2^53
  if (!(value >= 0.0) || value != std::floor(value) || value > kLargestExact) {
    throw InputError(table.path, table.line_numbers[r], column, table.header[column - 1],
                     "expected an integer >= 0, got " + formatNumber(value));
  }
  return static_cast<std::int64_t>(value);
}

void requireFinite(const CsvTable& table, std::size_t r) {
  for (int c = 3; c <= 9; ++c) {
    if (!std::isfinite(table.rows[r][c - 1])) {
      throw InputError(
          table.path, table.line_numbers[r], c, table.header[c - 1],
          "a calibration reading must be finite, got " + formatNumber(table.rows[r][c - 1]));
    }
  }
}

struct FirstSight {
  Eigen::Vector3d p_camera;
  int line = 0;
};

/// A marker is fixed on the pattern: its position must read the same in every frame.
void requireFixedMarker(const CsvTable& table, std::size_t r, const CameraPatternReading& reading,
                        std::map<std::int64_t, FirstSight>& first) {
  const int line = table.line_numbers[r];
  const auto [it, inserted] = first.try_emplace(reading.marker, FirstSight{reading.p_camera, line});
  if (inserted) {
    return;
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (reading.p_camera(axis) != it->second.p_camera(axis)) {
      throw InputError(table.path, line, 3 + axis, table.header[2 + axis],
                       "marker " + std::to_string(reading.marker) +
                           " moved: " + formatNumber(reading.p_camera(axis)) + " here, " +
                           formatNumber(it->second.p_camera(axis)) + " on line " +
                           std::to_string(it->second.line));
    }
  }
}

}  // namespace

CameraPatternRecording readCameraPattern(const std::string& path) {
  const CsvTable table = readCsv(path);
  requireHeader(table, kHeader);
  CameraPatternRecording out;
  out.reserve(table.rows.size());
  std::map<std::int64_t, FirstSight> first;
  std::set<std::pair<std::int64_t, std::int64_t>> seen;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    CameraPatternReading reading;
    reading.frame = index(table, r, 1);
    reading.marker = index(table, r, 2);
    requireFinite(table, r);
    reading.p_camera = {row[2], row[3], row[4]};
    reading.pixels = {row[5], row[6], row[7], row[8]};
    if (!seen.emplace(reading.frame, reading.marker).second) {
      throw InputError(path, table.line_numbers[r], 2, "marker",
                       "marker " + std::to_string(reading.marker) + " appears twice in frame " +
                           std::to_string(reading.frame));
    }
    requireFixedMarker(table, r, reading, first);
    out.push_back(reading);
  }
  if (out.empty()) {
    throw InputError(path, table.header_line, 0, "", "no readings");
  }
  return out;
}

void writeCameraPattern(const std::string& path, const CameraPatternRecording& readings) {
  std::string text = "frame,marker,x,y,z,u_left,v_left,u_right,v_right\n";
  for (const CameraPatternReading& r : readings) {
    text += std::to_string(r.frame) + "," + std::to_string(r.marker) + "," +
            formatNumber(r.p_camera.x()) + "," + formatNumber(r.p_camera.y()) + "," +
            formatNumber(r.p_camera.z()) + "," + formatNumber(r.pixels.u_left) + "," +
            formatNumber(r.pixels.v_left) + "," + formatNumber(r.pixels.u_right) + "," +
            formatNumber(r.pixels.v_right) + "\n";
  }
  writeFileAtomically(path, text);
}

}  // namespace omniloc::io
