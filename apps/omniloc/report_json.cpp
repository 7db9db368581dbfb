// `omniloc report`, step 2: results.json (report_json.hpp).

#include "omniloc/report_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "omniloc/filters/chi_square.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/report_thesis.hpp"

namespace omniloc::cli {

namespace {

// ---------------------------------------------------------------------------------------------
// Table 2.1 and its findings (the report's first sections, unchanged).

struct Findings {
  bool iwc_lsq_better = true;    ///< LSQ mean |e_long| and |e_psi| below averaging's, per direction
  double awc_worst_ratio = 1.0;  ///< largest lsq/averaging ratio of mean |e_long|, |e_psi| (AWC)
  double iwc_worst_ratio = 0.0;  ///< largest lsq/averaging ratio of the same (IWC)
  double thesis_iwc_worst_ratio = 0.0;  ///< the same of the thesis's values
  double thesis_awc_worst_ratio = 1.0;
};

/// The ratio, folded so that 1.5 and 1/1.5 both read 1.5.
double folded(double ratio) {
  return std::max(ratio, 1.0 / ratio);
}

Findings findings(const std::vector<Table21Row>& rows) {
  Findings f;
  for (std::size_t k = 0; k + 1 < rows.size(); k += 2) {
    const Table21Row& avg = rows[k];
    const Table21Row& lsq = rows[k + 1];
    const double ours[2] = {lsq.mean_abs_e_long_m / avg.mean_abs_e_long_m,
                            lsq.mean_abs_e_psi_rad / avg.mean_abs_e_psi_rad};
    const double theirs[2] = {std::abs(lsq.thesis_e_long_m / avg.thesis_e_long_m),
                              std::abs(lsq.thesis_e_psi_rad / avg.thesis_e_psi_rad)};
    for (int m = 0; m < 2; ++m) {
      if (avg.scenario.wheels == WheelMode::kInadmissible) {
        f.iwc_lsq_better = f.iwc_lsq_better && ours[m] < 1.0;
        f.iwc_worst_ratio = std::max(f.iwc_worst_ratio, ours[m]);
        f.thesis_iwc_worst_ratio = std::max(f.thesis_iwc_worst_ratio, theirs[m]);
      } else {
        f.awc_worst_ratio = std::max(f.awc_worst_ratio, folded(ours[m]));
        f.thesis_awc_worst_ratio = std::max(f.thesis_awc_worst_ratio, folded(theirs[m]));
      }
    }
  }
  return f;
}

Json table21Json(const std::vector<Table21Row>& rows) {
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
  return table;
}

// ---------------------------------------------------------------------------------------------
// Chapter 3.

Json momentsJson(const ErrorMoments& m) {
  return {{"mean", jsonNumber(m.mean)},
          {"variance", jsonNumber(m.variance)},
          {"std", jsonNumber(m.std)},
          {"m2", jsonNumber(m.m2)}};
}

Json vec3(const Eigen::Vector3d& v) {
  return jsonNumbers({v.x(), v.y(), v.z()});
}

/// The Table 3.1 row of the thesis for a series, or null.
Json thesisStraight(const OdometrySeriesResult& s, double speed_mps) {
  for (const thesis::StraightRow& row : thesis::kTable31) {
    if (!s.straight || std::abs(row.length_m - s.distance_m) > 1e-6 ||
        std::abs(row.speed_mps - speed_mps) > 1e-6) {
      continue;
    }
    Json axes = Json::array();
    for (const thesis::MomentAxis& a : row.axes) {
      axes.push_back({{"mean", a.mean},
                      {"variance", a.s2},
                      {"std", a.s},
                      {"m2", a.m2},
                      {"Vo", a.Vo},
                      {"model", a.model}});
    }
    return axes;
  }
  return nullptr;
}

/// "straight 4 m at 0.6 m/s awc" -> 0.6 (0 when the label has no speed).
double seriesSpeed(const std::string& label) {
  const std::size_t at = label.find(" at ");
  return at == std::string::npos ? 0.0 : std::atof(label.c_str() + at + 4);
}

Json odometrySeriesJson(const OdometryCalibration& c) {
  Json series = Json::array();
  for (const OdometrySeriesResult& s : c.series) {
    series.push_back({{"series", s.series},
                      {"runs", s.runs},
                      {"straight", s.straight},
                      {"distance", jsonNumber(s.distance_m)},
                      {"e_long", momentsJson(s.e_long)},
                      {"e_lat", momentsJson(s.e_lat)},
                      {"e_psi", momentsJson(s.e_psi)},
                      {"Vo_axis", vec3(s.Vo_axis)},
                      {"measured_m2", vec3(s.measured_m2)},
                      {"model_independent", vec3(s.model_independent)},
                      {"model_correlated", vec3(s.model_correlated)},
                      {"thesis", thesisStraight(s, seriesSpeed(s.series))}});
  }
  return series;
}

/// Table 3.2 in the thesis's layout: the two circle series (ccw, cw) per axis, both together.
Json circleJson(const OdometryCalibration& c) {
  const OdometrySeriesResult* ccw = nullptr;
  const OdometrySeriesResult* cw = nullptr;
  for (const OdometrySeriesResult& s : c.series) {
    if (!s.straight) {
      (s.series.find(" cw ") != std::string::npos ? cw : ccw) = &s;
    }
  }
  Json axes = Json::array();
  if (!ccw || !cw) {
    return axes;
  }
  const char* names[3] = {"e_long", "e_lat", "e_psi"};
  for (int k = 0; k < 3; ++k) {
    const ErrorMoments& a = k == 0 ? ccw->e_long : k == 1 ? ccw->e_lat : ccw->e_psi;
    const ErrorMoments& b = k == 0 ? cw->e_long : k == 1 ? cw->e_lat : cw->e_psi;
    const double n = ccw->runs + cw->runs;
    const double m2 = (ccw->measured_m2(k) * ccw->runs + cw->measured_m2(k) * cw->runs) / n;
    const double model =
        (ccw->model_independent(k) * ccw->runs + cw->model_independent(k) * cw->runs) / n;
    const thesis::CircleAxis& t = thesis::kTable32[static_cast<std::size_t>(k)];
    axes.push_back({{"axis", names[k]},
                    {"mean_ccw", jsonNumber(a.mean)},
                    {"variance_ccw", jsonNumber(a.variance)},
                    {"mean_cw", jsonNumber(b.mean)},
                    {"variance_cw", jsonNumber(b.variance)},
                    {"mean_all", jsonNumber((a.mean * ccw->runs + b.mean * cw->runs) / n)},
                    {"m2_all", jsonNumber(m2)},
                    {"model", jsonNumber(model)},
                    {"model_over_m2", jsonNumber(model / m2)},
                    {"thesis",
                     {{"mean_ccw", t.mean_ccw},
                      {"variance_ccw", t.s2_ccw},
                      {"mean_cw", t.mean_cw},
                      {"variance_cw", t.s2_cw},
                      {"mean_all", t.mean_all},
                      {"m2_all", t.m2_all},
                      {"model", t.model},
                      {"model_over_m2", t.model / t.m2_all}}}});
  }
  return axes;
}

Json gyroSeriesJson(const GyroScaleCalibration& g) {
  Json series = Json::array();
  for (const GyroScaleSeries& s : g.series) {
    Json thesis_kg = nullptr;
    Json thesis_noise = nullptr;
    const double rate = std::atof(s.label.c_str());
    const bool ccw = s.label.find("ccw") != std::string::npos;
    for (const thesis::ScaleRow& t : thesis::kTable33) {
      if (std::abs(t.yaw_rate_radps - rate) < 1e-6 && t.ccw == ccw) {
        thesis_kg = t.kg;
      }
    }
    for (const thesis::RateNoiseRow& t : thesis::kTable34) {
      if (std::abs(t.yaw_rate_radps - rate) < 1e-6) {
        thesis_noise = {{"mean_heading_error", t.mean_rad},
                        {"heading_error_variance", t.s2_rad2},
                        {"heading_error_std", t.s_rad},
                        {"rate_variance", t.Vbar_g}};
      }
    }
    series.push_back({{"series", s.label},
                      {"runs", s.runs},
                      {"scale", jsonNumber(s.mean_scale)},
                      {"rate_variance", jsonNumber(s.rate_variance_rad2_per_rad)},
                      {"yaw_rate", jsonNumber(rate)},
                      {"scale_std", jsonNumber(s.std_scale)},
                      {"mean_heading_error", jsonNumber(s.mean_heading_error_rad)},
                      {"heading_error_variance", jsonNumber(s.heading_error_variance)},
                      {"heading_error_std", jsonNumber(s.heading_error_std)},
                      {"thesis_scale", thesis_kg},
                      {"thesis_noise", thesis_noise}});
  }
  return series;
}

Json chapter3Json(const Chapter3Results& c) {
  return {{"Vo", jsonNumber(c.odometry.Vo)},
          {"Vo_long", jsonNumber(c.odometry.Vo_long)},
          {"Vo_lat", jsonNumber(c.odometry.Vo_lat)},
          {"Vo_psi", jsonNumber(c.odometry.Vo_psi)},
          {"Vo_correlated", jsonNumber(c.odometry.Vo_correlated)},
          {"wheel_correlation", jsonNumber(c.odometry.wheel_correlation)},
          {"gyro_scale", jsonNumber(c.gyro.scale)},
          {"gyro_rate_variance", jsonNumber(c.gyro.rate_variance_rad2_per_rad)},
          {"gyro_series", gyroSeriesJson(c.gyro)},
          {"gyro_correction_factor", jsonNumber(c.gyro.correction_factor)},
          {"odometry_series", odometrySeriesJson(c.odometry)},
          {"circle", circleJson(c.odometry)},
          {"thesis",
           {{"Vo_low", thesis::kVoLow},
            {"Vo_high", thesis::kVoHigh},
            {"Vo", thesis::kVoUsed},
            {"gyro_scale", thesis::kKgUsed},
            {"gyro_rate_variance", thesis::kVbarGUsed}}}};
}

// ---------------------------------------------------------------------------------------------
// Chapter 6.

/// The 95 % band of the mean of `runs` NEES values of 3 dof.
std::pair<double, double> meanNeesBand(int runs) {
  const int dof = 3 * std::max(runs, 1);
  return {chiSquareQuantile(dof, 0.025) / runs, chiSquareQuantile(dof, 0.975) / runs};
}

Json chapter6Json(const std::vector<FusionRow>& rows) {
  Json table = Json::array();
  const StereoDemoTable project_band;  // the band of a mean NEES over time (docs/fusion.md)
  for (const FusionRow& r : rows) {
    const auto [lo, hi] = meanNeesBand(r.runs);
    table.push_back({{"table", r.table},
                     {"case", r.label},
                     {"sensors", r.sensors},
                     {"runs", r.runs},
                     {"mean_abs_e_long", jsonNumber(r.mean_abs_e_long_m)},
                     {"mean_abs_e_lat", jsonNumber(r.mean_abs_e_lat_m)},
                     {"mean_abs_e_psi", jsonNumber(r.mean_abs_e_psi_rad)},
                     {"mean_rmse_position", jsonNumber(r.mean_rmse_position_m)},
                     {"mean_nees_final", jsonNumber(r.mean_nees_final)},
                     {"mean_nees", jsonNumber(r.mean_nees)},
                     {"nees_final_band", jsonNumbers({lo, hi})},
                     {"nees_final_in_band", r.mean_nees_final >= lo && r.mean_nees_final <= hi},
                     {"nees_band", jsonNumbers({project_band.nees_low, project_band.nees_high})},
                     {"nees_in_band", r.mean_nees >= project_band.nees_low &&
                                          r.mean_nees <= project_band.nees_high},
                     {"thesis", nullptr}});
  }
  return table;
}

Json figure61Json(const std::vector<TrackerRatePoint>& fig) {
  Json points = Json::array();
  for (const TrackerRatePoint& p : fig) {
    points.push_back({{"tracker_rate", jsonNumber(p.rate_hz)},
                      {"mean_rmse_position", jsonNumber(p.mean_rmse_position_m)},
                      {"mean_end_position", jsonNumber(p.mean_end_position_m)}});
  }
  return points;
}

// ---------------------------------------------------------------------------------------------
// Chapter 5 (the stereo experiments).

Json figure510Json(const Figure510& fig) {
  Json cases = Json::array();
  for (const TriangulationCase& c : fig.cases) {
    const Eigen::Vector2d along = c.p_true_camera.normalized();
    const Eigen::Vector2d across(-along.y(), along.x());
    const double p = fig.expected_coverage;
    const double band = 3.29 * std::sqrt(p * (1.0 - p) / c.draws);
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
                     {"predicted_bias_along_ray", jsonNumber(c.predicted_bias_along_ray_m)},
                     {"sigma_along_ray", jsonNumber(std::sqrt(along.dot(c.C_camera * along)))},
                     {"sigma_across_ray", jsonNumber(std::sqrt(across.dot(c.C_camera * across)))},
                     {"coverage_band", jsonNumbers({p - band, p + band})},
                     {"coverage_in_band", std::abs(c.coverage - p) <= band}});
  }
  return {{"pixel_variance", jsonNumber(fig.pixel_variance_px2)},
          {"expected_coverage", jsonNumber(fig.expected_coverage)},
          {"seed", fig.seed},
          {"cases", cases}};
}

