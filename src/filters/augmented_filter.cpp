#include "omniloc/filters/augmented_filter.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/filters/measurement_model.hpp"
#include "omniloc/filters/small_ldlt.hpp"
#include "omniloc/odometry/pose_propagation.hpp"

namespace omniloc {

namespace {

constexpr double kTimeTolerance_s = 1e-9;
constexpr Eigen::Index kPoseDim = 3;

Eigen::Index landmarkRow(std::size_t slot) {
  return kPoseDim + 2 * static_cast<Eigen::Index>(slot);
}

Eigen::Matrix2d symmetric(const Eigen::Matrix2d& A) {
  return 0.5 * (A + A.transpose());
}

}  // namespace

void AugmentedFilterConfig::validate() const {
  if (pending_capacity < 8) {
    throw std::invalid_argument("augmented filter: pending_capacity must be >= 8");
  }
  if (!(gate_probability > 0.0 && gate_probability < 1.0)) {
    throw std::invalid_argument("augmented filter: gate_probability must be in (0, 1)");
  }
  if (!(huber_k > 0.0)) {  // infinity allowed: no weighting
    throw std::invalid_argument("augmented filter: huber_k must be > 0");
  }
  if (!max_acceleration.allFinite() || !(max_acceleration.array() >= 0.0).all()) {
    throw std::invalid_argument("augmented filter: max_acceleration must be finite and >= 0");
  }
}

Pose2 composePoseWithIncrement(const Pose2& T_world_start, const Pose2& T_start_end,
                               Eigen::Matrix3d* J_pose_pose, Eigen::Matrix3d* J_pose_delta) {
  const Rotation2& R = T_world_start.rotation();
  const Eigen::Vector2d t_world = R * T_start_end.translation();
  if (J_pose_pose != nullptr) {
    *J_pose_pose << 1.0, 0.0, -t_world.y(), 0.0, 1.0, t_world.x(), 0.0, 0.0, 1.0;
  }
  if (J_pose_delta != nullptr) {
    *J_pose_delta << R.cos(), -R.sin(), 0.0, R.sin(), R.cos(), 0.0, 0.0, 0.0, 1.0;
  }
  return T_world_start * T_start_end;
}

Eigen::Vector2d landmarkAfterIncrement(const Eigen::Vector2d& p_start_platform,
                                       const Pose2& T_start_end,
                                       Eigen::Matrix2d* J_landmark_landmark,
                                       Eigen::Matrix<double, 2, 3>* J_landmark_delta) {
  const Rotation2& R = T_start_end.rotation();
  const Eigen::Vector2d v = p_start_platform - T_start_end.translation();
  // R^T v without forming R.
  const Eigen::Vector2d p_end(R.cos() * v.x() + R.sin() * v.y(),
                              -R.sin() * v.x() + R.cos() * v.y());
  if (J_landmark_landmark != nullptr) {
    *J_landmark_landmark << R.cos(), R.sin(), -R.sin(), R.cos();
  }
  if (J_landmark_delta != nullptr) {
    // d(R^T)/dtheta v = -S R^T v with S the 90 degree rotation: (p_end_y, -p_end_x).
    *J_landmark_delta << -R.cos(), -R.sin(), p_end.y(), R.sin(), -R.cos(), -p_end.x();
  }
  return p_end;
}

Eigen::Vector2d mapLandmarkInPlatform(const Pose2& T_world_platform, const Eigen::Vector2d& p_world,
                                      Eigen::Matrix<double, 2, 3>* J_h_pose) {
  // The same map as a landmark after an increment: the world seen from the platform.
  return landmarkAfterIncrement(p_world, T_world_platform, nullptr, J_h_pose);
}

AugmentedFilter::AugmentedFilter(const AugmentedFilterConfig& config)
    : config_(config),
      gate_nis_((config.validate(), chiSquareQuantile(2, config.gate_probability))),
      huber_nis_(std::isfinite(config.huber_k) ? 2.0 * config.huber_k * config.huber_k
                                               : std::numeric_limits<double>::infinity()),
      slots_(config.max_landmarks),
      pending_(config.pending_capacity) {
  const Eigen::Index n_max = landmarkRow(config.max_landmarks);
  P_ = Eigen::MatrixXd::Zero(n_max, n_max);
  G_ = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(n_max, 3);
  GQ_ = G_;
  PHt_ = Eigen::Matrix<double, Eigen::Dynamic, 2>::Zero(n_max, 2);
  K_ = PHt_;
  XHt_ = PHt_;
  KR_ = PHt_;
}

void AugmentedFilter::initialise(double t_s, const Pose2& T_world_platform,
                                 const Eigen::Matrix3d& P_pose) {
  pose_ = T_world_platform;
  landmark_count_ = 0;
  P_.setZero();
  P_.topLeftCorner<3, 3>() = 0.5 * (P_pose + P_pose.transpose());
  pending_head_ = 0;
  pending_count_ = 0;
  time_s_ = t_s;
  state_time_s_ = t_s;
  counters_ = {};
}

void AugmentedFilter::compound(const Pose2& T_before, const Eigen::Matrix3d& Q_before, Pending& e) {
  // Compounding is EKF2's pose propagation applied to the composite itself: T * exp(u).
  Eigen::Matrix3d J_delta_delta;
  Eigen::Matrix3d J_delta_increment;
  e.T_base_end = propagatePose(T_before, e.increment, &J_delta_delta, &J_delta_increment);
  e.Q_base_end = propagateCovariance(Q_before, J_delta_delta, J_delta_increment, e.Q);
}

void AugmentedFilter::predict(double t_end_s, const Increment2& u, const Eigen::Matrix3d& Q_u) {
  if (!(t_end_s >= time_s_)) {
    t_end_s = time_s_;  // keeps the ring ordered in time
  }
  const double dt = t_end_s - time_s_;
  if (pending_count_ == pending_.size()) {
    // Keep the newest eighth pending (0.5 s at 125 Hz with 512), longer than an image's delay.
    ++counters_.forced_flushes;
    flushOldest(pending_count_ - pending_count_ / 8);
  }
  Pending& e = pending(pending_count_);
  e.t_end_s = t_end_s;
  e.increment = u;
  e.Q = Q_u;
  // As EKF2: a step in which nothing moved has no unmodelled motion (zero-velocity update).
  const bool moved = u.vector().cwiseAbs().maxCoeff() > 0.0;
  if (config_.acceleration_noise && moved) {
    const Eigen::Vector3d sigma_a = 0.5 * config_.max_acceleration * dt * dt;
    e.Q.diagonal() += sigma_a.cwiseAbs2();
  }
  if (pending_count_ == 0) {
    compound(Pose2(), Eigen::Matrix3d::Zero(), e);
  } else {
    const Pending& before = pending(pending_count_ - 1);
    compound(before.T_base_end, before.Q_base_end, e);
  }
  ++pending_count_;
  time_s_ = t_end_s;
}

std::size_t AugmentedFilter::flushTo(double t_s) {
  if (t_s + kTimeTolerance_s < state_time_s_) {
    ++counters_.flush_behind;
    return 0;
  }
  std::size_t k = 0;
  while (k < pending_count_ && pending(k).t_end_s <= t_s + kTimeTolerance_s) {
    ++k;
  }
  flushOldest(k);
  return k;
}

std::size_t AugmentedFilter::flush() {
  const std::size_t k = pending_count_;
  flushOldest(k);
  return k;
}

void AugmentedFilter::flushOldest(std::size_t k) {
  if (k == 0) {
    return;
  }
  const Pending& last = pending(k - 1);
  applyComposite(last.T_base_end, last.Q_base_end);
  state_time_s_ = last.t_end_s;
  pending_head_ = (pending_head_ + k) % pending_.size();
  pending_count_ -= k;
  // The composites of the rest started at the old state: compound them again from the new one
  // (a few increments for an image's delay).
  Pose2 T_before;
  Eigen::Matrix3d Q_before = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < pending_count_; ++i) {
    Pending& e = pending(i);
    compound(T_before, Q_before, e);
    T_before = e.T_base_end;
    Q_before = e.Q_base_end;
  }
}

