// libFuzzer target: an estimate CSV (readEstimate, docs/run-format.md): finite poses and
// covariances at increasing times.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/run_directory.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("estimate.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::vector<double> times;
    for (const EstimateRow& row : io::readEstimate(path)) {
      fuzz::requireFinite(row.t_s, "readEstimate: t");
      fuzz::requireFinite(row.T_world_platform.x(), "readEstimate: x");
      fuzz::requireFinite(row.T_world_platform.y(), "readEstimate: y");
      fuzz::requireFinite(row.T_world_platform.heading(), "readEstimate: psi");
      // The file holds the upper triangle: the matrix read must be symmetric.
      fuzz::requireFinite(row.covariance, "readEstimate: covariance");
      if (row.covariance != row.covariance.transpose()) {
        fuzz::finding("readEstimate: covariance not symmetric");
      }
      times.push_back(row.t_s);
    }
    fuzz::requireOrderedTimes(times, false, "readEstimate");
  });
  return 0;
}
