// libFuzzer target: run.yaml (readRunInfo, docs/run-format.md). Errors are an InputError
// (missing or malformed file) or a ConfigError naming the key; what is read holds valid
// figures, and (for text YAML allows) writes back (writeRunInfo) into a run.yaml that reads
// again as the same run.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"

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

/// Only for text YAML allows (fuzz::yamlPrintable): yaml-cpp also reads control characters and
/// bytes that are not UTF-8, which its emitter then escapes or replaces, so such a run.yaml need
/// not come back (docs/reliability.md, "Fuzzing").
void checkRoundTrip(const io::RunInfo& info) {
  const std::string copy = fuzz::scratchDir() + "/copy";
  std::filesystem::create_directories(copy);
  fuzz::expectOnly<>([&] {
    io::writeRunInfo(copy, info);
    const io::RunInfo again = io::readRunInfo(copy);
    if (again.odometry != info.odometry || again.sensors != info.sensors ||
        again.initial_pose_known != info.initial_pose_known ||
        again.platform.moduleCount() != info.platform.moduleCount()) {
      fuzz::finding("readRunInfo: the run.yaml writeRunInfo wrote reads back another run");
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
    if (fuzz::yamlPrintable(fuzz::asText(data, size))) {
      checkRoundTrip(info);
    }
  });
  return 0;
}
