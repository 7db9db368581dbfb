#include "omniloc/calibration/twist_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/geometry/increment2.hpp"

namespace omniloc {

namespace {

/// What the log says the platform did over [t0, t1] with its stamps shifted by `latency`, at
/// unit scale: the motion in the frame at t0, and the distance and angle driven.
struct LoggedMotion {
  Pose2 T_start_end;
  double distance_m = 0.0;
  double turned_rad = 0.0;
};

LoggedMotion integrateLog(const std::vector<TwistSample>& log, double t0, double t1,
                          double latency) {
  LoggedMotion out;
  // The sample in force at t0: the last one stamped at or before t0 - latency.
  auto it = std::upper_bound(log.begin(), log.end(), t0 - latency,
                             [](double t, const TwistSample& s) { return t < s.t_s; });
  if (it == log.begin()) {
    return out;  // nothing logged yet: no motion known
  }
  --it;
  double t = t0;
  while (t < t1 && it != log.end()) {
    const auto next = std::next(it);
    const double end = next == log.end() ? t1 : std::min(t1, next->t_s + latency);
    const double dt = end - t;
    if (dt > 0.0) {
      const Increment2 step{it->vx_mps * dt, it->vy_mps * dt, it->omega_radps * dt};
      out.T_start_end = out.T_start_end * exp(step);
      out.distance_m += std::hypot(step.dx_m, step.dy_m);
      out.turned_rad += std::abs(step.dpsi_rad);
    }
    t = end;
    it = next;
  }
  return out;
}

/// One window: the truth's motion and the log's, both in the frame at the window's start.
struct Window {
  Pose2 truth;
  LoggedMotion logged;
};

/// Each run's windows at `latency` (gaps[i]: run i's typicalTruthGap, computed once).
std::vector<std::vector<Window>> windowsAt(const std::vector<TwistRun>& runs,
                                           const std::vector<double>& gaps, double latency,
                                           const TwistCalibrationOptions& o) {
  std::vector<std::vector<Window>> out(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const TwistRun& run = runs[i];
    if (run.twist.size() < 2 || run.truth.size() < 2) {
      continue;
    }
    const double start =
        std::max(run.twist.front().t_s + std::max(latency, 0.0) + 1.0, run.truth.front().t_s);
    const double stop = std::min(run.twist.back().t_s, run.truth.back().t_s);
    for (double t0 = start; t0 + o.window_s <= stop; t0 += o.window_s) {
      Pose2 a;
      Pose2 b;
      if (!interpolatePose(run.truth, t0, a, gaps[i]) ||
          !interpolatePose(run.truth, t0 + o.window_s, b, gaps[i])) {
        continue;
      }
      out[i].push_back({a.between(b), integrateLog(run.twist, t0, t0 + o.window_s, latency)});
    }
  }
  return out;
}

std::vector<Window> joined(const std::vector<std::vector<Window>>& per_run) {
  std::vector<Window> out;
  for (const std::vector<Window>& w : per_run) {
    out.insert(out.end(), w.begin(), w.end());
  }
  return out;
}

struct ScaleFit {
  double linear = 1.0;
  double angular = 1.0;
  double rms_heading = 0.0;
  double rms_forward = 0.0;
};

ScaleFit fitScales(const std::vector<Window>& windows) {
  double xx = 0.0, xy = 0.0, pp = 0.0, pq = 0.0;
  for (const Window& w : windows) {
    const double logged_x = w.logged.T_start_end.x();
    const double logged_psi = w.logged.T_start_end.heading();
    xx += logged_x * logged_x;
    xy += logged_x * w.truth.x();
    pp += logged_psi * logged_psi;
    pq += logged_psi * w.truth.heading();
  }
  ScaleFit fit;
  fit.linear = xx > 0.0 ? xy / xx : 1.0;
  fit.angular = pp > 0.0 ? pq / pp : 1.0;
  double sum_h = 0.0, sum_f = 0.0;
  for (const Window& w : windows) {
    const double eh =
        angleDifference(w.truth.heading(), fit.angular * w.logged.T_start_end.heading());
    const double ef = w.truth.x() - fit.linear * w.logged.T_start_end.x();
    sum_h += eh * eh;
    sum_f += ef * ef;
  }
  const double n = static_cast<double>(std::max<std::size_t>(windows.size(), 1));
  fit.rms_heading = std::sqrt(sum_h / n);
  fit.rms_forward = std::sqrt(sum_f / n);
  return fit;
}

/// Weighted non-negative least squares of y on two bases a and b (b may be all zero): the
/// 2 x 2 normal equations, or the better single basis when the joint solution has a negative
/// coefficient.
std::pair<double, double> weightedBases(const std::vector<double>& a, const std::vector<double>& b,
                                        const std::vector<double>& y,
                                        const std::vector<double>& w) {
  double aa = 0.0, ab = 0.0, bb = 0.0, ay = 0.0, by = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    aa += w[i] * a[i] * a[i];
    ab += w[i] * a[i] * b[i];
    bb += w[i] * b[i] * b[i];
    ay += w[i] * a[i] * y[i];
    by += w[i] * b[i] * y[i];
  }
  const double det = aa * bb - ab * ab;
  if (det > 1e-12 * aa * bb && bb > 0.0) {
    const double ca = (bb * ay - ab * by) / det;
    const double cb = (aa * by - ab * ay) / det;
    if (ca >= 0.0 && cb >= 0.0) {
      return {ca, cb};
    }
  }
  const double only_a = aa > 0.0 ? std::max(0.0, ay / aa) : 0.0;
  const double only_b = bb > 0.0 ? std::max(0.0, by / bb) : 0.0;
  double residual_a = 0.0, residual_b = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    residual_a += w[i] * std::pow(y[i] - only_a * a[i], 2);
    residual_b += w[i] * std::pow(y[i] - only_b * b[i], 2);
  }
  return residual_a <= residual_b || bb == 0.0 ? std::pair{only_a, 0.0} : std::pair{0.0, only_b};
}

