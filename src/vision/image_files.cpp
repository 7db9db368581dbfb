#include "omniloc/vision/image_files.hpp"

#include <png.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"

// PNG through libpng's simplified API (1.6): OpenCV's imgcodecs would do the same, but loading it
// pulls in some 130 shared libraries (GDAL, GDCM, OpenEXR, ...), about 0.1 s at every start of
// the CLI, estimate included (docs/performance.md).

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

/// Frees libpng's decoder state on every path out (png_image_free is a no-op once finished).
struct PngReader {
  png_image image{};
  PngReader() { image.version = PNG_IMAGE_VERSION; }
  ~PngReader() { png_image_free(&image); }
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;
};

std::string libpngMessage(const png_image& image) {
  return std::string(" (") + image.message + ")";
}

int channelCount(png_uint_32 format) {
  return static_cast<int>(PNG_IMAGE_SAMPLE_CHANNELS(format));
}

}  // namespace

GreyImage readGreyImage(const std::string& path, int expected_width, int expected_height) {
  const std::vector<char> bytes = fileBytes(path);
  PngReader reader;
  if (png_image_begin_read_from_memory(&reader.image, bytes.data(), bytes.size()) == 0) {
    fail(path, "not a readable image (not a PNG, or damaged" + libpngMessage(reader.image) + ")");
  }
  // The file's own format: colour and 16-bit files are refused, not converted, since a colour
  // file where the head's grey images belong is the wrong file.
  const png_uint_32 format = reader.image.format;
  if ((format & PNG_FORMAT_FLAG_COLOR) != 0 || (format & PNG_FORMAT_FLAG_ALPHA) != 0) {
    const int channels = channelCount(format);
    fail(path, "has " + std::to_string(channels) + " channel" + (channels == 1 ? "" : "s") +
                   " (colour), expected a grey image with 1 channel; colour is not converted");
  }
  if ((format & PNG_FORMAT_FLAG_LINEAR) != 0) {
    fail(path, "has 16-bit samples, expected an 8-bit grey image");
  }
  const int width = static_cast<int>(reader.image.width);
  const int height = static_cast<int>(reader.image.height);
  if (width != expected_width || height != expected_height) {
    fail(path, "is " + std::to_string(width) + " x " + std::to_string(height) + " px, expected " +
                   std::to_string(expected_width) + " x " + std::to_string(expected_height) +
                   " (the camera's image size)");
  }
  GreyImage image(width, height);
  reader.image.format = PNG_FORMAT_GRAY;
  if (png_image_finish_read(&reader.image, nullptr, image.pixels.data(), width, nullptr) == 0) {
    fail(path, "not a readable image (truncated or damaged" + libpngMessage(reader.image) + ")");
  }
  return image;
}

void writeGreyImage(const std::string& path, const GreyImage& image) {
  if (image.empty() || image.pixels.size() != static_cast<std::size_t>(image.width) *
                                                  static_cast<std::size_t>(image.height)) {
    throw std::invalid_argument(path + ": image is empty or its pixels do not match its size");
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_GRAY;
  png_alloc_size_t size = 0;
  // First call sizes the buffer, the second fills it.
  if (png_image_write_to_memory(&png, nullptr, &size, 0, image.pixels.data(), image.width,
                                nullptr) == 0) {
    throw std::runtime_error(path + ": PNG encoding failed" + libpngMessage(png));
  }
  std::string encoded(size, '\0');
  if (png_image_write_to_memory(&png, encoded.data(), &size, 0, image.pixels.data(), image.width,
                                nullptr) == 0) {
    throw std::runtime_error(path + ": PNG encoding failed" + libpngMessage(png));
  }
  encoded.resize(size);
  io::writeFileAtomically(path, encoded);
}

}  // namespace omniloc::vision
