#include "omniloc/io/stereo_files.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"

namespace omniloc::io {

namespace {

const std::vector<std::string> kReadingHeader{"t",      "frame",   "landmark_id", "u_left",
                                              "v_left", "u_right", "v_right"};
const std::vector<std::string> kFrameHeader{"t", "frame", "left_file", "right_file"};

/// Integers are read as numbers, so "7.5", "nan" or 1e300 must be refused here. Beyond 2^53 a
/// double no longer holds every integer, so two frames could read as one.
std::int64_t integerField(const std::string& path, int line, int column, const std::string& name,
                          double value, std::int64_t smallest) {
  constexpr double kLargestExact = 9007199254740992.0;  // 2^53
  if (!std::isfinite(value) || value != std::floor(value) || std::abs(value) > kLargestExact) {
    throw InputError(path, line, column, name, "expected an integer, got " + formatNumber(value));
  }
  const auto integer = static_cast<std::int64_t>(value);
  if (integer < smallest) {
    throw InputError(path, line, column, name,
                     "must be >= " + std::to_string(smallest) + ", got " + std::to_string(integer));
  }
  return integer;
}

/// Several readings share a frame: times and frames must not decrease, and one frame has one
/// time. Non-finite times are left for the estimator to reject and count.
void requireFrameOrder(const CsvTable& table) {
  bool have_previous = false;
  double previous_t = 0.0;
  double previous_frame = 0.0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const double t = table.rows[r][0];
    const double frame = table.rows[r][1];
    const int line = table.line_numbers[r];
    if (have_previous && frame < previous_frame) {
      throw InputError(table.path, line, 2, "frame",
                       "frame " + formatNumber(frame) + " goes backwards (previous " +
                           formatNumber(previous_frame) + ")");
    }
    if (!std::isfinite(t)) {
      continue;
    }
    if (have_previous && t < previous_t) {
      throw InputError(table.path, line, 1, "t",
                       "time " + formatNumber(t) + " goes backwards (previous " +
                           formatNumber(previous_t) + ")");
    }
    if (have_previous && frame == previous_frame && t != previous_t) {
      throw InputError(table.path, line, 1, "t",
                       "frame " + formatNumber(frame) + " has two times (" +
                           formatNumber(previous_t) + " and " + formatNumber(t) + ")");
    }
    previous_t = t;
    previous_frame = frame;
    have_previous = true;
  }
}

double numberField(const std::string& path, int line, int column, const std::string& text) {
  const std::string& name = kFrameHeader[column - 1];
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw InputError(path, line, column, name, "expected a number, got '" + text + "'");
  }
  return value;
}

void requireHeaderFields(const std::string& path, int line, const std::vector<std::string>& got) {
  for (std::size_t c = 0; c < kFrameHeader.size(); ++c) {
    const int column = static_cast<int>(c) + 1;
    if (c >= got.size()) {
      throw InputError(path, line, column, kFrameHeader[c], "missing column");
    }
    if (got[c] != kFrameHeader[c]) {
      throw InputError(path, line, column, kFrameHeader[c],
                       "header has '" + got[c] + "' where '" + kFrameHeader[c] + "' is expected");
    }
  }
  if (got.size() > kFrameHeader.size()) {
    throw InputError(path, line, static_cast<int>(kFrameHeader.size()) + 1,
                     got[kFrameHeader.size()], "unexpected extra column");
  }
}

std::string fileField(const std::string& path, int line, int column, const std::string& text) {
  const std::string& name = kFrameHeader[column - 1];
  if (text.empty()) {
    throw InputError(path, line, column, name, "empty file name");
  }
  // What writeStereoFrames refuses to write (a comma cannot get here: it splits the field).
  if (text.find_first_of("\"\r") != std::string::npos) {
    throw InputError(path, line, column, name, "a file name must hold no quote or line break");
  }
  if (std::filesystem::path(text).is_absolute()) {
    throw InputError(path, line, column, name,
                     "'" + text + "' must be relative to the run directory");
  }
  return text;
}

