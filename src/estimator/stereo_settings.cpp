#include "omniloc/estimator/stereo_settings.hpp"

#include <stdexcept>

namespace omniloc {

std::string toString(StereoLandmarkFilter filter) {
  return filter == StereoLandmarkFilter::kAugmented ? "augmented" : "map";
}

StereoLandmarkFilter parseStereoLandmarkFilter(const std::string& text) {
  if (text == "map") {
    return StereoLandmarkFilter::kMap;
  }
  if (text == "augmented") {
    return StereoLandmarkFilter::kAugmented;
  }
  throw std::invalid_argument("landmark filter must be map or augmented, not '" + text + "'");
}

}  // namespace omniloc
