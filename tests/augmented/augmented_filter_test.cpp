// The augmented EKF: its Jacobians, deferred propagation against step-by-step propagation, the
// fixed-lag window, landmark entry and removal, the gate and Huber weighting, and the map and fix
// updates against a dense textbook EKF.

#include "omniloc/filters/augmented_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "augmented/dense_reference.hpp"
#include "omniloc/filters/measurement_model.hpp"
#include "omniloc/odometry/pose_propagation.hpp"
#include "support/numerical_jacobian.hpp"

namespace omniloc {
namespace {

using testing::DenseAugmented;
using testing::denseOf;
using testing::matricesNear;
using testing::numericalJacobian;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kDt = 0.008;  // 125 Hz

/// A varied, curving increment sequence with covariances of an odometry's size.
Increment2 incrementAt(int k) {
  return {0.0024 + 0.0004 * std::sin(0.1 * k), 0.0003 * std::cos(0.07 * k),
          0.004 * std::sin(0.05 * k) + 0.001};
}
Eigen::Matrix3d covarianceAt(int k) {
  Eigen::Matrix3d Q;
  const double s = 1.0 + 0.3 * std::sin(0.2 * k);
  Q << 4e-8 * s, 1e-9, 2e-9,  //
      1e-9, 1e-8 * s, -1e-9,  //
      2e-9, -1e-9, 9e-8 * s;
  return Q;
}

AugmentedFilterConfig quietConfig() {
  AugmentedFilterConfig c;
  c.acceleration_noise = false;  // so that Q is exactly what a test passes
  return c;
}

/// A filter with three landmarks and a correlated covariance: entered, moved, updated.
AugmentedFilter correlatedFilter(const AugmentedFilterConfig& config) {
  AugmentedFilter f(config);
  Eigen::Matrix3d P0 = Eigen::Vector3d(1e-4, 2e-4, 1e-5).asDiagonal();
  P0(0, 1) = P0(1, 0) = 5e-5;
  f.initialise(0.0, Pose2(1.0, -0.5, 0.4), P0);
  const Eigen::Matrix2d R = Eigen::Vector2d(1e-4, 4e-4).asDiagonal();
  f.addLandmark(1, {2.0, 0.5}, R);
  f.addLandmark(2, {1.5, -1.0}, R);
  f.addLandmark(-1, {3.0, 1.5}, R);
  for (int k = 1; k <= 30; ++k) {
    f.predict(k * kDt, incrementAt(k), covarianceAt(k));
  }
  f.flush();
  f.updateLandmark(0, f.landmark(0).p_platform + Eigen::Vector2d(0.004, -0.003), R);
  f.updateLandmark(2, f.landmark(2).p_platform + Eigen::Vector2d(-0.002, 0.005), R);
  return f;
}

double maxAbs(const Eigen::MatrixXd& A) {
  return A.cwiseAbs().maxCoeff();
}

::testing::AssertionResult symmetricPsd(const Eigen::MatrixXd& P) {
  const double scale = maxAbs(P);
  if (!matricesNear(P, P.transpose(), 0.0)) {
    return ::testing::AssertionFailure() << "not symmetric";
  }
  const double min_eigenvalue =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff();
  if (min_eigenvalue < -100.0 * kEps * scale) {
    return ::testing::AssertionFailure() << "smallest eigenvalue " << min_eigenvalue;
  }
  return ::testing::AssertionSuccess();
}

// --- Jacobians of the time update ---------------------------------------------------------

TEST(AugmentedJacobians, PoseWithCompositeIncrement) {
  const Pose2 start(1.0, -2.0, 2.9);  // near pi: the sum wraps
  const Eigen::Vector3d delta(0.3, -0.1, 0.6);
  Eigen::Matrix3d J_pose_pose;
  Eigen::Matrix3d J_pose_delta;
  composePoseWithIncrement(start, Pose2(delta.x(), delta.y(), delta.z()), &J_pose_pose,
                           &J_pose_delta);
  const auto wrapped = [&](const Pose2& T) {
    Eigen::Vector3d v = T.vector();
    v(2) = angleDifference(v(2), (start * Pose2(delta.x(), delta.y(), delta.z())).heading());
    return v;
  };
  const Eigen::Matrix3d num_pose = numericalJacobian<3, 3>(
      [&](const Eigen::Vector3d& s) {
        return wrapped(composePoseWithIncrement(Pose2(s.x(), s.y(), s.z()),
                                                Pose2(delta.x(), delta.y(), delta.z())));
      },
      start.vector());
  const Eigen::Matrix3d num_delta = numericalJacobian<3, 3>(
      [&](const Eigen::Vector3d& d) {
        return wrapped(composePoseWithIncrement(start, Pose2(d.x(), d.y(), d.z())));
      },
      delta);
  EXPECT_TRUE(matricesNear(J_pose_pose, num_pose, 1e-8));
  EXPECT_TRUE(matricesNear(J_pose_delta, num_delta, 1e-8));
}

TEST(AugmentedJacobians, LandmarkWithCompositeIncrement) {
  const Eigen::Vector2d p(2.0, -0.7);
  for (double theta : {0.0, 1e-8, 0.4, -3.1}) {
    const Eigen::Vector3d delta(0.25, 0.05, theta);
    Eigen::Matrix2d J_l_l;
    Eigen::Matrix<double, 2, 3> J_l_delta;
    landmarkAfterIncrement(p, Pose2(delta.x(), delta.y(), delta.z()), &J_l_l, &J_l_delta);
    const Eigen::Matrix2d num_l = numericalJacobian<2, 2>(
        [&](const Eigen::Vector2d& q) {
          return landmarkAfterIncrement(q, Pose2(delta.x(), delta.y(), delta.z()));
        },
        p);
    const Eigen::Matrix<double, 2, 3> num_delta = numericalJacobian<2, 3>(
        [&](const Eigen::Vector3d& d) {
          return landmarkAfterIncrement(p, Pose2(d.x(), d.y(), d.z()));
        },
        delta);
    EXPECT_TRUE(matricesNear(J_l_l, num_l, 1e-9)) << theta;
    EXPECT_TRUE(matricesNear(J_l_delta, num_delta, 1e-8)) << theta;
  }
}

TEST(AugmentedJacobians, LandmarkWithPlatformIncrement) {
  // Through the compounding: d l' / d u = J_l_delta * d exp(u) / d u, u the increment
  // (dPx, dPy, dpsi), checked against l' = R(dpsi)^T (l - exp(u).t) differenced in u directly.
  const Eigen::Vector2d p(1.2, 0.4);
  for (double dpsi : {0.0, 1e-8, 0.05, 1.5}) {
    const Eigen::Vector3d u(0.02, -0.004, dpsi);
    Eigen::Matrix3d J_delta_u;
    const Pose2 delta = propagatePose(Pose2(), Increment2::fromVector(u), nullptr, &J_delta_u);
    Eigen::Matrix<double, 2, 3> J_l_delta;
    landmarkAfterIncrement(p, delta, nullptr, &J_l_delta);
    const Eigen::Matrix<double, 2, 3> num = numericalJacobian<2, 3>(
        [&](const Eigen::Vector3d& v) {
          const Pose2 T = exp(Increment2::fromVector(v));
          return Eigen::Vector2d(T.rotation().inverse() * (p - T.translation()));
        },
        u);
    EXPECT_TRUE(matricesNear(J_l_delta * J_delta_u, num, 1e-8)) << dpsi;
  }
}

TEST(AugmentedJacobians, MapLandmarkInPlatform) {
  const Pose2 T(1.0, 2.0, -2.0);
  const Eigen::Vector2d p_world(4.0, 0.5);
  Eigen::Matrix<double, 2, 3> H;
  const Eigen::Vector2d h = mapLandmarkInPlatform(T, p_world, &H);
  EXPECT_TRUE(matricesNear(T * h, p_world, 1e-12));
  const Eigen::Matrix<double, 2, 3> num = numericalJacobian<2, 3>(
      [&](const Eigen::Vector3d& s) {
        return mapLandmarkInPlatform(Pose2(s.x(), s.y(), s.z()), p_world);
      },
      T.vector());
  EXPECT_TRUE(matricesNear(H, num, 1e-8));
}

TEST(AugmentedJacobians, OneFilterStepMatchesTheNumericalFAndG) {
  // The whole time update, x' = f(x, u) on [pose, 3 landmarks], differenced numerically; the
  // filter's P after one predict and a flush must be F P F^T + G Q G^T.
  AugmentedFilter f = correlatedFilter(quietConfig());
  const DenseAugmented before = denseOf(f);
  const Eigen::Vector3d u(0.01, 0.002, 0.03);
  const Eigen::Matrix3d Q = covarianceAt(7);
  using Vector9d = Eigen::Matrix<double, 9, 1>;
  const auto step = [](const Vector9d& x, const Eigen::Vector3d& inc) {
    const Increment2 u2 = Increment2::fromVector(inc);
    Vector9d next;
    next.head<3>() = propagatePose(Pose2(x(0), x(1), x(2)), u2).vector();
    const Pose2 T = exp(u2);
    for (int i = 0; i < 3; ++i) {
      next.segment<2>(3 + 2 * i) =
          T.rotation().inverse() * (x.segment<2>(3 + 2 * i) - T.translation());
    }
    return next;
  };
  const Vector9d x0 = before.x;
  const Eigen::Matrix<double, 9, 9> F =
      numericalJacobian<9, 9>([&](const Vector9d& x) { return step(x, u); }, x0);
  const Eigen::Matrix<double, 9, 3> G =
      numericalJacobian<9, 3>([&](const Eigen::Vector3d& v) { return step(x0, v); }, u);
  f.predict(f.time() + kDt, Increment2::fromVector(u), Q);
  ASSERT_EQ(f.flush(), 1u);
  const DenseAugmented after = denseOf(f);
  EXPECT_TRUE(matricesNear(after.x, step(x0, u), 1e-14));
  const Eigen::MatrixXd expected = F * before.P * F.transpose() + G * Q * G.transpose();
  // Central differences at step 1e-6 on functions with curvature ~1: error ~1e-12 relative.
  EXPECT_TRUE(matricesNear(after.P, expected, 1e-9 * maxAbs(expected)));
}

// --- Deferred propagation -----------------------------------------------------------------

TEST(AugmentedFilter, LazyPredictsThenFlushEqualStepByStepPropagation) {
  // Compounding gives the composite's exact Jacobians (the chain rule over the increments, all
  // evaluated at the same means as step-by-step propagation), so the two covariances are the
  // same function of the same numbers and differ by rounding only: a few ulps per step, relative
  // to the largest entry. 300 steps with 64 eps per step is a bound; first-order-only agreement
  // would show as 1e-6-size differences instead.
  AugmentedFilterConfig config;  // with the acceleration noise
  AugmentedFilter f = correlatedFilter(config);
  DenseAugmented reference = denseOf(f);
  constexpr int kSteps = 300;
  double t = f.time();
  for (int k = 1; k <= kSteps; ++k) {
    t += kDt;
    f.predict(t, incrementAt(k + 40), covarianceAt(k));
    Eigen::Matrix3d Q = covarianceAt(k);
    Q.diagonal() += (0.5 * config.max_acceleration * kDt * kDt).cwiseAbs2();
    reference.predict(incrementAt(k + 40), Q);
  }
  EXPECT_EQ(f.pendingCount(), static_cast<std::size_t>(kSteps));
  // The output now, O(1), before any flush: the pose block of the step-by-step reference.
  const double P_tolerance = kSteps * 64.0 * kEps * maxAbs(reference.P);
  const double x_tolerance = kSteps * 16.0 * kEps * maxAbs(reference.x);
  EXPECT_TRUE(matricesNear(f.pose().vector(), reference.x.head<3>(), x_tolerance));
  EXPECT_TRUE(matricesNear(f.poseCovariance(), reference.P.topLeftCorner<3, 3>(), P_tolerance));
  ASSERT_EQ(f.flush(), static_cast<std::size_t>(kSteps));
  const DenseAugmented lazy = denseOf(f);
  EXPECT_TRUE(matricesNear(lazy.x, reference.x, x_tolerance));
  EXPECT_TRUE(matricesNear(lazy.P, reference.P, P_tolerance));
  EXPECT_TRUE(symmetricPsd(lazy.P));
  // Pose and landmarks are now correlated through the shared noise Jacobian.
  EXPECT_GT((lazy.P.block<3, 6>(0, 3).cwiseAbs().maxCoeff()), 1e-8);
}

TEST(AugmentedFilter, PoseOutputEqualsEkf2WithoutMeasurements) {
  // With no landmark information the augmented pose is EKF2's dead reckoning, acceleration
  // noise included.
  AbsoluteFilterConfig ekf2_config;
  const Eigen::Matrix3d P0 = Eigen::Vector3d(1e-4, 1e-4, 1e-5).asDiagonal();
  AbsoluteFilter ekf2(ekf2_config, 0.0, Pose2(0.5, 0.5, 1.0), P0);
  AugmentedFilter f{AugmentedFilterConfig{}};
  f.initialise(0.0, Pose2(0.5, 0.5, 1.0), P0);
  f.addLandmark(3, {1.0, 1.0}, Eigen::Matrix2d::Identity() * 1e-4);
  for (int k = 1; k <= 200; ++k) {
    OdometryIncrement inc;
    inc.increment = incrementAt(k);
    inc.covariance = covarianceAt(k);
    ekf2.predict(k * kDt, inc);
    f.predict(k * kDt, inc);
  }
  EXPECT_TRUE(matricesNear(f.pose().vector(), ekf2.pose().vector(), 1e-12));
  EXPECT_TRUE(matricesNear(f.poseCovariance(), ekf2.covariance(), 1e-14));
}

TEST(AugmentedFilter, FlushToAppliesOnlyTheIncrementsUpToTheExposure) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  std::vector<DenseAugmented> reference{denseOf(f)};
  const double t0 = f.time();
  for (int k = 1; k <= 20; ++k) {
    f.predict(t0 + k * kDt, incrementAt(k), covarianceAt(k));
    reference.push_back(reference.back());
    reference.back().predict(incrementAt(k), covarianceAt(k));
  }
  // An image exposed at step 12.4 (between odometry samples): steps 1..12 are applied.
  ASSERT_EQ(f.flushTo(t0 + 12.4 * kDt), 12u);
  EXPECT_DOUBLE_EQ(f.stateTime(), t0 + 12 * kDt);
  EXPECT_DOUBLE_EQ(f.time(), t0 + 20 * kDt);
  EXPECT_EQ(f.pendingCount(), 8u);
  const double tol = 1e-13;
  EXPECT_TRUE(matricesNear(denseOf(f).x, reference[12].x, tol));
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference[12].P, tol * maxAbs(reference[12].P)));
  // The output is still the estimate now, through the 8 pending increments.
  EXPECT_TRUE(matricesNear(f.pose().vector(), reference[20].x.head<3>(), tol));
  EXPECT_TRUE(matricesNear(f.poseCovariance(), reference[20].P.topLeftCorner<3, 3>(),
                           tol * maxAbs(reference[20].P)));
  // An exposure exactly at a step's end time applies that step; one already passed, none.
  EXPECT_EQ(f.flushTo(t0 + 15 * kDt), 3u);
  EXPECT_EQ(f.flushTo(t0 + 10 * kDt), 0u);
  EXPECT_EQ(f.counters().flush_behind, 1u);
  EXPECT_EQ(f.flush(), 5u);
  EXPECT_TRUE(matricesNear(denseOf(f).x, reference[20].x, tol));
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference[20].P, tol * maxAbs(reference[20].P)));
}

