#pragma once
// The thresholds of landmark extraction from grey images (docs/stereo-extraction.md). Defaults
// suit the thesis's set-up: ~15 cm white disks on black card seen by the 640 x 480 head from
// about 1 m to 8 m, with the renderer's default ImageEffects.

namespace omniloc::vision {

struct ExtractionConfig {
  /// Side of the square window of the local background (a grey opening) [px]. It must exceed
  /// the largest disk's diameter in the image: 45 px holds a 15 cm disk down to ~0.9 m.
  int background_window_px = 45;
  /// A pixel is part of a bright blob when it exceeds the local background by this much [grey].
  /// The thesis's disk stands ~90-125 grey above a wall-level background (dimmed by up to 30 %);
  /// the ceiling stands only ~40 above the wall where the two meet in narrow wedges.
  double min_contrast_grey = 60.0;
  /// Blob area range [px^2]. 12 px^2 is a 15 cm disk at ~10 m; larger than max is closer than
  /// the background window allows.
  double min_area_px2 = 12.0;
  double max_area_px2 = 1600.0;
  /// Area / (pi/4 * bbox width * height): 1 for an ideal ellipse; the pixel grid and noise give
  /// 0.75-1.2 on small disks.
  double min_fill_ratio = 0.7;
  double max_fill_ratio = 1.3;
  /// Largest bbox width/height (or height/width). A disk seen 70 deg off its normal is 3:1.
  double max_aspect_ratio = 3.0;
  /// The centroid uses the blob grown by this many pixels (the blurred edge) [px]; the local
  /// background is the median grey of a 2 px ring beyond it. A blob whose grown box leaves the
  /// image is a partly visible disk and is rejected.
  int centroid_margin_px = 3;
  /// A disk is brighter than everything around it. A patch of wall between two dark cards
  /// that lie closer than the background window in the image passes the top-hat too (every
  /// window over it holds card, so the opening there is card grey), but the ring around it
  /// reaches the wall above and below, as bright as the patch itself. A blob's upper decile of
  /// grey must exceed its ring's upper decile by this much [grey]. Over the 75 frames of the
  /// accuracy test (default ImageEffects) the blobs fall in two groups, 57 to 210 (those it
  /// keeps: no false reading among them) and -84 to +2 (those it rejects).
  double min_island_contrast_grey = 30.0;

  /// Matching: the known disk radius [m] lets a blob's height predict its disparity,
  /// d = baseline * height_px / (2 radius). A pair whose disparity differs from the prediction by
  /// more than this fraction is not a candidate. 0 disables the test.
  double landmark_radius_m = 0.075;
  double disparity_size_tolerance = 0.35;
  /// Left and right blobs of one disk have nearly the same area; larger/smaller by more than this
  /// factor are not candidates.
  double max_area_ratio = 1.6;
  /// Points nearer than this are not candidates (bounds the disparity from above) [m].
  double min_range_m = 0.3;
  /// The centroid of a disk seen at an angle is the centre of its image ellipse, which lies
  /// off the image of the disk's centre, towards its nearer edge (up to ~1 px at 1 m). With
  /// this on, a matched pair's columns are moved to the image of the centre, from how much
  /// wider the disk is in one image than in the other (stereo_matching.cpp, pairReading). It
  /// assumes the thesis's set-up, disks centred at camera height on vertical walls; rows are
  /// left alone (a disk at camera height is imaged symmetrically about its row).
  bool correct_perspective = true;
};

/// Throws std::invalid_argument naming the field when a threshold is unusable.
void validate(const ExtractionConfig& config);

}  // namespace omniloc::vision