StereoFrameFiles parseFrameRow(const std::string& path, int line,
                               const std::vector<std::string>& fields) {
  const int expected = static_cast<int>(kFrameHeader.size());
  const int got = static_cast<int>(fields.size());
  if (got < expected) {
    throw InputError(
        path, line, got + 1, kFrameHeader[got],
        "missing (row has " + std::to_string(got) + " of " + std::to_string(expected) + " fields)");
  }
  if (got > expected) {
    throw InputError(
        path, line, expected + 1, "",
        "row has " + std::to_string(got) + " fields, header has " + std::to_string(expected));
  }
  StereoFrameFiles row;
  row.t_s = numberField(path, line, 1, fields[0]);
  if (!std::isfinite(row.t_s)) {
    throw InputError(path, line, 1, "t", "a frame's time must be finite");
  }
  row.frame = integerField(path, line, 2, "frame", numberField(path, line, 2, fields[1]), 0);
  row.left_file = fileField(path, line, 3, fields[2]);
  row.right_file = fileField(path, line, 4, fields[3]);
  return row;
}

void requireIncreasing(const std::string& path, int line, const StereoFrameFiles& previous,
                       const StereoFrameFiles& row) {
  if (!(row.t_s > previous.t_s)) {
    throw InputError(path, line, 1, "t",
                     "time " + formatNumber(row.t_s) + " does not increase (previous " +
                         formatNumber(previous.t_s) + ")");
  }
  if (!(row.frame > previous.frame)) {
    throw InputError(path, line, 2, "frame",
                     "frame " + std::to_string(row.frame) + " does not increase (previous " +
                         std::to_string(previous.frame) + ")");
  }
}

void requireWritableName(const std::string& name) {
  if (name.empty() || name.find_first_of(",\"\n\r") != std::string::npos || trim(name) != name) {
    throw std::invalid_argument("stereo frames: file name '" + name +
                                "' cannot be written to a CSV field");
  }
}

}  // namespace

std::vector<StereoReading> readStereoReadings(const std::string& path,
                                              std::vector<int>* line_numbers) {
  const CsvTable table = readCsv(path);
  requireHeader(table, kReadingHeader);
  std::vector<StereoReading> out;
  out.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    const int line = table.line_numbers[r];
    StereoReading reading;
    reading.t_s = row[0];
    reading.frame = integerField(path, line, 2, "frame", row[1], 0);
    reading.landmark_id = integerField(path, line, 3, "landmark_id", row[2], -1);
    reading.pixels = {row[3], row[4], row[5], row[6]};
    out.push_back(reading);
  }
  requireFrameOrder(table);
  keepLines(table, line_numbers);
  return out;
}

void writeStereoReadings(const std::string& path, const std::vector<StereoReading>& readings) {
  std::string text = "t,frame,landmark_id,u_left,v_left,u_right,v_right\n";
  for (const StereoReading& r : readings) {
    text += formatNumber(r.t_s) + "," + std::to_string(r.frame) + "," +
            std::to_string(r.landmark_id) + "," + formatNumber(r.pixels.u_left) + "," +
            formatNumber(r.pixels.v_left) + "," + formatNumber(r.pixels.u_right) + "," +
            formatNumber(r.pixels.v_right) + "\n";
  }
  writeFileAtomically(path, text);
}

std::vector<StereoFrameFiles> readStereoFrames(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path, 0, 0, "",
                     std::filesystem::exists(path) ? "cannot be read" : "no such file");
  }
  std::vector<StereoFrameFiles> frames;
  bool have_header = false;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (blankOrComment(line)) {
      continue;
    }
    const std::vector<std::string> fields = splitFields(trim(line));
    if (!have_header) {
      requireHeaderFields(path, line_number, fields);
      have_header = true;
      continue;
    }
    StereoFrameFiles row = parseFrameRow(path, line_number, fields);
    if (!frames.empty()) {
      requireIncreasing(path, line_number, frames.back(), row);
    }
    frames.push_back(std::move(row));
  }
  if (!have_header) {
    throw InputError(path, 0, 0, "", "empty file: no header line");
  }
  return frames;
}

void writeStereoFrames(const std::string& path, const std::vector<StereoFrameFiles>& frames) {
  std::string text = "t,frame,left_file,right_file\n";
  for (const StereoFrameFiles& f : frames) {
    requireWritableName(f.left_file);
    requireWritableName(f.right_file);
    text += formatNumber(f.t_s) + "," + std::to_string(f.frame) + "," + f.left_file + "," +
            f.right_file + "\n";
  }
  writeFileAtomically(path, text);
}

}  // namespace omniloc::io
