#pragma once
// The embeddable estimator: odometry, gyro and tracker samples in, pose and covariance out.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

#include "omniloc/filters/absolute_filter.hpp"
#include "omniloc/kinematics/wheel_admissibility.hpp"
#include "omniloc/odometry/dead_reckoning.hpp"
#include "omniloc/sensors/gyro_integrator.hpp"
#include "omniloc/sensors/tracker_calibration.hpp"
#include "omniloc/sensors/tracker_sample.hpp"
#include "omniloc/sensors/yaw_rate_magnitude.hpp"

namespace omniloc {

struct FusionSettings {
  bool use_gyro = true;
  bool use_tracker = true;

  GyroParameters gyro;
  /// Measure the drift as the mean rate over the standstill before the first motion (the
  /// thesis: 20 s before each run); needs at least min_standstill_s of it, else gyro.drift.
  bool drift_from_standstill = true;
  double min_standstill_s = 5.0;
  /// An odometry sample waits at most this long for the gyro to cover it, then goes alone.
  double gyro_max_wait_s = 0.05;
  /// Wheels misaligned by more than this (RMS, WheelAdmissibility) fight and slip: the
  /// odometry's heading then carries a systematic error the model (3.4) does not describe, and
  /// EKF1 takes the heading of such an interval from the gyro alone. Infinity: always fuse.
  double max_wheel_misalignment_rad = 3e-4;

  double tracker_delay_s = 0.18;        ///< tau: a fix arriving at t was measured at t - tau
  bool delay_compensation = true;       ///< false: fixes are used as if measured on arrival
  double tracker_min_interval_s = 0.0;  ///< use at most one fix per interval (1 / rate)
  /// The table's residual systematic error (its systematic std) as a bias state correlated
  /// over tracker_residual_length_m of travel (true), or as white noise added to every fix
  /// (false, the thesis's treatment). White noise averages away; the residual does not.
  bool tracker_residual_correlated = true;
  double tracker_residual_length_m = 0.5;
  /// Without a calibration table the raw fix is used with this std per axis [m].
  double uncalibrated_std_m = 0.05;
  Eigen::Vector2d tracker_lever_arm = Eigen::Vector2d::Zero();  ///< in the platform frame [m]
  /// A sample stamped more than this after the newest time seen is rejected as future [s].
  double max_lead_s = 0.5;

  AbsoluteFilterConfig absolute;  ///< a_max applies only when the tracker is used
};

struct GyroCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_time = 0;
  std::uint64_t ignored = 0;  ///< gyro disabled
};

struct TrackerCounters {
  std::uint64_t applied = 0;
  std::uint64_t gated = 0;
  std::uint64_t outside_calibration = 0;
  std::uint64_t too_old = 0;
  std::uint64_t future = 0;
  std::uint64_t skipped_rate = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t degenerate = 0;
  std::uint64_t ignored = 0;  ///< tracker disabled
  std::uint64_t pending = 0;  ///< waiting for odometry to reach their time (end of a replay)
};

struct EstimatorCounters {
  SampleCounters odometry;
  std::uint64_t odometry_with_gyro = 0;
  std::uint64_t odometry_without_gyro = 0;  ///< gyro enabled but not covering the interval
  /// Of odometry_with_gyro: intervals whose heading came from the gyro alone (wheels fighting).
  std::uint64_t odometry_heading_from_gyro = 0;
  GyroCounters gyro;
  TrackerCounters tracker;
  bool drift_measured = false;
  double drift_radps = 0.0;   ///< in use
  double standstill_s = 0.0;  ///< standstill the drift was measured over
  /// Std of the drift in use: sqrt(Vdot_g / standstill_s) when measured, else gyro.drift_std.
  double drift_std_radps = 0.0;
};

enum class TrackerOutcome : std::uint8_t {
  kApplied,
  kPending,  ///< measured after the filter's time; applied when odometry gets there
  kGated,
  kOutsideCalibration,
  kTooOld,
  kFuture,
  kSkippedRate,
  kRejectedNonFinite,
  kDegenerate,
  kIgnored,
};