void AugmentedFilter::applyComposite(const Pose2& T_start_end, const Eigen::Matrix3d& Q_delta) {
  const Eigen::Index N = dimension();
  Eigen::Matrix3d F_pose;
  Eigen::Matrix3d G_pose;
  const Pose2 next_pose = composePoseWithIncrement(pose_, T_start_end, &F_pose, &G_pose);
  G_.topRows<3>() = G_pose;
  Eigen::Matrix2d F_landmark;  // R(theta)^T, the same for every landmark
  for (std::size_t i = 0; i < landmark_count_; ++i) {
    Eigen::Matrix<double, 2, 3> J_landmark_delta;
    slots_[i].p_platform =
        landmarkAfterIncrement(slots_[i].p_platform, T_start_end, &F_landmark, &J_landmark_delta);
    G_.block<2, 3>(landmarkRow(i), 0) = J_landmark_delta;
  }
  // F is block diagonal (F_pose, then R^T per landmark): F P F^T block by block, rows then
  // columns, with fixed-size products and no N x N temporary.
  for (Eigen::Index c = 0; c < N; ++c) {
    const Eigen::Vector3d pose_part = F_pose * P_.block<3, 1>(0, c);
    P_.block<3, 1>(0, c) = pose_part;
    for (Eigen::Index r = kPoseDim; r < N; r += 2) {
      const Eigen::Vector2d landmark_part = F_landmark * P_.block<2, 1>(r, c);
      P_.block<2, 1>(r, c) = landmark_part;
    }
  }
  for (Eigen::Index r = 0; r < N; ++r) {
    const Eigen::RowVector3d pose_part = P_.block<1, 3>(r, 0) * F_pose.transpose();
    P_.block<1, 3>(r, 0) = pose_part;
    for (Eigen::Index c = kPoseDim; c < N; c += 2) {
      const Eigen::RowVector2d landmark_part = P_.block<1, 2>(r, c) * F_landmark.transpose();
      P_.block<1, 2>(r, c) = landmark_part;
    }
  }
  // The one shared noise Jacobian G: pose and landmarks become correlated through it.
  GQ_.topRows(N).noalias() = G_.topRows(N).lazyProduct(Q_delta);
  P_.topLeftCorner(N, N).noalias() += GQ_.topRows(N).lazyProduct(G_.topRows(N).transpose());
  symmetrise();
  pose_ = next_pose;
}

