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

/// How a measurement older than the newest step reaches the steps after it.
enum class LateUpdate : std::uint8_t {
  /// Larsen-style: the update at the measurement's step, carried to the newest step through the
  /// cross-covariance Phi P(then), Phi the transition from that step to now in closed form from
  /// running sums. The steps in between are corrected the same way when next read. Exact for the
  /// linearised system; it differs from kReplay by the re-linearisation of the propagation that
  /// replay does (docs/performance.md). It falls back to kReplay where a later step holds a
  /// measurement (one arriving out of order) or where the predicted re-linearisation error
  /// exceeds late_linearisation_tolerance_m.
  kCrossCovariance,
  /// Re-propagate every later step from its recorded input, re-applying its measurements: what
  /// the filter would have computed had the measurement arrived on time.
  kReplay,
};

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
  LateUpdate late_update = LateUpdate::kCrossCovariance;
  /// Random walk of the gyro drift [rad/s/sqrt(s)]: the drift error epsilon's variance grows by
  /// its square per second (a drift that wanders, as the thesis's hour-to-hour spread shows).
  double drift_random_walk = 0.0;
  /// Random walk of the delay error [s/sqrt(s)] (a delay that changes slowly; 0: constant).
  double delay_random_walk = 0.0;
  /// kCrossCovariance is used only while 0.5 dpsi^2 d, the position error of its linearisation
  /// (dpsi the largest heading correction over the steps it spans, d the distance from the
  /// measurement's step to the newest), stays below this; above it the late measurement is
  /// replayed.
  double late_linearisation_tolerance_m = 1e-6;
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

/// The fix as the kPositionFix Measurement the filter applies, gated at gate_nis.
Measurement positionFixMeasurement(const AbsoluteFix& fix, double gate_nis);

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
  /// A delay-dependent measurement's dh / d(delay error) (Measurement::delay_jacobian).
  Eigen::Vector2d delay_jacobian = Eigen::Vector2d::Zero();
  std::size_t steps_repropagated = 0;
  /// The later steps were corrected through the cross-covariance (LateUpdate::kCrossCovariance).
  bool cross_covariance = false;
};

struct PoseEstimate {
  double t_s = 0.0;
  Pose2 T_world_platform;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// State (x, y, psi, beta_x, beta_y, epsilon, delta) with covariance: the pose, the fixes'
/// normalised bias (see AbsoluteFilterConfig::bias_state), the error epsilon of the gyro drift
/// in use [rad/s] (see setDriftErrorVariance) and the error delta of the configured delay of
/// the measurements that say they depend on it (Measurement::delay_dependent) [s]: such a
/// measurement was taken delta later than its stamp says, so h moves by -v delta, v the
/// sensor's velocity (see setDelayErrorVariance); pose() and covariance() are the pose part. Each
/// increment is corrected by its drift_jacobian_s times the estimate of epsilon, and epsilon's
/// uncertainty enters the pose through the same Jacobian: a drift measured from a finite
/// standstill makes the heading error grow with time squared, not time. Each time
/// update records its input (the increment and its covariance) and result in a ring of the last
/// history_steps steps. A measurement made at a past time is applied at the step nearest that
/// time (up to the step-time rounding of at most half an odometry interval), and reaches the
/// steps after it in one of two ways (AbsoluteFilterConfig::late_update):
/// - kReplay: the later steps are re-propagated from their recorded inputs, re-applying the
///   measurements already used there: exactly what the filter would have computed had the
///   measurement arrived on time. One update plus one predict per step of lateness (23 steps for
///   180 ms at 125 Hz).
/// - kCrossCovariance (default): the pose Jacobian of a step is I + u e3^T, so the transition
///   Phi from the measurement's step j to a later step k is I + (U_k - U_j) e3^T on the pose,
///   with closed forms for the drift error's column and the bias's decay, from running sums kept
///   per step. The update at j (gain K, innovation nu, innovation covariance S) moves step k by
///   Phi K nu and its covariance by -Phi K S K^T Phi^T: the Kalman update of the linearised
///   system, exact when no later step holds a measurement (else replay is used). The newest step
///   is corrected at once; the steps in between record that a correction is pending and take it
///   when next read (a later measurement's step, estimateAt, recent), so a late measurement
///   costs one update and a few small products. It differs from kReplay by the re-linearisation
///   of the propagation about the corrected states (docs/performance.md).
/// Memory is allocated once, at construction.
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