Json table63Json(const Table63& t) {
  return {{"duration", jsonNumber(t.options.duration_s)},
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
          {"end_position_error", jsonNumber(t.end_position_error_m)},
          {"seed", t.options.seed},
          {"thesis", nullptr}};
}

Json chapter5Json(const Chapter5Results& r) {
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
  return {{"figure_5_10", figure510Json(r.fig510)},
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
          {"table_6_3", table63Json(r.cpu)}};
}

// ---------------------------------------------------------------------------------------------
// The figures' numbers.

Json chapter2FiguresJson(const ReportData& d) {
  Json runs = Json::array();
  for (const FirstRunError& e : d.first_runs) {
    runs.push_back({{"case", e.slug},
                    {"method", e.method},
                    {"ex", jsonNumber(e.ex_m)},
                    {"ey", jsonNumber(e.ey_m)},
                    {"epsi", jsonNumber(e.epsi_rad)}});
  }
  const auto single = [](const thesis::SingleRun& r) {
    return Json{{"ex", r.ex_m}, {"ey", r.ey_m}, {"epsi", degToRad(r.epsi_deg)}};
  };
  return {
      {"figure_2_3",
       {{"seed", 1},
        {"first_runs", runs},
        {"thesis",
         {{"averaging", single(thesis::kFig23Averaging)}, {"lsq", single(thesis::kFig23Lsq)}}}}},
      {"figure_2_4",
       {{"seed", d.fig24.seed},
        {"end_heading_error_averaging", jsonNumber(d.fig24.end_error_averaging_rad)},
        {"end_heading_error_lsq", jsonNumber(d.fig24.end_error_lsq_rad)},
        {"end_heading_error_gyro", jsonNumber(d.fig24.end_error_gyro_rad)},
        {"thesis",
         {{"end_heading_error_averaging", degToRad(thesis::kFig23Averaging.epsi_deg)},
          {"end_heading_error_lsq", degToRad(thesis::kFig23Lsq.epsi_deg)}}}}}};
}

