#pragma once
// The embeddable estimator: odometry (wheels or twist), gyro and absolute measurements (tracker,
// landmarks) in, pose and covariance out.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <variant>

#include "omniloc/estimator/landmark_initialisation.hpp"
#include "omniloc/camera/stereo_reading.hpp"
#include "omniloc/estimator/stereo_settings.hpp"
#include "omniloc/filters/absolute_filter.hpp"
#include "omniloc/filters/augmented_filter.hpp"
#include "omniloc/kinematics/wheel_admissibility.hpp"
#include "omniloc/odometry/dead_reckoning.hpp"
#include "omniloc/odometry/twist_odometry_model.hpp"
#include "omniloc/sensors/gyro_integrator.hpp"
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
  /// While they fight, each axis of the interval's translation gets the variance
  /// (factor * misalignment * distance)^2: the direction the floor lets the platform go is
  /// uncertain by about the misalignment. 0 turns it off.
  double fighting_slip_factor = 1.0;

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

  LandmarkSettings landmarks;
  StereoSettings stereo;
};

struct GyroCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_time = 0;
  std::uint64_t ignored = 0;  ///< gyro disabled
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
  std::uint64_t initialisation = 0;       ///< used to find the initial pose
  std::uint64_t too_old = 0;
  std::uint64_t future = 0;
  std::uint64_t duplicate = 0;  ///< tracker: the fix before it again (time and place), dropped
  std::uint64_t skipped_rate = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_range = 0;  ///< landmarks: a range <= 0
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
  SampleCounters twist;  ///< twist samples (rejected_module_count unused)
  GyroCounters gyro;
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
  /// The end of the data (a replay's last sample): odometry intervals still waiting for a gyro
  /// reading that will not come are processed without it, so every odometry sample gets its
  /// estimate. Measurements measured after the last odometry stay pending (counted so).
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
  const AugmentedFilter* augmentedFilter() const {
    return augmented_ ? &*augmented_ : nullptr;
  }
  /// The increment source has had its first sample and the pose is known.
  bool started() const { return last_queued_t_.has_value() && initialised_; }
  bool initialised() const { return initialised_; }

  /// Counters, with pending fixes counted as pending.
  EstimatorCounters counters() const;
  const FusionSettings& settings() const { return settings_; }

 private:
  static constexpr std::size_t kIntervalQueue = 64;
  static constexpr std::size_t kMeasurementQueue = 32;
  static constexpr std::size_t kInitialSightings = 32;
  /// The augmented filter's estimates of the newest steps (recentStep); more than the interval
  /// queue can release at once.
  static constexpr std::size_t kAugmentedOutputs = 256;

  /// The wheel modules' increment model and the state it keeps between samples.
  struct WheelSource {
    explicit WheelSource(const OdometryModel& m) : model(m), admissibility(m.platform()) {}
    OdometryModel model;
    SteeringDirectionCache directions;
    WheelAdmissibility admissibility;
    RolledDistanceSmoother distances;
    OdometrySample reference{};
  };
  struct TwistSource {
    TwistParameters parameters;
    TwistSample reference{};  ///< held; its t_s is the motion's time (stamp + latency)
  };
  /// One odometry interval, its increment computed on arrival, waiting for the gyro to cover it.
  struct PendingInterval {
    double t0_s = 0.0;
    double t1_s = 0.0;
    OdometryIncrement step;
    bool wheels_fighting = false;
    double misalignment_rad = 0.0;  ///< the wheels' RMS misalignment (WheelAdmissibility)
  };

  void enqueue(const PendingInterval& interval);
  void processPending();
  void processInterval(const PendingInterval& interval);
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
