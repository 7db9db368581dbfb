#pragma once
// The embeddable estimator: odometry (wheels or twist), gyro and absolute measurements (tracker,
// landmarks) in, pose and covariance out.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <variant>

#include "omniloc/camera/stereo_reading.hpp"
#include "omniloc/estimator/landmark_initialisation.hpp"
#include "omniloc/estimator/stereo_settings.hpp"
#include "omniloc/filters/absolute_filter.hpp"
#include "omniloc/filters/augmented_filter.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/kinematics/wheel_admissibility.hpp"
#include "omniloc/odometry/dead_reckoning.hpp"
#include "omniloc/odometry/twist_odometry_model.hpp"
#include "omniloc/sensors/gyro_integrator.hpp"
#include "omniloc/sensors/gyro_model.hpp"
#include "omniloc/sensors/landmark_observation.hpp"
#include "omniloc/sensors/range_bearing_model.hpp"
#include "omniloc/sensors/tracker_calibration.hpp"
#include "omniloc/sensors/tracker_sample.hpp"
#include "omniloc/sensors/twist_sample.hpp"
#include "omniloc/sensors/yaw_rate_magnitude.hpp"

namespace omniloc {

/// Range-bearing sightings of a known map (see RangeBearingSensor).
struct LandmarkSettings {
  bool use = false;
  RangeBearingSensor sensor;
  LandmarkMap map;
  /// Without an initial pose, the first sightings of at least init_min_landmarks distinct
  /// landmarks within init_window_s (dead reckoned to one time) give it (poseFromSightings),
  /// with its covariance as P0, once that covariance is small enough to linearise around:
  /// position std at most init_max_position_std_m per axis, heading std at most
  /// init_max_heading_std_rad. (Two landmarks a hand apart fix the heading poorly: such a pose
  /// waits for better geometry instead of starting the filter far off.)
  double init_window_s = 2.0;
  int init_min_landmarks = 2;
  double init_max_position_std_m = 0.25;
  double init_max_heading_std_rad = 0.05;
};

/// What the platform and its sensors can physically do (docs/reliability.md, "Faults and
/// recovery"). A sample beyond these limits is a reading error, not motion: it is rejected and
/// counted before it reaches the filter, and never integrated. The defaults are generous
/// physical bounds, not any one platform's numbers; a platform's own are tighter.
struct PlausibilityLimits {
  /// No wheel rolls faster [m/s]: 10 m/s is ten times the thesis's fastest run (1 m/s, Table
  /// 3.1) and faster than any indoor wheeled platform. A twist's speed is held to it too (the
  /// platform's centre, inside its wheels, moves no faster than its fastest wheel).
  double max_wheel_speed_mps = 10.0;
  /// No steering joint turns faster [rad/s]. Unbounded by default: a steering module's servo
  /// sets it, and only its builder knows it (a geared servo such as the thesis's, 127.5:1,
  /// turns a few rad/s; the simulator's admissible wheels are steered instantly, at up to
  /// 200 rad/s). A steering reading's wrap-around is no turn (angles are differenced modulo 2 pi).
  double max_steering_rate_radps = std::numeric_limits<double>::infinity();
  /// The gyro's measuring range [rad/s]: 2000 deg/s, the widest full scale of common rate gyros
  /// (a fibre-optic one's is smaller). A reading beyond any gyro's full scale was not measured.
  double gyro_range_radps = degToRad(2000.0);
  /// The tracker's working area, in its raw (reading) frame [m]: a fix outside it is not a
  /// reading. Unbounded by default: only the user knows where the transmitter reaches (with a
  /// calibration table, fixes off its mesh are not used anyway).
  Eigen::Vector2d tracker_area_min{-std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity()};
  Eigen::Vector2d tracker_area_max{std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::infinity()};
};

/// When dead reckoning stops being trustworthy, and how the filter starts again from the
/// absolute sensor (tracker fixes or landmark sightings; docs/reliability.md).
struct RecoverySettings {
  /// An odometry interval longer than this in which a wheel turned is a gap the dead reckoning
  /// cannot bridge: the increment assumes the platform's motion over it was uniform, and at the
  /// platform's angular acceleration a (absolute.max_acceleration's heading entry) it departs
  /// from that by a T^2 / 2. nullopt: the gap at which that reaches kLinearisableHeadingRad,
  /// sqrt(2 * 0.5 / a), 1.41 s with the thesis's a = 0.5 rad/s^2. After it the filter
  /// re-initialises from the absolute sensor if one is in use; without one it dead-reckons across
  /// with the a_max term (4.16-4.17), which then counts the gap's unmodelled motion.
  std::optional<double> max_gap_s;
  /// Every absolute measurement gated for this long (and at least min_gated of them): the
  /// estimate is wrong, not the sensor (a consistent filter gates one fix in a thousand), and the
  /// filter re-initialises from the sensor.
  double max_gated_s = 1.0;
  int min_gated = 5;
  /// A re-initialisation holds the measurements of the last window_s and takes the pose they
  /// give (poseFromSightings) once its std is at most max_position_std_m per axis and
  /// max_heading_std_rad: the landmark initialisation's bounds for a pose good enough to
  /// linearise about.
  double window_s = 2.0;
  double max_position_std_m = 0.25;
  double max_heading_std_rad = 0.05;
};

/// The heading error up to which the filter linearises about a dead-reckoned heading: sin d
/// departs from d by 4 % at 0.5 rad (RecoverySettings::max_gap_s).
inline constexpr double kLinearisableHeadingRad = 0.5;

/// The default misalignment threshold in steering quanta. Admissible wheels read through
/// steering encoders of quantum q are off by at most q / 2 each, so their RMS misalignment stays
/// below q / 2 (1.5e-5 rad on the reference platform, q = 9.9e-5 rad); 3 q (3.0e-4 rad there)
/// leaves a margin of six against the worst rounding and is an order of magnitude below what the
/// IWC circle's fighting wheels show (4.1e-3 rad). A steering dead band is not part of it: wheels
/// a servo left within its dead band of the command are misaligned, and do fight.
inline constexpr double kMisalignmentQuanta = 3.0;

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
  /// A gyro reading more than this after the previous one follows lost readings: its rate held
  /// over the whole interval is not the angle turned (one reading's noise times the gap), so no
  /// odometry interval overlapping it takes the gyro. The same 0.05 s as gyro_max_wait_s: a gyro
  /// that slow is already taken as absent.
  double gyro_max_gap_s = 0.05;
  /// Wheels misaligned by more than this (RMS, WheelAdmissibility) fight and slip: the
  /// odometry's heading then carries a systematic error the model (3.4) does not describe, and
  /// EKF1 takes the heading of such an interval from the gyro alone. Infinity: always fuse.
  /// Unset: kMisalignmentQuanta steering quanta of the platform's coarsest steering encoder.
  std::optional<double> max_wheel_misalignment_rad;
  /// While they fight, each axis of the interval's translation gets the variance
  /// (factor * misalignment * distance)^2: the direction the floor lets the platform go is
  /// uncertain by about the misalignment. 0 turns it off.
  double fighting_slip_factor = 1.0;

