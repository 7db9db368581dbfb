#include "omniloc/io/landmark_files.hpp"

#include <cmath>
#include <map>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/sample_reader.hpp"
#include "omniloc/io/text_file_writer.hpp"

namespace omniloc::io {

namespace {

/// Ids are read as numbers (readCsv's rules), so "7.5", "nan" or 1e300 must be refused here.
/// Beyond 2^53 a double no longer holds every integer, so two ids could read as one.
std::int64_t integerId(const CsvTable& table, std::size_t r, int column) {
  const double value = table.rows[r][column - 1];
  constexpr double kLargestExact = 9007199254740992.0;  // 2^53
  if (!std::isfinite(value) || value != std::floor(value) || std::abs(value) > kLargestExact) {
    throw InputError(table.path, table.line_numbers[r], column, table.header[column - 1],
                     "expected an integer id, got " + formatNumber(value));
  }
  return static_cast<std::int64_t>(value);
}

/// Several sightings share a time, so equal times are allowed; non-finite times are left for the
/// estimator to reject and count, as requireIncreasingTime does.
void requireNonDecreasingTime(const CsvTable& table) {
  bool have_previous = false;
  double previous = 0.0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const double t = table.rows[r][0];
    if (!std::isfinite(t)) {
      continue;
    }
    if (have_previous && t < previous) {
      throw InputError(
          table.path, table.line_numbers[r], 1, table.header[0],
          "time " + formatNumber(t) + " goes backwards (previous " + formatNumber(previous) + ")");
    }
    previous = t;
    have_previous = true;
  }
}

}  // namespace

std::vector<TwistSample> readTwist(const std::string& path, std::vector<int>* line_numbers) {
  TwistReader reader(path);
  return readAll(reader, line_numbers);
}

void writeTwist(const std::string& path, const std::vector<TwistSample>& samples) {
  TextFileWriter out(path);
  out.text("t,vx,vy,omega\n");
  for (const TwistSample& s : samples) {
    out.row({s.t_s, s.vx_mps, s.vy_mps, s.omega_radps});
  }
  out.commit();
}

LandmarkMap readLandmarkMap(const std::string& path) {
  const CsvTable table = readCsv(path);
  requireHeader(table, {"id", "x", "y"});
  std::vector<Landmark> landmarks;
  landmarks.reserve(table.rows.size());
  std::map<std::int64_t, int> line_of_id;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::int64_t id = integerId(table, r, 1);
    const int line = table.line_numbers[r];
    if (const auto [it, inserted] = line_of_id.emplace(id, line); !inserted) {
      throw InputError(path, line, 1, "id",
                       "landmark " + std::to_string(id) + " appears twice (first on line " +
                           std::to_string(it->second) + ")");
    }
    for (int c = 2; c <= 3; ++c) {
      if (!std::isfinite(table.rows[r][c - 1])) {
        throw InputError(path, line, c, table.header[c - 1],
                         "a landmark's position must be finite");
      }
    }
    landmarks.push_back({id, {table.rows[r][1], table.rows[r][2]}});
  }
  return LandmarkMap(std::move(landmarks));
}

void writeLandmarkMap(const std::string& path, const LandmarkMap& map) {
  std::string text = "id,x,y\n";
  for (const Landmark& l : map.landmarks()) {
    text += std::to_string(l.id) + "," + formatNumber(l.p_world.x()) + "," +
            formatNumber(l.p_world.y()) + "\n";
  }
  writeFileAtomically(path, text);
}

std::vector<LandmarkObservation> readLandmarkObservations(const std::string& path,
                                                          std::vector<int>* line_numbers) {
  const CsvTable table = readCsv(path);
  requireHeader(table, {"t", "id", "range", "bearing"});
  requireNonDecreasingTime(table);
  std::vector<LandmarkObservation> out;
  out.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    out.push_back({row[0], integerId(table, r, 2), row[2], row[3]});
  }
  keepLines(table, line_numbers);
  return out;
}

void writeLandmarkObservations(const std::string& path,
                               const std::vector<LandmarkObservation>& observations) {
  std::string text = "t,id,range,bearing\n";
  for (const LandmarkObservation& o : observations) {
    text += formatNumber(o.t_s) + "," + std::to_string(o.id) + "," + formatNumber(o.range_m) + "," +
            formatNumber(o.bearing_rad) + "\n";
  }
  writeFileAtomically(path, text);
}

}  // namespace omniloc::io
