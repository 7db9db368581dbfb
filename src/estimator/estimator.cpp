#include "omniloc/estimator/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniloc/camera/stereo_pose.hpp"
#include "omniloc/filters/chi_square.hpp"
#include "omniloc/filters/dead_reckoning_filter.hpp"
#include "omniloc/filters/small_ldlt.hpp"
#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {

AbsoluteFilterConfig absoluteConfig(const FusionSettings& settings,
                                    const std::optional<TrackerCalibration>& calibration) {
  AbsoluteFilterConfig config = settings.absolute;
  // Without absolute fixes the filter is the thesis's dead reckoning (3.8): no a_max term. The
  // stereo camera's frames, like the tracker's fixes, correct the pose at instants between
  // which the constant-velocity assumption holds only to a_max (4.16-4.17).
  config.acceleration_noise =
      config.acceleration_noise && (settings.use_tracker || settings.stereo.use);
  // With a zero residual the state is inert (each fix scales it by its std, 0).
  config.bias_state = settings.use_tracker && calibration && settings.tracker_residual_correlated;
  config.bias_length_m = settings.tracker_residual_length_m;
  // The random walk is the gyro drift's; a twist source without a gyro puts its angular scale
  // error in that state, which does not wander.
  config.drift_random_walk = settings.use_gyro ? config.drift_random_walk : 0.0;
  return config;
}

PoseEstimate initialState(const std::optional<PoseEstimate>& initial) {
  return initial.value_or(PoseEstimate{});  // a provisional frame until landmarks fix the pose
}

/// Below this every wheel rolled less than a micrometre: the platform is standing.
constexpr double kStandstillDistance = 1e-6;

/// The two nearest candidates of an association, in squared Mahalanobis distance.
struct NearestTwo {
  double best = std::numeric_limits<double>::infinity();
  double second = std::numeric_limits<double>::infinity();
  std::int64_t best_id = -1;

  /// A candidate `id` at innovation nu with covariance S (skipped if S is not positive).
  void offer(const Eigen::Vector2d& nu, const Eigen::Matrix2d& S, std::int64_t id) {
    const SmallLdlt<2> ldlt(S);
    if (!ldlt.positive()) {
      return;
    }
    const double d2 = nu.dot(ldlt.solve(Eigen::Matrix<double, 2, 1>(nu)));
    if (d2 < best) {
      second = best;
      best = d2;
      best_id = id;
    } else if (d2 < second) {
      second = d2;
    }
  }
};

/// A stereo reading triangulated (camera frame), or why it cannot be: a non-finite value, or
/// a disparity or range the camera rejects.
std::variant<TriangulatedPoint, AbsoluteOutcome> triangulateReading(const StereoCamera& camera,
                                                                    const StereoReading& reading) {
  const StereoPixels& px = reading.pixels;
  if (!std::isfinite(reading.t_s) || !std::isfinite(px.u_left) || !std::isfinite(px.u_right) ||
      !std::isfinite(px.v_left) || !std::isfinite(px.v_right)) {
    return AbsoluteOutcome::kRejectedNonFinite;
  }
  const std::optional<TriangulatedPoint> point = triangulate(camera, px);
  if (!point) {
    return AbsoluteOutcome::kRejectedRange;  // too far, or behind the camera
  }
  return *point;
}

/// A filter's update outcome as the estimator counts it (EKF2's and the augmented filter's).
AbsoluteOutcome outcomeOf(MeasurementOutcome outcome) {
  switch (outcome) {
    case MeasurementOutcome::kApplied:
      return AbsoluteOutcome::kApplied;
    case MeasurementOutcome::kDownweighted:
      return AbsoluteOutcome::kDownweighted;
    case MeasurementOutcome::kGated:
      return AbsoluteOutcome::kGated;
    case MeasurementOutcome::kTooOld:
      return AbsoluteOutcome::kTooOld;
    case MeasurementOutcome::kStepFull:
      return AbsoluteOutcome::kStepFull;
    case MeasurementOutcome::kFuture:
      return AbsoluteOutcome::kFuture;
    case MeasurementOutcome::kDegenerate:
      return AbsoluteOutcome::kDegenerate;
  }
  return AbsoluteOutcome::kDegenerate;
}

AbsoluteOutcome outcomeOf(const AugmentedUpdate& update) {
  return outcomeOf(update.outcome);
}

bool standing(const OdometryIncrement& step) {
  return step.increment.vector().cwiseAbs().maxCoeff() < kStandstillDistance;
}

/// The variance of a heading known only to lie on the circle (uniform on (-pi, pi]).
constexpr double kUniformHeadingVariance = kPi * kPi / 3.0;

/// RecoverySettings::max_gap_s, or the gap over which the unmodelled heading a T^2 / 2 reaches
/// kLinearisableHeadingRad.
double resolvedMaxGap(const FusionSettings& settings) {
  if (settings.recovery.max_gap_s) {
    return *settings.recovery.max_gap_s;
  }
  const double a = settings.absolute.max_acceleration.z();
  return a > 0.0 ? std::sqrt(2.0 * kLinearisableHeadingRad / a)
                 : std::numeric_limits<double>::infinity();
}

void validate(const PlausibilityLimits& limits) {
  if (!(limits.max_wheel_speed_mps > 0.0) || !(limits.max_steering_rate_radps > 0.0) ||
      !(limits.gyro_range_radps > 0.0)) {
    throw std::invalid_argument(
        "estimator: the wheel speed, steering rate and gyro range limits must be > 0");
  }
  if (!(limits.tracker_area_min.array() < limits.tracker_area_max.array()).all()) {
    throw std::invalid_argument("estimator: the tracker's working area must have min < max");
  }
}

void validate(const RecoverySettings& recovery, double gyro_max_gap_s) {
  if (!(recovery.max_gap_s.value_or(1.0) > 0.0) || !(recovery.max_gated_s >= 0.0) ||
      recovery.min_gated < 1 || !(recovery.window_s > 0.0) ||
      !(recovery.max_position_std_m > 0.0) || !(recovery.max_heading_std_rad > 0.0)) {
    throw std::invalid_argument(
        "estimator: recovery needs max_gap, window and the std bounds > 0, max_gated >= 0 and "
        "min_gated >= 1");
  }
  if (!(gyro_max_gap_s > 0.0)) {
    throw std::invalid_argument("estimator: gyro max_gap must be > 0");
  }
}

/// The a_max term of (4.16-4.17) over an interval of dt: what the motion may have done that
/// an increment assuming it uniform does not see.
void addAccelerationTerm(const Eigen::Vector3d& max_acceleration, double dt,
                         Eigen::Matrix3d& covariance) {
  const Eigen::Vector3d sigma_a = 0.5 * max_acceleration * dt * dt;
  covariance.diagonal() += sigma_a.cwiseAbs2();
}

}  // namespace

const char* toString(AbsoluteSensor sensor) {
  switch (sensor) {
    case AbsoluteSensor::kTracker:
      return "tracker";
    case AbsoluteSensor::kLandmarks:
      return "landmarks";
    case AbsoluteSensor::kStereo:
      return "stereo";
  }
  return "?";
}

Estimator::Estimator(const OdometryModel& model, const FusionSettings& settings,
                     std::optional<TrackerCalibration> calibration,
                     const Pose2& T_world_platform_initial,
                     const Eigen::Matrix3d& initial_covariance)
    : Estimator(IncrementSource(model), settings, std::move(calibration),
                PoseEstimate{0.0, T_world_platform_initial, initial_covariance}) {}