  /// Starts the filter anew from this state (the history is cleared; nothing is allocated).
  void reset(double t0_s, const Pose2& T_world_platform, const Eigen::Matrix3d& covariance);
  /// Moves every stored step into another frame, T_world_platform = T_world_provisional *
  /// T_provisional_platform, with `covariance` as each one's pose covariance (no cross terms):
  /// for an initial pose found after the first samples, so that a measurement stamped a little
  /// before that moment still finds its step. Step counting starts again at the newest, unless
  /// restart_step_count is false (a pose found anew in the middle of a run, whose steps go on).
  void rebase(const Pose2& T_world_provisional, const Eigen::Matrix3d& covariance,
              bool restart_step_count = true);
  /// Replaces the newest step's pose covariance (its cross terms with the bias and the drift
  /// error dropped): for an estimate no longer trusted, whose covariance is then what is known
  /// without it. The stored steps before it keep theirs.
  void setPoseCovariance(const Eigen::Matrix3d& covariance);
  /// Covariance of the dead-reckoned motion from the step nearest t_s to the newest (the
  /// increments' own covariance only), in the frame of the platform at the newest step.
  std::optional<Eigen::Matrix3d> relativeCovariance(double t_s) const;

  double time() const { return newest().t_s; }
  const Pose2& pose() const { return newest().pose; }
  Eigen::Matrix3d covariance() const { return newest().P.topLeftCorner<3, 3>(); }
  /// beta: the residual at a fix is its systematic_std_m times this.
  Eigen::Vector2d normalisedBias() const { return newest().bias; }
  /// The estimate of epsilon = true drift - drift in use [rad/s] (0 until fixes inform it): the
  /// filter's drift is the drift in use plus this.
  double driftError() const { return newest().drift_error; }
  /// The estimate of delta = true delay - configured delay [s] (0 until fixes inform it).
  double delayError() const { return newest().delay_error; }
  /// Its variance [s^2].
  double delayErrorVariance() const { return newest().P(6, 6); }
  /// Prior variance of the delay error [s^2] (0: the configured delay is exact, and the state
  /// is inert). Set once, before the first measurement; it applies to every stored step.
  void setDelayErrorVariance(double variance);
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
  /// Running sums along the stored trajectory, from which the transition between two steps
  /// follows in closed form (see transport()).
  struct TransitionSums {
    Eigen::Vector2d u = Eigen::Vector2d::Zero();   ///< sum of u_m, J_pose,m = I + u_m e3^T
    Eigen::Vector3d c = Eigen::Vector3d::Zero();   ///< sum of c_m, the pose per unit epsilon
    Eigen::Vector2d uc = Eigen::Vector2d::Zero();  ///< sum of U_m c_m(2), U_m the sum of u to m
    double decay = 0.0;                            ///< sum of ds_m / L (the bias's decay)
  };
  /// A late measurement's update, for the steps after the one it was applied at.
  struct LateCorrection {
    std::uint64_t serial = 0;
    std::uint64_t step = 0;    ///< absolute index of the step it was applied at
    std::uint64_t newest = 0;  ///< absolute index of the newest step when it was applied
    TransitionSums sums;       ///< of the step it was applied at
    /// K nu, then F = K L D^(1/2) with S = L D L^T, so that K S K^T = F F^T.
    Eigen::Matrix<double, 7, 3> columns = Eigen::Matrix<double, 7, 3>::Zero();
  };

