#include "omniloc/vision/image_files.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "omniloc/io/input_error.hpp"

namespace omniloc::vision {

namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("omniloc_image_files_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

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

}  // namespace

TEST(ImageFiles, PngRoundTripIsLossless) {
  const fs::path dir = freshDir("roundtrip");
  const GreyImage image = gradientImage(64, 48);
  writeGreyImage((dir / "a.png").string(), image);
  const GreyImage back = readGreyImage((dir / "a.png").string(), 64, 48);
  EXPECT_EQ(back.width, 64);
  EXPECT_EQ(back.height, 48);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_FALSE(fs::exists(dir / "a.png.tmp"));
}

TEST(ImageFiles, DamagedFilesGiveClearErrors) {
  const fs::path dir = freshDir("damaged");
  expectImageError(dir / "missing.png", "no such file");

  std::ofstream(dir / "empty.png").close();
  expectImageError(dir / "empty.png", "empty file");

  std::ofstream(dir / "text.png") << "this is not an image\n";
  expectImageError(dir / "text.png", "not a readable image");

  writeGreyImage((dir / "whole.png").string(), gradientImage(64, 48));
  fs::copy_file(dir / "whole.png", dir / "truncated.png");
  fs::resize_file(dir / "truncated.png", fs::file_size(dir / "whole.png") / 2);
  expectImageError(dir / "truncated.png", "not a readable image");

  cv::imwrite((dir / "colour.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30)));
  expectImageError(dir / "colour.png", "3 channels (colour)");

  cv::imwrite((dir / "deep.png").string(), cv::Mat(48, 64, CV_16UC1, cv::Scalar(1000)));
  expectImageError(dir / "deep.png", "16-bit");

  writeGreyImage((dir / "small.png").string(), gradientImage(32, 48));
  expectImageError(dir / "small.png", "is 32 x 48 px, expected 64 x 48");

  expectImageError(dir, "is a directory");
}

TEST(ImageFiles, WritingRefusesAnInconsistentImage) {
  const fs::path dir = freshDir("write");
  GreyImage broken(4, 4);
  broken.pixels.pop_back();
  EXPECT_THROW(writeGreyImage((dir / "b.png").string(), broken), std::invalid_argument);
  EXPECT_THROW(writeGreyImage((dir / "no_such_dir" / "c.png").string(), gradientImage(4, 4)),
               std::runtime_error);
}

}  // namespace omniloc::vision