Estimator::Estimator(const IncrementSource& source, const FusionSettings& settings,
                     std::optional<TrackerCalibration> calibration,
                     std::optional<PoseEstimate> initial)
    : source_(std::holds_alternative<OdometryModel>(source)
                  ? std::variant<WheelSource, TwistSource>(std::in_place_type<WheelSource>,
                                                           std::get<OdometryModel>(source),
                                                           settings.max_wheel_misalignment_rad)
                  : std::variant<WheelSource, TwistSource>(
                        std::in_place_type<TwistSource>,
                        TwistSource{std::get<TwistParameters>(source), {}, std::nullopt})),
      settings_(settings),
      calibration_(std::move(calibration)),
      filter_(absoluteConfig(settings, calibration_), 0.0, initialState(initial).T_world_platform,
              initialState(initial).covariance),
      landmark_gate_nis_(chiSquareQuantile(2, settings.landmarks.sensor.gate_probability)),
      initialised_(initial.has_value()),
      drift_radps_(settings.gyro.drift_radps),
      yaw_rate_(settings.gyro),
      max_gap_s_(resolvedMaxGap(settings)) {
  validate(settings.limits);
  validate(settings.recovery, settings.gyro_max_gap_s);
  for (const double std_s : {settings.tracker_delay_std_s, settings.tracker_delay_jitter_std_s}) {
    if (!(std::isfinite(std_s) && std_s >= 0.0)) {
      throw std::invalid_argument(
          "estimator: tracker delay std and jitter must be finite and >= 0");
    }
  }
  const double drift_std = settings.gyro.drift_std_radps;
  if (!(std::isfinite(drift_std) && drift_std >= 0.0)) {
    throw std::invalid_argument("estimator: gyro drift std must be finite and >= 0");
  }
  if (const auto* twist_source = std::get_if<TwistSource>(&source_)) {
    validate(twist_source->parameters);
  }
  if (settings.landmarks.use) {
    validate(settings.landmarks.sensor);
  }
  if (settings.stereo.use && settings.stereo.filter == StereoLandmarkFilter::kAugmented) {
    if (settings.use_tracker || settings.landmarks.use) {
      throw std::invalid_argument(
          "estimator: the augmented stereo filter takes odometry, gyro and stereo only (use the "
          "map filter with a tracker or range-bearing landmarks)");
    }
    AugmentedFilterConfig config;
    config.max_landmarks = static_cast<std::size_t>(settings.stereo.max_landmarks);
    config.gate_probability = settings.stereo.camera.gate_probability;
    config.huber_k = settings.stereo.camera.huber_k;
    config.max_acceleration = settings.absolute.max_acceleration;
    config.acceleration_noise = settings.absolute.acceleration_noise;
    augmented_.emplace(config);
  }
  if (settings.stereo.use) {
    validate(settings.stereo.camera);
    stereo_gate_nis_ = chiSquareQuantile(2, settings.stereo.camera.gate_probability);
    stereo_association_nis_ = chiSquareQuantile(2, settings.stereo.association_gate_probability);
  }
  const bool stereo_initialises = settings.stereo.use && settings.stereo.initialise_from_landmarks;
  if (!initial && !settings.landmarks.use && !stereo_initialises) {
    throw std::invalid_argument(
        "estimator: without an initial pose, landmarks or the stereo camera must be in use to "
        "find it");
  }
  // The configured drift's error, until (and unless) a standstill measures the drift. Without a
  // gyro, a twist source's angular scale error takes that state (twistIncrement's Jacobian).
  const auto* twist = std::get_if<TwistSource>(&source_);
  const double error_std =
      twist != nullptr && !settings.use_gyro ? twist->parameters.scale_angular_std : drift_std;
  filter_.setDriftErrorVariance(error_std * error_std);
  if (delayEstimated()) {
    filter_.setDelayErrorVariance(settings.tracker_delay_std_s * settings.tracker_delay_std_s);
  }
  counters_.drift_radps = drift_radps_;
  counters_.drift_std_radps = drift_std;
}

Estimator::WheelSource::WheelSource(const OdometryModel& m,
                                    const std::optional<double>& max_misalignment)
    : model(m), admissibility(m.platform()) {
  double coarsest = 0.0;
  for (int i = 0; i < m.platform().moduleCount(); ++i) {
    coarsest = std::max(coarsest, m.platform().modules[i].steerQuantumRad());
  }
  max_misalignment_rad = max_misalignment.value_or(kMisalignmentQuanta * coarsest);
}

bool Estimator::delayEstimated() const {
  return settings_.use_tracker && settings_.delay_compensation &&
         settings_.tracker_delay_std_s > 0.0;
}

void Estimator::noteTime(double t_s) {
  newest_t_ = std::max(newest_t_, t_s);
}

void Estimator::start(double t_s) {
  filter_.setInitialTime(t_s);
  standstill_end_t_ = t_s;
  if (augmented_ && initialised_) {
    augmented_->initialise(t_s, filter_.pose(), filter_.covariance());
    recordAugmentedOutput();
  }
}

PoseEstimate Estimator::recentStep(std::size_t age) const {
  if (!augmented_ || age >= kAugmentedOutputs || age > filter_.stepCount()) {
    return filter_.recent(age);
  }
  return augmented_outputs_[(filter_.stepCount() - age) % kAugmentedOutputs];
}

void Estimator::recordAugmentedOutput() {
  augmented_outputs_[filter_.stepCount() % kAugmentedOutputs] =
      PoseEstimate{filter_.time(), augmented_->pose(), augmented_->poseCovariance()};
}

bool Estimator::acceptIncrementSample(SampleCounters& c, double t_motion_s, double t_stamp_s) {
  const bool first = !last_queued_t_.has_value();
  ++c.accepted;
  last_queued_t_ = t_motion_s;
  last_source_stamp_t_ = t_stamp_s;
  noteTime(t_stamp_s);
  if (first) {
    start(t_motion_s);
  }
  return first;
}

