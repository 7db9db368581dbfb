#pragma once
// Pairs the left and right images' disks of one stereo frame (the rectified pair's epipolar
// rule with the camera's disparity limits and the disks' known size).

#include <vector>

#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/vision/extraction_config.hpp"
#include "omniloc/vision/landmark_blobs.hpp"

namespace omniloc::vision {

/// What happened to the blobs of one pair. Each left blob is matched, unmatched or ambiguous;
/// right blobs that end in no pair and in no ambiguity are unmatched_right.
struct MatchCounters {
  int matched = 0;
  int unmatched_left = 0;
  int unmatched_right = 0;
  int ambiguous = 0;  ///< left blobs with two or more candidates, or whose candidate has two
  MatchCounters& operator+=(const MatchCounters& other);
};

/// A right blob is a candidate for a left blob when
/// - their rows differ by at most camera.row_band_px;
/// - the raw disparity u_left - u_right is positive, and the pair triangulates (camera's
///   min_disparity_px and max_range_m, see triangulate()) no nearer than config.min_range_m;
/// - their areas differ by at most config.max_area_ratio, and the disparity is within
///   config.disparity_size_tolerance of the one the left blob's height predicts.
/// A pair is reported only when each is the other's only candidate; nothing is guessed. With
/// config.correct_perspective its columns are moved from the centroids (the centres of the
/// disk's image ellipses) to the image of the disk's centre. Output in order of increasing
/// u_left.
std::vector<StereoPixels> matchStereoBlobs(const std::vector<LandmarkBlob>& left,
                                           const std::vector<LandmarkBlob>& right,
                                           const StereoCamera& camera,
                                           const ExtractionConfig& config,
                                           MatchCounters* counters = nullptr);

}  // namespace omniloc::vision