TEST(AugmentedFilter, AMeasurementAtTheExposureIsCarriedToNowByTheLaterIncrements) {
  // flushTo(exposure), update, and the output now equals the dense filter updated at the
  // exposure and then propagated: the fixed-lag scheme, exact for a known delay.
  AugmentedFilter f = correlatedFilter(quietConfig());
  DenseAugmented reference = denseOf(f);
  const double t0 = f.time();
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 2e-4;
  for (int k = 1; k <= 20; ++k) {
    f.predict(t0 + k * kDt, incrementAt(k), covarianceAt(k));
  }
  for (int k = 1; k <= 11; ++k) {
    reference.predict(incrementAt(k), covarianceAt(k));
  }
  const Eigen::Vector2d z = reference.x.segment<2>(3) + Eigen::Vector2d(0.004, -0.003);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, reference.x.size());
  H.block<2, 2>(0, 3).setIdentity();
  reference.update(z - reference.x.segment<2>(3), H, R);
  for (int k = 12; k <= 20; ++k) {
    reference.predict(incrementAt(k), covarianceAt(k));
  }
  f.flushTo(t0 + 11 * kDt);
  ASSERT_EQ(f.updateLandmark(0, z, R).outcome, MeasurementOutcome::kApplied);
  EXPECT_TRUE(matricesNear(f.pose().vector(), reference.x.head<3>(), 1e-12));
  EXPECT_TRUE(matricesNear(f.poseCovariance(), reference.P.topLeftCorner<3, 3>(),
                           1e-11 * maxAbs(reference.P)));
  f.flush();
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference.P, 1e-11 * maxAbs(reference.P)));
}

