#pragma once
// The world the simulated stereo camera sees: a room with walls and landmark disks on them,
// and the true camera that looks at it.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "omniloc/camera/stereo_camera.hpp"

namespace omniloc {

/// A white disk on a black square card, fixed flat on a wall, its centre at the camera's
/// height (the thesis's landmarks: ~15 cm disks on two adjacent walls).
struct LandmarkDisk {
  std::int64_t id = 0;
  Eigen::Vector2d p_world = Eigen::Vector2d::Zero();  ///< the disk's centre on the wall [m]
  Eigen::Vector2d normal_world{-1.0, 0.0};           ///< unit, from the wall into the room
  double radius_m = 0.075;
  double card_half_width_m = 0.15;
};

/// An axis-aligned rectangular room, world frame [m].
struct Room {
  double x_min_m = 0.0;
  double y_min_m = 0.0;
  double x_max_m = 5.0;
  double y_max_m = 5.0;
  double height_m = 2.5;
};

struct StereoScene {
  Room room;
  std::vector<LandmarkDisk> disks;
};

/// The thesis's set-up in the 5 m x 5 m lab: five disks on the two walls that meet at the
/// corner (x_max, y_max): three on x = 5 m (one by the corner), two on y = 5 m.
StereoScene thesisStereoScene();

/// The image effects the renderer applies (what makes extraction non-trivial).
struct ImageEffects {
  double wall_grey = 110.0;       ///< [0, 255]
  double card_grey = 20.0;        ///< the black card
  double disk_grey = 235.0;       ///< the white disk
  double floor_grey = 70.0;
  double ceiling_grey = 150.0;
  /// Illumination falls linearly across the image by up to this fraction (uneven lighting),
  /// in a direction drawn per frame.
  double lighting_gradient = 0.3;
  double blur_sigma_px = 0.8;     ///< Gaussian optical blur
  double noise_std_grey = 3.0;    ///< additive sensor noise per pixel
  int supersampling = 4;          ///< samples per pixel side near edges
};

/// The true stereo camera of a simulated run and how often it takes a frame.
struct StereoTruth {
  /// The true camera: its corrections are the true lens maps (the estimator's defaults are the
  /// thesis's example; a calibration recovers the true ones).
  StereoCamera camera;
  double frame_rate_hz = 2.0;
  /// White noise on each pixel reading of stereo.csv and of the calibration pattern [px]: the
  /// image noise the thesis measured (2.666e-3 px^2). Extracting the disks from the rendered
  /// images gives 0.024 px RMS (docs/stereo-extraction.md): the renderer is kinder than a real
  /// camera, so the images are the easier of the two paths.
  double pixel_noise_std_px = 0.0516;
  /// Each landmark's true position differs from the map written to landmarks.csv by this much
  /// per axis (the survey's error) [m].
  double landmark_survey_std_m = 0.0;
  bool render_images = false;
  ImageEffects effects;
};

/// The simulated head: the thesis's camera at the platform's front (0.3 m ahead of its centre,
/// 0.5 m up), the thesis's example lens map on both cameras, frames at 2 Hz arriving 0.1 s
/// after exposure (a frame grabbed, transferred and read; the thesis does not state it), the
/// extraction's centroid noise, and a map surveyed to 1 mm (a laser distance meter's).
StereoTruth defaultStereoTruth();

}  // namespace omniloc
