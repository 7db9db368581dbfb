#include <algorithm>
#include <stdexcept>
#include <string>

#include "omniloc/sensors/landmark_observation.hpp"

namespace omniloc {

LandmarkMap::LandmarkMap(std::vector<Landmark> landmarks) : landmarks_(std::move(landmarks)) {
  std::sort(landmarks_.begin(), landmarks_.end(),
            [](const Landmark& a, const Landmark& b) { return a.id < b.id; });
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    if (!landmarks_[i].p_world.allFinite()) {
      throw std::invalid_argument("landmark map: landmark " + std::to_string(landmarks_[i].id) +
                                  " has a non-finite position");
    }
    if (i > 0 && landmarks_[i].id == landmarks_[i - 1].id) {
      throw std::invalid_argument("landmark map: landmark " + std::to_string(landmarks_[i].id) +
                                  " appears twice");
    }
  }
}

std::optional<Eigen::Vector2d> LandmarkMap::find(std::int64_t id) const {
  const auto it = std::lower_bound(landmarks_.begin(), landmarks_.end(), id,
                                   [](const Landmark& l, std::int64_t key) { return l.id < key; });
  if (it == landmarks_.end() || it->id != id) {
    return std::nullopt;
  }
  return it->p_world;
}

}  // namespace omniloc
