#pragma once
// The twist odometry's model (TwistParameters) from runs with ground truth.

#include <vector>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/odometry/twist_odometry_model.hpp"
#include "omniloc/sensors/twist_sample.hpp"

namespace omniloc {

/// One recorded run: its logged twist and its true trajectory.
struct TwistRun {
  std::vector<TwistSample> twist;
  std::vector<TimedPose> truth;
};

struct TwistCalibrationOptions {
  double window_s = 1.0;  ///< length of the windows the increments are compared over
  double latency_min_s = -0.5;
  double latency_max_s = 0.5;
  double latency_step_s = 0.01;
};

struct TwistCalibration {
  TwistParameters parameters;
  int windows = 0;               ///< windows used (within the truth, no gap), all runs
  double rms_heading_rad = 0.0;  ///< of the heading increment per window, at the fit
  double rms_forward_m = 0.0;    ///< of the forward increment per window, at the fit
  /// The heading residual RMS at each latency tried: its minimum is the fit's.
  std::vector<std::pair<double, double>> latency_curve;
};

/// Compares the logged twist, integrated over windows of window_s, with the truth's increments
/// over the same windows, pooled over every run (one model for one kind of robot):
/// - the latency: the shift of the log's stamps (scanned over [latency_min_s, latency_max_s])
///   that minimises the heading increments' residual after the scale fit, refined by a
///   parabola through the best three; with two runs or more, latency_std_s is the spread of
///   the runs' own best latencies (on the scan's grid);
/// - the scales: least squares of the true on the logged forward and heading increments; with
///   two runs or more, scale_angular_std is the spread of the runs' own angular scales about
///   the pooled one (one robot of the kind against the kind);
/// - the variances, in the error model's own form (var = basis x |ds| or |dpsi| per window),
///   by least squares of the squared window errors on |ds| and |dpsi| (non-negative), as the
///   thesis estimated Vo, each window weighted by its expected squared error's inverse square
///   (iterated), the efficient weights for squared Gaussian errors. The windows' errors also hold what is correlated over the window
///   (a scale error of one run), so the bases are what the filter needs at that time scale.
/// Throws std::invalid_argument when no window lies within a run's truth.
TwistCalibration calibrateTwist(const std::vector<TwistRun>& runs,
                                const TwistCalibrationOptions& options = {});

}  // namespace omniloc
