#pragma once
// The simulated stereo camera: frames at its rate along a run's ground truth, the ideal and the
// noisy pixel readings of every landmark in view, and the surveyed map the run is given.

#include <vector>

#include "omniloc/camera/stereo_reading.hpp"
#include "omniloc/sensors/landmark_observation.hpp"
#include "omniloc/sim/simulator.hpp"
#include "omniloc/sim/stereo_scene.hpp"

namespace omniloc {

/// One frame of the simulated camera.
struct StereoFrameTruth {
  std::int64_t frame = 0;
  double t_exposure_s = 0.0;
  double t_arrival_s = 0.0;  ///< exposure + the camera's delay: the frame's stamp
  Pose2 T_world_platform;    ///< the true pose at exposure
};

struct SimulatedStereo {
  std::vector<StereoFrameTruth> frames;
  /// stereo_truth.csv: the projection of each fully visible disk's true centre through the true
  /// camera (its lens maps included), stamped with the frame's arrival time.
  std::vector<StereoReading> truth;
  /// stereo.csv: the same readings with the camera's white pixel noise, ids known.
  std::vector<StereoReading> readings;
  /// landmarks.csv: the map as surveyed (the true disks plus the survey's error).
  LandmarkMap surveyed_map;
  /// The scene as it truly is (what the renderer draws).
  StereoScene true_scene;
};

/// Whether `disk` is fully visible from a camera at T_world_camera, and its centre's readings:
/// in front of the camera, facing it (the wall's room side, at most 75 deg off its normal), and
/// the whole disk inside both images.
std::optional<StereoPixels> visibleDisk(const StereoCamera& camera, const Pose2& T_world_camera,
                                        const LandmarkDisk& disk);

/// Frames at truth.frame_rate_hz from t = 0 while their arrival is within the ground truth.
SimulatedStereo simulateStereo(const StereoTruth& truth, const StereoScene& surveyed_scene,
                               const std::vector<TimedPose>& groundtruth, std::uint64_t seed,
                               bool with_noise);

}  // namespace omniloc
