#include "omniloc/experiments/run_pipeline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/sample_reader.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/sim/camera_pattern.hpp"
#include "omniloc/sim/stereo_renderer.hpp"
#include "omniloc/vision/image_files.hpp"

namespace omniloc {

std::vector<std::string> parseSensorList(const std::string& text, const char* option) {
  std::vector<std::string> sensors;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item.empty()) {
      continue;
    }
    if (item != "odometry" && item != "gyro" && item != "tracker" && item != "twist" &&
        item != "landmarks" && item != "stereo" && item != "images") {
      throw std::invalid_argument(std::string(option) + ": sensor '" + item +
                                  "' is not supported (supported: odometry, gyro, tracker, "
                                  "twist, landmarks, stereo, images)");
    }
    if (std::find(sensors.begin(), sensors.end(), item) == sensors.end()) {
      sensors.push_back(item);
    }
  }
  return sensors;
}

namespace {

constexpr double kDriftStandstill_s = 20.0;
/// The camera's calibration session: the pattern held still for 100 frames (50 s at 2 Hz).
constexpr int kCameraPatternFrames = 100;

io::SurveyFile surveyFile(const TrackerSurvey& survey) {
  io::SurveyFile file;
  file.xs = survey.xs;
  file.ys = survey.ys;
  for (const SurveyPoint& p : survey.points) {
    (p.check ? file.check_points : file.grid_points).push_back({p.p_true, p.readings});
  }
  return file;
}

/// The lab's table: a survey of the same distortion field, with its own noise stream.
TrackerSurveyCalibration labCalibration(const io::SurveyFile& survey, double rate_hz) {
  TrackerSurveyCalibration table =
      calibrateTrackerSurvey(survey.xs, survey.ys, survey.grid_points, survey.check_points);
  table.noise_correlation_time_s =
      noiseCorrelationTime(table.noise_lag1_correlation, table.noise_pairs, 1.0 / rate_hz);
  return table;
}

}  // namespace

