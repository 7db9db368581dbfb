#include "omniloc/vision/stereo_matching.hpp"

#include <algorithm>
#include <cmath>

namespace omniloc::vision {

namespace {

bool similarArea(const LandmarkBlob& a, const LandmarkBlob& b, double max_ratio) {
  const double ratio = a.area_px2 / b.area_px2;
  return ratio <= max_ratio && ratio >= 1.0 / max_ratio;
}

/// The disparity a disk of radius r at the blob's apparent height has: height = 2 r f / depth
/// and disparity = baseline f / depth.
bool sizeConsistent(const LandmarkBlob& left, double disparity_px, double baseline_m,
                    const ExtractionConfig& c) {
  if (c.landmark_radius_m <= 0.0) {
    return true;
  }
  const double predicted = baseline_m * left.height_px / (2.0 * c.landmark_radius_m);
  return std::abs(disparity_px - predicted) <= c.disparity_size_tolerance * predicted;
}

bool candidate(const LandmarkBlob& left, const LandmarkBlob& right, const StereoCamera& camera,
               const ExtractionConfig& c) {
  if (std::abs(left.v_px - right.v_px) > camera.row_band_px) {
    return false;
  }
  const StereoPixels pixels{left.u_px, left.v_px, right.u_px, right.v_px};
  if (!(pixels.disparity() > 0.0)) {
    return false;
  }
  if (!similarArea(left, right, c.max_area_ratio) ||
      !sizeConsistent(left, pixels.disparity(), camera.intrinsics.baseline_m, c)) {
    return false;
  }
  const std::optional<TriangulatedPoint> point = triangulate(camera, pixels);
  return point && point->p_camera.norm() >= c.min_range_m;
}

/// The reading of a matched pair: its two centroids, corrected for the disk's tilt (see
/// ExtractionConfig::correct_perspective). Worked in pinhole columns, where the geometry holds:
/// the disk's horizontal diameter has ends P1, P2 at depths Z1, Z2, imaged at e -+ a (e the
/// ellipse's centre, the centroid; a its horizontal semi-axis). The centre's image is the ends'
/// depth-weighted mean, e + a (Z2 - Z1) / (Z1 + Z2) = e + a (d1 - d2) / (d1 + d2) in terms of
/// the ends' disparities (the ellipse's centre lies towards the nearer end). The two images see the
/// same ends, so d1 - d2 = 2 (a_R - a_L) and d1 + d2 = 2 (e_L - e_R). a_R - a_L comes from the
/// blobs' widths, whose squares differ by a_R^2 - a_L^2 (the blur adds the same to both).
StereoPixels pairReading(const LandmarkBlob& left, const LandmarkBlob& right,
                         const StereoCamera& camera, const ExtractionConfig& c) {
  StereoPixels out{left.u_px, left.v_px, right.u_px, right.v_px};
  if (!c.correct_perspective) {
    return out;
  }
  const PixelCorrection& lens_left = camera.left_correction;
  const PixelCorrection& lens_right = camera.right_correction;
  const double e_left = lens_left.pinhole(left.u_px);
  const double e_right = lens_right.pinhole(right.u_px);
  const double disparity = e_left - e_right;
  const double slope_left = lens_left.slope(e_left);
  const double slope_right = lens_right.slope(e_right);
  const double a_left = 0.5 * left.width_px / slope_left;
  const double a_right = 0.5 * right.width_px / slope_right;
  if (!(disparity > 0.0) || !(a_left + a_right > 0.0)) {
    return out;  // candidate() triangulated the pair, so only a degenerate blob gets here
  }
  const double a_difference = (a_right * a_right - a_left * a_left) / (a_left + a_right);
  // Back to measured columns through the lens map's local slope (the shift is < ~1 px).
  out.u_left += slope_left * a_left * a_difference / disparity;
  out.u_right += slope_right * a_right * a_difference / disparity;
  return out;
}

}  // namespace

MatchCounters& MatchCounters::operator+=(const MatchCounters& o) {
  matched += o.matched;
  unmatched_left += o.unmatched_left;
  unmatched_right += o.unmatched_right;
  ambiguous += o.ambiguous;
  return *this;
}

std::vector<StereoPixels> matchStereoBlobs(const std::vector<LandmarkBlob>& left,
                                           const std::vector<LandmarkBlob>& right,
                                           const StereoCamera& camera,
                                           const ExtractionConfig& config,
                                           MatchCounters* counters) {
  // A few blobs per image: the all-pairs table is the simplest correct rule.
  std::vector<std::vector<std::size_t>> of_left(left.size());
  std::vector<int> candidates_of_right(right.size(), 0);
  for (std::size_t l = 0; l < left.size(); ++l) {
    for (std::size_t r = 0; r < right.size(); ++r) {
      if (candidate(left[l], right[r], camera, config)) {
        of_left[l].push_back(r);
        ++candidates_of_right[r];
      }
    }
  }
  MatchCounters local;
  std::vector<bool> right_used(right.size(), false);
  std::vector<StereoPixels> out;
  for (std::size_t l = 0; l < left.size(); ++l) {
    if (of_left[l].empty()) {
      ++local.unmatched_left;
      continue;
    }
    for (std::size_t r : of_left[l]) {
      right_used[r] = true;  // in a pair or in an ambiguity: not "unmatched"
    }
    const std::size_t r = of_left[l].front();
    if (of_left[l].size() > 1 || candidates_of_right[r] > 1) {
      ++local.ambiguous;
      continue;
    }
    ++local.matched;
    out.push_back(pairReading(left[l], right[r], camera, config));
  }
  local.unmatched_right = static_cast<int>(std::count(right_used.begin(), right_used.end(), false));
  std::sort(out.begin(), out.end(),
            [](const StereoPixels& a, const StereoPixels& b) { return a.u_left < b.u_left; });
  if (counters != nullptr) {
    *counters = local;
  }
  return out;
}

}  // namespace omniloc::vision
