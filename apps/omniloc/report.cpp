// `omniloc report`: the thesis's experiments reproduced in simulation, as a table on the
// console, results.json and an HTML page with trajectory plots.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "omniloc/commands.hpp"
#include "omniloc/experiments/chapter_3.hpp"
#include "omniloc/experiments/chapter_6.hpp"
#include "omniloc/experiments/table_2_1.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"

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

std::string resultsJson(const std::vector<Table21Row>& rows, const Findings& f) {
  std::ostringstream j;
  j << "{\n  \"table_2_1\": [\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Table21Row& r = rows[k];
    j << "    {\"case\": \"" << r.scenario.label << "\", \"direction\": \""
      << (r.scenario.ccw ? "ccw" : "cw") << "\", \"method\": \"" << toString(r.method)
      << "\", \"runs\": " << r.runs << ", \"e_long\": " << io::formatNumber(r.mean_e_long_m)
      << ", \"e_lat\": " << io::formatNumber(r.mean_e_lat_m)
      << ", \"e_psi\": " << io::formatNumber(r.mean_e_psi_rad)
      << ", \"mean_abs_e_long\": " << io::formatNumber(r.mean_abs_e_long_m)
      << ", \"mean_abs_e_psi\": " << io::formatNumber(r.mean_abs_e_psi_rad)
      << ", \"thesis_e_long\": " << io::formatNumber(r.thesis_e_long_m)
      << ", \"thesis_e_lat\": " << io::formatNumber(r.thesis_e_lat_m)
      << ", \"thesis_e_psi\": " << io::formatNumber(r.thesis_e_psi_rad) << "}"
      << (k + 1 < rows.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"findings\": {\"iwc_lsq_better\": " << (f.iwc_lsq_better ? "true" : "false")
    << ", \"awc_worst_ratio\": " << io::formatNumber(f.awc_worst_ratio) << "}\n}\n";
  return j.str();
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

std::string chapter3Json(const Chapter3Results& c) {
  std::ostringstream j;
  j << "  \"chapter_3\": {\"Vo\": " << io::formatNumber(c.odometry.Vo)
    << ", \"Vo_long\": " << io::formatNumber(c.odometry.Vo_long)
    << ", \"Vo_lat\": " << io::formatNumber(c.odometry.Vo_lat)
    << ", \"Vo_psi\": " << io::formatNumber(c.odometry.Vo_psi)
    << ", \"Vo_correlated\": " << io::formatNumber(c.odometry.Vo_correlated)
    << ", \"wheel_correlation\": " << io::formatNumber(c.odometry.wheel_correlation)
    << ", \"gyro_scale\": " << io::formatNumber(c.gyro.scale)
    << ", \"gyro_rate_variance\": " << io::formatNumber(c.gyro.rate_variance_rad2_per_rad)
    << ", \"gyro_series\": [";
  for (std::size_t k = 0; k < c.gyro.series.size(); ++k) {
    const GyroScaleSeries& s = c.gyro.series[k];
    j << (k ? ", " : "") << "{\"series\": \"" << s.label << "\", \"runs\": " << s.runs
      << ", \"scale\": " << io::formatNumber(s.mean_scale)
      << ", \"rate_variance\": " << io::formatNumber(s.rate_variance_rad2_per_rad) << "}";
  }
  j << "]},\n";
  return j.str();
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

std::string chapter6Json(const std::vector<FusionRow>& rows,
                         const std::vector<TrackerRatePoint>& fig) {
  std::ostringstream j;
  j << "  \"chapter_6\": [\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const FusionRow& r = rows[k];
    j << "    {\"table\": \"" << r.table << "\", \"case\": \"" << r.label << "\", \"sensors\": \""
      << r.sensors << "\", \"runs\": " << r.runs
      << ", \"mean_abs_e_long\": " << io::formatNumber(r.mean_abs_e_long_m)
      << ", \"mean_abs_e_lat\": " << io::formatNumber(r.mean_abs_e_lat_m)
      << ", \"mean_abs_e_psi\": " << io::formatNumber(r.mean_abs_e_psi_rad)
      << ", \"mean_rmse_position\": " << io::formatNumber(r.mean_rmse_position_m)
      << ", \"mean_nees_final\": " << io::formatNumber(r.mean_nees_final)
      << ", \"mean_nees\": " << io::formatNumber(r.mean_nees) << "}"
      << (k + 1 < rows.size() ? "," : "") << "\n";
  }
  j << "  ],\n  \"figure_6_1\": [";
  for (std::size_t k = 0; k < fig.size(); ++k) {
    j << (k ? ", " : "") << "{\"tracker_rate\": " << io::formatNumber(fig[k].rate_hz)
      << ", \"mean_rmse_position\": " << io::formatNumber(fig[k].mean_rmse_position_m)
      << ", \"mean_end_position\": " << io::formatNumber(fig[k].mean_end_position_m) << "}";
  }
  j << "]\n";
  return j.str();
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
    std::string json = resultsJson(rows, f);
    json.replace(json.rfind("\n}"), 3,
                 ",\n" + chapter3Json(chapter3_results) + chapter6Json(fusion, fig61) + "}");
    io::writeFileAtomically((out / "results.json").string(), json);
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
    io::writeFileAtomically((out / "index.html").string(), html);
    std::cout << "report: " << (out / "index.html").string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace omniloc::cli