SimulatedRunFiles simulateScenario(const ScenarioSpec& spec, const SimulatorConfig& config) {
  SimulatorConfig placed = config;
  placed.validate();
  TrackerDistortion& field = placed.tracker.distortion;
  if (field.sources_from_seed) {  // the run's lab; run.yaml records the sources drawn
    field.sources = randomDistortionSources(placed.seed);
    field.sources_from_seed = false;
  }
  SimulatedRunFiles files;
  YAML::Node extra(YAML::NodeType::Map);
  if (spec.kind == "grid-survey") {
    placed.simulate_tracker = true;
    files.survey = surveyFile(simulateTrackerSurvey(placed));
    files.tracker_calibration = labCalibration(*files.survey, placed.tracker.rate_hz);
    files.info.platform = placed.platform;
    files.info.sensors = {"tracker"};
    extra["producer"] = "omniloc simulate";
    extra["scenario"]["kind"] = spec.kind;
    extra["noise"] = toString(placed.noise);
    extra["seed"] = placed.seed;
    extra["truth"] = io::simulatorConfigToYaml(placed);
    files.info.extra = extra;
    return files;
  }
  if (!placed.simulate_odometry) {
    if (spec.kind != "standstill" || !placed.simulate_gyro || placed.simulate_tracker) {
      throw std::invalid_argument(
          "--sensors without odometry: only 'gyro' with --scenario standstill (a drift log)");
    }
    files.gyro = simulateStandstillGyro(placed, spec.standstill_s);
    files.info.platform = placed.platform;
    files.info.sensors = {"gyro"};
    extra["producer"] = "omniloc simulate";
    extra["scenario"] = scenarioToYaml(spec);
    extra["noise"] = toString(placed.noise);
    extra["seed"] = placed.seed;
    extra["rates"]["gyro"] = placed.odometry_rate_hz;
    extra["truth"] = io::simulatorConfigToYaml(placed);
    files.info.extra = extra;
    return files;
  }
  ScenarioSpec timed = spec;
  if (placed.simulate_gyro && timed.kind != "standstill" && timed.standstill_s <= 0.0) {
    timed.standstill_s = kDriftStandstill_s;
  }
  placed.T_world_platform_start = scenarioStart(timed);
  const MotionPlan plan = scenarioPlan(timed);
  files.run = simulate(placed, plan);
  files.info.platform = placed.platform;
  files.info.initial_pose = placed.T_world_platform_start;
  files.info.sensors = {"odometry"};
  if (placed.simulate_gyro) {
    files.gyro = simulateGyro(placed, files.run.groundtruth);
    files.info.sensors.push_back("gyro");
  }
  if (placed.simulate_stereo) {
    files.stereo = simulateStereo(placed.stereo, placed.stereo_scene, files.run.groundtruth,
                                  placed.seed, placed.noise != NoiseLevel::kNone);
    files.info.sensors.push_back("stereo");
    const double pattern_noise =
        placed.noise == NoiseLevel::kNone ? 0.0 : placed.stereo.pixel_noise_std_px;
    files.camera_pattern = simulateCameraPattern(placed.stereo.camera, defaultCameraPattern(),
                                                 kCameraPatternFrames, pattern_noise, placed.seed);
    files.info.stereo_camera = runCamera(placed.stereo, *files.camera_pattern);
    if (placed.simulate_images) {
      files.info.sensors.push_back("images");
    }
  }
  if (placed.simulate_tracker) {
    files.tracker = simulateTracker(placed, files.run.groundtruth);
    files.survey = surveyFile(simulateTrackerSurvey(placed));
    files.tracker_calibration = labCalibration(*files.survey, placed.tracker.rate_hz);
    files.survey.reset();  // the run keeps only the table, as a lab would
    files.info.sensors.push_back("tracker");
  }
  extra["producer"] = "omniloc simulate";
  extra["scenario"] = scenarioToYaml(timed);
  extra["wheels"] = toString(placed.wheels);
  extra["noise"] = toString(placed.noise);
  extra["seed"] = placed.seed;
  extra["rates"]["odometry"] = placed.odometry_rate_hz;
  if (placed.simulate_gyro) {
    extra["rates"]["gyro"] = placed.odometry_rate_hz;
  }
  if (placed.simulate_tracker) {
    extra["rates"]["tracker"] = placed.tracker.rate_hz;
    extra["mounts"]["tracker"] = std::vector<double>{0.0, 0.0};
    extra["mounts"]["tracker"].SetStyle(YAML::EmitterStyle::Flow);
  }
  if (placed.simulate_stereo) {
    extra["rates"]["stereo"] = placed.stereo.frame_rate_hz;
  }
  extra["truth"] = io::simulatorConfigToYaml(placed);
  files.info.extra = extra;
  files.config = placed;
  return files;
}

