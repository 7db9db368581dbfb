// `omniloc report`, step 1: the experiments, and the figures' data as CSV (report_data.hpp).

#include "omniloc/report_data.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "omniloc/calibration/tracker_survey_calibration.hpp"
#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/filters/chi_square.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

std::string num(double v) {
  return io::formatNumber(v);
}

/// Progress of one experiment on stderr: "  Table 2.1: 12/40 runs", rewritten in place on a
/// terminal; into a log, the finished count only.
ParallelOptions withProgress(const ReportOptions& o, const std::string& experiment) {
  ParallelOptions p;
  p.jobs = o.jobs;
  const bool terminal = isatty(STDERR_FILENO) != 0;
  p.on_done = [experiment, terminal](int done, int total) {
    if (terminal || done == total) {
      std::cerr << (terminal ? "\r" : "") << "  " << experiment << ": " << done << "/" << total
                << " runs" << (done == total ? "\n" : "") << std::flush;
    }
  };
  return p;
}

std::string caseSlug(const Table21Case& c) {
  std::string slug = c.wheels == WheelMode::kInadmissible ? "iwc" : "awc";
  slug += "-r" + io::formatNumber(c.radius_m) + (c.ccw ? "-ccw" : "-cw");
  return slug;
}

/// Appends `PREFIXtrack,t,x,y,psi` rows, every `step`-th pose.
void appendTrack(std::ostringstream& csv, const std::string& track,
                 const std::vector<TimedPose>& poses, std::size_t step,
                 const std::string& prefix = "") {
  for (std::size_t k = 0; k < poses.size(); k += step) {
    const Pose2& p = poses[k].T_world_platform;
    csv << prefix << track << "," << num(poses[k].t_s) << "," << num(p.x()) << "," << num(p.y())
        << "," << num(p.heading()) << "\n";
  }
}

std::vector<TimedPose> estimatePoses(const std::vector<EstimateRow>& rows) {
  std::vector<TimedPose> poses;
  for (const EstimateRow& r : rows) {
    poses.push_back({r.t_s, r.T_world_platform});
  }
  return poses;
}

/// Table 2.1, its plotted first runs (Fig. 2.3, data/fig2_3.csv) and the runs kept in runs/.
std::vector<Table21Row> table21(const ReportOptions& o, const fs::path& out, int runs,
                                std::vector<FirstRunError>& first_runs) {
  Table21Options options;
  options.runs = runs;
  options.parallel = withProgress(o, "Table 2.1");
  std::ostringstream csv;
  csv << "case,track,t,x,y,psi\n";
  options.on_run = [&](const Table21Case& c, int run, const SimulatedRunFiles& files,
                       const std::vector<std::pair<KinematicsMethod, EstimateResult>>& estimates) {
    if (o.keep_runs == "all" || (o.keep_runs == "first" && run == 0)) {
      const fs::path dir = out / "runs" / (caseSlug(c) + "-" + std::to_string(run + 1));
      writeRunDirectory(dir.string(), files);
      for (const auto& [method, result] : estimates) {
        io::writeEstimate((dir / ("estimate_" + std::string(toString(method)) + ".csv")).string(),
                          result.rows);
      }
    }
    if (run != 0) {
      return;  // the first run of each case is the one plotted
    }
    const std::string prefix = caseSlug(c) + ",";
    appendTrack(csv, "truth", files.run.groundtruth, 5, prefix);
    const Pose2& T_true_end = files.run.groundtruth.back().T_world_platform;
    for (const auto& [method, result] : estimates) {
      appendTrack(csv, std::string(toString(method)), estimatePoses(result.rows), 5, prefix);
      const Pose2& T_end = result.rows.back().T_world_platform;
      first_runs.push_back({caseSlug(c), std::string(toString(method)), T_true_end.x() - T_end.x(),
                            T_true_end.y() - T_end.y(),
                            angleDifference(T_true_end.heading(), T_end.heading())});
    }
  };
  std::vector<Table21Row> rows = runTable21(options);
  io::writeFileAtomically((out / "data" / "fig2_3.csv").string(), csv.str());
  return rows;
}