SampleOutcome Estimator::addOdometry(const OdometrySample& sample) {
  SampleCounters& c = counters_.odometry;
  auto* wheels = std::get_if<WheelSource>(&source_);
  if (wheels == nullptr) {
    ++c.rejected_module_count;  // a twist estimator has no wheel modules
    return SampleOutcome::kRejectedModuleCount;
  }
  if (const auto rejected =
          screenOdometrySample(sample, wheels->model.platform().moduleCount(), std::nullopt, c)) {
    return *rejected;
  }
  settleHeldIncrement(sample.t_s);
  if (last_queued_t_ && !(sample.t_s > *last_queued_t_)) {
    ++c.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  confirmHeld(sample.t_s);
  if (aheadOfEverything(sample.t_s)) {
    wheels->held = sample;
    return SampleOutcome::kHeld;
  }
  return useOdometry(*wheels, sample);
}

SampleOutcome Estimator::useOdometry(WheelSource& wheels, const OdometrySample& sample) {
  if (const auto rejected = screenWheelMotion(wheels, sample)) {
    return *rejected;
  }
  SampleCounters& c = counters_.odometry;
  if (acceptIncrementSample(c, sample.t_s, sample.t_s)) {
    wheels.reference = sample;
    return SampleOutcome::kInitialised;
  }
  PendingInterval interval;
  interval.t0_s = wheels.reference.t_s;
  interval.t1_s = sample.t_s;
  interval.step =
      wheels.model.increment(wheels.reference, sample, wheels.directions, wheels.distances);
  interval.wheels_fighting = wheelsFighting(wheels, interval.step);
  interval.misalignment_rad = wheels.admissibility.misalignmentRad(wheels.directions.latest());
  wheels.reference = sample;
  wheels.last_interval = interval;
  enqueue(interval);
  return SampleOutcome::kPropagated;
}

std::optional<SampleOutcome> Estimator::screenWheelMotion(WheelSource& wheels,
                                                          const OdometrySample& sample) {
  if (!last_queued_t_) {
    return std::nullopt;  // the first sample: nothing to compare it with
  }
  std::uint64_t* reason = implausibleWheelMotion(wheels, wheels.reference, sample);
  if (reason == nullptr) {
    wheels.rejected.reset();
    return std::nullopt;
  }
  // Readings are cumulative: a rejected sample loses nothing, the next good one spans it.
  // Unless the readings stayed where they jumped: then only the last rejected one is a reference
  // the next samples agree with.
  if (wheels.rejected && implausibleWheelMotion(wheels, *wheels.rejected, sample) == nullptr) {
    bridgeJump(wheels);
    wheels.rejected.reset();
    return std::nullopt;
  }
  ++*reason;
  wheels.rejected = sample;
  return SampleOutcome::kRejectedImplausible;
}

std::uint64_t* Estimator::implausibleWheelMotion(const WheelSource& wheels,
                                                 const OdometrySample& from,
                                                 const OdometrySample& to) {
  const double dt = to.t_s - from.t_s;
  const PlausibilityLimits& limits = settings_.limits;
  const Platform& platform = wheels.model.platform();
  for (int i = 0; i < platform.moduleCount(); ++i) {
    const WheelModule& module = platform.modules[i];
    const double rolled = module.wheel_radius_m * (to.drive_rad[i] - from.drive_rad[i]);
    if (std::abs(rolled) > limits.max_wheel_speed_mps * dt) {
      return &counters_.implausible.wheel_speed;
    }
    const double turned = angleDifference(to.steer_rad[i], from.steer_rad[i]);
    if (module.steerable && std::abs(turned) > limits.max_steering_rate_radps * dt) {
      return &counters_.implausible.steering_rate;
    }
  }
  return nullptr;
}

void Estimator::bridgeJump(WheelSource& wheels) {
  const OdometrySample& jumped = *wheels.rejected;
  PendingInterval bridge;
  bridge.t0_s = wheels.reference.t_s;
  bridge.t1_s = jumped.t_s;
  const double dt = bridge.t1_s - bridge.t0_s;
  if (wheels.last_interval) {
    const PendingInterval& before = *wheels.last_interval;
    const double ratio = dt / (before.t1_s - before.t0_s);
    bridge.step.increment = Increment2::fromVector(before.step.increment.vector() * ratio);
    bridge.step.covariance = before.step.covariance * ratio;
    bridge.wheels_fighting = before.wheels_fighting;
    bridge.misalignment_rad = before.misalignment_rad;
  }
  if (!filterCoversAcceleration() || standing(bridge.step)) {
    addAccelerationTerm(settings_.absolute.max_acceleration, dt, bridge.step.covariance);
  }
  ++counters_.implausible.odometry_jumps;
  last_queued_t_ = jumped.t_s;
  last_source_stamp_t_ = jumped.t_s;
  noteTime(jumped.t_s);
  wheels.reference = jumped;
  wheels.last_interval = bridge;
  enqueue(bridge);
}

SampleOutcome Estimator::addTwist(const TwistSample& sample) {
  SampleCounters& c = counters_.twist;
  auto* twist = std::get_if<TwistSource>(&source_);
  if (twist == nullptr) {
    ++c.rejected_module_count;  // a wheel estimator takes encoders, not a twist
    return SampleOutcome::kRejectedModuleCount;
  }
  if (!std::isfinite(sample.t_s) || !std::isfinite(sample.vx_mps) ||
      !std::isfinite(sample.vy_mps) || !std::isfinite(sample.omega_radps)) {
    ++c.rejected_non_finite;
    return SampleOutcome::kRejectedNonFinite;
  }
  settleHeldIncrement(sample.t_s);
  // The log's stamp, moved to the motion it describes.
  const double t_motion = sample.t_s + twist->parameters.latency_s;
  if (last_queued_t_ && !(t_motion > *last_queued_t_)) {
    ++c.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  confirmHeld(sample.t_s);
  if (std::hypot(sample.vx_mps, sample.vy_mps) > settings_.limits.max_wheel_speed_mps) {
    ++counters_.implausible.twist_speed;  // the twist before it stays held
    return SampleOutcome::kRejectedImplausible;
  }
  if (aheadOfEverything(sample.t_s)) {  // on the stamps' clock, which the gyro's shares
    twist->held = sample;
    return SampleOutcome::kHeld;
  }
  return useTwist(*twist, sample);
}

SampleOutcome Estimator::useTwist(TwistSource& twist, const TwistSample& sample) {
  const double t_motion = sample.t_s + twist.parameters.latency_s;
  TwistSample held = sample;
  held.t_s = t_motion;
  if (acceptIncrementSample(counters_.twist, t_motion, sample.t_s)) {
    twist.reference = held;
    return SampleOutcome::kInitialised;
  }
  PendingInterval interval;
  interval.t0_s = twist.reference.t_s;
  interval.t1_s = t_motion;
  interval.step = twistIncrement(twist.parameters, twist.reference, t_motion - interval.t0_s);
  addLatencyUncertainty(twist.parameters, twist.reference, held, interval.step);
  twist.reference = held;
  enqueue(interval);
  return SampleOutcome::kPropagated;
}

void Estimator::enqueue(const PendingInterval& interval) {
  if (interval_count_ == kIntervalQueue) {
    processInterval(interval_queue_[interval_head_]);  // full: the oldest cannot wait longer
    interval_head_ = (interval_head_ + 1) % kIntervalQueue;
    --interval_count_;
  }
  interval_queue_[(interval_head_ + interval_count_) % kIntervalQueue] = interval;
  ++interval_count_;
  processPending();
}

SampleOutcome Estimator::addGyro(const GyroSample& sample) {
  GyroCounters& c = counters_.gyro;
  if (!settings_.use_gyro) {
    ++c.ignored;
    return SampleOutcome::kInitialised;
  }
  if (!std::isfinite(sample.t_s) || !std::isfinite(sample.rate_radps)) {
    ++c.rejected_non_finite;
    return SampleOutcome::kRejectedNonFinite;
  }
  if (std::abs(sample.rate_radps) > settings_.limits.gyro_range_radps) {
    ++c.rejected_range;  // the next reading's rate is held over this one's interval too
    return SampleOutcome::kRejectedImplausible;
  }
  settleHeldGyro(sample.t_s);
  if (!gyro_.empty() && !(sample.t_s > gyro_.latestTime())) {
    ++c.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  confirmHeld(sample.t_s);
  if (aheadOfEverything(sample.t_s)) {
    held_gyro_ = sample;
    return SampleOutcome::kHeld;
  }
  return acceptGyro(sample);
}

SampleOutcome Estimator::acceptGyro(const GyroSample& sample) {
  ++counters_.gyro.accepted;
  const bool first = gyro_.empty();
  if (!first && sample.t_s - gyro_.latestTime() > settings_.gyro_max_gap_s) {
    recordGyroGap(gyro_.latestTime(), sample.t_s);
  }
  gyro_.add(sample);
  if (first) {
    standstill_gyro_t_ = sample.t_s;
  } else if (standstill_gyro_restarted_) {
    // The first reading after a gap in the standstill: the drift is measured from here.
    standstill_gyro_theta_ = *gyro_.angleAt(sample.t_s);
    standstill_gyro_restarted_ = false;
  }
  noteTime(sample.t_s);
  processPending();
  return first ? SampleOutcome::kInitialised : SampleOutcome::kPropagated;
}

bool Estimator::aheadOfEverything(double t_s) const {
  return std::isfinite(newest_t_) && t_s > newest_t_ + settings_.max_lead_s;
}

void Estimator::confirmHeld(double t_s) {
  // The increment sample first: at equal times it goes before the gyro (which it waits for)
  // and the fixes (which wait for it), as in a replay.
  if (const std::optional<double> held = heldIncrementStamp();
      held && t_s >= *held - settings_.max_lead_s) {
    useHeldIncrement();
  }
  if (held_gyro_ && t_s >= held_gyro_->t_s - settings_.max_lead_s) {
    const GyroSample held = *held_gyro_;
    held_gyro_.reset();
    acceptGyro(held);
  }
  if (held_fix_ && t_s >= held_fix_->t_s - settings_.max_lead_s) {
    const TrackerSample held = *held_fix_;
    held_fix_.reset();
    acceptFix(held);
  }
}

std::optional<double> Estimator::heldIncrementStamp() const {
  if (const auto* wheels = std::get_if<WheelSource>(&source_); wheels != nullptr && wheels->held) {
    return wheels->held->t_s;
  }
  if (const auto* twist = std::get_if<TwistSource>(&source_); twist != nullptr && twist->held) {
    return twist->held->t_s;
  }
  return std::nullopt;
}

void Estimator::useHeldIncrement() {
  if (auto* wheels = std::get_if<WheelSource>(&source_); wheels != nullptr && wheels->held) {
    const OdometrySample held = *wheels->held;
    wheels->held.reset();
    useOdometry(*wheels, held);
  } else if (auto* twist = std::get_if<TwistSource>(&source_); twist != nullptr && twist->held) {
    const TwistSample held = *twist->held;
    twist->held.reset();
    useTwist(*twist, held);
  }
}

void Estimator::settleHeldIncrement(double t_s) {
  const std::optional<double> held = heldIncrementStamp();
  if (!held) {
    return;
  }
  if (t_s > *held) {
    useHeldIncrement();
    return;
  }
  // The stream went back before it: its stamp was a glitch. The time line goes on from the last
  // good sample, and the readings being cumulative, the next good one spans the glitch.
  if (auto* wheels = std::get_if<WheelSource>(&source_)) {
    wheels->held.reset();
    ++counters_.odometry.rejected_time;
  } else if (auto* twist = std::get_if<TwistSource>(&source_)) {
    twist->held.reset();
    ++counters_.twist.rejected_time;
  }
}

void Estimator::settleHeldGyro(double t_s) {
  if (!held_gyro_) {
    return;
  }
  const GyroSample held = *held_gyro_;
  held_gyro_.reset();
  if (t_s > held.t_s) {
    acceptGyro(held);
  } else {
    ++counters_.gyro.rejected_time;  // the stream went back before it: its stamp was a glitch
  }
}

void Estimator::recordGyroGap(double t0_s, double t1_s) {
  ++counters_.gyro.gaps;
  if (!motion_started_) {
    standstill_gyro_t_ = t1_s;  // the held rate over the gap is not the drift
    standstill_gyro_restarted_ = true;
  }
  if (gyro_gap_count_ == kGyroGaps) {
    // The oldest lies behind every interval still to come (see kGyroGaps).
    gyro_gap_head_ = (gyro_gap_head_ + 1) % kGyroGaps;
    --gyro_gap_count_;
  }
  gyro_gaps_[(gyro_gap_head_ + gyro_gap_count_) % kGyroGaps] = TimeSpan{t0_s, t1_s};
  ++gyro_gap_count_;
}

bool Estimator::acrossGyroGap(double t0_s, double t1_s) {
  // Intervals come in time order: a gap that ended before this one started is done with.
  while (gyro_gap_count_ > 0 && gyro_gaps_[gyro_gap_head_].t1_s <= t0_s) {
    gyro_gap_head_ = (gyro_gap_head_ + 1) % kGyroGaps;
    --gyro_gap_count_;
  }
  for (std::size_t i = 0; i < gyro_gap_count_; ++i) {
    const TimeSpan& gap = gyro_gaps_[(gyro_gap_head_ + i) % kGyroGaps];
    if (gap.t0_s < t1_s && gap.t1_s > t0_s) {
      return true;
    }
  }
  return false;
}

void Estimator::processPending() {
  while (interval_count_ > 0) {
    const PendingInterval& next = interval_queue_[interval_head_];
    const bool gyro_covers = !gyro_.empty() && gyro_.latestTime() >= next.t1_s;
    // Waited on the clock the gyro's stamps share: a twist log's own stamps, not the motion's
    // (which a positive latency puts ahead of every gyro reading yet received).
    const bool waited_enough = last_source_stamp_t_ - next.t1_s > settings_.gyro_max_wait_s;
    if (settings_.use_gyro && !gyro_covers && !waited_enough) {
      return;  // the gyro is expected shortly
    }
    processInterval(next);
    interval_head_ = (interval_head_ + 1) % kIntervalQueue;
    --interval_count_;
  }
}

void Estimator::finish() {
  // Nothing after a held increment sample says its time was a glitch: it is used (a pause of
  // every sensor before the last sample, or the odometry's only sample after one), and confirms
  // a held gyro reading or fix near it as any other sensor's sample would.
  if (const std::optional<double> held = heldIncrementStamp()) {
    useHeldIncrement();
    confirmHeld(*held);
  }
  // Nothing after a held gyro reading or fix confirmed its time.
  if (held_gyro_) {
    ++counters_.gyro.rejected_time;
    held_gyro_.reset();
  }
  if (held_fix_) {
    count(AbsoluteSensor::kTracker, AbsoluteOutcome::kFuture);
    held_fix_.reset();
  }
  while (interval_count_ > 0) {
    processInterval(interval_queue_[interval_head_]);
    interval_head_ = (interval_head_ + 1) % kIntervalQueue;
    --interval_count_;
  }
}

void Estimator::updateStandstill(const OdometryIncrement& step, double t_s) {
  if (motion_started_) {
    return;
  }
  if (standing(step)) {
    standstill_end_t_ = t_s;
    return;
  }
  motion_started_ = true;
  if (!settings_.use_gyro || !settings_.drift_from_standstill || gyro_.empty()) {
    return;
  }
  // From the first reading, or from the first after the standstill's last gap in the readings.
  const double duration = standstill_end_t_ - standstill_gyro_t_;
  const std::optional<double> theta = gyro_.angleAt(standstill_end_t_);
  if (theta && duration >= settings_.min_standstill_s) {
    drift_radps_ = (*theta - standstill_gyro_theta_) / duration;
    // The mean of white rate noise over the standstill: var = Vdot_g / T. EKF2 carries it.
    const double variance = settings_.gyro.time_variance_rad2_per_s / duration;
    filter_.setDriftErrorVariance(variance);
    counters_.drift_std_radps = std::sqrt(variance);
    counters_.drift_measured = true;
    counters_.drift_radps = drift_radps_;
    counters_.standstill_s = duration;
  }
}

bool Estimator::wheelsFighting(const WheelSource& wheels, const OdometryIncrement& step) const {
  // Standing wheels cannot slip, however they are turned: the zero increment is exact.
  return !standing(step) && wheels.admissibility.misalignmentRad(wheels.directions.latest()) >
                                wheels.max_misalignment_rad;
}

void Estimator::processInterval(const PendingInterval& interval) {
  OdometryIncrement step = interval.step;
  if (interval.wheels_fighting) {
    // Misaligned wheels slip against each other and the floor settles the fight: the way the
    // platform went is uncertain by about the misalignment, over the distance it rolled.
    const double k = settings_.fighting_slip_factor * interval.misalignment_rad *
                     step.increment.vector().head<2>().norm();
    step.covariance.topLeftCorner<2, 2>() += Eigen::Matrix2d::Identity() * k * k;
  }
  updateStandstill(step, interval.t1_s);
  if (settings_.use_gyro) {
    fuseGyro(interval, step);
  }
  const double dt = interval.t1_s - interval.t0_s;
  // A gap the increment cannot bridge: the platform moved, and over that long its motion need
  // not have been the uniform one the increment assumes.
  const bool gap = dt > max_gap_s_ && !standing(step);
  if (gap && !filterCoversAcceleration()) {
    addAccelerationTerm(settings_.absolute.max_acceleration, dt, step.covariance);
  }
  filter_.predict(interval.t1_s, step);
  if (reinitialising_ && anchor_) {
    // Moving on from the newest fix with a heading this uncertain spreads the position around a
    // circle, not along the line the linearised propagation gives.
    const PoseEstimate now = filter_.recent(0);
    filter_.setPoseCovariance(
        anchoredCovariance(now.covariance(2, 2), now.T_world_platform.translation()));
  }
  if (augmented_ && initialised_) {
    augmented_->predict(interval.t1_s, step);
    recordAugmentedOutput();
  }
  if (gap) {
    ++counters_.recovery.odometry_gaps;
    if (canReinitialise()) {
      startReinitialisation(Reinitialisation::kAfterGap, Eigen::Matrix2d::Zero());
    }
  }
  applyPendingMeasurements();
}

void Estimator::fuseGyro(const PendingInterval& interval, OdometryIncrement& step) {
  // The angle at the interval's start is the last one's end, unless that went without gyro.
  const std::optional<double> theta0 = last_gyro_angle_ && last_gyro_angle_->t_s == interval.t0_s
                                           ? std::optional<double>(last_gyro_angle_->theta_rad)
                                           : gyro_.angleAt(interval.t0_s);
  const std::optional<double> theta1 = gyro_.angleAt(interval.t1_s);
  last_gyro_angle_.reset();
  if (theta1) {
    last_gyro_angle_ = GyroAngle{interval.t1_s, *theta1};
  }
  // Across a gap in the readings the angle is one reading's rate times the gap: not measured.
  if (!theta0 || !theta1 || acrossGyroGap(interval.t0_s, interval.t1_s)) {
    ++counters_.odometry_without_gyro;
    return;
  }
  const double dt = interval.t1_s - interval.t0_s;
  const double z = correctedGyroIncrement(settings_.gyro, *theta1 - *theta0, drift_radps_, dt);
  // (3.16) sized by |rate| from earlier readings only: independent of this one's noise.
  const double R = gyroIncrementVariance(settings_.gyro, dt, yaw_rate_.value() * dt);
  if (interval.wheels_fighting) {
    step = replaceHeadingWithGyro(step, z, R, dt / settings_.gyro.scale);
    ++counters_.odometry_heading_from_gyro;
  } else {
    step = fuseGyroIncrement(step, z, R, nullptr, dt / settings_.gyro.scale);
  }
  yaw_rate_.add(z, dt);
  ++counters_.odometry_with_gyro;
}

bool Estimator::filterCoversAcceleration() const {
  return settings_.absolute.acceleration_noise && (settings_.use_tracker || settings_.stereo.use);
}

bool Estimator::canReinitialise() const {
  return initialised_ && !augmented_ && (settings_.use_tracker || settings_.landmarks.use);
}

void Estimator::startReinitialisation(Reinitialisation why, const Eigen::Matrix2d& position_miss) {
  if (reinitialising_) {
    return;  // already waiting for the sensor
  }
  reinitialising_ = true;
  reinitialisation_t_ = time();
  anchor_.reset();
  initial_count_ = 0;
  gated_run_ = 0;
  Eigen::Matrix3d P = filter_.covariance();
  P.topLeftCorner<2, 2>() += position_miss;
  if (why == Reinitialisation::kAfterGap) {
    ++counters_.recovery.reinitialised_after_gap;
    P(2, 2) = std::min(P(2, 2), kUniformHeadingVariance);  // no heading is off by more
  } else {
    ++counters_.recovery.reinitialised_after_divergence;
    P(2, 2) = std::max(P(2, 2), kUniformHeadingVariance);  // it may be anywhere
  }
  P.row(2).head<2>().setZero();
  P.col(2).head<2>().setZero();
  filter_.setPoseCovariance(P);
}

void Estimator::watchForDivergence(const Measurement& m, const MeasurementResult& result) {
  if (result.outcome == MeasurementOutcome::kApplied ||
      result.outcome == MeasurementOutcome::kDownweighted) {
    gated_run_ = 0;
    return;
  }
  if (result.outcome != MeasurementOutcome::kGated ||
      m.sensor == static_cast<std::uint8_t>(AbsoluteSensor::kStereo)) {
    return;
  }
  if (gated_run_++ == 0) {
    gated_since_t_ = time();
  }
  const RecoverySettings& recovery = settings_.recovery;
  if (gated_run_ < recovery.min_gated || time() - gated_since_t_ < recovery.max_gated_s ||
      !canReinitialise()) {
    return;
  }
  // A fix's innovation is the position's miss; a sighting's range innovation its size.
  const Eigen::Matrix2d miss =
      m.kind == MeasurementKind::kPositionFix
          ? Eigen::Matrix2d(result.innovation * result.innovation.transpose())
          : Eigen::Matrix2d(Eigen::Matrix2d::Identity() * result.innovation.x() *
                            result.innovation.x());
  startReinitialisation(Reinitialisation::kAfterDivergence, miss);
}

AbsoluteOutcome Estimator::count(AbsoluteSensor sensor, AbsoluteOutcome outcome) {
  MeasurementCounters& c = counters_.of(sensor);
  switch (outcome) {
    case AbsoluteOutcome::kApplied:
      ++c.applied;
      break;
    case AbsoluteOutcome::kDownweighted:
      ++c.applied;
      ++c.downweighted;
      break;
    case AbsoluteOutcome::kPending:
      break;  // counted when it is applied, or as pending at the end
    case AbsoluteOutcome::kGated:
      ++c.gated;
      break;
    case AbsoluteOutcome::kOutsideCalibration:
      ++c.outside_calibration;
      break;
    case AbsoluteOutcome::kUnknownLandmark:
      ++c.unknown_landmark;
      break;
    case AbsoluteOutcome::kAmbiguous:
      ++c.ambiguous;
      break;
    case AbsoluteOutcome::kInitialisation:
      ++c.initialisation;
      break;
    case AbsoluteOutcome::kTooOld:
      ++c.too_old;
      break;
    case AbsoluteOutcome::kFuture:
      ++c.future;
      break;
    case AbsoluteOutcome::kDuplicate:
      ++c.duplicate;
      break;
    case AbsoluteOutcome::kSkippedRate:
      ++c.skipped_rate;
      break;
    case AbsoluteOutcome::kRejectedNonFinite:
      ++c.rejected_non_finite;
      break;
    case AbsoluteOutcome::kRejectedRange:
      ++c.rejected_range;
      break;
    case AbsoluteOutcome::kImplausible:
      ++c.implausible;
      break;
    case AbsoluteOutcome::kStepFull:
      ++c.step_full;
      break;
    case AbsoluteOutcome::kQueueFull:
      ++c.queue_full;
      break;
    case AbsoluteOutcome::kDegenerate:
      ++c.degenerate;
      break;
    case AbsoluteOutcome::kIgnored:
      ++c.ignored;
      break;
  }
  return outcome;
}

AbsoluteOutcome Estimator::addTracker(const TrackerSample& sample) {
  constexpr AbsoluteSensor kSensor = AbsoluteSensor::kTracker;
  if (!settings_.use_tracker) {
    return count(kSensor, AbsoluteOutcome::kIgnored);
  }
  if (!std::isfinite(sample.t_s) || !sample.p_raw.allFinite()) {
    return count(kSensor, AbsoluteOutcome::kRejectedNonFinite);
  }
  const PlausibilityLimits& limits = settings_.limits;
  if (!(sample.p_raw.array() >= limits.tracker_area_min.array()).all() ||
      !(sample.p_raw.array() <= limits.tracker_area_max.array()).all()) {
    return count(kSensor, AbsoluteOutcome::kImplausible);  // outside its working area
  }
  if (!std::isfinite(newest_t_)) {
    return count(kSensor, AbsoluteOutcome::kFuture);  // ahead of every other sensor, all unseen
  }
  if (held_fix_ && sample.t_s == held_fix_->t_s && sample.p_raw == held_fix_->p_raw) {
    return count(kSensor, AbsoluteOutcome::kDuplicate);
  }
  settleHeldFix(sample);
  confirmHeld(sample.t_s);
  if (aheadOfEverything(sample.t_s)) {
    held_fix_ = sample;
    return AbsoluteOutcome::kPending;
  }
  return acceptFix(sample);
}

void Estimator::settleHeldFix(const TrackerSample& next) {
  if (!held_fix_) {
    return;
  }
  const TrackerSample held = *held_fix_;
  held_fix_.reset();
  if (next.t_s > held.t_s) {
    acceptFix(held);
  } else {
    count(AbsoluteSensor::kTracker, AbsoluteOutcome::kFuture);  // a glitch: the stream went back
  }
}

double Estimator::correlatedNoiseFactor(double since_last_fix_s) const {
  const double T = settings_.tracker_noise_correlation_time_s.value_or(
      calibration_ ? calibration_->options().noise_correlation_time_s : 0.0);
  if (!(T > 0.0) || !(since_last_fix_s > 0.0)) {
    return 1.0;
  }
  // (1 + a) / (1 - a): the variance of the mean of n fixes of AR(1) noise, times n, for large n.
  const double a = std::exp(-since_last_fix_s / T);
  return (1.0 + a) / (1.0 - a);
}

AbsoluteOutcome Estimator::acceptFix(const TrackerSample& sample) {
  constexpr AbsoluteSensor kSensor = AbsoluteSensor::kTracker;
  if (last_fix_ && sample.t_s == last_fix_->t_s && sample.p_raw == last_fix_->p_raw) {
    return count(kSensor, AbsoluteOutcome::kDuplicate);  // a row written twice: used once
  }
  last_fix_ = sample;
  if (!started()) {
    return count(kSensor, AbsoluteOutcome::kTooOld);  // nothing to update yet
  }
  const double t_measured = settings_.delay_compensation ? sample.t_s - settings_.tracker_delay_s
                                                         : std::max(sample.t_s, time());
  // Decimation to tracker_min_interval_s on a schedule of due times, so a 33 Hz tracker asked
  // for 30 Hz delivers 30 fixes a second (not every other one).
  const double interval = settings_.tracker_min_interval_s;
  if (interval > 0.0) {
    if (next_fix_due_t_ && t_measured < *next_fix_due_t_ - 1e-9) {
      return count(kSensor, AbsoluteOutcome::kSkippedRate);
    }
    const bool behind = !next_fix_due_t_ || t_measured - *next_fix_due_t_ > interval;
    next_fix_due_t_ = behind ? t_measured + interval : *next_fix_due_t_ + interval;
  }
  AbsoluteFix fix;
  fix.t_s = settings_.delay_compensation ? t_measured : time();  // thesis: the newest state
  fix.lever_arm = settings_.tracker_lever_arm;
  if (calibration_) {
    const std::optional<CorrectedFix> corrected = calibration_->correct(sample.p_raw);
    if (!corrected) {
      return count(kSensor, offMeshOutcome(sample.p_raw, t_measured));
    }
    fix.z_world = corrected->p_world;
    fix.covariance = corrected->covariance;
    fix.systematic_std_m = corrected->systematic_std_m;
  } else {
    fix.z_world = sample.p_raw;
    fix.covariance =
        Eigen::Matrix2d::Identity() * settings_.uncalibrated_std_m * settings_.uncalibrated_std_m;
  }
  // The fix before this one that the filter is given (after the rate's decimation): its noise
  // is what this one's correlates with.
  const double since_last_fix_s =
      last_used_fix_t_ ? sample.t_s - *last_used_fix_t_ : std::numeric_limits<double>::infinity();
  last_used_fix_t_ = sample.t_s;
  fix.covariance *= correlatedNoiseFactor(since_last_fix_s);
  Measurement m = positionFixMeasurement(fix, filter_.gateNis());
  m.sensor = static_cast<std::uint8_t>(kSensor);
  if (settings_.delay_compensation) {
    m.delay_dependent = true;
    m.delay_jitter_variance =
        settings_.tracker_delay_jitter_std_s * settings_.tracker_delay_jitter_std_s;
  }
  return submit(m);
}

AbsoluteOutcome Estimator::addLandmark(const LandmarkObservation& sighting) {
  constexpr AbsoluteSensor kSensor = AbsoluteSensor::kLandmarks;
  const LandmarkSettings& landmarks = settings_.landmarks;
  if (!landmarks.use) {
    return count(kSensor, AbsoluteOutcome::kIgnored);
  }
  if (!std::isfinite(sighting.t_s) || !std::isfinite(sighting.range_m) ||
      !std::isfinite(sighting.bearing_rad)) {
    return count(kSensor, AbsoluteOutcome::kRejectedNonFinite);
  }
  if (!(sighting.range_m > 0.0)) {
    return count(kSensor, AbsoluteOutcome::kRejectedRange);
  }
  confirmHeld(sighting.t_s);
  // No lead test: a sighting stamped past the odometry (a gap in the twist log) waits in the
  // queue for the odometry to get there.
  const std::optional<Eigen::Vector2d> p_landmark = landmarks.map.find(sighting.id);
  if (!p_landmark) {
    return count(kSensor, AbsoluteOutcome::kUnknownLandmark);
  }
  if (!last_queued_t_) {
    return count(kSensor, AbsoluteOutcome::kTooOld);  // nothing to update yet
  }
  const RangeBearingSensor& sensor = landmarks.sensor;
  Measurement m;
  m.t_s = sighting.t_s - sensor.delay_s;
  m.kind = MeasurementKind::kRangeBearing;
  m.sensor = static_cast<std::uint8_t>(kSensor);
  m.z = Eigen::Vector2d(sighting.range_m, wrapAngle(sighting.bearing_rad));
  const double range_growth = sensor.range_std_per_m * sighting.range_m;
  m.R = Eigen::Vector2d(sensor.range_std_m * sensor.range_std_m + range_growth * range_growth,
                        sensor.bearing_std_rad * sensor.bearing_std_rad)
            .asDiagonal();
  m.T_platform_sensor = sensor.T_platform_sensor;
  m.p_target_world = *p_landmark;
  m.gate_nis = landmark_gate_nis_;
  m.huber_nis = 2.0 * sensor.huber_k * sensor.huber_k;
  if (!initialised_) {
    return count(kSensor, holdForInitialisation(m));
  }
  return submit(m);
}

std::size_t Estimator::addStereoFrame(const StereoReading* readings, std::size_t count) {
  constexpr AbsoluteSensor kSensor = AbsoluteSensor::kStereo;
  const StereoSettings& stereo = settings_.stereo;
  if (!stereo.use) {
    for (std::size_t i = 0; i < count; ++i) {
      this->count(kSensor, AbsoluteOutcome::kIgnored);
    }
    return 0;
  }
  if (count > 0) {
    confirmHeld(readings[0].t_s);
  }
  if (!last_queued_t_) {
    for (std::size_t i = 0; i < count; ++i) {
      this->count(kSensor, AbsoluteOutcome::kTooOld);  // nothing to update yet
    }
    return 0;
  }
  const bool identified = std::any_of(readings, readings + count,
                                      [](const StereoReading& r) { return r.landmark_id >= 0; });
  if (initialised_ && !identified) {
    // Unidentified readings cannot check a given start: they are identified from it.
    stereo_initialisation_done_ = true;
  }
  if (stereo.initialise_from_landmarks && !stereo_initialisation_done_) {
    const StereoStart start = initialiseFromStereo(readings, count);
    stereo_initialisation_done_ = start != StereoStart::kNotYet;
    if (start == StereoStart::kRestarted || !initialised_) {
      // The frame that gave P0 is not applied again; one that gave nothing waits for the next.
      for (std::size_t i = 0; i < count; ++i) {
        this->count(kSensor, AbsoluteOutcome::kInitialisation);
      }
      return 0;
    }
  }
  if (augmented_) {
    return augmentedStereoFrame(readings, count);
  }
  std::size_t used = 0;
  std::array<std::int64_t, 64> seen{};  // the landmarks this frame has read, once each
  std::size_t seen_count = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::variant<StereoMeasurement, AbsoluteOutcome> made = stereoMeasurement(readings[i]);
    if (const auto* outcome = std::get_if<AbsoluteOutcome>(&made)) {
      this->count(kSensor, *outcome);
      continue;
    }
    const Measurement& m = std::get<StereoMeasurement>(made).measurement;
    const std::int64_t id = std::get<StereoMeasurement>(made).landmark_id;
    if (std::find(seen.begin(), seen.begin() + seen_count, id) != seen.begin() + seen_count) {
      this->count(kSensor, AbsoluteOutcome::kAmbiguous);  // one landmark read twice
      continue;
    }
    if (seen_count < seen.size()) {
      seen[seen_count++] = id;
    }
    const AbsoluteOutcome outcome = submit(m);
    used += outcome == AbsoluteOutcome::kApplied || outcome == AbsoluteOutcome::kDownweighted ||
                    outcome == AbsoluteOutcome::kPending
                ? 1
                : 0;
  }
  return used;
}

std::variant<Estimator::StereoMeasurement, AbsoluteOutcome> Estimator::stereoMeasurement(
    const StereoReading& reading) const {
  const StereoSettings& stereo = settings_.stereo;
  const std::variant<TriangulatedPoint, AbsoluteOutcome> triangulated =
      triangulateReading(stereo.camera, reading);
  if (const auto* outcome = std::get_if<AbsoluteOutcome>(&triangulated)) {
    return *outcome;
  }
  const TriangulatedPoint* point = &std::get<TriangulatedPoint>(triangulated);
  const double t_exposure = reading.t_s - stereo.camera.delay_s;
  std::int64_t id = reading.landmark_id;
  if (id < 0) {
    const std::optional<PoseEstimate> at = filter_.estimateAt(std::min(t_exposure, time()));
    if (!at) {
      return AbsoluteOutcome::kTooOld;
    }
    const std::variant<std::int64_t, AbsoluteOutcome> associated = associateStereo(*point, *at);
    if (const auto* outcome = std::get_if<AbsoluteOutcome>(&associated)) {
      return *outcome;
    }
    id = std::get<std::int64_t>(associated);
  }
  const std::optional<Eigen::Vector2d> p_landmark = stereo.map.find(id);
  if (!p_landmark) {
    return AbsoluteOutcome::kUnknownLandmark;
  }
  Measurement m;
  m.t_s = t_exposure;
  m.kind = MeasurementKind::kPointInSensor;
  m.sensor = static_cast<std::uint8_t>(AbsoluteSensor::kStereo);
  m.z = point->p_camera;
  // The map's error is isotropic, so it is the same in the camera frame.
  m.R = point->C_camera + Eigen::Matrix2d::Identity() * stereo.map_std_m * stereo.map_std_m;
  m.T_platform_sensor = stereo.camera.T_platform_camera;
  m.p_target_world = *p_landmark;
  m.gate_nis = stereo_gate_nis_;
  m.huber_nis = 2.0 * stereo.camera.huber_k * stereo.camera.huber_k;
  return StereoMeasurement{m, id};
}

std::variant<std::int64_t, AbsoluteOutcome> Estimator::associateStereo(
    const TriangulatedPoint& point, const PoseEstimate& at) const {
  const StereoSettings& stereo = settings_.stereo;
  const Eigen::Matrix2d R =
      point.C_camera + Eigen::Matrix2d::Identity() * stereo.map_std_m * stereo.map_std_m;
  NearestTwo nearest;
  for (const Landmark& landmark : stereo.map.landmarks()) {
    Eigen::Matrix<double, 2, 3> H;
    const Eigen::Vector2d h = predictPointInSensor(
        at.T_world_platform, stereo.camera.T_platform_camera, landmark.p_world, &H);
    nearest.offer(point.p_camera - h, H * at.covariance * H.transpose() + R, landmark.id);
  }
  if (!(nearest.best <= stereo_association_nis_)) {
    return AbsoluteOutcome::kUnknownLandmark;  // near no mapped landmark
  }
  if (nearest.second <= stereo_association_nis_) {
    return AbsoluteOutcome::kAmbiguous;
  }
  return nearest.best_id;
}

Estimator::StereoStart Estimator::initialiseFromStereo(const StereoReading* readings,
                                                       std::size_t count) {
  const StereoSettings& stereo = settings_.stereo;
  StereoPoseOptions options;
  options.map_std_m = stereo.map_std_m;
  const StereoPose solved =
      poseFromStereoFrame(stereo.camera, stereo.map, readings, count, options);
  if (!solved.ok() || solved.landmarks_used < stereo.init_min_landmarks) {
    return StereoStart::kNotYet;  // wait for a frame that sees enough of the map
  }
  const double t_exposure = readings[0].t_s - stereo.camera.delay_s;
  const std::optional<PoseEstimate> then = filter_.estimateAt(std::min(t_exposure, time()));
  if (!then) {
    return StereoStart::kNotYet;
  }
  if (initialised_) {
    // A given start that the landmarks agree with is kept (3 dof, 99.9 %).
    Eigen::Vector3d nu = solved.T_world_platform.vector() - then->T_world_platform.vector();
    nu.z() = wrapAngle(nu.z());
    const SmallLdlt<3> S(then->covariance + solved.covariance);
    if (S.positive() &&
        nu.dot(S.solve(Eigen::Matrix<double, 3, 1>(nu))) <= chiSquareQuantile(3, 0.999)) {
      return StereoStart::kKept;
    }
  }
  // The landmarks' pose at the exposure, carried to the newest step by the dead reckoning since.
  const PoseEstimate now = filter_.recent(0);
  const Pose2 motion = then->T_world_platform.between(now.T_world_platform);
  const Pose2 T_now = solved.T_world_platform * motion;
  const Eigen::Vector2d lever = solved.T_world_platform.rotation() * motion.translation();
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J(0, 2) = -lever.y();
  J(1, 2) = lever.x();
  Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
  G.topLeftCorner<2, 2>() = T_now.rotation().matrix();
  const Eigen::Matrix3d relative =
      filter_.relativeCovariance(then->t_s).value_or(Eigen::Matrix3d::Zero());
  Eigen::Matrix3d P = J * solved.covariance * J.transpose() + G * relative * G.transpose();
  P = 0.5 * (P + P.transpose()).eval();
  filter_.rebase(T_now * now.T_world_platform.inverse(), P);
  initialised_ = true;
  measurement_count_ = 0;  // none queued in the old frame applies to the new one
  if (augmented_) {
    augmented_->initialise(time(), T_now, P);
    recordAugmentedOutput();
  }
  return StereoStart::kRestarted;
}

std::size_t Estimator::augmentedStereoFrame(const StereoReading* readings, std::size_t count) {
  constexpr AbsoluteSensor kSensor = AbsoluteSensor::kStereo;
  const StereoSettings& stereo = settings_.stereo;
  AugmentedFilter& filter = *augmented_;
  // The frame's time is its exposure; the increments after it stay pending (fixed lag).
  filter.flushTo(readings[0].t_s - stereo.camera.delay_s);
  const auto frame = static_cast<std::uint64_t>(++stereo_frames_);
  filter.setFrameIndex(frame);
  std::size_t used = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const StereoReading& reading = readings[i];
    const std::variant<TriangulatedPoint, AbsoluteOutcome> triangulated =
        triangulateReading(stereo.camera, reading);
    if (const auto* outcome = std::get_if<AbsoluteOutcome>(&triangulated)) {
      this->count(kSensor, *outcome);
      continue;
    }
    const TriangulatedPoint* point = &std::get<TriangulatedPoint>(triangulated);
    const PlatformPoint p = toPlatform(stereo.camera, *point);
    std::int64_t id = reading.landmark_id;
    if (id < 0) {
      std::variant<std::int64_t, AbsoluteOutcome> tracked = associateTracked(p);
      if (std::holds_alternative<std::int64_t>(tracked) && std::get<std::int64_t>(tracked) < 0 &&
          !stereo.map.empty()) {
        // Not a tracked landmark: perhaps one of the map's, seen from the filter's pose then.
        const PoseEstimate at{filter.stateTime(), filter.flushedPose(),
                              filter.covariance().topLeftCorner<3, 3>()};
        tracked = associateStereo(*point, at);
        if (const auto* outcome = std::get_if<AbsoluteOutcome>(&tracked);
            outcome != nullptr && *outcome == AbsoluteOutcome::kUnknownLandmark) {
          tracked = std::int64_t{-1};  // near none of the map's: a new, unmapped landmark
        }
      }
      if (const auto* outcome = std::get_if<AbsoluteOutcome>(&tracked)) {
        this->count(kSensor, *outcome);
        continue;
      }
      id = std::get<std::int64_t>(tracked);
    }
    if (id > std::numeric_limits<int>::max()) {
      this->count(kSensor, AbsoluteOutcome::kUnknownLandmark);
      continue;
    }
    const int landmark = id >= 0 ? static_cast<int>(id) : next_unmapped_id_;
    if (const std::optional<std::size_t> slot = filter.findLandmark(landmark)) {
      if (filter.landmark(*slot).last_seen_frame == frame) {
        this->count(kSensor, AbsoluteOutcome::kAmbiguous);  // one landmark read twice
        continue;
      }
      const AbsoluteOutcome outcome =
          outcomeOf(filter.updateLandmark(*slot, p.p_platform, p.C_platform));
      this->count(kSensor, outcome);
      used += outcome == AbsoluteOutcome::kApplied || outcome == AbsoluteOutcome::kDownweighted;
    } else if (const std::optional<Eigen::Vector2d> p_world =
                   stereo.augmented_map_entry && id >= 0 ? stereo.map.find(id) : std::nullopt) {
      // A mapped landmark enters from the map, and its reading corrects the pose against it.
      const Eigen::Matrix2d C_map =
          Eigen::Matrix2d::Identity() * stereo.map_std_m * stereo.map_std_m;
      const std::optional<std::size_t> entered =
          filter.addMappedLandmark(landmark, *p_world, C_map);
      if (!entered) {
        this->count(kSensor, AbsoluteOutcome::kStepFull);
        continue;
      }
      ++counters_.of(kSensor).entered;
      const AugmentedUpdate update = filter.updateLandmark(*entered, p.p_platform, p.C_platform);
      if (update.outcome == MeasurementOutcome::kGated ||
          update.outcome == MeasurementOutcome::kDegenerate) {
        filter.removeLandmark(*entered);  // a reading the map disagrees with is not tracked
      }
      this->count(kSensor, outcomeOf(update));
      used += update.outcome == MeasurementOutcome::kApplied ||
              update.outcome == MeasurementOutcome::kDownweighted;
    } else if (filter.addLandmark(landmark, p.p_platform, p.C_platform)) {
      ++counters_.of(kSensor).entered;
      next_unmapped_id_ += id < 0 ? 1 : 0;
    } else {
      this->count(kSensor, AbsoluteOutcome::kStepFull);  // the state holds no more landmarks
    }
  }
  filter.removeStale(frame, static_cast<std::uint64_t>(stereo.max_missed_frames));
  recordAugmentedOutput();
  return used;
}

std::variant<std::int64_t, AbsoluteOutcome> Estimator::associateTracked(
    const PlatformPoint& point) const {
  const AugmentedFilter& filter = *augmented_;
  NearestTwo nearest;
  for (std::size_t slot = 0; slot < filter.landmarkCount(); ++slot) {
    const AugmentedLandmark l = filter.landmark(slot);
    nearest.offer(point.p_platform - l.p_platform, l.C_platform + point.C_platform, l.id);
  }
  if (nearest.second <= stereo_association_nis_) {
    return AbsoluteOutcome::kAmbiguous;
  }
  // -1: near none of them, a new landmark.
  return nearest.best <= stereo_association_nis_ ? nearest.best_id : std::int64_t{-1};
}

AbsoluteOutcome Estimator::submit(const Measurement& m) {
  const auto sensor = static_cast<AbsoluteSensor>(m.sensor);
  if (m.t_s > time()) {
    if (measurement_count_ == kMeasurementQueue) {
      return count(sensor, AbsoluteOutcome::kQueueFull);
    }
    measurement_queue_[measurement_count_++] = m;
    return AbsoluteOutcome::kPending;
  }
  return count(sensor, apply(m));
}

AbsoluteOutcome Estimator::holdForInitialisation(const Measurement& m) {
  if (reinitialising_ && m.t_s < reinitialisation_t_ - filter_.halfStep()) {
    return AbsoluteOutcome::kTooOld;  // measured before the fault ended: nothing carries it to now
  }
  // The provisional frame's pose at the sighting: the filter dead-reckons from wherever it
  // started until the pose is known.
  std::optional<PoseEstimate> then = filter_.estimateAt(m.t_s);
  if (!then) {
    return m.t_s > time() ? AbsoluteOutcome::kFuture : AbsoluteOutcome::kTooOld;
  }
  if (reinitialising_ && m.kind == MeasurementKind::kPositionFix) {
    anchorToFix(m, *then);
    then = filter_.estimateAt(m.t_s);
  }
  if (!holdSighting(m, *then) || !enoughSightings()) {
    return AbsoluteOutcome::kInitialisation;
  }
  const std::optional<InitialPose> pose = poseFromHeld();
  if (!pose) {
    return AbsoluteOutcome::kInitialisation;  // inconsistent or too uncertain: wait for more
  }
  const PoseEstimate now = filter_.recent(0);
  filter_.rebase(pose->T_world_platform * now.T_world_platform.inverse(), pose->covariance,
                 /*restart_step_count=*/!reinitialising_);
  initial_count_ = 0;
  if (reinitialising_) {
    reinitialising_ = false;
    anchor_.reset();
    measurable_from_t_ = time() - filter_.halfStep();
    ++counters_.recovery.reinitialisations_completed;
  } else {
    initialised_ = true;
    measurement_count_ = 0;  // none queued before the pose was known applies to this frame
  }
  return AbsoluteOutcome::kInitialisation;
}

namespace {

/// Where a held measurement's target is in the world: the landmark, or the fix itself.
const Eigen::Vector2d& worldPoint(const Measurement& m) {
  return m.kind == MeasurementKind::kPositionFix ? m.z : m.p_target_world;
}

}  // namespace

bool Estimator::holdSighting(const Measurement& m, const PoseEstimate& then) {
  const double window =
      reinitialising_ ? settings_.recovery.window_s : settings_.landmarks.init_window_s;
  // Keep only the sightings within the window before this one (the oldest drop out first).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < initial_count_; ++i) {
    if (m.t_s - initial_sightings_[i].measurement.t_s <= window) {
      initial_sightings_[kept++] = initial_sightings_[i];
    }
  }
  initial_count_ = kept;
  const bool fix = m.kind == MeasurementKind::kPositionFix;
  if (fix && initial_count_ > 0 &&
      m.t_s - initial_sightings_[initial_count_ - 1].measurement.t_s <
          window / static_cast<double>(kInitialSightings)) {
    return false;  // fixes come fast: spread the ones held over the window, for the heading
  }
  if (initial_count_ == kInitialSightings) {
    std::copy(initial_sightings_.begin() + 1, initial_sightings_.end(), initial_sightings_.begin());
    --initial_count_;
  }
  Measurement held = m;
  if (fix) {
    // The table's residual there, taken as white noise over the short window (poseFromHeld adds
    // it once more as the error the fixes share).
    held.R += Eigen::Matrix2d::Identity() * m.systematic_std_m * m.systematic_std_m;
  }
  // Stored with T_now_then relative to the provisional frame's origin; re-based in poseFromHeld.
  initial_sightings_[initial_count_++] = InitialSighting{held, then.T_world_platform};
  return true;
}