Json chapter3FiguresJson(const ReportData& d) {
  const GyroRestFigure& g = d.fig31;
  const TrackerFigures& t = d.tracker;
  return {{"figure_3_1",
           {{"seed", g.seed},
            {"duration", jsonNumber(g.duration_s)},
            {"samples", g.samples},
            {"drift", jsonNumber(g.drift_radps)},
            {"residual_mean", jsonNumber(g.residual_mean)},
            {"sigma2", jsonNumber(g.sigma2_radps2)},
            {"excess_kurtosis", jsonNumber(g.excess_kurtosis)},
            {"thesis_sigma2", thesis::kGyroRestSigma2}}},
          {"figure_3_2",
           {{"seed", t.seed},
            {"grid_points", t.grid_points},
            {"max_distortion", jsonNumber(t.max_distortion_m)},
            {"survey_rms_raw", jsonNumber(t.survey_rms_raw_m)},
            {"survey_rms_corrected", jsonNumber(t.survey_rms_corrected_m)}}},
          {"figure_3_3",
           {{"seed", d.over_time.seed},
            {"fixes", t.fixes},
            {"rms_raw", jsonNumber(t.circle_rms_raw_m)},
            {"rms_corrected", jsonNumber(t.circle_rms_corrected_m)}}}};
}

