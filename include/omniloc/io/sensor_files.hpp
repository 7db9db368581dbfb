#pragma once
// gyro.csv, tracker.csv and survey.csv of the run format (docs/run-format.md).

#include <string>
#include <vector>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/sensors/gyro_model.hpp"
#include "omniloc/sensors/tracker_sample.hpp"

namespace omniloc::io {

/// `t,rate`. Rows are kept in file order and non-finite values are kept: the estimator rejects
/// (and counts) bad samples, including times that go backwards. `line_numbers` (optional)
/// receives each row's file line.
std::vector<GyroSample> readGyro(const std::string& path, std::vector<int>* line_numbers = nullptr);
void writeGyro(const std::string& path, const std::vector<GyroSample>& samples);

/// `t,x,y` with t the arrival time; same rules as readGyro.
std::vector<TrackerSample> readTracker(const std::string& path,
                                       std::vector<int>* line_numbers = nullptr);
void writeTracker(const std::string& path, const std::vector<TrackerSample>& samples);

/// A grid survey, `point,check,x_true,y_true,x,y`, one row per reading; `check` is 1 for a check
/// point (not part of the grid). The grid axes come from the distinct true coordinates of
/// the grid points.
struct SurveyFile {
  std::vector<double> xs;
  std::vector<double> ys;
  std::vector<SurveyReadings> grid_points;  ///< j * nx + i order
  std::vector<SurveyReadings> check_points;
};
SurveyFile readSurvey(const std::string& path);
void writeSurvey(const std::string& path, const SurveyFile& survey);

}  // namespace omniloc::io
