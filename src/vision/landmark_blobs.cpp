#include "omniloc/vision/landmark_blobs.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "opencv_view.hpp"

namespace omniloc::vision {

namespace {

/// Width of the ring beyond the grown blob whose median grey is the local background [px].
constexpr int kRingWidthPx = 2;

/// The image less its local background: a grey opening (erosion then dilation) removes every
/// bright structure narrower than the window and keeps large areas and linear lighting ramps,
/// so the result is near 0 except on the disks, whatever the illumination.
cv::Mat brightDetail(const cv::Mat& image, int window_px) {
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {window_px, window_px});
  cv::Mat detail;
  cv::morphologyEx(image, detail, cv::MORPH_TOPHAT, kernel);
  return detail;
}

enum class Verdict { kAccepted, kArea, kShape, kBorder, kContrast };

/// The box the centroid reads (the blob, its grown edge and the background ring) must lie in
/// the image, or the disk may be cut by the border.
Verdict judge(const cv::Mat& stats, int label, const cv::Size& size, const ExtractionConfig& c) {
  const int x = stats.at<int>(label, cv::CC_STAT_LEFT);
  const int y = stats.at<int>(label, cv::CC_STAT_TOP);
  const int w = stats.at<int>(label, cv::CC_STAT_WIDTH);
  const int h = stats.at<int>(label, cv::CC_STAT_HEIGHT);
  const double area = stats.at<int>(label, cv::CC_STAT_AREA);
  const int reach = c.centroid_margin_px + kRingWidthPx;
  if (x - reach < 0 || y - reach < 0 || x + w + reach > size.width || y + h + reach > size.height) {
    return Verdict::kBorder;
  }
  if (area < c.min_area_px2 || area > c.max_area_px2) {
    return Verdict::kArea;
  }
  const double aspect = static_cast<double>(std::max(w, h)) / std::min(w, h);
  const double fill = area / (0.25 * std::numbers::pi * w * h);
  if (aspect > c.max_aspect_ratio || fill < c.min_fill_ratio || fill > c.max_fill_ratio) {
    return Verdict::kShape;
  }
  return Verdict::kAccepted;
}

cv::Mat grow(const cv::Mat& mask, int by_px) {
  if (by_px == 0) {
    return mask.clone();
  }
  cv::Mat grown;
  const cv::Mat kernel =
      cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * by_px + 1, 2 * by_px + 1});
  cv::dilate(mask, grown, kernel);
  return grown;
}