bool Estimator::enoughSightings() const {
  int distinct = 0;
  for (std::size_t i = 0; i < initial_count_; ++i) {
    bool seen_before = false;
    for (std::size_t j = 0; j < i; ++j) {
      seen_before = seen_before || worldPoint(initial_sightings_[j].measurement) ==
                                       worldPoint(initial_sightings_[i].measurement);
    }
    distinct += seen_before ? 0 : 1;
  }
  return distinct >= settings_.landmarks.init_min_landmarks;
}

std::optional<InitialPose> Estimator::poseFromHeld() const {
  const PoseEstimate now = filter_.recent(0);
  std::array<InitialSighting, kInitialSightings> relative{};
  for (std::size_t i = 0; i < initial_count_; ++i) {
    relative[i] = initial_sightings_[i];
    relative[i].T_now_then = now.T_world_platform.between(initial_sightings_[i].T_now_then);
    relative[i].relative_covariance =
        filter_.relativeCovariance(relative[i].measurement.t_s).value_or(Eigen::Matrix3d::Zero());
  }
  std::optional<InitialPose> pose = poseFromSightings(relative.data(), initial_count_);
  const double max_position_std = reinitialising_ ? settings_.recovery.max_position_std_m
                                                  : settings_.landmarks.init_max_position_std_m;
  const double max_heading_std = reinitialising_ ? settings_.recovery.max_heading_std_rad
                                                 : settings_.landmarks.init_max_heading_std_rad;
  const auto square = [](double v) { return v * v; };
  if (!pose || pose->covariance(0, 0) > square(max_position_std) ||
      pose->covariance(1, 1) > square(max_position_std) ||
      pose->covariance(2, 2) > square(max_heading_std)) {
    return std::nullopt;
  }
  const Measurement& newest = initial_sightings_[initial_count_ - 1].measurement;
  if (newest.kind == MeasurementKind::kPositionFix) {
    pose->covariance.topLeftCorner<2, 2>() +=
        Eigen::Matrix2d::Identity() * newest.systematic_std_m * newest.systematic_std_m;
  }
  return pose;
}