// ---------------------------------------------------------------------------------------------
// The consistency matrix (beyond the thesis): made by scripts/consistency_matrix.py, read here.

constexpr const char* kMatrixCommand =
    "python3 scripts/consistency_matrix.py --seeds 200 --out DIR";
constexpr const char* kMatrixThen = "copy DIR/matrix.json to docs/consistency-matrix.json";

/// How the matrix is made: the script's command, then where its file goes.
Json matrixHow() {
  return {{"command", kMatrixCommand}, {"then", kMatrixThen}};
}

Json consistencyMatrixNotBuilt(const std::string& why) {
  return {{"built", false}, {"notice", why}, {"how", matrixHow()}};
}

/// A list of command-line words, as one would type them.
std::string words(const Json& list) {
  std::string line;
  for (const Json& w : list) {
    if (!line.empty()) {
      line += ' ';
    }
    line += w.get<std::string>();
  }
  return line;
}

/// A number of the matrix file (null: the script had none, e.g. no seed gave one).
Json matrixNumber(const Json& value) {
  if (value.is_null()) {
    return nullptr;
  }
  return jsonNumber(value.get<double>());
}

/// The script's matrix.json as results.json holds it; throws where the file is not one.
Json consistencyMatrixJson(const Json& m, const std::filesystem::path& file) {
  const Json& seeds = m.at("seeds");
  if (!seeds.is_array() || seeds.empty()) {
    throw std::runtime_error("no seeds");
  }
  const Json& band = m.at("final_nees_band_95");
  Json columns = Json::array();
  for (const Json& sensors : m.at("sensor_sets")) {
    for (const Json& filter : m.at("filters")) {
      columns.push_back({{"key", sensors.get<std::string>() + "/" + filter.get<std::string>()},
                         {"sensors", sensors},
                         {"filter", filter}});
    }
  }
  Json rows = Json::array();
  for (const Json& row : m.at("rows")) {
    Json cells = Json::object();
    for (const auto& [key, cell] : row.at("cells").items()) {
      cells[key] = {{"nees_final", matrixNumber(cell.at("nees_final"))},
                    {"nees_over_time", matrixNumber(cell.at("nees_over_time"))},
                    {"rmse_position_m", matrixNumber(cell.at("rmse_position_m"))},
                    {"final_in_band", cell.at("final_in_band").get<bool>()}};
    }
    rows.push_back({{"name", row.at("name")},
                    {"truth", row.at("truth")},
                    {"simulate", words(row.at("simulate"))},
                    {"calibrated_odometry", row.value("calibrated_odometry", "")},
                    {"cells", cells}});
  }
  return {{"built", true},
          {"file", file.string()},
          {"made_by", "scripts/consistency_matrix.py"},
          {"made_by_this_report", false},
          {"note",
           "made by scripts/consistency_matrix.py, not by this report run: the report copies "
           "its matrix.json"},
          {"how", matrixHow()},
          {"seeds", seeds.size()},
          {"first_seed", seeds.front()},
          {"last_seed", seeds.back()},
          {"final_nees_band_95", {matrixNumber(band.at(0)), matrixNumber(band.at(1))}},
          {"scenario", words(m.at("scenario"))},
          {"sensor_sets", m.at("sensor_sets")},
          {"filters", m.at("filters")},
          {"without_terms_config", m.value("without_terms_config", "")},
          {"columns", columns},
          {"rows", rows}};
}

// ---------------------------------------------------------------------------------------------
// The real-data accuracy (beyond the thesis): scripts/accuracy.sh's runs, scored in process.

constexpr double kRecordedNeesLow = 1.0;  ///< the project's band for a mean NEES over time
constexpr double kRecordedNeesHigh = 6.0;

Json recordedRunJson(const RecordedRunScore& s, double final_low, double final_high) {
  const TrajectoryEvaluation& e = s.evaluation;
  const bool has_nees = e.nees_rows > 0;
  const bool has_final = e.nees_final >= 0.0;
  return {
      {"name", s.name},
      {"label", s.label},
      {"dataset", s.dataset},
      {"source", s.source},
      {"import", "omniloc " + s.import_command},
      {"sensors", s.sensors},
      {"rows", s.rows},
      {"rows_scored", e.rows_matched},
      {"rows_unscored", e.rows_unmatched},
      {"nees_rows", e.nees_rows},
      {"rmse_position", jsonNumber(e.rmse_position_m)},
      {"rmse_heading", jsonNumber(e.rmse_heading_rad)},
      {"e_long", jsonNumber(e.end_error.longitudinal_m)},
      {"e_lat", jsonNumber(e.end_error.lateral_m)},
      {"e_psi", jsonNumber(e.end_error.heading_rad)},
      {"nees_mean", has_nees ? jsonNumber(e.nees_mean) : Json(nullptr)},
      {"nees_final", has_final ? jsonNumber(e.nees_final) : Json(nullptr)},
      {"nees_mean_in_band",
       has_nees && e.nees_mean >= kRecordedNeesLow && e.nees_mean <= kRecordedNeesHigh},
      {"nees_final_in_band", has_final && e.nees_final >= final_low && e.nees_final <= final_high}};
}

