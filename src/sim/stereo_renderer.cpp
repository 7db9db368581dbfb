#include "omniloc/sim/stereo_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "omniloc/sim/random_streams.hpp"

namespace omniloc {

namespace {

// Surface labels of a ray's first hit: the room's surfaces, then a card and its disk per
// landmark (card of disk k = kFirstCard + 2k, the disk itself one more).
constexpr int kWall = 0;
constexpr int kFloor = 1;
constexpr int kCeiling = 2;
constexpr int kFirstCard = 3;

/// A landmark's card in world coordinates, 3-D (z up from the floor) [m].
struct Card {
  Eigen::Vector3d centre;
  Eigen::Vector3d normal;   ///< into the room
  Eigen::Vector3d tangent;  ///< horizontal, in the card's plane
  double disk_radius2_m2;
  double half_width_m;
  /// The pixels the card may cover (its corners' projections, grown by a pixel): rays through
  /// other pixels skip it, which keeps the cost per pixel near that of the room alone [px].
  int u_min = 0, u_max = -1, v_min = 0, v_max = -1;
  bool covers(int u, int v) const { return u >= u_min && u <= u_max && v >= v_min && v <= v_max; }
};

/// What one camera needs to cast a ray through any pixel.
struct ViewGeometry {
  Eigen::Vector3d origin_world;  ///< the optical centre
  double cos_heading, sin_heading;
  double focal_px, u0_px, v0_px;
  PixelCorrection correction;
  Room room;
  std::vector<Card> cards;
};

/// Fills the card's pixel box from its four corners. A corner behind the optical centre leaves
/// the box the whole image (the projection no longer bounds it); all behind: an empty box.
void boundCard(Card& card, const Pose2& T_world_camera, const StereoCamera& camera, StereoSide side,
               double y_centre_m) {
  const StereoIntrinsics& in = camera.intrinsics;
  const PixelCorrection& correction =
      side == StereoSide::kLeft ? camera.left_correction : camera.right_correction;
  const Pose2 T_camera_world = T_world_camera.inverse();
  double u_lo = 1e300, u_hi = -1e300, v_lo = 1e300, v_hi = -1e300;
  int behind = 0;
  for (const double a : {-1.0, 1.0}) {
    for (const double b : {-1.0, 1.0}) {
      const Eigen::Vector3d corner =
          card.centre + card.half_width_m * (a * card.tangent + b * Eigen::Vector3d::UnitZ());
      const Eigen::Vector2d p = T_camera_world * Eigen::Vector2d(corner.x(), corner.y());
      const double depth = p.x();
      if (!(depth > 1e-6)) {
        ++behind;
        continue;
      }
      const double u = correction.measured(in.focalPx() * (y_centre_m - p.y()) / depth + in.u0_px);
      const double v = in.v0_px - in.focalPx() * (corner.z() - camera.height_m) / depth;
      u_lo = std::min(u_lo, u);
      u_hi = std::max(u_hi, u);
      v_lo = std::min(v_lo, v);
      v_hi = std::max(v_hi, v);
    }
  }
  if (behind == 4) {
    return;  // u_max < u_min: covers nothing
  }
  if (behind > 0) {
    card.u_min = 0;
    card.v_min = 0;
    card.u_max = in.width_px - 1;
    card.v_max = in.height_px - 1;
    return;
  }
  const auto clampTo = [](double x, int hi) {
    return static_cast<int>(std::clamp(x, -2.0, hi + 2.0));
  };
  card.u_min = clampTo(std::floor(u_lo) - 1.0, in.width_px);
  card.u_max = clampTo(std::ceil(u_hi) + 1.0, in.width_px);
  card.v_min = clampTo(std::floor(v_lo) - 1.0, in.height_px);
  card.v_max = clampTo(std::ceil(v_hi) + 1.0, in.height_px);
}

ViewGeometry viewGeometry(const StereoScene& scene, const StereoCamera& camera,
                          const Pose2& T_world_platform, StereoSide side) {
  const Pose2 T_world_camera = T_world_platform * camera.T_platform_camera;
  const double y_centre_m =
      (side == StereoSide::kLeft ? 1.0 : -1.0) * camera.intrinsics.halfBaseline();
  const Eigen::Vector2d centre_world = T_world_camera * Eigen::Vector2d(0.0, y_centre_m);
  ViewGeometry g;
  g.origin_world = {centre_world.x(), centre_world.y(), camera.height_m};
  g.cos_heading = std::cos(T_world_camera.heading());
  g.sin_heading = std::sin(T_world_camera.heading());
  g.focal_px = camera.intrinsics.focalPx();
  g.u0_px = camera.intrinsics.u0_px;
  g.v0_px = camera.intrinsics.v0_px;
  g.correction = side == StereoSide::kLeft ? camera.left_correction : camera.right_correction;
  g.room = scene.room;
  for (const LandmarkDisk& disk : scene.disks) {
    const Eigen::Vector2d n = disk.normal_world.normalized();
    g.cards.push_back({{disk.p_world.x(), disk.p_world.y(), camera.height_m},
                       {n.x(), n.y(), 0.0},
                       {-n.y(), n.x(), 0.0},
                       disk.radius_m * disk.radius_m,
                       disk.card_half_width_m});
  }
  for (Card& card : g.cards) {
    boundCard(card, T_world_camera, camera, side, y_centre_m);
  }
  return g;
}

/// Distance along `d` from `o` to the plane coord = bound, +inf when the ray never gets there.
double exitDistance(double o, double d, double lo, double hi) {
  if (d > 0.0) {
    return (hi - o) / d;
  }
  if (d < 0.0) {
    return (lo - o) / d;
  }
  return std::numeric_limits<double>::infinity();
}

/// The label of the first surface the ray o + s d (s > 0) meets. The camera is inside the room,
/// so the room's surface is where the ray leaves the box; a card in front of it (or on it) wins.
/// (u, v): the pixel the ray passes through, for the cards' pixel boxes.
int firstHit(const ViewGeometry& g, const Eigen::Vector3d& d, int u, int v) {
  const Eigen::Vector3d& o = g.origin_world;
  const double sx = exitDistance(o.x(), d.x(), g.room.x_min_m, g.room.x_max_m);
  const double sy = exitDistance(o.y(), d.y(), g.room.y_min_m, g.room.y_max_m);
  const double sz = exitDistance(o.z(), d.z(), 0.0, g.room.height_m);
  double s_room = std::min(sx, sy);
  int label = kWall;
  if (sz < s_room) {
    s_room = sz;
    label = d.z() < 0.0 ? kFloor : kCeiling;
  }
  // A card lying on the wall meets the ray at the wall's distance: allow for the rounding.
  double s_best = s_room * (1.0 + 1e-9) + 1e-9;
  for (std::size_t k = 0; k < g.cards.size(); ++k) {
    const Card& c = g.cards[k];
    if (!c.covers(u, v)) {
      continue;
    }
    const double facing = d.dot(c.normal);
    if (!(facing < 0.0)) {
      continue;  // seen edge-on or from behind
    }
    const double s = (c.centre - o).dot(c.normal) / facing;
    if (!(s > 0.0) || s > s_best) {
      continue;
    }
    const Eigen::Vector3d offset = o + s * d - c.centre;
    const double along = offset.dot(c.tangent);
    const double up = offset.z();
    if (std::abs(along) > c.half_width_m || std::abs(up) > c.half_width_m) {
      continue;
    }
    s_best = s;
    const bool in_disk = along * along + up * up <= c.disk_radius2_m2;
    label = kFirstCard + 2 * static_cast<int>(k) + (in_disk ? 1 : 0);
  }
  return label;
}

/// The ray through the pinhole pixel (u_pinhole, v) [px], world frame, not normalised.
Eigen::Vector3d pinholeRay(const ViewGeometry& g, double u_pinhole, double v_px) {
  // Camera frame: x along the axis, y left (pixels grow to the right), z up (rows grow down).
  const double x = g.focal_px;
  const double y = -(u_pinhole - g.u0_px);
  const double z = -(v_px - g.v0_px);
  return {g.cos_heading * x - g.sin_heading * y, g.sin_heading * x + g.cos_heading * y, z};
}

/// The ray through the measured pixel (u, v) [px]: its pinhole column is the true lens map's.
Eigen::Vector3d rayDirection(const ViewGeometry& g, double u_px, double v_px) {
  return pinholeRay(g, g.correction.pinhole(u_px), v_px);
}

double labelGrey(int label, const ImageEffects& e) {
  if (label >= kFirstCard) {
    return (label - kFirstCard) % 2 == 1 ? e.disk_grey : e.card_grey;
  }
  return label == kFloor ? e.floor_grey : label == kCeiling ? e.ceiling_grey : e.wall_grey;
}

using Labels = std::vector<std::int16_t>;

/// One label per pixel centre; the edges are where neighbouring labels differ. The pinhole
/// column of each pixel column is computed once (the lens map is the costly part of a ray).
Labels labelCentres(const ViewGeometry& g, int width, int height) {
  std::vector<double> u_pinhole(width);
  for (int u = 0; u < width; ++u) {
    u_pinhole[u] = g.correction.pinhole(u);
  }
  Labels labels(static_cast<std::size_t>(width) * height);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      labels[static_cast<std::size_t>(v) * width + u] =
          static_cast<std::int16_t>(firstHit(g, pinholeRay(g, u_pinhole[u], v), u, v));
    }
  }
  return labels;
}