/// The variance bases of squared window errors y on a and b. A Gaussian window's squared error
/// has variance 2 v^2, v its expected value, so the efficient fit weighs each window by 1 / v^2:
/// iterated from the unweighted fit (without the weights the few largest windows decide, and
/// the basis of the quiet windows comes out zero).
std::pair<double, double> basesOf(const std::vector<double>& a, const std::vector<double>& b,
                                  const std::vector<double>& y) {
  std::vector<double> w(y.size(), 1.0);
  std::pair<double, double> fit = weightedBases(a, b, y, w);
  double mean_y = 0.0;
  for (double v : y) {
    mean_y += v / static_cast<double>(y.size());
  }
  const double floor = 1e-3 * mean_y;  // a window the fit calls noiseless still counts a little
  for (int iteration = 0; iteration < 8; ++iteration) {
    for (std::size_t i = 0; i < y.size(); ++i) {
      const double expected = std::max(fit.first * a[i] + fit.second * b[i], floor);
      w[i] = 1.0 / (expected * expected);
    }
    fit = weightedBases(a, b, y, w);
  }
  return fit;
}

double basisOf(const std::vector<double>& x, const std::vector<double>& y) {
  return basesOf(x, std::vector<double>(x.size(), 0.0), y).first;
}

}  // namespace

