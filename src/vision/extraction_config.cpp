#include "omniloc/vision/extraction_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace omniloc::vision {

namespace {

void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) {
    throw std::invalid_argument("extraction config: " + field + " " + why);
  }
}

bool positive(double value) {
  return std::isfinite(value) && value > 0.0;
}

}  // namespace

void validate(const ExtractionConfig& c) {
  require(c.background_window_px >= 3 && c.background_window_px % 2 == 1, "background_window_px",
          "must be an odd number >= 3");
  require(positive(c.min_contrast_grey) && c.min_contrast_grey < 255.0, "min_contrast_grey",
          "must be in (0, 255)");
  require(positive(c.min_area_px2) && positive(c.max_area_px2) && c.min_area_px2 <= c.max_area_px2,
          "min_area_px2/max_area_px2", "must be > 0 with min <= max");
  require(positive(c.min_fill_ratio) && positive(c.max_fill_ratio) &&
              c.min_fill_ratio <= c.max_fill_ratio,
          "min_fill_ratio/max_fill_ratio", "must be > 0 with min <= max");
  require(std::isfinite(c.max_aspect_ratio) && c.max_aspect_ratio >= 1.0, "max_aspect_ratio",
          "must be >= 1");
  require(c.centroid_margin_px >= 0, "centroid_margin_px", "must be >= 0");
  require(std::isfinite(c.min_island_contrast_grey) && c.min_island_contrast_grey >= 0.0,
          "min_island_contrast_grey", "must be >= 0");
  require(std::isfinite(c.landmark_radius_m) && c.landmark_radius_m >= 0.0, "landmark_radius_m",
          "must be >= 0 (0: no size test)");
  require(positive(c.disparity_size_tolerance), "disparity_size_tolerance", "must be > 0");
  require(std::isfinite(c.max_area_ratio) && c.max_area_ratio >= 1.0, "max_area_ratio",
          "must be >= 1");
  require(std::isfinite(c.min_range_m) && c.min_range_m >= 0.0, "min_range_m", "must be >= 0");
}

}  // namespace omniloc::vision