/// Fig. 2.4: the IWC R = 1.75 m ccw circle with a gyro (seed 1; the gyro adds the 20 s
/// standstill that measures its drift, so the run is not Table 2.1's first one).
HeadingFigure figure24(const fs::path& out) {
  ScenarioSpec spec;
  spec.kind = "circle";
  spec.radius_m = 1.75;
  SimulatorConfig config;
  config.simulate_gyro = true;
  const SimulatedRunFiles files = simulateScenario(spec, config);
  std::ostringstream csv;
  csv << "track,t,x,y,psi\n";
  appendTrack(csv, "truth", files.run.groundtruth, 5);
  HeadingFigure fig;
  const double psi_true_end = files.run.groundtruth.back().T_world_platform.heading();
  for (const KinematicsMethod method :
       {KinematicsMethod::kAveraging, KinematicsMethod::kLeastSquares}) {
    EstimateOptions options;
    options.kinematics = method;
    options.initial_pose = files.info.initial_pose;
    const EstimateResult r = estimateOdometry(files.info.platform, files.run.odometry, options);
    appendTrack(csv, std::string(toString(method)), estimatePoses(r.rows), 5);
    const double e = angleDifference(psi_true_end, r.rows.back().T_world_platform.heading());
    (method == KinematicsMethod::kAveraging ? fig.end_error_averaging_rad : fig.end_error_lsq_rad) =
        e;
  }
  // The gyro integrated as the thesis's plot shows it: drift from the standstill before the
  // motion (the first 19.5 s of its 20), scale corrected with the filter's Kg.
  double drift_sum = 0.0;
  int drift_count = 0;
  for (const GyroSample& g : files.gyro) {
    if (g.t_s < 19.5) {
      drift_sum += g.rate_radps;
      ++drift_count;
    }
  }
  const double drift = drift_sum / std::max(drift_count, 1);
  const double kg = GyroParameters{}.scale;
  std::vector<TimedPose> gyro_heading;
  double psi = files.info.initial_pose.heading();
  double t_prev = files.gyro.front().t_s;
  for (const GyroSample& g : files.gyro) {
    psi += (g.rate_radps - drift) * (g.t_s - t_prev) / kg;
    t_prev = g.t_s;
    gyro_heading.push_back({g.t_s, Pose2(0.0, 0.0, psi)});
  }
  appendTrack(csv, "gyro", gyro_heading, 5);
  fig.end_error_gyro_rad = angleDifference(psi_true_end, psi);
  io::writeFileAtomically((out / "data" / "fig2_4.csv").string(), csv.str());
  return fig;
}

/// Fig. 3.1: 300 s of gyro at rest, the drift removed by the regression (3.17).
GyroRestFigure figure31(const fs::path& out) {
  GyroRestFigure fig;
  fig.duration_s = 300.0;
  ScenarioSpec spec;
  spec.kind = "standstill";
  spec.standstill_s = fig.duration_s;
  SimulatorConfig config;
  config.simulate_odometry = false;
  config.simulate_gyro = true;
  const std::vector<GyroSample> gyro = simulateScenario(spec, config).gyro;
  // Omega = alpha + beta t + eps, least squares.
  double st = 0.0, sr = 0.0, stt = 0.0, str = 0.0;
  const double n = static_cast<double>(gyro.size());
  for (const GyroSample& g : gyro) {
    st += g.t_s;
    sr += g.rate_radps;
    stt += g.t_s * g.t_s;
    str += g.t_s * g.rate_radps;
  }
  const double beta = (n * str - st * sr) / (n * stt - st * st);
  fig.drift_radps = (sr - beta * st) / n;
  std::vector<double> residuals;
  for (const GyroSample& g : gyro) {
    residuals.push_back(g.rate_radps - fig.drift_radps - beta * g.t_s);
  }
  double m1 = 0.0, m2 = 0.0, m4 = 0.0;
  for (double r : residuals) {
    m1 += r / n;
  }
  for (double r : residuals) {
    m2 += (r - m1) * (r - m1) / n;
    m4 += std::pow(r - m1, 4) / n;
  }
  fig.samples = static_cast<int>(gyro.size());
  fig.residual_mean = m1;
  fig.sigma2_radps2 = m2;
  fig.excess_kurtosis = m4 / (m2 * m2) - 3.0;
  std::ostringstream csv;
  csv << "residual\n";
  for (double r : residuals) {
    csv << num(r) << "\n";
  }
  io::writeFileAtomically((out / "data" / "fig3_1.csv").string(), csv.str());
  return fig;
}

