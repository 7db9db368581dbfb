#pragma once
// The augmented EKF of thesis 5.9 (5.8.1-5.8.3 are the project's design): the world pose of the
// platform and the positions of the tracked landmarks in the platform frame, with deferred
// propagation of the covariance and a fixed-lag window for images exposed before they arrive.
// docs/augmented-filter.md derives every block.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "omniloc/filters/absolute_filter.hpp"
#include "omniloc/geometry/increment2.hpp"
#include "omniloc/odometry/odometry_model.hpp"

namespace omniloc {

struct AugmentedFilterConfig {
  /// Landmarks the state can hold at once: the state has 3 + 2 max_landmarks rows.
  std::size_t max_landmarks = 20;
  /// Increments kept pending (not yet applied to the full covariance): 512 at 125 Hz is 4 s.
  /// When the ring is full the oldest seven eighths are applied (counted as forced_flushes).
  std::size_t pending_capacity = 512;
  /// Landmark, map and fix updates whose NIS exceeds the chi-square quantile (2 dof) at this
  /// probability are gated.
  double gate_probability = 0.9999;
  /// Huber weighting on the Mahalanobis distance: beyond NIS = 2 huber_k^2 the innovation
  /// covariance is S / w, w = sqrt(2 huber_k^2 / NIS) (as RangeBearingSensor). Infinity: off.
  double huber_k = 2.0;
  /// As EKF2's (AbsoluteFilterConfig): sigma_a = a_max dt^2 / 2 per increment axis
  /// [m/s^2, m/s^2, rad/s^2] is added to each moving increment's covariance.
  Eigen::Vector3d max_acceleration{0.5, 0.5, 0.5};
  bool acceleration_noise = true;

  /// Throws std::invalid_argument naming the field when a parameter is out of range.
  void validate() const;
};

/// What a landmark, map or fix update did (kApplied, kDownweighted, kGated or kDegenerate).
struct AugmentedUpdate {
  MeasurementOutcome outcome = MeasurementOutcome::kApplied;
  double nis = 0.0;  ///< with the innovation covariance before any Huber inflation
  Eigen::Vector2d innovation = Eigen::Vector2d::Zero();
};

/// One tracked landmark, at the filter's stateTime().
struct AugmentedLandmark {
  int id = -1;  ///< the map's id, or -1 for a landmark not on the map
  Eigen::Vector2d p_platform = Eigen::Vector2d::Zero();  ///< [m], platform frame
  Eigen::Matrix2d C_platform = Eigen::Matrix2d::Zero();  ///< [m^2]
  std::uint64_t last_seen_frame = 0;  ///< frame index (setFrameIndex) of its last accepted use
};

struct AugmentedFilterCounters {
  std::uint64_t updates = 0;       ///< accepted updates of any kind (downweighted included)
  std::uint64_t downweighted = 0;  ///< of those, with R inflated by the Huber weight
  std::uint64_t gated = 0;
  std::uint64_t degenerate = 0;  ///< innovation covariance not positive definite
  std::uint64_t added = 0;
  std::uint64_t removed = 0;
  std::uint64_t full = 0;            ///< addLandmark refused: no free slot
  std::uint64_t forced_flushes = 0;  ///< the pending ring overflowed
  std::uint64_t flush_behind = 0;    ///< flushTo(t) with t before stateTime()
};

// The time update's building blocks, exposed for their tests and for the docs. A composite
// increment T_start_end (the platform at the end of the pending interval seen from its start) is
// parametrised as (t_x, t_y, theta): its translation [m] and heading [rad].

/// T_world_end = T_world_start * T_start_end, with the Jacobians with respect to the start pose
/// (x, y, psi) (I but for the heading column (-(R t)_y, (R t)_x, 1)) and to (t_x, t_y, theta)
/// (blockdiag(R(psi), 1)).
Pose2 composePoseWithIncrement(const Pose2& T_world_start, const Pose2& T_start_end,
                               Eigen::Matrix3d* J_pose_pose = nullptr,
                               Eigen::Matrix3d* J_pose_delta = nullptr);

/// p_end = T_start_end^-1 * p_start = R(theta)^T (p_start - t), a static point seen from the
/// platform after the motion, with the Jacobians with respect to p_start (R(theta)^T) and to
/// (t_x, t_y, theta) ([-R(theta)^T, (p_end_y, -p_end_x)]).
Eigen::Vector2d landmarkAfterIncrement(const Eigen::Vector2d& p_start_platform,
                                       const Pose2& T_start_end,
                                       Eigen::Matrix2d* J_landmark_landmark = nullptr,
                                       Eigen::Matrix<double, 2, 3>* J_landmark_delta = nullptr);

/// h = R(psi)^T (p_world - p): a landmark at a known world position seen from the platform,
/// with the Jacobian with respect to the pose (x, y, psi): [-R(psi)^T, (h_y, -h_x)].
Eigen::Vector2d mapLandmarkInPlatform(const Pose2& T_world_platform, const Eigen::Vector2d& p_world,
                                      Eigen::Matrix<double, 2, 3>* J_h_pose = nullptr);

/// The augmented EKF: x = [x, y, psi, l_1 .. l_n], the world pose of the platform [m, m, rad]
/// and each landmark's position in the platform frame [m], with the full covariance P.
///
/// Time update (5.8.1): pose as EKF2, each landmark l <- R(dpsi)^T (l - dp), the increment's
/// noise entering both through one shared G. It is deferred: predict() only compounds the
/// increment into a pending composite T_start_end with its 3 x 3 covariance (O(1)), and the
/// full P <- F P F^T + G Q G^T of the composite is applied when flushTo() is called (O(n^2)),
/// which to first order (in fact to rounding) equals applying the increments one by one.
///
/// Fixed lag: the pending increments are kept in a ring with their end times. flushTo(t_s)
/// applies those ending at or before t_s (a camera's exposure time) and keeps the later ones
/// pending, so a measurement exposed at t_s is applied at the state of that time and carried
/// to now by the increments after it. Everything that reads or changes the state (landmark(),
/// covariance(), the updates, addLandmark, removeLandmark) acts at stateTime(), the end of the
/// last applied increment; pose() and poseCovariance() are that state composed with every
/// pending increment, the estimate now.
///
/// Memory is allocated in the constructor; nothing after it (predict, flushTo, the updates,
/// addLandmark, removeLandmark, removeStale) allocates.
class AugmentedFilter {
 public:
  explicit AugmentedFilter(const AugmentedFilterConfig& config);

