#include "omniloc/calibration/tracker_delay.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace omniloc {

namespace {

constexpr int kMinFixesPerWindow = 10;

Eigen::Vector2d positionAt(const std::vector<TimedPoint>& track, double t) {
  if (t <= track.front().t_s) {
    return track.front().p;
  }
  if (t >= track.back().t_s) {
    return track.back().p;
  }
  const auto it = std::lower_bound(track.begin(), track.end(), t,
                                   [](const TimedPoint& a, double v) { return a.t_s < v; });
  const TimedPoint& b = *it;
  const TimedPoint& a = *(it - 1);
  const double w = (t - a.t_s) / (b.t_s - a.t_s);
  return (1.0 - w) * a.p + w * b.p;
}

/// Residual sum of squares of b ~ s R a + t at the optimum (Umeyama 1991).
double similarityResidual(const std::vector<Eigen::Vector2d>& a,
                          const std::vector<Eigen::Vector2d>& b) {
  const double n = static_cast<double>(a.size());
  Eigen::Vector2d ma = Eigen::Vector2d::Zero();
  Eigen::Vector2d mb = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < a.size(); ++k) {
    ma += a[k] / n;
    mb += b[k] / n;
  }
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  double var_a = 0.0;
  double var_b = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    S += (b[k] - mb) * (a[k] - ma).transpose();
    var_a += (a[k] - ma).squaredNorm();
    var_b += (b[k] - mb).squaredNorm();
  }
  if (var_a <= 0.0) {
    return var_b;  // the reference does not move: only a translation fits
  }
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const double trace = svd.singularValues()(0) + d * svd.singularValues()(1);
  // min over s, R of sum |b - mb - s R (a - ma)|^2 = var_b - trace^2 / var_a.
  return std::max(0.0, var_b - trace * trace / var_a);
}

}  // namespace

TrackerDelayEstimate estimateTrackerDelay(const std::vector<TimedPoint>& dead_reckoning,
                                          const std::vector<TimedPoint>& fixes,
                                          const std::vector<std::pair<double, double>>& windows,
                                          double lo, double hi, double step) {
  if (!(hi > lo) || !(step > 0.0)) {
    throw std::invalid_argument("tracker-delay: need lo < hi and a positive step");
  }
  if (dead_reckoning.size() < 2) {
    throw std::invalid_argument("tracker-delay: the dead reckoning has fewer than 2 poses");
  }
  std::vector<std::vector<const TimedPoint*>> groups;
  for (const auto& [begin, end] : windows) {
    std::vector<const TimedPoint*> in;
    for (const TimedPoint& f : fixes) {
      if (f.t_s >= begin && f.t_s <= end) {
        in.push_back(&f);
      }
    }
    if (static_cast<int>(in.size()) >= kMinFixesPerWindow) {
      groups.push_back(std::move(in));
    }
  }
  if (groups.empty()) {
    throw std::invalid_argument(
        "tracker-delay: no start or stop of the platform with at least 10 tracker fixes around it");
  }
  auto cost = [&](double tau) {
    double total = 0.0;
    for (const auto& group : groups) {
      std::vector<Eigen::Vector2d> a;
      std::vector<Eigen::Vector2d> b;
      for (const TimedPoint* f : group) {
        a.push_back(positionAt(dead_reckoning, f->t_s - tau));
        b.push_back(f->p);
      }
      total += similarityResidual(a, b);
    }
    return total;
  };
  double best_tau = lo;
  double best = cost(lo);
  for (double tau = lo + step; tau <= hi + 1e-12; tau += step) {
    const double c = cost(tau);
    if (c < best) {
      best = c;
      best_tau = tau;
    }
  }
  double a = std::max(lo, best_tau - step);
  double b = std::min(hi, best_tau + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - g * (b - a);
  double x2 = a + g * (b - a);
  double f1 = cost(x1);
  double f2 = cost(x2);
  while (b - a > 1e-4) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = cost(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = cost(x2);
    }
  }
  TrackerDelayEstimate out;
  out.delay_s = 0.5 * (a + b);
  out.windows_used = static_cast<int>(groups.size());
  for (const auto& group : groups) {
    out.fixes_used += static_cast<int>(group.size());
  }
  out.rms_residual_m = std::sqrt(cost(out.delay_s) / out.fixes_used);
  return out;
}

}  // namespace omniloc