void AugmentedFilter::symmetrise() {
  const Eigen::Index N = dimension();
  for (Eigen::Index c = 0; c < N; ++c) {
    for (Eigen::Index r = c + 1; r < N; ++r) {
      const double mean = 0.5 * (P_(r, c) + P_(c, r));
      P_(r, c) = mean;
      P_(c, r) = mean;
    }
  }
}

template <int W>
AugmentedUpdate AugmentedFilter::update(Eigen::Index c0, const Eigen::Matrix<double, 2, W>& H_block,
                                        const Eigen::Vector2d& nu, const Eigen::Matrix2d& R) {
  const Eigen::Index N = dimension();
  AugmentedUpdate out;
  out.innovation = nu;
  // P H^T touches W columns of P only; S = H P H^T + R.
  auto PHt = PHt_.topRows(N);
  PHt.noalias() = P_.block(0, c0, N, W).lazyProduct(H_block.transpose());
  Eigen::Matrix2d S = H_block * PHt.template middleRows<W>(c0) + R;
  SmallLdlt<2> ldlt(S);
  if (!ldlt.positive()) {
    ++counters_.degenerate;
    out.outcome = MeasurementOutcome::kDegenerate;
    out.nis = std::numeric_limits<double>::infinity();
    return out;
  }
  out.nis = nu.dot(ldlt.solve(nu));
  if (!(out.nis <= gate_nis_)) {
    ++counters_.gated;
    out.outcome = MeasurementOutcome::kGated;
    return out;
  }
  Eigen::Matrix2d R_used = R;
  if (out.nis > huber_nis_) {
    // Huber: S / w with w = sqrt(huber_nis / NIS), i.e. R' = R + (1 / w - 1) S, so the pull on
    // the state grows as the Mahalanobis distance, not its square.
    const Eigen::Matrix2d added = (std::sqrt(out.nis / huber_nis_) - 1.0) * S;
    R_used += added;
    S += added;
    ldlt = SmallLdlt<2>(S);
    ++counters_.downweighted;
    out.outcome = MeasurementOutcome::kDownweighted;
  }
  // K = P H^T S^-1, row by row through the LDL^T solve (no inverse).
  auto K = K_.topRows(N);
  for (Eigen::Index r = 0; r < N; ++r) {
    const Eigen::Vector2d row = PHt.row(r).transpose();
    K.row(r) = ldlt.solve(row).transpose();
  }
  // Joseph's form (I - K H) P (I - K H)^T + K R K^T, as rank-2 corrections: X = P - K (H P),
  // then X - (X H^T) K^T, then + (K R) K^T. It holds for any gain, the Huber one included.
  auto P = P_.topLeftCorner(N, N);
  P.noalias() -= K.lazyProduct(PHt.transpose());
  auto XHt = XHt_.topRows(N);
  XHt.noalias() = P_.block(0, c0, N, W).lazyProduct(H_block.transpose());
  P.noalias() -= XHt.lazyProduct(K.transpose());
  auto KR = KR_.topRows(N);
  KR.noalias() = K.lazyProduct(R_used);
  P.noalias() += KR.lazyProduct(K.transpose());
  symmetrise();
  // The state moves by K nu: the heading through turnedBy, so it stays wrapped.
  const Eigen::Vector3d dpose = K.template topRows<3>() * nu;
  pose_ = Pose2(pose_.translation() + dpose.head<2>(), pose_.rotation().turnedBy(dpose(2)));
  for (std::size_t i = 0; i < landmark_count_; ++i) {
    slots_[i].p_platform += K.template middleRows<2>(landmarkRow(i)) * nu;
  }
  ++counters_.updates;
  return out;
}

