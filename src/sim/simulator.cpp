#include "omniloc/sim/simulator.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "omniloc/geometry/increment2.hpp"
#include "omniloc/kinematics/wheel_displacement.hpp"
#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

Twist2 floorTwist(const Platform& platform, const FloorModel& floor, const double* angles_rad,
                  const double* rolling_speed_mps) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = 0; i < platform.moduleCount(); ++i) {
    const Eigen::Vector2d& p = platform.modules[i].p_contact_in_platform;
    Eigen::Matrix<double, 2, 3> M_i;
    M_i << 1.0, 0.0, -p.y(), 0.0, 1.0, p.x();
    const Eigen::Vector2d e(std::cos(angles_rad[i]), std::sin(angles_rad[i]));
    const Eigen::Vector2d n(-e.y(), e.x());
    const Eigen::Matrix2d W = floor.longitudinal_stiffness * e * e.transpose() +
                              floor.lateral_stiffness * n * n.transpose();
    A.noalias() += M_i.transpose() * W * M_i;
    b.noalias() += M_i.transpose() * (floor.longitudinal_stiffness * rolling_speed_mps[i]) * e;
  }
  const Eigen::Vector3d twist = A.ldlt().solve(b);
  return {twist.x(), twist.y(), twist.z()};
}

namespace {

struct ModuleState {
  double joint_angle_rad = 0.0;     ///< steering joint (what the steer encoder sees)
  double wheel_rotation_rad = 0.0;  ///< true wheel rotation
  double slip_rad = 0.0;            ///< accumulated encoder-vs-floor difference
};

double quantise(double value, double quantum) {
  return std::floor(value / quantum) * quantum;
}

/// The error terms in force for a noise level.
struct ActiveErrors {
  double variance_basis = 0.0;
  bool quantise = false;
  std::array<double, kMaxModules> radius_scale{};
  std::array<double, kMaxModules> angle_error{};
};

ActiveErrors activeErrors(const SimulatorConfig& config) {
  ActiveErrors active;
  active.radius_scale.fill(1.0);
  if (config.noise == NoiseLevel::kNone) {
    return active;
  }
  active.variance_basis = config.odometry.variance_basis_m2_per_m;
  active.quantise = true;
  if (systematicErrors(config.noise)) {
    for (std::size_t i = 0; i < config.odometry.radius_error.size(); ++i) {
      active.radius_scale[i] = 1.0 + config.odometry.radius_error[i];
    }
    for (std::size_t i = 0; i < config.odometry.steering_offset_error_rad.size(); ++i) {
      active.angle_error[i] = config.odometry.steering_offset_error_rad[i];
    }
    // This lab's platform: offsets of its own on top of the listed ones.
    RandomStream offsets(config.seed, NoiseSource::kPlatformOffsets);
    const double radius_variance =
        config.odometry.radius_error_std * config.odometry.radius_error_std;
    const double angle_variance =
        config.odometry.steering_offset_std_rad * config.odometry.steering_offset_std_rad;
    for (int i = 0; i < config.platform.moduleCount(); ++i) {
      active.radius_scale[i] += offsets.normal(radius_variance);
      active.angle_error[i] += offsets.normal(angle_variance);
    }
  }
  return active;
}

class PlatformSimulation {
 public:
  PlatformSimulation(const SimulatorConfig& config, const MotionPlan& plan)
      : config_(config),
        plan_(plan),
        errors_(activeErrors(config)),
        slip_(config.seed, NoiseSource::kWheelSlip),
        slip_common_(config.seed, NoiseSource::kWheelSlipCommon),
        bursts_(config.seed, NoiseSource::kSlipBursts),
        pose_(config.T_world_platform_start),
        dt_(1.0 / (config.odometry_rate_hz * config.substeps)) {
    if (config.wheels == WheelMode::kAdmissible) {
      presetSteering();
    }
  }

  SimulatedRun run() {
    SimulatedRun out;
    const double rate = config_.odometry_rate_hz;
    // Half a second of standstill after the plan, so the run ends at rest.
    const int samples = static_cast<int>(std::ceil((plan_.duration() + 0.5) * rate)) + 1;
    out.odometry.reserve(samples);
    out.groundtruth.reserve(samples);
    for (int k = 0; k < samples; ++k) {
      const double t = k / rate;
      if (k > 0) {
        chooseSlipScale();
        for (int s = 0; s < config_.substeps; ++s) {
          step(t - 1.0 / rate + (s + 0.5) * dt_);
        }
      }
      out.odometry.push_back(readEncoders(t));
      out.groundtruth.push_back({t, pose_});
    }
    return out;
  }

 private:
  const WheelModule& module(int i) const { return config_.platform.modules[i]; }
  int moduleCount() const { return config_.platform.moduleCount(); }

  double believedAngle(int i) const { return moduleAngle(module(i), states_[i].joint_angle_rad); }

  void presetSteering() {
    // AWC: set every module to the angles of the first motion before the platform moves.
    for (double t = 0.0; t < plan_.duration(); t += dt_) {
      const Twist2 twist = plan_.twistAt(t + 1e-6);
      if (std::abs(twist.vx_mps) + std::abs(twist.vy_mps) + std::abs(twist.omega_radps) > 0.0) {
        for (int i = 0; i < moduleCount(); ++i) {
          const ModuleCommand cmd = moduleCommand(module(i), twist, believedAngle(i));
          states_[i].joint_angle_rad = cmd.angle_rad - module(i).steering_offset_rad;
        }
        return;
      }
    }
  }