Json realDataJson(const ReportData& d) {
  const RecordedAccuracy& r = d.recorded;
  Json json = {{"built", r.built},
               {"doc", "docs/accuracy.md"},
               {"script", "scripts/accuracy.sh"},
               {"how",
                "per run: omniloc import, then omniloc estimate RUN_DIR (no config, no initial "
                "pose: the pose from the first landmark sightings; causal, the whole run), then "
                "omniloc evaluate RUN_DIR estimate.csv --json against the motion capture; in "
                "process, through the same functions and files"}};
  if (!r.built) {
    json["notice"] = r.notice;
  }
  Json runs = Json::array();
  for (const RecordedRunScore& s : r.runs) {
    runs.push_back(recordedRunJson(s, d.over_time.nees_low, d.over_time.nees_high));
  }
  json["runs"] = runs;
  json["missing"] = r.missing;
  json["nees_mean_band"] = jsonNumbers({kRecordedNeesLow, kRecordedNeesHigh});
  json["nees_final_band"] = jsonNumbers({d.over_time.nees_low, d.over_time.nees_high});
  json["units"] = {{"rmse_position", "m"},
                   {"rmse_heading", "rad"},
                   {"e_long", "m"},
                   {"e_lat", "m"},
                   {"e_psi", "rad"},
                   {"nees_mean", "- (3 dof)"},
                   {"nees_final", "- (3 dof)"},
                   {"rows", "estimate rows"},
                   {"seconds", "s"}};
  json["provenance"] = {{"data_dir", r.data_dir},
                        {"data_dir_from", r.data_dir_from},
                        {"seconds", jsonNumber(r.seconds)}};
  return json;
}

Json beyondJson(const ReportData& d) {
  const FusionOverTime& f = d.over_time;
  Json tracks = Json::array();
  for (const FusionTrackScore& s : f.tracks) {
    tracks.push_back({{"sensors", s.sensors},
                      {"rmse_position", jsonNumber(s.rmse_position_m)},
                      {"end_position", jsonNumber(s.end_position_m)},
                      {"nees_mean", jsonNumber(s.nees_mean)},
                      {"nees_share_in_band", jsonNumber(s.nees_share_in_band)},
                      {"nees_samples", s.nees_samples}});
  }
  return {{"over_time",
           {{"table", f.table},
            {"seed", f.seed},
            {"sample_interval", jsonNumber(f.sample_interval_s)},
            {"nees_band", jsonNumbers({f.nees_low, f.nees_high})},
            {"tracks", tracks}}},
          {"consistency_matrix", consistencyMatrixNotBuilt("not built yet")},
          {"real_data_accuracy", realDataJson(d)}};
}

// ---------------------------------------------------------------------------------------------
// The reproduction summary: each thesis finding, its number, ours, a verdict.

struct Finding {
  std::string id;
  std::string where;    ///< the thesis's table, figure or section
  std::string finding;  ///< what the thesis found, with the criterion used here
  Json thesis;          ///< its number (null: none given)
  Json ours;
  std::string unit;
  bool reproduced;
  std::string reason;  ///< one line: why it differs, or what makes it hold
  std::string doc;     ///< the section of docs/ that explains it
};

Json findingJson(const Finding& f) {
  return {{"id", f.id},
          {"where", f.where},
          {"finding", f.finding},
          {"thesis", f.thesis},
          {"ours", f.ours},
          {"unit", f.unit},
          {"verdict", f.reproduced ? "reproduced" : "differs"},
          {"reason", f.reason},
          {"doc", f.doc}};
}

constexpr const char* kIwcDoc = "docs/simulator.md#why-iwc-makes-lsq-beat-averaging-here";
constexpr const char* kGyroDoc = "docs/simulator.md#gyroscope-and-tracker";
constexpr const char* kOdometryDoc = "docs/calibration.md#odometry";

std::vector<Finding> chapter2Findings(const std::vector<Table21Row>& rows) {
  const Findings f = findings(rows);
  const Table21Row& iwc_avg = rows.front();  // R=1.75 m IWC, ccw, averaging
  std::vector<Finding> out;
  out.push_back({"table-2.1-iwc-ranking", "Table 2.1",
                 "IWC: least squares beats averaging in mean |e_long| and |e_psi|, both "
                 "directions (largest lsq/averaging ratio below 1)",
                 f.thesis_iwc_worst_ratio, jsonNumber(f.iwc_worst_ratio), "ratio", f.iwc_lsq_better,
                 "the simulated floor solves nearly the least-squares problem, so LSQ is close "
                 "to the truth by construction",
                 kIwcDoc});
  out.push_back({"table-2.1-awc-equal", "Table 2.1",
                 "AWC: the two solutions are equivalent (largest ratio either way within 1.5)",
                 f.thesis_awc_worst_ratio, jsonNumber(f.awc_worst_ratio), "ratio",
                 f.awc_worst_ratio <= 1.5,
                 "admissible wheels give consistent velocities: both return the same rigid "
                 "motion",
                 kIwcDoc});
  const bool long_sign =
      std::signbit(iwc_avg.mean_e_long_m) == std::signbit(iwc_avg.thesis_e_long_m);
  const bool psi_sign =
      std::signbit(iwc_avg.mean_e_psi_rad) == std::signbit(iwc_avg.thesis_e_psi_rad);
  const std::string sign_reason =
      "the thesis does not describe its floor or steering controller; the simulator's bias the "
      "IWC errors the other way, while the ranking holds";
  out.push_back({"table-2.1-iwc-sign-e_long", "Table 2.1",
                 "IWC R = 1.75 m ccw, averaging: mean e_long (its sign)", iwc_avg.thesis_e_long_m,
                 jsonNumber(iwc_avg.mean_e_long_m), "m", long_sign,
                 long_sign ? "same sign" : sign_reason, kIwcDoc});
  out.push_back({"table-2.1-iwc-sign-e_psi", "Table 2.1",
                 "IWC R = 1.75 m ccw, averaging: mean e_psi (its sign)", iwc_avg.thesis_e_psi_rad,
                 jsonNumber(iwc_avg.mean_e_psi_rad), "rad", psi_sign,
                 psi_sign ? "same sign" : sign_reason, kIwcDoc});
  return out;
}