  /// Starts the filter at t_s with this pose and covariance and no landmarks; clears the
  /// pending increments and the counters.
  void initialise(double t_s, const Pose2& T_world_platform, const Eigen::Matrix3d& P_pose);

  /// Time update to t_end_s (>= time(); an earlier time is taken as time()) by the platform
  /// increment u over (time(), t_end_s] with covariance Q_u of (dPx, dPy, dpsi). O(1).
  void predict(double t_end_s, const Increment2& u, const Eigen::Matrix3d& Q_u);
  void predict(double t_end_s, const OdometryIncrement& increment) {
    predict(t_end_s, increment.increment, increment.covariance);
  }

  /// Applies the pending increments that end at or before t_s (within 1 ns) to the full state;
  /// the later ones stay pending. Returns how many were applied. A t_s before stateTime() applies
  /// none and is counted (flush_behind): a measurement of that time can then only be applied
  /// at the later state.
  std::size_t flushTo(double t_s);
  /// Applies every pending increment.
  std::size_t flush();

  /// Relative landmark update (5.8.2) at stateTime(): z = l_slot + noise, R_platform its
  /// covariance [m^2] (the triangulated point's, rotated into the platform frame).
  AugmentedUpdate updateLandmark(std::size_t slot, const Eigen::Vector2d& z_platform,
                                 const Eigen::Matrix2d& R_platform);
  /// A landmark whose world position p_world (covariance C_world) is known, seen at
  /// z_platform: z = R(psi)^T (p_world - p) + noise, over the pose only.
  AugmentedUpdate updateMapLandmark(const Eigen::Vector2d& p_world, const Eigen::Matrix2d& C_world,
                                    const Eigen::Vector2d& z_platform,
                                    const Eigen::Matrix2d& R_platform);
  /// A world-frame position fix of a sensor at lever_arm_platform: z = p + R(psi) l + noise.
  AugmentedUpdate updatePositionFix(const Eigen::Vector2d& z_world, const Eigen::Matrix2d& R_world,
                                    const Eigen::Vector2d& lever_arm_platform);

