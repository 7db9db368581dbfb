// libFuzzer target: the "Lost in the Woods" importer (importLostInTheWoods, docs/run-format.md,
// "omniloc import"). The input is a data set folder: its files in the order of kFiles,
// separated by lines "%%" (fuzz_support.hpp, splitParts); a file the input lacks is left out.
// Errors are an InputError naming the file; an import that succeeds is a valid run
// (import_checks.hpp).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "import_checks.hpp"
#include "omniloc/io/dataset_import.hpp"
#include "omniloc/io/input_error.hpp"

using namespace omniloc;

namespace {

constexpr std::array<const char*, 5> kFiles{"litw_odometry.csv", "litw_measurements.csv",
                                            "litw_landmarks.csv", "litw_groundtruth.csv",
                                            "litw_params.csv"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::optional<std::string_view>> parts =
      fuzz::splitParts(fuzz::asText(data, size), kFiles.size());
  for (std::size_t k = 0; k < kFiles.size(); ++k) {
    const std::string name = std::string("litw/") + kFiles[k];
    if (parts[k]) {
      fuzz::writeScratchFile(name, *parts[k]);
    } else {
      fuzz::removeScratchFile(name);
    }
  }
  fuzz::expectOnly<io::InputError>(
      [&] { fuzz::checkImport(io::importLostInTheWoods(fuzz::scratchDir() + "/litw")); });
  return 0;
}
