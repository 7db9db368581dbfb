#include "omniloc/experiments/chapter_5.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <stdexcept>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/experiments/parallel.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/sim/random_streams.hpp"
#include "omniloc/sim/stereo_renderer.hpp"
#include "omniloc/vision/stereo_extraction.hpp"

namespace omniloc {

SimulatedRunFiles simulateStereoDemo(std::uint64_t seed, std::optional<double> survey_std_m) {
  SimulatorConfig config;
  config.seed = seed;
  config.simulate_gyro = true;
  config.simulate_stereo = true;
  if (survey_std_m) {
    config.stereo.landmark_survey_std_m = *survey_std_m;
  }
  ScenarioSpec spec;
  spec.kind = "stereo-demo";
  return simulateScenario(spec, config);
}

RunSamples stereoDemoSamples(const SimulatedRunFiles& files) {
  RunSamples samples;
  samples.odometry = files.run.odometry;
  samples.gyro = files.gyro;
  samples.stereo = files.stereo->readings;
  return samples;
}

namespace {

// ---------------------------------------------------------------------------------------------
// The four ways of estimating the stereo demo.

enum class DemoSensors { kOdometry, kOdometryGyro, kStereoAugmented, kStereoMap };
constexpr DemoSensors kDemoSensors[] = {DemoSensors::kOdometry, DemoSensors::kOdometryGyro,
                                        DemoSensors::kStereoAugmented, DemoSensors::kStereoMap};

const char* label(DemoSensors sensors) {
  switch (sensors) {
    case DemoSensors::kOdometry:
      return "odometry";
    case DemoSensors::kOdometryGyro:
      return "odometry+gyro";
    case DemoSensors::kStereoAugmented:
      return "stereo augmented";
    case DemoSensors::kStereoMap:
      return "stereo map";
  }
  return "";
}

EstimateOptions demoOptions(const SimulatedRunFiles& files, DemoSensors sensors) {
  EstimateOptions options;
  options.initial_pose = files.info.initial_pose;
  options.fusion = FusionSettings{};
  options.fusion.use_tracker = false;
  // "Odometry alone" is the wheels only, as the thesis's Fig. 6.4: no gyro either.
  options.fusion.use_gyro = sensors != DemoSensors::kOdometry;
  const bool stereo =
      sensors == DemoSensors::kStereoAugmented || sensors == DemoSensors::kStereoMap;
  options.fusion.stereo.use = stereo;
  if (stereo) {
    options.fusion.stereo.camera = *files.info.stereo_camera;
    options.fusion.stereo.map = files.stereo->surveyed_map;
    options.fusion.stereo.filter = sensors == DemoSensors::kStereoMap
                                       ? StereoLandmarkFilter::kMap
                                       : StereoLandmarkFilter::kAugmented;
  }
  return options;
}

EstimateResult estimateDemo(const SimulatedRunFiles& files, const EstimateOptions& options) {
  return estimateRun(files.info.platform, stereoDemoSamples(files), std::nullopt, options);
}

/// The estimate rows on a grid of sample_interval_s from the first row: at each grid time the
/// newest row at or before it (the causal estimate then), against the truth at the row's time.
Track sampleTrack(const std::string& name, const SimulatedRunFiles& files,
                  const EstimateResult& result, double sample_interval_s) {
  Track track;
  track.label = name;
  const std::vector<TimedPose>& truth = files.run.groundtruth;
  const std::vector<EstimateRow>& rows = result.rows;
  std::size_t next = 0;
  for (int k = 0;; ++k) {
    const double t = rows.front().t_s + k * sample_interval_s;
    if (t > rows.back().t_s + 1e-9) {
      break;
    }
    while (next + 1 < rows.size() && rows[next + 1].t_s <= t + 1e-9) {
      ++next;
    }
    const EstimateRow& row = rows[next];
    Pose2 T_world_true;
    if (!interpolatePose(truth, row.t_s, T_world_true)) {
      continue;
    }
    TrackSample sample;
    sample.t_s = row.t_s;
    sample.T_world_platform = row.T_world_platform;
    sample.error.head<2>() = T_world_true.translation() - row.T_world_platform.translation();
    sample.error.z() = angleDifference(T_world_true.heading(), row.T_world_platform.heading());
    sample.sigma = row.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    track.samples.push_back(sample);
  }
  const TrajectoryEvaluation evaluation = evaluateTrajectory(truth, rows);
  track.end_position_error_m =
      std::hypot(evaluation.end_error.longitudinal_m, evaluation.end_error.lateral_m);
  track.end_heading_error_rad = evaluation.end_error.heading_rad;
  track.nees_mean = evaluation.nees_mean;
  return track;
}

double median(std::vector<double> values) {
  if (values.empty()) {
    return 0.0;
  }
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) {
    return *middle;
  }
  return 0.5 * (*middle + *std::max_element(values.begin(), middle));
}

using Clock = std::chrono::steady_clock;

double secondsBetween(Clock::time_point start, Clock::time_point end) {
  return std::chrono::duration<double>(end - start).count();
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Figure510 runFigure510(const Figure510Options& options) {
  if (options.draws < 1 || options.cloud_kept < 0 || !(options.pixel_variance_px2 > 0.0)) {
    throw std::invalid_argument("Fig. 5.10: draws >= 1, cloud_kept >= 0 and V > 0 needed");
  }
  StereoCamera camera;
  camera.pixel_variance_left_px2 = options.pixel_variance_px2;
  camera.pixel_variance_right_px2 = options.pixel_variance_px2;
  // The cloud's far tail (a disparity shrunk by the noise) is part of what the figure shows.
  camera.max_range_m = std::numeric_limits<double>::infinity();
  camera.min_disparity_px = 1e-9;
  validate(camera);

  Figure510 figure;
  figure.pixel_variance_px2 = options.pixel_variance_px2;
  figure.expected_coverage = 1.0 - std::exp(-2.0);
  figure.seed = options.seed;
  RandomStream noise(options.seed, NoiseSource::kStereoPixels);
  for (const double range : options.ranges_m) {
    for (const double bearing : options.bearings_rad) {
      TriangulationCase c;
      c.range_m = range;
      c.bearing_rad = bearing;
      c.p_true_camera = range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
      const std::optional<StereoPixels> exact =
          projectMeasured(camera, {c.p_true_camera.x(), c.p_true_camera.y(), 0.0});
      if (!exact || !insideImages(camera.intrinsics, *exact)) {
        throw std::invalid_argument("Fig. 5.10: a landmark outside the images");
      }
      c.C_camera = triangulate(camera, *exact)->C_camera;
      const Eigen::LDLT<Eigen::Matrix2d> C_ldlt(c.C_camera);
      const Eigen::Vector2d along = c.p_true_camera.normalized();
      const Eigen::Vector2d across(-along.y(), along.x());
      // The corrected disparity's relative std: each raw column's V seen through its slope.
      const double ul = camera.left_correction.pinhole(exact->u_left);
      const double ur = camera.right_correction.pinhole(exact->u_right);
      const double sl = camera.left_correction.slope(ul);
      const double sr = camera.right_correction.slope(ur);
      const double s =
          std::sqrt(options.pixel_variance_px2 * (1.0 / (sl * sl) + 1.0 / (sr * sr))) / (ul - ur);
      c.predicted_bias_along_ray_m = range * (s * s + 3.0 * s * s * s * s);

      std::vector<double> along_offsets;
      along_offsets.reserve(static_cast<std::size_t>(options.draws));
      Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
      int inside = 0;
      for (int k = 0; k < options.draws; ++k) {
        StereoPixels noisy = *exact;
        noisy.u_left += noise.normal(options.pixel_variance_px2);
        noisy.u_right += noise.normal(options.pixel_variance_px2);
        const std::optional<TriangulatedPoint> point = triangulate(camera, noisy);
        if (!point) {
          ++c.not_triangulated;
          continue;
        }
        const Eigen::Vector2d e = point->p_camera - c.p_true_camera;
        if (e.dot(C_ldlt.solve(e)) <= 4.0) {
          ++inside;
        }
        offset_sum += e;
        along_offsets.push_back(e.dot(along));
        if (static_cast<int>(c.cloud_camera.size()) < options.cloud_kept) {
          c.cloud_camera.push_back(point->p_camera);
        }
      }
      c.draws = options.draws;
      c.coverage = static_cast<double>(inside) / options.draws;
      const int triangulated = options.draws - c.not_triangulated;
      if (triangulated > 0) {
        c.mean_offset_camera = offset_sum / triangulated;
        c.mean_offset_along_ray_m = c.mean_offset_camera.dot(along);
        c.mean_offset_across_ray_m = c.mean_offset_camera.dot(across);
        c.median_offset_along_ray_m = median(std::move(along_offsets));
      }
      figure.cases.push_back(std::move(c));
    }
  }
  return figure;
}

// ---------------------------------------------------------------------------------------------

Figure62 runFigure62(const Figure62Options& options) {
  const SimulatedRunFiles files = simulateStereoDemo(options.seed);
  EstimateOptions estimate = demoOptions(files, DemoSensors::kStereoAugmented);
  estimate.initial_pose = files.info.initial_pose * options.T_true_given;
  estimate.initial_covariance =
      Eigen::Vector3d::Constant(options.initial_std * options.initial_std).asDiagonal();
  const EstimateResult corrected = estimateDemo(files, estimate);
  estimate.fusion.stereo.initialise_from_landmarks = false;
  const EstimateResult uncorrected = estimateDemo(files, estimate);

  Figure62 figure;
  figure.options = options;
  figure.first_frame_t_s = files.stereo->frames.front().t_arrival_s;
  figure.corrected =
      sampleTrack("initialised from the landmarks", files, corrected, options.sample_interval_s);
  figure.uncorrected =
      sampleTrack("wrong pose kept", files, uncorrected, options.sample_interval_s);
  const auto largestAfter = [&](const EstimateResult& result) {
    double largest = 0.0;
    for (const EstimateRow& row : result.rows) {
      Pose2 truth;
      if (row.t_s >= figure.first_frame_t_s + 1.0 &&
          interpolatePose(files.run.groundtruth, row.t_s, truth)) {
        largest =
            std::max(largest, (row.T_world_platform.translation() - truth.translation()).norm());
      }
    }
    return largest;
  };
  figure.corrected_max_error_after_m = largestAfter(corrected);
  figure.uncorrected_max_error_after_m = largestAfter(uncorrected);
  figure.initialisation_readings =
      static_cast<int>(corrected.counters.of(AbsoluteSensor::kStereo).initialisation);
  return figure;
}

// ---------------------------------------------------------------------------------------------

StereoDemoFigures runStereoDemoFigures(std::uint64_t seed, double sample_interval_s) {
  const SimulatedRunFiles files = simulateStereoDemo(seed);
  StereoDemoFigures figures;
  figures.seed = seed;
  for (const DemoSensors sensors : kDemoSensors) {
    figures.tracks.push_back(sampleTrack(label(sensors), files,
                                         estimateDemo(files, demoOptions(files, sensors)),
                                         sample_interval_s));
  }
  for (const TrackSample& s : figures.tracks.front().samples) {
    TimedPose truth{s.t_s, {}};
    interpolatePose(files.run.groundtruth, s.t_s, truth.T_world_platform);
    figures.truth.push_back(truth);
  }
  for (const LandmarkDisk& disk : files.stereo->true_scene.disks) {
    figures.landmarks_true.push_back({disk.id, disk.p_world});
  }
  return figures;
}

// ---------------------------------------------------------------------------------------------

StereoDemoTable runStereoDemoTable(int seeds, const ParallelOptions& parallel) {
  if (seeds < 1) {
    throw std::invalid_argument("stereo demo table: at least one seed");
  }
  StereoDemoTable table;
  for (const DemoSensors sensors : kDemoSensors) {
    StereoDemoRow row;
    row.sensors = label(sensors);
    row.runs = seeds;
    table.rows.push_back(row);
  }
  // Each seed's four estimates scored, then summed in seed order: the same for any number of
  // jobs.
  struct SeedScores {
    std::vector<PlatformFrameError> end_errors;  ///< in kDemoSensors order
    std::vector<double> nees_means;
  };
  const std::vector<SeedScores> scores = parallelMap(
      seeds,
      [&](int k) {
        const SimulatedRunFiles files = simulateStereoDemo(static_cast<std::uint64_t>(k + 1));
        SeedScores seed;
        for (const DemoSensors sensors : kDemoSensors) {
          const EstimateResult result = estimateDemo(files, demoOptions(files, sensors));
          const TrajectoryEvaluation e = evaluateTrajectory(files.run.groundtruth, result.rows);
          seed.end_errors.push_back(e.end_error);
          seed.nees_means.push_back(e.nees_mean);
        }
        return seed;
      },
      parallel);
  std::vector<std::vector<double>> ratios(table.rows.size());
  for (const SeedScores& seed : scores) {
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      const PlatformFrameError& e = seed.end_errors[k];
      StereoDemoRow& row = table.rows[k];
      row.end_position_m.push_back(std::hypot(e.longitudinal_m, e.lateral_m));
      row.nees_mean.push_back(seed.nees_means[k]);
      row.mean_abs_e_long_m += std::abs(e.longitudinal_m) / seeds;
      row.mean_abs_e_lat_m += std::abs(e.lateral_m) / seeds;
      row.mean_abs_e_psi_rad += std::abs(e.heading_rad) / seeds;
      ratios[k].push_back(row.end_position_m.back() / table.rows.front().end_position_m.back());
    }
  }
  for (std::size_t k = 0; k < table.rows.size(); ++k) {
    StereoDemoRow& row = table.rows[k];
    for (std::size_t s = 0; s < row.end_position_m.size(); ++s) {
      row.mean_end_position_m += row.end_position_m[s] / seeds;
      row.mean_nees += row.nees_mean[s] / seeds;
      if (!(row.nees_mean[s] >= table.nees_low && row.nees_mean[s] <= table.nees_high)) {
        ++row.nees_out_of_band;
      }
    }
    row.median_end_position_m = median(row.end_position_m);
    row.median_ratio_to_odometry = median(ratios[k]);
  }
  return table;
}

// ---------------------------------------------------------------------------------------------

Table63 runTable63(const Table63Options& options) {
  if (options.rendered_pairs < 1 || options.extraction_repetitions < 1 || options.repetitions < 1 ||
      !(options.duration_s > 0.0)) {
    throw std::invalid_argument("Table 6.3: pairs, repetitions and duration must be positive");
  }
  const SimulatedRunFiles files = simulateStereoDemo(options.seed);
  const double end_s = options.duration_s;
  const auto within = [end_s](const auto& samples) {
    auto copy = samples;
    copy.erase(std::remove_if(copy.begin(), copy.end(),
                              [end_s](const auto& sample) { return !(sample.t_s < end_s); }),
               copy.end());
    return copy;
  };
  const std::vector<OdometrySample> odometry = within(files.run.odometry);
  const std::vector<GyroSample> gyro = within(files.gyro);
  std::vector<StereoReading> readings = within(files.stereo->readings);
  for (StereoReading& reading : readings) {
    reading.landmark_id = -1;  // as the extraction gives them: the estimator associates
  }
  std::vector<StereoFrameTruth> frames;
  for (const StereoFrameTruth& frame : files.stereo->frames) {
    if (frame.t_arrival_s < end_s) {
      frames.push_back(frame);
    }
  }
  const StereoCamera& camera = *files.info.stereo_camera;

  Table63 table;
  table.options = options;
  table.frames = static_cast<int>(frames.size());
  table.readings = static_cast<int>(readings.size());
  table.odometry_samples = static_cast<int>(odometry.size());
  table.gyro_samples = static_cast<int>(gyro.size());

  // Image processing: pairs rendered at frames spread over the run (rendering is the
  // simulator's, timed only for reference), extracted as `omniloc extract` does.
  const int pairs = std::min(options.rendered_pairs, table.frames);
  double render_s = 0.0;
  double extraction_s = 0.0;
  std::clock_t extraction_cpu = 0;
  for (int k = 0; k < pairs; ++k) {
    const std::size_t index =
        pairs == 1 ? 0 : static_cast<std::size_t>(k) * (frames.size() - 1) / (pairs - 1);
    const StereoFrameTruth& frame = frames[index];
    const SimulatorConfig& truth = files.config;
    const Clock::time_point render_start = Clock::now();
    const GreyImage left =
        renderStereoView(files.stereo->true_scene, truth.stereo.camera, frame.T_world_platform,
                         StereoSide::kLeft, truth.stereo.effects, truth.seed, frame.frame);
    const GreyImage right =
        renderStereoView(files.stereo->true_scene, truth.stereo.camera, frame.T_world_platform,
                         StereoSide::kRight, truth.stereo.effects, truth.seed, frame.frame);
    render_s += secondsBetween(render_start, Clock::now());
    double fastest = std::numeric_limits<double>::infinity();
    for (int rep = 0; rep < options.extraction_repetitions; ++rep) {
      const std::clock_t cpu_start = std::clock();
      const Clock::time_point start = Clock::now();
      const vision::StereoExtraction extraction =
          vision::extractStereoLandmarks(left, right, camera);
      fastest = std::min(fastest, secondsBetween(start, Clock::now()));
      extraction_cpu += std::clock() - cpu_start;
      if (rep == 0) {
        table.landmarks_extracted += static_cast<int>(extraction.landmarks.size());
      }
    }
    extraction_s += fastest;
  }
  table.render_s_per_pair = render_s / pairs;
  table.extraction_s_per_pair = extraction_s / pairs;
  table.extraction_process_cpu_s_per_pair = static_cast<double>(extraction_cpu) / CLOCKS_PER_SEC /
                                            (pairs * options.extraction_repetitions);
  table.image_processing_s = table.extraction_s_per_pair * table.frames;

  // Triangulation alone: every reading through (5.3)-(5.4) and into the platform frame.
  double sink = 0.0;  // the results are used, so the loop is not optimised away
  table.triangulation_s = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < options.repetitions; ++rep) {
    const Clock::time_point start = Clock::now();
    for (const StereoReading& reading : readings) {
      if (const std::optional<TriangulatedPoint> point = triangulate(camera, reading.pixels)) {
        const PlatformPoint p = toPlatform(camera, *point);
        sink += p.p_platform.x() + p.C_platform(0, 0);
      }
    }
    table.triangulation_s = std::min(table.triangulation_s, secondsBetween(start, Clock::now()));
  }

