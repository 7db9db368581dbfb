#include "omniloc/vision/image_files.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "omniloc/io/input_error.hpp"
#include "support/temp_path.hpp"

namespace omniloc::vision {

namespace {

namespace fs = std::filesystem;

GreyImage gradientImage(int width, int height) {
  GreyImage image(width, height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      image.at(u, v) = static_cast<std::uint8_t>((7 * u + 13 * v) % 256);
    }
  }
  return image;
}

/// Expects readGreyImage(path, 64, 48) to throw an InputError naming the file and `what`.
void expectImageError(const fs::path& path, const std::string& what) {
  try {
    readGreyImage(path.string(), 64, 48);
    FAIL() << "expected an InputError for " << path;
  } catch (const io::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

/// Writes a 64 x 48 PNG of `format` (libpng's simplified formats), all samples `value`.
void writePng(const fs::path& path, png_uint_32 format, unsigned value) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = 64;
  png.height = 48;
  png.format = format;
  const std::size_t samples = 64 * 48 * PNG_IMAGE_SAMPLE_CHANNELS(format);
  if ((format & PNG_FORMAT_FLAG_LINEAR) != 0) {
    const std::vector<png_uint_16> pixels(samples, static_cast<png_uint_16>(value));
    ASSERT_NE(png_image_write_to_file(&png, path.c_str(), 0, pixels.data(), 0, nullptr), 0);
  } else {
    const std::vector<png_byte> pixels(samples, static_cast<png_byte>(value));
    ASSERT_NE(png_image_write_to_file(&png, path.c_str(), 0, pixels.data(), 0, nullptr), 0);
  }
}

}  // namespace

TEST(ImageFiles, PngRoundTripIsLossless) {
  const fs::path dir = testing::freshTempFolder("roundtrip");
  const GreyImage image = gradientImage(64, 48);
  writeGreyImage((dir / "a.png").string(), image);
  const GreyImage back = readGreyImage((dir / "a.png").string(), 64, 48);
  EXPECT_EQ(back.width, 64);
  EXPECT_EQ(back.height, 48);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_FALSE(fs::exists(dir / "a.png.tmp"));
}

TEST(ImageFiles, DamagedFilesGiveClearErrors) {
  const fs::path dir = testing::freshTempFolder("damaged");
  expectImageError(dir / "missing.png", "no such file");

  std::ofstream(dir / "empty.png").close();
  expectImageError(dir / "empty.png", "empty file");

  std::ofstream(dir / "text.png") << "this is not an image\n";
  expectImageError(dir / "text.png", "not a readable image");

  writeGreyImage((dir / "whole.png").string(), gradientImage(64, 48));
  fs::copy_file(dir / "whole.png", dir / "truncated.png");
  fs::resize_file(dir / "truncated.png", fs::file_size(dir / "whole.png") / 2);
  expectImageError(dir / "truncated.png", "not a readable image");

  writePng(dir / "colour.png", PNG_FORMAT_RGB, 20);
  expectImageError(dir / "colour.png", "3 channels (colour)");

  writePng(dir / "deep.png", PNG_FORMAT_LINEAR_Y, 1000);
  expectImageError(dir / "deep.png", "16-bit");

  writeGreyImage((dir / "small.png").string(), gradientImage(32, 48));
  expectImageError(dir / "small.png", "is 32 x 48 px, expected 64 x 48");

  expectImageError(dir, "is a directory");
}

TEST(ImageFiles, WritingRefusesAnInconsistentImage) {
  const fs::path dir = testing::freshTempFolder("write");
  GreyImage broken(4, 4);
  broken.pixels.pop_back();
  EXPECT_THROW(writeGreyImage((dir / "b.png").string(), broken), std::invalid_argument);
  EXPECT_THROW(writeGreyImage((dir / "no_such_dir" / "c.png").string(), gradientImage(4, 4)),
               std::runtime_error);
}

}  // namespace omniloc::vision