TEST(AugmentedFilter, AFullPendingRingFlushesItsOldestPartAndStaysExact) {
  AugmentedFilterConfig config = quietConfig();
  config.pending_capacity = 16;
  AugmentedFilter f = correlatedFilter(config);
  DenseAugmented reference = denseOf(f);
  const double t0 = f.time();
  const std::uint64_t forced_before = f.counters().forced_flushes;  // correlatedFilter's own
  for (int k = 1; k <= 40; ++k) {
    f.predict(t0 + k * kDt, incrementAt(k), covarianceAt(k));
    reference.predict(incrementAt(k), covarianceAt(k));
  }
  // At the 17th (14 applied, 2 kept) and the 31st.
  EXPECT_EQ(f.counters().forced_flushes - forced_before, 2u);
  EXPECT_EQ(f.pendingCount(), 12u);
  EXPECT_TRUE(matricesNear(f.pose().vector(), reference.x.head<3>(), 1e-13));
  f.flush();
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference.P, 1e-12 * maxAbs(reference.P)));
}

// --- Landmark entry and removal -----------------------------------------------------------

TEST(AugmentedFilter, AddEntersTheSightingWithItsCovarianceAndNoCrossTerms) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  const Eigen::MatrixXd P_before = f.covariance();
  Eigen::Matrix2d R;
  R << 3e-4, 1e-4, 1e-4, 5e-4;
  const std::optional<std::size_t> slot = f.addLandmark(7, {4.0, -2.0}, R);
  ASSERT_TRUE(slot.has_value());
  EXPECT_EQ(*slot, 3u);
  EXPECT_EQ(f.findLandmark(7), slot);
  EXPECT_FALSE(f.findLandmark(-1).has_value());  // unmapped landmarks have no id to find
  const Eigen::MatrixXd P = f.covariance();
  EXPECT_TRUE(matricesNear(P.topLeftCorner(9, 9), P_before, 0.0));
  EXPECT_TRUE(matricesNear(P.block(9, 0, 2, 9), Eigen::MatrixXd::Zero(2, 9), 0.0));
  EXPECT_TRUE(matricesNear(P.block<2, 2>(9, 9), R, 0.0));
  EXPECT_TRUE(matricesNear(f.landmark(3).p_platform, Eigen::Vector2d(4.0, -2.0), 0.0));
  EXPECT_TRUE(symmetricPsd(P));
  EXPECT_EQ(f.counters().added, 4u);
}

