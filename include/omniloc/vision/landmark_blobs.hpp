#pragma once
// Landmark disks in one grey image: bright blobs on a darker local background, checked for
// size and shape, with a sub-pixel intensity centroid.

#include <vector>

#include "omniloc/camera/grey_image.hpp"
#include "omniloc/vision/extraction_config.hpp"

namespace omniloc::vision {

/// A disk's image: its centroid (pixel (i, j) is at u = i, v = j) and size [px, px^2].
struct LandmarkBlob {
  double u_px = 0.0;
  double v_px = 0.0;
  double area_px2 = 0.0;  ///< pixels above the threshold
  /// The disk's vertical extent [px], 4 sqrt(second central moment of v): for an ellipse with
  /// vertical semi-axis a it is 2 a, so it tracks the disk's depth as 2 r f / depth.
  double height_px = 0.0;
  /// Its horizontal extent [px], 4 sqrt(second central moment of u) with the centroid's
  /// weights (blur included): the matcher compares the two images' to correct the centroid of
  /// a disk seen at an angle.
  double width_px = 0.0;
};

/// What happened to the blobs of one image. Every component above the threshold is counted
/// once: accepted + each rejection = components.
struct BlobCounters {
  int components = 0;
  int accepted = 0;
  int rejected_area = 0;    ///< outside [min_area, max_area]
  int rejected_shape = 0;   ///< aspect or fill ratio not that of a disk
  int rejected_border = 0;  ///< touches the image border: a partly visible disk
  /// not brighter than all its surroundings (min_island_contrast_grey): a patch of wall
  /// enclosed by dark cards
  int rejected_contrast = 0;
  BlobCounters& operator+=(const BlobCounters& other);
};

/// The landmark disks of `image`, in order of increasing v then u. `counters` (optional)
/// receives the blob counts. Throws std::invalid_argument for an empty image or a bad config.
std::vector<LandmarkBlob> extractLandmarkBlobs(const GreyImage& image,
                                               const ExtractionConfig& config,
                                               BlobCounters* counters = nullptr);

}  // namespace omniloc::vision
