#pragma once
// Renders the grey image one camera of the stereo head sees in a StereoScene: a ray cast per
// pixel through the camera's true lens map, with supersampled edges, optical blur, uneven
// lighting and sensor noise (docs/stereo-extraction.md, "The renderer").
//
// Pixel coordinates: pixel (i, j) is the sample at column u = i, row v = j (its centre), the
// convention of projectPinhole/projectMeasured and of OpenCV, so an intensity centroid over pixel
// indices is directly comparable with a projected point.

#include <cstdint>

#include "omniloc/camera/grey_image.hpp"
#include "omniloc/camera/stereo_camera.hpp"
#include "omniloc/geometry/pose2.hpp"
#include "omniloc/sim/stereo_scene.hpp"

namespace omniloc {

enum class StereoSide { kLeft, kRight };

/// The image of `side` of `true_camera` on the platform at T_world_platform [m, m, rad].
///
/// The left optical centre is at y_camera = +baseline/2, the right at -baseline/2, both at
/// true_camera.height_m above the floor; T_world_camera = T_world_platform * T_platform_camera.
/// A column u of the output is a measured (raw) column: the ray leaves through the pinhole column
/// true_camera.<side>_correction.pinhole(u), the lens map the camera really has.
///
/// The camera must be inside the room. Noise and the lighting direction come from
/// RandomStream(seed mixed with frame, NoiseSource::kStereoImages): the same (seed, frame) gives
/// the same image, and both sides of a frame share the lighting direction but not the noise.
/// Throws std::invalid_argument for unusable effects (negative blur or noise, supersampling < 1).
GreyImage renderStereoView(const StereoScene& scene, const StereoCamera& true_camera,
                           const Pose2& T_world_platform, StereoSide side,
                           const ImageEffects& effects, std::uint64_t seed, std::int64_t frame);

}  // namespace omniloc
