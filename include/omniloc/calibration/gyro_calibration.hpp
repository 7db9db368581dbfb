#pragma once
// The gyro's parameters from recorded runs (thesis 3.2: eqs. 3.17-3.20, Tables 3.3, 3.4).

#include <string>
#include <vector>

#include "omniloc/sensors/gyro_model.hpp"

namespace omniloc {

/// One segment of a standstill: Omega = alpha + beta (t - t_start) + eps, var(eps) = sigma2.
struct GyroSegment {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  std::size_t samples = 0;
  double alpha_radps = 0.0;
  double beta_radps2 = 0.0;
  double sigma2 = 0.0;  ///< residual variance [(rad/s)^2]
};

struct GyroStaticCalibration {
  std::vector<GyroSegment> segments;
  double sample_interval_s = 0.0;        ///< dt_g, median spacing of the readings
  double drift_radps = 0.0;              ///< mean rate of the segments (alpha + beta T / 2)
  double time_variance_rad2_per_s = 0.0;  ///< Vdot_g = mean sigma2 * dt_g
};

/// (3.17) per segment of `segment_s` after discarding `warmup_s`; only whole segments count.
/// Throws std::invalid_argument when no whole segment remains.
GyroStaticCalibration calibrateGyroStatic(const std::vector<GyroSample>& samples, double segment_s,
                                          double warmup_s);

/// What one circle run tells about the gyro: the raw (drift-corrected) heading change over the
/// motion against the true one.
struct GyroTurn {
  std::string label;            ///< e.g. "0.30 rad/s ccw"
  bool ccw = true;
  double yaw_rate_radps = 0.0;  ///< nominal |rate| of the series
  double true_change_rad = 0.0;
  double raw_change_rad = 0.0;  ///< integral of (rate - drift) over the motion
  double motion_s = 0.0;        ///< duration of the motion
  double standstill_s = 0.0;    ///< standstill the drift was taken from
};

struct GyroScaleSeries {
  std::string label;
  int runs = 0;
  double mean_scale = 0.0;
  double std_scale = 0.0;
  // gyro-noise (3.19-3.20): end-heading errors of the gyro alone, corrected with mean_scale.
  double mean_heading_error_rad = 0.0;
  double heading_error_variance = 0.0;
  double heading_error_std = 0.0;
  double rate_variance_rad2_per_rad = 0.0;  ///< Vbar_g of this series
};

struct GyroScaleCalibration {
  std::vector<GyroScaleSeries> series;  ///< per direction and yaw rate (Table 3.3 / 3.4 layout)
  double scale = 0.0;                   ///< Kg, mean over runs
  double correction_factor = 0.0;       ///< 1 / Kg
  double rate_variance_rad2_per_rad = 0.0;  ///< Vbar_g, runs-weighted over series with >= 2 runs
};

/// Kg_i = raw / true per run (3.18), grouped by label; Vbar_g = (Kg^2 V_g - Vdot_g T - Vdot_g T^2 /
/// T_standstill) / |dpsi| per series (3.19; the last term is the heading variance the drift's
/// own error adds). Throws std::invalid_argument with fewer than `min_runs` runs in all.
GyroScaleCalibration calibrateGyroScale(const std::vector<GyroTurn>& turns,
                                        double time_variance_rad2_per_s, int min_runs = 1);

}  // namespace omniloc
