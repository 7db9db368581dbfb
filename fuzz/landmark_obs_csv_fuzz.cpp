// libFuzzer target: landmark_obs.csv (readLandmarkObservations, docs/run-format.md): finite
// times that do not decrease (several sightings share a time).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("landmark_obs.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::vector<int> lines;
    const std::vector<LandmarkObservation> sightings = io::readLandmarkObservations(path, &lines);
    fuzz::requireLineNumbers(lines, sightings.size(), "readLandmarkObservations");
    std::vector<double> times;
    for (const LandmarkObservation& o : sightings) {
      times.push_back(o.t_s);
    }
    fuzz::requireOrderedTimes(times, true, "readLandmarkObservations");
  });
  return 0;
}
