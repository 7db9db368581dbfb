#pragma once
// Grey image files (PNG, 8 bits, lossless) of the run's images/ folder.

#include <string>

#include "omniloc/camera/grey_image.hpp"

namespace omniloc::vision {

/// Reads an 8-bit single-channel image (PNG, or any format OpenCV reads). Colour images are
/// refused, not converted: a colour file where the head's grey images belong is the wrong file.
/// Throws omniloc::io::InputError naming the file and the fault: no such file, empty, not a
/// readable image (truncated or damaged), colour or 16-bit, or not expected_width x
/// expected_height [px].
GreyImage readGreyImage(const std::string& path, int expected_width, int expected_height);

/// Writes `image` as a PNG, atomically (a failure leaves no half-written file). Throws
/// std::invalid_argument for an image whose pixel count does not match its size and
/// std::runtime_error naming the file when it cannot be written.
void writeGreyImage(const std::string& path, const GreyImage& image);

}  // namespace omniloc::vision
