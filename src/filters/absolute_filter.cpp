#include "omniloc/filters/absolute_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/odometry/pose_propagation.hpp"

namespace omniloc {

namespace {

/// exp(-x) for x >= 0. A step moves the bias by ds / L of about 0.005: below 0.01 the series
/// through x^6 is exact to double precision (the first omitted term, x^7 / 7!, is below 2e-18).
double expOfNegative(double x) {
  if (x >= 0.01) {
    return std::exp(-x);
  }
  constexpr double c2 = 1.0 / 2.0, c3 = -1.0 / 6.0, c4 = 1.0 / 24.0, c5 = -1.0 / 120.0,
                   c6 = 1.0 / 720.0;
  return 1.0 + x * (-1.0 + x * (c2 + x * (c3 + x * (c4 + x * (c5 + x * c6)))));
}

}  // namespace

AbsoluteFilter::AbsoluteFilter(const AbsoluteFilterConfig& config, double t0_s,
                               const Pose2& T_world_platform, const Eigen::Matrix3d& covariance)
    : config_(config), gate_nis_(chiSquareQuantile(2, config.gate_probability)) {
  if (config.history_steps < 2) {
    throw std::invalid_argument("absolute filter: history_steps must be >= 2");
  }
  if (!(config.max_acceleration.array() >= 0.0).all() || !config.max_acceleration.allFinite()) {
    throw std::invalid_argument("absolute filter: max_acceleration must be finite and >= 0");
  }
  if (!(config.bias_length_m > 0.0)) {
    throw std::invalid_argument("absolute filter: bias length must be > 0");
  }
  history_.resize(config.history_steps);
  reset(t0_s, T_world_platform, covariance);
}

void AbsoluteFilter::reset(double t0_s, const Pose2& T_world_platform,
                           const Eigen::Matrix3d& covariance) {
  const double drift_error_variance = count_ > 0 ? newest().P(5, 5) : 0.0;
  head_ = 0;
  count_ = 1;
  step_count_ = 0;
  Step& first = history_[0];
  first = Step{};
  first.t_s = t0_s;
  first.pose = T_world_platform;
  first.P.topLeftCorner<3, 3>() = covariance;
  first.P(5, 5) = drift_error_variance;
  if (config_.bias_state) {
    first.P.block<2, 2>(3, 3) = Eigen::Matrix2d::Identity();  // stationary
  }
}

void AbsoluteFilter::setDriftErrorVariance(double variance) {
  if (!(variance >= 0.0) || !std::isfinite(variance)) {
    throw std::invalid_argument("absolute filter: drift error variance must be finite and >= 0");
  }
  for (std::size_t k = 0; k < count_; ++k) {
    entry(k).P(5, 5) = variance;
  }
}

void AbsoluteFilter::propagate(const Step& from, Step& to) const {
  Eigen::Matrix3d J_pose;
  Eigen::Matrix3d J_increment;
  const Eigen::Vector3d& g = to.drift_jacobian;
  const Increment2 corrected = Increment2::fromVector(to.increment.vector() - g * from.drift_error);
  to.pose = propagatePose(from.pose, corrected, &J_pose, &J_increment);
  to.drift_error = from.drift_error;
  // F = [J_pose 0 c; 0 phi I 0; 0 0 1] with c = -J_increment g, the pose's error per unit of
  // drift error. J_pose = I + u e3^T (eq. 3.10), so J_pose X adds u times X's heading row to its
  // position rows; J_increment's last row is (0, 0, 1).
  const Eigen::Vector2d u(J_pose(0, 2), J_pose(1, 2));
  const auto turned = [&u](auto block) {
    Eigen::Matrix<double, 3, decltype(block)::ColsAtCompileTime> out = block;
    out.template topRows<2>().noalias() += u * block.row(2);
    return out;
  };
  Eigen::Vector3d c;
  c.head<2>() = -(J_increment.topLeftCorner<2, 2>() * g.head<2>() +
                  J_increment.topRightCorner<2, 1>() * g(2));
  c(2) = -g(2);
  const Eigen::Vector3d P_pe = turned(from.P.block<3, 1>(0, 5));  // J_pose P_pose,eps
  const double P_ee = from.P(5, 5);
  Eigen::Matrix3d P_pp =
      propagateCovariance(from.P.topLeftCorner<3, 3>(), J_pose, J_increment, to.Q);
  P_pp.noalias() += P_pe * c.transpose() + c * P_pe.transpose() + P_ee * c * c.transpose();
  to.P.topLeftCorner<3, 3>() = P_pp;
  to.P.topRightCorner<3, 1>() = P_pe + c * P_ee;
  to.P.bottomLeftCorner<1, 3>() = to.P.topRightCorner<3, 1>().transpose();
  to.P(5, 5) = P_ee;
  if (!config_.bias_state) {
    // The bias and its blocks are zero from construction, and stay so: nothing writes them, and
    // an update with zero bias rows and columns in P leaves them exactly zero.
    return;
  }
  // beta' = phi beta, phi = exp(-ds / L); var(w) = 1 - phi^2 keeps it stationary.
  const double ds =
      std::sqrt(to.increment.dx_m * to.increment.dx_m + to.increment.dy_m * to.increment.dy_m);
  const double phi = expOfNegative(ds / config_.bias_length_m);
  to.bias = phi * from.bias;
  const Eigen::Vector2d P_be = from.P.block<2, 1>(3, 5);
  to.P.block<3, 2>(0, 3) = (turned(from.P.block<3, 2>(0, 3)) + c * P_be.transpose()) * phi;
  to.P.block<2, 3>(3, 0) = to.P.block<3, 2>(0, 3).transpose();
  to.P.block<2, 2>(3, 3) =
      phi * phi * from.P.block<2, 2>(3, 3) + Eigen::Matrix2d::Identity() * (1.0 - phi * phi);
  to.P.block<2, 1>(3, 5) = phi * P_be;
  to.P.block<1, 2>(5, 3) = to.P.block<2, 1>(3, 5).transpose();
}

void AbsoluteFilter::predict(double t_s, const OdometryIncrement& increment) {
  // Written in place into the ring slot it will occupy (a Step is about 780 bytes).
  if (count_ < history_.size()) {
    ++count_;
  } else {
    head_ = (head_ + 1) % history_.size();  // the oldest step is dropped
  }
  const Step& last = entry(count_ - 2);  // the newest until now
  Step& next = entry(count_ - 1);
  const double dt = t_s - last.t_s;
  next.t_s = t_s;
  next.measurement_count = 0;  // propagate() writes every other field
  next.increment = increment.increment;
  next.drift_jacobian = increment.drift_jacobian_s;
  next.Q = increment.covariance;
  // A step in which no wheel turned is a standstill: the platform did not move, so there is no
  // unmodelled motion to cover (zero-velocity update).
  const bool moved = increment.increment.vector().cwiseAbs().maxCoeff() > 0.0;
  if (config_.acceleration_noise && moved) {
    const Eigen::Vector3d sigma_a = 0.5 * config_.max_acceleration * dt * dt;
    next.Q.diagonal() += sigma_a.cwiseAbs2();
  }
  propagate(last, next);
  ++step_count_;
}

std::size_t AbsoluteFilter::nearestIndex(double t_s) const {
  // Binary search over the time-ordered ring.
  std::size_t lo = 0;
  std::size_t hi = count_ - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (entry(mid).t_s < t_s) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  // lo: first step at or after t_s (or the newest). Compare with its predecessor.
  if (lo > 0 && std::abs(entry(lo - 1).t_s - t_s) <= std::abs(entry(lo).t_s - t_s)) {
    return lo - 1;
  }
  return lo;
}

EkfUpdate<6, 2> AbsoluteFilter::update(Step& step, Measurement& m, bool robust) const {
  Eigen::Matrix<double, 2, 3> H_pose;
  const double sigma = m.systematic_std_m;
  const Pose2 at_measurement = m.step_offset.isZero()
                                   ? step.pose
                                   : Pose2(step.pose.translation() + m.step_offset.head<2>(),
                                           step.pose.rotation().turnedBy(m.step_offset(2)));
  const Eigen::Vector2d nu =
      measurementResidual(m, predictMeasurement(m, at_measurement, &H_pose)) - sigma * step.bias;
  Eigen::Matrix<double, 2, 6> H;
  H << H_pose, sigma * Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero();
  Eigen::Matrix2d R = m.R;
  if (!config_.bias_state) {
    R.diagonal().array() += sigma * sigma;  // white, as the thesis treated it
  }
  const double no_gate = std::numeric_limits<double>::infinity();
  EkfUpdate<6, 2> result =
      ekfUpdate<6, 2>(step.P, nu, H, R, robust ? std::min(m.gate_nis, m.huber_nis) : no_gate);
  if (robust && !result.accepted && !result.degenerate && result.nis <= m.gate_nis) {
    // Huber: beyond the threshold the measurement counts as if its noise were larger, in
    // proportion, so its pull on the state stays bounded.
    const double inflation = result.nis / m.huber_nis;
    m.R *= inflation;
    R *= inflation;
    result = ekfUpdate<6, 2>(step.P, nu, H, R, no_gate);
  }
  if (result.accepted) {
    step.pose = Pose2(step.pose.translation() + result.correction.head<2>(),
                      step.pose.rotation().turnedBy(result.correction(2)));
    step.bias += result.correction.segment<2>(3);
    step.drift_error += result.correction(5);
  }
  return result;
}

MeasurementResult AbsoluteFilter::applyFix(const AbsoluteFix& fix) {
  Measurement m;
  m.t_s = fix.t_s;
  m.kind = MeasurementKind::kPositionFix;
  m.z = fix.z_world;
  m.R = fix.covariance;
  m.T_platform_sensor = Pose2(fix.lever_arm, Rotation2());
  m.systematic_std_m = fix.systematic_std_m;
  m.gate_nis = gate_nis_;
  return applyMeasurement(m);
}

MeasurementResult AbsoluteFilter::applyMeasurement(const Measurement& measurement) {
  MeasurementResult result;
  const double half_step = halfStep();
  if (measurement.t_s < oldestTime() - half_step) {
    result.outcome = MeasurementOutcome::kTooOld;
    return result;
  }
  if (measurement.t_s > time() + half_step) {
    result.outcome = MeasurementOutcome::kFuture;
    return result;
  }
  const std::size_t index = nearestIndex(measurement.t_s);
  Step& step = entry(index);
  if (step.measurement_count == kMaxMeasurementsPerStep) {
    result.outcome = MeasurementOutcome::kStepFull;
    return result;
  }
  // The motion over the interval holding the measurement's time carries it from its time to the
  // step's (at most half an interval): without it the rounding to a step is a position error of
  // up to v dt / 2 along the track.
  const std::size_t interval_end = measurement.t_s > step.t_s && index + 1 < count_
                                       ? index + 1
                                       : std::max<std::size_t>(index, 1);
  double yaw_rate = 0.0;
  if (count_ > 1) {
    const Step& from = entry(interval_end - 1);
    const Step& to = entry(interval_end);
    const double dt = to.t_s - from.t_s;
    result.velocity_world =
        from.pose.rotation() * Eigen::Vector2d(to.increment.dx_m, to.increment.dy_m) / dt;
    yaw_rate = to.increment.dpsi_rad / dt;
  }
  Measurement stored = measurement;
  const double lead = measurement.t_s - step.t_s;
  if (stored.kind == MeasurementKind::kPositionFix) {
    // A fix moves with the platform's position: carry z back to the step (the thesis's path).
    stored.z = measurement.z + result.velocity_world * (step.t_s - measurement.t_s);
  } else if (lead != 0.0) {
    stored.step_offset << result.velocity_world * lead, yaw_rate * lead;
  }
  const EkfUpdate<6, 2> applied = update(step, stored, /*robust=*/true);
  result.nis = applied.nis;
  result.innovation = applied.innovation;
  if (!applied.accepted) {
    result.outcome =
        applied.degenerate ? MeasurementOutcome::kDegenerate : MeasurementOutcome::kGated;
    return result;
  }
  if (!(stored.R == measurement.R)) {
    result.outcome = MeasurementOutcome::kDownweighted;
  }
  step.measurements[step.measurement_count++] = stored;
  // Bring the later steps forward again from their recorded inputs.
  for (std::size_t k = index + 1; k < count_; ++k) {
    Step& later = entry(k);
    propagate(entry(k - 1), later);
    for (int i = 0; i < later.measurement_count; ++i) {
      update(later, later.measurements[i], /*robust=*/false);
    }
    ++result.steps_repropagated;
  }
  return result;
}

std::optional<PoseEstimate> AbsoluteFilter::estimateAt(double t_s) const {
  const double half_step = halfStep();
  if (!(t_s >= oldestTime() - half_step && t_s <= time() + half_step)) {
    return std::nullopt;
  }
  const Step& s = entry(nearestIndex(t_s));
  return PoseEstimate{s.t_s, s.pose, s.P.topLeftCorner<3, 3>()};
}

PoseEstimate AbsoluteFilter::recent(std::size_t age) const {
  const Step& s = entry(count_ - 1 - age);
  return {s.t_s, s.pose, s.P.topLeftCorner<3, 3>()};
}

}  // namespace omniloc