bool nearEdge(const Labels& labels, int width, int height, int u, int v) {
  const int own = labels[static_cast<std::size_t>(v) * width + u];
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int uu = std::clamp(u + du, 0, width - 1);
      const int vv = std::clamp(v + dv, 0, height - 1);
      if (labels[static_cast<std::size_t>(vv) * width + uu] != own) {
        return true;
      }
    }
  }
  return false;
}

/// The mean grey over the pixel's footprint [u - 1/2, u + 1/2] x [v - 1/2, v + 1/2], n x n
/// samples.
double supersampledGrey(const ViewGeometry& g, const ImageEffects& e, int u, int v, int n) {
  double sum = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double su = u - 0.5 + (i + 0.5) / n;
      const double sv = v - 0.5 + (j + 0.5) / n;
      sum += labelGrey(firstHit(g, rayDirection(g, su, sv), u, v), e);
    }
  }
  return sum / (n * n);
}

/// The scene's radiance per pixel [grey], edges supersampled.
std::vector<float> sceneGrey(const ViewGeometry& g, const ImageEffects& e, int width, int height) {
  const Labels labels = labelCentres(g, width, height);
  std::vector<float> grey(labels.size());
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      grey[i] = static_cast<float>(e.supersampling > 1 && nearEdge(labels, width, height, u, v)
                                       ? supersampledGrey(g, e, u, v, e.supersampling)
                                       : labelGrey(labels[i], e));
    }
  }
  return grey;
}

