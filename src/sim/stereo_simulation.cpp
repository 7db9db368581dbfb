#include "omniloc/sim/stereo_simulation.hpp"

#include <algorithm>
#include <cmath>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

namespace {

/// A disk seen more than this far off its wall's normal is too foreshortened to extract.
constexpr double kMaxIncidenceRad = 75.0 * kPi / 180.0;

Eigen::Vector3d inCamera(const Pose2& T_world_camera, const Eigen::Vector2d& p_world,
                         double height_above_axis_m) {
  const Eigen::Vector2d p = T_world_camera.inverse() * p_world;
  return {p.x(), p.y(), height_above_axis_m};
}

}  // namespace

std::optional<StereoPixels> visibleDisk(const StereoCamera& camera, const Pose2& T_world_camera,
                                        const LandmarkDisk& disk) {
  const Eigen::Vector2d to_camera = T_world_camera.translation() - disk.p_world;
  const double distance = to_camera.norm();
  if (!(distance > 0.0) || to_camera.dot(disk.normal_world) < distance * std::cos(kMaxIncidenceRad)) {
    return std::nullopt;
  }
  const std::optional<StereoPixels> centre =
      projectMeasured(camera, inCamera(T_world_camera, disk.p_world, 0.0));
  if (!centre || !insideImages(camera.intrinsics, *centre)) {
    return std::nullopt;
  }
  // The whole disk: both ends of its horizontal diameter and its top and bottom inside both
  // images (and in front of the camera).
  const Eigen::Vector2d along_wall(-disk.normal_world.y(), disk.normal_world.x());
  const Eigen::Vector3d ends[] = {
      inCamera(T_world_camera, disk.p_world + disk.radius_m * along_wall, 0.0),
      inCamera(T_world_camera, disk.p_world - disk.radius_m * along_wall, 0.0),
      inCamera(T_world_camera, disk.p_world, disk.radius_m),
      inCamera(T_world_camera, disk.p_world, -disk.radius_m),
  };
  for (const Eigen::Vector3d& end : ends) {
    const std::optional<StereoPixels> edge = projectMeasured(camera, end);
    if (!edge || !insideImages(camera.intrinsics, *edge)) {
      return std::nullopt;
    }
  }
  return centre;
}

SimulatedStereo simulateStereo(const StereoTruth& truth, const StereoScene& surveyed_scene,
                               const std::vector<TimedPose>& groundtruth, std::uint64_t seed,
                               bool with_noise) {
  SimulatedStereo out;
  out.true_scene = surveyed_scene;
  std::vector<Landmark> surveyed;
  RandomStream survey(seed, NoiseSource::kLandmarkSurvey);
  for (LandmarkDisk& disk : out.true_scene.disks) {
    surveyed.push_back({disk.id, disk.p_world});
    // The disk truly sits off its surveyed place, along its wall.
    const Eigen::Vector2d along_wall(-disk.normal_world.y(), disk.normal_world.x());
    const double sigma = with_noise ? truth.landmark_survey_std_m : 0.0;
    disk.p_world += survey.normal(sigma * sigma) * along_wall;
  }
  out.surveyed_map = LandmarkMap(std::move(surveyed));
  if (groundtruth.empty()) {
    return out;
  }
  RandomStream pixel_noise(seed, NoiseSource::kStereoPixels);
  const double noise_var = with_noise ? truth.pixel_noise_std_px * truth.pixel_noise_std_px : 0.0;
  const double t_end = groundtruth.back().t_s;
  for (std::int64_t k = 0;; ++k) {
    StereoFrameTruth frame;
    frame.frame = k;
    frame.t_exposure_s = groundtruth.front().t_s + static_cast<double>(k) / truth.frame_rate_hz;
    frame.t_arrival_s = frame.t_exposure_s + truth.camera.delay_s;
    if (frame.t_arrival_s > t_end) {
      break;
    }
    interpolatePose(groundtruth, frame.t_exposure_s, frame.T_world_platform);
    const Pose2 T_world_camera = frame.T_world_platform * truth.camera.T_platform_camera;
    for (const LandmarkDisk& disk : out.true_scene.disks) {
      const std::optional<StereoPixels> pixels = visibleDisk(truth.camera, T_world_camera, disk);
      if (!pixels) {
        continue;
      }
      StereoReading reading{frame.t_arrival_s, k, disk.id, *pixels};
      out.truth.push_back(reading);
      reading.pixels.u_left += pixel_noise.normal(noise_var);
      reading.pixels.v_left += pixel_noise.normal(noise_var);
      reading.pixels.u_right += pixel_noise.normal(noise_var);
      reading.pixels.v_right += pixel_noise.normal(noise_var);
      out.readings.push_back(reading);
    }
    out.frames.push_back(frame);
  }
  return out;
}

}  // namespace omniloc
