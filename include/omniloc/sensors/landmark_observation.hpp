#pragma once
// A range-bearing sighting of a mapped landmark, and the landmark map.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace omniloc {

/// One sighting of landmark `id` by the range-bearing sensor, measured at t_s [s]: range [m]
/// and bearing [rad, CCW from the sensor's x axis].
struct LandmarkObservation {
  double t_s = 0.0;
  std::int64_t id = 0;
  double range_m = 0.0;
  double bearing_rad = 0.0;
};

struct Landmark {
  std::int64_t id = 0;
  Eigen::Vector2d p_world = Eigen::Vector2d::Zero();  ///< [m]
};

/// The known map: landmark positions in the world frame, looked up by id. Built once; a lookup
/// allocates nothing (binary search over ids sorted at construction).
class LandmarkMap {
 public:
  LandmarkMap() = default;
  /// Throws std::invalid_argument on a duplicate id or a non-finite position.
  explicit LandmarkMap(std::vector<Landmark> landmarks);

  std::optional<Eigen::Vector2d> find(std::int64_t id) const;
  std::size_t size() const { return landmarks_.size(); }
  bool empty() const { return landmarks_.empty(); }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }

 private:
  std::vector<Landmark> landmarks_;  ///< sorted by id
};

}  // namespace omniloc
