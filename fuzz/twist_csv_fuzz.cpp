// libFuzzer target: twist.csv (readTwist, docs/run-format.md): finite times must increase.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("twist.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::vector<int> lines;
    const std::vector<TwistSample> samples = io::readTwist(path, &lines);
    fuzz::requireLineNumbers(lines, samples.size(), "readTwist");
    std::vector<double> times;
    for (const TwistSample& s : samples) {
      times.push_back(s.t_s);
    }
    fuzz::requireOrderedTimes(times, false, "readTwist");
  });
  return 0;
}