/// Fig. 3.2: the lab survey of seed 1, grid means against the true points.
void figure32(const fs::path& out, TrackerFigures& fig) {
  ScenarioSpec spec;
  spec.kind = "grid-survey";
  SimulatorConfig config;
  config.seed = fig.seed;
  const SimulatedRunFiles files = simulateScenario(spec, config);
  const io::SurveyFile& survey = *files.survey;
  std::ostringstream csv;
  csv << "i,j,x_true,y_true,x_measured,y_measured\n";
  const std::size_t nx = survey.xs.size();
  for (std::size_t k = 0; k < survey.grid_points.size(); ++k) {
    const SurveyReadings& point = survey.grid_points[k];
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& r : point.readings) {
      mean += r / static_cast<double>(point.readings.size());
    }
    fig.max_distortion_m = std::max(fig.max_distortion_m, (mean - point.p_true).norm());
    csv << k % nx << "," << k / nx << "," << num(point.p_true.x()) << "," << num(point.p_true.y())
        << "," << num(mean.x()) << "," << num(mean.y()) << "\n";
  }
  fig.grid_points = static_cast<int>(survey.grid_points.size());
  fig.survey_rms_raw_m = files.tracker_calibration->rms_raw_m;
  fig.survey_rms_corrected_m = files.tracker_calibration->rms_corrected_m;
  io::writeFileAtomically((out / "data" / "fig3_2.csv").string(), csv.str());
}

/// Fig. 3.3: the fixes of a circle (Table 6.2a's run) raw and through the lab's table, against
/// the truth when each was measured (arrival less the delay).
void figure33(const fs::path& out, const SimulatedRunFiles& files, TrackerFigures& fig) {
  const TrackerCalibration table = tableFromSurvey(*files.tracker_calibration);
  std::ostringstream csv;
  csv << "track,t,x,y,psi\n";
  appendTrack(csv, "truth", files.run.groundtruth, 5);
  double raw_sq = 0.0;
  double corrected_sq = 0.0;
  int count = 0;
  std::ostringstream fixes;
  for (const TrackerSample& s : files.tracker) {
    Pose2 T_true;
    const std::optional<CorrectedFix> fix = table.correct(s.p_raw);
    if (!fix ||
        !interpolatePose(files.run.groundtruth, s.t_s - files.config.tracker.delay_s, T_true)) {
      continue;
    }
    raw_sq += (s.p_raw - T_true.translation()).squaredNorm();
    corrected_sq += (fix->p_world - T_true.translation()).squaredNorm();
    ++count;
    fixes << "raw," << num(s.t_s) << "," << num(s.p_raw.x()) << "," << num(s.p_raw.y())
          << ",nan\ncorrected," << num(s.t_s) << "," << num(fix->p_world.x()) << ","
          << num(fix->p_world.y()) << ",nan\n";
  }
  fig.fixes = count;
  fig.circle_rms_raw_m = std::sqrt(raw_sq / std::max(count, 1));
  fig.circle_rms_corrected_m = std::sqrt(corrected_sq / std::max(count, 1));
  io::writeFileAtomically((out / "data" / "fig3_3.csv").string(), csv.str() + fixes.str());
}