namespace {

/// The calibration session's images: a few frames, since each rendered pair costs ~50 ms of
/// `simulate`; ten bring each marker's mean column to ~0.01 px (docs/stereo-camera.md).
constexpr int kCameraPatternImageFrames = 10;

/// images/pattern_left_NNNNNN.png and pattern_right_ (the session's frame), listed in
/// pattern_frames.csv: the head still in front of defaultCameraPattern(), as camera_pattern.csv
/// reads it. The run's ImageEffects; the seed is the run's, moved by an odd constant so that the
/// session's frame k draws other lighting and noise than the run's frame k.
void writeCameraPatternImages(const std::filesystem::path& dir, const SimulatorConfig& config) {
  const StereoScene scene = cameraPatternScene(defaultCameraPattern());
  const Pose2 T_world_platform = cameraPatternPlatformPose(config.stereo.camera);
  const std::uint64_t seed = config.seed ^ 0xd6e8feb86659fd93ULL;
  std::vector<io::StereoFrameFiles> frames;
  for (int k = 0; k < kCameraPatternImageFrames; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", k);
    io::StereoFrameFiles entry{k / config.stereo.frame_rate_hz, k,
                               std::string("images/pattern_left_") + name,
                               std::string("images/pattern_right_") + name};
    for (const StereoSide side : {StereoSide::kLeft, StereoSide::kRight}) {
      const GreyImage image = renderStereoView(scene, config.stereo.camera, T_world_platform, side,
                                               config.stereo.effects, seed, k);
      const std::string& file = side == StereoSide::kLeft ? entry.left_file : entry.right_file;
      vision::writeGreyImage((dir / file).string(), image);
    }
    frames.push_back(entry);
  }
  io::writeStereoFrames((dir / "pattern_frames.csv").string(), frames);
}

/// images/left_NNNNNN.png and right_ (the frame's index), and stereo_frames.csv; and the
/// calibration session's images (writeCameraPatternImages).
void writeStereoImages(const std::string& run_dir, const SimulatedRunFiles& files) {
  const std::filesystem::path dir(run_dir);
  std::filesystem::create_directories(dir / "images");
  const SimulatorConfig& config = files.config;
  std::vector<io::StereoFrameFiles> frames;
  for (const StereoFrameTruth& frame : files.stereo->frames) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06lld.png", static_cast<long long>(frame.frame));
    io::StereoFrameFiles entry{frame.t_arrival_s, frame.frame, std::string("images/left_") + name,
                               std::string("images/right_") + name};
    for (const StereoSide side : {StereoSide::kLeft, StereoSide::kRight}) {
      const GreyImage image =
          renderStereoView(files.stereo->true_scene, config.stereo.camera, frame.T_world_platform,
                           side, config.stereo.effects, config.seed, frame.frame);
      const std::string& file = side == StereoSide::kLeft ? entry.left_file : entry.right_file;
      vision::writeGreyImage((dir / file).string(), image);
    }
    frames.push_back(entry);
  }
  io::writeStereoFrames((dir / "stereo_frames.csv").string(), frames);
  writeCameraPatternImages(dir, config);
}

}  // namespace

StereoCamera runCamera(const StereoTruth& truth, const CameraPatternRecording& pattern) {
  StereoCamera camera;
  camera.intrinsics = truth.camera.intrinsics;
  camera.T_platform_camera = truth.camera.T_platform_camera;
  camera.height_m = truth.camera.height_m;
  camera.delay_s = truth.camera.delay_s;
  const CameraCalibration fit = calibrateCamera({pattern}, camera.intrinsics);
  camera.left_correction = fit.left.correction;
  camera.right_correction = fit.right.correction;
  // A noiseless pattern measures no noise; the floor keeps the triangulation's covariance
  // positive definite.
  constexpr double kMinPixelVariance = 1e-4;  // (0.01 px)^2
  camera.pixel_variance_left_px2 = std::max(fit.left.pixel_variance_px2, kMinPixelVariance);
  camera.pixel_variance_right_px2 = std::max(fit.right.pixel_variance_px2, kMinPixelVariance);
  return camera;
}

void writeRunDirectory(const std::string& run_dir, const SimulatedRunFiles& files) {
  std::filesystem::create_directories(run_dir);
  const std::filesystem::path dir(run_dir);
  if (!files.run.odometry.empty()) {
    io::writeOdometry((dir / "odometry.csv").string(), files.run.odometry);
    io::writeGroundtruth((dir / "groundtruth.csv").string(), files.run.groundtruth);
  }
  const auto has = [&](const char* sensor) {
    return std::find(files.info.sensors.begin(), files.info.sensors.end(), sensor) !=
           files.info.sensors.end();
  };
  if (has("gyro")) {
    io::writeGyro((dir / "gyro.csv").string(), files.gyro);
  }
  if (has("tracker") && !files.run.odometry.empty()) {
    io::writeTracker((dir / "tracker.csv").string(), files.tracker);
  }
  if (files.tracker_calibration) {
    io::writeTrackerCalibration((dir / "tracker_calibration.yaml").string(),
                                *files.tracker_calibration);
  }
  if (files.survey) {
    io::writeSurvey((dir / "survey.csv").string(), *files.survey);
  }
  if (files.stereo) {
    io::writeLandmarkMap((dir / "landmarks.csv").string(), files.stereo->surveyed_map);
    io::writeStereoReadings((dir / "stereo.csv").string(), files.stereo->readings);
    io::writeStereoReadings((dir / "stereo_truth.csv").string(), files.stereo->truth);
    if (files.camera_pattern) {
      io::writeCameraPattern((dir / io::kCameraPatternFile).string(), *files.camera_pattern);
    }
    if (has("images")) {
      writeStereoImages(run_dir, files);
    }
  }
  io::writeRunInfo(run_dir, files.info);
}

