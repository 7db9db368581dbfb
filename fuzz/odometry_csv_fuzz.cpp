// libFuzzer target: odometry.csv (readOdometry, docs/run-format.md), for every module count a
// platform may have, so that the fuzzer's header decides which one reads the rows.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("odometry.csv", fuzz::asText(data, size));
  for (int modules = 2; modules <= kMaxModules; ++modules) {
    fuzz::expectOnly<io::InputError>([&] {
      std::vector<int> lines;
      const std::vector<OdometrySample> samples = io::readOdometry(path, modules, lines);
      fuzz::requireLineNumbers(lines, samples.size(), "readOdometry");
      std::vector<double> times;
      for (const OdometrySample& s : samples) {
        if (s.module_count != modules) {
          fuzz::finding("readOdometry: a sample of " + std::to_string(s.module_count) +
                        " modules, asked for " + std::to_string(modules));
        }
        times.push_back(s.t_s);
      }
      fuzz::requireOrderedTimes(times, false, "readOdometry");
    });
  }
  return 0;
}
