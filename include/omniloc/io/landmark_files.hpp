#pragma once
// twist.csv, landmarks.csv and landmark_obs.csv of the run format: runs of robots that log v and
// omega and see mapped landmarks (docs/run-format.md, "Robots that log v and omega").

#include <string>
#include <vector>

#include "omniloc/sensors/landmark_observation.hpp"
#include "omniloc/sensors/twist_sample.hpp"

namespace omniloc::io {

/// `t,vx,vy,omega` [s, m/s, m/s, rad/s], platform frame. Finite times must increase (an
/// InputError names the row), as in odometry.csv. Non-finite values in a well-formed row are kept:
/// the estimator rejects and counts them. `line_numbers` (optional) receives each row's file line.
std::vector<TwistSample> readTwist(const std::string& path,
                                   std::vector<int>* line_numbers = nullptr);
void writeTwist(const std::string& path, const std::vector<TwistSample>& samples);

/// `id,x,y`: the landmark map, world frame [m]. Every value must be finite and every id an
/// integer that appears once; an InputError names the file, line and column otherwise.
LandmarkMap readLandmarkMap(const std::string& path);
void writeLandmarkMap(const std::string& path, const LandmarkMap& map);

/// `t,id,range,bearing` [s, -, m, rad CCW from the sensor's x axis]. Several sightings may share
/// a time, so finite times must not decrease. `id` must be an integer (InputError naming line and
/// column); non-finite t, range or bearing are kept for the estimator to reject and count.
std::vector<LandmarkObservation> readLandmarkObservations(const std::string& path,
                                                          std::vector<int>* line_numbers = nullptr);
void writeLandmarkObservations(const std::string& path,
                               const std::vector<LandmarkObservation>& observations);

}  // namespace omniloc::io