namespace {

/// Second moments of (R(d) - I) o for a heading error d ~ N(0, var): what a vector o carried at
/// a heading that uncertain is off by. Linearised, it would be o_perp o_perp^T var, a line, which
/// a heading off by a radian or more leaves far behind; with the heading uniform on the circle
/// it is |o|^2 / 2 I + o o^T. `cross` gets E[(R(d) - I) o d].
Eigen::Matrix2d carriedVectorMoments(const Eigen::Vector2d& o, double var, Eigen::Vector2d& cross) {
  const double e1 = std::exp(-0.5 * var);
  const double e4 = std::exp(-2.0 * var);
  const double along = 0.5 * (1.0 + e4) - 2.0 * e1 + 1.0;  // E[(cos d - 1)^2]
  const double across = 0.5 * (1.0 - e4);                  // E[sin^2 d]
  const Eigen::Vector2d o_perp(-o.y(), o.x());
  cross = o_perp * var * e1;  // E[sin(d) d] = var e^(-var / 2)
  return along * o * o.transpose() + across * o_perp * o_perp.transpose();
}

}  // namespace

void Estimator::anchorToFix(const Measurement& m, const PoseEstimate& then) {
  // The fix says where the sensor was then; the dead reckoning since carries the platform from
  // there to now: p_now = z + R(psi_then) (d - l), d the motion since in the frame then. Only
  // the heading of that vector is still the dead reckoning's.
  const PoseEstimate now = filter_.recent(0);
  const Pose2 motion = then.T_world_platform.between(now.T_world_platform);
  const Eigen::Vector2d p_now =
      m.z +
      then.T_world_platform.rotation() * (motion.translation() - m.T_platform_sensor.translation());
  const Pose2 shift(p_now - now.T_world_platform.translation(), Rotation2());
  anchor_ = FixAnchor{m.t_s, m.z,
                      m.R + Eigen::Matrix2d::Identity() * m.systematic_std_m * m.systematic_std_m};
  filter_.rebase(shift, anchoredCovariance(now.covariance(2, 2), p_now),
                 /*restart_step_count=*/false);
  // The held sightings' poses are in the filter's frame: they move with it.
  for (std::size_t i = 0; i < initial_count_; ++i) {
    initial_sightings_[i].T_now_then = shift * initial_sightings_[i].T_now_then;
  }
}

