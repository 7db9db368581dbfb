#pragma once
// A run's high-rate sensor files read sample by sample: odometry.csv, twist.csv, gyro.csv and
// tracker.csv (docs/run-format.md), so a replay of any length runs in bounded memory.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "omniloc/io/csv_reader.hpp"
#include "omniloc/kinematics/odometry_sample.hpp"
#include "omniloc/platform/platform.hpp"
#include "omniloc/sensors/gyro_model.hpp"
#include "omniloc/sensors/tracker_sample.hpp"
#include "omniloc/sensors/twist_sample.hpp"

namespace omniloc::io {

struct SampleReaderOptions {
  /// A non-finite value is an InputError naming line and column ("--strict"), instead of a
  /// sample the estimator rejects and counts.
  bool reject_non_finite = false;
  /// The increments' files (odometry, twist): a row stamped more than this after the row before
  /// it, and followed by a row back before it but after that row, is a time glitch (that row
  /// alone out of line): the row back is no error, so both reach the estimator, which holds the
  /// glitch and rejects it (FusionSettings::max_lead_s, docs/reliability.md "Held samples").
  /// nullopt: every time must increase.
  std::optional<double> time_glitch_lead_s;
};

/// Reads one of the files above, checking its header on opening (InputError naming the column
/// that differs). Rows are kept in file order with their non-finite values, except where the
/// file's rules say otherwise: the increments' time (odometry, twist) must increase (but for a
/// time glitch, with SampleReaderOptions::time_glitch_lead_s), and an InputError names the first
/// row where it does not.
template <typename Sample>
class SampleReader {
 public:
  /// `module_count`: the platform's, for odometry.csv (ignored for the other files).
  explicit SampleReader(const std::string& path, int module_count = 0,
                        SampleReaderOptions options = {});

  /// The next sample; false at the end of the file.
  bool next(Sample& sample);
  /// 1-based file line of the sample last read.
  int line() const { return csv_.line(); }
  const std::string& path() const { return csv_.path(); }

 private:
  void checkRow();

  CsvReader csv_;
  int module_count_ = 0;
  SampleReaderOptions options_;
  std::array<double, 1 + 2 * kMaxModules> values_{};
  bool have_time_ = false;
  double previous_time_ = 0.0;
  /// The row's time before the previous row, when the previous row was more than
  /// time_glitch_lead_s after it (a glitch, if the next row goes back).
  std::optional<double> before_lead_time_;
};

/// Every sample left in `reader`, in file order; `line_numbers` (optional) receives each one's
/// file line.
template <typename Sample>
std::vector<Sample> readAll(SampleReader<Sample>& reader, std::vector<int>* line_numbers);

using OdometryReader = SampleReader<OdometrySample>;
using TwistReader = SampleReader<TwistSample>;
using GyroReader = SampleReader<GyroSample>;
using TrackerReader = SampleReader<TrackerSample>;

/// odometry.csv's columns: t, drive_1, steer_1, ..., drive_n, steer_n.
std::vector<std::string> odometryColumns(int module_count);

}  // namespace omniloc::io