TEST(AugmentedFilter, RemoveMarginalisesAndKeepsTheOtherBlocksPacked) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  f.addLandmark(9, {0.5, 2.5}, Eigen::Matrix2d::Identity() * 1e-4);
  for (int k = 1; k <= 10; ++k) {
    f.predict(f.time() + kDt, incrementAt(k), covarianceAt(k));
  }
  f.flush();
  const DenseAugmented before = denseOf(f);  // 4 landmarks: rows 3-4, 5-6, 7-8, 9-10
  f.removeLandmark(1);                       // drops rows/columns 5-6
  ASSERT_EQ(f.landmarkCount(), 3u);
  std::vector<Eigen::Index> kept{0, 1, 2, 3, 4, 7, 8, 9, 10};
  Eigen::MatrixXd expected(9, 9);
  for (int r = 0; r < 9; ++r) {
    for (int c = 0; c < 9; ++c) {
      expected(r, c) = before.P(kept[r], kept[c]);
    }
  }
  EXPECT_TRUE(matricesNear(f.covariance(), expected, 0.0));
  EXPECT_TRUE(symmetricPsd(f.covariance()));
  EXPECT_EQ(f.landmark(1).id, -1);  // the old slot 2 moved down
  EXPECT_EQ(f.findLandmark(9), std::optional<std::size_t>(2));
  EXPECT_FALSE(f.findLandmark(2).has_value());
  // A new landmark reuses the freed rows cleanly.
  f.addLandmark(11, {1.0, 1.0}, Eigen::Matrix2d::Identity() * 1e-4);
  EXPECT_TRUE(matricesNear(f.covariance().topLeftCorner(9, 9), expected, 0.0));
  EXPECT_TRUE(symmetricPsd(f.covariance()));
}