KinematicsMethod defaultKinematics(const Platform& platform) {
  return platform.rectangle() ? KinematicsMethod::kAveraging : KinematicsMethod::kLeastSquares;
}

namespace {

/// A replay's samples from a vector.
template <typename Sample>
class VectorSource {
 public:
  using Value = Sample;
  explicit VectorSource(const std::vector<Sample>& samples) : samples_(&samples) {}
  /// The sample `ahead` places after the next (0: the next); null past the end.
  const Sample* peek(std::size_t ahead) const {
    return next_ + ahead < samples_->size() ? &(*samples_)[next_ + ahead] : nullptr;
  }
  void pop() { ++next_; }
  std::size_t index() const { return next_; }

 private:
  const std::vector<Sample>* samples_;
  std::size_t next_ = 0;
};

/// A replay's samples from a file, read as they are needed (two ahead at most).
template <typename Sample>
class FileSource {
 public:
  using Value = Sample;
  explicit FileSource(std::optional<io::SampleReader<Sample>> reader)
      : reader_(std::move(reader)) {}
  const Sample* peek(std::size_t ahead) {
    while (buffered_ <= ahead && reader_ && reader_->next(ahead_[(first_ + buffered_) % 2])) {
      ++buffered_;
    }
    return ahead < buffered_ ? &ahead_[(first_ + ahead) % 2] : nullptr;
  }
  void pop() {
    first_ = (first_ + 1) % 2;
    --buffered_;
  }

 private:
  std::optional<io::SampleReader<Sample>> reader_;
  std::array<Sample, 2> ahead_{};
  std::size_t first_ = 0;
  std::size_t buffered_ = 0;
};

/// One stream of the replay: its samples and the merge key of the next one.
template <typename Source>
struct Stream {
  Source source;
  /// How far ahead of the stream a sample that the next one goes back before is a glitch: the
  /// estimator's max_lead (FusionSettings::max_lead_s), beyond which it holds a sample.
  double glitch_lead_s;
  double last_key = -std::numeric_limits<double>::infinity();

