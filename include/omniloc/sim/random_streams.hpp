#pragma once
// Seeded random streams, one per noise source, so adding a source leaves the others unchanged.

#include <cstdint>
#include <random>

namespace omniloc {

/// Identifiers of the simulator's noise sources. Append only: values seed the streams.
enum class NoiseSource : std::uint64_t {
  kWheelSlip = 1,
  kGyro = 2,
  kTrackerNoise = 3,
  kTrackerSurvey = 4,
  kWheelSlipCommon = 5,
  kTrackerField = 6,
  kStereoPixels = 7,      ///< white noise on the stereo readings (stereo.csv)
  kStereoImages = 8,      ///< the rendered images' grey-level noise
  kCameraPattern = 9,     ///< the camera calibration pattern's readings
  kLandmarkSurvey = 10,   ///< the error of the surveyed landmark map
  kSurveyPlacement = 11,  ///< where the tracker survey's probe actually stood
  kPlatformOffsets = 12,  ///< per-lab radius errors and steering offsets (realistic truth)
  kGyroDriftWander = 13,  ///< the drift's Gauss-Markov wander
  kSlipBursts = 14,       ///< which odometry intervals are slip bursts
  kTrackerDelayJitter = 15,
};

/// A reproducible normal generator for one noise source of one seed.
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, NoiseSource source);
  /// A draw from N(0, variance); 0 when variance is 0.
  double normal(double variance);
  /// A draw from the uniform distribution on [lo, hi).
  double uniform(double lo, double hi);

 private:
  std::mt19937_64 engine_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace omniloc
