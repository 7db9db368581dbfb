#include "omniloc/camera/stereo_pose.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "omniloc/filters/chi_square.hpp"

namespace omniloc {

const char* describe(StereoPoseStatus status) {
  switch (status) {
    case StereoPoseStatus::kOk:
      return "ok";
    case StereoPoseStatus::kTooFewLandmarks:
      return "fewer than 2 mapped landmarks triangulated";
    case StereoPoseStatus::kDegenerate:
      return "the landmarks seen do not determine a pose";
    case StereoPoseStatus::kNotConverged:
      return "Gauss-Newton did not converge";
    case StereoPoseStatus::kFailedChiSquare:
      return "the landmarks disagree with the map beyond the chi-square bound";
  }
  return "unknown";
}

namespace {

std::vector<PointPair> pairsFromFrame(const StereoCamera& camera, const LandmarkMap& map,
                                      const StereoReading* readings, std::size_t count,
                                      const Eigen::Matrix2d& C_world, StereoPose& out) {
  std::vector<PointPair> pairs;
  pairs.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::optional<Eigen::Vector2d> p_world = map.find(readings[i].landmark_id);
    const std::optional<TriangulatedPoint> seen =
        p_world ? triangulate(camera, readings[i].pixels) : std::nullopt;
    if (!seen) {
      ++out.readings_skipped;
      continue;
    }
    const PlatformPoint in_platform = toPlatform(camera, *seen);
    pairs.push_back({*p_world, in_platform.p_platform, C_world, in_platform.C_platform});
  }
  return pairs;
}

/// (5.4) with the Jacobian taken where the solved pose puts the landmark instead of at the
/// noisy reading: a reading whose noise shrinks its disparity looks farther and less certain,
/// one whose noise grows it looks nearer and more certain, and weighting by the reading's own
/// covariance favours the latter.
Eigen::Matrix2d covarianceAtPrediction(const StereoCamera& camera, const Pose2& T_world_platform,
                                       const Eigen::Vector2d& p_world,
                                       const Eigen::Matrix2d& C_at_reading) {
  const Pose2 T_camera_world = (T_world_platform * camera.T_platform_camera).inverse();
  const Eigen::Vector2d p_camera = T_camera_world * p_world;
  const std::optional<StereoPixels> pinhole =
      projectPinhole(camera.intrinsics, Eigen::Vector3d(p_camera.x(), p_camera.y(), 0.0));
  if (!pinhole || !(pinhole->disparity() > 0.0)) {
    return C_at_reading;  // the pose puts it behind the head: keep the reading's own
  }
  Eigen::Matrix2d J;
  triangulatePinhole(camera.intrinsics, pinhole->u_left, pinhole->u_right, &J);
  const double sl = camera.left_correction.slope(pinhole->u_left);
  const double sr = camera.right_correction.slope(pinhole->u_right);
  const Eigen::Vector2d V(camera.pixel_variance_left_px2 / (sl * sl),
                          camera.pixel_variance_right_px2 / (sr * sr));
  const Eigen::Matrix2d R = camera.T_platform_camera.rotation().matrix();
  const Eigen::Matrix2d C_camera = J * V.asDiagonal() * J.transpose();
  return R * C_camera * R.transpose();
}

}  // namespace

StereoPose poseFromStereoFrame(const StereoCamera& camera, const LandmarkMap& map,
                               const StereoReading* readings, std::size_t count,
                               const StereoPoseOptions& options) {
  StereoPose out;
  const double map_std = std::max(options.map_std_m, options.min_map_std_m);
  const Eigen::Matrix2d C_world = map_std * map_std * Eigen::Matrix2d::Identity();
  std::vector<PointPair> pairs = pairsFromFrame(camera, map, readings, count, C_world, out);
  out.landmarks_used = static_cast<int>(pairs.size());
  if (pairs.size() < 2) {
    out.status = StereoPoseStatus::kTooFewLandmarks;
    return out;
  }
  Registration solved;
  try {
    solved = registerPoints(pairs, options.registration);
    for (int pass = 0; pass < options.covariance_passes; ++pass) {
      for (PointPair& pair : pairs) {
        pair.C_b = covarianceAtPrediction(camera, solved.T_a_b, pair.p_a, pair.C_b);
      }
      solved = registerPoints(pairs, options.registration);
    }
  } catch (const std::invalid_argument&) {
    out.status = StereoPoseStatus::kDegenerate;
    return out;
  }
  out.T_world_platform = solved.T_a_b;
  out.covariance = solved.covariance;
  out.chi_square = solved.cost;
  out.dof = solved.dof;
  out.iterations = solved.iterations;
  out.chi_square_bound = chiSquareQuantile(solved.dof, options.chi_square_probability);
  if (!solved.converged) {
    out.status = StereoPoseStatus::kNotConverged;
  } else if (!(solved.cost <= out.chi_square_bound)) {
    out.status = StereoPoseStatus::kFailedChiSquare;
  } else {
    out.status = StereoPoseStatus::kOk;
  }
  return out;
}

}  // namespace omniloc
