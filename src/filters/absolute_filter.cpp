#include "omniloc/filters/absolute_filter.hpp"

#include <cmath>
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
  Step& first = history_[0];
  first.t_s = t0_s;
  first.pose = T_world_platform;
  first.P.topLeftCorner<3, 3>() = covariance;
  if (config.bias_state) {
    first.P.block<2, 2>(3, 3) = Eigen::Matrix2d::Identity();  // stationary
  }
  count_ = 1;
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
  next.fix_count = 0;  // propagate() writes every other field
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

Eigen::Vector2d predictFix(const Pose2& T_world_platform, const Eigen::Vector2d& lever_arm,
                           Eigen::Matrix<double, 2, 3>* H) {
  const Eigen::Vector2d lever_world = T_world_platform.rotation() * lever_arm;
  if (H != nullptr) {
    // dh/dpsi = dR/dpsi l = (-(R l)_y, (R l)_x).
    *H << 1.0, 0.0, -lever_world.y(), 0.0, 1.0, lever_world.x();
  }
  return T_world_platform.translation() + lever_world;
}

EkfUpdate<6, 2> AbsoluteFilter::update(Step& step, const StoredFix& fix, double gate_nis) const {
  Eigen::Matrix<double, 2, 3> H_pose;
  const double sigma = fix.systematic_std;
  const Eigen::Vector2d nu = fix.z - predictFix(step.pose, fix.lever, &H_pose) - sigma * step.bias;
  Eigen::Matrix<double, 2, 6> H;
  H << H_pose, sigma * Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero();
  Eigen::Matrix2d R = fix.R;
  if (!config_.bias_state) {
    R.diagonal().array() += sigma * sigma;  // white, as the thesis treated it
  }
  const EkfUpdate<6, 2> result = ekfUpdate<6, 2>(step.P, nu, H, R, gate_nis);
  if (result.accepted) {
    step.pose = Pose2(step.pose.translation() + result.correction.head<2>(),
                      step.pose.rotation().turnedBy(result.correction(2)));
    step.bias += result.correction.segment<2>(3);
    step.drift_error += result.correction(5);
  }
  return result;
}

FixResult AbsoluteFilter::applyFix(const AbsoluteFix& fix) {
  FixResult result;
  const double half_step = halfStep();
  if (fix.t_s < oldestTime() - half_step) {
    result.outcome = FixOutcome::kTooOld;
    return result;
  }
  if (fix.t_s > time() + half_step) {
    result.outcome = FixOutcome::kFuture;
    return result;
  }
  const std::size_t index = nearestIndex(fix.t_s);
  Step& step = entry(index);
  if (step.fix_count == kMaxFixesPerStep) {
    result.outcome = FixOutcome::kStepFull;
    return result;
  }
  // The velocity over the interval holding the fix's time, to carry the fix from its time to
  // the step's (at most half an interval): without it the rounding to a step is a position
  // error of up to v dt / 2 along the track.
  const std::size_t interval_end =
      fix.t_s > step.t_s && index + 1 < count_ ? index + 1 : std::max<std::size_t>(index, 1);
  if (count_ > 1) {
    const Step& from = entry(interval_end - 1);
    const Step& to = entry(interval_end);
    result.velocity_world = from.pose.rotation() *
                            Eigen::Vector2d(to.increment.dx_m, to.increment.dy_m) /
                            (to.t_s - from.t_s);
  }
  const Eigen::Vector2d z_at_step = fix.z_world + result.velocity_world * (step.t_s - fix.t_s);
  const StoredFix stored{z_at_step, fix.covariance, fix.lever_arm, fix.systematic_std_m};
  const EkfUpdate<6, 2> applied = update(step, stored, gate_nis_);
  result.nis = applied.nis;
  result.innovation = applied.innovation;
  if (!applied.accepted) {
    result.outcome = applied.degenerate ? FixOutcome::kDegenerate : FixOutcome::kGated;
    return result;
  }
  step.fixes[step.fix_count++] = stored;
  // Bring the later steps forward again from their recorded inputs.
  const double no_gate = std::numeric_limits<double>::infinity();
  for (std::size_t k = index + 1; k < count_; ++k) {
    Step& later = entry(k);
    propagate(entry(k - 1), later);
    for (int f = 0; f < later.fix_count; ++f) {
      update(later, later.fixes[f], no_gate);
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
