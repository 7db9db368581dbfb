// `omniloc report`: the thesis's experiments reproduced in simulation, as tables on the
// console, results.json and an HTML page with the figures (docs/report.md). The steps:
// report_data (the experiments, the figures' CSV), report_json (results.json),
// report_figures (scripts/report_figures.py draws the PNGs), report_page (index.html).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "omniloc/commands.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"
#include "omniloc/json_output.hpp"
#include "omniloc/report_data.hpp"
#include "omniloc/report_figures.hpp"
#include "omniloc/report_json.hpp"
#include "omniloc/report_page.hpp"

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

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

// ---------------------------------------------------------------------------------------------
// The stereo experiments (include/omniloc/experiments/chapter_5.hpp; docs/stereo-experiments.md).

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

/// Removes what an earlier report left in `out` (only the report's own files and folders), so
/// that nothing survives that the new page does not describe.
void clearEarlierReport(const fs::path& out) {
  for (const std::string& name : reportOutputs()) {
    fs::remove_all(out / name);
  }
}

void printConsole(const ReportData& d, const Json& results, std::ostream& out) {
  printTable(d.table21, out);
  const Json& f = results["findings"];
  out << "IWC: lsq better than averaging (|e_long|, |e_psi|): "
      << (f["iwc_lsq_better"].get<bool>() ? "yes" : "no") << "; AWC: largest lsq/averaging ratio "
      << f["awc_worst_ratio"] << "\n";
  printChapter3(d.chapter3, out);
  printChapter6(d.fusion, d.fig61, out);
  printChapter5(d.chapter5, out);
  const Json& matrix = results["beyond_thesis"]["consistency_matrix"];
  out << "\nConsistency matrix (beyond the thesis): "
      << (matrix["built"].get<bool>()
              ? matrix["file"].get<std::string>() + ", " +
                    std::to_string(matrix["seeds"].get<int>()) +
                    " seeds, made by scripts/consistency_matrix.py"
              : "not built (" + matrix["notice"].get<std::string>() + "; build it with " +
                    matrix["how"]["command"].get<std::string>() + ", then " +
                    matrix["how"]["then"].get<std::string>() + ")")
      << "\n";
  const Json& real = results["beyond_thesis"]["real_data_accuracy"];
  out << "\nReal-data accuracy (beyond the thesis): ";
  if (!real["built"].get<bool>()) {
    out << "not built (" << real["notice"].get<std::string>() << ")\n";
  } else {
    char line[256];
    out << real["runs"].size() << (real["runs"].size() == 1 ? " recorded run" : " recorded runs")
        << " from " << real["provenance"]["data_dir"].get<std::string>() << " ("
        << io::formatForReading(real["provenance"]["seconds"].get<double>()) << " s)\n";
    std::snprintf(line, sizeof line, "  %-20s %12s %13s %11s %11s\n", "run", "RMSE pos [m]",
                  "RMSE psi [rad]", "NEES mean", "NEES final");
    out << line;
    const auto value = [](const Json& v) { return v.is_number() ? v.get<double>() : NAN; };
    for (const Json& r : real["runs"]) {
      std::snprintf(line, sizeof line, "  %-20s %12.4f %13.4f %11.2f %11.2f\n",
                    r["label"].get<std::string>().c_str(), value(r["rmse_position"]),
                    value(r["rmse_heading"]), value(r["nees_mean"]), value(r["nees_final"]));
      out << line;
    }
  }
  out << "\nReproduction:\n";
  for (const Json& r : results["reproduction"]) {
    out << "  " << r["verdict"].get<std::string>() << ": " << r["where"].get<std::string>() << ", "
        << r["finding"].get<std::string>() << "\n";
  }
}

FigureRun figures(const ReportOptions& o, const fs::path& out) {
  if (o.no_figures) {
    FigureRun none;
    none.notice = "not asked for (--no-figures)";
    return none;
  }
  std::cerr << "omniloc report: drawing the figures\n";
  return drawFigures(out, o.jobs);
}

}  // namespace

int runReport(const ReportOptions& o) {
  try {
    if ((o.quick ? 3 : o.runs) < 1) {
      throw std::invalid_argument("--runs must be at least 1");
    }
    const auto start = std::chrono::steady_clock::now();
    const fs::path out(o.out);
    clearEarlierReport(out);
    fs::create_directories(out);
    const ReportData data = collectReportData(o, out);
    Json results = reportJson(data, o);
    // The consistency matrix is scripts/consistency_matrix.py's (200 seeds, about 25 min): the
    // report shows the file it wrote, and does not run it.
    std::string matrix_warning;
    setConsistencyMatrix(results, findConsistencyMatrix(), &matrix_warning);
    if (!matrix_warning.empty()) {
      std::cerr << "omniloc report: consistency matrix not shown: " << matrix_warning << "\n";
    }
    printConsole(data, results, std::cout);
    // results.json first: the figures' script may read it.
    io::writeFileAtomically((out / "results.json").string(), jsonFile(results));
    const FigureRun drawn = figures(o, out);
    setFigureStatus(results, drawn.drawn, drawn.notice, drawn.python, drawn.script, drawn.seconds);
    io::writeFileAtomically((out / "results.json").string(), jsonFile(results));
    io::writeFileAtomically((out / "index.html").string(),
                            reportPage(results, loadFigures(out), docRoot()));
    if (!drawn.drawn) {
      std::cerr << "omniloc report: figures not drawn: " << drawn.notice << "\n";
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "report: " << (out / "index.html").string() << " ("
              << io::formatForReading(seconds) << " s)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace omniloc::cli
