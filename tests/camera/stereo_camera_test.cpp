// The stereo camera model (thesis 5.1-5.4): projection, the pixel correction and its inverse,
// triangulation with its Jacobian, and how well the covariance (5.4) describes the error.

#include "omniloc/camera/stereo_camera.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "support/numerical_jacobian.hpp"
#include "support/statistics.hpp"

namespace omniloc {
namespace {

using testing::chiSquareQuantile;
using testing::kZ999;
using testing::matricesNear;
using testing::numericalJacobian;

TEST(StereoCamera, ProjectionIsThePinholeOfTheThesis) {
  // (5.1)-(5.2) by hand: a point 2 m deep, 0.3 m to the right (Cx = 0.3, y = -0.3), 0.1 m up.
  const StereoIntrinsics in;
  const double f = 2.0e-3 / 7.4e-6;  // [px]
  const auto pixels = projectPinhole(in, {2.0, -0.3, 0.1});
  ASSERT_TRUE(pixels);
  EXPECT_NEAR(pixels->u_left, f * (0.3 + 0.06) / 2.0 + 320.0, 1e-9);
  EXPECT_NEAR(pixels->u_right, f * (0.3 - 0.06) / 2.0 + 320.0, 1e-9);
  EXPECT_NEAR(pixels->v_left, 240.0 - f * 0.1 / 2.0, 1e-9);  // v grows downwards
  EXPECT_DOUBLE_EQ(pixels->v_right, pixels->v_left);         // rectified
  EXPECT_NEAR(pixels->disparity(), f * 0.12 / 2.0, 1e-9);
  EXPECT_FALSE(projectPinhole(in, {0.0, 0.0, 0.0}));
  EXPECT_FALSE(projectPinhole(in, {-1.0, 0.0, 0.0}));
  // ~100 deg, as the thesis says.
  EXPECT_NEAR(in.fieldOfView() * 180.0 / M_PI, 99.6, 0.1);
}

TEST(StereoCamera, MeasuredProjectionTriangulatesBackToThePoint) {
  StereoCamera camera;  // the thesis's example correction on both cameras
  camera.right_correction = {2.0e-5, 0.99, -1.5};
  camera.max_range_m = 100.0;
  for (double depth = 0.5; depth <= 8.0; depth += 0.5) {
    for (double bearing = -0.7; bearing <= 0.7; bearing += 0.1) {
      const Eigen::Vector3d p(depth, depth * std::tan(bearing), 0.0);
      const auto pixels = projectMeasured(camera, p);
      ASSERT_TRUE(pixels);
      const auto point = triangulate(camera, *pixels);
      ASSERT_TRUE(point) << depth << " " << bearing;
      EXPECT_TRUE(matricesNear(point->p_camera, p.head<2>(), 1e-9 * depth));
    }
  }
}

TEST(PixelCorrection, PinholeInvertsMeasuredOverTheImage) {
  const std::vector<PixelCorrection> corrections = {
      {},  // the thesis's 3.6e-5, 0.98, 3.1
      {-2.0e-5, 1.02, -4.0},
      {1e-8, 0.98, 3.1},
      {1e-14, 0.98, 3.1},  // where the textbook root (-a1 + sqrt(.)) / 2 a2 loses every digit
      {1e-300, 0.98, 3.1},
      {0.0, 0.98, 3.1},
      PixelCorrection::identity()};
  for (const PixelCorrection& c : corrections) {
    double worst = 0.0;
    for (double u = 0.0; u <= 640.0; u += 0.25) {
      worst = std::max(worst, std::abs(c.pinhole(c.measured(u)) - u));
    }
    EXPECT_LT(worst, 1e-10) << "a2 = " << c.a2 << ", a1 = " << c.a1 << ", a0 = " << c.a0;
  }
}

TEST(PixelCorrection, SlopeIsTheDerivativeOfMeasured) {
  const PixelCorrection c;
  for (double u = 0.0; u <= 640.0; u += 80.0) {
    const double h = 1e-3;
    EXPECT_NEAR(c.slope(u), (c.measured(u + h) - c.measured(u - h)) / (2.0 * h), 1e-9);
  }
}

TEST(StereoCamera, TriangulationJacobianMatchesNumerical) {
  const StereoIntrinsics in;
  for (const Eigen::Vector2d& u : {Eigen::Vector2d(400.0, 380.0), Eigen::Vector2d(330.0, 310.0),
                                   Eigen::Vector2d(100.0, 60.0), Eigen::Vector2d(620.0, 560.0)}) {
    Eigen::Matrix2d J;
    triangulatePinhole(in, u(0), u(1), &J);
    const auto f = [&](const Eigen::Vector2d& x) { return triangulatePinhole(in, x(0), x(1)); };
    // At 14 px of disparity the depth's second derivative is ~1e-2 m/px^2: steps of 1e-4 px
    // leave a truncation error of ~1e-10 m/px.
    EXPECT_TRUE(matricesNear(J, numericalJacobian<2, 2>(f, u, 1e-4), 1e-7)) << u.transpose();
  }
}

TEST(StereoCamera, CovarianceCarriesTheRawNoiseThroughTheCorrection) {
  // C = J diag(V_l / s_l^2, V_r / s_r^2) J^T is J_raw diag(V_l, V_r) J_raw^T with J_raw the
  // Jacobian of the whole raw-pixels -> point map.
  StereoCamera camera;
  camera.right_correction = {2.0e-5, 0.99, -1.5};
  camera.pixel_variance_left_px2 = 0.7;
  camera.pixel_variance_right_px2 = 1.3;
  const StereoPixels raw = *projectMeasured(camera, {3.0, 0.8, 0.0});
  const auto point = triangulate(camera, raw);
  ASSERT_TRUE(point);
  const auto f = [&](const Eigen::Vector2d& u) {
    StereoPixels p = raw;
    p.u_left = u(0);
    p.u_right = u(1);
    return triangulate(camera, p)->p_camera;
  };
  const Eigen::Matrix2d J_raw =
      numericalJacobian<2, 2>(f, Eigen::Vector2d(raw.u_left, raw.u_right), 1e-4);
  const Eigen::Matrix2d expected =
      J_raw * Eigen::Vector2d(0.7, 1.3).asDiagonal() * J_raw.transpose();
  EXPECT_TRUE(matricesNear(point->C_camera, expected, 1e-8 * expected.norm()));
}

TEST(StereoCamera, TriangulateRefusesSmallDisparityAndFarPoints) {
  StereoCamera camera;
  camera.left_correction = camera.right_correction = PixelCorrection::identity();
  StereoPixels p{321.0, 240.0, 320.0, 240.0};  // 1 px of disparity, below min_disparity 2 px
  EXPECT_FALSE(triangulate(camera, p));
  p.u_left = 320.0 + 3.0;  // 3 px: 10.8 m, beyond max_range 8 m
  EXPECT_FALSE(triangulate(camera, p));
  p.u_left = 320.0 + 5.0;  // 5 px: 6.5 m
  EXPECT_TRUE(triangulate(camera, p));
}

TEST(StereoCamera, ToPlatformMovesPointAndRotatesCovariance) {
  StereoCamera camera;
  camera.T_platform_camera = Pose2(0.3, -0.1, M_PI / 2.0);
  TriangulatedPoint in_camera;
  in_camera.p_camera = {2.0, 0.5};
  in_camera.C_camera << 0.04, 0.001, 0.001, 0.0001;
  const PlatformPoint out = toPlatform(camera, in_camera);
  EXPECT_TRUE(matricesNear(out.p_platform, Eigen::Vector2d(0.3 - 0.5, -0.1 + 2.0), 1e-12));
  Eigen::Matrix2d expected;  // depth along the platform's y now
  expected << 0.0001, -0.001, -0.001, 0.04;
  EXPECT_TRUE(matricesNear(out.C_platform, expected, 1e-15));
}

/// N triangulations of p_camera with V = 1 px^2 of white noise on each raw column.
struct TriangulationSample {
  std::vector<Eigen::Vector2d> errors;               ///< triangulated minus true [m]
  std::vector<double> nees;                          ///< with (5.4) evaluated at each noisy reading
  Eigen::Matrix2d C_true = Eigen::Matrix2d::Zero();  ///< (5.4) at the noise-free reading
  int refused = 0;
};

TriangulationSample sampleTriangulation(const StereoCamera& camera, const Eigen::Vector3d& p,
                                        int draws, std::uint64_t seed) {
  TriangulationSample s;
  const StereoPixels ideal = *projectMeasured(camera, p);
  s.C_true = triangulate(camera, ideal)->C_camera;
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int k = 0; k < draws; ++k) {
    StereoPixels noisy = ideal;
    noisy.u_left += noise(engine);
    noisy.u_right += noise(engine);
    const auto point = triangulate(camera, noisy);
    if (!point) {
      ++s.refused;
      continue;
    }
    const Eigen::Vector2d e = point->p_camera - p.head<2>();
    s.errors.push_back(e);
    s.nees.push_back(e.dot(point->C_camera.ldlt().solve(e)));
  }
  return s;
}

double quantile(std::vector<double> v, double p) {
  const auto k = static_cast<std::ptrdiff_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

TEST(StereoCameraCovariance, NeesIsInItsChiSquareBandAtTwoMetres) {
  // At 2 m the disparity (16 px) is 11 times its noise (sqrt 2 px): (5.4) describes the error.
  const StereoCamera camera;  // V_l = V_r = 1 px^2, as the noise drawn
  const int N = 1000;
  const TriangulationSample s = sampleTriangulation(camera, {2.0, 0.3, 0.0}, N, 11);
  ASSERT_EQ(s.refused, 0);
  const double m = testing::mean(s.nees);
  // N NEES of 2 dof sum to chi-square with 2 N dof.
  EXPECT_GT(m, chiSquareQuantile(2.0 * N, -kZ999) / N);
  EXPECT_LT(m, chiSquareQuantile(2.0 * N, kZ999) / N);
  std::printf("[ measured ] 2 m: mean NEES %.3f over %d draws (band %.3f .. %.3f)\n", m, N,
              chiSquareQuantile(2.0 * N, -kZ999) / N, chiSquareQuantile(2.0 * N, kZ999) / N);
}

TEST(StereoCameraCovariance, AtFiveMetresTheErrorIsElongatedSkewedAndBiased) {
  // At 5 m the disparity (6.5 px) is 4.6 times its noise. depth = 2 b f / d is convex in d, so
  // the depth error is skewed towards far (positive), its mean is biased by ~ depth s^2 with s
  // the relative std of d, and its median is not (a monotone map of a symmetric d). For a
  // monotone map of a normal d, the quartile (Bowley) skewness of depth is exactly z_0.75 s.
  StereoCamera camera;
  camera.max_range_m = 1e3;  // keep the far tail: only min_disparity (2 px, 3.2 sigma) cuts
  const double depth = 5.0;
  const int N = 20000;
  const TriangulationSample s = sampleTriangulation(camera, {depth, 0.0, 0.0}, N, 12);
  EXPECT_LT(s.refused, N / 500);  // P(d < 2 px) = P(z < -3.2) = 7e-4
  const double sigma_depth = std::sqrt(s.C_true(0, 0));
  const double rel = sigma_depth / depth;  // = std(d) / d at the noise-free reading
  ASSERT_NEAR(rel, 0.218, 0.005);

  // Elongated: along the ray (depth) the linearised std is ~80 times the lateral one.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(s.C_true);
  EXPECT_GT(std::sqrt(eig.eigenvalues()(1) / eig.eigenvalues()(0)), 50.0);

  std::vector<double> depth_errors;
  for (const Eigen::Vector2d& e : s.errors) {
    depth_errors.push_back(e.x());
  }
  const double n = static_cast<double>(depth_errors.size());
  const double q1 = quantile(depth_errors, 0.25);
  const double q2 = quantile(depth_errors, 0.5);
  const double q3 = quantile(depth_errors, 0.75);
  const double bowley = (q3 + q1 - 2.0 * q2) / (q3 - q1);
  const double z75 = 0.6744897501960817;
  // Sampling std of the Bowley skewness of a near-normal sample: 1.36 / sqrt(n) (the quartiles'
  // and the median's asymptotic covariances).
  EXPECT_NEAR(bowley, z75 * rel, kZ999 * 1.36 / std::sqrt(n));
  EXPECT_GT(bowley, 0.1);
  // The median is unbiased: its std is 1.2533 sigma / sqrt(n).
  EXPECT_NEAR(q2, 0.0, kZ999 * 1.2533 * sigma_depth / std::sqrt(n));
  // The mean is biased far: E[1 / (1 + x)] - 1 = s^2 + 3 s^4 + ... for x ~ N(0, s^2). A wide
  // bound: at least the first term less 4 standard errors (the sample's own spread), at most
  // twice the first two terms.
  const double bias = testing::mean(depth_errors);
  double spread2 = 0.0;
  for (double e : depth_errors) {
    spread2 += (e - bias) * (e - bias);
  }
  const double standard_error = std::sqrt(spread2 / (n - 1.0) / n);
  EXPECT_GT(bias, depth * rel * rel - 4.0 * standard_error);
  EXPECT_LT(bias, 2.0 * depth * (rel * rel + 3.0 * std::pow(rel, 4)));
  // And the Gaussian claims more than it covers: the mean NEES is above its band.
  const double m = testing::mean(s.nees);
  EXPECT_GT(m, chiSquareQuantile(2.0 * n, kZ999) / n);
  std::printf(
      "[ measured ] 5 m: s = %.3f, Bowley skewness %.3f (theory %.3f), median error %.3f m, "
      "mean error %.3f m (s^2 depth = %.3f m), mean NEES %.2f (band upper %.3f), %d of %d "
      "refused\n",
      rel, bowley, z75 * rel, q2, bias, depth * rel * rel, m, chiSquareQuantile(2.0 * n, kZ999) / n,
      s.refused, N);
}

}  // namespace
}  // namespace omniloc
