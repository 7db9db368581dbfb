#pragma once
// A GreyImage seen as an OpenCV matrix without a copy (private to src/vision).

#include <opencv2/core.hpp>

#include "omniloc/camera/grey_image.hpp"

namespace omniloc::vision {

/// A read-only view: the matrix borrows the image's pixels, so the image must outlive it.
inline cv::Mat cvView(const GreyImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

}  // namespace omniloc::vision