double mean(std::initializer_list<double> values) {
  double sum = 0.0;
  for (double v : values) {
    sum += v;
  }
  return sum / static_cast<double>(values.size());
}

std::vector<Finding> chapter3Findings(const ReportData& d) {
  const OdometryCalibration& o = d.chapter3.odometry;
  std::vector<Finding> out;
  const bool vo_in = o.Vo >= thesis::kVoLow && o.Vo <= thesis::kVoHigh;
  out.push_back({"table-3.1-vo-lateral", "Table 3.1",
                 "Vo from the lateral errors: 1.065e-4 .. 1.436e-4 m^2/m (1.4e-4 used, and "
                 "simulated); ours pooled over every series",
                 thesis::kVoUsed, jsonNumber(o.Vo), "m^2/m", vo_in,
                 vo_in ? "the calibration recovers the simulated Vo"
                       : "not established: the simulated Vo is 1.4e-4; few runs per series or "
                         "what the floor adds to the wheels' slip",
                 kOdometryDoc});
  double thesis_long = 0.0;
  double thesis_lat = 0.0;
  for (const thesis::StraightRow& r : thesis::kTable31) {
    thesis_long += r.axes[0].Vo / thesis::kTable31.size();
    thesis_lat += r.axes[1].Vo / thesis::kTable31.size();
  }
  const double long_ratio = o.Vo_long / o.Vo_lat;
  out.push_back({"table-3.1-vo-longitudinal", "Table 3.1",
                 "Vo from the longitudinal errors several times below the lateral one (ratio "
                 "below 0.5): the wheels' errors are correlated",
                 thesis_long / thesis_lat, jsonNumber(long_ratio), "ratio", long_ratio < 0.5,
                 long_ratio < 0.5
                     ? "the ratio holds though the simulated wheels slip independently "
                       "(odometry.slip_correlation 0): why is not established"
                     : "the simulated wheels slip independently (odometry.slip_correlation 0), "
                       "so the diagonal model fits",
                 kOdometryDoc});
  const Json circle = circleJson(o);
  if (circle.size() == 3) {
    const double lat = circle[1]["model_over_m2"].get<double>();
    const double psi = circle[2]["model_over_m2"].get<double>();
    out.push_back({"table-3.2-lateral", "Table 3.2",
                   "circles: the diagonal model over-estimates the lateral variance about 60x "
                   "(model / m2 above 5)",
                   circle[1]["thesis"]["model_over_m2"], jsonNumber(lat), "ratio", lat > 5.0,
                   lat > 5.0 ? "as the thesis"
                             : "the simulated wheels slip independently, so the model the "
                               "thesis found wanting fits them",
                   kOdometryDoc});
    out.push_back({"table-3.2-heading", "Table 3.2",
                   "circles: the model under-estimates the heading variance about 1.5x (model / "
                   "m2 below 1)",
                   circle[2]["thesis"]["model_over_m2"], jsonNumber(psi), "ratio", psi < 1.0,
                   psi < 1.0 ? "as the thesis" : "not established in docs/ yet", kOdometryDoc});
  }
  const GyroScaleCalibration& g = d.chapter3.gyro;
  const bool kg_close = std::abs(g.scale - thesis::kKgUsed) < 0.01;
  out.push_back({"table-3.3-kg", "Table 3.3",
                 "Kg below 1: 0.9835 used (CF 1.017); ours the mean over all circles (within "
                 "0.01)",
                 thesis::kKgUsed, jsonNumber(g.scale), "-", kg_close,
                 kg_close ? "the calibration recovers the simulated Kg" : "not established",
                 kGyroDoc});
  std::vector<double> kg_slow, kg_fast, vg_slow, vg_fast;
  for (const GyroScaleSeries& s : g.series) {
    const bool slow = s.label.rfind("0.16", 0) == 0;
    (slow ? kg_slow : kg_fast).push_back(s.mean_scale);
    (slow ? vg_slow : vg_fast).push_back(s.rate_variance_rad2_per_rad);
  }
  const auto average = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) {
      sum += x;
    }
    return v.empty() ? std::nan("") : sum / static_cast<double>(v.size());
  };
  const double kg_step = average(kg_fast) - average(kg_slow);
  const double thesis_kg_step = mean({thesis::kTable33[2].kg, thesis::kTable33[3].kg}) -
                                mean({thesis::kTable33[0].kg, thesis::kTable33[1].kg});
  out.push_back(
      {"table-3.3-rate", "Table 3.3",
       "Kg grows with the yaw rate: mean at 0.30 rad/s less mean at 0.16 (above 0.005)",
       thesis_kg_step, jsonNumber(kg_step), "-", kg_step > 0.005,
       kg_step > 0.005 ? "as the thesis" : "the simulated gyro's scale does not depend on the rate",
       kGyroDoc});
  const double vg_ratio = average(vg_slow) / average(vg_fast);
  out.push_back({"table-3.4-rate", "Table 3.4",
                 "Vbar_g larger at 0.16 rad/s than at 0.30 (8.989e-4 against 2.374e-4; ratio "
                 "above 1.5)",
                 thesis::kTable34[0].Vbar_g / thesis::kTable34[1].Vbar_g, jsonNumber(vg_ratio),
                 "ratio", vg_ratio > 1.5,
                 vg_ratio > 1.5 ? "as the thesis"
                                : "the simulator draws one Vbar_g (5e-4, the thesis's chosen "
                                  "value) at every rate",
                 kGyroDoc});
  const double sigma_ratio = d.fig31.sigma2_radps2 / thesis::kGyroRestSigma2;
  out.push_back({"figure-3.1-sigma2", "Fig. 3.1, (3.17)",
                 "gyro at rest, drift removed: residual variance 1.184e-4 (rad/s)^2 (within 10 %)",
                 thesis::kGyroRestSigma2, jsonNumber(d.fig31.sigma2_radps2), "(rad/s)^2",
                 std::abs(sigma_ratio - 1.0) < 0.1,
                 "the simulator's Vdot_g is the thesis's (9.475e-7 rad^2/s at 125 Hz)", kGyroDoc});
  const bool gaussian = std::abs(d.fig31.excess_kurtosis) < 0.3;
  out.push_back({"figure-3.1-shape", "Fig. 3.1",
                 "the compensated readings are not quite Gaussian (ours: excess kurtosis, 0 "
                 "for a Gaussian)",
                 nullptr, jsonNumber(d.fig31.excess_kurtosis), "-", !gaussian,
                 gaussian ? "the simulator draws Gaussian noise" : "as the thesis", kGyroDoc});
  const double table_gain = d.tracker.circle_rms_corrected_m / d.tracker.circle_rms_raw_m;
  out.push_back({"figure-3.3-table", "Fig. 3.3",
                 "the grid table removes most of the tracker's distortion (ours: RMS after / "
                 "before on a circle, below 0.5)",
                 nullptr, jsonNumber(table_gain), "ratio", table_gain < 0.5,
                 "the table inverts the distortion between the surveyed points",
                 "docs/fusion.md#the-tracker-calibration-table-321-324"});
  return out;
}

