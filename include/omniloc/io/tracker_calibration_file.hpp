#pragma once
// The tracker calibration table as YAML (docs/run-format.md, tracker_calibration.yaml).

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>

#include "omniloc/calibration/tracker_survey_calibration.hpp"

namespace omniloc::io {

/// What the file holds: the grid and, when the survey had check points, the measured residual.
struct TrackerCalibrationFile {
  TrackerGrid grid;
  /// `interpolation: bilinear | curvature`; files without the key (format 1 before it) were
  /// measured bilinear.
  TrackerInterpolation interpolation = TrackerInterpolation::kBilinear;
  std::optional<double> residual_std_m;
  /// `placement_std`: the survey probe's placement error per axis [m]; files without it: 0.
  double placement_std_m = 0.0;
  /// `noise_correlation_time`: the tracker noise's, as the survey saw it [s]; files without
  /// it: 0 (white).
  double noise_correlation_time_s = 0.0;
  std::optional<double> rms_raw_m;
  std::optional<double> rms_corrected_m;
};

TrackerCalibrationFile readTrackerCalibration(const std::string& path);
/// The same from a YAML node (the `tracker.calibration` map of an estimator config); `source`
/// names it in errors.
TrackerCalibrationFile trackerCalibrationFromYaml(const YAML::Node& root,
                                                  const std::string& source);
void writeTrackerCalibration(const std::string& path, const TrackerSurveyCalibration& calibration);
/// The table as the YAML map that file holds (also the `tracker.calibration` of a config).
YAML::Node trackerCalibrationToYaml(const TrackerSurveyCalibration& calibration);

}  // namespace omniloc::io
