// `omniloc extract RUN_DIR`: the run's stereo images -> landmark readings in RUN_DIR/stereo.csv
// (docs/stereo-extraction.md).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <string>

#include "omniloc/io/run_directory.hpp"
#include "omniloc/io/stereo_files.hpp"
#include "omniloc/vision/image_files.hpp"
#include "omniloc/vision/stereo_extraction.hpp"

namespace omniloc::cli {

namespace {

namespace fs = std::filesystem;

struct ExtractOptions {
  std::string run_dir;
};

/// The one place the extraction's camera comes from: run.yaml's `stereo:` section over the
/// StereoCamera defaults (the thesis's head), the defaults when the run has none.
StereoCamera extractionCamera(const std::string& run_dir) {
  return io::readRunInfo(run_dir).stereo_camera.value_or(StereoCamera{});
}

void printBlobs(const char* side, const vision::BlobCounters& c) {
  std::cout << "  " << side << " blobs: " << c.components << " (accepted " << c.accepted
            << "; rejected: area " << c.rejected_area << ", shape " << c.rejected_shape
            << ", image border " << c.rejected_border << ", contrast " << c.rejected_contrast
            << ")\n";
}

void printCounters(const vision::ExtractionCounters& c, std::size_t readings,
                   const std::string& out) {
  std::cout << "extract: " << c.pairs << " stereo pairs, " << readings << " readings -> " << out
            << "\n";
  printBlobs("left", c.left);
  printBlobs("right", c.right);
  std::cout << "  pairs: matched " << c.matches.matched << ", unmatched left "
            << c.matches.unmatched_left << ", unmatched right " << c.matches.unmatched_right
            << ", ambiguous " << c.matches.ambiguous << "\n";
}

int runExtract(const ExtractOptions& o) {
  const StereoCamera camera = extractionCamera(o.run_dir);
  validate(camera);
  const fs::path run(o.run_dir);
  const std::vector<io::StereoFrameFiles> frames =
      io::readStereoFrames((run / "stereo_frames.csv").string());
  const vision::ExtractionConfig config;
  const int width = camera.intrinsics.width_px;
  const int height = camera.intrinsics.height_px;

  std::vector<StereoReading> readings;
  vision::ExtractionCounters counters;
  for (const io::StereoFrameFiles& f : frames) {
    const GreyImage left = vision::readGreyImage((run / f.left_file).string(), width, height);
    const GreyImage right = vision::readGreyImage((run / f.right_file).string(), width, height);
    const vision::StereoExtraction pair =
        vision::extractStereoLandmarks(left, right, camera, config);
    counters += pair.counters;
    for (const StereoPixels& pixels : pair.landmarks) {
      readings.push_back({f.t_s, f.frame, -1, pixels});  // the estimator associates them
    }
  }
  const std::string out = (run / "stereo.csv").string();
  io::writeStereoReadings(out, readings);
  printCounters(counters, readings.size(), out);
  return 0;
}

}  // namespace

void addExtract(CLI::App& app, int& status) {
  static ExtractOptions options;
  CLI::App* cmd = app.add_subcommand(
      "extract", "Extract the landmarks of a run's stereo images into RUN_DIR/stereo.csv");
  cmd->add_option("run_dir", options.run_dir,
                  "run directory with stereo_frames.csv and its images (stereo_truth.csv is kept)")
      ->required();
  cmd->callback([&status] { status = runExtract(options); });
}

}  // namespace omniloc::cli
