// libFuzzer target: landmarks.csv (readLandmarkMap, docs/run-format.md): finite positions, each
// id once, and every landmark found by its id.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("landmarks.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    const LandmarkMap map = io::readLandmarkMap(path);
    for (std::size_t k = 0; k < map.size(); ++k) {
      const Landmark& l = map.landmarks()[k];
      fuzz::requireFinite(l.p_world, "readLandmarkMap: position");
      if (k > 0 && !(map.landmarks()[k - 1].id < l.id)) {
        fuzz::finding("readLandmarkMap: id " + std::to_string(l.id) + " twice or unsorted");
      }
      const std::optional<Eigen::Vector2d> found = map.find(l.id);
      if (!found || *found != l.p_world) {
        fuzz::finding("readLandmarkMap: landmark " + std::to_string(l.id) + " not found by id");
      }
    }
  });
  return 0;
}