TEST(AugmentedFilter, AddRefusesWhenFullAndStaleLandmarksAreRemoved) {
  AugmentedFilterConfig config;
  config.max_landmarks = 3;
  AugmentedFilter f(config);
  f.initialise(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
  for (int id = 0; id < 3; ++id) {
    f.setFrameIndex(static_cast<std::uint64_t>(id));
    ASSERT_TRUE(f.addLandmark(id, {1.0 + id, 0.0}, R).has_value());
  }
  EXPECT_FALSE(f.addLandmark(3, {5.0, 0.0}, R).has_value());
  EXPECT_EQ(f.counters().full, 1u);
  f.setFrameIndex(5);
  f.updateLandmark(0, {1.0, 0.0}, R);  // landmark 0 seen at frame 5
  // At frame 6 with at most 3 missed frames: landmark 1 (seen at 1) and 2 (at 2) go.
  EXPECT_EQ(f.removeStale(6, 3), 2u);
  ASSERT_EQ(f.landmarkCount(), 1u);
  EXPECT_EQ(f.landmark(0).id, 0);
  EXPECT_EQ(f.landmark(0).last_seen_frame, 5u);
  EXPECT_THROW(f.removeLandmark(1), std::out_of_range);
}

// --- Measurement updates ------------------------------------------------------------------

TEST(AugmentedFilter, LandmarkUpdateEqualsTheTextbookUpdate) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  DenseAugmented reference = denseOf(f);
  const Eigen::Matrix2d R = Eigen::Vector2d(2e-4, 1e-4).asDiagonal();
  const Eigen::Vector2d z = f.landmark(1).p_platform + Eigen::Vector2d(0.01, -0.005);
  const AugmentedUpdate u = f.updateLandmark(1, z, R);
  ASSERT_EQ(u.outcome, MeasurementOutcome::kApplied);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 9);
  H.block<2, 2>(0, 5).setIdentity();
  const Eigen::Matrix2d S = H * reference.P * H.transpose() + R;
  const Eigen::Vector2d nu = z - reference.x.segment<2>(5);
  EXPECT_NEAR(u.nis, nu.dot(S.inverse() * nu), 1e-12);
  reference.update(nu, H, R);
  EXPECT_TRUE(matricesNear(denseOf(f).x, reference.x, 1e-14));
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference.P, 1e-13 * maxAbs(reference.P)));
  EXPECT_TRUE(symmetricPsd(denseOf(f).P));
  // The pose moved too: through the cross-covariance the time updates built up.
  EXPECT_GT(
      (f.flushedPose().vector() - denseOf(correlatedFilter(quietConfig())).x.head<3>()).norm(),
      1e-6);
}

