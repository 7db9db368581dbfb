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
                                                           std::get<OdometryModel>(source))
                  : std::variant<WheelSource, TwistSource>(
                        std::in_place_type<TwistSource>,
                        TwistSource{std::get<TwistParameters>(source), {}})),
      settings_(settings),
      calibration_(std::move(calibration)),
      filter_(absoluteConfig(settings, calibration_), 0.0, initialState(initial).T_world_platform,
              initialState(initial).covariance),
      landmark_gate_nis_(chiSquareQuantile(2, settings.landmarks.sensor.gate_probability)),
      initialised_(initial.has_value()),
      drift_radps_(settings.gyro.drift_radps),
      yaw_rate_(settings.gyro) {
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
  counters_.drift_radps = drift_radps_;
  counters_.drift_std_radps = drift_std;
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
          screenOdometrySample(sample, wheels->model.platform().moduleCount(), last_queued_t_, c)) {
    return *rejected;
  }
  if (acceptIncrementSample(c, sample.t_s, sample.t_s)) {
    wheels->reference = sample;
    return SampleOutcome::kInitialised;
  }
  PendingInterval interval;
  interval.t0_s = wheels->reference.t_s;
  interval.t1_s = sample.t_s;
  interval.step =
      wheels->model.increment(wheels->reference, sample, wheels->directions, wheels->distances);
  interval.wheels_fighting = wheelsFighting(*wheels, interval.step);
  interval.misalignment_rad = wheels->admissibility.misalignmentRad(wheels->directions.latest());
  wheels->reference = sample;
  enqueue(interval);
  return SampleOutcome::kPropagated;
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
  // The log's stamp, moved to the motion it describes.
  const double t_motion = sample.t_s + twist->parameters.latency_s;
  if (last_queued_t_ && !(t_motion > *last_queued_t_)) {
    ++c.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  TwistSample held = sample;
  held.t_s = t_motion;
  if (acceptIncrementSample(c, t_motion, sample.t_s)) {
    twist->reference = held;
    return SampleOutcome::kInitialised;
  }
  PendingInterval interval;
  interval.t0_s = twist->reference.t_s;
  interval.t1_s = t_motion;
  interval.step = twistIncrement(twist->parameters, twist->reference, t_motion - interval.t0_s);
  addLatencyUncertainty(twist->parameters, twist->reference, held, interval.step);
  twist->reference = held;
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
  if ((!gyro_.empty() && !(sample.t_s > gyro_.latestTime())) ||
      (std::isfinite(newest_t_) && sample.t_s > newest_t_ + settings_.max_lead_s)) {
    ++c.rejected_time;
    return SampleOutcome::kRejectedTime;
  }
  ++c.accepted;
  const bool first = gyro_.empty();
  gyro_.add(sample);
  noteTime(sample.t_s);
  processPending();
  return first ? SampleOutcome::kInitialised : SampleOutcome::kPropagated;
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
  const double duration = standstill_end_t_ - gyro_.firstTime();
  const std::optional<double> theta = gyro_.angleAt(standstill_end_t_);
  if (theta && duration >= settings_.min_standstill_s) {
    drift_radps_ = *theta / duration;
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
                                settings_.max_wheel_misalignment_rad;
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
    // The angle at the interval's start is the last one's end, unless that went without gyro.
    const std::optional<double> theta0 = last_gyro_angle_ && last_gyro_angle_->t_s == interval.t0_s
                                             ? std::optional<double>(last_gyro_angle_->theta_rad)
                                             : gyro_.angleAt(interval.t0_s);
    const std::optional<double> theta1 = gyro_.angleAt(interval.t1_s);
    last_gyro_angle_.reset();
    if (theta1) {
      last_gyro_angle_ = GyroAngle{interval.t1_s, *theta1};
    }
    if (theta0 && theta1) {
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
    } else {
      ++counters_.odometry_without_gyro;
    }
  }
  filter_.predict(interval.t1_s, step);
  if (augmented_ && initialised_) {
    augmented_->predict(interval.t1_s, step);
    recordAugmentedOutput();
  }
  applyPendingMeasurements();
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
  if (sample.t_s > newest_t_ + settings_.max_lead_s) {
    return count(kSensor, AbsoluteOutcome::kFuture);
  }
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
  Measurement m = positionFixMeasurement(fix, filter_.gateNis());
  m.sensor = static_cast<std::uint8_t>(kSensor);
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
  // The provisional frame's pose at the sighting: the filter dead-reckons from wherever it
  // started until the pose is known.
  const std::optional<PoseEstimate> then = filter_.estimateAt(m.t_s);
  if (!then) {
    return m.t_s > time() ? AbsoluteOutcome::kFuture : AbsoluteOutcome::kTooOld;
  }
  // Keep only the sightings within the window before this one (the oldest drop out first).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < initial_count_; ++i) {
    if (m.t_s - initial_sightings_[i].measurement.t_s <= settings_.landmarks.init_window_s) {
      initial_sightings_[kept++] = initial_sightings_[i];
    }
  }
  initial_count_ = kept;
  if (initial_count_ == kInitialSightings) {
    std::copy(initial_sightings_.begin() + 1, initial_sightings_.end(), initial_sightings_.begin());
    --initial_count_;
  }
  // Stored with T_now_then relative to the provisional frame's origin; re-based below.
  initial_sightings_[initial_count_++] = InitialSighting{m, then->T_world_platform};
  int distinct = 0;
  for (std::size_t i = 0; i < initial_count_; ++i) {
    bool seen_before = false;
    for (std::size_t j = 0; j < i; ++j) {
      seen_before = seen_before || initial_sightings_[j].measurement.p_target_world ==
                                       initial_sightings_[i].measurement.p_target_world;
    }
    distinct += seen_before ? 0 : 1;
  }
  if (distinct < settings_.landmarks.init_min_landmarks) {
    return AbsoluteOutcome::kInitialisation;
  }
  const PoseEstimate now = filter_.recent(0);
  std::array<InitialSighting, kInitialSightings> relative{};
  for (std::size_t i = 0; i < initial_count_; ++i) {
    relative[i] = initial_sightings_[i];
    relative[i].T_now_then = now.T_world_platform.between(initial_sightings_[i].T_now_then);
    relative[i].relative_covariance =
        filter_.relativeCovariance(relative[i].measurement.t_s).value_or(Eigen::Matrix3d::Zero());
  }
  const std::optional<InitialPose> pose = poseFromSightings(relative.data(), initial_count_);
  const LandmarkSettings& settings = settings_.landmarks;
  const auto square = [](double v) { return v * v; };
  if (!pose || pose->covariance(0, 0) > square(settings.init_max_position_std_m) ||
      pose->covariance(1, 1) > square(settings.init_max_position_std_m) ||
      pose->covariance(2, 2) > square(settings.init_max_heading_std_rad)) {
    return AbsoluteOutcome::kInitialisation;  // inconsistent or too uncertain: wait for more
  }
  filter_.rebase(pose->T_world_platform * now.T_world_platform.inverse(), pose->covariance);
  initialised_ = true;
  initial_count_ = 0;
  measurement_count_ = 0;  // none queued before the pose was known applies to this frame
  return AbsoluteOutcome::kInitialisation;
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
  return outcomeOf(filter_.applyMeasurement(m).outcome);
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
  return out;
}

}  // namespace omniloc