  double tracker_delay_s = 0.18;   ///< tau: a fix arriving at t was measured at t - tau
  bool delay_compensation = true;  ///< false: fixes are used as if measured on arrival
  /// Std of tau's own error [s]: the delay error is a state that the fixes estimate against the
  /// odometry's motion, so a delay configured some tens of milliseconds off costs a few seconds
  /// of motion, not an over-confident filter. 0: tau is exact. The default (+-40 ms at two
  /// std) is a delay measured roughly; a wider prior lets unmodelled heading errors leak into
  /// the delay where fixes are sparse (docs/fusion.md, "Delay").
  double tracker_delay_std_s = 0.02;
  /// Std of each fix's own departure from the delay [s] (jitter): its R grows by v v^T var.
  double tracker_delay_jitter_std_s = 0.0;
  /// Correlation time of the fixes' noise [s] (first-order Gauss-Markov; 0: white). Fixes dt
  /// apart then carry the information of fewer independent ones: each fix's noise covariance
  /// is scaled by (1 + a) / (1 - a), a = exp(-dt / T), which makes the filter's average over
  /// many fixes as uncertain as the average of the correlated noise is. The tracker table's
  /// survey measures T (docs/calibration.md); this overrides it when set.
  std::optional<double> tracker_noise_correlation_time_s;
  double tracker_min_interval_s = 0.0;  ///< use at most one fix per interval (1 / rate)
  /// The table's residual systematic error (its systematic std) as a bias state correlated
  /// over tracker_residual_length_m of travel (true), or as white noise added to every fix
  /// (false, the thesis's treatment). White noise averages away; the residual does not.
  bool tracker_residual_correlated = true;
  double tracker_residual_length_m = 0.5;
  /// Without a calibration table the raw fix is used with this std per axis [m].
  double uncalibrated_std_m = 0.05;
  Eigen::Vector2d tracker_lever_arm = Eigen::Vector2d::Zero();  ///< in the platform frame [m]
  /// An odometry (or twist) sample, gyro reading or fix stamped more than this after the newest
  /// sample of every sensor (the odometry's own previous sample included) is held until a later
  /// sample tells a pause of every sensor (then it is used) from a time glitch (then it is
  /// rejected: odometry, twist and gyro time, tracker future) [s].
  double max_lead_s = 0.5;

