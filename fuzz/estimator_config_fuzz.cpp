// libFuzzer target: the estimator's YAML config (estimate --config; loadYamlFile and
// estimatorConfigFromYaml, docs/configuration.md). Errors are an InputError (malformed YAML) or
// a ConfigError naming the key; a config read is one the estimator can use as it stands.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/yaml_config.hpp"

using namespace omniloc;

namespace {

void checkTable(const io::TrackerCalibrationFile& table) {
  fuzz::expectOnly<>([&] { table.grid.validate(); });
  for (const Eigen::Matrix2d& c : table.grid.covariance) {
    fuzz::requirePsd(c, "estimatorConfigFromYaml: tracker.calibration covariance");
  }
}

/// The sections were checked when the config was read: applying them to the defaults (what a
/// run without figures of its own has) must not fail later, mid-run.
void checkSectionsApply(const io::EstimatorConfig& config) {
  fuzz::expectOnly<>([&] {
    TwistParameters twist;
    io::applyTwistSection(config, twist);
    RangeBearingSensor sensor;
    io::applyLandmarkSensorSection(config, sensor);
    StereoCamera camera;
    io::applyStereoSection(config, camera);
  });
}

void checkConfig(const io::EstimatorConfig& config) {
  fuzz::requirePsd(config.initial_covariance, "estimatorConfigFromYaml: initial_covariance");
  if (config.initial_pose) {
    fuzz::requireFinite(config.initial_pose->x(), "estimatorConfigFromYaml: initial x");
    fuzz::requireFinite(config.initial_pose->y(), "estimatorConfigFromYaml: initial y");
    fuzz::requireFinite(config.initial_pose->heading(), "estimatorConfigFromYaml: initial psi");
  }
  if (config.platform) {
    fuzz::expectOnly<>([&] { config.platform->validate(); });
  }
  if (config.tracker_calibration) {
    checkTable(*config.tracker_calibration);
  }
  checkSectionsApply(config);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("estimator.yaml", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError, io::ConfigError>([&] {
    const YAML::Node tree = io::loadYamlFile(path);
    checkConfig(io::estimatorConfigFromYaml(tree, path));
    // As `estimate --config FILE` reads it: merged into an empty map (the files in order).
    YAML::Node merged(YAML::NodeType::Map);
    io::mergeYaml(merged, tree);
    checkConfig(io::estimatorConfigFromYaml(merged, path));
  });
  return 0;
}
