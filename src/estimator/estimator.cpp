#include "omniloc/estimator/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniloc/filters/dead_reckoning_filter.hpp"
#include "omniloc/filters/small_ldlt.hpp"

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

/// Below this every wheel rolled less than a micrometre: the platform is standing.
constexpr double kStandstillDistance = 1e-6;

bool standing(const OdometryIncrement& step) {
  return step.increment.vector().cwiseAbs().maxCoeff() < kStandstillDistance;
}

}  // namespace

Estimator::Estimator(const OdometryModel& model, const FusionSettings& settings,
                     std::optional<TrackerCalibration> calibration,
                     const Pose2& T_world_platform_initial,
                     const Eigen::Matrix3d& initial_covariance)
    : model_(model),
      settings_(settings),
      calibration_(std::move(calibration)),
      admissibility_(model.platform()),
      filter_(absoluteConfig(settings, calibration_), 0.0, T_world_platform_initial,
              initial_covariance),
      drift_radps_(settings.gyro.drift_radps),
      yaw_rate_(settings.gyro) {
  const double drift_std = settings.gyro.drift_std_radps;
  if (!(std::isfinite(drift_std) && drift_std >= 0.0)) {
    throw std::invalid_argument("estimator: gyro drift std must be finite and >= 0");
  }
  // The configured drift's error, until (and unless) a standstill measures the drift.
  filter_.setDriftErrorVariance(drift_std * drift_std);
  counters_.drift_radps = drift_radps_;
  counters_.drift_std_radps = drift_std;
}

void Estimator::noteTime(double t_s) {
  newest_t_ = std::max(newest_t_, t_s);
}