  void moveSteering(int i, double commanded_angle_rad) {
    if (!module(i).steerable) {
      return;
    }
    double& joint = states_[i].joint_angle_rad;
    const double target = commanded_angle_rad - module(i).steering_offset_rad;
    if (config_.wheels == WheelMode::kAdmissible) {
      joint = target;
      return;
    }
    const SteeringServo& servo = config_.steering;
    const double error = target - joint;
    if (std::abs(error) <= servo.deadband_rad) {
      return;  // static friction holds the module
    }
    const double rate =
        std::clamp(servo.bandwidth_radps * error, -servo.max_rate_radps, servo.max_rate_radps);
    joint += rate * dt_;
  }

  /// The slip std's factor for the next odometry interval: a burst with probability p, with
  /// the factors set so that the variance over all intervals is the model's (a contaminated
  /// normal: heavy tails, the same Vo).
  void chooseSlipScale() {
    const double p = config_.odometry.slip_outlier_probability;
    if (p <= 0.0) {
      return;  // slip_scale_ stays 1, and the stream is not drawn from
    }
    const double k = config_.odometry.slip_outlier_scale;
    const double base = 1.0 / std::sqrt(1.0 - p + p * k * k);
    slip_scale_ = bursts_.uniform(0.0, 1.0) < p ? k * base : base;
  }

  void step(double t_mid) {
    const Twist2 command = plan_.twistAt(t_mid);
    std::array<double, kMaxModules> true_angle{};
    std::array<double, kMaxModules> rolling_speed{};
    const double rho = config_.odometry.slip_correlation;
    const double common = rho > 0.0 ? slip_common_.normal(1.0) : 0.0;  // shared by all wheels
    for (int i = 0; i < moduleCount(); ++i) {
      const ModuleCommand cmd = moduleCommand(module(i), command, believedAngle(i));
      moveSteering(i, cmd.angle_rad);
      const double r = module(i).wheel_radius_m;
      const double wheel_rate = cmd.speed_mps / r;  // fast drive servo
      states_[i].wheel_rotation_rad += wheel_rate * dt_;
      rolling_speed[i] = wheel_rate * r * errors_.radius_scale[i];
      true_angle[i] = believedAngle(i) + errors_.angle_error[i];
      // Random slip: the encoder's distance differs from the floor's by N(0, Vo |ds|).
      const double ds = std::abs(rolling_speed[i]) * dt_;
      // (Drawn only when the variance is positive, as before the common part existed, so
      // seeds keep their runs.)
      const double variance = errors_.variance_basis * ds;
      if (variance > 0.0 && rho >= 0.0) {
        const double own = std::sqrt(1.0 - rho) * slip_.normal(1.0);
        states_[i].slip_rad +=
            slip_scale_ * std::sqrt(variance) * (own + std::sqrt(rho) * common) / r;
      } else if (variance > 0.0) {
        slip_std_[i] = slip_scale_ * std::sqrt(variance) / r;
        slip_draw_[i] = slip_.normal(1.0);
      } else {
        slip_std_[i] = 0.0;
      }
    }
    if (rho < 0.0) {
      addAnticorrelatedSlip(rho);
    }
    const Twist2 truth =
        floorTwist(config_.platform, config_.floor, true_angle.data(), rolling_speed.data());
    pose_ = pose_ * exp({truth.vx_mps * dt_, truth.vy_mps * dt_, truth.omega_radps * dt_});
  }

  /// Slips that partly cancel between the wheels (rho < 0): y = (x - k mean(x)) / sqrt(1 - m)
  /// over the n rolling wheels has unit variance and correlation -m / (1 - m) = rho when
  /// 2k - k^2 = n m, m = -rho / (1 - rho) (possible for rho >= -1 / (n - 1)).
  void addAnticorrelatedSlip(double rho) {
    int n = 0;
    double sum = 0.0;
    for (int i = 0; i < moduleCount(); ++i) {
      if (slip_std_[i] > 0.0) {
        ++n;
        sum += slip_draw_[i];
      }
    }
    const double m = -rho / (1.0 - rho);
    const double k = n > 1 ? 1.0 - std::sqrt(std::max(0.0, 1.0 - n * m)) : 0.0;
    const double norm = n > 1 ? 1.0 / std::sqrt(1.0 - (2.0 * k - k * k) / n) : 1.0;
    for (int i = 0; i < moduleCount(); ++i) {
      if (slip_std_[i] > 0.0) {
        states_[i].slip_rad += slip_std_[i] * norm * (slip_draw_[i] - k * sum / n);
      }
    }
  }

  OdometrySample readEncoders(double t) const {
    OdometrySample sample;
    sample.t_s = t;
    sample.module_count = moduleCount();
    for (int i = 0; i < moduleCount(); ++i) {
      double drive = states_[i].wheel_rotation_rad + states_[i].slip_rad;
      double steer = module(i).steerable ? states_[i].joint_angle_rad : 0.0;
      if (errors_.quantise) {
        drive = quantise(drive, module(i).driveQuantumRad());
        steer = quantise(steer, module(i).steerQuantumRad());
      }
      sample.drive_rad[i] = drive;
      sample.steer_rad[i] = steer;
    }
    return sample;
  }

  const SimulatorConfig& config_;
  const MotionPlan& plan_;
  ActiveErrors errors_;
  RandomStream slip_;
  RandomStream slip_common_;
  RandomStream bursts_;
  double slip_scale_ = 1.0;
  std::array<double, kMaxModules> slip_std_{};   ///< this step's slip std per wheel [rad]
  std::array<double, kMaxModules> slip_draw_{};  ///< and its unit draw (rho < 0)
  Pose2 pose_;
  double dt_;
  std::array<ModuleState, kMaxModules> states_{};
};

}  // namespace

SimulatedRun simulate(const SimulatorConfig& config, const MotionPlan& plan) {
  config.validate();
  return PlatformSimulation(config, plan).run();
}

}  // namespace omniloc