std::vector<Finding> laterFindings(const ReportData& d) {
  std::vector<Finding> out;
  const StereoDemoTable band;
  for (const FusionRow& r : d.fusion) {
    if (r.sensors != "odometry") {
      continue;
    }
    const bool consistent = r.mean_nees >= band.nees_low && r.mean_nees <= band.nees_high;
    out.push_back(
        {"sec-3.1.3-conservative-" + r.table, "Sec. 3.1.3 (Table " + r.table + " runs)",
         "the odometry model with Vo = 1.4e-4 is conservative; IWC matches it less (ours: mean "
         "NEES over time of odometry alone, consistent in [1, 6], about 3)",
         nullptr, jsonNumber(r.mean_nees), "-", consistent,
         consistent ? "consistent"
                    : "the fighting wheels bias the heading and no state models it: "
                      "odometry alone on IWC is inconsistent",
         "docs/fusion.md"});
  }
  for (const TriangulationCase& c : d.chapter5.fig510.cases) {
    if (c.range_m == 5.0 && c.bearing_rad == 0.0) {
      const double p = d.chapter5.fig510.expected_coverage;
      const double band_half = 3.29 * std::sqrt(p * (1.0 - p) / c.draws);
      const bool skewed = c.coverage < p - band_half;
      out.push_back({"sec-5.3-gaussian", "Sec. 5.3, Fig. 5.10",
                     "the Gaussian of (5.4) is only approximate, the true region elongated and "
                     "skewed (ours: the 2-sigma ellipse's coverage at 5 m on the axis, below "
                     "0.8647's 99.9 % band)",
                     nullptr, jsonNumber(c.coverage), "-", skewed,
                     skewed ? "the depth's error is skewed: its mean lies beyond the truth"
                            : "not established",
                     "docs/stereo-experiments.md#fig-510-triangulation-uncertainty"});
    }
  }
  return out;
}

Json reproductionJson(const ReportData& d) {
  Json list = Json::array();
  for (const auto& group : {chapter2Findings(d.table21), chapter3Findings(d), laterFindings(d)}) {
    for (const Finding& f : group) {
      list.push_back(findingJson(f));
    }
  }
  list.push_back({{"id", "chapter-6"},
                  {"where", "Tables 6.1-6.3, Figs. 6.1-6.5"},
                  {"finding",
                   "Chapter 6's results: the available text stops inside Sec. 5.8, so only "
                   "their titles survive"},
                  {"thesis", nullptr},
                  {"ours", nullptr},
                  {"unit", "-"},
                  {"verdict", "no thesis value"},
                  {"reason", "ours are shown without a thesis column"},
                  {"doc", "docs/stereo-experiments.md"}});
  return list;
}