  /// a_max applies only when the tracker is used; the drift wanders as the thesis measured.
  AbsoluteFilterConfig absolute{.drift_random_walk = kThesisDriftRandomWalk};

  PlausibilityLimits limits;
  RecoverySettings recovery;

  LandmarkSettings landmarks;
  StereoSettings stereo;
};

struct GyroCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_time = 0;
  std::uint64_t rejected_range = 0;  ///< beyond PlausibilityLimits::gyro_range_radps
  std::uint64_t ignored = 0;         ///< gyro disabled
  /// Intervals between accepted readings longer than gyro_max_gap_s (no angle across them).
  std::uint64_t gaps = 0;
};

/// Wheel and twist samples beyond PlausibilityLimits, per reason (rejected, never integrated).
struct ImplausibleCounters {
  std::uint64_t wheel_speed = 0;    ///< odometry: a wheel faster than max_wheel_speed
  std::uint64_t steering_rate = 0;  ///< odometry: a joint faster than max_steering_rate
  /// Odometry readings that jumped and stayed (plausible only against the rejected sample before
  /// them): the readings are taken from there on, and the interval of the jump is bridged at the
  /// velocity before it.
  std::uint64_t odometry_jumps = 0;
  std::uint64_t twist_speed = 0;  ///< twist: faster than max_wheel_speed
};

/// Gaps the dead reckoning could not bridge, and the re-initialisations (RecoverySettings).
struct RecoveryCounters {
  std::uint64_t odometry_gaps = 0;  ///< intervals longer than max_gap in which a wheel turned
  std::uint64_t reinitialised_after_gap = 0;
  std::uint64_t reinitialised_after_divergence = 0;  ///< every measurement gated for max_gated
  /// Re-initialisations the absolute sensor completed (the others are still waiting at the end).
  std::uint64_t reinitialisations_completed = 0;
};

/// The sensors that measure the pose (each a MeasurementKind with its settings); they index
/// EstimatorCounters::absolute.
enum class AbsoluteSensor : std::uint8_t { kTracker, kLandmarks, kStereo };
inline constexpr std::size_t kAbsoluteSensorCount = 3;
const char* toString(AbsoluteSensor sensor);

