#pragma once
// A stereo head for the camera calibration tests.

#include "omniloc/camera/stereo_camera.hpp"

namespace omniloc::testing {

/// A head whose lenses differ from the defaults and from each other (1.5 % apart in scale):
/// uncorrected, its depth at 1 m is off by about 14-17 %, as the thesis found before its
/// calibration. The calibration tests recover these maps.
inline StereoCamera trueCamera() {
  StereoCamera camera;
  camera.left_correction = {2.0e-5, 0.985, 4.0};
  camera.right_correction = {5.0e-5, 0.97, -1.0};
  return camera;
}

}  // namespace omniloc::testing
