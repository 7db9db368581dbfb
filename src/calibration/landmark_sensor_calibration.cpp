#include "omniloc/calibration/landmark_sensor_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

namespace {

struct Residual {
  double range_m;  ///< true range
  double range_error_m;
  double bearing_error_rad;
};

double median(std::vector<double> v) {
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

/// 1.4826 x the median absolute deviation: the std of a Gaussian, robust to the tails.
double robustStd(const std::vector<double>& v) {
  const double m = median(v);
  std::vector<double> deviation;
  deviation.reserve(v.size());
  for (double x : v) {
    deviation.push_back(std::abs(x - m));
  }
  return 1.4826 * median(deviation);
}

/// The std of what lies within 5 robust stds of the median: the spread the filter sees once its
/// gate has taken the gross outliers (a wrong association, a reflection), tails and all. For
/// Gaussian residuals it equals robustStd; heavy tails make it larger, as they should.
double trimmedStd(const std::vector<double>& v) {
  const double m = median(v);
  const double limit = 5.0 * robustStd(v);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (double x : v) {
    if (std::abs(x - m) <= limit) {
      sum += x;
      sum2 += x * x;
      ++n;
    }
  }
  if (n < 2) {
    return robustStd(v);
  }
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1)));
}

/// A usable sighting (finite, of a mapped landmark) with what the delay scan needs of its run.
struct Usable {
  const LandmarkObservation* sighting;
  Eigen::Vector2d p_landmark_world;
  const std::vector<TimedPose>* truth;
  double truth_gap_s;
};

/// The sightings worth scoring, found once for the whole delay scan.
std::vector<Usable> usableSightings(const std::vector<LandmarkRun>& runs, const LandmarkMap& map) {
  std::vector<Usable> out;
  for (const LandmarkRun& run : runs) {
    const double gap = typicalTruthGap(run.truth);
    for (const LandmarkObservation& s : run.sightings) {
      const std::optional<Eigen::Vector2d> landmark = map.find(s.id);
      if (landmark && std::isfinite(s.t_s) && std::isfinite(s.range_m) &&
          std::isfinite(s.bearing_rad)) {
        out.push_back({&s, *landmark, &run.truth, gap});
      }
    }
  }
  return out;
}

std::vector<Residual> residualsAt(const std::vector<Usable>& usable, const Pose2& T_platform_sensor,
                                  double delay_s) {
  std::vector<Residual> out;
  out.reserve(usable.size());
  for (const Usable& u : usable) {
    Pose2 truth;
    if (!interpolatePose(*u.truth, u.sighting->t_s - delay_s, truth, u.truth_gap_s)) {
      continue;
    }
    const Eigen::Vector2d z = predictRangeBearing(truth, T_platform_sensor, u.p_landmark_world);
    out.push_back(
        {z.x(), u.sighting->range_m - z.x(), angleDifference(u.sighting->bearing_rad, z.y())});
  }
  return out;
}

double bearingSpread(const std::vector<Residual>& residuals) {
  std::vector<double> bearing;
  bearing.reserve(residuals.size());
  for (const Residual& r : residuals) {
    bearing.push_back(r.bearing_error_rad);
  }
  return robustStd(bearing);
}

}  // namespace

LandmarkSensorCalibration calibrateLandmarkSensor(const std::vector<LandmarkRun>& runs,
                                                  const LandmarkMap& map,
                                                  const Pose2& T_platform_sensor,
                                                  const LandmarkSensorCalibrationOptions& o) {
  if (!(o.delay_step_s > 0.0) || !(o.delay_max_s >= 0.0) || !(o.range_bin_m > 0.0)) {
    throw std::invalid_argument("landmark sensor calibration: steps must be > 0");
  }
  const std::vector<Usable> usable = usableSightings(runs, map);
  double best_delay = 0.0;
  double best_spread = std::numeric_limits<double>::infinity();
  std::vector<Residual> residuals;
  for (double delay = 0.0; delay <= o.delay_max_s + 1e-9; delay += o.delay_step_s) {
    std::vector<Residual> r = residualsAt(usable, T_platform_sensor, delay);
    if (r.size() < 10) {
      continue;
    }
    const double spread = bearingSpread(r);
    if (spread < best_spread) {
      best_spread = spread;
      best_delay = delay;
      residuals = std::move(r);
    }
  }
  if (residuals.size() < 10) {
    throw std::invalid_argument(
        "landmark sensor calibration: fewer than 10 sightings of mapped landmarks within the "
        "ground truth");
  }
  LandmarkSensorCalibration out;
  out.sightings = static_cast<int>(residuals.size());
  out.sensor.T_platform_sensor = T_platform_sensor;
  out.sensor.delay_s = best_delay;
  std::vector<double> range_errors;
  std::vector<double> bearing_errors;
  std::map<long, std::vector<double>> bins;
  std::map<long, double> bin_range2;  // sum of r^2 in the bin: its mean is the fit's abscissa
  for (const Residual& r : residuals) {
    range_errors.push_back(r.range_error_m);
    bearing_errors.push_back(r.bearing_error_rad);
    const long bin = std::lround(std::floor(r.range_m / o.range_bin_m));
    bins[bin].push_back(r.range_error_m);
    bin_range2[bin] += r.range_m * r.range_m;
  }
  out.sensor.bearing_std_rad = trimmedStd(bearing_errors);
  out.range_bias_m = median(range_errors);
  out.bearing_bias_rad = median(bearing_errors);
  // std^2 = a + b r^2 over the bins (a = range_std^2, b = range_std_per_m^2), count-weighted.
  double s_w = 0.0, s_r2 = 0.0, s_r4 = 0.0, s_v = 0.0, s_vr2 = 0.0;
  for (const auto& [bin, errors] : bins) {
    if (errors.size() < 10) {
      continue;
    }
    const double w = static_cast<double>(errors.size());
    const double r2 = bin_range2[bin] / w;
    const double std_m = trimmedStd(errors);
    out.range_bins.push_back({std::sqrt(r2), std_m, static_cast<int>(errors.size())});
    s_w += w;
    s_r2 += w * r2;
    s_r4 += w * r2 * r2;
    s_v += w * std_m * std_m;
    s_vr2 += w * std_m * std_m * r2;
  }
  const double det = s_w * s_r4 - s_r2 * s_r2;
  double a = s_w > 0.0 ? s_v / s_w : robustStd(range_errors) * robustStd(range_errors);
  double b = 0.0;
  if (out.range_bins.size() >= 2 && det > 0.0) {
    a = (s_r4 * s_v - s_r2 * s_vr2) / det;
    b = (s_w * s_vr2 - s_r2 * s_v) / det;
    if (b < 0.0) {  // no growth: a constant std
      a = s_v / s_w;
      b = 0.0;
    } else if (a < 0.0) {  // all growth
      a = 0.0;
      b = s_vr2 / s_r4;
    }
  }
  // A floor of 1 mm keeps the std positive when the growth explains everything.
  out.sensor.range_std_m = std::max(std::sqrt(std::max(a, 0.0)), 1e-3);
  out.sensor.range_std_per_m = std::sqrt(b);
  return out;
}

}  // namespace omniloc