/// The element of rank floor(fraction * size) (0.5: the median, the upper one of an even
/// count); reorders `values`, which must not be empty.
double quantileOf(std::vector<std::uint8_t>& values, double fraction) {
  const auto rank = std::min(
      values.size() - 1, static_cast<std::size_t>(fraction * static_cast<double>(values.size())));
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(rank);
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

/// A blob as measured, and how much brighter it is than its surroundings.
struct Measured {
  LandmarkBlob blob;
  /// Upper decile of the blob's own pixels less the upper decile of the ring [grey]. Deciles,
  /// not maxima, so that one noisy pixel decides nothing; the ring's upper decile is the wall
  /// as soon as a tenth of the ring lies on it, which is what gives a wall patch away.
  double island_contrast_grey = 0.0;
};

/// Intensity-weighted centroid of the blob grown by the margin (its blurred edge), weights =
/// grey less the upper decile of the ring beyond, clipped at 0. Subtracting the brightest of
/// the surroundings keeps everything around the disk out of the centroid: the card, the wall
/// beyond a small card's margin, and the other wall where a card is cut by a corner (disk 3 of
/// the thesis scene, 2.5 cm of card between it and the wall y = 5: with the ring's median, a
/// strip of that wall inside the margin pulled its centroid 0.2-0.5 px towards the corner).
/// The weights stay symmetric about the disk's image, so its centroid is the image's centre;
/// the width (for the matcher's perspective correction) uses the same weights.
/// The height is measured with the ring's median instead: it is a size, and it needs the
/// faint skirt of the blurred edge down to the card (with the upper decile, far disks read a
/// few per cent smaller and one pair of the accuracy test fell out of the matcher's size test).
Measured measure(const cv::Mat& image, const cv::Mat& labels, const cv::Mat& stats, int label,
                 const ExtractionConfig& c) {
  const int reach = c.centroid_margin_px + kRingWidthPx;
  const cv::Rect box(stats.at<int>(label, cv::CC_STAT_LEFT) - reach,
                     stats.at<int>(label, cv::CC_STAT_TOP) - reach,
                     stats.at<int>(label, cv::CC_STAT_WIDTH) + 2 * reach,
                     stats.at<int>(label, cv::CC_STAT_HEIGHT) + 2 * reach);
  const cv::Mat blob = labels(box) == label;
  const cv::Mat inner = grow(blob, c.centroid_margin_px);
  const cv::Mat outer = grow(blob, reach);
  const cv::Mat grey = image(box);

  std::vector<std::uint8_t> ring, own;
  for (int r = 0; r < box.height; ++r) {
    for (int q = 0; q < box.width; ++q) {
      if (blob.at<std::uint8_t>(r, q) != 0) {
        own.push_back(grey.at<std::uint8_t>(r, q));
      } else if (outer.at<std::uint8_t>(r, q) != 0 && inner.at<std::uint8_t>(r, q) == 0) {
        ring.push_back(grey.at<std::uint8_t>(r, q));
      }
    }
  }
  // The ring is never empty: judge() keeps the grown box inside the image, and a blob of
  // at least one pixel has pixels at distance margin + 1 to margin + ring width.
  const double ring_median = quantileOf(ring, 0.5);
  const double ring_high = quantileOf(ring, 0.9);

  // Box-relative coordinates keep the sums small (no cancellation in the variance).
  double sum_w = 0.0, sum_u = 0.0, sum_v = 0.0, sum_uu = 0.0;  // the centroid's
  double size_w = 0.0, size_v = 0.0, size_vv = 0.0;            // the height's
  for (int r = 0; r < box.height; ++r) {
    for (int q = 0; q < box.width; ++q) {
      if (inner.at<std::uint8_t>(r, q) == 0) {
        continue;
      }
      const double g = grey.at<std::uint8_t>(r, q);
      const double w = std::max(0.0, g - ring_high);
      sum_w += w;
      sum_u += w * q;
      sum_v += w * r;
      sum_uu += w * q * q;
      const double s = std::max(0.0, g - ring_median);
      size_w += s;
      size_v += s * r;
      size_vv += s * r * r;
    }
  }
  Measured out;
  out.blob.area_px2 = stats.at<int>(label, cv::CC_STAT_AREA);
  const double mean_u = sum_u / sum_w;
  out.blob.u_px = box.x + mean_u;
  out.blob.width_px = 4.0 * std::sqrt(std::max(0.0, sum_uu / sum_w - mean_u * mean_u));
  out.blob.v_px = box.y + sum_v / sum_w;
  const double size_mean_v = size_v / size_w;
  out.blob.height_px = 4.0 * std::sqrt(std::max(0.0, size_vv / size_w - size_mean_v * size_mean_v));
  out.island_contrast_grey = quantileOf(own, 0.9) - ring_high;
  return out;
}

void count(BlobCounters& counters, Verdict verdict) {
  ++counters.components;
  switch (verdict) {
    case Verdict::kAccepted:
      ++counters.accepted;
      break;
    case Verdict::kArea:
      ++counters.rejected_area;
      break;
    case Verdict::kShape:
      ++counters.rejected_shape;
      break;
    case Verdict::kBorder:
      ++counters.rejected_border;
      break;
    case Verdict::kContrast:
      ++counters.rejected_contrast;
      break;
  }
}

}  // namespace

BlobCounters& BlobCounters::operator+=(const BlobCounters& o) {
  components += o.components;
  accepted += o.accepted;
  rejected_area += o.rejected_area;
  rejected_shape += o.rejected_shape;
  rejected_border += o.rejected_border;
  rejected_contrast += o.rejected_contrast;
  return *this;
}

std::vector<LandmarkBlob> extractLandmarkBlobs(const GreyImage& image,
                                               const ExtractionConfig& config,
                                               BlobCounters* counters) {
  validate(config);
  if (image.empty() || image.pixels.size() != static_cast<std::size_t>(image.width) *
                                                  static_cast<std::size_t>(image.height)) {
    throw std::invalid_argument("extractLandmarkBlobs: empty or inconsistent image");
  }
  const cv::Mat grey = cvView(image);
  cv::Mat binary;
  cv::threshold(brightDetail(grey, config.background_window_px), binary, config.min_contrast_grey,
                255, cv::THRESH_BINARY);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);

  BlobCounters local;
  std::vector<LandmarkBlob> blobs;
  for (int label = 1; label < n; ++label) {  // 0 is the background
    Verdict verdict = judge(stats, label, grey.size(), config);
    if (verdict == Verdict::kAccepted) {
      const Measured m = measure(grey, labels, stats, label, config);
      if (m.island_contrast_grey < config.min_island_contrast_grey) {
        verdict = Verdict::kContrast;
      } else {
        blobs.push_back(m.blob);
      }
    }
    count(local, verdict);
  }
  std::sort(blobs.begin(), blobs.end(), [](const LandmarkBlob& a, const LandmarkBlob& b) {
    return a.v_px != b.v_px ? a.v_px < b.v_px : a.u_px < b.u_px;
  });
  if (counters != nullptr) {
    *counters = local;
  }
  return blobs;
}

}  // namespace omniloc::vision