TEST(AugmentedFilter, MapLandmarkUpdateEqualsTheTextbookUpdate) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  DenseAugmented reference = denseOf(f);
  const Eigen::Vector2d p_world(3.0, 1.0);
  const Eigen::Matrix2d C_world = Eigen::Matrix2d::Identity() * 1e-5;
  const Eigen::Matrix2d R = Eigen::Vector2d(2e-4, 1e-4).asDiagonal();
  Eigen::Matrix<double, 2, 3> H_pose;
  const Eigen::Vector2d h = mapLandmarkInPlatform(reference.pose(), p_world, &H_pose);
  const Eigen::Vector2d z = h + Eigen::Vector2d(0.01, 0.02);
  const AugmentedUpdate u = f.updateMapLandmark(p_world, C_world, z, R);
  ASSERT_EQ(u.outcome, MeasurementOutcome::kApplied);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 9);
  H.leftCols<3>() = H_pose;
  const Eigen::Matrix2d Rt = reference.pose().rotation().inverse().matrix();
  reference.update(z - h, H, R + Rt * C_world * Rt.transpose());
  EXPECT_TRUE(matricesNear(denseOf(f).x, reference.x, 1e-14));
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference.P, 1e-13 * maxAbs(reference.P)));
}

TEST(AugmentedFilter, PositionFixUpdateEqualsTheTextbookUpdate) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  DenseAugmented reference = denseOf(f);
  const Eigen::Vector2d lever(0.1, -0.05);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
  Eigen::Matrix<double, 2, 3> H_pose;
  const Eigen::Vector2d h = predictFix(reference.pose(), lever, &H_pose);
  const Eigen::Vector2d z = h + Eigen::Vector2d(-0.01, 0.01);
  ASSERT_EQ(f.updatePositionFix(z, R, lever).outcome, MeasurementOutcome::kApplied);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 9);
  H.leftCols<3>() = H_pose;
  reference.update(z - h, H, R);
  EXPECT_TRUE(matricesNear(denseOf(f).x, reference.x, 1e-14));
  EXPECT_TRUE(matricesNear(denseOf(f).P, reference.P, 1e-13 * maxAbs(reference.P)));
}

