// libFuzzer target: run.yaml (readRunInfo, docs/run-format.md). Errors are an InputError
// (missing or malformed file, text YAML does not allow) or a ConfigError naming the key; what is
// read holds valid figures, and writes back (writeRunInfo) into a run.yaml that reads again as
// the same run and writes back the same file (finding 10: docs/reliability.md, "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/yaml_config.hpp"

using namespace omniloc;

namespace {

void checkInfo(const io::RunInfo& info) {
  fuzz::expectOnly<>([&] {
    if (info.odometry == "wheels") {
      info.platform.validate();
    }
    if (info.twist) {
      validate(*info.twist);
    }
    if (info.landmark_sensor) {
      validate(*info.landmark_sensor);
    }
    if (info.stereo_camera) {
      validate(*info.stereo_camera);
    }
  });
  fuzz::requireFinite(info.initial_pose.x(), "readRunInfo: initial x");
  fuzz::requireFinite(info.initial_pose.y(), "readRunInfo: initial y");
  fuzz::requireFinite(info.initial_pose.heading(), "readRunInfo: initial psi");
}

/// The run.yaml writeRunInfo writes for `info` into `dir`.
std::string written(const std::string& dir, const io::RunInfo& info) {
  std::filesystem::create_directories(dir);
  io::writeRunInfo(dir, info);
  std::ifstream in(dir + "/run.yaml", std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool samePose(const Pose2& a, const Pose2& b) {
  return a.x() == b.x() && a.y() == b.y() && a.heading() == b.heading();
}

std::string yamlText(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return out.c_str();
}

/// Whatever readRunInfo takes: writeRunInfo's file reads back (no error of any kind) as the same
/// run, and writes back the same file.
void checkRoundTrip(const io::RunInfo& info) {
  fuzz::expectOnly<>([&] {
    const std::string first = written(fuzz::scratchDir() + "/copy", info);
    const io::RunInfo again = io::readRunInfo(fuzz::scratchDir() + "/copy");
    const auto optionalText = [](const auto& value, auto to_yaml) {
      return value ? yamlText(to_yaml(*value)) : std::string("none");
    };
    if (again.odometry != info.odometry || again.sensors != info.sensors ||
        again.initial_pose_known != info.initial_pose_known ||
        (info.initial_pose_known && !samePose(again.initial_pose, info.initial_pose)) ||
        yamlText(io::platformToYaml(again.platform)) !=
            yamlText(io::platformToYaml(info.platform)) ||
        optionalText(again.twist, io::twistParametersToYaml) !=
            optionalText(info.twist, io::twistParametersToYaml) ||
        optionalText(again.landmark_sensor, io::rangeBearingSensorToYaml) !=
            optionalText(info.landmark_sensor, io::rangeBearingSensorToYaml) ||
        optionalText(again.stereo_camera, io::stereoCameraToYaml) !=
            optionalText(info.stereo_camera, io::stereoCameraToYaml)) {
      fuzz::finding("readRunInfo: the run.yaml writeRunInfo wrote reads back another run");
    }
    if (written(fuzz::scratchDir() + "/again", again) != first) {
      fuzz::finding("writeRunInfo: the run read back from its run.yaml writes another file");
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string run_dir = fuzz::scratchDir() + "/run";
  std::filesystem::create_directories(run_dir);
  fuzz::writeScratchFile("run/run.yaml", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError, io::ConfigError>([&] {
    const io::RunInfo info = io::readRunInfo(run_dir);
    checkInfo(info);
    checkRoundTrip(info);
  });
  return 0;
}
