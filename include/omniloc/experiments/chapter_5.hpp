#pragma once
// The thesis's stereo experiments in simulation (docs/stereo-experiments.md): Fig. 5.10 (the
// triangulation's uncertainty against a Monte Carlo cloud), Fig. 6.2 (a wrong initial pose),
// Figs. 6.3-6.5 and the end-pose table of the stereo demo, and Table 6.3 (CPU time per stage).
// Each returns plain data; `omniloc report` prints, plots and writes them.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "omniloc/experiments/parallel.hpp"
#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/geometry/angle.hpp"
#include "omniloc/geometry/pose2.hpp"
#include "omniloc/geometry/timed_pose.hpp"
#include "omniloc/sensors/landmark_observation.hpp"

namespace omniloc {

/// The stereo demo (`simulate --scenario stereo-demo --sensors odometry,gyro,stereo`) of a
/// seed, with the simulator's defaults, or the map surveyed to survey_std_m.
SimulatedRunFiles simulateStereoDemo(std::uint64_t seed,
                                     std::optional<double> survey_std_m = std::nullopt);
/// Its odometry, gyro and stereo readings, for estimateRun.
RunSamples stereoDemoSamples(const SimulatedRunFiles& files);

// ---------------------------------------------------------------------------------------------
// Fig. 5.10: triangulation uncertainty ellipses against a Monte Carlo cloud.

struct Figure510Options {
  std::vector<double> ranges_m{1.0, 2.0, 3.0, 4.0, 5.0};  ///< from the optical centres' midpoint
  /// Bearings of the landmarks, CCW from the optical axis (positive: to the left) [rad].
  std::vector<double> bearings_rad{-degToRad(30.0), 0.0, degToRad(30.0)};
  double pixel_variance_px2 = 1.0;  ///< V_l = V_r of (5.4), and the noise drawn on each column
  int draws = 4000;                 ///< per landmark
  int cloud_kept = 300;             ///< draws per landmark kept for plotting
  std::uint64_t seed = 510;
};

/// One landmark of Fig. 5.10, in the camera frame (x along the optical axis, y left) [m].
struct TriangulationCase {
  double range_m = 0.0;
  double bearing_rad = 0.0;
  Eigen::Vector2d p_true_camera = Eigen::Vector2d::Zero();
  /// (5.4) at the noiseless readings of the true point [m^2]: the ellipse is drawn around the
  /// truth, as the filter would draw it if the reading were exact.
  Eigen::Matrix2d C_camera = Eigen::Matrix2d::Zero();
  int draws = 0;
  /// Draws whose noisy disparity was not positive (no point): counted outside the ellipse.
  int not_triangulated = 0;
  /// Fraction of the draws with (p - p_true)^T C^-1 (p - p_true) <= 4: inside the 2-sigma
  /// ellipse (1 - e^-2 = 0.8647 if (5.4) were the error's distribution).
  double coverage = 0.0;
  /// Mean of (triangulated - true) over the triangulated draws [m], and the same split along
  /// the ray from the camera (positive: farther) and across it (positive: to the left).
  Eigen::Vector2d mean_offset_camera = Eigen::Vector2d::Zero();
  double mean_offset_along_ray_m = 0.0;
  double mean_offset_across_ray_m = 0.0;
  /// Median of the offset along the ray [m]: the depth's median is unbiased where its mean is not.
  double median_offset_along_ray_m = 0.0;
  /// The bias along the ray a normal disparity error predicts, r (s^2 + 3 s^4) with s the
  /// disparity's relative std (the point scales with 1/d; E[d0/d] = 1 + s^2 + 3 s^4 + ...) [m].
  double predicted_bias_along_ray_m = 0.0;
  std::vector<Eigen::Vector2d> cloud_camera;  ///< the first cloud_kept triangulated draws [m]
};

struct Figure510 {
  double pixel_variance_px2 = 0.0;
  double expected_coverage = 0.0;  ///< 1 - e^-2
  std::uint64_t seed = 0;
  std::vector<TriangulationCase> cases;  ///< ranges outer, bearings inner
};

/// The thesis's head (StereoCamera defaults: its example pixel correction on both cameras) with
/// V px^2 of white noise on each raw column reading; the camera's range and disparity limits
/// are lifted so that the cloud is not cut off at its far tail.
Figure510 runFigure510(const Figure510Options& options = {});

// ---------------------------------------------------------------------------------------------
// Sampled trajectories and errors, shared by Figs. 6.2-6.5.

/// One estimate on the figures' time grid. Errors are true minus estimate, world frame
/// (x, y [m], heading [rad, wrapped]); sigma the square roots of the covariance's diagonal.
struct TrackSample {
  double t_s = 0.0;
  Pose2 T_world_platform;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  double positionError() const { return error.head<2>().norm(); }
};

struct Track {
  std::string label;  ///< "odometry", "odometry+gyro", "stereo augmented", "stereo map"
  std::vector<TrackSample> samples;
  double end_position_error_m = 0.0;  ///< at the run's last estimate
  double end_heading_error_rad = 0.0;
  /// Over the estimate rows (evaluateTrajectory's: numerically singular covariances left out).
  double nees_mean = 0.0;
};

// ---------------------------------------------------------------------------------------------
// Fig. 6.2: effect of a wrong filter initialisation.

struct Figure62Options {
  std::uint64_t seed = 1;
  /// The given start, relative to the true one: 0.5 m (0.3 ahead, 0.4 right) and 10 deg off.
  Pose2 T_true_given{0.3, -0.4, degToRad(10.0)};
  /// Stated with the confidence of a pose one believed to the centimetre.
  double initial_std = 0.01;  ///< per axis [m] and for the heading [rad]
  double sample_interval_s = 0.1;
};

struct Figure62 {
  Figure62Options options;
  double first_frame_t_s = 0.0;  ///< the first stereo frame's arrival
  Track corrected;               ///< StereoSettings::initialise_from_landmarks (the default)
  Track uncorrected;             ///< the wrong pose kept
  /// The largest position error from one second after the first frame to the end [m].
  double corrected_max_error_after_m = 0.0;
  double uncorrected_max_error_after_m = 0.0;
  int initialisation_readings = 0;  ///< readings the corrected run's initial pose came from
};

/// The stereo demo with the augmented filter (the default), odometry + gyro + stereo.
Figure62 runFigure62(const Figure62Options& options = {});

// ---------------------------------------------------------------------------------------------
// Figs. 6.3-6.5: the stereo demo, odometry alone against stereo.

struct StereoDemoFigures {
  std::uint64_t seed = 0;
  std::vector<TimedPose> truth;  ///< on the same time grid as the tracks
  /// odometry alone, odometry+gyro, odometry+gyro+stereo with the augmented filter, and with
  /// the map filter, in that order.
  std::vector<Track> tracks;
  std::vector<Landmark> landmarks_true;  ///< where the disks are
};

StereoDemoFigures runStereoDemoFigures(std::uint64_t seed = 1, double sample_interval_s = 0.1);

// ---------------------------------------------------------------------------------------------
// The stereo demo's end-pose errors over seeds.

struct StereoDemoRow {
  std::string sensors;  ///< as Track::label
  int runs = 0;
  std::vector<double> end_position_m;  ///< per seed (1, 2, ...)
  /// Per seed: the mean NEES over time (evaluateTrajectory's, as `omniloc evaluate` prints it:
  /// rows whose covariance has an eigenvalue below 1e-12 of its trace left out).
  std::vector<double> nees_mean;
  double mean_end_position_m = 0.0;
  double median_end_position_m = 0.0;
  double mean_abs_e_long_m = 0.0;  ///< platform frame, as the thesis reports errors
  double mean_abs_e_lat_m = 0.0;
  double mean_abs_e_psi_rad = 0.0;
  double mean_nees = 0.0;  ///< over the seeds' mean NEES over time
  /// Median over the seeds of this row's end position error over odometry alone's.
  double median_ratio_to_odometry = 1.0;
  int nees_out_of_band = 0;  ///< seeds whose mean NEES is outside [nees_low, nees_high]
};

struct StereoDemoTable {
  double nees_low = 1.0;  ///< the project's band for the mean NEES over time (docs/fusion.md)
  double nees_high = 6.0;
  std::vector<StereoDemoRow> rows;  ///< in Track order
};

/// Seeds 1..seeds of the stereo demo, each run estimated four ways, on parallel.jobs threads
/// (the results the same for any number).
StereoDemoTable runStereoDemoTable(int seeds, const ParallelOptions& parallel = {});

// ---------------------------------------------------------------------------------------------
// Table 6.3: CPU time of the localisation algorithm for a 60 s experiment.

struct Table63Options {
  std::uint64_t seed = 1;
  double duration_s = 60.0;        ///< the stereo demo's first duration_s (20 s of it at rest)
  int rendered_pairs = 10;         ///< image processing is timed on these and scaled to every frame
  int extraction_repetitions = 3;  ///< per rendered pair; the fastest counts
  int repetitions = 5;             ///< of the estimator's replay; the fastest whole replay counts
};

/// Wall time of the one thread that runs the experiment (std::chrono::steady_clock) [s].
struct Table63 {
  Table63Options options;
  int frames = 0;    ///< stereo frames arriving within the duration
  int readings = 0;  ///< their landmark readings (ids removed: the estimator associates)
  int odometry_samples = 0;
  int gyro_samples = 0;
  /// Not part of the localisation (the simulator's): per rendered pair, for reference.
  double render_s_per_pair = 0.0;
  double extraction_s_per_pair = 0.0;
  /// The process's CPU time (std::clock) per extracted pair: above the wall time when OpenCV
  /// spreads its work over more threads.
  double extraction_process_cpu_s_per_pair = 0.0;
  int landmarks_extracted = 0;  ///< over the rendered pairs (once each)
  // The stages. Their sum is compared with `whole` (measured with its own clock).
  double image_processing_s = 0.0;  ///< extraction_s_per_pair x frames
  double triangulation_s = 0.0;     ///< (5.3)-(5.4) and the mount, every reading, alone
  /// Odometry and gyro samples through the estimator: EKF1 and EKF2, and the augmented filter's
  /// O(1) predict, which runs with them.
  double odometry_gyro_s = 0.0;
  /// The stereo frames through the estimator (association, the augmented filter's flush,
  /// updates and landmark entry), less triangulation_s, which the estimator does in them.
  double augmented_updates_s = 0.0;
  double estimator_whole_s = 0.0;  ///< the whole replay, one clock around it
  /// The timed replay's end position error against the truth [m]: it did the real work.
  double end_position_error_m = 0.0;
  double whole_s = 0.0;  ///< image_processing_s + estimator_whole_s
  /// For reference: odometry and gyro through the estimator without the camera.
  double odometry_gyro_without_camera_s = 0.0;
  double stagesSum() const {
    return image_processing_s + triangulation_s + odometry_gyro_s + augmented_updates_s;
  }
};

Table63 runTable63(const Table63Options& options = {});

}  // namespace omniloc
