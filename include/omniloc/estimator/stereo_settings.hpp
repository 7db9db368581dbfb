#pragma once
// How the estimator uses a stereo camera seeing landmarks (thesis Chapter 5).

#include <cstdint>
#include <string>

#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/sensors/landmark_observation.hpp"

namespace omniloc {

/// Which filter takes the triangulated landmarks.
enum class StereoLandmarkFilter : std::uint8_t {
  /// The known-map update through the fusion core (AbsoluteFilter::applyMeasurement): each
  /// triangulated point against its surveyed world position, late frames replayed like the
  /// tracker's fixes.
  kMap,
  /// The thesis's augmented EKF (5.9): the landmarks tracked as states in the platform frame,
  /// correcting the dead reckoning's increments; the map gives only the initial pose.
  kAugmented,
};
std::string toString(StereoLandmarkFilter filter);
/// "map" or "augmented"; throws std::invalid_argument otherwise.
StereoLandmarkFilter parseStereoLandmarkFilter(const std::string& text);

struct StereoSettings {
  bool use = false;
  StereoCamera camera;
  LandmarkMap map;  ///< surveyed world positions (landmarks.csv)
  /// The augmented filter by default: on the stereo demo its NEES stays in band where the map
  /// filter's does not (the map's survey error, the same in every frame, is not white noise).
  /// It takes odometry, gyro and stereo only: with a tracker the CLI picks kMap.
  StereoLandmarkFilter filter = StereoLandmarkFilter::kAugmented;
  /// The surveyed map's error per axis [m]: C_i of the motion solving and of the map update.
  double map_std_m = 0.005;
  /// The first frame that sees enough mapped landmarks gives the initial pose and P0 by motion
  /// solving (5.8.3). A pose given beforehand (run.yaml, --initial-pose) is kept only if the
  /// landmarks agree with it (chi-square, 3 dof); otherwise the filter restarts there.
  bool initialise_from_landmarks = true;
  int init_min_landmarks = 3;
  /// Readings with landmark_id -1 go to the mapped (map filter) or tracked (augmented) landmark
  /// whose predicted position is nearest in Mahalanobis distance, if it passes this gate
  /// (chi-square, 2 dof) and no other landmark does (else counted ambiguous).
  double association_gate_probability = 0.999;
  /// Augmented filter: the most landmarks tracked at once, and how many frames a tracked
  /// landmark may go unseen before it is dropped.
  int max_landmarks = 20;
  int max_missed_frames = 3;
  /// Augmented filter: a landmark of the map enters the state from the map and the pose
  /// (correlated with it, AugmentedFilter::addMappedLandmark) and its first reading then
  /// corrects the pose against the map, so that landmarks seen again after leaving the view
  /// re-anchor the estimate. false: the thesis's reading, every landmark entering from its
  /// first reading alone (the map used only for the initial pose); the estimate then drifts
  /// whenever the view is lost.
  bool augmented_map_entry = true;
};

}  // namespace omniloc
