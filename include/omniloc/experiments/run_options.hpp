#pragma once
// What `omniloc simulate` and `omniloc estimate` build from the user's choices: the scenario,
// the simulator's config, the estimate's settings and the tracker table. The CLI
// (apps/omniloc) and the Python bindings (python/src) both call these, so the same choices give
// the same run and the same estimate whichever of them takes them.

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniloc/experiments/run_pipeline.hpp"
#include "omniloc/experiments/scenario.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/tracker_calibration_file.hpp"
#include "omniloc/io/yaml_config.hpp"
#include "omniloc/sim/simulator_config.hpp"

namespace omniloc {

/// A value the user chose that is refused (an unknown wheel mode, a tracker rate <= 0), or
/// choices that do not go together; the message names the option as the user spelled it. The
/// CLI exits with its usage status on it; Python raises ValueError. What the inputs themselves
/// get wrong (a sensor the run lacks, a malformed config) is another exception.
class OptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// How the messages below name the user's options. The functions name an option by the CLI's
/// long name without its dashes ("tracker-rate"); the spelling writes it as the user gave it.
/// This class is the CLI's spelling; the Python bindings derive their keywords' spelling.
class OptionSpelling {
 public:
  virtual ~OptionSpelling() = default;
  /// `--tracker-rate`.
  virtual std::string name(const std::string& option) const;
  /// An option with its value: `--scenario standstill`.
  virtual std::string withValue(const std::string& option, const std::string& value) const;
  /// Why `sensor`, chosen, cannot be used: "the run has no 'stereo' (it has: odometry, gyro)".
  virtual std::string missingSensor(const std::string& sensor,
                                    const std::vector<std::string>& available) const;
};

/// `parse()`, with its std::invalid_argument an OptionError that names `option` (the library's
/// parsers know the value, not the option that gave it); a message that already starts with
/// the option's name is kept as it is.
template <typename Parse>
auto parseOption(const std::string& option, Parse&& parse) {
  try {
    return parse();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw OptionError(what.rfind(option, 0) == 0 ? what : option + ": " + what);
  }
}

/// The scenario as the user chose it (`simulate`'s options, `omniloc.simulate`'s keywords);
/// what is not given keeps ScenarioSpec's default.
struct ScenarioChoices {
  std::string scenario = "circle";  ///< ScenarioSpec::kind, or grid-survey, stereo-demo
  std::optional<double> length_m, radius_m, turns, speed_mps;
  std::optional<double> standstill_s;  ///< before the motion
  std::optional<double> duration_s;    ///< the whole run: scenario standstill only
  std::string direction = "ccw";       ///< ccw | cw
  std::optional<std::vector<Eigen::Vector2d>> waypoints;  ///< scenario waypoints only [m]
};

/// The ScenarioSpec of `choices`, its motion planned once so that what the planner refuses is
/// refused here (the grid survey is planned by the simulator itself). Throws OptionError.
ScenarioSpec scenarioSpec(const ScenarioChoices& choices, const OptionSpelling& spelling = {});

/// The simulator's configuration as the user chose it.
struct SimulatorChoices {
  /// The config's keys (`--config`'s file; the bindings' dicts and files merged). Only what
  /// the user gives is read, over the built-in defaults.
  YAML::Node config{YAML::NodeType::Map};
  std::string config_source;         ///< its name in messages; empty: no config given
  std::vector<std::string> sets;     ///< PATH=VALUE (`--set`), applied over `config` in order
  std::string sensors = "odometry";  ///< "odometry,gyro,tracker,stereo,images"
  std::string wheels = "iwc";
  std::string noise = "default";
  unsigned long long seed = 1;
};

/// The SimulatorConfig of `choices`. Throws OptionError for a sensor, wheel mode or noise level
/// refused, io::ConfigError (and io::InputError) for the config and the overrides.
SimulatorConfig simulatorConfig(const SimulatorChoices& choices,
                                const OptionSpelling& spelling = {});

/// What the user chose for an estimate (`estimate`'s options, the bindings' keywords), parsed;
/// what is not given is the config's or the run's.
struct EstimateChoices {
  std::optional<std::vector<std::string>> sensors;  ///< none: every sensor of the run
  std::optional<KinematicsMethod> kinematics;
  std::optional<Pose2> initial_pose;              ///< over the config's, over the run's
  std::optional<StereoLandmarkFilter> landmarks;  ///< the filter of the stereo landmarks
  std::optional<double> tracker_rate_hz;          ///< use at most this many fixes a second
  bool delay_compensation = true;
};

/// The sensors an estimate of `run` uses: the chosen ones, else every sensor of the run. Each
/// must be one the run has (std::invalid_argument: the run's fault), and the increments
/// (odometry, or twist for a twist run) must be among them (OptionError when chosen,
/// std::invalid_argument when run.yaml lists none).
std::vector<std::string> estimateSensors(const io::RunInfo& run, const EstimateChoices& choices,
                                         const OptionSpelling& spelling = {});

/// The estimate's settings: the estimator config over run.yaml's sections (its twist,
/// landmark sensor and stereo camera), the sensors used, and the user's choices over both. The
/// landmark maps are not filled (the caller reads them). Throws OptionError.
EstimateOptions estimateOptions(const io::RunInfo& run, const io::EstimatorConfig& config,
                                const std::vector<std::string>& sensors,
                                const EstimateChoices& choices,
                                const OptionSpelling& spelling = {});

/// The tracker table an estimate uses: the config's tracker.calibration, else the run's
/// (`run_table`, asked only then; nullopt: the run has none). Its residual systematic std: the
/// config's tracker.systematic_std, else the table's residual_std, else the thesis's 3 cm.
std::optional<TrackerCalibration> trackerCalibration(
    const io::EstimatorConfig& config,
    const std::function<std::optional<io::TrackerCalibrationFile>()>& run_table);

/// trackerCalibration of the run in `run_dir`: its table is tracker_calibration.yaml there.
std::optional<TrackerCalibration> loadTrackerCalibration(const std::string& run_dir,
                                                         const io::EstimatorConfig& config);

}  // namespace omniloc
