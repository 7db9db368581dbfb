// libFuzzer target: groundtruth.csv (readGroundtruth, docs/run-format.md): finite poses at
// increasing times.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("groundtruth.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::vector<double> times;
    for (const TimedPose& p : io::readGroundtruth(path)) {
      fuzz::requireFinite(p.t_s, "readGroundtruth: t");
      fuzz::requireFinite(p.T_world_platform.x(), "readGroundtruth: x");
      fuzz::requireFinite(p.T_world_platform.y(), "readGroundtruth: y");
      fuzz::requireFinite(p.T_world_platform.heading(), "readGroundtruth: psi");
      times.push_back(p.t_s);
    }
    fuzz::requireOrderedTimes(times, false, "readGroundtruth");
  });
  return 0;
}
