#include "omniloc/vision/pattern_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

namespace omniloc::vision {

namespace {

/// Where the nominal head reads each marker, and the markers' indices in left-to-right order.
struct MarkerColumns {
  std::vector<StereoPixels> nominal;  ///< per marker, through the nominal lens maps [px]
  std::vector<std::size_t> order;     ///< marker indices by increasing pinhole column u_left
  std::vector<double> half_gap_px;    ///< per marker: half the gap to its nearest neighbour
};

MarkerColumns markerColumns(const StereoCamera& camera,
                            const std::vector<Eigen::Vector3d>& markers_camera) {
  if (markers_camera.size() < 2) {
    throw std::invalid_argument("camera pattern: needs at least 2 markers, got " +
                                std::to_string(markers_camera.size()));
  }
  MarkerColumns m;
  std::vector<double> pinhole_u;
  for (std::size_t k = 0; k < markers_camera.size(); ++k) {
    const std::optional<StereoPixels> pinhole =
        projectPinhole(camera.intrinsics, markers_camera[k]);
    const std::optional<StereoPixels> measured = projectMeasured(camera, markers_camera[k]);
    if (!pinhole || !measured) {
      throw std::invalid_argument("camera pattern: marker " + std::to_string(k) +
                                  " is not in front of both cameras");
    }
    pinhole_u.push_back(pinhole->u_left);
    m.nominal.push_back(*measured);
  }
  m.order.resize(markers_camera.size());
  std::iota(m.order.begin(), m.order.end(), std::size_t{0});
  std::sort(m.order.begin(), m.order.end(),
            [&](std::size_t a, std::size_t b) { return pinhole_u[a] < pinhole_u[b]; });
  m.half_gap_px.assign(markers_camera.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i + 1 < m.order.size(); ++i) {
    const std::size_t a = m.order[i];
    const std::size_t b = m.order[i + 1];
    const double gap = pinhole_u[b] - pinhole_u[a];
    if (!(gap >= 1.0)) {
      throw std::invalid_argument("camera pattern: markers " + std::to_string(a) + " and " +
                                  std::to_string(b) +
                                  " image less than 1 px apart in the left image; their order "
                                  "across the image cannot tell them apart");
    }
    m.half_gap_px[a] = std::min(m.half_gap_px[a], 0.5 * gap);
    m.half_gap_px[b] = std::min(m.half_gap_px[b], 0.5 * gap);
  }
  return m;
}

}  // namespace

ExtractionConfig patternExtractionConfig(double disk_radius_m) {
  ExtractionConfig config;
  config.landmark_radius_m = disk_radius_m;
  // The pattern's disks face the head, so their images are circles about the image of the
  // centre and there is nothing to correct. The correction would read the two images' width
  // difference as a tilt, and before this calibration that difference is the two lens maps'
  // unknown scales: with the nominal maps and a true head 1.5 % apart it moved the markers'
  // columns by -0.12 to +0.25 px across the image.
  config.correct_perspective = false;
  return config;
}

PatternFrame extractPatternFrame(const GreyImage& left, const GreyImage& right,
                                 const StereoCamera& nominal_camera,
                                 const std::vector<Eigen::Vector3d>& markers_camera,
                                 std::int64_t frame, const ExtractionConfig& config) {
  const MarkerColumns columns = markerColumns(nominal_camera, markers_camera);
  const StereoExtraction pair = extractStereoLandmarks(left, right, nominal_camera, config);
  PatternFrame out;
  out.counters = pair.counters;
  if (pair.landmarks.size() != markers_camera.size()) {
    out.skipped_because = std::to_string(pair.landmarks.size()) + " matched disks, " +
                          std::to_string(markers_camera.size()) + " markers";
    return out;
  }
  // matchStereoBlobs returns the pairs by increasing u_left, the order of `columns.order`.
  std::vector<CameraPatternReading> readings(markers_camera.size());
  for (std::size_t i = 0; i < columns.order.size(); ++i) {
    const std::size_t k = columns.order[i];
    const StereoPixels& pixels = pair.landmarks[i];
    const double off_px = pixels.u_left - columns.nominal[k].u_left;
    if (!(std::abs(off_px) < columns.half_gap_px[k])) {
      out.skipped_because = "disk " + std::to_string(i) + " from the left lies " +
                            std::to_string(off_px) + " px from marker " + std::to_string(k) +
                            "'s nominal column (more than half the gap to its neighbour)";
      return out;
    }
    readings[k] = {frame, static_cast<std::int64_t>(k), markers_camera[k], pixels};
  }
  out.readings = std::move(readings);
  return out;
}

}  // namespace omniloc::vision