/// What became of each absolute measurement of one sensor (docs/run-format.md).
struct MeasurementCounters {
  std::uint64_t applied = 0;       ///< used (including downweighted)
  std::uint64_t downweighted = 0;  ///< of applied: R inflated by the robust weight
  std::uint64_t gated = 0;
  std::uint64_t outside_calibration = 0;  ///< tracker: off the calibration table's mesh
  std::uint64_t unknown_landmark = 0;     ///< landmarks: id not on the map, dropped
  /// stereo: an unidentified reading near more than one landmark (or a landmark read twice in
  /// one frame), dropped rather than guessed
  std::uint64_t ambiguous = 0;
  /// stereo, augmented filter: readings that entered the state as a newly tracked landmark
  std::uint64_t entered = 0;
  std::uint64_t initialisation = 0;  ///< used to find the initial pose
  std::uint64_t too_old = 0;
  std::uint64_t future = 0;
  std::uint64_t duplicate = 0;  ///< tracker: the fix before it again (time and place), dropped
  std::uint64_t skipped_rate = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_range = 0;  ///< landmarks: a range <= 0
  std::uint64_t implausible = 0;     ///< tracker: outside its working area (PlausibilityLimits)
  std::uint64_t step_full = 0;       ///< more measurements at one step than it can keep
  std::uint64_t queue_full = 0;      ///< measured ahead of the odometry, no room to wait
  std::uint64_t degenerate = 0;
  std::uint64_t ignored = 0;  ///< sensor disabled
  std::uint64_t pending = 0;  ///< waiting for odometry to reach their time (end of a replay)
};
using TrackerCounters = MeasurementCounters;

struct EstimatorCounters {
  SampleCounters odometry;
  std::uint64_t odometry_with_gyro = 0;
  std::uint64_t odometry_without_gyro = 0;  ///< gyro enabled but not covering the interval
  /// Of odometry_with_gyro: intervals whose heading came from the gyro alone (wheels fighting).
  std::uint64_t odometry_heading_from_gyro = 0;
  SampleCounters twist;             ///< twist samples (rejected_module_count unused)
  ImplausibleCounters implausible;  ///< wheel and twist samples beyond the limits
  GyroCounters gyro;
  RecoveryCounters recovery;
  std::array<MeasurementCounters, kAbsoluteSensorCount> absolute{};
  MeasurementCounters& of(AbsoluteSensor s) { return absolute[static_cast<std::size_t>(s)]; }
  const MeasurementCounters& of(AbsoluteSensor s) const {
    return absolute[static_cast<std::size_t>(s)];
  }
  bool drift_measured = false;
  double drift_radps = 0.0;   ///< in use
  double standstill_s = 0.0;  ///< standstill the drift was measured over
  /// Std of the drift in use: sqrt(Vdot_g / standstill_s) when measured, else gyro.drift_std.
  double drift_std_radps = 0.0;
  /// The tracker delay believed now and its std [s] (the configured one, std 0, unless its
  /// error is estimated: FusionSettings::tracker_delay_std_s).
  double tracker_delay_s = 0.0;
  double tracker_delay_std_s = 0.0;
  bool tracker_delay_estimated = false;
};

enum class AbsoluteOutcome : std::uint8_t {
  kApplied,
  kDownweighted,  ///< applied with R inflated by the robust weight
  kPending,       ///< measured after the filter's time; applied when odometry gets there
  kGated,
  kOutsideCalibration,
  kUnknownLandmark,
  kAmbiguous,
  kInitialisation,  ///< held for (or used by) the initial pose from landmarks
  kTooOld,
  kFuture,
  kDuplicate,
  kSkippedRate,
  kRejectedNonFinite,
  kRejectedRange,
  kImplausible,  ///< beyond the sensor's plausibility limits (the tracker's working area)
  kStepFull,
  kQueueFull,
  kDegenerate,
  kIgnored,
};
using TrackerOutcome = AbsoluteOutcome;

/// Where the increments come from: the wheel modules (with their error model) or a logged twist.
using IncrementSource = std::variant<OdometryModel, TwistParameters>;

/// The two-stage filter of thesis Chapter 4 (Fig. 4.1), for any increment source: per odometry
/// interval (wheel modules, or a held twist), EKF1 fuses the increment with the gyro's
/// (fuseGyroIncrement), and EKF2 (AbsoluteFilter) integrates it and fuses every absolute
/// measurement (tracker fixes, landmark sightings) at the time it was measured, through one
/// path: one history with late-arrival replay, one gate, one set of counters per sensor.
/// Feed samples of any sensor in arrival order; each call does a bounded amount of work and
/// allocates nothing (all buffers are sized at construction). Replay and online use are the
/// same calls.
class Estimator {
 public:
  Estimator(const OdometryModel& model, const FusionSettings& settings,
            std::optional<TrackerCalibration> calibration, const Pose2& T_world_platform_initial,
            const Eigen::Matrix3d& initial_covariance = Eigen::Matrix3d::Zero());
  /// Any increment source. Without an initial pose (nullopt) the pose comes from the first
  /// landmark sightings (settings.landmarks must be in use); until then initialised() is false.
  Estimator(const IncrementSource& source, const FusionSettings& settings,
            std::optional<TrackerCalibration> calibration, std::optional<PoseEstimate> initial);

