#pragma once
// Reading recorded runs into the inputs of the calibration procedures.

#include <optional>
#include <string>

#include "omniloc/calibration/gyro_calibration.hpp"
#include "omniloc/calibration/odometry_calibration.hpp"
#include "omniloc/calibration/tracker_delay.hpp"
#include "omniloc/experiments/run_pipeline.hpp"

namespace omniloc {

/// The series a run belongs to, from run.yaml's scenario (kind, track, speed, direction);
/// "recorded" when run.yaml has none.
std::string seriesLabel(const io::RunInfo& info);

/// One run directory as odometry calibration input: dead reckoning with unit noise (independent
/// and common-mode), compared with the measured end pose: end_pose.csv (`x,y,psi`, one row) if
/// present, else the last row of groundtruth.csv. The estimator's initial pose is the run's.
OdometryRun odometryRunFromDirectory(const std::string& run_dir,
                                     std::optional<KinematicsMethod> kinematics);

/// The same from samples in memory (`source` names the run in errors).
OdometryRun odometryRun(const io::RunInfo& info, const std::vector<OdometrySample>& samples,
                        const Pose2& measured_end_pose, std::optional<KinematicsMethod> kinematics,
                        const std::string& source);

/// One circle run as gyro calibration input: drift from the standstill before the motion
/// (odometry shows when it starts), raw and true heading change over the motion.
GyroTurn gyroTurnFromDirectory(const std::string& run_dir);
GyroTurn gyroTurn(const io::RunInfo& info, const std::vector<OdometrySample>& odometry,
                  const std::vector<GyroSample>& gyro, const std::vector<TimedPose>& truth,
                  const std::string& source);

/// The tracker delay of a run: its calibrated fixes aligned with its odometry + gyro dead
/// reckoning around each start and stop of the platform (estimateTrackerDelay).
TrackerDelayEstimate trackerDelayFromRun(const io::RunInfo& info, const RunSamples& samples,
                                         const std::optional<TrackerCalibration>& calibration,
                                         double lo_s, double hi_s);

}  // namespace omniloc
