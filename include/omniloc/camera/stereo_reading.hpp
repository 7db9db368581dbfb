#pragma once
// One landmark's readings in one stereo frame: a row of stereo.csv.

#include <cstdint>

#include "omniloc/camera/stereo_camera.hpp"

namespace omniloc {

struct StereoReading {
  double t_s = 0.0;  ///< the frame's arrival time [s] (exposure = t - StereoCamera::delay_s)
  std::int64_t frame = 0;
  std::int64_t landmark_id = -1;  ///< -1: not identified (the estimator associates it)
  StereoPixels pixels;            ///< raw readings [px]
};

}  // namespace omniloc
