#pragma once
// EKF2 of the thesis (4.15-4.17): the absolute pose, with a history for late measurements.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "omniloc/filters/ekf_update.hpp"
#include "omniloc/filters/measurement_model.hpp"
#include "omniloc/odometry/odometry_model.hpp"

namespace omniloc {

struct AbsoluteFilterConfig {
  /// a_max per increment axis [m/s^2, m/s^2, rad/s^2]: the time update adds
  /// sigma_a = a_max dt^2 / 2 per axis to the increment's covariance (4.16-4.17), for the
  /// motion within an interval that the constant-curvature integration does not see.
  Eigen::Vector3d max_acceleration{0.5, 0.5, 0.5};
  bool acceleration_noise = true;
  /// Position fixes (applyFix) whose NIS exceeds the chi-square quantile (2 dof) at this
  /// probability are gated. (A Measurement carries its own gate.)
  double gate_probability = 0.999;
  /// Steps kept for late fixes: 256 steps at 125 Hz is about 2 s.
  std::size_t history_steps = 256;
  /// The fixes' residual systematic error (what the calibration table leaves, std
  /// AbsoluteFix::systematic_std_m at the fix) as a bias state (true): b = sigma(fix) beta,
  /// with beta (2, world frame) first-order Gauss-Markov in distance travelled, unit
  /// stationary variance, correlation length bias_length_m. Standing still it stays put, so
  /// the filter cannot average it away as it could white noise. false: the residual's
  /// variance is added to each fix as white noise, as the thesis did.
  bool bias_state = false;
  double bias_length_m = 0.5;
};

/// An absolute position fix of a sensor mounted at `lever_arm` in the platform frame,
/// measured at t_s: z = p + R(psi) lever_arm + noise (a kPositionFix Measurement, gated at the
/// filter's gate_probability).
struct AbsoluteFix {
  double t_s = 0.0;
  Eigen::Vector2d z_world = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  Eigen::Vector2d lever_arm = Eigen::Vector2d::Zero();
  double systematic_std_m = 0.0;  ///< the residual systematic error at this fix, per axis
};

enum class MeasurementOutcome : std::uint8_t {
  kApplied,       ///< used
  kDownweighted,  ///< used, with R inflated by the Huber weight
  kGated,         ///< NIS above the gate: an outlier, not used
  kTooOld,        ///< measured before the oldest step kept
  kFuture,  ///< measured after the newest step (the caller holds it until the filter gets there)
  kDegenerate,  ///< innovation covariance not positive definite
  kStepFull,    ///< too many measurements at one step to keep for re-propagation
};

struct MeasurementResult {
  MeasurementOutcome outcome = MeasurementOutcome::kApplied;
  double nis = 0.0;
  Eigen::Vector2d innovation = Eigen::Vector2d::Zero();
  /// World-frame platform velocity over the step the measurement was applied at [m/s].
  Eigen::Vector2d velocity_world = Eigen::Vector2d::Zero();
  std::size_t steps_repropagated = 0;
};

struct PoseEstimate {
  double t_s = 0.0;
  Pose2 T_world_platform;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// State (x, y, psi, beta_x, beta_y, epsilon) with covariance: the pose, the fixes' normalised
/// bias (see AbsoluteFilterConfig::bias_state) and the error epsilon of the gyro drift in use
/// [rad/s] (see setDriftErrorVariance); pose() and covariance() are the pose part. Each
/// increment is corrected by its drift_jacobian_s times the estimate of epsilon, and epsilon's
/// uncertainty enters the pose through the same Jacobian: a drift measured from a finite
/// standstill makes the heading error grow with time squared, not time. Each time
/// update records its input (the increment and its covariance) and result in a ring of the last
/// history_steps steps. A fix measured at a past time is applied at the step nearest that time, and
/// the steps after it are re-propagated from their recorded inputs, re-applying the fixes already
/// used there: the result is exactly what the filter would have computed had the fix arrived on
/// time (up to the step-time rounding of at most half an odometry interval). Cost of a late fix:
/// one update plus one predict per step of lateness (23 steps for 180 ms at 125 Hz). Memory is
/// allocated once, at construction.
class AbsoluteFilter {
 public:
  /// Measurements kept per step for re-propagation (a laser sees up to about 11 landmarks at
  /// once).
  static constexpr int kMaxMeasurementsPerStep = 12;

