#pragma once
// Raw gyro readings -> the raw heading angle at any recent time.

#include <array>
#include <cstddef>
#include <optional>

#include "omniloc/sensors/gyro_model.hpp"

namespace omniloc {

/// Integrates raw rates into a cumulative raw angle theta(t) (each reading's rate held over the
/// interval it closes), kept for the most recent kCapacity readings in a ring. Odometry and
/// gyro run on their own clocks: the filter asks for the angle at odometry times and gets a
/// linear interpolation between readings. No allocation.
class GyroIntegrator {
 public:
  static constexpr std::size_t kCapacity = 512;

  /// Adds a reading; the caller has checked it is finite and later than the last one.
  void add(const GyroSample& sample);

  bool empty() const { return count_ == 0; }
  double firstTime() const { return first_t_s_; }
  double latestTime() const { return at(count_ - 1).t_s; }
  double oldestTime() const { return at(0).t_s; }

  /// theta(t) [rad] for t within [oldestTime, latestTime]; nullopt outside.
  std::optional<double> angleAt(double t_s) const;

 private:
  struct Entry {
    double t_s;
    double theta_rad;
  };
  const Entry& at(std::size_t i) const { return ring_[(head_ + i) % kCapacity]; }

  std::array<Entry, kCapacity> ring_{};
  std::size_t head_ = 0;   ///< index of the oldest entry
  std::size_t count_ = 0;
  double first_t_s_ = 0.0;
};

}  // namespace omniloc
