// libFuzzer target: tracker_calibration.yaml (readTrackerCalibration, docs/run-format.md).
// Errors are an InputError (malformed YAML) or a ConfigError naming the key; a table read is
// valid (finite, PSD covariances, an unfolded mesh), its residual figures are standard
// deviations, and the estimator's TrackerCalibration accepts it.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/sensors/tracker_calibration.hpp"

using namespace omniloc;

namespace {

void checkStd(const std::optional<double>& value, const char* key) {
  if (value && !(std::isfinite(*value) && *value >= 0.0)) {
    fuzz::finding(std::string("readTrackerCalibration: ") + key + " " + std::to_string(*value) +
                  " is no standard deviation");
  }
}

/// Readings at the grid's measured points: inside the mesh, so each corrects to a finite fix.
void checkCorrections(const TrackerCalibration& calibration) {
  constexpr std::size_t kMostPoints = 16;  // enough to reach every cell kind; keeps it fast
  const std::vector<Eigen::Vector2d>& measured = calibration.grid().measured;
  for (std::size_t k = 0; k < std::min(measured.size(), kMostPoints); ++k) {
    const std::optional<CorrectedFix> fix = calibration.correct(measured[k]);
    if (fix) {
      fuzz::requireFinite(fix->p_world, "TrackerCalibration::correct: position");
      fuzz::requirePsd(fix->covariance, "TrackerCalibration::correct: covariance");
      fuzz::requireFinite(fix->systematic_std_m, "TrackerCalibration::correct: systematic std");
    }
  }
}

void checkTable(const io::TrackerCalibrationFile& table) {
  for (const Eigen::Vector2d& m : table.grid.measured) {
    fuzz::requireFinite(m, "readTrackerCalibration: measured");
  }
  for (const Eigen::Matrix2d& c : table.grid.covariance) {
    fuzz::requirePsd(c, "readTrackerCalibration: covariance");
  }
  checkStd(table.residual_std_m, "residual_std");
  checkStd(table.rms_raw_m, "rms_raw");
  checkStd(table.rms_corrected_m, "rms_corrected");
  // What the estimator does with the table (the systematic std: the table's, else 3 cm).
  fuzz::expectOnly<>([&] {
    const TrackerCalibration calibration(table.grid, table.residual_std_m.value_or(0.03),
                                         {.interpolation = table.interpolation});
    checkCorrections(calibration);
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      fuzz::writeScratchFile("tracker_calibration.yaml", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError, io::ConfigError>(
      [&] { checkTable(io::readTrackerCalibration(path)); });
  return 0;
}
