// libFuzzer target: gyro.csv (readGyro, docs/run-format.md). Rows are kept as read, bad times
// included (the estimator rejects them), so only the line numbers are checked.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/sensor_files.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("gyro.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::vector<int> lines;
    const std::vector<GyroSample> samples = io::readGyro(path, &lines);
    fuzz::requireLineNumbers(lines, samples.size(), "readGyro");
  });
  return 0;
}
