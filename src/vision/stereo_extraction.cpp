#include "omniloc/vision/stereo_extraction.hpp"

#include <stdexcept>
#include <string>

namespace omniloc::vision {

namespace {

void requireSize(const GreyImage& image, const StereoIntrinsics& in, const char* side) {
  if (image.width != in.width_px || image.height != in.height_px) {
    throw std::invalid_argument(std::string("extractStereoLandmarks: ") + side + " image is " +
                                std::to_string(image.width) + " x " + std::to_string(image.height) +
                                ", the camera's is " + std::to_string(in.width_px) + " x " +
                                std::to_string(in.height_px));
  }
}

}  // namespace

ExtractionCounters& ExtractionCounters::operator+=(const ExtractionCounters& o) {
  pairs += o.pairs;
  left += o.left;
  right += o.right;
  matches += o.matches;
  return *this;
}

StereoExtraction extractStereoLandmarks(const GreyImage& left, const GreyImage& right,
                                        const StereoCamera& camera,
                                        const ExtractionConfig& config) {
  requireSize(left, camera.intrinsics, "left");
  requireSize(right, camera.intrinsics, "right");
  StereoExtraction out;
  out.counters.pairs = 1;
  const std::vector<LandmarkBlob> left_blobs =
      extractLandmarkBlobs(left, config, &out.counters.left);
  const std::vector<LandmarkBlob> right_blobs =
      extractLandmarkBlobs(right, config, &out.counters.right);
  out.landmarks = matchStereoBlobs(left_blobs, right_blobs, camera, config, &out.counters.matches);
  return out;
}

}  // namespace omniloc::vision