  struct Step {
    double t_s = 0.0;
    Increment2 increment;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();  ///< increment covariance incl. a_max term
    Pose2 pose;
    Eigen::Vector3d drift_jacobian = Eigen::Vector3d::Zero();  ///< of the increment [s]
    Eigen::Vector2d bias = Eigen::Vector2d::Zero();
    double drift_error = 0.0;
    double delay_error = 0.0;
    Eigen::Matrix<double, 7, 7> P = Eigen::Matrix<double, 7, 7>::Zero();
    /// This step's terms of the sums: J_pose = I + u e3^T, c (the pose per unit epsilon) and
    /// ds / L (written only with the bias state, and read only then), written by propagate().
    Eigen::Vector2d u = Eigen::Vector2d::Zero();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double decay = 0.0;
    /// The running sums through this step; valid up to sums_through_ (see extendSums()).
    TransitionSums sums;
    /// Serial of the newest late correction accounted for: the later ones with an earlier step
    /// are pending here (see catchUp()).
    std::uint64_t corrections_seen = 0;
    int measurement_count = 0;
    std::array<Measurement, kMaxMeasurementsPerStep> measurements{};
  };

  Step& entry(std::size_t i) { return history_[(head_ + i) % history_.size()]; }
  const Step& entry(std::size_t i) const { return history_[(head_ + i) % history_.size()]; }
  const Step& newest() const { return entry(count_ - 1); }
  /// Step number of stored index i since construction or reset (newest_index_ for the newest);
  /// unlike stepCount() it never goes back (rebase() does not restart it).
  std::uint64_t absoluteIndex(std::size_t i) const { return newest_index_ + 1 + i - count_; }
  /// Index (0 = oldest) of the stored step nearest t_s.
  std::size_t nearestIndex(double t_s) const;
  void propagate(const Step& from, Step& to) const;
  /// The update of `step` with m; with `robust`, an NIS above m.huber_nis inflates m.R (the
  /// caller stores the inflated m, so that a replay applies the same update).
  EkfUpdate<7, 2> update(Step& step, Measurement& m, bool robust) const;
  /// Makes the running sums valid through stored step i (they are summed only when a late
  /// measurement needs them, so the time update pays nothing for them).
  void extendSums(std::size_t i);
  /// Phi(to <- from) applied to each column of X.
  template <int C>
  void transport(const TransitionSums& to, const TransitionSums& from,
                 Eigen::Matrix<double, 7, C>& X) const;
  /// Adds a late correction to the state of a step with running sums `at`.
  void applyCorrection(const LateCorrection& c, const TransitionSums& at, Pose2& pose,
                       Eigen::Vector2d& bias, double& drift_error, double& delay_error,
                       Eigen::Matrix<double, 7, 7>& P) const;
  /// Calls f on each late correction pending at stored step i, oldest first.
  template <typename F>
  void forEachPending(std::size_t i, F&& f) const;
  /// Applies the corrections pending at stored step i.
  void catchUp(std::size_t i);
  /// The world-frame velocity of a sensor at lever_arm around t_s [m/s]: from the stored
  /// poses 0.2 s either side (as far as the history reaches).
  Eigen::Vector2d sensorVelocity(double t_s, const Eigen::Vector2d& lever_arm) const;
  /// Where a sensor at lever_arm is at stored step i, with the step's pending corrections.
  Eigen::Vector2d sensorPositionOf(std::size_t i, const Eigen::Vector2d& lever_arm) const;
  /// Stored step i's estimate with its pending corrections, without storing them.
  PoseEstimate estimateOf(std::size_t i) const;
  /// Records a late correction (the oldest is applied everywhere and dropped when full).
  void record(const LateCorrection& c);
  void flushOldestCorrection();
  /// Applies every pending correction and empties the record.
  void flushCorrections();
  const LateCorrection& correction(std::size_t i) const {
    return corrections_[(corrections_head_ + i) % corrections_.size()];
  }

  AbsoluteFilterConfig config_;
  double gate_nis_;
  std::vector<Step> history_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::uint64_t step_count_ = 0;
  std::uint64_t newest_index_ = 0;  ///< see absoluteIndex()
  /// The running sums are valid for the stored steps up to this absolute step.
  std::uint64_t sums_through_ = 0;
  /// Every stored measurement is at an absolute step below this.
  std::uint64_t measured_before_ = 0;
  /// Late corrections that some stored step may still lack, in serial order.
  std::vector<LateCorrection> corrections_;
  std::size_t corrections_head_ = 0;
  std::size_t corrections_count_ = 0;
  std::uint64_t correction_serial_ = 0;  ///< of the newest correction
};

}  // namespace omniloc