  /// Enters a landmark on first sight (5.8.3) at stateTime(): l = z, covariance R, no
  /// cross-covariance (docs/augmented-filter.md says why that is exact here). Returns its slot,
  /// or nullopt when every slot is taken (counted as full).
  std::optional<std::size_t> addLandmark(int id, const Eigen::Vector2d& z_platform,
                                         const Eigen::Matrix2d& R_platform);
  /// The slot of the landmark with this map id (ids < 0 are never found).
  /// Enters a landmark whose world position p_world (covariance C_world [m^2]) is known from a
  /// map: l = R(psi)^T (p_world - p), correlated with the pose through its Jacobian J
  /// (P_lx = J P_px, P_ll = J P_pp J^T + R^T C_world R). A later updateLandmark then corrects
  /// the pose against the map, once. Returns its slot, or nullopt when full.
  std::optional<std::size_t> addMappedLandmark(int id, const Eigen::Vector2d& p_world,
                                               const Eigen::Matrix2d& C_world);
  std::optional<std::size_t> findLandmark(int id) const;
  /// Marginalises the landmark out: its rows and columns are dropped and the later slots move
  /// down by one (order kept), O(n^2). Slots of other landmarks above it change: look them up
  /// again by id.
  void removeLandmark(std::size_t slot);
  /// The frame index stamped on landmarks added or updated (accepted) from now on.
  void setFrameIndex(std::uint64_t frame_index) { frame_index_ = frame_index; }
  /// Removes every landmark last seen more than max_missed_frames before frame_index. Returns
  /// how many.
  std::size_t removeStale(std::uint64_t frame_index, std::uint64_t max_missed_frames);

  /// The estimate now: the state at stateTime() composed with every pending increment. O(1).
  Pose2 pose() const;
  Eigen::Matrix3d poseCovariance() const;

  /// The state at stateTime() (pending increments not applied).
  const Pose2& flushedPose() const { return pose_; }
  /// The full (3 + 2n)^2 covariance at stateTime().
  Eigen::Block<const Eigen::MatrixXd> covariance() const {
    return P_.topLeftCorner(dimension(), dimension());
  }
  AugmentedLandmark landmark(std::size_t slot) const;

  double time() const { return time_s_; }             ///< end of the newest increment
  double stateTime() const { return state_time_s_; }  ///< end of the newest applied increment
  std::size_t pendingCount() const { return pending_count_; }
  std::size_t landmarkCount() const { return landmark_count_; }
  std::size_t capacity() const { return config_.max_landmarks; }
  Eigen::Index dimension() const { return 3 + 2 * static_cast<Eigen::Index>(landmark_count_); }
  const AugmentedFilterCounters& counters() const { return counters_; }
  const AugmentedFilterConfig& config() const { return config_; }
  double gateNis() const { return gate_nis_; }

 private:
  /// One pending increment, with the composite of all pending increments through it.
  struct Pending {
    double t_end_s = 0.0;
    Increment2 increment;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();  ///< with the acceleration term
    Pose2 T_base_end;  ///< T_state_end: from stateTime() through this increment
    Eigen::Matrix3d Q_base_end = Eigen::Matrix3d::Zero();  ///< of (t_x, t_y, theta)
  };
  struct Slot {
    int id = -1;
    Eigen::Vector2d p_platform = Eigen::Vector2d::Zero();
    std::uint64_t last_seen_frame = 0;
  };

  Pending& pending(std::size_t i) { return pending_[(pending_head_ + i) % pending_.size()]; }
  const Pending& pending(std::size_t i) const {
    return pending_[(pending_head_ + i) % pending_.size()];
  }
  /// Appends e's composite after `before` (the composite through the previous entry).
  static void compound(const Pose2& T_before, const Eigen::Matrix3d& Q_before, Pending& e);
  /// Applies the oldest k pending increments and re-bases the rest on the new state.
  void flushOldest(std::size_t k);
  /// P <- F P F^T + G Q G^T and the mean, for the composite T_start_end with covariance Q.
  void applyComposite(const Pose2& T_start_end, const Eigen::Matrix3d& Q_delta);
  /// The EKF update for H nonzero only in columns c0 .. c0 + W - 1 (block H_block): gate,
  /// Huber, gain by LDL^T, Joseph form, all in O(N^2) with the workspaces.
  template <int W>
  AugmentedUpdate update(Eigen::Index c0, const Eigen::Matrix<double, 2, W>& H_block,
                         const Eigen::Vector2d& nu, const Eigen::Matrix2d& R);
  void symmetrise();

  AugmentedFilterConfig config_;
  double gate_nis_;
  double huber_nis_;

  Pose2 pose_;  ///< at stateTime()
  std::vector<Slot> slots_;
  std::size_t landmark_count_ = 0;
  Eigen::MatrixXd P_;  ///< (3 + 2 capacity)^2; the top-left dimension()^2 is in use

  std::vector<Pending> pending_;
  std::size_t pending_head_ = 0;
  std::size_t pending_count_ = 0;
  double time_s_ = 0.0;
  double state_time_s_ = 0.0;
  std::uint64_t frame_index_ = 0;

  // Workspaces sized at construction, used through topRows(dimension()).
  Eigen::Matrix<double, Eigen::Dynamic, 3> G_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> GQ_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> PHt_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> K_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> XHt_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> KR_;

  AugmentedFilterCounters counters_;
};

}  // namespace omniloc
