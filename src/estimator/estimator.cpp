#include "omniloc/estimator/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/filters/dead_reckoning_filter.hpp"
#include "omniloc/filters/small_ldlt.hpp"
#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {

AbsoluteFilterConfig absoluteConfig(const FusionSettings& settings,
                                    const std::optional<TrackerCalibration>& calibration) {
  AbsoluteFilterConfig config = settings.absolute;
  // Without absolute fixes the filter is the thesis's dead reckoning (3.8): no a_max term.
  config.acceleration_noise = config.acceleration_noise && settings.use_tracker;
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
  if (!initial && !settings.landmarks.use) {
    throw std::invalid_argument(
        "estimator: without an initial pose, landmarks must be in use to find it");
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
    case AbsoluteOutcome::kInitialisation:
      ++c.initialisation;
      break;
    case AbsoluteOutcome::kTooOld:
      ++c.too_old;
      break;
    case AbsoluteOutcome::kFuture:
      ++c.future;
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
  switch (filter_.applyMeasurement(m).outcome) {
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