  /// Wheel encoders (a wheel-source estimator; a twist one counts them rejected).
  SampleOutcome addOdometry(const OdometrySample& sample);
  /// A logged twist, held until the next (a twist-source estimator).
  SampleOutcome addTwist(const TwistSample& sample);
  SampleOutcome addGyro(const GyroSample& sample);
  AbsoluteOutcome addTracker(const TrackerSample& sample);
  AbsoluteOutcome addLandmark(const LandmarkObservation& sighting);
  /// The `count` readings of one stereo frame (one t_s, its arrival; settings.stereo). Each is
  /// triangulated, identified (its id, or the nearest mapped landmark for id -1) and applied as
  /// a kPointInSensor measurement at its exposure time; the first frame that sees
  /// init_min_landmarks mapped landmarks may give the initial pose (StereoSettings). Returns
  /// how many readings were used; each reading's outcome is counted under kStereo.
  std::size_t addStereoFrame(const StereoReading* readings, std::size_t count);
  /// The end of the data (a replay's last sample): a held odometry (or twist) sample is used
  /// (nothing after it says its time was a glitch), and odometry intervals still waiting for a
  /// gyro reading that will not come are processed without it, so every odometry sample gets
  /// its estimate. A held gyro reading or fix is rejected (nothing confirmed its time).
  /// Measurements measured after the last odometry stay pending (counted so).
  void finish();

  /// Current estimate (at the newest processed odometry time): EKF2's, or with the augmented
  /// stereo filter (StereoLandmarkFilter::kAugmented) that filter's.
  Pose2 pose() const { return recentStep(0).T_world_platform; }
  Eigen::Matrix3d covariance() const { return recentStep(0).covariance; }
  double time() const { return filter_.time(); }
  /// The estimate at a past time, within the history (about 2 s by default).
  std::optional<PoseEstimate> estimateAt(double t_s) const { return filter_.estimateAt(t_s); }
  /// Odometry intervals processed so far; recentStep(0) is the newest one's estimate.
  std::uint64_t stepCount() const { return filter_.stepCount(); }
  PoseEstimate recentStep(std::size_t age) const;
  /// The augmented stereo filter, when in use (its landmarks and counters).
  const AugmentedFilter* augmentedFilter() const { return augmented_ ? &*augmented_ : nullptr; }
  /// The increment source has had its first sample and the pose is known.
  bool started() const { return last_queued_t_.has_value() && initialised_; }
  bool initialised() const { return initialised_; }
  /// The tracker delay the filter believes now [s]: the configured one plus the estimate of its
  /// error (the configured one when that is not estimated), and its std.
  double trackerDelay() const { return settings_.tracker_delay_s + filter_.delayError(); }
  double trackerDelayStd() const { return std::sqrt(filter_.delayErrorVariance()); }
  /// Waiting for the absolute sensor to give the pose anew (RecoverySettings).
  bool reinitialising() const { return reinitialising_; }

  /// Counters, with pending fixes counted as pending.
  EstimatorCounters counters() const;
  const FusionSettings& settings() const { return settings_; }

 private:
  static constexpr std::size_t kIntervalQueue = 64;
  /// Measurements waiting for the odometry: two seconds of a 30 Hz tracker (an odometry gap).
  static constexpr std::size_t kMeasurementQueue = 64;
  static constexpr std::size_t kInitialSightings = 32;
  /// Gyro gaps remembered for the odometry intervals still to come (they lie at most a queue's
  /// length behind the gyro, and each gap is longer than gyro_max_gap_s).
  static constexpr std::size_t kGyroGaps = 16;
  /// The augmented filter's estimates of the newest steps (recentStep); more than the interval
  /// queue can release at once.
  static constexpr std::size_t kAugmentedOutputs = 256;

