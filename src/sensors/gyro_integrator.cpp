#include "omniloc/sensors/gyro_integrator.hpp"

namespace omniloc {

void GyroIntegrator::add(const GyroSample& sample) {
  if (count_ == 0) {
    // The first reading closes an interval that started before we listened: it only sets
    // the origin theta = 0.
    ring_[head_] = {sample.t_s, 0.0};
    count_ = 1;
    first_t_s_ = sample.t_s;
    return;
  }
  const Entry& last = at(count_ - 1);
  const Entry next{sample.t_s, last.theta_rad + sample.rate_radps * (sample.t_s - last.t_s)};
  if (count_ < kCapacity) {
    ring_[(head_ + count_) % kCapacity] = next;
    ++count_;
  } else {
    ring_[head_] = next;  // overwrite the oldest
    head_ = (head_ + 1) % kCapacity;
  }
}

std::optional<double> GyroIntegrator::angleAt(double t_s) const {
  if (count_ == 0 || t_s < oldestTime() || t_s > latestTime()) {
    return std::nullopt;
  }
  // Readings are evenly spaced in practice: search backwards from the newest, which is where
  // the filter asks (odometry times just behind the gyro).
  std::size_t i = count_ - 1;
  while (i > 0 && at(i - 1).t_s >= t_s) {
    --i;
  }
  const Entry& b = at(i);
  if (i == 0 || b.t_s == t_s) {
    return b.theta_rad;
  }
  const Entry& a = at(i - 1);
  const double w = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.theta_rad + w * (b.theta_rad - a.theta_rad);
}

}  // namespace omniloc