TwistCalibration calibrateTwist(const std::vector<TwistRun>& runs,
                                const TwistCalibrationOptions& o) {
  if (!(o.window_s > 0.0) || !(o.latency_step_s > 0.0) || !(o.latency_max_s >= o.latency_min_s)) {
    throw std::invalid_argument("twist calibration: window and latency step must be > 0");
  }
  std::vector<double> gaps;
  for (const TwistRun& run : runs) {
    gaps.push_back(typicalTruthGap(run.truth));
  }
  TwistCalibration result;
  double best_latency = o.latency_min_s;
  double best_cost = std::numeric_limits<double>::infinity();
  // Each run's own best latency too, on the grid: their spread is one robot's against the kind.
  std::vector<double> run_best_latency(runs.size(), 0.0);
  std::vector<double> run_best_cost(runs.size(), std::numeric_limits<double>::infinity());
  for (double latency = o.latency_min_s; latency <= o.latency_max_s + 1e-9;
       latency += o.latency_step_s) {
    const std::vector<std::vector<Window>> per_run = windowsAt(runs, gaps, latency, o);
    const std::vector<Window> windows = joined(per_run);
    if (windows.empty()) {
      continue;
    }
    const double cost = fitScales(windows).rms_heading;
    result.latency_curve.emplace_back(latency, cost);
    if (cost < best_cost) {
      best_cost = cost;
      best_latency = latency;
    }
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (per_run[i].empty()) {
        continue;
      }
      const double own = fitScales(per_run[i]).rms_heading;
      if (own < run_best_cost[i]) {
        run_best_cost[i] = own;
        run_best_latency[i] = latency;
      }
    }
  }
  if (result.latency_curve.empty()) {
    throw std::invalid_argument("twist calibration: no window lies within the ground truth");
  }
  // A parabola through the best latency and its neighbours places the minimum between steps.
  const auto best = std::find_if(result.latency_curve.begin(), result.latency_curve.end(),
                                 [&](const auto& p) { return p.first == best_latency; });
  if (best != result.latency_curve.begin() && std::next(best) != result.latency_curve.end()) {
    const double c0 = std::prev(best)->second, c1 = best->second, c2 = std::next(best)->second;
    const double curvature = c0 - 2.0 * c1 + c2;
    if (curvature > 0.0) {
      best_latency += 0.5 * o.latency_step_s * (c0 - c2) / curvature;
    }
  }
  const std::vector<std::vector<Window>> per_run = windowsAt(runs, gaps, best_latency, o);
  const std::vector<Window> windows = joined(per_run);
  const ScaleFit fit = fitScales(windows);
  TwistParameters& p = result.parameters;
  p.latency_s = best_latency;
  p.scale_linear = fit.linear;
  p.scale_angular = fit.angular;
  // The variances of the scaled log's errors against |ds| and |dpsi| per window.
  std::vector<double> distance, turned, e_long, e_lat, e_psi;
  for (const Window& w : windows) {
    const LoggedMotion& l = w.logged;
    const Eigen::Vector2d logged = fit.linear * l.T_start_end.translation();
    distance.push_back(fit.linear * l.distance_m);
    turned.push_back(fit.angular * l.turned_rad);
    e_long.push_back(std::pow(w.truth.x() - logged.x(), 2));
    e_lat.push_back(std::pow(w.truth.y() - logged.y(), 2));
    e_psi.push_back(
        std::pow(angleDifference(w.truth.heading(), fit.angular * l.T_start_end.heading()), 2));
  }
  // One robot's angular scale against its kind's: the spread of the runs' own fits (two runs
  // or more), as a relative std.
  if (runs.size() >= 2) {
    double sum = 0.0, sum2 = 0.0;
    int fitted = 0;
    for (const std::vector<Window>& own : per_run) {
      if (own.empty()) {
        continue;
      }
      const double relative = fitScales(own).angular / fit.angular - 1.0;
      sum += relative;
      sum2 += relative * relative;
      ++fitted;
    }
    if (fitted >= 2) {
      const double n = fitted;
      p.scale_angular_std = std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1.0)));
    }
    double lsum = 0.0, lsum2 = 0.0;
    int timed = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (std::isfinite(run_best_cost[i])) {
        lsum += run_best_latency[i];
        lsum2 += run_best_latency[i] * run_best_latency[i];
        ++timed;
      }
    }
    if (timed >= 2) {
      const double n = timed;
      p.latency_std_s = std::sqrt(std::max(0.0, (lsum2 - lsum * lsum / n) / (n - 1.0)));
    }
  }
  p.noise.variance_long_m2_per_m = basisOf(distance, e_long);
  p.noise.variance_lat_m2_per_m = basisOf(distance, e_lat);
  const auto [per_rad, per_m] = basesOf(turned, distance, e_psi);
  p.noise.variance_heading_per_rad = per_rad;
  p.noise.variance_heading_per_m = per_m;
  result.windows = static_cast<int>(windows.size());
  result.rms_heading_rad = fit.rms_heading;
  result.rms_forward_m = fit.rms_forward;
  return result;
}

}  // namespace omniloc