Eigen::Matrix3d Estimator::anchoredCovariance(double heading_variance,
                                              const Eigen::Vector2d& p_now) const {
  const FixAnchor& a = *anchor_;
  const PoseEstimate now = filter_.recent(0);
  Eigen::Matrix3d to_world = Eigen::Matrix3d::Identity();
  to_world.topLeftCorner<2, 2>() = now.T_world_platform.rotation().matrix();
  const Eigen::Matrix3d relative =
      to_world * filter_.relativeCovariance(a.t_s).value_or(Eigen::Matrix3d::Zero()) *
      to_world.transpose();
  Eigen::Vector2d cross;
  const Eigen::Matrix2d carried = carriedVectorMoments(p_now - a.z, heading_variance, cross);
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  P.topLeftCorner<2, 2>() = a.R + carried + relative.topLeftCorner<2, 2>();
  P.col(2).head<2>() = cross;
  P.row(2).head<2>() = cross.transpose();
  P(2, 2) = heading_variance;
  return P;
}

AbsoluteOutcome Estimator::offMeshOutcome(const Eigen::Vector2d& p_raw, double t_measured) const {
  // Without compensation a fix is taken at the newest state, as applyFix would take it.
  const double t = settings_.delay_compensation ? t_measured : time();
  if (t > time() + filter_.halfStep()) {
    // Measured after the newest state: nothing to test it against. It cannot be corrected.
    return AbsoluteOutcome::kOutsideCalibration;
  }
  const std::optional<PoseEstimate> at = filter_.estimateAt(t);
  if (!at) {
    return AbsoluteOutcome::kTooOld;  // before the history, as a fix on the mesh is counted
  }
  Eigen::Matrix<double, 2, 3> H;
  const Eigen::Vector2d nu =
      p_raw - predictFix(at->T_world_platform, settings_.tracker_lever_arm, &H);
  const double bound = calibration_->rawErrorBound();
  const Eigen::Matrix2d S =
      H * at->covariance * H.transpose() + Eigen::Matrix2d::Identity() * bound * bound;
  const SmallLdlt<2> ldlt(S);
  const bool outlier =
      ldlt.positive() && nu.dot(ldlt.solve(Eigen::Matrix<double, 2, 1>(nu))) > filter_.gateNis();
  return outlier ? AbsoluteOutcome::kGated : AbsoluteOutcome::kOutsideCalibration;
}

