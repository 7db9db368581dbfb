#include "omniloc/sim/camera_pattern.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

CameraPattern defaultCameraPattern() {
  CameraPattern pattern;
  for (int k = 0; k < 9; ++k) {
    pattern.markers_camera.emplace_back(1.0, 1.0 - 0.25 * k, 0.0);
  }
  return pattern;
}

CameraPatternRecording simulateCameraPattern(const StereoCamera& true_camera,
                                             const CameraPattern& pattern, int frames,
                                             double pixel_noise_std_px, std::uint64_t seed) {
  std::vector<StereoPixels> ideal;
  for (std::size_t k = 0; k < pattern.markers_camera.size(); ++k) {
    const std::optional<StereoPixels> pixels =
        projectMeasured(true_camera, pattern.markers_camera[k]);
    if (!pixels || !insideImages(true_camera.intrinsics, *pixels)) {
      throw std::invalid_argument("camera pattern: marker " + std::to_string(k) +
                                  " is not inside both images");
    }
    ideal.push_back(*pixels);
  }
  RandomStream noise(seed, NoiseSource::kCameraPattern);
  const double variance = pixel_noise_std_px * pixel_noise_std_px;
  CameraPatternRecording out;
  out.reserve(static_cast<std::size_t>(std::max(frames, 0)) * ideal.size());
  for (int f = 0; f < frames; ++f) {
    for (std::size_t k = 0; k < ideal.size(); ++k) {
      CameraPatternReading r;
      r.frame = f;
      r.marker = static_cast<std::int64_t>(k);
      r.p_camera = pattern.markers_camera[k];
      r.pixels = ideal[k];
      r.pixels.u_left += noise.normal(variance);
      r.pixels.v_left += noise.normal(variance);
      r.pixels.u_right += noise.normal(variance);
      r.pixels.v_right += noise.normal(variance);
      out.push_back(r);
    }
  }
  return out;
}

}  // namespace omniloc
