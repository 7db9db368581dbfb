// libFuzzer target: stereo.csv (readStereoReadings, docs/run-format.md): frames >= 0 that do
// not decrease, ids >= -1, finite times that do not decrease and one time per frame.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/stereo_files.hpp"

using namespace omniloc;

namespace {

void checkReadings(const std::vector<StereoReading>& readings) {
  std::vector<double> times;
  std::map<std::int64_t, double> time_of_frame;
  for (std::size_t k = 0; k < readings.size(); ++k) {
    const StereoReading& r = readings[k];
    if (r.frame < 0 || r.landmark_id < -1 || (k > 0 && r.frame < readings[k - 1].frame)) {
      fuzz::finding("readStereoReadings: frame or landmark id out of range or order at row " +
                    std::to_string(k));
    }
    if (std::isfinite(r.t_s)) {
      const auto [it, inserted] = time_of_frame.emplace(r.frame, r.t_s);
      if (!inserted && it->second != r.t_s) {
        fuzz::finding("readStereoReadings: frame " + std::to_string(r.frame) + " has two times");
      }
    }
    times.push_back(r.t_s);
  }
  fuzz::requireOrderedTimes(times, true, "readStereoReadings");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("stereo.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::vector<int> lines;
    const std::vector<StereoReading> readings = io::readStereoReadings(path, &lines);
    fuzz::requireLineNumbers(lines, readings.size(), "readStereoReadings");
    checkReadings(readings);
  });
  return 0;
}