AbsoluteOutcome Estimator::apply(const Measurement& m) {
  if (reinitialising_ && m.sensor != static_cast<std::uint8_t>(AbsoluteSensor::kStereo)) {
    return holdForInitialisation(m);
  }
  if (m.t_s < measurable_from_t_) {
    // Measured before a re-initialisation's new start: the steps there hold its covariance,
    // not one the dead reckoning since would grow into it, and an update there (carried to now
    // through their transition) could leave the covariance indefinite.
    return AbsoluteOutcome::kTooOld;
  }
  const MeasurementResult result = filter_.applyMeasurement(m);
  watchForDivergence(m, result);
  return outcomeOf(result.outcome);
}

void Estimator::applyPendingMeasurements() {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < measurement_count_; ++i) {
    const Measurement& m = measurement_queue_[i];
    if (m.t_s <= filter_.time() + filter_.halfStep()) {
      count(static_cast<AbsoluteSensor>(m.sensor), apply(m));
    } else {
      measurement_queue_[kept++] = m;
    }
  }
  measurement_count_ = kept;
}

EstimatorCounters Estimator::counters() const {
  EstimatorCounters out = counters_;
  for (MeasurementCounters& c : out.absolute) {
    c.pending = 0;
  }
  for (std::size_t i = 0; i < measurement_count_; ++i) {
    ++out.absolute[measurement_queue_[i].sensor].pending;
  }
  if (held_fix_) {
    ++out.of(AbsoluteSensor::kTracker).pending;
  }
  out.tracker_delay_estimated = delayEstimated();
  out.tracker_delay_s = trackerDelay();
  out.tracker_delay_std_s = trackerDelayStd();
  return out;
}

}  // namespace omniloc
