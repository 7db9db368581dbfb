#include "omniloc/filters/absolute_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/geometry/increment2.hpp"
#include "omniloc/odometry/pose_propagation.hpp"

namespace omniloc {

namespace {

/// Where a constant-twist motion over `increment` is at fraction s of it, less where it is at
/// fraction s0, in the frame of its start.
Eigen::Vector2d arcMotion(const Increment2& increment, double s, double s0) {
  const auto at = [&increment](double fraction) {
    return exp(Increment2::fromVector(increment.vector() * fraction)).translation();
  };
  return at(s) - at(s0);
}

}  // namespace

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

/// exp(-x) over the few dozen steps a late correction spans (x up to about 0.1): the series at
/// x / 16, squared four times (relative error below 1e-15), else the library's.
double expOfNegativeSpan(double x) {
  if (x >= 0.16) {
    return std::exp(-x);
  }
  double e = expOfNegative(x * 0.0625);
  e *= e;
  e *= e;
  e *= e;
  return e * e;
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
  if (!(config.late_linearisation_tolerance_m >= 0.0)) {
    throw std::invalid_argument("absolute filter: late linearisation tolerance must be >= 0");
  }
  history_.resize(config.history_steps);
  // A correction is needed until the newest step of its time leaves the ring: one per step
  // holds a measurement every step (more per step: the oldest is applied and dropped).
  corrections_.resize(config.history_steps);
  reset(t0_s, T_world_platform, covariance);
}

void AbsoluteFilter::reset(double t0_s, const Pose2& T_world_platform,
                           const Eigen::Matrix3d& covariance) {
  // What is known of the sensors outlives a new start: the drift error's variance, and the
  // delay error's estimate and variance (the platform is lost, not the tracker's timing).
  const double drift_error_variance = count_ > 0 ? newest().P(5, 5) : 0.0;
  const double delay_error = count_ > 0 ? newest().delay_error : 0.0;
  const double delay_error_variance = count_ > 0 ? newest().P(6, 6) : 0.0;
  head_ = 0;
  count_ = 1;
  step_count_ = 0;
  newest_index_ = 0;
  sums_through_ = 0;
  measured_before_ = 0;
  corrections_head_ = 0;
  corrections_count_ = 0;
  correction_serial_ = 0;
  Step& first = history_[0];
  first = Step{};
  first.t_s = t0_s;
  first.pose = T_world_platform;
  first.P.topLeftCorner<3, 3>() = covariance;
  first.P(5, 5) = drift_error_variance;
  first.delay_error = delay_error;
  first.P(6, 6) = delay_error_variance;
  if (config_.bias_state) {
    first.P.block<2, 2>(3, 3) = Eigen::Matrix2d::Identity();  // stationary
  }
}

void AbsoluteFilter::rebase(const Pose2& T_world_provisional, const Eigen::Matrix3d& covariance,
                            bool restart_step_count) {
  // Pending late corrections and the transition's terms are in the old frame: apply the former
  // there, turn the latter (u and c's position part are world-frame vectors), and sum anew.
  flushCorrections();
  sums_through_ = 0;
  for (std::size_t k = 0; k < count_; ++k) {
    Step& step = entry(k);
    step.u = T_world_provisional.rotation() * step.u;
    step.c.head<2>() = T_world_provisional.rotation() * Eigen::Vector2d(step.c.head<2>());
    step.pose = T_world_provisional * step.pose;
    step.P.topRows<3>().setZero();
    step.P.leftCols<3>().setZero();
    step.P.topLeftCorner<3, 3>() = covariance;
  }
  if (restart_step_count) {
    step_count_ = 0;
  }
}

void AbsoluteFilter::setPoseCovariance(const Eigen::Matrix3d& covariance) {
  flushCorrections();  // none may later add to the replaced covariance
  Step& step = entry(count_ - 1);
  step.P.topRows<3>().setZero();
  step.P.leftCols<3>().setZero();
  step.P.topLeftCorner<3, 3>() = covariance;
}

std::optional<Eigen::Matrix3d> AbsoluteFilter::relativeCovariance(double t_s) const {
  if (!(t_s >= oldestTime() - halfStep() && t_s <= time() + halfStep())) {
    return std::nullopt;
  }
  Pose2 relative;
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (std::size_t k = nearestIndex(t_s) + 1; k < count_; ++k) {
    const Step& step = entry(k);
    Eigen::Matrix3d J_pose;
    Eigen::Matrix3d J_increment;
    relative = propagatePose(relative, step.increment, &J_pose, &J_increment);
    P = propagateCovariance(P, J_pose, J_increment, step.Q);
  }
  Eigen::Matrix3d to_now = Eigen::Matrix3d::Identity();
  to_now.topLeftCorner<2, 2>() = relative.rotation().inverse().matrix();
  return to_now * P * to_now.transpose();
}

void AbsoluteFilter::setDriftErrorVariance(double variance) {
  if (!(variance >= 0.0) || !std::isfinite(variance)) {
    throw std::invalid_argument("absolute filter: drift error variance must be finite and >= 0");
  }
  flushCorrections();
  for (std::size_t k = 0; k < count_; ++k) {
    entry(k).P(5, 5) = variance;
  }
}

void AbsoluteFilter::setDelayErrorVariance(double variance) {
  if (!(variance >= 0.0) || !std::isfinite(variance)) {
    throw std::invalid_argument("absolute filter: delay error variance must be finite and >= 0");
  }
  flushCorrections();
  for (std::size_t k = 0; k < count_; ++k) {
    Step& step = entry(k);
    step.P.row(6).setZero();
    step.P.col(6).setZero();
    step.P(6, 6) = variance;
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
  // + P_pe c^T + c P_pe^T + P_ee c c^T, as the rank-two w c^T + c w^T with w = P_pe + P_ee c / 2.
  const Eigen::Vector3d w = P_pe + (0.5 * P_ee) * c;
  P_pp.noalias() += w * c.transpose() + c * w.transpose();
  // The two outer products are added one after the other, so mirrored entries are rounded in
  // a different order: made symmetric explicitly.
  to.P.topLeftCorner<3, 3>() = 0.5 * (P_pp + P_pp.transpose());
  to.P.block<3, 1>(0, 5) = P_pe + c * P_ee;
  to.P.block<1, 3>(5, 0) = to.P.block<3, 1>(0, 5).transpose();
  // epsilon' = epsilon + w, var(w) = q^2 dt: the drift wanders (its error grows after the
  // standstill that measured it). This step's pose was moved by the epsilon before w.
  const double dt = to.t_s - from.t_s;
  to.P(5, 5) = P_ee + config_.drift_random_walk * config_.drift_random_walk * dt;
  // The delay error is constant (a slow random walk at most) and enters no propagation: its
  // covariance with the pose moves as the pose's, plus c times its covariance with epsilon.
  to.delay_error = from.delay_error;
  const double P_ed = from.P(5, 6);
  to.P.block<3, 1>(0, 6) = turned(from.P.block<3, 1>(0, 6)) + c * P_ed;
  to.P.block<1, 3>(6, 0) = to.P.block<3, 1>(0, 6).transpose();
  to.P(5, 6) = P_ed;
  to.P(6, 5) = P_ed;
  to.P(6, 6) = from.P(6, 6) + config_.delay_random_walk * config_.delay_random_walk * dt;
  to.u = u;
  to.c = c;
  if (!config_.bias_state) {
    // The bias and its blocks are zero from construction, and stay so: nothing writes them, and
    // an update with zero bias rows and columns in P leaves them exactly zero.
    return;
  }
  // beta' = phi beta, phi = exp(-ds / L); var(w) = 1 - phi^2 keeps it stationary.
  const double ds =
      std::sqrt(to.increment.dx_m * to.increment.dx_m + to.increment.dy_m * to.increment.dy_m);
  to.decay = ds / config_.bias_length_m;
  const double phi = expOfNegative(to.decay);
  to.bias = phi * from.bias;
  const Eigen::Vector2d P_be = from.P.block<2, 1>(3, 5);
  to.P.block<3, 2>(0, 3) = (turned(from.P.block<3, 2>(0, 3)) + c * P_be.transpose()) * phi;
  to.P.block<2, 3>(3, 0) = to.P.block<3, 2>(0, 3).transpose();
  to.P.block<2, 2>(3, 3) =
      phi * phi * from.P.block<2, 2>(3, 3) + Eigen::Matrix2d::Identity() * (1.0 - phi * phi);
  to.P.block<2, 1>(3, 5) = phi * P_be;
  to.P.block<1, 2>(5, 3) = to.P.block<2, 1>(3, 5).transpose();
  to.P.block<2, 1>(3, 6) = phi * from.P.block<2, 1>(3, 6);
  to.P.block<1, 2>(6, 3) = to.P.block<2, 1>(3, 6).transpose();
}

void AbsoluteFilter::predict(double t_s, const OdometryIncrement& increment) {
  // Written in place into the ring slot it will occupy (a Step is about 2.9 KB, most of it
  // the room for its measurements, which predict does not touch).
  if (count_ < history_.size()) {
    ++count_;
  } else {
    head_ = (head_ + 1) % history_.size();  // the oldest step is dropped
  }
  const Step& last = entry(count_ - 2);  // the newest until now
  Step& next = entry(count_ - 1);
  const double dt = t_s - last.t_s;
  next.t_s = t_s;
  next.measurement_count = 0;                  // propagate() writes every other field
  next.corrections_seen = correction_serial_;  // the newest step has every correction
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
  ++newest_index_;
}

std::size_t AbsoluteFilter::nearestIndex(double t_s) const {
  if (t_s >= newest().t_s) {
    return count_ - 1;  // on time: no search (the earlier steps are all farther)
  }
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

EkfUpdate<7, 2> AbsoluteFilter::update(Step& step, Measurement& m, bool robust) const {
  Eigen::Matrix<double, 2, 3> H_pose;
  const double sigma = m.systematic_std_m;
  const Pose2 at_measurement = m.step_offset.isZero()
                                   ? step.pose
                                   : Pose2(step.pose.translation() + m.step_offset.head<2>(),
                                           step.pose.rotation().turnedBy(m.step_offset(2)));
  const Eigen::Vector2d nu =
      measurementResidual(m, predictMeasurement(m, at_measurement, &H_pose)) - sigma * step.bias -
      m.delay_jacobian * step.delay_error;
  Eigen::Matrix<double, 2, 7> H;
  H << H_pose, sigma * Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero(), m.delay_jacobian;
  Eigen::Matrix2d R = m.R;
  if (!config_.bias_state) {
    R.diagonal().array() += sigma * sigma;  // white, as the thesis treated it
  }
  const double no_gate = std::numeric_limits<double>::infinity();
  EkfUpdate<7, 2> result =
      ekfUpdate<7, 2>(step.P, nu, H, R, robust ? std::min(m.gate_nis, m.huber_nis) : no_gate);
  if (robust && !result.accepted && !result.degenerate && result.nis <= m.gate_nis) {
    // Huber on the Mahalanobis distance d = sqrt(NIS): beyond k = sqrt(huber_nis) the weight
    // is w = k / d, i.e. the innovation covariance S becomes S / w. With S = H P H^T + R that
    // is R' = R + (1 / w - 1) S: the pull on the state then stays bounded (it grows as d, not
    // d^2, with the innovation) whether R or H P H^T dominates S. The stored R' makes a replay
    // apply the same update.
    const Eigen::Matrix2d added =
        (std::sqrt(result.nis / m.huber_nis) - 1.0) * result.innovation_covariance;
    m.R += added;
    R += added;
    result = ekfUpdate<7, 2>(step.P, nu, H, R, no_gate);
  }
  if (result.accepted) {
    step.pose = Pose2(step.pose.translation() + result.correction.head<2>(),
                      step.pose.rotation().turnedBy(result.correction(2)));
    step.bias += result.correction.segment<2>(3);
    step.drift_error += result.correction(5);
    step.delay_error += result.correction(6);
  }
  return result;
}

Measurement positionFixMeasurement(const AbsoluteFix& fix, double gate_nis) {
  Measurement m;
  m.t_s = fix.t_s;
  m.kind = MeasurementKind::kPositionFix;
  m.z = fix.z_world;
  m.R = fix.covariance;
  m.T_platform_sensor = Pose2(fix.lever_arm, Rotation2());
  m.systematic_std_m = fix.systematic_std_m;
  m.gate_nis = gate_nis;
  return m;
}

MeasurementResult AbsoluteFilter::applyFix(const AbsoluteFix& fix) {
  return applyMeasurement(positionFixMeasurement(fix, gate_nis_));
}

void AbsoluteFilter::extendSums(std::size_t i) {
  const std::uint64_t oldest = absoluteIndex(0);
  if (sums_through_ < oldest) {
    // Every correction recorded was summed through its newest step, so all of them have left
    // the ring with the steps the sums were valid for: start the sums anew.
    corrections_count_ = 0;
    entry(0).sums = TransitionSums{};
    sums_through_ = oldest;
  }
  for (std::size_t k = static_cast<std::size_t>(sums_through_ - oldest) + 1; k <= i; ++k) {
    const TransitionSums& before = entry(k - 1).sums;
    Step& s = entry(k);
    s.sums.u = before.u + s.u;
    s.sums.c = before.c + s.c;
    s.sums.uc = before.uc + s.sums.u * s.c(2);
    s.sums.decay = before.decay + s.decay;
  }
  sums_through_ = std::max(sums_through_, absoluteIndex(i));
}

template <int C>
void AbsoluteFilter::transport(const TransitionSums& to, const TransitionSums& from,
                               Eigen::Matrix<double, 7, C>& X) const {
  // The steps m = j+1..k have F_m = [J_m 0 c_m; 0 phi_m I 0; 0 0 1], J_m = I + u_m e3^T with
  // u_m's third element zero, so J_k ... J_m+1 = I + (U_k - U_m) e3^T and
  //   Phi(k <- j) = [I + dU e3^T, 0, e; 0, exp(-dD) I, 0; 0, 0, 1],
  //   dU = U_k - U_j, e = sum_m (I + (U_k - U_m) e3^T) c_m
  //     = (C_k - C_j) + U_k (C_k,3 - C_j,3) - (W_k - W_j) on the position, W = sum U_m c_m,3.
  const Eigen::Vector2d dU = to.u - from.u;
  const double e_psi = to.c(2) - from.c(2);
  const Eigen::Vector2d e_p = to.c.head<2>() - from.c.head<2>() + to.u * e_psi - (to.uc - from.uc);
  X.template topRows<2>() += dU * X.row(2) + e_p * X.row(5);
  X.row(2) += e_psi * X.row(5);
  if (config_.bias_state) {
    X.template middleRows<2>(3) *= expOfNegativeSpan(to.decay - from.decay);
  }
}

void AbsoluteFilter::applyCorrection(const LateCorrection& c, const TransitionSums& at, Pose2& pose,
                                     Eigen::Vector2d& bias, double& drift_error,
                                     double& delay_error, Eigen::Matrix<double, 7, 7>& P) const {
  Eigen::Matrix<double, 7, 3> X = c.columns;
  transport(at, c.sums, X);
  pose = Pose2(pose.translation() + X.col(0).head<2>(), pose.rotation().turnedBy(X(2, 0)));
  bias += X.col(0).segment<2>(3);
  drift_error += X(5, 0);
  delay_error += X(6, 0);
  // P - (Phi F)(Phi F)^T. Each entry is the same two products as its mirror, but a compiler may
  // order the sums differently for the two halves (clang 14 did, by 1 ulp), so the result is
  // made symmetric explicitly: a no-op where it already is.
  const Eigen::Matrix<double, 7, 2> G = X.rightCols<2>();
  P.noalias() -= G * G.transpose();
  P = (0.5 * (P + P.transpose())).eval();
}

template <typename F>
void AbsoluteFilter::forEachPending(std::size_t i, F&& f) const {
  const Step& s = entry(i);
  if (s.corrections_seen == correction_serial_ || corrections_count_ == 0) {
    return;
  }
  // The record holds serials front..correction_serial_; those after corrections_seen were all
  // made while step i was stored, so they concern it if they were applied at an earlier step.
  const std::uint64_t front = correction_serial_ + 1 - corrections_count_;
  const std::uint64_t first = std::max(front, s.corrections_seen + 1);
  const std::uint64_t at = absoluteIndex(i);
  std::size_t slot =
      (corrections_head_ + static_cast<std::size_t>(first - front)) % corrections_.size();
  for (std::uint64_t serial = first; serial <= correction_serial_; ++serial) {
    const LateCorrection& c = corrections_[slot];
    if (c.step < at) {
      f(c);
    }
    slot = slot + 1 == corrections_.size() ? 0 : slot + 1;
  }
}

void AbsoluteFilter::catchUp(std::size_t i) {
  Step& s = entry(i);
  forEachPending(i, [&](const LateCorrection& c) {
    applyCorrection(c, s.sums, s.pose, s.bias, s.drift_error, s.delay_error, s.P);
  });
  s.corrections_seen = correction_serial_;
}

PoseEstimate AbsoluteFilter::estimateOf(std::size_t i) const {
  const Step& s = entry(i);
  if (s.corrections_seen == correction_serial_) {
    return {s.t_s, s.pose, s.P.topLeftCorner<3, 3>()};
  }
  Pose2 pose = s.pose;
  Eigen::Vector2d bias = s.bias;
  double drift_error = s.drift_error;
  double delay_error = s.delay_error;
  Eigen::Matrix<double, 7, 7> P = s.P;
  forEachPending(i, [&](const LateCorrection& c) {
    applyCorrection(c, s.sums, pose, bias, drift_error, delay_error, P);
  });
  return {s.t_s, pose, P.topLeftCorner<3, 3>()};
}

void AbsoluteFilter::flushOldestCorrection() {
  const LateCorrection& c = correction(0);
  for (std::size_t k = 0; k < count_; ++k) {
    Step& s = entry(k);
    const std::uint64_t at = absoluteIndex(k);
    if (at > c.step && at <= c.newest && s.corrections_seen < c.serial) {
      applyCorrection(c, s.sums, s.pose, s.bias, s.drift_error, s.delay_error, s.P);
      s.corrections_seen = c.serial;  // every older correction is applied or concerns it not
    }
  }
  corrections_head_ = (corrections_head_ + 1) % corrections_.size();
  --corrections_count_;
}

void AbsoluteFilter::flushCorrections() {
  for (std::size_t k = 0; k < count_; ++k) {
    catchUp(k);
  }
  corrections_count_ = 0;
}

void AbsoluteFilter::record(const LateCorrection& c) {
  // Corrections whose newest step has left the ring concern no stored step.
  const std::uint64_t oldest = absoluteIndex(0);
  while (corrections_count_ > 0 && correction(0).newest < oldest) {
    corrections_head_ = (corrections_head_ + 1) % corrections_.size();
    --corrections_count_;
  }
  if (corrections_count_ == corrections_.size()) {
    flushOldestCorrection();
  }
  corrections_[(corrections_head_ + corrections_count_) % corrections_.size()] = c;
  ++corrections_count_;
  correction_serial_ = c.serial;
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
  if (step.corrections_seen != correction_serial_) {
    catchUp(index);  // the step's estimate with every measurement made at or before it
  }
  // The motion over the interval holding the measurement's time carries it from its time to the
  // step's (at most half an interval): without it the rounding to a step is a position error of
  // up to v dt / 2 along the track.
  const std::size_t interval_end = measurement.t_s > step.t_s && index + 1 < count_
                                       ? index + 1
                                       : std::max<std::size_t>(index, 1);
  double yaw_rate = 0.0;
  // The fix's motion from the step to its time along the interval's arc (world frame).
  Eigen::Vector2d fix_motion = Eigen::Vector2d::Zero();
  const double lead = measurement.t_s - step.t_s;
  if (count_ > 1) {
    const Step& from = entry(interval_end - 1);
    const Step& to = entry(interval_end);
    const double dt = to.t_s - from.t_s;
    // The interval's start may still lack a late correction: its heading with it.
    Rotation2 heading = from.pose.rotation();
    if (from.corrections_seen != correction_serial_) {
      forEachPending(interval_end - 1, [&](const LateCorrection& c) {
        heading =
            heading.turnedBy(c.columns(2, 0) + (from.sums.c(2) - c.sums.c(2)) * c.columns(5, 0));
      });
    }
    result.velocity_world = heading * Eigen::Vector2d(to.increment.dx_m, to.increment.dy_m) / dt;
    yaw_rate = to.increment.dpsi_rad / dt;
    if (measurement.kind == MeasurementKind::kPositionFix && lead != 0.0) {
      fix_motion = heading * arcMotion(to.increment, (measurement.t_s - from.t_s) / dt,
                                       (step.t_s - from.t_s) / dt);
    }
  }
  // Written into the step's next slot, which counts only once the update is accepted.
  Measurement& stored = step.measurements[step.measurement_count];
  stored = measurement;
  if (stored.kind == MeasurementKind::kPositionFix) {
    // A fix moves with the platform's position: carry z back to the step (the thesis's path),
    // along the arc (2.8) integrates the interval on. Within an interval far longer than the
    // usual (a gap in the odometry) the motion need not have been that uniform one: the a_max
    // term of (4.16-4.17) over the time carried covers it (negligible over half of 8 ms).
    stored.z = measurement.z - fix_motion;
    if (config_.acceleration_noise) {
      const double sigma = 0.5 * config_.max_acceleration.head<2>().maxCoeff() * lead * lead;
      stored.R += Eigen::Matrix2d::Identity() * sigma * sigma;
    }
  } else if (lead != 0.0) {
    stored.step_offset << result.velocity_world * lead, yaw_rate * lead;
  }
  if (stored.delay_dependent) {
    // A delay delta longer than configured: measured delta before t_s, h(t_s - delta) =
    // h(t_s) - v_sensor delta.
    stored.delay_jacobian =
        -sensorVelocity(measurement.t_s, stored.T_platform_sensor.translation());
    stored.R +=
        stored.delay_jitter_variance * stored.delay_jacobian * stored.delay_jacobian.transpose();
    result.delay_jacobian = stored.delay_jacobian;
  }
  const EkfUpdate<7, 2> applied = update(step, stored, /*robust=*/true);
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
  ++step.measurement_count;
  const std::uint64_t at = absoluteIndex(index);
  const bool in_order = at + 1 >= measured_before_;  // no later step holds a measurement
  measured_before_ = std::max(measured_before_, at + 1);
  if (index + 1 == count_) {
    return result;  // on time: there are no later steps
  }
  if (config_.late_update == LateUpdate::kCrossCovariance && in_order) {
    extendSums(count_ - 1);
    LateCorrection c;
    c.serial = correction_serial_ + 1;
    c.step = at;
    c.newest = newest_index_;
    c.sums = step.sums;
    c.columns.col(0) = applied.correction;
    // S = L D L^T (2 x 2), F = K L D^(1/2): K S K^T = F F^T.
    const Eigen::Matrix2d& S = applied.innovation_covariance;
    const double l = S(1, 0) / S(0, 0);
    const double d1 = std::max(S(1, 1) - l * S(1, 0), 0.0);
    c.columns.col(1) = (applied.gain.col(0) + l * applied.gain.col(1)) * std::sqrt(S(0, 0));
    c.columns.col(2) = applied.gain.col(1) * std::sqrt(d1);
    // The linearisation's position error, 0.5 dpsi^2 d, for the largest heading correction over
    // the span (at its ends: it changes linearly with the drift error's correction) and the
    // distance d = |U_n - U_j| from the step to the newest (u_m is the step's displacement
    // turned by 90 degrees).
    const Step& last = newest();
    const double dpsi_end =
        applied.correction(2) + (last.sums.c(2) - step.sums.c(2)) * applied.correction(5);
    const double dpsi = std::max(std::abs(applied.correction(2)), std::abs(dpsi_end));
    const double error_m = 0.5 * dpsi * dpsi * (last.sums.u - step.sums.u).norm();
    if (error_m <= config_.late_linearisation_tolerance_m) {
      record(c);
      step.corrections_seen = correction_serial_;  // made at this step: not for it
      Step& now = entry(count_ - 1);
      applyCorrection(c, now.sums, now.pose, now.bias, now.drift_error, now.delay_error, now.P);
      now.corrections_seen = correction_serial_;
      result.cross_covariance = true;
      return result;
    }
  }
  // Bring the later steps forward again from their recorded inputs.
  sums_through_ = std::min(sums_through_, at);  // the later steps' terms change
  for (std::size_t k = index + 1; k < count_; ++k) {
    Step& later = entry(k);
    propagate(entry(k - 1), later);
    for (int i = 0; i < later.measurement_count; ++i) {
      update(later, later.measurements[i], /*robust=*/false);
    }
    later.corrections_seen = correction_serial_;  // recomputed with every correction
    ++result.steps_repropagated;
  }
  return result;
}

Eigen::Vector2d AbsoluteFilter::sensorVelocity(double t_s, const Eigen::Vector2d& lever_arm) const {
  // One interval's increment is no velocity to take as known: its slip noise is about a
  // quarter of an 8 ms increment, and a Jacobian that fluctuates with it reads as information
  // about the delay (an errors-in-variables bias that pulls its estimate to zero). Over
  // 0.4 s the noise is about 2 % of the motion.
  constexpr double kHalfWindow_s = 0.2;
  const std::size_t a = nearestIndex(t_s - kHalfWindow_s);
  const std::size_t b = nearestIndex(t_s + kHalfWindow_s);
  if (b <= a) {
    return Eigen::Vector2d::Zero();
  }
  return (sensorPositionOf(b, lever_arm) - sensorPositionOf(a, lever_arm)) /
         (entry(b).t_s - entry(a).t_s);
}

Eigen::Vector2d AbsoluteFilter::sensorPositionOf(std::size_t i,
                                                 const Eigen::Vector2d& lever_arm) const {
  // estimateOf's pose without its covariance: only the corrections' mean columns are carried.
  const Step& s = entry(i);
  Pose2 pose = s.pose;
  forEachPending(i, [&](const LateCorrection& c) {
    Eigen::Matrix<double, 7, 1> x = c.columns.col(0);
    transport(s.sums, c.sums, x);
    pose = Pose2(pose.translation() + x.head<2>(), pose.rotation().turnedBy(x(2)));
  });
  return pose.translation() + pose.rotation() * lever_arm;
}

std::optional<PoseEstimate> AbsoluteFilter::estimateAt(double t_s) const {
  const double half_step = halfStep();
  if (!(t_s >= oldestTime() - half_step && t_s <= time() + half_step)) {
    return std::nullopt;
  }
  return estimateOf(nearestIndex(t_s));
}

PoseEstimate AbsoluteFilter::recent(std::size_t age) const {
  return estimateOf(count_ - 1 - age);
}

}  // namespace omniloc
