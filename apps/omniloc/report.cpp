// `omniloc report`: the thesis's experiments reproduced in simulation, as a table on the
// console, results.json and an HTML page with trajectory plots.

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "omniloc/commands.hpp"
#include "omniloc/experiments/chapter_3.hpp"
#include "omniloc/experiments/chapter_5.hpp"
#include "omniloc/experiments/chapter_6.hpp"
#include "omniloc/experiments/table_2_1.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/json_output.hpp"

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

std::string caseSlug(const Table21Case& c) {
  std::string slug = c.wheels == WheelMode::kInadmissible ? "iwc" : "awc";
  slug += "-r" + io::formatNumber(c.radius_m) + (c.ccw ? "-ccw" : "-cw");
  return slug;
}

/// One trajectory plot per case: truth and both estimates of its first run, as inline SVG.
struct PlotTracks {
  std::vector<Eigen::Vector2d> truth;
  std::map<std::string, std::vector<Eigen::Vector2d>> estimates;
};

std::string svgPlot(const std::string& title, const PlotTracks& tracks) {
  Eigen::Vector2d lo = tracks.truth.front();
  Eigen::Vector2d hi = lo;
  auto grow = [&](const std::vector<Eigen::Vector2d>& pts) {
    for (const Eigen::Vector2d& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  };
  grow(tracks.truth);
  for (const auto& [name, pts] : tracks.estimates) {
    grow(pts);
  }
  const double size = 320.0;
  const double margin = 20.0;
  const double span = std::max((hi - lo).maxCoeff(), 1e-6);
  auto polyline = [&](const std::vector<Eigen::Vector2d>& pts, const char* colour) {
    std::ostringstream s;
    s << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.5' points='";
    for (std::size_t k = 0; k < pts.size(); k += 5) {
      const double x = margin + (pts[k].x() - lo.x()) / span * size;
      const double y = margin + size - (pts[k].y() - lo.y()) / span * size;
      s << x << "," << y << " ";
    }
    s << "'/>";
    return s.str();
  };
  std::ostringstream svg;
  svg << "<figure><svg width='360' height='360' viewBox='0 0 360 360' "
         "xmlns='http://www.w3.org/2000/svg'><rect width='360' height='360' fill='white' "
         "stroke='#ccc'/>"
      << polyline(tracks.truth, "black");
  const char* colours[] = {"#d62728", "#1f77b4"};
  int k = 0;
  for (const auto& [name, pts] : tracks.estimates) {
    svg << polyline(pts, colours[k++ % 2]);
  }
  svg << "</svg><figcaption>" << title
      << ": truth (black), averaging (red), lsq (blue); square axes, "
      << io::formatNumber(std::round(span * 100) / 100) << " m across</figcaption></figure>\n";
  return svg.str();
}

void printTable(const std::vector<Table21Row>& rows, std::ostream& out) {
  out << "Table 2.1 (simulated): mean end-pose error of odometry, true - estimate, platform "
         "frame\n";
  out << "case           dir  method      runs   e_long [mm]       e_lat [mm]       e_psi "
         "[deg]\n";
  out << "                                       sim  (thesis)     sim  (thesis)    sim  "
         "(thesis)\n";
  for (const Table21Row& r : rows) {
    char line[256];
    std::snprintf(line, sizeof(line),
                  "%-14s %-4s %-10s %4d  %6.0f (%5.0f)   %6.0f (%5.0f)   %6.1f (%5.1f)\n",
                  r.scenario.label.c_str(), r.scenario.ccw ? "ccw" : "cw",
                  std::string(toString(r.method)).c_str(), r.runs, r.mean_e_long_m * 1e3,
                  r.thesis_e_long_m * 1e3, r.mean_e_lat_m * 1e3, r.thesis_e_lat_m * 1e3,
                  radToDeg(r.mean_e_psi_rad), radToDeg(r.thesis_e_psi_rad));
    out << line;
  }
}

struct Findings {
  bool iwc_lsq_better = true;    ///< LSQ mean |e_long| and |e_psi| below averaging's, per direction
  double awc_worst_ratio = 1.0;  ///< largest lsq/averaging ratio of mean |e_long|, |e_psi| (AWC)
};

Findings findings(const std::vector<Table21Row>& rows) {
  Findings f;
  for (std::size_t k = 0; k + 1 < rows.size(); k += 2) {
    const Table21Row& avg = rows[k];
    const Table21Row& lsq = rows[k + 1];
    if (avg.scenario.wheels == WheelMode::kInadmissible) {
      f.iwc_lsq_better = f.iwc_lsq_better && lsq.mean_abs_e_long_m < avg.mean_abs_e_long_m &&
                         lsq.mean_abs_e_psi_rad < avg.mean_abs_e_psi_rad;
    } else {
      for (double ratio : {lsq.mean_abs_e_long_m / avg.mean_abs_e_long_m,
                           lsq.mean_abs_e_psi_rad / avg.mean_abs_e_psi_rad}) {
        f.awc_worst_ratio = std::max(f.awc_worst_ratio, std::max(ratio, 1.0 / ratio));
      }
    }
  }
  return f;
}

/// results.json's Table 2.1 part: `table_2_1` and `findings`.
Json resultsJson(const std::vector<Table21Row>& rows, const Findings& f) {
  Json table = Json::array();
  for (const Table21Row& r : rows) {
    table.push_back({{"case", r.scenario.label},
                     {"direction", r.scenario.ccw ? "ccw" : "cw"},
                     {"method", std::string(toString(r.method))},
                     {"runs", r.runs},
                     {"e_long", jsonNumber(r.mean_e_long_m)},
                     {"e_lat", jsonNumber(r.mean_e_lat_m)},
                     {"e_psi", jsonNumber(r.mean_e_psi_rad)},
                     {"mean_abs_e_long", jsonNumber(r.mean_abs_e_long_m)},
                     {"mean_abs_e_psi", jsonNumber(r.mean_abs_e_psi_rad)},
                     {"thesis_e_long", jsonNumber(r.thesis_e_long_m)},
                     {"thesis_e_lat", jsonNumber(r.thesis_e_lat_m)},
                     {"thesis_e_psi", jsonNumber(r.thesis_e_psi_rad)}});
  }
  return {
      {"table_2_1", table},
      {"findings",
       {{"iwc_lsq_better", f.iwc_lsq_better}, {"awc_worst_ratio", jsonNumber(f.awc_worst_ratio)}}}};
}

std::string htmlPage(const std::string& table_text, const Findings& f, const std::string& plots) {
  std::ostringstream h;
  h << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>omniloc report</title>"
       "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
       "pre{background:#f6f6f6;padding:1em}figure{display:inline-block;margin:0.5em}</style>"
       "</head><body><h1>omniloc: thesis experiments in simulation</h1>"
       "<h2>Table 2.1: odometry on circles, IWC and AWC</h2>"
       "<p>Mean end-pose error (true minus estimate, platform frame) over the runs of each "
       "case, beside the thesis's measured values. The simulator is documented in "
       "docs/simulator.md; the platform geometry is omniloc's choice, so the numbers agree "
       "in kind, not digit for digit.</p><pre>"
    << table_text << "</pre><p>Findings: under IWC the least-squares solution has "
    << (f.iwc_lsq_better ? "smaller" : "<b>not</b> smaller")
    << " mean |e_long| and |e_psi| than averaging in both directions (thesis: smaller). "
       "Under AWC the two differ by at most a factor "
    << io::formatNumber(std::round(f.awc_worst_ratio * 100) / 100)
    << " (thesis: equivalent).</p><h2>Trajectories (first run of each case)</h2>" << plots
    << "</body></html>\n";
  return h.str();
}

void printChapter3(const Chapter3Results& c, std::ostream& out) {
  char line[256];
  out << "\nTables 3.1 / 3.2: odometry error moments and Vo (random errors, AWC, true Vo 1.4e-4; "
         "thesis: Vo "
         "from lateral errors 1.065e-4 .. 1.436e-4, used 1.4e-4 m^2/m)\n";
  std::snprintf(line, sizeof line, "  %-34s %4s %11s %11s %11s %10s %10s %10s\n", "series", "runs",
                "m2 long", "m2 lat", "m2 psi", "Vo long", "Vo lat", "Vo psi");
  out << line;
  for (const OdometrySeriesResult& s : c.odometry.series) {
    std::snprintf(line, sizeof line, "  %-34s %4d %11.3e %11.3e %11.3e %10.3e %10.3e %10.3e\n",
                  s.series.c_str(), s.runs, s.measured_m2(0), s.measured_m2(1), s.measured_m2(2),
                  s.Vo_axis(0), s.Vo_axis(1), s.Vo_axis(2));
    out << line;
  }
  out << "  model / measured m2 (diagonal model, Vo = " << io::formatForReading(c.odometry.Vo)
      << "; correlated fit, Vo = " << io::formatForReading(c.odometry.Vo_correlated)
      << ", rho = " << io::formatForReading(c.odometry.wheel_correlation) << "):\n";
  for (const OdometrySeriesResult& s : c.odometry.series) {
    std::snprintf(
        line, sizeof line, "  %-34s diagonal %6.2f %6.2f %6.2f   correlated %6.2f %6.2f %6.2f\n",
        s.series.c_str(), s.model_independent(0) / s.measured_m2(0),
        s.model_independent(1) / s.measured_m2(1), s.model_independent(2) / s.measured_m2(2),
        s.model_correlated(0) / s.measured_m2(0), s.model_correlated(1) / s.measured_m2(1),
        s.model_correlated(2) / s.measured_m2(2));
    out << line;
  }
  out << "\nTables 3.3 / 3.4: gyro scale and rate noise (thesis: Kg 0.9734 / 0.9832 at 0.16 rad/s "
         "ccw / cw, 0.9898 / 0.9874 at 0.30; Vbar_g 8.989e-4 at 0.16, 2.374e-4 at 0.30)\n";
  std::snprintf(line, sizeof line, "  %-18s %4s %9s %9s %12s %12s %11s\n", "series", "runs", "Kg",
                "Kg std", "e_psi mean", "e_psi std", "Vbar_g");
  out << line;
  for (const GyroScaleSeries& s : c.gyro.series) {
    std::snprintf(line, sizeof line, "  %-18s %4d %9.5f %9.2g %12.4g %12.4g %11.3e\n",
                  s.label.c_str(), s.runs, s.mean_scale, s.std_scale, s.mean_heading_error_rad,
                  s.heading_error_std, s.rate_variance_rad2_per_rad);
    out << line;
  }
  out << "  Kg = " << io::formatForReading(c.gyro.scale) << " (CF "
      << io::formatForReading(c.gyro.correction_factor)
      << "), Vbar_g = " << io::formatForReading(c.gyro.rate_variance_rad2_per_rad)
      << " rad^2/rad\n";
}

/// results.json's `chapter_3`.
Json chapter3Json(const Chapter3Results& c) {
  Json series = Json::array();
  for (const GyroScaleSeries& g : c.gyro.series) {
    series.push_back({{"series", g.label},
                      {"runs", g.runs},
                      {"scale", jsonNumber(g.mean_scale)},
                      {"rate_variance", jsonNumber(g.rate_variance_rad2_per_rad)}});
  }
  return {{"Vo", jsonNumber(c.odometry.Vo)},
          {"Vo_long", jsonNumber(c.odometry.Vo_long)},
          {"Vo_lat", jsonNumber(c.odometry.Vo_lat)},
          {"Vo_psi", jsonNumber(c.odometry.Vo_psi)},
          {"Vo_correlated", jsonNumber(c.odometry.Vo_correlated)},
          {"wheel_correlation", jsonNumber(c.odometry.wheel_correlation)},
          {"gyro_scale", jsonNumber(c.gyro.scale)},
          {"gyro_rate_variance", jsonNumber(c.gyro.rate_variance_rad2_per_rad)},
          {"gyro_series", series}};
}

void printChapter6(const std::vector<FusionRow>& rows, const std::vector<TrackerRatePoint>& fig,
                   std::ostream& out) {
  char line[256];
  std::string table;
  for (const FusionRow& r : rows) {
    if (r.table != table) {
      table = r.table;
      out << "\nTable " << r.table << ": " << r.label << " (" << r.runs
          << " runs, mean |error| at the end, platform frame)\n";
      std::snprintf(line, sizeof line, "  %-24s %10s %10s %10s %12s %11s %11s\n", "sensors",
                    "e_long mm", "e_lat mm", "e_psi deg", "RMSE pos mm", "NEES final", "NEES mean");
      out << line;
    }
    std::snprintf(line, sizeof line, "  %-24s %10.1f %10.1f %10.2f %12.1f %11.2f %11.2f\n",
                  r.sensors.c_str(), r.mean_abs_e_long_m * 1e3, r.mean_abs_e_lat_m * 1e3,
                  radToDeg(r.mean_abs_e_psi_rad), r.mean_rmse_position_m * 1e3, r.mean_nees_final,
                  r.mean_nees);
    out << line;
  }
  out << "\nFig. 6.1: position error against tracker rate (circle R = 1.75 m, IWC)\n";
  for (const TrackerRatePoint& p : fig) {
    std::snprintf(line, sizeof line, "  %5.1f Hz: RMSE %7.2f mm, end %7.2f mm\n", p.rate_hz,
                  p.mean_rmse_position_m * 1e3, p.mean_end_position_m * 1e3);
    out << line;
  }
}

/// results.json's `chapter_6` (Tables 6.1, 6.2a/b).
Json chapter6Json(const std::vector<FusionRow>& rows) {
  Json table = Json::array();
  for (const FusionRow& r : rows) {
    table.push_back({{"table", r.table},
                     {"case", r.label},
                     {"sensors", r.sensors},
                     {"runs", r.runs},
                     {"mean_abs_e_long", jsonNumber(r.mean_abs_e_long_m)},
                     {"mean_abs_e_lat", jsonNumber(r.mean_abs_e_lat_m)},
                     {"mean_abs_e_psi", jsonNumber(r.mean_abs_e_psi_rad)},
                     {"mean_rmse_position", jsonNumber(r.mean_rmse_position_m)},
                     {"mean_nees_final", jsonNumber(r.mean_nees_final)},
                     {"mean_nees", jsonNumber(r.mean_nees)}});
  }
  return table;
}

/// results.json's `figure_6_1`.
Json figure61Json(const std::vector<TrackerRatePoint>& fig) {
  Json points = Json::array();
  for (const TrackerRatePoint& p : fig) {
    points.push_back({{"tracker_rate", jsonNumber(p.rate_hz)},
                      {"mean_rmse_position", jsonNumber(p.mean_rmse_position_m)},
                      {"mean_end_position", jsonNumber(p.mean_end_position_m)}});
  }
  return points;
}

/// Fig. 6.1 as an SVG: RMSE [mm] against rate on a log axis.
std::string svgRatePlot(const std::vector<TrackerRatePoint>& fig) {
  double top = 1e-9;
  for (const TrackerRatePoint& p : fig) {
    top = std::max(top, p.mean_rmse_position_m * 1e3);
  }
  const double w = 420.0;
  const double h = 240.0;
  const double m = 40.0;
  std::ostringstream s;
  s << "<svg width='" << w + 2 * m << "' height='" << h + 2 * m << "'>"
    << "<rect x='" << m << "' y='" << m << "' width='" << w << "' height='" << h
    << "' fill='none' stroke='#999'/><polyline fill='none' stroke='#c33' stroke-width='2' points='";
  auto px = [&](double rate) { return m + std::log(rate / 0.5) / std::log(60.0) * w; };
  auto py = [&](double mm) { return m + h - mm / top * h; };
  for (const TrackerRatePoint& p : fig) {
    s << px(p.rate_hz) << "," << py(p.mean_rmse_position_m * 1e3) << " ";
  }
  s << "'/>";
  for (const TrackerRatePoint& p : fig) {
    s << "<text x='" << px(p.rate_hz) - 8 << "' y='" << m + h + 15 << "' font-size='11'>"
      << io::formatNumber(p.rate_hz) << "</text>";
  }
  s << "<text x='" << m << "' y='" << m - 8 << "' font-size='12'>position RMSE [mm], max "
    << io::formatNumber(std::round(top * 10) / 10) << "; x: tracker rate [Hz], log</text></svg>";
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// The stereo experiments (include/omniloc/experiments/chapter_5.hpp; docs/stereo-experiments.md).

struct Chapter5Results {
  Figure510 fig510;
  Figure62 fig62;
  StereoDemoFigures demo;
  StereoDemoTable table;
  Table63 cpu;
};

/// One series of an SVG chart: a polyline, or dots.
struct SvgSeries {
  std::vector<Eigen::Vector2d> points;
  std::string colour;
  bool dashed = false;
  bool dots = false;
};

/// A chart in the page's plain style: a frame, the series clipped to it, the axes' ends
/// written at the corners. With `square` one metre is as long on both axes.
std::string svgChart(const std::vector<SvgSeries>& series, Eigen::Vector2d lo, Eigen::Vector2d hi,
                     bool square, const std::string& x_label, const std::string& y_label,
                     const std::string& caption) {
  static int chart_count = 0;
  const std::string clip = "stereo-clip-" + std::to_string(++chart_count);
  double w = 420.0;
  double h = 240.0;
  if (square) {
    const Eigen::Vector2d span = (hi - lo).cwiseMax(1e-9);
    w = 360.0;
    h = std::min(480.0, w * span.y() / span.x());
    w = h * span.x() / span.y();
  }
  const double m = 40.0;
  auto px = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(m + (p.x() - lo.x()) / std::max(hi.x() - lo.x(), 1e-12) * w,
                           m + h - (p.y() - lo.y()) / std::max(hi.y() - lo.y(), 1e-12) * h);
  };
  std::ostringstream s;
  s << "<figure><svg width='" << w + 2 * m << "' height='" << h + 2 * m + 10
    << "' xmlns='http://www.w3.org/2000/svg'><defs><clipPath id='" << clip << "'><rect x='" << m
    << "' y='" << m << "' width='" << w << "' height='" << h << "'/></clipPath></defs>"
    << "<rect x='" << m << "' y='" << m << "' width='" << w << "' height='" << h
    << "' fill='white' stroke='#999'/><g clip-path='url(#" << clip << ")'>";
  if (lo.y() < 0.0 && hi.y() > 0.0) {  // the zero line of an error plot
    const Eigen::Vector2d a = px({lo.x(), 0.0});
    const Eigen::Vector2d b = px({hi.x(), 0.0});
    s << "<line x1='" << a.x() << "' y1='" << a.y() << "' x2='" << b.x() << "' y2='" << b.y()
      << "' stroke='#ddd'/>";
  }
  for (const SvgSeries& line : series) {
    if (line.dots) {
      for (const Eigen::Vector2d& p : line.points) {
        const Eigen::Vector2d q = px(p);
        s << "<circle cx='" << q.x() << "' cy='" << q.y() << "' r='1.2' fill='" << line.colour
          << "'/>";
      }
      continue;
    }
    s << "<polyline fill='none' stroke='" << line.colour << "' stroke-width='1.3'"
      << (line.dashed ? " stroke-dasharray='4,3'" : "") << " points='";
    for (const Eigen::Vector2d& p : line.points) {
      const Eigen::Vector2d q = px(p);
      s << q.x() << "," << q.y() << " ";
    }
    s << "'/>";
  }
  const auto number = [](double v) { return io::formatNumber(std::round(v * 100.0) / 100.0); };
  s << "</g><text x='" << m << "' y='" << m + h + 14 << "' font-size='11'>" << number(lo.x())
    << "</text><text x='" << m + w << "' y='" << m + h + 14 << "' font-size='11' text-anchor='end'>"
    << number(hi.x()) << "</text><text x='" << m + w / 2 << "' y='" << m + h + 28
    << "' font-size='11' text-anchor='middle'>" << x_label << "</text><text x='" << m - 4 << "' y='"
    << m + h << "' font-size='11' text-anchor='end'>" << number(lo.y()) << "</text><text x='"
    << m - 4 << "' y='" << m + 10 << "' font-size='11' text-anchor='end'>" << number(hi.y())
    << "</text><text x='" << m << "' y='" << m - 8 << "' font-size='12'>" << y_label
    << "</text></svg><figcaption>" << caption << "</figcaption></figure>\n";
  return s.str();
}

/// The bounding box of the series' points.
std::pair<Eigen::Vector2d, Eigen::Vector2d> bounds(const std::vector<SvgSeries>& series) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const SvgSeries& line : series) {
    for (const Eigen::Vector2d& p : line.points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  return {lo, hi};
}

/// The 2-sigma ellipse of C around p: p + 2 L u over the unit circle, L L^T = C.
std::vector<Eigen::Vector2d> twoSigmaEllipse(const Eigen::Vector2d& p, const Eigen::Matrix2d& C) {
  const Eigen::Matrix2d L = C.llt().matrixL();
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k <= 64; ++k) {
    const double a = 2.0 * kPi * k / 64.0;
    points.push_back(p + 2.0 * L * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return points;
}

/// The plots' frame for Fig. 5.10: lateral to the right (the thesis's Cx = -y), depth up.
Eigen::Vector2d thesisPlane(const Eigen::Vector2d& p_camera) {
  return {-p_camera.y(), p_camera.x()};
}

const char* const kTrackColours[] = {"#d62728", "#ff7f0e", "#1f77b4", "#2ca02c"};

std::string chapter5Svg(const Chapter5Results& r) {
  std::string html;
  {  // Fig. 5.10
    const char* colours[] = {"#d62728", "#ff7f0e", "#2ca02c", "#1f77b4", "#9467bd"};
    std::vector<SvgSeries> series;
    std::map<double, int> range_index;
    for (const TriangulationCase& c : r.fig510.cases) {
      const int k =
          range_index.emplace(c.range_m, static_cast<int>(range_index.size())).first->second;
      SvgSeries cloud{{}, colours[k % 5], false, true};
      for (std::size_t i = 0; i < c.cloud_camera.size() && i < 100; ++i) {
        cloud.points.push_back(thesisPlane(c.cloud_camera[i]));
      }
      series.push_back(cloud);
    }
    for (const TriangulationCase& c : r.fig510.cases) {
      SvgSeries ellipse{{}, "black", false, false};
      for (const Eigen::Vector2d& p : twoSigmaEllipse(c.p_true_camera, c.C_camera)) {
        ellipse.points.push_back(thesisPlane(p));
      }
      series.push_back(ellipse);
    }
    html += svgChart(series, {-3.5, 0.0}, {3.5, 7.0}, true, "lateral, right [m]", "depth [m]",
                     "Fig. 5.10: 2-sigma ellipses of (5.4) at V = 1 px^2 (black) and 100 of " +
                         std::to_string(r.fig510.cases.front().draws) +
                         " triangulated draws each (colour by range); camera at the origin");
  }
  {  // Fig. 6.2
    std::vector<SvgSeries> series;
    for (const Track* track : {&r.fig62.uncorrected, &r.fig62.corrected}) {
      SvgSeries line{{}, track == &r.fig62.corrected ? "#1f77b4" : "#d62728", false, false};
      for (const TrackSample& s : track->samples) {
        line.points.push_back({s.t_s, s.positionError()});
      }
      series.push_back(line);
    }
    auto [lo, hi] = bounds(series);
    html += svgChart(series, {lo.x(), 0.0}, hi, false, "t [s]", "position error [m]",
                     "Fig. 6.2: a start 0.5 m and 10 deg off, P0 = (1 cm)^2, (0.01 rad)^2: "
                     "initialised from the landmarks (blue), the wrong pose kept (red)");
  }
  {  // Fig. 6.3
    std::vector<SvgSeries> series;
    SvgSeries truth{{}, "black", false, false};
    for (const TimedPose& p : r.demo.truth) {
      truth.points.push_back(p.T_world_platform.translation());
    }
    series.push_back(truth);
    for (std::size_t k = 0; k < r.demo.tracks.size(); ++k) {
      SvgSeries line{{}, kTrackColours[k % 4], k > 1, false};
      for (const TrackSample& s : r.demo.tracks[k].samples) {
        line.points.push_back(s.T_world_platform.translation());
      }
      series.push_back(line);
    }
    SvgSeries marks{{}, "black", false, true};
    for (const Landmark& l : r.demo.landmarks_true) {
      for (int k = 0; k < 12; ++k) {  // a small ring, visible among the dots' size
        const double a = 2.0 * kPi * k / 12.0;
        marks.points.push_back(l.p_world + 0.04 * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
    }
    series.push_back(marks);
    auto [lo, hi] = bounds(series);
    const Eigen::Vector2d pad(0.1, 0.1);
    html += svgChart(series, lo - pad, hi + pad, true, "x [m]", "y [m]",
                     "Fig. 6.3: the stereo demo (seed " + std::to_string(r.demo.seed) +
                         "): truth (black), odometry alone (red), odometry+gyro (orange), with "
                         "stereo: augmented (blue, dashed), map (green, dashed); landmarks as "
                         "rings");
  }
  {  // Figs. 6.4 and 6.5: odometry alone against the augmented filter
    for (int axis : {0, 1}) {
      std::vector<SvgSeries> series;
      for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
        SvgSeries error{{}, kTrackColours[k], false, false};
        SvgSeries upper{{}, kTrackColours[k], true, false};
        SvgSeries lower{{}, kTrackColours[k], true, false};
        for (const TrackSample& s : r.demo.tracks[k].samples) {
          if (axis == 0) {
            error.points.push_back({s.t_s, s.positionError()});
            upper.points.push_back({s.t_s, 2.0 * s.sigma.head<2>().norm()});
          } else {
            error.points.push_back({s.t_s, radToDeg(s.error.z())});
            upper.points.push_back({s.t_s, radToDeg(2.0 * s.sigma.z())});
            lower.points.push_back({s.t_s, -radToDeg(2.0 * s.sigma.z())});
          }
        }
        series.push_back(error);
        series.push_back(upper);
        if (axis == 1) {
          series.push_back(lower);
        }
      }
      auto [lo, hi] = bounds(series);
      if (axis == 0) {
        lo.y() = 0.0;
      } else {  // symmetric, so that the band reads as one
        hi.y() = std::max(std::abs(lo.y()), std::abs(hi.y()));
        lo.y() = -hi.y();
      }
      html += svgChart(
          series, lo, hi, false, "t [s]",
          axis == 0 ? "position error [m] and 2 sqrt(sigma_x^2 + sigma_y^2)"
                    : "heading error [deg] and +-2 sigma",
          axis == 0 ? "Fig. 6.4: position error, odometry alone (red) and with stereo, "
                      "augmented filter (blue); dashed: the filter's 2 sigma"
                    : "Fig. 6.5: heading error, odometry alone (red) and with stereo (blue); "
                      "dashed: +-2 sigma");
    }
  }
  return html;
}

void printChapter5(const Chapter5Results& r, std::ostream& out) {
  char line[512];
  out << "\nFig. 5.10: triangulation uncertainty, (5.4) at V = "
      << io::formatForReading(r.fig510.pixel_variance_px2) << " px^2 against "
      << r.fig510.cases.front().draws << " noisy pixel pairs per landmark (seed " << r.fig510.seed
      << "); coverage of the 2-sigma ellipse, expected "
      << io::formatForReading(r.fig510.expected_coverage) << "\n";
  std::snprintf(line, sizeof line, "  %5s %6s %12s %12s %9s %15s %12s %12s %12s\n", "range",
                "bearing", "sigma ray mm", "sigma lat mm", "coverage", "99.9% band", "mean ray mm",
                "predicted mm", "median mm");
  out << line;
  const double p = r.fig510.expected_coverage;
  for (const TriangulationCase& c : r.fig510.cases) {
    const Eigen::Vector2d along = c.p_true_camera.normalized();
    const Eigen::Vector2d across(-along.y(), along.x());
    const double band = 3.29 * std::sqrt(p * (1.0 - p) / c.draws);
    std::snprintf(line, sizeof line,
                  "  %3.0f m %+6.0f %12.1f %12.1f %9.4f %7.4f..%6.4f %12.1f %12.1f %12.1f%s\n",
                  c.range_m, radToDeg(c.bearing_rad),
                  std::sqrt(along.dot(c.C_camera * along)) * 1e3,
                  std::sqrt(across.dot(c.C_camera * across)) * 1e3, c.coverage, p - band, p + band,
                  c.mean_offset_along_ray_m * 1e3, c.predicted_bias_along_ray_m * 1e3,
                  c.median_offset_along_ray_m * 1e3,
                  std::abs(c.coverage - p) > band ? "  outside the band" : "");
    out << line;
  }

  const Figure62& f = r.fig62;
  out << "\nFig. 6.2: a wrong initial pose (0.5 m, "
      << io::formatForReading(radToDeg(f.options.T_true_given.heading())) << " deg off, P0 std "
      << io::formatForReading(f.options.initial_std) << " m and rad), stereo demo seed "
      << f.options.seed << ", augmented filter\n";
  std::snprintf(line, sizeof line,
                "  initialised from the landmarks (%d readings): end error %6.1f mm, largest "
                "from 1 s after the first frame %6.1f mm\n",
                f.initialisation_readings, f.corrected.end_position_error_m * 1e3,
                f.corrected_max_error_after_m * 1e3);
  out << line;
  std::snprintf(line, sizeof line,
                "  the wrong pose kept:                    end error %6.1f mm, largest from 1 s "
                "after the first frame %6.1f mm\n",
                f.uncorrected.end_position_error_m * 1e3, f.uncorrected_max_error_after_m * 1e3);
  out << line;

  out << "\nFigs. 6.3-6.5 (seed " << r.demo.seed << "): end position error";
  for (const Track& t : r.demo.tracks) {
    std::snprintf(line, sizeof line, "; %s %.1f mm", t.label.c_str(), t.end_position_error_m * 1e3);
    out << line;
  }
  out << "\n\nThe stereo demo over " << r.table.rows.front().runs
      << " seeds: end-pose error (true - estimate, platform frame) and mean NEES over time "
         "(flagged outside ["
      << io::formatForReading(r.table.nees_low) << ", " << io::formatForReading(r.table.nees_high)
      << "])\n";
  std::snprintf(line, sizeof line, "  %-18s %11s %10s %10s %10s %10s %9s %9s %13s\n", "sensors",
                "end mean mm", "median mm", "e_long mm", "e_lat mm", "e_psi deg", "ratio", "NEES",
                "NEES range");
  out << line;
  for (const StereoDemoRow& row : r.table.rows) {
    const auto [lo, hi] = std::minmax_element(row.nees_mean.begin(), row.nees_mean.end());
    char flag[64] = "";
    if (row.nees_out_of_band > 0) {
      std::snprintf(flag, sizeof flag, "  <- %d of %d seeds out of band", row.nees_out_of_band,
                    row.runs);
    }
    std::snprintf(line, sizeof line,
                  "  %-18s %11.1f %10.1f %10.1f %10.1f %10.2f %9.3f %9.2f %6.2f..%5.2f%s\n",
                  row.sensors.c_str(), row.mean_end_position_m * 1e3,
                  row.median_end_position_m * 1e3, row.mean_abs_e_long_m * 1e3,
                  row.mean_abs_e_lat_m * 1e3, radToDeg(row.mean_abs_e_psi_rad),
                  row.median_ratio_to_odometry, row.mean_nees, *lo, *hi, flag);
    out << line;
  }
  out << "  ratio: median over the seeds of the end position error over odometry alone's "
         "(target <= 0.2)\n";

  const Table63& t = r.cpu;
  out << "\nTable 6.3: CPU time of the localisation algorithm for a 60 s experiment\n"
      << "  (the stereo demo's first " << io::formatForReading(t.options.duration_s) << " s, seed "
      << t.options.seed << ": " << t.frames << " stereo frames, " << t.readings << " readings, "
      << t.odometry_samples << " odometry and " << t.gyro_samples
      << " gyro samples; wall time of one thread, fastest of " << t.options.repetitions
      << " replays)\n";
  const auto stage = [&](const std::string& name, double seconds) {
    std::snprintf(line, sizeof line, "  %-58s %10.3f ms %6.1f %%\n", name.c_str(), seconds * 1e3,
                  100.0 * seconds / t.whole_s);
    out << line;
  };
  char per_pair[96];
  std::snprintf(per_pair, sizeof per_pair, "image processing (extraction, %.2f ms/pair x %d)",
                t.extraction_s_per_pair * 1e3, t.frames);
  stage(per_pair, t.image_processing_s);
  stage("triangulation (5.3)-(5.4), into the platform frame", t.triangulation_s);
  stage("odometry and gyro filter (EKF1 + EKF2, augmented predict)", t.odometry_gyro_s);
  stage("augmented filter updates (association, flush, updates)", t.augmented_updates_s);
  stage("whole", t.whole_s);
  stage("sum of the stages", t.stagesSum());
  std::snprintf(line, sizeof line,
                "  for reference: EKF1 + EKF2 alone (the same samples, no camera) %.3f ms; "
                "the timed replay's end position error %.1f mm\n"
                "  not counted: rendering %.1f ms/pair (the simulator's; %d pairs rendered, "
                "%d landmarks extracted from them); the process's CPU time in the extraction "
                "%.2f ms/pair (OpenCV's own threads)\n",
                t.odometry_gyro_without_camera_s * 1e3, t.end_position_error_m * 1e3,
                t.render_s_per_pair * 1e3, std::min(t.options.rendered_pairs, t.frames),
                t.landmarks_extracted, t.extraction_process_cpu_s_per_pair * 1e3);
  out << line;
}

/// results.json's `chapter_5`: the stereo experiments.
Json chapter5Json(const Chapter5Results& r) {
  Json cases = Json::array();
  for (const TriangulationCase& c : r.fig510.cases) {
    cases.push_back({{"range", jsonNumber(c.range_m)},
                     {"bearing", jsonNumber(c.bearing_rad)},
                     {"x", jsonNumber(c.p_true_camera.x())},
                     {"y", jsonNumber(c.p_true_camera.y())},
                     {"cov", jsonNumbers({c.C_camera(0, 0), c.C_camera(0, 1), c.C_camera(1, 1)})},
                     {"draws", c.draws},
                     {"not_triangulated", c.not_triangulated},
                     {"coverage", jsonNumber(c.coverage)},
                     {"mean_offset_along_ray", jsonNumber(c.mean_offset_along_ray_m)},
                     {"mean_offset_across_ray", jsonNumber(c.mean_offset_across_ray_m)},
                     {"median_offset_along_ray", jsonNumber(c.median_offset_along_ray_m)},
                     {"predicted_bias_along_ray", jsonNumber(c.predicted_bias_along_ray_m)}});
  }
  const Figure62& f = r.fig62;
  Json tracks = Json::array();
  for (const Track& t : r.demo.tracks) {
    tracks.push_back({{"sensors", t.label},
                      {"end_position", jsonNumber(t.end_position_error_m)},
                      {"end_heading", jsonNumber(t.end_heading_error_rad)},
                      {"nees_mean", jsonNumber(t.nees_mean)}});
  }
  Json rows = Json::array();
  for (const StereoDemoRow& row : r.table.rows) {
    rows.push_back({{"sensors", row.sensors},
                    {"runs", row.runs},
                    {"mean_end_position", jsonNumber(row.mean_end_position_m)},
                    {"median_end_position", jsonNumber(row.median_end_position_m)},
                    {"mean_abs_e_long", jsonNumber(row.mean_abs_e_long_m)},
                    {"mean_abs_e_lat", jsonNumber(row.mean_abs_e_lat_m)},
                    {"mean_abs_e_psi", jsonNumber(row.mean_abs_e_psi_rad)},
                    {"median_ratio_to_odometry", jsonNumber(row.median_ratio_to_odometry)},
                    {"mean_nees", jsonNumber(row.mean_nees)},
                    {"nees_out_of_band", row.nees_out_of_band},
                    {"end_position", jsonNumbers(row.end_position_m)},
                    {"nees", jsonNumbers(row.nees_mean)}});
  }
  const Table63& t = r.cpu;
  return {{"figure_5_10",
           {{"pixel_variance", jsonNumber(r.fig510.pixel_variance_px2)},
            {"expected_coverage", jsonNumber(r.fig510.expected_coverage)},
            {"seed", r.fig510.seed},
            {"cases", cases}}},
          {"figure_6_2",
           {{"seed", f.options.seed},
            {"first_frame_t", jsonNumber(f.first_frame_t_s)},
            {"initialisation_readings", f.initialisation_readings},
            {"corrected_end_position", jsonNumber(f.corrected.end_position_error_m)},
            {"corrected_max_after_first_frame", jsonNumber(f.corrected_max_error_after_m)},
            {"uncorrected_end_position", jsonNumber(f.uncorrected.end_position_error_m)},
            {"uncorrected_max_after_first_frame", jsonNumber(f.uncorrected_max_error_after_m)}}},
          {"figures_6_3_6_5", {{"seed", r.demo.seed}, {"tracks", tracks}}},
          {"stereo_demo",
           {{"nees_band", jsonNumbers({r.table.nees_low, r.table.nees_high})}, {"rows", rows}}},
          {"table_6_3",
           {{"duration", jsonNumber(t.options.duration_s)},
            {"frames", t.frames},
            {"readings", t.readings},
            {"odometry_samples", t.odometry_samples},
            {"gyro_samples", t.gyro_samples},
            {"image_processing", jsonNumber(t.image_processing_s)},
            {"extraction_per_pair", jsonNumber(t.extraction_s_per_pair)},
            {"extraction_process_cpu_per_pair", jsonNumber(t.extraction_process_cpu_s_per_pair)},
            {"triangulation", jsonNumber(t.triangulation_s)},
            {"odometry_gyro", jsonNumber(t.odometry_gyro_s)},
            {"augmented_updates", jsonNumber(t.augmented_updates_s)},
            {"estimator_whole", jsonNumber(t.estimator_whole_s)},
            {"whole", jsonNumber(t.whole_s)},
            {"stages_sum", jsonNumber(t.stagesSum())},
            {"render_per_pair", jsonNumber(t.render_s_per_pair)},
            {"odometry_gyro_without_camera", jsonNumber(t.odometry_gyro_without_camera_s)},
            {"landmarks_extracted", t.landmarks_extracted},
            {"end_position_error", jsonNumber(t.end_position_error_m)}}}};
}

/// The figures' data for scripts/plot_stereo.py, under OUT/stereo (about 1 MB).
void writeChapter5Csv(const fs::path& dir, const Chapter5Results& r) {
  fs::create_directories(dir);
  const auto num = [](double v) { return io::formatNumber(v); };
  {
    std::ostringstream cases;
    std::ostringstream cloud;
    cases << "case,range,bearing,x,y,cov_xx,cov_xy,cov_yy,coverage,mean_offset_along_ray\n";
    cloud << "case,x,y\n";
    for (std::size_t k = 0; k < r.fig510.cases.size(); ++k) {
      const TriangulationCase& c = r.fig510.cases[k];
      cases << k << "," << num(c.range_m) << "," << num(c.bearing_rad) << ","
            << num(c.p_true_camera.x()) << "," << num(c.p_true_camera.y()) << ","
            << num(c.C_camera(0, 0)) << "," << num(c.C_camera(0, 1)) << "," << num(c.C_camera(1, 1))
            << "," << num(c.coverage) << "," << num(c.mean_offset_along_ray_m) << "\n";
      for (const Eigen::Vector2d& p : c.cloud_camera) {
        cloud << k << "," << num(p.x()) << "," << num(p.y()) << "\n";
      }
    }
    io::writeFileAtomically((dir / "fig5_10_cases.csv").string(), cases.str());
    io::writeFileAtomically((dir / "fig5_10_cloud.csv").string(), cloud.str());
  }
  const auto trackCsv = [&](const std::vector<const Track*>& tracks,
                            const std::vector<std::string>& names, const std::string& file) {
    std::ostringstream csv;
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      csv << (k ? "," : "") << names[k] << "_t," << names[k] << "_x," << names[k] << "_y,"
          << names[k] << "_psi," << names[k] << "_ex," << names[k] << "_ey," << names[k] << "_epsi,"
          << names[k] << "_sx," << names[k] << "_sy," << names[k] << "_spsi";
    }
    csv << "\n";
    std::size_t rows = 0;
    for (const Track* t : tracks) {
      rows = std::max(rows, t->samples.size());
    }
    for (std::size_t i = 0; i < rows; ++i) {
      for (std::size_t k = 0; k < tracks.size(); ++k) {
        csv << (k ? "," : "");
        if (i >= tracks[k]->samples.size()) {
          csv << "nan,nan,nan,nan,nan,nan,nan,nan,nan,nan";
          continue;
        }
        const TrackSample& s = tracks[k]->samples[i];
        csv << num(s.t_s) << "," << num(s.T_world_platform.x()) << ","
            << num(s.T_world_platform.y()) << "," << num(s.T_world_platform.heading()) << ","
            << num(s.error.x()) << "," << num(s.error.y()) << "," << num(s.error.z()) << ","
            << num(s.sigma.x()) << "," << num(s.sigma.y()) << "," << num(s.sigma.z());
      }
      csv << "\n";
    }
    io::writeFileAtomically((dir / file).string(), csv.str());
  };
  trackCsv({&r.fig62.corrected, &r.fig62.uncorrected}, {"corrected", "kept"}, "fig6_2.csv");
  std::vector<const Track*> demo;
  for (const Track& t : r.demo.tracks) {
    demo.push_back(&t);
  }
  trackCsv(demo, {"odometry", "odometry_gyro", "stereo_augmented", "stereo_map"},
           "demo_tracks.csv");
  std::ostringstream truth;
  truth << "t,x,y,psi\n";
  for (const TimedPose& p : r.demo.truth) {
    truth << num(p.t_s) << "," << num(p.T_world_platform.x()) << "," << num(p.T_world_platform.y())
          << "," << num(p.T_world_platform.heading()) << "\n";
  }
  io::writeFileAtomically((dir / "demo_truth.csv").string(), truth.str());
  std::ostringstream marks;
  marks << "id,x,y\n";
  for (const Landmark& l : r.demo.landmarks_true) {
    marks << l.id << "," << num(l.p_world.x()) << "," << num(l.p_world.y()) << "\n";
  }
  io::writeFileAtomically((dir / "landmarks.csv").string(), marks.str());
}

}  // namespace

int runReport(const ReportOptions& o) {
  try {
    const fs::path out(o.out);
    fs::create_directories(out);
    if (o.keep_runs != "none") {
      fs::create_directories(out / "runs");
    }
    Table21Options options;
    options.runs = o.quick ? 3 : o.runs;
    if (options.runs < 1) {
      throw std::invalid_argument("--runs must be at least 1");
    }
    std::string plots;
    options.on_run =
        [&](const Table21Case& c, int run, const SimulatedRunFiles& files,
            const std::vector<std::pair<KinematicsMethod, EstimateResult>>& estimates) {
          if (o.keep_runs == "all" || (o.keep_runs == "first" && run == 0)) {
            const fs::path dir = out / "runs" / (caseSlug(c) + "-" + std::to_string(run + 1));
            writeRunDirectory(dir.string(), files);
            for (const auto& [method, result] : estimates) {
              io::writeEstimate(
                  (dir / ("estimate_" + std::string(toString(method)) + ".csv")).string(),
                  result.rows);
            }
          }
          if (run != 0) {
            return;  // the first run of each case is the one plotted
          }
          PlotTracks tracks;
          for (const TimedPose& p : files.run.groundtruth) {
            tracks.truth.push_back(p.T_world_platform.translation());
          }
          for (const auto& [method, result] : estimates) {
            auto& pts = tracks.estimates[std::string(toString(method))];
            for (const EstimateRow& r : result.rows) {
              pts.push_back(r.T_world_platform.translation());
            }
          }
          plots += svgPlot(c.label + (c.ccw ? " ccw" : " cw"), tracks);
        };
    std::cerr << "omniloc report: Table 2.1, " << options.runs << " runs per case"
              << (o.keep_runs == "none" ? std::string(", no runs written")
                                        : ", writing " + o.keep_runs + " runs of each case to " +
                                              (out / "runs").string())
              << "\n";
    const std::vector<Table21Row> rows = runTable21(options);
    std::ostringstream table;
    printTable(rows, table);
    std::cout << table.str();
    const Findings f = findings(rows);
    std::cout << "IWC: lsq better than averaging (|e_long|, |e_psi|): "
              << (f.iwc_lsq_better ? "yes" : "no") << "; AWC: largest lsq/averaging ratio "
              << f.awc_worst_ratio << "\n";
    const int calibration_runs = o.quick ? 3 : o.runs;
    std::cerr << "omniloc report: Chapter 3 (Tables 3.1-3.4), " << calibration_runs
              << " runs per series\n";
    const Chapter3Results chapter3_results = runChapter3(calibration_runs);
    std::ostringstream chapter3;
    printChapter3(chapter3_results, chapter3);
    std::cout << chapter3.str();
    const int fusion_runs = o.quick ? 3 : o.runs;
    std::cerr << "omniloc report: Chapter 6 (Tables 6.1, 6.2a/b, Fig. 6.1), " << fusion_runs
              << " runs per case\n";
    const std::vector<FusionRow> fusion = runChapter6Tables(fusion_runs);
    const std::vector<TrackerRatePoint> fig61 = runFigure61(fusion_runs);
    std::ostringstream chapter6;
    printChapter6(fusion, fig61, chapter6);
    std::cout << chapter6.str();
    const int stereo_seeds = o.quick ? 3 : o.runs;
    std::cerr << "omniloc report: stereo (Figs. 5.10, 6.2-6.5, Table 6.3), " << stereo_seeds
              << " seeds of the stereo demo\n";
    Chapter5Results chapter5_results{runFigure510(), runFigure62(), runStereoDemoFigures(),
                                     runStereoDemoTable(stereo_seeds), runTable63()};
    std::ostringstream chapter5;
    printChapter5(chapter5_results, chapter5);
    std::cout << chapter5.str();
    writeChapter5Csv(out / "stereo", chapter5_results);
    Json json = resultsJson(rows, f);
    json["chapter_3"] = chapter3Json(chapter3_results);
    json["chapter_6"] = chapter6Json(fusion);
    json["figure_6_1"] = figure61Json(fig61);
    json["chapter_5"] = chapter5Json(chapter5_results);
    io::writeFileAtomically((out / "results.json").string(), jsonFile(json));
    std::string html = htmlPage(table.str(), f, plots);
    html.replace(
        html.rfind("</body>"), 7,
        "<h2>Chapter 3: sensor models calibrated from simulated runs (Tables "
        "3.1-3.4)</h2><p>The calibration tools (docs/calibration.md) on series the "
        "simulator made with the reference platform's errors.</p><pre>" +
            chapter3.str() +
            "</pre><h2>Chapter 6: odometry, gyro and tracker fused (Tables 6.1, "
            "6.2a/b)</h2>"
            "<p>The two-stage filter of Chapter 4 on the simulated platform with the default "
            "(thesis-measured) errors; tracker fixes 180 ms late, compensated.</p><pre>" +
            chapter6.str() + "</pre><h2>Fig. 6.1: tracker rate</h2>" + svgRatePlot(fig61) +
            "</body>");
    html.replace(html.rfind("</body>"), 7,
                 "<h2>Chapter 5 and 6: the stereo camera (Figs. 5.10, 6.2-6.5, Table 6.3)</h2>"
                 "<p>The simulated stereo head (docs/stereo-camera.md) on the stereo demo: 20 s "
                 "at rest, crabbing laps with two full turns on the spot, 4 s at rest; the "
                 "augmented filter (docs/augmented-filter.md) and the map filter. Details and "
                 "the figures' script: docs/stereo-experiments.md; the plotted data is under "
                 "stereo/.</p><pre>" +
                     chapter5.str() + "</pre>" + chapter5Svg(chapter5_results) + "</body>");
    io::writeFileAtomically((out / "index.html").string(), html);
    std::cout << "report: " << (out / "index.html").string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace omniloc::cli