  bool done() { return source.peek(0) == nullptr; }
  /// The sample's time, unless it is not finite, goes back, or is a glitch (more than
  /// glitch_lead_s ahead of the stream, and the next sample back before it): then the sample is
  /// due now (at the stream's last key), so the estimator gets it in file order, right after the
  /// sample before it as a logger would have delivered it, and holds and rejects it, instead of
  /// it holding up or skipping the stream. A jump ahead that the stream keeps is a gap (a
  /// sensor that saw nothing for a while), and is fed at its time.
  double key() {
    const double t = source.peek(0)->t_s;
    const auto* following = source.peek(1);
    const bool glitch = std::isfinite(last_key) && t > last_key + glitch_lead_s &&
                        following != nullptr && !(following->t_s >= t);
    if (!std::isfinite(t) || t < last_key || glitch) {
      return std::isfinite(last_key) ? last_key : -std::numeric_limits<double>::infinity();
    }
    return t;
  }
  typename Source::Value take() {
    last_key = std::max(last_key, key());
    typename Source::Value sample = *source.peek(0);
    source.pop();
    return sample;
  }
};

template <typename Source>
Stream<Source> streamOf(Source source, double glitch_lead_s) {
  return Stream<Source>{std::move(source), glitch_lead_s};
}

/// Hands every step the estimator has done since the last call to `emit`, as the estimate stood
/// when the step was done (the first call also hands the initial pose).
template <typename Emit>
class RowEmitter {
 public:
  explicit RowEmitter(Emit emit) : emit_(std::move(emit)) {}
  void operator()(const Estimator& estimator) {
    if (!estimator.started()) {
      return;
    }
    const std::uint64_t steps = estimator.stepCount();
    if (!started_) {
      const PoseEstimate first = estimator.recentStep(steps);
      emit_(EstimateRow{first.t_s, first.T_world_platform, first.covariance});
      started_ = true;
    }
    if (steps < emitted_) {
      emitted_ = steps;  // the filter restarted (rebased) at its newest step, already written
    }
    for (std::uint64_t k = emitted_ + 1; k <= steps; ++k) {
      const PoseEstimate e = estimator.recentStep(steps - k);
      emit_(EstimateRow{e.t_s, e.T_world_platform, e.covariance});
    }
    emitted_ = steps;
  }

 private:
  Emit emit_;
  bool started_ = false;
  std::uint64_t emitted_ = 0;
};

Estimator makeEstimator(const Platform& platform, std::optional<TrackerCalibration> calibration,
                        const EstimateOptions& options, KinematicsMethod kinematics) {
  const IncrementSource source =
      options.twist ? IncrementSource(*options.twist)
                    : IncrementSource(OdometryModel(platform, kinematics, options.odometry));
  std::optional<PoseEstimate> initial;
  if (!options.initial_pose_from_landmarks) {
    initial = PoseEstimate{0.0, options.initial_pose, options.initial_covariance};
  }
  return Estimator(source, options.fusion, std::move(calibration), initial);
}

/// Replays the streams through `estimator` in arrival order, handing each row to `emit`.
template <typename Odometry, typename Twist, typename Gyro, typename Tracker, typename Emit>
void replay(Estimator& estimator, Stream<Odometry>& odometry, Stream<Twist>& twist,
            Stream<Gyro>& gyro, Stream<Tracker>& tracker,
            const std::vector<LandmarkObservation>& landmark_samples,
            const std::vector<StereoReading>& stereo_samples, Emit emit) {
  const double lead = estimator.settings().max_lead_s;
  auto landmarks = streamOf(VectorSource(landmark_samples), lead);
  auto stereo = streamOf(VectorSource(stereo_samples), lead);
  RowEmitter<Emit> rows(std::move(emit));
  const double never = std::numeric_limits<double>::infinity();
  const auto keyOf = [never](auto& stream) { return stream.done() ? never : stream.key(); };
  while (!gyro.done() || !odometry.done() || !twist.done() || !tracker.done() ||
         !landmarks.done() || !stereo.done()) {
    // At equal times: the increment source, then the gyro (the interval waits for it, so it is
    // covered either way), then the absolute sensors. The first stream with the smallest key
    // goes (the estimator holds a sample that leads every sensor until another confirms it, so
    // the order at equal times changes no estimate; this one is kept for reproducible files).
    const std::array<double, 6> keys{keyOf(odometry), keyOf(twist),     keyOf(gyro),
                                     keyOf(tracker),  keyOf(landmarks), keyOf(stereo)};
    std::size_t next = 0;
    for (std::size_t i = 1; i < keys.size(); ++i) {
      if (keys[i] < keys[next]) {
        next = i;
      }
    }
    switch (next) {
      case 0:
        estimator.addOdometry(odometry.take());
        break;
      case 1:
        estimator.addTwist(twist.take());
        break;
      case 2:
        estimator.addGyro(gyro.take());
        break;
      case 3:
        estimator.addTracker(tracker.take());
        break;
      case 4:
        estimator.addLandmark(landmarks.take());
        break;
      default: {
        // A frame's rows are consecutive: they go in together.
        const std::size_t first = stereo.source.index();
        const std::int64_t frame = stereo.take().frame;
        while (!stereo.done() && stereo.source.peek(0)->frame == frame) {
          stereo.take();
        }
        estimator.addStereoFrame(&stereo_samples[first], stereo.source.index() - first);
        break;
      }
    }
    rows(estimator);
  }
  estimator.finish();  // odometry that waited for a gyro reading that never came
  rows(estimator);
}

template <typename Sample>
std::optional<io::SampleReader<Sample>> openIfGiven(const std::string& path, int module_count,
                                                    const io::SampleReaderOptions& options) {
  if (path.empty()) {
    return std::nullopt;
  }
  return io::SampleReader<Sample>(path, module_count, options);
}

}  // namespace

