#pragma once
// The simulated gyro and tracker, driven by a simulated run's ground truth.

#include <vector>

#include "omniloc/sensors/gyro_model.hpp"
#include "omniloc/sensors/tracker_sample.hpp"
#include "omniloc/sim/simulator.hpp"

namespace omniloc {

/// Gyro readings at the odometry times (one clock, 125 Hz as on the reference platform): each
/// the mean raw rate over the interval it closes, Kg dpsi/dt + drift + noise, the noise's angle
/// variance Vdot_g dt + Vbar_g |dpsi| (3.16).
std::vector<GyroSample> simulateGyro(const SimulatorConfig& config,
                                     const std::vector<TimedPose>& groundtruth);

/// A gyro standing still for duration_s at the odometry rate, without simulating the platform:
/// what a multi-hour drift log needs.
std::vector<GyroSample> simulateStandstillGyro(const SimulatorConfig& config, double duration_s);

/// Tracker fixes at rate_hz: the distorted true position plus correlated noise, stamped with
/// the arrival time (measurement time + delay); fixes arriving after the run are dropped.
std::vector<TrackerSample> simulateTracker(const SimulatorConfig& config,
                                           const std::vector<TimedPose>& groundtruth);

/// Readings of a tracker survey: the platform stands at each point for survey_duration_s.
struct SurveyPoint {
  Eigen::Vector2d p_true;
  std::vector<Eigen::Vector2d> readings;
  bool check = false;  ///< a check point (cell centre), not part of the calibration grid
};
struct TrackerSurvey {
  std::vector<double> xs;
  std::vector<double> ys;
  std::vector<SurveyPoint> points;  ///< grid points (j * nx + i order), then check points
};

/// The lab's survey of the distortion field: every grid point, and the centre of every cell as
/// a check point of the correction, with its own noise stream. The probe stands at each
/// point plus its placement error (TrackerTruth::survey_placement_std_m); the survey records
/// the point.
TrackerSurvey simulateTrackerSurvey(const SimulatorConfig& config);

/// Whether the distortion / the noise are in force for the config's noise level.
bool trackerDistorted(const SimulatorConfig& config);

}  // namespace omniloc