  // The estimator, fed in arrival order as estimateRun does (gyro, then odometry, then the
  // camera at equal times), the order worked out before the clock starts.
  struct Event {
    double t_s;
    int kind;  ///< 0 gyro, 1 odometry, 2 a stereo frame
    std::size_t first;
    std::size_t count;
  };
  std::vector<Event> events;
  for (std::size_t k = 0; k < gyro.size(); ++k) {
    events.push_back({gyro[k].t_s, 0, k, 1});
  }
  for (std::size_t k = 0; k < odometry.size(); ++k) {
    events.push_back({odometry[k].t_s, 1, k, 1});
  }
  for (std::size_t k = 0; k < readings.size();) {
    std::size_t end = k + 1;
    while (end < readings.size() && readings[end].frame == readings[k].frame) {
      ++end;
    }
    events.push_back({readings[k].t_s, 2, k, end - k});
    k = end;
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.kind < b.kind);
  });

  const EstimateOptions stereo_options = demoOptions(files, DemoSensors::kStereoAugmented);
  const IncrementSource source(OdometryModel(
      files.info.platform, defaultKinematics(files.info.platform), stereo_options.odometry));
  const PoseEstimate initial{0.0, stereo_options.initial_pose, stereo_options.initial_covariance};
  const auto feedSample = [&](Estimator& estimator, const Event& event) {
    if (event.kind == 0) {
      estimator.addGyro(gyro[event.first]);
    } else {
      estimator.addOdometry(odometry[event.first]);
    }
  };

  table.estimator_whole_s = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < options.repetitions; ++rep) {
    Estimator estimator(source, stereo_options.fusion, std::nullopt, initial);
    double samples_s = 0.0;
    double frames_s = 0.0;
    const Clock::time_point whole_start = Clock::now();
    for (std::size_t i = 0; i < events.size();) {
      // One clock per run of odometry and gyro samples between frames, not per sample: the
      // clock's own cost (~30 ns) would otherwise be a tenth of a sample's.
      const Clock::time_point start = Clock::now();
      if (events[i].kind == 2) {
        estimator.addStereoFrame(&readings[events[i].first], events[i].count);
        ++i;
        frames_s += secondsBetween(start, Clock::now());
      } else {
        for (; i < events.size() && events[i].kind != 2; ++i) {
          feedSample(estimator, events[i]);
        }
        samples_s += secondsBetween(start, Clock::now());
      }
    }
    const double whole_s = secondsBetween(whole_start, Clock::now());
    if (whole_s < table.estimator_whole_s) {
      table.estimator_whole_s = whole_s;
      table.odometry_gyro_s = samples_s;
      table.augmented_updates_s = frames_s - table.triangulation_s;
      Pose2 truth;
      interpolatePose(files.run.groundtruth, estimator.recentStep(0).t_s, truth);
      table.end_position_error_m = (estimator.pose().translation() - truth.translation()).norm();
    }
  }

  FusionSettings without_camera = stereo_options.fusion;
  without_camera.stereo.use = false;
  table.odometry_gyro_without_camera_s = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < options.repetitions; ++rep) {
    Estimator estimator(source, without_camera, std::nullopt, initial);
    const Clock::time_point start = Clock::now();
    for (const Event& event : events) {
      if (event.kind != 2) {
        feedSample(estimator, event);
      }
    }
    table.odometry_gyro_without_camera_s =
        std::min(table.odometry_gyro_without_camera_s, secondsBetween(start, Clock::now()));
    sink += estimator.pose().x();
  }
  table.whole_s = table.image_processing_s + table.estimator_whole_s;
  if (!std::isfinite(sink)) {
    throw std::logic_error("Table 6.3: a non-finite estimate");
  }
  return table;
}

}  // namespace omniloc