SampleOutcome Estimator::addOdometry(const OdometrySample& sample) {
  SampleCounters& c = counters_.odometry;
  if (const auto rejected =
          screenOdometrySample(sample, model_.platform().moduleCount(), last_queued_t_, c)) {
    return *rejected;
  }
  ++c.accepted;
  last_queued_t_ = sample.t_s;
  noteTime(sample.t_s);
  if (!reference_) {
    reference_ = sample;
    filter_.setInitialTime(sample.t_s);
    standstill_end_t_ = sample.t_s;
    return SampleOutcome::kInitialised;
  }
  if (odometry_count_ == kOdometryQueue) {
    processInterval(odometry_queue_[odometry_head_]);  // full: the oldest cannot wait longer
    odometry_head_ = (odometry_head_ + 1) % kOdometryQueue;
    --odometry_count_;
  }
  odometry_queue_[(odometry_head_ + odometry_count_) % kOdometryQueue] = sample;
  ++odometry_count_;
  processPending();
  return SampleOutcome::kPropagated;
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
  while (odometry_count_ > 0) {
    const OdometrySample& next = odometry_queue_[odometry_head_];
    const bool gyro_covers = !gyro_.empty() && gyro_.latestTime() >= next.t_s;
    const bool waited_enough = *last_queued_t_ - next.t_s > settings_.gyro_max_wait_s;
    if (settings_.use_gyro && !gyro_covers && !waited_enough) {
      return;  // the gyro is expected shortly
    }
    processInterval(next);
    odometry_head_ = (odometry_head_ + 1) % kOdometryQueue;
    --odometry_count_;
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

bool Estimator::wheelsFighting(const OdometryIncrement& step) const {
  // Standing wheels cannot slip, however they are turned: the zero increment is exact.
  return !standing(step) && admissibility_.misalignmentRad(directions_.latest()) >
                                settings_.max_wheel_misalignment_rad;
}

void Estimator::processInterval(const OdometrySample& current) {
  const OdometrySample& previous = *reference_;
  OdometryIncrement step = model_.increment(previous, current, directions_, distances_);
  updateStandstill(step, current.t_s);
  if (settings_.use_gyro) {
    // The angle at the interval's start is the last one's end, unless that went without gyro.
    const std::optional<double> theta0 = last_gyro_angle_ && last_gyro_angle_->t_s == previous.t_s
                                             ? std::optional<double>(last_gyro_angle_->theta_rad)
                                             : gyro_.angleAt(previous.t_s);
    const std::optional<double> theta1 = gyro_.angleAt(current.t_s);
    last_gyro_angle_.reset();
    if (theta1) {
      last_gyro_angle_ = GyroAngle{current.t_s, *theta1};
    }
    if (theta0 && theta1) {
      const double dt = current.t_s - previous.t_s;
      const double z = correctedGyroIncrement(settings_.gyro, *theta1 - *theta0, drift_radps_, dt);
      // (3.16) sized by |rate| from earlier readings only: independent of this one's noise.
      const double R = gyroIncrementVariance(settings_.gyro, dt, yaw_rate_.value() * dt);
      if (wheelsFighting(step)) {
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
  filter_.predict(current.t_s, step);
  reference_ = current;
  applyPendingFixes();
}

TrackerOutcome Estimator::addTracker(const TrackerSample& sample) {
  TrackerCounters& c = counters_.tracker;
  if (!settings_.use_tracker) {
    ++c.ignored;
    return TrackerOutcome::kIgnored;
  }
  if (!std::isfinite(sample.t_s) || !sample.p_raw.allFinite()) {
    ++c.rejected_non_finite;
    return TrackerOutcome::kRejectedNonFinite;
  }
  if (sample.t_s > newest_t_ + settings_.max_lead_s) {
    ++c.future;
    return TrackerOutcome::kFuture;
  }
  if (!started()) {
    ++c.too_old;  // nothing to update yet
    return TrackerOutcome::kTooOld;
  }
  const double t_measured = settings_.delay_compensation ? sample.t_s - settings_.tracker_delay_s
                                                         : std::max(sample.t_s, time());
  // Decimation to tracker_min_interval_s on a schedule of due times, so a 33 Hz tracker asked
  // for 30 Hz delivers 30 fixes a second (not every other one).
  const double interval = settings_.tracker_min_interval_s;
  if (interval > 0.0) {
    if (next_fix_due_t_ && t_measured < *next_fix_due_t_ - 1e-9) {
      ++c.skipped_rate;
      return TrackerOutcome::kSkippedRate;
    }
    const bool behind = !next_fix_due_t_ || t_measured - *next_fix_due_t_ > interval;
    next_fix_due_t_ = behind ? t_measured + interval : *next_fix_due_t_ + interval;
  }
  AbsoluteFix fix;
  fix.t_s = t_measured;
  fix.lever_arm = settings_.tracker_lever_arm;
  if (calibration_) {
    const std::optional<CorrectedFix> corrected = calibration_->correct(sample.p_raw);
    if (!corrected) {
      const TrackerOutcome outcome = offMeshOutcome(sample.p_raw, t_measured);
      ++(outcome == TrackerOutcome::kGated    ? c.gated
         : outcome == TrackerOutcome::kTooOld ? c.too_old
                                              : c.outside_calibration);
      return outcome;
    }
    fix.z_world = corrected->p_world;
    fix.covariance = corrected->covariance;
    fix.systematic_std_m = corrected->systematic_std_m;
  } else {
    fix.z_world = sample.p_raw;
    fix.covariance =
        Eigen::Matrix2d::Identity() * settings_.uncalibrated_std_m * settings_.uncalibrated_std_m;
  }
  if (!settings_.delay_compensation) {
    fix.t_s = time();  // applied to the newest state, as the thesis did
  }
  if (fix.t_s > time()) {
    if (fix_count_ == kFixQueue) {
      ++c.future;
      return TrackerOutcome::kFuture;
    }
    fix_queue_[fix_count_++] = fix;
    return TrackerOutcome::kPending;
  }
  return applyFix(fix);
}

TrackerOutcome Estimator::offMeshOutcome(const Eigen::Vector2d& p_raw, double t_measured) const {
  // Without compensation a fix is taken at the newest state, as applyFix would take it.
  const double t = settings_.delay_compensation ? t_measured : time();
  if (t > time() + filter_.halfStep()) {
    // Measured after the newest state: nothing to test it against. It cannot be corrected.
    return TrackerOutcome::kOutsideCalibration;
  }
  const std::optional<PoseEstimate> at = filter_.estimateAt(t);
  if (!at) {
    return TrackerOutcome::kTooOld;  // before the history, as a fix on the mesh is counted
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
  return outlier ? TrackerOutcome::kGated : TrackerOutcome::kOutsideCalibration;
}

TrackerOutcome Estimator::applyFix(const AbsoluteFix& fix) {
  TrackerCounters& c = counters_.tracker;
  switch (filter_.applyFix(fix).outcome) {
    case FixOutcome::kApplied:
      ++c.applied;
      return TrackerOutcome::kApplied;
    case FixOutcome::kGated:
      ++c.gated;
      return TrackerOutcome::kGated;
    case FixOutcome::kTooOld:
    case FixOutcome::kStepFull:
      ++c.too_old;
      return TrackerOutcome::kTooOld;
    case FixOutcome::kFuture:
      ++c.future;
      return TrackerOutcome::kFuture;
    case FixOutcome::kDegenerate:
      ++c.degenerate;
      return TrackerOutcome::kDegenerate;
  }
  return TrackerOutcome::kDegenerate;
}

void Estimator::applyPendingFixes() {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < fix_count_; ++i) {
    if (fix_queue_[i].t_s <= filter_.time() + filter_.halfStep()) {
      applyFix(fix_queue_[i]);
    } else {
      fix_queue_[kept++] = fix_queue_[i];
    }
  }
  fix_count_ = kept;
}

EstimatorCounters Estimator::counters() const {
  EstimatorCounters out = counters_;
  out.tracker.pending = fix_count_;
  return out;
}

}  // namespace omniloc