Json unitsJson() {
  return {{"e_long", "m"},
          {"e_lat", "m"},
          {"e_psi", "rad"},
          {"mean_abs_e_long", "m"},
          {"mean_abs_e_lat", "m"},
          {"mean_abs_e_psi", "rad"},
          {"ex", "m"},
          {"ey", "m"},
          {"epsi", "rad"},
          {"mean_rmse_position", "m"},
          {"rmse_position", "m"},
          {"end_position", "m"},
          {"mean_end_position", "m"},
          {"nees", "- (3 dof)"},
          {"Vo", "m^2/m"},
          {"m2", "m^2 or rad^2"},
          {"variance", "m^2 or rad^2"},
          {"scale", "-"},
          {"rate_variance", "rad^2/rad"},
          {"sigma2", "(rad/s)^2"},
          {"drift", "rad/s"},
          {"tracker_rate", "Hz"},
          {"duration", "s"},
          {"table_6_3 times", "s"},
          {"range", "m"},
          {"bearing", "rad"},
          {"cov", "m^2"},
          {"coverage", "-"},
          {"nees_final", "- (3 dof)"},
          {"nees_over_time", "- (3 dof)"},
          {"rmse_position_m", "m"}};
}

Json seedsJson(const ReportData& d) {
  const int n = d.runs;
  return {{"table_2_1", {{"first", 1}, {"count", n}, {"note", "per case"}}},
          {"chapter_3",
           {{"first", 1}, {"count", 12 * n}, {"note", "8 odometry series, then 4 gyro series"}}},
          {"chapter_6", {{"first", 1}, {"count", n}, {"note", "per case"}}},
          {"figure_6_1", {{"first", 1}, {"count", n}}},
          {"figure_2_3", 1},
          {"figure_2_4", d.fig24.seed},
          {"figure_3_1", d.fig31.seed},
          {"figure_3_2", d.tracker.seed},
          {"figure_5_10", d.chapter5.fig510.seed},
          {"figure_6_2", d.chapter5.fig62.options.seed},
          {"figures_6_3_6_5", d.chapter5.demo.seed},
          {"stereo_demo", {{"first", 1}, {"count", n}}},
          {"table_6_3", d.chapter5.cpu.options.seed},
          {"beyond_thesis", d.over_time.seed}};
}

}  // namespace

void setConsistencyMatrix(Json& results, const std::optional<std::filesystem::path>& file,
                          std::string* warning) {
  Json& slot = results["beyond_thesis"]["consistency_matrix"];
  if (!file) {
    slot = consistencyMatrixNotBuilt("no docs/consistency-matrix.json was found");
    return;
  }
  try {
    std::ifstream in(*file);
    if (!in) {
      throw std::runtime_error("cannot open it");
    }
    slot = consistencyMatrixJson(Json::parse(in), *file);
    results["provenance"]["seeds"]["consistency_matrix"] = {
        {"first", slot["first_seed"]},
        {"count", slot["seeds"]},
        {"note", "scripts/consistency_matrix.py's, from " + file->string()}};
  } catch (const std::exception& e) {
    const std::string why = file->string() + " could not be read (" + e.what() + ")";
    slot = consistencyMatrixNotBuilt(why);
    if (warning) {
      *warning = why;
    }
  }
}

Json reportJson(const ReportData& d, const ReportOptions& o) {
  const Findings f = findings(d.table21);
  Json json;
  json["table_2_1"] = table21Json(d.table21);
  json["findings"] = {{"iwc_lsq_better", f.iwc_lsq_better},
                      {"awc_worst_ratio", jsonNumber(f.awc_worst_ratio)},
                      {"iwc_worst_ratio", jsonNumber(f.iwc_worst_ratio)},
                      {"thesis_iwc_worst_ratio", jsonNumber(f.thesis_iwc_worst_ratio)},
                      {"thesis_awc_worst_ratio", jsonNumber(f.thesis_awc_worst_ratio)}};
  json["chapter_3"] = chapter3Json(d.chapter3);
  json["chapter_6"] = chapter6Json(d.fusion);
  json["figure_6_1"] = figure61Json(d.fig61);
  json["chapter_5"] = chapter5Json(d.chapter5);
  json["chapter_2_figures"] = chapter2FiguresJson(d);
  json["chapter_3_figures"] = chapter3FiguresJson(d);
  json["beyond_thesis"] = beyondJson(d);
  json["reproduction"] = reproductionJson(d);
  json["units"] = unitsJson();
  json["provenance"] = {{"omniloc_version", o.version},
                        {"commit", o.commit},
                        {"command_line", o.command_line},
                        {"quick", o.quick},
                        {"runs", d.runs},
                        {"jobs", o.jobs},
                        {"keep_runs", o.keep_runs},
                        {"seeds", seedsJson(d)},
                        {"experiments_seconds", jsonNumber(d.experiments_s)},
                        {"figures", {{"drawn", false}, {"notice", "not drawn yet"}}}};
  return json;
}

void setFigureStatus(Json& results, bool drawn, const std::string& notice,
                     const std::string& python, const std::string& script, double seconds) {
  results["provenance"]["figures"] = {{"drawn", drawn},
                                      {"notice", notice},
                                      {"python", python},
                                      {"script", script},
                                      {"seconds", jsonNumber(seconds)}};
}

}  // namespace omniloc::cli
