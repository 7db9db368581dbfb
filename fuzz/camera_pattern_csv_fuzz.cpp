// libFuzzer target: camera_pattern.csv (readCameraPattern, docs/run-format.md): indices >= 0,
// each (frame, marker) once, finite values.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <utility>

#include "fuzz_support.hpp"
#include "omniloc/io/camera_pattern_file.hpp"
#include "omniloc/io/input_error.hpp"

using namespace omniloc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile(io::kCameraPatternFile, fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    std::set<std::pair<std::int64_t, std::int64_t>> seen;
    for (const CameraPatternReading& r : io::readCameraPattern(path)) {
      if (r.frame < 0 || r.marker < 0 || !seen.emplace(r.frame, r.marker).second) {
        fuzz::finding("readCameraPattern: frame " + std::to_string(r.frame) + ", marker " +
                      std::to_string(r.marker) + " negative or twice");
      }
      fuzz::requireFinite(r.p_camera, "readCameraPattern: marker position");
      for (const double px :
           {r.pixels.u_left, r.pixels.v_left, r.pixels.u_right, r.pixels.v_right}) {
        fuzz::requireFinite(px, "readCameraPattern: pixel");
      }
    }
  });
  return 0;
}
