// The estimator on a robot that logs its twist and sees mapped landmarks: a closed loop on a
// small simulated world (true motion integrated exactly, logged twist with a scale error, noise
// and a latency; sightings with noise, outliers and ids off the map).

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <vector>

#include "omniloc/estimator/estimator.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/geometry/increment2.hpp"

namespace omniloc {

namespace {

struct World {
  std::vector<TwistSample> twist;
  std::vector<LandmarkObservation> sightings;
  std::vector<std::pair<double, Pose2>> truth;
  LandmarkMap map;
  int outliers = 0;
};

constexpr double kLatency = 0.2;  // the log leads the motion

World simulate(unsigned seed, double outlier_fraction) {
  World w;
  std::vector<Landmark> landmarks;
  for (int i = 0; i < 8; ++i) {
    landmarks.push_back(
        {10 + i, Eigen::Vector2d(4.0 * std::cos(0.8 * i), 3.0 * std::sin(0.8 * i))});
  }
  w.map = LandmarkMap(landmarks);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Pose2 pose(0.5, -0.2, 0.3);
  const double dt = 0.02;
  for (int k = 0; k <= 6000; ++k) {  // 120 s
    const double t = k * dt;
    // The true twist at t; the log carries it kLatency earlier, 5 % too large, with noise.
    const double v = 0.3 + 0.1 * std::sin(0.05 * t);
    const double omega = 0.25 * std::sin(0.11 * t) + 0.1;
    w.twist.push_back({t - kLatency, v / 0.95 + 0.01 * n(rng), 0.0, omega / 0.95 + 0.01 * n(rng)});
    w.truth.emplace_back(t, pose);
    if (k % 40 == 0) {  // sightings at 1.25 Hz of every landmark within 5 m
      for (const Landmark& l : landmarks) {
        const Eigen::Vector2d d = pose.rotation().inverse() * (l.p_world - pose.translation());
        if (d.norm() > 5.0) {
          continue;
        }
        double r = d.norm() + 0.05 * n(rng);
        const double b = std::atan2(d.y(), d.x()) + 0.01 * n(rng);
        if (u(rng) < outlier_fraction) {
          r += 2.0 + 3.0 * u(rng);  // a reflection: far too long
          ++w.outliers;
        }
        w.sightings.push_back({t, l.id, r, b});
      }
      w.sightings.push_back({t, 99, 2.0, 0.1});  // not on the map
    }
    pose = pose * exp(Increment2{v * dt, 0.0, omega * dt});
  }
  return w;
}

FusionSettings landmarkSettings(const LandmarkMap& map) {
  FusionSettings s;
  s.use_gyro = false;
  s.use_tracker = false;
  s.landmarks.use = true;
  s.landmarks.map = map;
  s.landmarks.sensor.range_std_m = 0.05;
  s.landmarks.sensor.bearing_std_rad = 0.01;
  return s;
}

struct RunResult {
  double rmse_m = 0.0;
  double mean_nees = 0.0;
  EstimatorCounters counters;
  bool initialised = false;
};

RunResult run(const World& w, const TwistParameters& twist, std::optional<PoseEstimate> initial) {
  Estimator estimator(IncrementSource(twist), landmarkSettings(w.map), std::nullopt, initial);
  std::size_t s = 0;
  double sum_e2 = 0.0;
  double sum_nees = 0.0;
  int scored = 0;
  for (std::size_t k = 0; k < w.twist.size(); ++k) {
    estimator.addTwist(w.twist[k]);
    const double t_now = w.twist[k].t_s;  // arrival
    while (s < w.sightings.size() && w.sightings[s].t_s <= t_now) {
      estimator.addLandmark(w.sightings[s++]);
    }
    // Score the estimate at its own time against the truth there (the truth is on a grid).
    if (!estimator.started() || k % 25 != 0) {
      continue;
    }
    const double t_est = estimator.time();
    const auto index = static_cast<std::size_t>(std::lround(t_est / 0.02));
    if (index >= w.truth.size() || std::abs(w.truth[index].first - t_est) > 1e-6) {
      continue;
    }
    const Pose2& truth = w.truth[index].second;
    const Eigen::Vector3d e(truth.x() - estimator.pose().x(), truth.y() - estimator.pose().y(),
                            angleDifference(truth.heading(), estimator.pose().heading()));
    sum_e2 += e.head<2>().squaredNorm();
    sum_nees += e.dot(estimator.covariance().ldlt().solve(e));
    ++scored;
  }
  RunResult r;
  r.initialised = estimator.initialised();
  r.counters = estimator.counters();
  r.rmse_m = scored > 0 ? std::sqrt(sum_e2 / scored) : INFINITY;
  r.mean_nees = scored > 0 ? sum_nees / scored : INFINITY;
  return r;
}

TwistParameters knownTwist() {
  TwistParameters p;
  p.scale_linear = 0.95;
  p.scale_angular = 0.95;
  p.latency_s = kLatency;
  p.noise = {2e-3, 2e-4, 3e-3, 1e-3};
  return p;
}

}  // namespace

TEST(TwistLandmarkEstimator, FindsItsPoseFromLandmarksAndTracksTheTruth) {
  const World w = simulate(3, 0.0);
  const RunResult r = run(w, knownTwist(), std::nullopt);
  ASSERT_TRUE(r.initialised);
  const MeasurementCounters& c = r.counters.of(AbsoluteSensor::kLandmarks);
  EXPECT_GE(c.initialisation, 2u);
  EXPECT_GT(c.applied, 200u);
  EXPECT_EQ(c.unknown_landmark, 150u);  // one a frame (the last comes after the last twist)
  // The sightings alone fix the position to about 0.05 m (range std) at each frame; the
  // twist's noise between frames adds a few cm. A lost or diverged filter is metres off.
  EXPECT_LT(r.rmse_m, 0.08);
}

TEST(TwistLandmarkEstimator, LatencyAndScaleMatter) {
  // The same world with the twist taken at face value: worse, by a clear margin.
  const World w = simulate(3, 0.0);
  const PoseEstimate start{0.0, Pose2(0.5, -0.2, 0.3), Eigen::Matrix3d::Identity() * 1e-6};
  const RunResult modelled = run(w, knownTwist(), start);
  TwistParameters naive = knownTwist();
  naive.scale_linear = naive.scale_angular = 1.0;
  naive.latency_s = 0.0;
  const RunResult face_value = run(w, naive, start);
  EXPECT_LT(modelled.rmse_m * 1.5, face_value.rmse_m);
}

TEST(TwistLandmarkEstimator, OutliersAreDownweightedOrGatedNotFollowed) {
  const World clean = simulate(5, 0.0);
  const World dirty = simulate(5, 0.1);
  const PoseEstimate start{0.0, Pose2(0.5, -0.2, 0.3), Eigen::Matrix3d::Identity() * 1e-6};
  const RunResult a = run(clean, knownTwist(), start);
  const RunResult b = run(dirty, knownTwist(), start);
  const MeasurementCounters& c = b.counters.of(AbsoluteSensor::kLandmarks);
  // Every reflection is 2-5 m long, 40-100 range stds: each is gated or downweighted.
  EXPECT_GT(dirty.outliers, 20);
  EXPECT_GE(c.gated + c.downweighted, static_cast<std::uint64_t>(dirty.outliers));
  EXPECT_LT(b.rmse_m, 2.0 * a.rmse_m + 0.01);
}

TEST(TwistLandmarkEstimator, WheelSamplesToATwistEstimatorAreCountedRejected) {
  const World w = simulate(3, 0.0);
  Estimator estimator(IncrementSource(knownTwist()), landmarkSettings(w.map), std::nullopt,
                      PoseEstimate{});
  OdometrySample wheels;
  wheels.module_count = 4;
  EXPECT_EQ(estimator.addOdometry(wheels), SampleOutcome::kRejectedModuleCount);
  EXPECT_EQ(estimator.counters().odometry.rejected_module_count, 1u);
  EXPECT_EQ(estimator.addTwist({0.0, std::nan(""), 0.0, 0.0}), SampleOutcome::kRejectedNonFinite);
  EXPECT_EQ(estimator.addTwist({1.0, 0.1, 0.0, 0.0}), SampleOutcome::kInitialised);
  EXPECT_EQ(estimator.addTwist({1.0, 0.1, 0.0, 0.0}), SampleOutcome::kRejectedTime);
  EXPECT_EQ(estimator.addLandmark({1.0, 12, -1.0, 0.0}), AbsoluteOutcome::kRejectedRange);
  EXPECT_EQ(estimator.addLandmark({1.0, 12, 1.0, std::nan("")}),
            AbsoluteOutcome::kRejectedNonFinite);
  EXPECT_EQ(estimator.addLandmark({1.0, 1234, 1.0, 0.0}), AbsoluteOutcome::kUnknownLandmark);
}

TEST(TwistLandmarkEstimator, NeedsAPoseOrLandmarks) {
  FusionSettings none;
  none.use_gyro = false;
  none.use_tracker = false;
  EXPECT_THROW(Estimator(IncrementSource(TwistParameters{}), none, std::nullopt, std::nullopt),
               std::invalid_argument);
}

}  // namespace omniloc