/// Illumination falls linearly from 1 to 1 - gradient across the image, along `direction_rad`.
void applyLighting(std::vector<float>& grey, int width, int height, double gradient,
                   double direction_rad) {
  const double c = std::cos(direction_rad);
  const double s = std::sin(direction_rad);
  const double half_extent = 0.5 * ((width - 1) * std::abs(c) + (height - 1) * std::abs(s));
  const double cu = 0.5 * (width - 1);
  const double cv = 0.5 * (height - 1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const double along = ((u - cu) * c + (v - cv) * s) / half_extent;  // in [-1, 1]
      grey[static_cast<std::size_t>(v) * width + u] *=
          static_cast<float>(1.0 - gradient * 0.5 * (along + 1.0));
    }
  }
}

std::vector<float> gaussianKernel(double sigma_px) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma_px));
  std::vector<float> kernel(2 * radius + 1);
  float sum = 0.0f;
  for (int i = -radius; i <= radius; ++i) {
    kernel[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma_px * sigma_px)));
    sum += kernel[i + radius];
  }
  for (float& k : kernel) {
    k /= sum;
  }
  return kernel;
}

/// Separable Gaussian blur, the border replicated (the sim layer does without OpenCV).
void blur(std::vector<float>& grey, int width, int height, double sigma_px) {
  const std::vector<float> kernel = gaussianKernel(sigma_px);
  const int radius = static_cast<int>(kernel.size() / 2);
  // Rows: each copied into a buffer padded with its edge values, so the inner loop needs no
  // bounds test.
  std::vector<float> rows(grey.size());
  std::vector<float> padded(static_cast<std::size_t>(width + 2 * radius));
  for (int v = 0; v < height; ++v) {
    const float* in = &grey[static_cast<std::size_t>(v) * width];
    std::fill(padded.begin(), padded.begin() + radius, in[0]);
    std::copy(in, in + width, padded.begin() + radius);
    std::fill(padded.end() - radius, padded.end(), in[width - 1]);
    float* out = &rows[static_cast<std::size_t>(v) * width];
    for (int u = 0; u < width; ++u) {
      float sum = 0.0f;
      for (int k = 0; k <= 2 * radius; ++k) {
        sum += kernel[k] * padded[u + k];
      }
      out[u] = sum;
    }
  }
  // Columns: whole rows at a time (contiguous, vectorised), the edge rows repeated.
  for (int v = 0; v < height; ++v) {
    float* out = &grey[static_cast<std::size_t>(v) * width];
    std::fill(out, out + width, 0.0f);
    for (int k = -radius; k <= radius; ++k) {
      const float* in = &rows[static_cast<std::size_t>(std::clamp(v + k, 0, height - 1)) * width];
      const float weight = kernel[k + radius];
      for (int u = 0; u < width; ++u) {
        out[u] += weight * in[u];
      }
    }
  }
}