/// Beyond the thesis: the run's estimates every sample_interval_s against the truth, with
/// their covariance and NEES (data/fusion_tracks.csv).
FusionOverTime fusionOverTime(const fs::path& out, const FusionCaseRun& run) {
  FusionOverTime result;
  result.nees_low = chiSquareQuantile(3, 0.025);
  result.nees_high = chiSquareQuantile(3, 0.975);
  const char* const names[] = {"odometry", "odometry_gyro", "odometry_gyro_tracker",
                               "no_delay_compensation"};
  std::ostringstream csv;
  csv << "set,t,x,y,psi,ex,ey,epsi,cov_xx,cov_xy,cov_yy,cov_psipsi,nees\n";
  for (std::size_t k = 0; k < run.estimates.size(); ++k) {
    const auto& [sensors, estimate] = run.estimates[k];
    const TrajectoryEvaluation e = evaluateTrajectory(run.files.run.groundtruth, estimate.rows);
    FusionTrackScore score{sensors,
                           e.rmse_position_m,
                           std::hypot(e.end_error.longitudinal_m, e.end_error.lateral_m),
                           e.nees_mean,
                           0.0,
                           0};
    int in_band = 0;
    double next_t = -1e9;
    for (const EstimateRow& row : estimate.rows) {
      Pose2 T_true;
      if (row.t_s < next_t || !interpolatePose(run.files.run.groundtruth, row.t_s, T_true)) {
        continue;
      }
      next_t = row.t_s + result.sample_interval_s - 1e-9;
      const double value = nees(T_true, row);
      if (value >= 0.0) {
        ++score.nees_samples;
        in_band += value >= result.nees_low && value <= result.nees_high;
      }
      const Eigen::Matrix3d& P = row.covariance;
      csv << names[k] << "," << num(row.t_s) << "," << num(row.T_world_platform.x()) << ","
          << num(row.T_world_platform.y()) << "," << num(row.T_world_platform.heading()) << ","
          << num(T_true.x() - row.T_world_platform.x()) << ","
          << num(T_true.y() - row.T_world_platform.y()) << ","
          << num(angleDifference(T_true.heading(), row.T_world_platform.heading())) << ","
          << num(P(0, 0)) << "," << num(P(0, 1)) << "," << num(P(1, 1)) << "," << num(P(2, 2))
          << "," << (value >= 0.0 ? num(value) : std::string("nan")) << "\n";
    }
    score.nees_share_in_band = in_band / std::max(1.0, static_cast<double>(score.nees_samples));
    result.tracks.push_back(score);
  }
  io::writeFileAtomically((out / "data" / "fusion_tracks.csv").string(), csv.str());
  return result;
}

/// The stereo figures' data for scripts/plot_stereo.py, under OUT/stereo (about 1 MB).
void writeChapter5Csv(const fs::path& dir, const Chapter5Results& r) {
  fs::create_directories(dir);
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

std::vector<std::string> reportOutputs() {
  return {"index.html", "results.json", "runs", "data", "figures", "stereo", "recorded"};
}

ReportData collectReportData(const ReportOptions& o, const fs::path& out) {
  const auto start = std::chrono::steady_clock::now();
  ReportData d;
  d.runs = o.quick ? 3 : o.runs;
  fs::create_directories(out / "data");
  std::cerr << "omniloc report: " << d.runs << " runs per case on " << o.jobs << " threads"
            << (o.keep_runs == "none" ? std::string(", no runs written")
                                      : ", writing " + o.keep_runs + " runs of each case to " +
                                            (out / "runs").string())
            << "\n";
  d.table21 = table21(o, out, d.runs, d.first_runs);
  d.fig24 = figure24(out);
  d.chapter3 = runChapter3(d.runs, withProgress(o, "Chapter 3 (Tables 3.1-3.4)"));
  d.fig31 = figure31(out);
  figure32(out, d.tracker);
  d.fusion = runChapter6Tables(d.runs, withProgress(o, "Chapter 6 (Tables 6.1, 6.2a/b)"));
  d.fig61 = runFigure61(d.runs, withProgress(o, "Fig. 6.1"));
  const FusionCaseRun case_run = runFusionCase(d.over_time.table, d.over_time.seed);
  figure33(out, case_run.files, d.tracker);
  d.over_time = fusionOverTime(out, case_run);
  std::cerr << "  stereo (Figs. 5.10, 6.2-6.5, Table 6.3)\n";
  d.chapter5 = {runFigure510(), runFigure62(), runStereoDemoFigures(),
                runStereoDemoTable(d.runs, withProgress(o, "stereo demo")), runTable63()};
  writeChapter5Csv(out / "stereo", d.chapter5);
  d.recorded = scoreRecordedData(o, out);
  d.experiments_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

}  // namespace omniloc::cli