AugmentedUpdate AugmentedFilter::updateLandmark(std::size_t slot, const Eigen::Vector2d& z_platform,
                                                const Eigen::Matrix2d& R_platform) {
  if (slot >= landmark_count_) {
    throw std::out_of_range("augmented filter: updateLandmark of an empty slot");
  }
  const Eigen::Vector2d nu = z_platform - slots_[slot].p_platform;
  const AugmentedUpdate out =
      update<2>(landmarkRow(slot), Eigen::Matrix2d::Identity(), nu, symmetric(R_platform));
  if (out.outcome == MeasurementOutcome::kApplied ||
      out.outcome == MeasurementOutcome::kDownweighted) {
    slots_[slot].last_seen_frame = frame_index_;
  }
  return out;
}

AugmentedUpdate AugmentedFilter::updateMapLandmark(const Eigen::Vector2d& p_world,
                                                   const Eigen::Matrix2d& C_world,
                                                   const Eigen::Vector2d& z_platform,
                                                   const Eigen::Matrix2d& R_platform) {
  Eigen::Matrix<double, 2, 3> H;
  const Eigen::Vector2d h = mapLandmarkInPlatform(pose_, p_world, &H);
  // The map's own error, seen from the platform: R(psi)^T C_world R(psi) = H_p C H_p^T.
  const Eigen::Matrix2d Rt = -H.leftCols<2>();
  const Eigen::Matrix2d R = symmetric(R_platform + Rt * C_world * Rt.transpose());
  return update<3>(0, H, z_platform - h, R);
}

AugmentedUpdate AugmentedFilter::updatePositionFix(const Eigen::Vector2d& z_world,
                                                   const Eigen::Matrix2d& R_world,
                                                   const Eigen::Vector2d& lever_arm_platform) {
  Eigen::Matrix<double, 2, 3> H;
  const Eigen::Vector2d h = predictFix(pose_, lever_arm_platform, &H);
  return update<3>(0, H, z_world - h, symmetric(R_world));
}

std::optional<std::size_t> AugmentedFilter::addLandmark(int id, const Eigen::Vector2d& z_platform,
                                                        const Eigen::Matrix2d& R_platform) {
  if (landmark_count_ == slots_.size()) {
    ++counters_.full;
    return std::nullopt;
  }
  const std::size_t slot = landmark_count_;
  const Eigen::Index k = landmarkRow(slot);
  // Robocentric: the landmark's state is what the camera measured, whose error is the camera's
  // alone, independent of the pose's and of the other landmarks' errors.
  P_.block(k, 0, 2, k).setZero();
  P_.block(0, k, k, 2).setZero();
  P_.block<2, 2>(k, k) = symmetric(R_platform);
  slots_[slot] = {id, z_platform, frame_index_};
  ++landmark_count_;
  ++counters_.added;
  return slot;
}