  /// One odometry interval, its increment computed on arrival, waiting for the gyro to cover it.
  struct PendingInterval {
    double t0_s = 0.0;
    double t1_s = 0.0;
    OdometryIncrement step;
    bool wheels_fighting = false;
    double misalignment_rad = 0.0;  ///< the wheels' RMS misalignment (WheelAdmissibility)
  };
  /// The wheel modules' increment model and the state it keeps between samples.
  struct WheelSource {
    WheelSource(const OdometryModel& m, const std::optional<double>& max_misalignment_rad);
    OdometryModel model;
    SteeringDirectionCache directions;
    WheelAdmissibility admissibility;
    double max_misalignment_rad;  ///< FusionSettings::max_wheel_misalignment_rad, resolved
    RolledDistanceSmoother distances;
    OdometrySample reference{};
    /// The newest sample rejected as implausible against the reference (see bridgeJump).
    std::optional<OdometrySample> rejected;
    std::optional<PendingInterval> last_interval;  ///< the velocity a jump is bridged at
    std::optional<OdometrySample> held;            ///< see aheadOfEverything
  };
  struct TwistSource {
    TwistParameters parameters;
    TwistSample reference{};  ///< held; its t_s is the motion's time (stamp + latency)
    /// Stamped far ahead, as logged (see aheadOfEverything); not yet used.
    std::optional<TwistSample> held;
  };
  struct TimeSpan {
    double t0_s = 0.0;
    double t1_s = 0.0;
  };
  enum class Reinitialisation : std::uint8_t { kAfterGap, kAfterDivergence };

  void enqueue(const PendingInterval& interval);
  void processPending();
  void processInterval(const PendingInterval& interval);
  /// EKF1: the gyro's increment fused into the interval's (when the gyro covers it, and no gap
  /// in its readings lies within it).
  void fuseGyro(const PendingInterval& interval, OdometryIncrement& step);

  // Plausibility (PlausibilityLimits) and time glitches.
  /// The rejection of a wheel sample beyond the limits (counted), or nullopt to use it (after
  /// bridging a jump in the readings, when it is one).
  std::optional<SampleOutcome> screenWheelMotion(WheelSource& wheels, const OdometrySample& sample);
  /// The counter of the first limit the wheels' motion from `from` to `to` breaks, or nullptr.
  std::uint64_t* implausibleWheelMotion(const WheelSource& wheels, const OdometrySample& from,
                                        const OdometrySample& to);
  /// The readings jumped at the rejected sample and stayed (the sample after it is plausible
  /// against it): that sample becomes the reference, and the interval up to it, whose motion the
  /// jump hides, is bridged at the velocity of the interval before, with the a_max term of
  /// (4.16-4.17) for what the velocity may have done meanwhile.
  void bridgeJump(WheelSource& wheels);
  /// More than max_lead after the newest sample of every sensor (the increment source's own
  /// previous sample included: it may be the only sensor): a time glitch, or the first sample
  /// after every sensor paused. Such an odometry (or twist) sample, gyro reading or fix is held
  /// (one of each) until a later sample tells which.
  bool aheadOfEverything(double t_s) const;
  /// A sample of another sensor at t_s: a held one no more than max_lead after it was no glitch.
  void confirmHeld(double t_s);
  /// The increment source's (the gyro's, the tracker's) own next sample at t_s (its stamp):
  /// later than the held one, it confirms it; earlier or at the same time, it shows the held one
  /// was a time glitch (counted rejected as time, or future). The time line then goes on from
  /// the last good sample: the odometry's readings are cumulative, so the next one spans it.
  void settleHeldIncrement(double t_s);
  void settleHeldGyro(double t_s);
  void settleHeldFix(const TrackerSample& next);
  /// The held odometry (or twist) sample is used: its time was no glitch.
  void useHeldIncrement();
  /// The held increment sample's stamp, if one is held.
  std::optional<double> heldIncrementStamp() const;
  /// A wheel (or twist) sample whose time is confirmed: its motion screened, and then taken.
  SampleOutcome useOdometry(WheelSource& wheels, const OdometrySample& sample);
  SampleOutcome useTwist(TwistSource& twist, const TwistSample& sample);
  SampleOutcome acceptGyro(const GyroSample& sample);
  AbsoluteOutcome acceptFix(const TrackerSample& sample);
  void recordGyroGap(double t0_s, double t1_s);
  /// Whether a gap in the gyro's readings overlaps (t0, t1); forgets the gaps before t0.
  bool acrossGyroGap(double t0_s, double t1_s);

