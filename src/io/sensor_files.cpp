#include "omniloc/io/sensor_files.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/sample_reader.hpp"
#include "omniloc/io/text_file_writer.hpp"

namespace omniloc::io {

std::vector<GyroSample> readGyro(const std::string& path, std::vector<int>* line_numbers) {
  GyroReader reader(path);
  return readAll(reader, line_numbers);
}

void writeGyro(const std::string& path, const std::vector<GyroSample>& samples) {
  TextFileWriter out(path);
  out.text("t,rate\n");
  for (const GyroSample& s : samples) {
    out.row({s.t_s, s.rate_radps});
  }
  out.commit();
}

std::vector<TrackerSample> readTracker(const std::string& path, std::vector<int>* line_numbers) {
  TrackerReader reader(path);
  return readAll(reader, line_numbers);
}

void writeTracker(const std::string& path, const std::vector<TrackerSample>& samples) {
  TextFileWriter out(path);
  out.text("t,x,y\n");
  for (const TrackerSample& s : samples) {
    out.row({s.t_s, s.p_raw.x(), s.p_raw.y()});
  }
  out.commit();
}

namespace {

/// Far more points than any survey has (the thesis's grid has 49).
constexpr int kMaxSurveyPoint = 1'000'000;

}  // namespace

SurveyFile readSurvey(const std::string& path) {
  const CsvTable table = readCsv(path);
  requireHeader(table, {"point", "check", "x_true", "y_true", "x", "y"});
  std::map<int, SurveyReadings> grid;
  std::map<int, SurveyReadings> check;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& row = table.rows[r];
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (!std::isfinite(row[c])) {
        throw InputError(path, table.line_numbers[r], static_cast<int>(c) + 1, table.header[c],
                         "non-finite value in a survey");
      }
    }
    // Range-checked before the conversion to int (3e9 would be undefined behaviour).
    const bool bad_point = row[0] < 0 || row[0] != std::floor(row[0]) || row[0] > kMaxSurveyPoint;
    if (bad_point || (row[1] != 0.0 && row[1] != 1.0)) {
      throw InputError(path, table.line_numbers[r], bad_point ? 1 : 2,
                       bad_point ? "point" : "check",
                       "point must be an index from 0 to " + std::to_string(kMaxSurveyPoint) +
                           " and check 0 or 1");
    }
    SurveyReadings& point = (row[1] == 1.0 ? check : grid)[static_cast<int>(row[0])];
    const Eigen::Vector2d p_true(row[2], row[3]);
    if (!point.readings.empty() && (point.p_true - p_true).norm() > 1e-9) {
      throw InputError(
          path, table.line_numbers[r], 3, "x_true",
          "point " + std::to_string(static_cast<int>(row[0])) + " changes its true position");
    }
    point.p_true = p_true;
    point.readings.emplace_back(row[4], row[5]);
  }
  SurveyFile survey;
  for (const auto& [index, point] : grid) {
    survey.xs.push_back(point.p_true.x());
    survey.ys.push_back(point.p_true.y());
  }
  auto distinct = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    v.erase(
        std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
        v.end());
  };
  distinct(survey.xs);
  distinct(survey.ys);
  // Grid points in j * nx + i order, whatever their indices in the file; a missing one leaves
  // a hole that calibrateTrackerSurvey reports.
  survey.grid_points.assign(survey.xs.size() * survey.ys.size(), SurveyReadings{});
  for (const auto& [index, point] : grid) {
    const auto i = std::lower_bound(survey.xs.begin(), survey.xs.end(), point.p_true.x() - 1e-9) -
                   survey.xs.begin();
    const auto j = std::lower_bound(survey.ys.begin(), survey.ys.end(), point.p_true.y() - 1e-9) -
                   survey.ys.begin();
    survey.grid_points[j * survey.xs.size() + i] = point;
  }
  for (std::size_t k = 0; k < survey.grid_points.size(); ++k) {
    SurveyReadings& p = survey.grid_points[k];
    if (p.readings.empty()) {
      p.p_true = {survey.xs[k % survey.xs.size()], survey.ys[k / survey.xs.size()]};
    }
  }
  for (const auto& [index, point] : check) {
    survey.check_points.push_back(point);
  }
  return survey;
}

void writeSurvey(const std::string& path, const SurveyFile& survey) {
  std::string text = "point,check,x_true,y_true,x,y\n";
  auto write = [&](const std::vector<SurveyReadings>& points, int check) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::string prefix = std::to_string(k) + "," + std::to_string(check) + "," +
                                 formatNumber(points[k].p_true.x()) + "," +
                                 formatNumber(points[k].p_true.y()) + ",";
      for (const Eigen::Vector2d& r : points[k].readings) {
        text += prefix + formatNumber(r.x()) + "," + formatNumber(r.y()) + "\n";
      }
    }
  };
  write(survey.grid_points, 0);
  write(survey.check_points, 1);
  writeFileAtomically(path, text);
}

}  // namespace omniloc::io