/// One seed per (seed, frame), and per side for the noise. The multipliers are odd 64-bit
/// constants, so nearby frames give unrelated streams once RandomStream mixes them.
std::uint64_t frameSeed(std::uint64_t seed, std::int64_t frame) {
  return seed ^ (static_cast<std::uint64_t>(frame) * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL);
}

void validateEffects(const ImageEffects& e) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) {
      throw std::invalid_argument(std::string("image effects: ") + what);
    }
  };
  require(e.supersampling >= 1, "supersampling must be >= 1");
  require(std::isfinite(e.blur_sigma_px) && e.blur_sigma_px >= 0.0, "blur_sigma must be >= 0");
  require(std::isfinite(e.noise_std_grey) && e.noise_std_grey >= 0.0, "noise_std must be >= 0");
  require(std::isfinite(e.lighting_gradient) && e.lighting_gradient >= 0.0 &&
              e.lighting_gradient <= 1.0,
          "lighting_gradient must be in [0, 1]");
}

}  // namespace

GreyImage renderStereoView(const StereoScene& scene, const StereoCamera& true_camera,
                           const Pose2& T_world_platform, StereoSide side,
                           const ImageEffects& effects, std::uint64_t seed, std::int64_t frame) {
  validateEffects(effects);
  const int width = true_camera.intrinsics.width_px;
  const int height = true_camera.intrinsics.height_px;
  const ViewGeometry g = viewGeometry(scene, true_camera, T_world_platform, side);
  std::vector<float> grey = sceneGrey(g, effects, width, height);

  const std::uint64_t frame_seed = frameSeed(seed, frame);
  RandomStream lighting(frame_seed, NoiseSource::kStereoImages);
  applyLighting(grey, width, height, effects.lighting_gradient,
                lighting.uniform(-std::numbers::pi, std::numbers::pi));
  if (effects.blur_sigma_px > 0.0) {
    blur(grey, width, height, effects.blur_sigma_px);
  }
  RandomStream noise(frame_seed + (side == StereoSide::kLeft ? 1 : 2), NoiseSource::kStereoImages);
  const double noise_variance = effects.noise_std_grey * effects.noise_std_grey;
  GreyImage image(width, height);
  for (std::size_t i = 0; i < grey.size(); ++i) {
    const double value = grey[i] + noise.normal(noise_variance);
    image.pixels[i] = static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 255.0)));
  }
  return image;
}

}  // namespace omniloc