  // Recovery (RecoverySettings).
  /// EKF2 adds the a_max term itself (with the tracker or the stereo camera).
  bool filterCoversAcceleration() const;
  /// The tracker's delay error is a state of the filter (FusionSettings::tracker_delay_std_s).
  bool delayEstimated() const;
  /// What a fix's noise covariance is scaled by for its noise's correlation with the fix
  /// since_last_fix_s before (FusionSettings::tracker_noise_correlation_time_s).
  double correlatedNoiseFactor(double since_last_fix_s) const;
  bool canReinitialise() const;
  /// The estimate is no longer trusted: its covariance becomes what is known without it (the
  /// heading at most uniform on the circle; after a divergence, at least that, and the position
  /// off by the innovation that showed it), and the next measurements are held for
  /// holdForInitialisation instead of applied.
  void startReinitialisation(Reinitialisation why, const Eigen::Matrix2d& position_miss);
  /// Every measurement gated for max_gated: the estimate, not the sensor, is wrong.
  void watchForDivergence(const Measurement& m, const MeasurementResult& result);
  /// Each fix of a re-initialisation moves the position there at once (carried to now by the
  /// dead reckoning since), before the heading is known.
  void anchorToFix(const Measurement& m, const PoseEstimate& then);
  /// The pose covariance while the position hangs on the newest fix (anchor_) and the heading
  /// is uncertain by heading_variance, the platform at p_now.
  Eigen::Matrix3d anchoredCovariance(double heading_variance, const Eigen::Vector2d& p_now) const;
  /// Holds a measurement for the pose to start from; true when it was kept.
  bool holdSighting(const Measurement& m, const PoseEstimate& then);
  /// Whether the held measurements can fix the whole pose (landmarks: enough distinct ones;
  /// position fixes: three, for a heading).
  bool enoughSightings() const;
  /// The pose the held measurements give, if it is good enough to start from.
  std::optional<InitialPose> poseFromHeld() const;
  void updateStandstill(const OdometryIncrement& step, double t_s);
  bool wheelsFighting(const WheelSource& wheels, const OdometryIncrement& step) const;
  void start(double t_s);
  /// Counts an accepted wheel or twist sample and moves the clocks (the interval's end on the
  /// motion's clock, the sample's own stamp); true for the source's first sample, which starts
  /// the filter there.
  bool acceptIncrementSample(SampleCounters& counters, double t_motion_s, double t_stamp_s);
  void applyPendingMeasurements();
  AbsoluteOutcome apply(const Measurement& m);
  AbsoluteOutcome submit(const Measurement& m);
  AbsoluteOutcome holdForInitialisation(const Measurement& m);
  /// The stereo reading as a kPointInSensor measurement (its landmark identified), or the
  /// outcome that drops it.
  struct StereoMeasurement {
    Measurement measurement;
    std::int64_t landmark_id = -1;
  };
  std::variant<StereoMeasurement, AbsoluteOutcome> stereoMeasurement(
      const StereoReading& reading) const;
  /// Which mapped landmark an unidentified triangulated point is (Mahalanobis nearest within
  /// the association gate, no rival inside it).
  std::variant<std::int64_t, AbsoluteOutcome> associateStereo(const TriangulatedPoint& point,
                                                              const PoseEstimate& at) const;
  /// 5.8.3: the frame's motion-solved pose starts (or restarts) the filter.
  enum class StereoStart : std::uint8_t { kNotYet, kKept, kRestarted };
  StereoStart initialiseFromStereo(const StereoReading* readings, std::size_t count);
  /// The frame through the augmented filter: flushed to its exposure, each reading updating its
  /// tracked landmark or entering as a new one, unseen landmarks dropped.
  std::size_t augmentedStereoFrame(const StereoReading* readings, std::size_t count);
  /// The tracked landmark an unidentified reading is, or -1 for a new one (or the outcome
  /// that drops it).
  std::variant<std::int64_t, AbsoluteOutcome> associateTracked(const PlatformPoint& point) const;
  void recordAugmentedOutput();
  /// What becomes of a reading off the table's mesh: kGated when it fails the chi-square gate
  /// against the estimate at t_measured even with its error taken as the table's
  /// rawErrorBound() (an outlier, not a genuine fix beyond the survey); kTooOld when measured
  /// before the history; else kOutsideCalibration (also when measured after the newest state,
  /// with nothing yet to test it against).
  AbsoluteOutcome offMeshOutcome(const Eigen::Vector2d& p_raw, double t_measured) const;
  void noteTime(double t_s);
  AbsoluteOutcome count(AbsoluteSensor sensor, AbsoluteOutcome outcome);

