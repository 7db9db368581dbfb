// Chapter 5 images: the renderer and the landmark extraction per 640 x 480 stereo pair, with
// OpenCV's connected components alone on the same binarised pair as the yardstick.

#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "omniloc/sim/stereo_renderer.hpp"
#include "omniloc/vision/stereo_extraction.hpp"

namespace {

using namespace omniloc;

/// 3 m in front of the wall x = 5 of the thesis's room, three disks in view.
const Pose2 kPose(2.0, 3.5, 0.0);

StereoCamera benchCamera() {
  StereoCamera camera;
  camera.height_m = 0.5;
  return camera;
}

struct Pair {
  GreyImage left, right;
};

Pair renderedPair() {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = benchCamera();
  return {renderStereoView(scene, camera, kPose, StereoSide::kLeft, ImageEffects{}, 1, 0),
          renderStereoView(scene, camera, kPose, StereoSide::kRight, ImageEffects{}, 1, 0)};
}

void BM_RenderStereoPair(benchmark::State& state) {
  const StereoScene scene = thesisStereoScene();
  const StereoCamera camera = benchCamera();
  std::int64_t frame = 0;
  for (auto _ : state) {
    GreyImage left =
        renderStereoView(scene, camera, kPose, StereoSide::kLeft, ImageEffects{}, 1, frame);
    GreyImage right =
        renderStereoView(scene, camera, kPose, StereoSide::kRight, ImageEffects{}, 1, frame);
    benchmark::DoNotOptimize(left.pixels.data());
    benchmark::DoNotOptimize(right.pixels.data());
    ++frame;
  }
}
BENCHMARK(BM_RenderStereoPair)->Unit(benchmark::kMillisecond);

void BM_ExtractStereoPair(benchmark::State& state) {
  const Pair pair = renderedPair();
  const StereoCamera camera = benchCamera();
  const vision::ExtractionConfig config;
  std::size_t found = 0;
  for (auto _ : state) {
    const vision::StereoExtraction out =
        vision::extractStereoLandmarks(pair.left, pair.right, camera, config);
    found = out.landmarks.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["landmarks"] = static_cast<double>(found);
}
BENCHMARK(BM_ExtractStereoPair)->Unit(benchmark::kMillisecond);

/// The yardstick: connectedComponentsWithStats alone, on both images binarised as the
/// extraction does (its threshold of the bright detail), binarisation not timed.
void BM_ConnectedComponentsStereoPair(benchmark::State& state) {
  const Pair pair = renderedPair();
  const vision::ExtractionConfig config;
  const auto binarise = [&](const GreyImage& image) {
    const cv::Mat grey(image.height, image.width, CV_8UC1,
                       const_cast<std::uint8_t*>(image.pixels.data()));
    const cv::Mat kernel = cv::getStructuringElement(
        cv::MORPH_RECT, {config.background_window_px, config.background_window_px});
    cv::Mat detail, binary;
    cv::morphologyEx(grey, detail, cv::MORPH_TOPHAT, kernel);
    cv::threshold(detail, binary, config.min_contrast_grey, 255, cv::THRESH_BINARY);
    return binary;
  };
  const cv::Mat left = binarise(pair.left);
  const cv::Mat right = binarise(pair.right);
  cv::Mat labels, stats, centroids;
  for (auto _ : state) {
    int n = cv::connectedComponentsWithStats(left, labels, stats, centroids, 8, CV_32S);
    n += cv::connectedComponentsWithStats(right, labels, stats, centroids, 8, CV_32S);
    benchmark::DoNotOptimize(n);
  }
}
BENCHMARK(BM_ConnectedComponentsStereoPair)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
