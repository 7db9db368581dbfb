#pragma once
// The whole extraction of one stereo pair: disks in each image, then the left/right pairs.

#include <vector>

#include "omniloc/camera/grey_image.hpp"
#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/vision/extraction_config.hpp"
#include "omniloc/vision/landmark_blobs.hpp"
#include "omniloc/vision/stereo_matching.hpp"

namespace omniloc::vision {

struct ExtractionCounters {
  int pairs = 0;
  BlobCounters left;
  BlobCounters right;
  MatchCounters matches;
  ExtractionCounters& operator+=(const ExtractionCounters& other);
};

struct StereoExtraction {
  std::vector<StereoPixels> landmarks;  ///< raw readings [px], no landmark id
  ExtractionCounters counters;
};

/// Extracts and matches one pair. Images must have the camera's size (std::invalid_argument
/// otherwise). No association to the map: the estimator associates each reading by its
/// predicted position.
StereoExtraction extractStereoLandmarks(const GreyImage& left, const GreyImage& right,
                                        const StereoCamera& camera,
                                        const ExtractionConfig& config = {});

}  // namespace omniloc::vision
