#pragma once
// A grey image held by value: 8 bits per pixel, rows top to bottom, no padding.

#include <cstdint>
#include <vector>

namespace omniloc {

struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< width * height, row-major

  GreyImage() = default;
  GreyImage(int w, int h, std::uint8_t fill = 0)
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
  std::uint8_t& at(int u, int v) { return pixels[static_cast<std::size_t>(v) * width + u]; }
  std::uint8_t at(int u, int v) const { return pixels[static_cast<std::size_t>(v) * width + u]; }
  bool empty() const { return pixels.empty(); }
};

}  // namespace omniloc
