#include "omniloc/vision/image_files.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"

namespace omniloc::vision {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw io::InputError(path, 0, 0, "", what);
}

std::vector<char> fileBytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    fail(path, "no such file");
  }
  if (fs::is_directory(path, ec)) {
    fail(path, "is a directory, expected an image file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    fail(path, "cannot be read");
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    fail(path, "empty file, expected a grey PNG image");
  }
  return bytes;
}

std::string channelsText(const cv::Mat& m) {
  return std::to_string(m.channels()) + " channel" + (m.channels() == 1 ? "" : "s");
}

}  // namespace

GreyImage readGreyImage(const std::string& path, int expected_width, int expected_height) {
  const std::vector<char> bytes = fileBytes(path);
  // Decoding from memory keeps OpenCV from guessing at the path; IMREAD_UNCHANGED keeps the
  // channels and depth, so a colour or 16-bit file is seen as such and refused.
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    fail(path, std::string("not a readable image (") + e.what() + ")");
  }
  if (decoded.empty()) {
    fail(path, "not a readable image (damaged, truncated or of an unknown format)");
  }
  if (decoded.depth() != CV_8U) {
    fail(path, "has " + std::to_string(8 * decoded.elemSize1()) +
                   "-bit samples, expected an 8-bit grey image");
  }
  if (decoded.channels() != 1) {
    fail(path, "has " + channelsText(decoded) +
                   " (colour), expected a grey image with 1 channel; colour is not converted");
  }
  if (decoded.cols != expected_width || decoded.rows != expected_height) {
    fail(path, "is " + std::to_string(decoded.cols) + " x " + std::to_string(decoded.rows) +
                   " px, expected " + std::to_string(expected_width) + " x " +
                   std::to_string(expected_height) + " (the camera's image size)");
  }
  GreyImage image(decoded.cols, decoded.rows);
  for (int v = 0; v < decoded.rows; ++v) {
    const std::uint8_t* row = decoded.ptr<std::uint8_t>(v);
    std::copy(row, row + decoded.cols,
              image.pixels.begin() + static_cast<std::ptrdiff_t>(v) * decoded.cols);
  }
  return image;
}

void writeGreyImage(const std::string& path, const GreyImage& image) {
  if (image.empty() || image.pixels.size() != static_cast<std::size_t>(image.width) *
                                                  static_cast<std::size_t>(image.height)) {
    throw std::invalid_argument(path + ": image is empty or its pixels do not match its size");
  }
  const cv::Mat view(image.height, image.width, CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", view, png)) {
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  io::writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace omniloc::vision