  AbsoluteFilter(const AbsoluteFilterConfig& config, double t0_s, const Pose2& T_world_platform,
                 const Eigen::Matrix3d& covariance);

  /// Sets the time of the initial state (when it is known only at the first sample).
  void setInitialTime(double t0_s) {
    if (count_ == 1) {
      history_[head_].t_s = t0_s;
    }
  }

  /// Time update to t_s (> time()) with one increment from EKF1.
  void predict(double t_s, const OdometryIncrement& increment);

  /// Measurement update, at the step nearest m.t_s with h evaluated at the pose moved to
  /// m.t_s by that interval's motion; see MeasurementOutcome. One measured before the newest
  /// step re-propagates the steps after it, re-applying the measurements already used there.
  MeasurementResult applyMeasurement(const Measurement& m);
  /// A position fix, gated at the config's gate_probability.
  MeasurementResult applyFix(const AbsoluteFix& fix);

  /// Starts the filter anew from this state (the history is cleared; nothing is allocated):
  /// for an initial pose found after the first samples.
  void reset(double t0_s, const Pose2& T_world_platform, const Eigen::Matrix3d& covariance);

  double time() const { return newest().t_s; }
  const Pose2& pose() const { return newest().pose; }
  Eigen::Matrix3d covariance() const { return newest().P.topLeftCorner<3, 3>(); }
  /// beta: the residual at a fix is its systematic_std_m times this.
  Eigen::Vector2d normalisedBias() const { return newest().bias; }
  /// The estimate of epsilon = true drift - drift in use [rad/s] (0 until fixes inform it): the
  /// filter's drift is the drift in use plus this.
  double driftError() const { return newest().drift_error; }
  /// Variance of the gyro drift's error [(rad/s)^2] (Vdot_g / T for a drift measured over T
  /// seconds of standstill). Set once, when the drift is measured; it applies to every stored
  /// step (before the motion the drift had no effect, so they carry no correlation with it).
  void setDriftErrorVariance(double variance);
  double oldestTime() const { return entry(0).t_s; }
  /// Half the newest odometry interval (0 before the first step): how far a fix's time may lie
  /// from the step it is applied at.
  double halfStep() const {
    return count_ > 1 ? 0.5 * (newest().t_s - entry(count_ - 2).t_s) : 0.0;
  }
  /// Number of steps since construction or reset (the initial state is step 0).
  std::uint64_t stepCount() const { return step_count_; }
  /// Estimate at the step nearest t_s, within the history; nullopt outside it.
  std::optional<PoseEstimate> estimateAt(double t_s) const;
  /// Estimate `age` steps before the newest (0 = newest); age < stored steps.
  PoseEstimate recent(std::size_t age) const;
  std::size_t storedSteps() const { return count_; }
  double gateNis() const { return gate_nis_; }

 private:
  struct Step {
    double t_s = 0.0;
    Increment2 increment;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();  ///< increment covariance incl. a_max term
    Pose2 pose;
    Eigen::Vector3d drift_jacobian = Eigen::Vector3d::Zero();  ///< of the increment [s]
    Eigen::Vector2d bias = Eigen::Vector2d::Zero();
    double drift_error = 0.0;
    Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();
    int measurement_count = 0;
    std::array<Measurement, kMaxMeasurementsPerStep> measurements{};
  };

  Step& entry(std::size_t i) { return history_[(head_ + i) % history_.size()]; }
  const Step& entry(std::size_t i) const { return history_[(head_ + i) % history_.size()]; }
  const Step& newest() const { return entry(count_ - 1); }
  /// Index (0 = oldest) of the stored step nearest t_s.
  std::size_t nearestIndex(double t_s) const;
  void propagate(const Step& from, Step& to) const;
  /// The update of `step` with m; with `robust`, an NIS above m.huber_nis inflates m.R (the
  /// caller stores the inflated m, so that a replay applies the same update).
  EkfUpdate<6, 2> update(Step& step, Measurement& m, bool robust) const;

  AbsoluteFilterConfig config_;
  double gate_nis_;
  std::vector<Step> history_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::uint64_t step_count_ = 0;
};

}  // namespace omniloc