  std::variant<WheelSource, TwistSource> source_;
  FusionSettings settings_;
  std::optional<TrackerCalibration> calibration_;
  GyroIntegrator gyro_;
  AbsoluteFilter filter_;
  double landmark_gate_nis_;

  bool initialised_ = true;              ///< the pose is known (false: waiting for landmarks)
  std::optional<double> last_queued_t_;  ///< the newest interval's end, on the motion's clock
  double last_source_stamp_t_ = 0.0;     ///< the newest increment sample's own stamp
  std::array<PendingInterval, kIntervalQueue> interval_queue_{};
  std::size_t interval_head_ = 0;
  std::size_t interval_count_ = 0;
  std::array<Measurement, kMeasurementQueue> measurement_queue_{};
  std::size_t measurement_count_ = 0;
  std::array<InitialSighting, kInitialSightings> initial_sightings_{};
  std::size_t initial_count_ = 0;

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
  std::optional<TrackerSample> last_fix_;  ///< the newest tracker fix (duplicates)
  std::optional<double> last_used_fix_t_;  ///< arrival of the newest fix given to the filter
  std::optional<GyroSample> held_gyro_;    ///< see aheadOfEverything
  std::optional<TrackerSample> held_fix_;
  std::array<TimeSpan, kGyroGaps> gyro_gaps_{};
  std::size_t gyro_gap_head_ = 0;
  std::size_t gyro_gap_count_ = 0;
  /// Where the standstill's gyro readings are continuous from (after any gap in them), and the
  /// raw angle there: the drift is measured from there on.
  double standstill_gyro_t_ = 0.0;
  double standstill_gyro_theta_ = 0.0;
  bool standstill_gyro_restarted_ = false;
  double max_gap_s_ = 0.0;           ///< RecoverySettings::max_gap_s, resolved
  bool reinitialising_ = false;      ///< measurements are held for a new start (recovery)
  double reinitialisation_t_ = 0.0;  ///< when it began; measurements before it are not held
  /// Measurements before this are too old: the steps there were set by a re-initialisation.
  double measurable_from_t_ = -std::numeric_limits<double>::infinity();
  /// The newest fix of a re-initialisation, which the position hangs on until the pose is found.
  struct FixAnchor {
    double t_s;
    Eigen::Vector2d z;
    Eigen::Matrix2d R;  ///< with the table's residual
  };
  std::optional<FixAnchor> anchor_;
  int gated_run_ = 0;           ///< consecutive gated measurements
  double gated_since_t_ = 0.0;  ///< the filter's time at the first of them
  double stereo_gate_nis_ = 0.0;
  double stereo_association_nis_ = 0.0;
  bool stereo_initialisation_done_ = false;  ///< the first frame's check (5.8.3) was made
  /// The augmented EKF (5.9) beside EKF2, fed the same increments; its estimate is the output.
  std::optional<AugmentedFilter> augmented_;
  std::array<PoseEstimate, kAugmentedOutputs> augmented_outputs_{};
  std::int64_t stereo_frames_ = 0;  ///< frames given to the augmented filter
  /// Ids given to unidentified landmarks the augmented filter tracks (above any map's, one hopes:
  /// documented).
  int next_unmapped_id_ = 1'000'000'000;
  double newest_t_ = -std::numeric_limits<double>::infinity();
  EstimatorCounters counters_;
};

}  // namespace omniloc
