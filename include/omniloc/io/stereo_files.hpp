#pragma once
// stereo.csv, stereo_truth.csv and stereo_frames.csv of the run format (Chapter 5): the stereo
// camera's pixel readings of landmarks, and the list of the rendered image pairs.

#include <cstdint>
#include <string>
#include <vector>

#include "omniloc/camera/stereo_reading.hpp"

namespace omniloc::io {

/// `t,frame,landmark_id,u_left,v_left,u_right,v_right` [s, -, -, px, px, px, px]: one row per
/// landmark seen in a frame, so several rows share a frame. Finite times must not decrease,
/// frames must not decrease and the rows of one frame share its time. `frame` must be an integer
/// >= 0 and `landmark_id` an integer >= -1 (-1: not identified); an InputError names the file,
/// line and column otherwise. Non-finite t or pixel values in a well-formed row are kept for the
/// estimator to reject and count (as readLandmarkObservations does). `line_numbers` (optional)
/// receives each row's file line.
std::vector<StereoReading> readStereoReadings(const std::string& path,
                                              std::vector<int>* line_numbers = nullptr);
/// Writes every digit (the file reads back as the same doubles).
void writeStereoReadings(const std::string& path, const std::vector<StereoReading>& readings);

/// One rendered image pair: its arrival time [s], frame number and the two grey PNG files,
/// relative to the run directory (e.g. images/left_000001.png).
struct StereoFrameFiles {
  double t_s = 0;
  std::int64_t frame = 0;
  std::string left_file, right_file;
};

/// `t,frame,left_file,right_file`. Times must be finite and increase, frames be integers >= 0
/// that increase, file names be non-empty, relative, and hold no comma, quote or line break; an
/// InputError names the file, line and column otherwise.
std::vector<StereoFrameFiles> readStereoFrames(const std::string& path);
/// Throws std::invalid_argument for a file name the reader would refuse (empty, or with a comma,
/// quote or line break).
void writeStereoFrames(const std::string& path, const std::vector<StereoFrameFiles>& frames);

}  // namespace omniloc::io
