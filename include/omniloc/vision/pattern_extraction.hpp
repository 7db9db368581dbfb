#pragma once
// The camera calibration pattern (thesis 5.6.1) in a stereo pair: its disks extracted and
// matched as the landmarks are, then assigned to the pattern's known markers by their order
// across the image. The readings feed calibrateCamera.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "omniloc/camera/camera_pattern_reading.hpp"
#include "omniloc/camera/grey_image.hpp"
#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/vision/extraction_config.hpp"
#include "omniloc/vision/stereo_extraction.hpp"

namespace omniloc::vision {

/// The extraction thresholds for a pattern of disks of `disk_radius_m` facing the head: the
/// defaults, with the matcher's size test (which predicts a pair's disparity from the disk's
/// apparent size) on the pattern's radius instead of the landmarks', and no perspective
/// correction (a disk facing the head has no tilt to correct, and the correction would take
/// the lens maps' unknown difference for one).
ExtractionConfig patternExtractionConfig(double disk_radius_m);

/// One frame of the pattern.
struct PatternFrame {
  /// One reading per marker, in the order of `markers_camera`; empty when the frame is skipped.
  std::vector<CameraPatternReading> readings;
  /// Why the frame is skipped (empty when it is used), for the report.
  std::string skipped_because;
  ExtractionCounters counters;
};

/// Extracts the pair with `config` and assigns the matched disks to `markers_camera` (the
/// camera frame: x depth, y left, z up [m]) by their order across the left image: the k-th
/// matched pair from the left is the marker with the k-th smallest pinhole column (for the
/// default row at one depth, y from + to -). `nominal_camera` is what is known before the
/// calibration (intrinsics, row band, and lens maps near the true ones); its measured projection
/// of each marker is where the marker is looked for.
///
/// The frame is skipped, not guessed, when it does not show exactly one matched pair per marker,
/// or when a pair lies farther from its marker's nominal column than half the gap to the
/// neighbouring markers' (a false disk in place of a missing one would otherwise shift the
/// whole row by one marker). Throws std::invalid_argument for fewer than two markers, a marker
/// not in front of both cameras, or two markers closer than 1 px in the left image (the order
/// would not tell them apart), and as extractStereoLandmarks for images of the wrong size.
PatternFrame extractPatternFrame(const GreyImage& left, const GreyImage& right,
                                 const StereoCamera& nominal_camera,
                                 const std::vector<Eigen::Vector3d>& markers_camera,
                                 std::int64_t frame, const ExtractionConfig& config);

}  // namespace omniloc::vision
