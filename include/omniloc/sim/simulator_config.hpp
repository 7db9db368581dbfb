#pragma once
// Every true parameter of the simulated platform and its sensors.

#include <cstdint>
#include <string>
#include <vector>

#include "omniloc/geometry/pose2.hpp"
#include "omniloc/platform/platform.hpp"
#include "omniloc/sim/motion_plan.hpp"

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

/// Odometry errors. Systematic terms apply only with NoiseLevel::kDefault.
struct OdometryErrors {
  double variance_basis_m2_per_m = 1.4e-4;  ///< Vo of the random slip (3.4)
  /// True radius = nominal * (1 + radius_error[i]); one entry per module (or empty: none).
  /// The default puts the right-hand modules (WM1, WM4) 0.3 % above the left-hand ones: the
  /// heading drift of about 0.5 deg per metre that the thesis's AWC circles show (Table 2.1b).
  std::vector<double> radius_error{0.002, -0.0015, -0.001, 0.0015};
  /// True module angle = reported angle + steering_offset_error[i] [rad].
  std::vector<double> steering_offset_error_rad{0.003, -0.002, 0.0015, -0.004};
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

  /// Throws std::invalid_argument naming the field when a value is unusable.
  void validate() const;
};

std::string toString(WheelMode mode);
std::string toString(NoiseLevel level);
WheelMode parseWheelMode(const std::string& text);
NoiseLevel parseNoiseLevel(const std::string& text);

}  // namespace omniloc