std::optional<std::size_t> AugmentedFilter::addMappedLandmark(int id,
                                                              const Eigen::Vector2d& p_world,
                                                              const Eigen::Matrix2d& C_world) {
  if (landmark_count_ == slots_.size()) {
    ++counters_.full;
    return std::nullopt;
  }
  const std::size_t slot = landmark_count_;
  const Eigen::Index k = landmarkRow(slot);  // = the current dimension
  Eigen::Matrix<double, 2, 3> J;
  const Eigen::Vector2d l = mapLandmarkInPlatform(pose_, p_world, &J);
  const Eigen::Matrix2d R_platform_world = pose_.rotation().inverse().matrix();
  // The new rows are J times the pose's rows: correlated with everything the pose is.
  P_.block(k, 0, 2, k).noalias() = J * P_.block(0, 0, 3, k);
  P_.block(0, k, k, 2) = P_.block(k, 0, 2, k).transpose();
  const Eigen::Matrix2d P_ll = J * P_.topLeftCorner<3, 3>() * J.transpose() +
                               R_platform_world * C_world * R_platform_world.transpose();
  P_.block<2, 2>(k, k) = symmetric(P_ll);
  slots_[slot] = {id, l, frame_index_};
  ++landmark_count_;
  ++counters_.added;
  return slot;
}

std::optional<std::size_t> AugmentedFilter::findLandmark(int id) const {
  if (id < 0) {
    return std::nullopt;
  }
  for (std::size_t i = 0; i < landmark_count_; ++i) {
    if (slots_[i].id == id) {
      return i;
    }
  }
  return std::nullopt;
}

void AugmentedFilter::removeLandmark(std::size_t slot) {
  if (slot >= landmark_count_) {
    throw std::out_of_range("augmented filter: removeLandmark of an empty slot");
  }
  // Marginalising a Gaussian is dropping its rows and columns; the rest moves up by two, in
  // place (scalar loops, forward: the source always lies after the destination).
  const Eigen::Index N = dimension();
  const Eigen::Index k = landmarkRow(slot);
  for (Eigen::Index c = k; c + 2 < N; ++c) {
    for (Eigen::Index r = 0; r < N; ++r) {
      P_(r, c) = P_(r, c + 2);
    }
  }
  for (Eigen::Index c = 0; c + 2 < N; ++c) {
    for (Eigen::Index r = k; r + 2 < N; ++r) {
      P_(r, c) = P_(r + 2, c);
    }
  }
  P_.block(N - 2, 0, 2, N).setZero();
  P_.block(0, N - 2, N, 2).setZero();
  for (std::size_t i = slot; i + 1 < landmark_count_; ++i) {
    slots_[i] = slots_[i + 1];
  }
  --landmark_count_;
  ++counters_.removed;
}

std::size_t AugmentedFilter::removeStale(std::uint64_t frame_index,
                                         std::uint64_t max_missed_frames) {
  std::size_t removed = 0;
  for (std::size_t i = landmark_count_; i-- > 0;) {  // from the top: lower slots stay put
    const std::uint64_t seen = slots_[i].last_seen_frame;
    if (frame_index > seen && frame_index - seen > max_missed_frames) {
      removeLandmark(i);
      ++removed;
    }
  }
  return removed;
}

Pose2 AugmentedFilter::pose() const {
  if (pending_count_ == 0) {
    return pose_;
  }
  return composePoseWithIncrement(pose_, pending(pending_count_ - 1).T_base_end);
}

Eigen::Matrix3d AugmentedFilter::poseCovariance() const {
  const Eigen::Matrix3d P_pose = P_.topLeftCorner<3, 3>();
  if (pending_count_ == 0) {
    return P_pose;
  }
  const Pending& last = pending(pending_count_ - 1);
  Eigen::Matrix3d F;
  Eigen::Matrix3d G;
  composePoseWithIncrement(pose_, last.T_base_end, &F, &G);
  const Eigen::Matrix3d C = F * P_pose * F.transpose() + G * last.Q_base_end * G.transpose();
  return 0.5 * (C + C.transpose());
}

AugmentedLandmark AugmentedFilter::landmark(std::size_t slot) const {
  if (slot >= landmark_count_) {
    throw std::out_of_range("augmented filter: landmark of an empty slot");
  }
  const Eigen::Index k = landmarkRow(slot);
  return {slots_[slot].id, slots_[slot].p_platform, P_.block<2, 2>(k, k),
          slots_[slot].last_seen_frame};
}

}  // namespace omniloc