TEST(AugmentedFilter, GateRejectsAOneMetreOutlier) {
  AugmentedFilter f = correlatedFilter(quietConfig());
  const DenseAugmented before = denseOf(f);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
  const AugmentedUpdate u =
      f.updateLandmark(1, f.landmark(1).p_platform + Eigen::Vector2d(1, 0), R);
  EXPECT_EQ(u.outcome, MeasurementOutcome::kGated);
  EXPECT_GT(u.nis, f.gateNis());
  EXPECT_NEAR(f.gateNis(), -2.0 * std::log(1.0 - 0.9999), 1e-9);  // 2 dof: exact
  EXPECT_TRUE(matricesNear(denseOf(f).x, before.x, 0.0));
  EXPECT_TRUE(matricesNear(denseOf(f).P, before.P, 0.0));
  EXPECT_EQ(f.counters().gated, 1u);
  // A map landmark 1 m off and a fix 1 m off are gated too.
  EXPECT_EQ(f.updateMapLandmark(
                 {3.0, 1.0}, Eigen::Matrix2d::Zero(),
                 mapLandmarkInPlatform(f.flushedPose(), {3.0, 1.0}) + Eigen::Vector2d(0.0, 1.0), R)
                .outcome,
            MeasurementOutcome::kGated);
  EXPECT_EQ(f.updatePositionFix(f.flushedPose().translation() + Eigen::Vector2d(1.0, 0.0), R,
                                Eigen::Vector2d::Zero())
                .outcome,
            MeasurementOutcome::kGated);
  EXPECT_EQ(f.counters().gated, 3u);
  EXPECT_EQ(f.counters().updates, 2u);  // correlatedFilter's own two
}

TEST(AugmentedFilter, HuberDownweightsBeyondTwoKSquared) {
  // A fresh landmark (P_ll = R) and nothing else: S = 2R, and the correction is
  // P_ll S'^-1 nu with S' = S / w, w = sqrt(2 k^2 / NIS): w/2 of the innovation.
  AugmentedFilter f{AugmentedFilterConfig{}};
  f.initialise(0.0, Pose2(), Eigen::Matrix3d::Identity() * 1e-4);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
  f.addLandmark(1, {2.0, 0.0}, R);
  const double d = std::sqrt(12.0 * 2e-4);  // NIS 12: above 2 k^2 = 8, below the gate 18.4
  const AugmentedUpdate u = f.updateLandmark(0, {2.0 + d, 0.0}, R);
  EXPECT_EQ(u.outcome, MeasurementOutcome::kDownweighted);
  EXPECT_NEAR(u.nis, 12.0, 1e-9);
  const double w = std::sqrt(8.0 / 12.0);
  EXPECT_NEAR(f.landmark(0).p_platform.x() - 2.0, 0.5 * w * d, 1e-12);
  EXPECT_EQ(f.counters().downweighted, 1u);
  EXPECT_TRUE(symmetricPsd(f.covariance()));
  // Joseph's form with the inflated R: the landmark variance is (1-g)^2 P + g^2 R', g = w / 2.
  const double g = 0.5 * w;
  const double R_inflated = 1e-4 + (1.0 / w - 1.0) * 2e-4;
  EXPECT_NEAR(f.landmark(0).C_platform(0, 0), (1 - g) * (1 - g) * 1e-4 + g * g * R_inflated, 1e-18);
}

TEST(AugmentedFilter, ConfigIsValidated) {
  AugmentedFilterConfig c;
  c.gate_probability = 1.0;
  EXPECT_THROW(AugmentedFilter{c}, std::invalid_argument);
  c = {};
  c.pending_capacity = 2;
  EXPECT_THROW(AugmentedFilter{c}, std::invalid_argument);
  c = {};
  c.huber_k = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.max_acceleration.x() = -1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.huber_k = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace omniloc
