#include "omniloc/calibration/gyro_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "omniloc/calibration/error_moments.hpp"

namespace omniloc {

namespace {

GyroSegment regress(const std::vector<GyroSample>& samples, std::size_t begin, std::size_t end,
                    double t_start, double t_end) {
  // Least squares of Omega on tau = t - t_start, in the centred form for stability.
  const double n = static_cast<double>(end - begin);
  double mean_tau = 0.0;
  double mean_rate = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    mean_tau += samples[k].t_s - t_start;
    mean_rate += samples[k].rate_radps;
  }
  mean_tau /= n;
  mean_rate /= n;
  double s_tt = 0.0;
  double s_tr = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    const double dt = samples[k].t_s - t_start - mean_tau;
    s_tt += dt * dt;
    s_tr += dt * (samples[k].rate_radps - mean_rate);
  }
  GyroSegment seg;
  seg.t_start_s = t_start;
  seg.t_end_s = t_end;
  seg.samples = end - begin;
  seg.beta_radps2 = s_tt > 0.0 ? s_tr / s_tt : 0.0;
  seg.alpha_radps = mean_rate - seg.beta_radps2 * mean_tau;
  double ss = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    const double r =
        samples[k].rate_radps - seg.alpha_radps - seg.beta_radps2 * (samples[k].t_s - t_start);
    ss += r * r;
  }
  seg.sigma2 = ss / (n - 2.0);
  return seg;
}

}  // namespace

GyroStaticCalibration calibrateGyroStatic(const std::vector<GyroSample>& samples, double segment_s,
                                          double warmup_s) {
  if (!(segment_s > 0.0) || !(warmup_s >= 0.0)) {
    throw std::invalid_argument("gyro-static: segment must be > 0 s and warm-up >= 0 s");
  }
  if (samples.size() < 3) {
    throw std::invalid_argument("gyro-static: the log has fewer than 3 readings");
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (!std::isfinite(samples[k].t_s) || !std::isfinite(samples[k].rate_radps) ||
        (k > 0 && !(samples[k].t_s > samples[k - 1].t_s))) {
      throw std::invalid_argument("gyro-static: reading " + std::to_string(k + 1) +
                                  " is not finite or not later than the one before");
    }
  }
  GyroStaticCalibration out;
  std::vector<double> spacing;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    spacing.push_back(samples[k].t_s - samples[k - 1].t_s);
  }
  std::nth_element(spacing.begin(), spacing.begin() + static_cast<long>(spacing.size() / 2),
                   spacing.end());
  out.sample_interval_s = spacing[spacing.size() / 2];
  const double t0 = samples.front().t_s + warmup_s;
  const double t_last = samples.back().t_s;
  std::size_t k = 0;
  for (double start = t0; start + segment_s <= t_last + 0.5 * out.sample_interval_s;
       start += segment_s) {
    while (k < samples.size() && samples[k].t_s < start) {
      ++k;
    }
    const std::size_t begin = k;
    while (k < samples.size() && samples[k].t_s < start + segment_s) {
      ++k;
    }
    if (k - begin >= 3) {
      out.segments.push_back(regress(samples, begin, k, start, start + segment_s));
    }
  }
  if (out.segments.empty()) {
    throw std::invalid_argument("gyro-static: the standstill (" +
                                std::to_string(t_last - samples.front().t_s) +
                                " s) holds no whole segment of " + std::to_string(segment_s) +
                                " s after a warm-up of " + std::to_string(warmup_s) + " s");
  }
  double drift = 0.0;
  double sigma2 = 0.0;
  for (const GyroSegment& s : out.segments) {
    drift += s.alpha_radps + s.beta_radps2 * 0.5 * (s.t_end_s - s.t_start_s);
    sigma2 += s.sigma2;
  }
  const double n = static_cast<double>(out.segments.size());
  out.drift_radps = drift / n;
  out.time_variance_rad2_per_s = sigma2 / n * out.sample_interval_s;
  return out;
}

GyroScaleCalibration calibrateGyroScale(const std::vector<GyroTurn>& turns,
                                        double time_variance_rad2_per_s, int min_runs) {
  if (static_cast<int>(turns.size()) < min_runs) {
    throw std::invalid_argument("gyro calibration needs at least " + std::to_string(min_runs) +
                                " circle runs, got " + std::to_string(turns.size()));
  }
  std::map<std::string, std::vector<const GyroTurn*>> groups;
  for (const GyroTurn& t : turns) {
    if (!(std::abs(t.true_change_rad) > 0.1)) {
      throw std::invalid_argument("gyro calibration: run '" + t.label +
                                  "' turns less than 0.1 rad; the scale needs circles");
    }
    groups[t.label].push_back(&t);
  }
  GyroScaleCalibration out;
  double scale_sum = 0.0;
  double vbar_weighted = 0.0;
  int vbar_runs = 0;
  for (const auto& [label, members] : groups) {
    GyroScaleSeries s;
    s.label = label;
    s.runs = static_cast<int>(members.size());
    std::vector<double> scales;
    for (const GyroTurn* t : members) {
      scales.push_back(t->raw_change_rad / t->true_change_rad);
      scale_sum += scales.back();
    }
    for (double k : scales) {
      s.mean_scale += k / s.runs;
    }
    if (s.runs >= 2) {
      const ErrorMoments ks = errorMoments(scales);
      s.std_scale = ks.std;
      std::vector<double> errors;
      double mean_change = 0.0;
      double mean_motion = 0.0;
      double mean_drift_term = 0.0;
      for (const GyroTurn* t : members) {
        errors.push_back(t->raw_change_rad / s.mean_scale - t->true_change_rad);
        mean_change += std::abs(t->true_change_rad) / s.runs;
        mean_motion += t->motion_s / s.runs;
        if (t->standstill_s > 0.0) {
          mean_drift_term += t->motion_s * t->motion_s / t->standstill_s / s.runs;
        }
      }
      const ErrorMoments e = errorMoments(errors);
      s.mean_heading_error_rad = e.mean;
      s.heading_error_variance = e.variance;
      s.heading_error_std = e.std;
      // The errors are of corrected increments (raw / Kg); (3.16) is of raw ones: times Kg^2.
      const double raw_variance = e.variance * s.mean_scale * s.mean_scale;
      s.rate_variance_rad2_per_rad =
          (raw_variance - time_variance_rad2_per_s * (mean_motion + mean_drift_term)) / mean_change;
      vbar_weighted += s.rate_variance_rad2_per_rad * s.runs;
      vbar_runs += s.runs;
    }
    out.series.push_back(s);
  }
  out.scale = scale_sum / static_cast<double>(turns.size());
  out.correction_factor = 1.0 / out.scale;
  out.rate_variance_rad2_per_rad = vbar_runs > 0 ? vbar_weighted / vbar_runs : 0.0;
  return out;
}

}  // namespace omniloc
