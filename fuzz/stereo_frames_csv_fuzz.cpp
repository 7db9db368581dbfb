// libFuzzer target: stereo_frames.csv (readStereoFrames, docs/run-format.md): finite increasing
// times, increasing frames >= 0, non-empty relative file names without a comma; and a list read
// is one writeStereoFrames can write back.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/stereo_files.hpp"

using namespace omniloc;

namespace {

void checkName(const std::string& name, std::size_t row) {
  if (name.empty() || name.find(',') != std::string::npos ||
      std::filesystem::path(name).is_absolute()) {
    fuzz::finding("readStereoFrames: file name '" + name + "' of row " + std::to_string(row));
  }
}

void checkFrames(const std::vector<io::StereoFrameFiles>& frames) {
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const io::StereoFrameFiles& f = frames[k];
    fuzz::requireFinite(f.t_s, "readStereoFrames: t");
    if (f.frame < 0 || (k > 0 && (f.frame <= frames[k - 1].frame || f.t_s <= frames[k - 1].t_s))) {
      fuzz::finding("readStereoFrames: frame or time out of range or order at row " +
                    std::to_string(k));
    }
    checkName(f.left_file, k);
    checkName(f.right_file, k);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("stereo_frames.csv", fuzz::asText(data, size));
  std::vector<io::StereoFrameFiles> frames;
  fuzz::expectOnly<io::InputError>([&] {
    frames = io::readStereoFrames(path);
    checkFrames(frames);
  });
  // What was read must write back and read back the same (a run copied or rewritten).
  fuzz::expectOnly<>([&] {
    const std::string copy = fuzz::scratchDir() + "/stereo_frames_copy.csv";
    io::writeStereoFrames(copy, frames);
    if (io::readStereoFrames(copy).size() != frames.size()) {
      fuzz::finding("readStereoFrames: the written copy reads back another frame count");
    }
  });
  return 0;
}