EstimateResult estimateRun(const Platform& platform, const RunSamples& samples,
                           std::optional<TrackerCalibration> calibration,
                           const EstimateOptions& options) {
  EstimateResult result;
  result.kinematics = options.kinematics.value_or(defaultKinematics(platform));
  Estimator estimator = makeEstimator(platform, std::move(calibration), options, result.kinematics);
  const double lead = estimator.settings().max_lead_s;
  auto odometry = streamOf(VectorSource(samples.odometry), lead);
  auto twist = streamOf(VectorSource(samples.twist), lead);
  auto gyro = streamOf(VectorSource(samples.gyro), lead);
  auto tracker = streamOf(VectorSource(samples.tracker), lead);
  result.rows.reserve(samples.odometry.size() + samples.twist.size() + 1);
  replay(estimator, odometry, twist, gyro, tracker, samples.landmarks, samples.stereo,
         [&rows = result.rows](const EstimateRow& row) { rows.push_back(row); });
  result.counters = estimator.counters();
  return result;
}

StreamedEstimate estimateRunFiles(const Platform& platform, const RunFiles& files,
                                  const std::vector<LandmarkObservation>& landmarks,
                                  const std::vector<StereoReading>& stereo,
                                  std::optional<TrackerCalibration> calibration,
                                  const EstimateOptions& options, io::EstimateWriter& out) {
  StreamedEstimate result;
  result.kinematics = options.kinematics.value_or(defaultKinematics(platform));
  Estimator estimator = makeEstimator(platform, std::move(calibration), options, result.kinematics);
  const int modules = platform.moduleCount();
  const double lead = estimator.settings().max_lead_s;
  // The increments' rows must go forward in time, but for a row stamped more than max_lead ahead
  // of the rows on both sides of it: a time glitch, which the estimator holds and rejects.
  io::SampleReaderOptions increments = files.reading;
  increments.time_glitch_lead_s = lead;
  auto odometry =
      streamOf(FileSource(openIfGiven<OdometrySample>(files.odometry, modules, increments)), lead);
  auto twist =
      streamOf(FileSource(openIfGiven<TwistSample>(files.twist, modules, increments)), lead);
  auto gyro =
      streamOf(FileSource(openIfGiven<GyroSample>(files.gyro, modules, files.reading)), lead);
  auto tracker =
      streamOf(FileSource(openIfGiven<TrackerSample>(files.tracker, modules, files.reading)), lead);
  replay(estimator, odometry, twist, gyro, tracker, landmarks, stereo,
         [&out](const EstimateRow& row) { out.write(row); });
  result.rows = out.rows();
  result.counters = estimator.counters();
  return result;
}

EstimateResult estimateOdometry(const Platform& platform,
                                const std::vector<OdometrySample>& samples,
                                const EstimateOptions& options) {
  EstimateOptions odometry_only = options;
  odometry_only.fusion.use_gyro = false;
  odometry_only.fusion.use_tracker = false;
  RunSamples run;
  run.odometry = samples;
  return estimateRun(platform, run, std::nullopt, odometry_only);
}

}  // namespace omniloc