/// The two-stage filter of thesis Chapter 4 (Fig. 4.1): per odometry interval, EKF1 fuses the
/// wheels' increment with the gyro's (fuseGyroIncrement), and EKF2 (AbsoluteFilter) integrates
/// it and fuses calibrated tracker fixes at the time they were measured. Feed samples of any
/// sensor in arrival order; each call does a bounded amount of work and allocates nothing
/// (all buffers are sized at construction). Replay and online use are the same calls.
class Estimator {
 public:
  Estimator(const OdometryModel& model, const FusionSettings& settings,
            std::optional<TrackerCalibration> calibration, const Pose2& T_world_platform_initial,
            const Eigen::Matrix3d& initial_covariance = Eigen::Matrix3d::Zero());

  SampleOutcome addOdometry(const OdometrySample& sample);
  SampleOutcome addGyro(const GyroSample& sample);
  TrackerOutcome addTracker(const TrackerSample& sample);

  /// Current estimate (at the newest processed odometry time).
  const Pose2& pose() const { return filter_.pose(); }
  Eigen::Matrix3d covariance() const { return filter_.covariance(); }
  double time() const { return filter_.time(); }
  /// The estimate at a past time, within the history (about 2 s by default).
  std::optional<PoseEstimate> estimateAt(double t_s) const { return filter_.estimateAt(t_s); }
  /// Odometry intervals processed so far; recentStep(0) is the newest one's estimate.
  std::uint64_t stepCount() const { return filter_.stepCount(); }
  PoseEstimate recentStep(std::size_t age) const { return filter_.recent(age); }
  bool started() const { return reference_.has_value(); }

  /// Counters, with pending fixes counted as pending.
  EstimatorCounters counters() const;
  const FusionSettings& settings() const { return settings_; }

 private:
  static constexpr std::size_t kOdometryQueue = 64;
  static constexpr std::size_t kFixQueue = 16;

  void processPending();
  void processInterval(const OdometrySample& current);
  void updateStandstill(const OdometryIncrement& step, double t_s);
  bool wheelsFighting(const OdometryIncrement& step) const;
  void applyPendingFixes();
  TrackerOutcome applyFix(const AbsoluteFix& fix);
  /// What becomes of a reading off the table's mesh: kGated when it fails the chi-square gate
  /// against the estimate at t_measured even with its error taken as the table's
  /// rawErrorBound() (an outlier, not a genuine fix beyond the survey); kTooOld when measured
  /// before the history; else kOutsideCalibration (also when measured after the newest state,
  /// with nothing yet to test it against).
  TrackerOutcome offMeshOutcome(const Eigen::Vector2d& p_raw, double t_measured) const;
  void noteTime(double t_s);

  OdometryModel model_;
  FusionSettings settings_;
  std::optional<TrackerCalibration> calibration_;
  SteeringDirectionCache directions_;
  WheelAdmissibility admissibility_;
  RolledDistanceSmoother distances_;
  GyroIntegrator gyro_;
  AbsoluteFilter filter_;

  std::optional<OdometrySample> reference_;  ///< last sample processed into the filter
  std::optional<double> last_queued_t_;
  std::array<OdometrySample, kOdometryQueue> odometry_queue_{};
  std::size_t odometry_head_ = 0;
  std::size_t odometry_count_ = 0;
  std::array<AbsoluteFix, kFixQueue> fix_queue_{};
  std::size_t fix_count_ = 0;

  bool motion_started_ = false;
  double standstill_end_t_ = 0.0;
  double drift_radps_ = 0.0;
  YawRateMagnitude yaw_rate_;  ///< sizes (3.16); see its header
  /// The gyro's angle at the last processed odometry time: the next interval's start. (Later
  /// gyro readings cannot change an interpolation between readings already held.)
  struct GyroAngle {
    double t_s;
    double theta_rad;
  };
  std::optional<GyroAngle> last_gyro_angle_;
  std::optional<double> next_fix_due_t_;
  double newest_t_ = -std::numeric_limits<double>::infinity();
  EstimatorCounters counters_;
};

}  // namespace omniloc
