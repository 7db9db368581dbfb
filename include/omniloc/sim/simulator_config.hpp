#pragma once
// Every true parameter of the simulated platform and its sensors.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "omniloc/geometry/pose2.hpp"
#include "omniloc/platform/platform.hpp"
#include "omniloc/sim/motion_plan.hpp"
#include "omniloc/sim/stereo_scene.hpp"

namespace omniloc {

/// How the steering is set (thesis Section 2.1.3).
enum class WheelMode {
  kInadmissible,  ///< IWC: the steering servos follow the commands (finite bandwidth, dead band)
  kAdmissible,    ///< AWC: steering preset and held at the exact angles of the path
};

/// Which errors the simulator applies.
enum class NoiseLevel {
  kNone,     ///< no errors at all (no slip, no systematic error, no quantisation)
  kRandom,   ///< random wheel slip and encoder quantisation only
  kDefault,  ///< the reference platform as the thesis measured it: random + systematic
  /// kDefault plus what the filter's model leaves out (realisticTruth(): drift wander,
  /// correlated heavy-tailed slip, per-lab offsets, delay offset and jitter, coloured tracker
  /// noise, survey misplacement): a truth the filter does not share (docs/simulator.md).
  kRealistic,
};

/// A steering servo: first-order tracking with a rate limit and a dead band within which it
/// does not move (static friction of the 127.5:1 gear). The dead band makes configurations
/// reached "by the controller" inadmissible for as long as the command stays put.
struct SteeringServo {
  double bandwidth_radps = 4.0;
  double max_rate_radps = 3.0;
  double deadband_rad = 0.02;  ///< about 1.1 degrees
};

/// The wheel-floor model: the platform moves with the body twist that minimises the modules'
/// weighted squared slip, sum_i k_long (e_i . v_i - rho_i)^2 + k_lat (n_i . v_i)^2, where v_i
/// is the contact velocity (2.1), e_i and n_i the module's rolling and axle directions and rho_i
/// the speed the wheel rolls at. A tyre resists sliding sideways more than slipping along.
struct FloorModel {
  double longitudinal_stiffness = 1.0;
  double lateral_stiffness = 3.0;
};

/// Odometry errors. Systematic terms apply only with NoiseLevel::kDefault and kRealistic.
struct OdometryErrors {
  double variance_basis_m2_per_m = 1.4e-4;  ///< Vo of the random slip (3.4)
  /// rho: the slips of all wheels share this correlation, in [-1 / (N - 1), 1]: above 0 a
  /// common-mode part, below 0 slips that partly cancel between the wheels.
  double slip_correlation = 0.0;
  /// Heavy tails: each odometry interval is, with this probability, a slip burst whose slip
  /// std is slip_outlier_scale times the others'; the variance over all intervals stays
  /// Vo |ds| (a contaminated normal).
  double slip_outlier_probability = 0.0;
  double slip_outlier_scale = 5.0;
  /// Per-lab offsets (systematic terms): each seed adds N(0, std^2) to every module's radius
  /// error and steering offset, so the Monte Carlo is one over platforms too.
  double radius_error_std = 0.0;
  double steering_offset_std_rad = 0.0;
  /// True radius = nominal * (1 + radius_error[i]); one entry per module (or empty: none).
  /// The default puts the right-hand modules (WM1, WM4) 0.3 % above the left-hand ones: the
  /// heading drift of about 0.5 deg per metre that the thesis's AWC circles show (Table 2.1b).
  std::vector<double> radius_error{0.002, -0.0015, -0.001, 0.0015};
  /// True module angle = reported angle + steering_offset_error[i] [rad].
  std::vector<double> steering_offset_error_rad{0.003, -0.002, 0.0015, -0.004};
};

/// The true gyro (3.15-3.16). Drift and noise apply with NoiseLevel random and default; the
/// direction-dependent scale error (Table 3.3: Kg differs by about 0.5 % between ccw and cw)
/// only with default.
struct GyroTruth {
  double scale = 0.9835;                                                  ///< Kg
  double drift_radps = -160.9 * 3.14159265358979323846 / 180.0 / 3600.0;  ///< mean of 3.17
  double time_variance_rad2_per_s = 9.475e-7;                             ///< Vdot_g
  double rate_variance_rad2_per_rad = 5e-4;                               ///< Vbar_g
  double scale_asymmetry = 0.0025;  ///< Kg (1 + a) turning ccw, Kg (1 - a) cw (default noise)
  /// Bias instability: the drift wanders about drift_radps as a first-order Gauss-Markov
  /// process of this stationary std [rad/s] and correlation time (0: a constant drift).
  double drift_instability_radps = 0.0;
  double drift_correlation_time_s = 3600.0;
};

/// One metal-like source of the tracker's distortion: a Gaussian bump of displacement.
struct DistortionSource {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d amplitude_m = Eigen::Vector2d::Zero();  ///< zero: the source is off
  double width_m = 1.0;
};

/// Three sources just outside the 5 m x 5 m area (metal in two walls and a corner). A fixed
/// array: g++ 12 warns falsely (-Wmaybe-uninitialized) about a std::vector member here.
using DistortionSources = std::array<DistortionSource, 3>;
DistortionSources defaultDistortionSources();
/// Three sources drawn from a seed with the statistics of the default ones: each just outside
/// a random wall (0.4 to 0.8 m out, anywhere along it), 4 to 6.5 cm of displacement in a random
/// direction, 1.3 to 1.9 m wide. A Monte Carlo over seeds is then one over labs, which is what
/// a filter that models the table's residual as random needs to be checked against: with one
/// fixed field, every run ends on the same residual.
DistortionSources randomDistortionSources(std::uint64_t seed);

/// The tracker's smooth spatial distortion T(p) = p + d(p) (3.21): a scale and rotation about
/// the lab centre (the transmitter) plus bumps near the walls and floor metal. Several cm at
/// the edges of the 5 m x 5 m area, a few mm near its centre.
struct TrackerDistortion {
  Eigen::Vector2d centre_m{2.5, 2.5};
  double scale_error = 0.016;
  double rotation_rad = 0.010;
  /// true: the sources are drawn from the run's seed when the run is simulated
  /// (randomDistortionSources); false: `sources` as given.
  bool sources_from_seed = true;
  DistortionSources sources = defaultDistortionSources();
  double source_scale = 1.0;  ///< multiplies every source's amplitude
  Eigen::Vector2d apply(const Eigen::Vector2d& p_world) const;
};

/// The true magnetic tracker. Distortion applies with NoiseLevel default, noise with random
/// and default; the delay always (it is how the device works, not an error).
struct TrackerTruth {
  double rate_hz = 33.0;
  double delay_s = 0.18;           ///< tau: a fix arrives this long after it was measured
  double noise_std_m = 0.003;      ///< per axis (the thesis saw at most 4.02 mm)
  double noise_correlation = 0.3;  ///< rho between the x and y noise
  /// Coloured noise: first-order Gauss-Markov from fix to fix with this correlation time
  /// [s], the same stationary std (0: white).
  double noise_correlation_time_s = 0.0;
  /// Each fix arrives delay_s plus N(0, std^2) after it was measured (clipped to +-0.45 of
  /// the fix period, so fixes keep their order) [s].
  double delay_jitter_std_s = 0.0;
  TrackerDistortion distortion;
  std::vector<double> grid_xs{0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0};  ///< the lab's survey grid
  std::vector<double> grid_ys{0.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0};
  double survey_duration_s = 30.0;  ///< per grid point, at rate_hz
  /// Per axis: how far the survey's probe stands from each nominal point (grid and check) [m].
  /// The survey records the nominal point; the readings are of where the probe stood. 0: placed
  /// exactly. Drawn only when the noise level is not none.
  double survey_placement_std_m = 0.0;
};

struct SimulatorConfig {
  Platform platform = thesisPlatform();
  Pose2 T_world_platform_start;
  WheelMode wheels = WheelMode::kInadmissible;
  NoiseLevel noise = NoiseLevel::kDefault;
  std::uint64_t seed = 1;
  double odometry_rate_hz = 125.0;
  int substeps = 8;  ///< physics steps per odometry sample
  SteeringServo steering;
  FloorModel floor;
  OdometryErrors odometry;
  GyroTruth gyro;
  TrackerTruth tracker;
  bool simulate_odometry = true;  ///< false: a gyro-only standstill (fast, for long logs)
  bool simulate_gyro = false;
  bool simulate_tracker = false;
  /// The stereo camera and the landmarks it sees (thesis Chapter 5); images are rendered only
  /// with simulate_images.
  StereoTruth stereo = defaultStereoTruth();
  StereoScene stereo_scene = thesisStereoScene();
  bool simulate_stereo = false;
  bool simulate_images = false;

  /// Throws std::invalid_argument naming the field when a value is unusable.
  void validate() const;
};

/// `config` with the terms of NoiseLevel::kRealistic at their documented sizes
/// (docs/simulator.md, "A truth the filter does not share"), noise set to kRealistic.
SimulatorConfig realisticTruth(SimulatorConfig config);

/// Whether the systematic errors (radius, steering offsets, gyro scale asymmetry, tracker
/// distortion) are in force.
bool systematicErrors(NoiseLevel level);

std::string toString(WheelMode mode);
std::string toString(NoiseLevel level);
WheelMode parseWheelMode(const std::string& text);
NoiseLevel parseNoiseLevel(const std::string& text);

}  // namespace omniloc
