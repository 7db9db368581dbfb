#include "omniloc/io/yaml_config.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"

namespace omniloc::io {

namespace {

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

/// Reads one YAML map, remembering its path for errors; rejects keys not asked for. Its errors
/// name the key and, for a map loaded from a file, the key's line (yamlKeyLine).
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string source, std::string path)
      : node_(node), source_(std::move(source)), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      failHere("expected a mapping");
    }
  }

  void requireOnly(std::initializer_list<const char*> known) const {
    if (!node_ || node_.IsNull()) {
      return;
    }
    std::set<std::string> allowed(known.begin(), known.end());
    for (const auto& entry : node_) {
      // A list or mapping as a key (YAML's "? [a, b]") is no name: as<std::string> would throw
      // yaml-cpp's own exception, which names no key.
      if (!entry.first.IsScalar()) {
        throw ConfigError(source_, yamlLine(node_, entry.first), here(),
                          "a key must be a name, not a list or mapping");
      }
      const std::string key = entry.first.Scalar();
      if (!allowed.count(key)) {
        std::string list;
        for (const std::string& k : allowed) {
          list += (list.empty() ? "" : ", ") + k;
        }
        throw ConfigError(source_, yamlLine(node_, entry.first), join(path_, key),
                          "unknown key (known here: " + list + ")");
      }
    }
  }

  bool has(const char* key) const { return node_ && node_.IsMap() && node_[key]; }
  YAML::Node child(const char* key) const { return has(key) ? node_[key] : YAML::Node(); }
  MapReader map(const char* key) const { return {child(key), source_, join(path_, key)}; }
  std::string keyPath(const char* key) const { return join(path_, key); }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }

  /// A ConfigError about `key` (at its line; where it is absent, at the map's).
  [[noreturn]] void fail(const char* key, const std::string& what) const {
    throw ConfigError(source_, yamlKeyLine(node_, key), keyPath(key), what);
  }
  /// A ConfigError about the map as a whole (a validation of its values together).
  [[noreturn]] void failHere(const std::string& what) const {
    throw ConfigError(source_, yamlLine(node_, node_), here(), what);
  }

  template <typename T>
  void read(const char* key, T& value) const {
    if (!has(key)) {
      return;
    }
    value = get<T>(key);
  }

  /// The value of `key` as a T; a ConfigError naming the key when it is none.
  template <typename T>
  T get(const char* key) const {
    return convert<T>(child(key), keyPath(key), yamlKeyLine(node_, key));
  }

  std::vector<double> numbers(const char* key, std::size_t expected_size = 0) const {
    const YAML::Node node = child(key);
    if (!node.IsSequence() || (expected_size && node.size() != expected_size)) {
      fail(key, expected_size ? "expected a list of " + std::to_string(expected_size) + " numbers"
                              : "expected a list of numbers");
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < node.size(); ++i) {
      values.push_back(convert<double>(node[i], keyPath(key) + "[" + std::to_string(i) + "]",
                                       yamlLine(node_, node[i])));
    }
    return values;
  }

 private:
  std::string here() const { return path_.empty() ? "(root)" : path_; }

  template <typename T>
  T convert(const YAML::Node& node, const std::string& key, int line) const {
    try {
      T value = node.as<T>();
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(value)) {
          throw ConfigError(source_, line, key, "must be a finite number");
        }
      }
      return value;
    } catch (const YAML::Exception&) {
      throw ConfigError(source_, line, key,
                        "expected " + typeName<T>() + ", got '" + describe(node) + "'");
    }
  }

  template <typename T>
  static std::string typeName() {
    if constexpr (std::is_same_v<T, bool>) {
      return "true or false";
    } else if constexpr (std::is_integral_v<T>) {
      return "an integer";
    } else if constexpr (std::is_floating_point_v<T>) {
      return "a number";
    } else {
      return "a string";
    }
  }
  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) {
      return printable(node.Scalar());
    }
    return node.IsSequence() ? "a list" : node.IsMap() ? "a mapping" : "nothing";
  }

  YAML::Node node_;
  std::string source_;
  std::string path_;
};

/// `sources`: "seed" (drawn from the run's seed), "fixed" (defaultDistortionSources()), or a
/// list of three mappings {centre: [x, y], amplitude: [ax, ay], width: w} [m].
void readDistortionSources(const MapReader& distortion, TrackerDistortion& field) {
  if (!distortion.has("sources")) {
    return;
  }
  const YAML::Node node = distortion.child("sources");
  const std::string key = distortion.keyPath("sources");
  if (node.IsScalar()) {
    const std::string mode = node.Scalar();
    if (mode != "seed" && mode != "fixed") {
      distortion.fail("sources",
                      "expected seed, fixed or a list of 3 sources, got '" + printable(mode) + "'");
    }
    field.sources_from_seed = mode == "seed";
    field.sources = defaultDistortionSources();
    return;
  }
  if (!node.IsSequence() || node.size() != field.sources.size()) {
    distortion.fail("sources", "expected seed, fixed or a list of 3 sources");
  }
  for (std::size_t k = 0; k < node.size(); ++k) {
    const MapReader source(node[k], distortion.source(), key + "[" + std::to_string(k) + "]");
    source.requireOnly({"centre", "amplitude", "width"});
    const std::vector<double> centre = source.numbers("centre", 2);
    const std::vector<double> amplitude = source.numbers("amplitude", 2);
    DistortionSource& out = field.sources[k];
    out.centre_m = {centre[0], centre[1]};
    out.amplitude_m = {amplitude[0], amplitude[1]};
    source.read("width", out.width_m);
    if (!(out.width_m > 0.0)) {
      source.fail("width", "must be positive");
    }
  }
  field.sources_from_seed = false;
}

WheelModule moduleFromYaml(const MapReader& r, int index) {
  r.requireOnly({"name", "position", "wheel_radius", "drive_encoder_periods", "drive_gear_ratio",
                 "steer_encoder_periods", "steer_gear_ratio", "steering_offset", "steerable"});
  WheelModule m;
  m.name = "WM" + std::to_string(index + 1);
  r.read("name", m.name);
  if (!r.has("position")) {
    r.fail("position", "required ([x, y] in metres)");
  }
  const std::vector<double> p = r.numbers("position", 2);
  m.p_contact_in_platform = {p[0], p[1]};
  r.read("wheel_radius", m.wheel_radius_m);
  r.read("drive_encoder_periods", m.drive_encoder_periods);
  r.read("drive_gear_ratio", m.drive_gear_ratio);
  r.read("steer_encoder_periods", m.steer_encoder_periods);
  r.read("steer_gear_ratio", m.steer_gear_ratio);
  r.read("steering_offset", m.steering_offset_rad);
  r.read("steerable", m.steerable);
  return m;
}

Platform presetPlatform(const MapReader& r) {
  const std::string preset = r.get<std::string>("preset");
  double radius = 0.05;
  r.read("wheel_radius", radius);
  Platform platform;
  if (preset == "thesis") {
    r.requireOnly({"preset", "name"});
    platform = thesisPlatform();
  } else if (preset == "rectangle") {
    r.requireOnly({"preset", "name", "half_length", "half_width", "wheel_radius"});
    double l = 0.25;
    double w = 0.20;
    r.read("half_length", l);
    r.read("half_width", w);
    platform = rectanglePlatform(l, w, radius);
  } else if (preset == "differential") {
    r.requireOnly({"preset", "name", "half_track", "wheel_radius"});
    double half_track = 0.2;
    r.read("half_track", half_track);
    platform = differentialDrivePlatform(half_track, radius);
  } else {
    r.fail("preset",
           "unknown preset '" + printable(preset) + "' (thesis, rectangle, differential)");
  }
  r.read("name", platform.name);
  return platform;
}

/// huber_k's .inf means "no robust weighting", so unlike every other number in the config it
/// may be infinite (never NaN).
void readNumberOrInfinity(const MapReader& r, const char* key, double& value) {
  if (!r.has(key)) {
    return;
  }
  const YAML::Node node = r.child(key);
  try {
    const double read = node.as<double>();
    if (std::isnan(read)) {
      r.fail(key, "must be a number or .inf");
    }
    value = read;
  } catch (const YAML::Exception&) {
    r.fail(key,
           "expected a number or .inf, got '" +
               (node.IsScalar() ? printable(node.Scalar()) : std::string("a list or mapping")) +
               "'");
  }
}

YAML::Node flowNumbers(std::initializer_list<double> values) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (double v : values) {
    list.push_back(yamlNumber(v));
  }
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

}  // namespace

YAML::Node yamlNumber(double value) {
  if (std::isinf(value)) {
    return YAML::Node(value > 0.0 ? ".inf" : "-.inf");
  }
  if (std::isnan(value)) {
    return YAML::Node(".nan");
  }
  return YAML::Node(formatNumber(value));
}

void twistParametersFromYaml(const YAML::Node& node, const std::string& source,
                             TwistParameters& into, const std::string& key) {
  const MapReader r(node, source, key);
  r.requireOnly({"scale", "scale_angular_std", "latency", "latency_std", "variance_long",
                 "variance_lat", "variance_heading_per_rad", "variance_heading_per_m"});
  TwistParameters p = into;
  if (r.has("scale")) {
    const std::vector<double> scale = r.numbers("scale", 2);  // [linear, angular]
    p.scale_linear = scale[0];
    p.scale_angular = scale[1];
  }
  r.read("scale_angular_std", p.scale_angular_std);
  r.read("latency", p.latency_s);
  r.read("latency_std", p.latency_std_s);
  r.read("variance_long", p.noise.variance_long_m2_per_m);
  r.read("variance_lat", p.noise.variance_lat_m2_per_m);
  r.read("variance_heading_per_rad", p.noise.variance_heading_per_rad);
  r.read("variance_heading_per_m", p.noise.variance_heading_per_m);
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    r.failHere(e.what());
  }
  into = p;
}

YAML::Node twistParametersToYaml(const TwistParameters& p) {
  YAML::Node node;
  node["scale"] = flowNumbers({p.scale_linear, p.scale_angular});
  node["scale_angular_std"] = yamlNumber(p.scale_angular_std);
  node["latency"] = yamlNumber(p.latency_s);
  node["latency_std"] = yamlNumber(p.latency_std_s);
  node["variance_long"] = yamlNumber(p.noise.variance_long_m2_per_m);
  node["variance_lat"] = yamlNumber(p.noise.variance_lat_m2_per_m);
  node["variance_heading_per_rad"] = yamlNumber(p.noise.variance_heading_per_rad);
  node["variance_heading_per_m"] = yamlNumber(p.noise.variance_heading_per_m);
  return node;
}

void rangeBearingSensorFromYaml(const YAML::Node& node, const std::string& source,
                                RangeBearingSensor& into, const std::string& key) {
  const MapReader r(node, source, key);
  r.requireOnly({"mount", "range_std", "range_std_per_m", "bearing_std", "delay", "huber_k",
                 "gate_probability"});
  RangeBearingSensor s = into;
  if (r.has("mount")) {
    const std::vector<double> mount = r.numbers("mount", 3);  // x, y [m], psi [rad]
    s.T_platform_sensor = Pose2(mount[0], mount[1], mount[2]);
  }
  r.read("range_std", s.range_std_m);
  r.read("range_std_per_m", s.range_std_per_m);
  r.read("bearing_std", s.bearing_std_rad);
  r.read("delay", s.delay_s);
  readNumberOrInfinity(r, "huber_k", s.huber_k);
  r.read("gate_probability", s.gate_probability);
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    r.failHere(e.what());
  }
  into = s;
}

YAML::Node rangeBearingSensorToYaml(const RangeBearingSensor& s) {
  YAML::Node node;
  const Pose2& T = s.T_platform_sensor;
  node["mount"] = flowNumbers({T.x(), T.y(), T.heading()});
  node["range_std"] = yamlNumber(s.range_std_m);
  node["range_std_per_m"] = yamlNumber(s.range_std_per_m);
  node["bearing_std"] = yamlNumber(s.bearing_std_rad);
  node["delay"] = yamlNumber(s.delay_s);
  node["huber_k"] = yamlNumber(s.huber_k);
  node["gate_probability"] = yamlNumber(s.gate_probability);
  return node;
}

namespace {

PixelCorrection correctionFromNumbers(const std::vector<double>& c) {
  return {c[0], c[1], c[2]};  // [a2, a1, a0]
}

void stereoFusionFromYaml(const MapReader& r, StereoSettings& s) {
  if (r.has("landmarks")) {
    std::string text;
    r.read("landmarks", text);
    try {
      s.filter = parseStereoLandmarkFilter(text);
    } catch (const std::invalid_argument& e) {
      r.fail("landmarks", e.what());
    }
  }
  r.read("map_std", s.map_std_m);
  r.read("initialise_from_landmarks", s.initialise_from_landmarks);
  r.read("init_min_landmarks", s.init_min_landmarks);
  r.read("association_gate_probability", s.association_gate_probability);
  r.read("max_landmarks", s.max_landmarks);
  r.read("max_missed_frames", s.max_missed_frames);
  r.read("augmented_map_entry", s.augmented_map_entry);
  if (!(s.map_std_m >= 0.0)) {
    r.fail("map_std", "must be >= 0 [m]");
  }
  if (s.init_min_landmarks < 2) {
    r.fail("init_min_landmarks", "must be >= 2");
  }
  if (!(s.association_gate_probability > 0.0 && s.association_gate_probability < 1.0)) {
    r.fail("association_gate_probability", "must be in (0, 1)");
  }
  if (s.max_landmarks < 1 || s.max_landmarks > 64) {
    r.fail("max_landmarks", "must be in [1, 64]");
  }
  if (s.max_missed_frames < 0) {
    r.fail("max_missed_frames", "must be >= 0");
  }
}

}  // namespace

void stereoCameraFromYaml(const YAML::Node& node, const std::string& source, StereoCamera& into,
                          StereoSettings* fusion, const std::string& key) {
  const MapReader r(node, source, key);
  if (fusion != nullptr) {
    r.requireOnly({"mount",
                   "height",
                   "image_size",
                   "pixel_size",
                   "focal_length",
                   "baseline",
                   "principal_point",
                   "left_correction",
                   "right_correction",
                   "pixel_variance",
                   "delay",
                   "min_disparity",
                   "max_range",
                   "row_band",
                   "gate_probability",
                   "huber_k",
                   "landmarks",
                   "map_std",
                   "initialise_from_landmarks",
                   "init_min_landmarks",
                   "association_gate_probability",
                   "max_landmarks",
                   "max_missed_frames",
                   "augmented_map_entry"});
    stereoFusionFromYaml(r, *fusion);
  } else {
    r.requireOnly({"mount", "height", "image_size", "pixel_size", "focal_length", "baseline",
                   "principal_point", "left_correction", "right_correction", "pixel_variance",
                   "delay", "min_disparity", "max_range", "row_band", "gate_probability",
                   "huber_k"});
  }
  StereoCamera c = into;
  if (r.has("mount")) {
    const std::vector<double> mount = r.numbers("mount", 3);  // x, y [m], psi [rad]
    c.T_platform_camera = Pose2(mount[0], mount[1], mount[2]);
  }
  r.read("height", c.height_m);
  if (r.has("image_size")) {
    const std::vector<double> size = r.numbers("image_size", 2);
    if (size[0] != std::floor(size[0]) || size[1] != std::floor(size[1]) || size[0] < 1 ||
        size[1] < 1 || size[0] > 1e5 || size[1] > 1e5) {
      r.fail("image_size", "expected two whole numbers of pixels");
    }
    c.intrinsics.width_px = static_cast<int>(size[0]);
    c.intrinsics.height_px = static_cast<int>(size[1]);
  }
  r.read("pixel_size", c.intrinsics.pixel_size_m);
  r.read("focal_length", c.intrinsics.focal_length_m);
  r.read("baseline", c.intrinsics.baseline_m);
  if (r.has("principal_point")) {
    const std::vector<double> pp = r.numbers("principal_point", 2);
    c.intrinsics.u0_px = pp[0];
    c.intrinsics.v0_px = pp[1];
  }
  if (r.has("left_correction")) {
    c.left_correction = correctionFromNumbers(r.numbers("left_correction", 3));
  }
  if (r.has("right_correction")) {
    c.right_correction = correctionFromNumbers(r.numbers("right_correction", 3));
  }
  if (r.has("pixel_variance")) {
    const std::vector<double> v = r.numbers("pixel_variance", 2);
    c.pixel_variance_left_px2 = v[0];
    c.pixel_variance_right_px2 = v[1];
  }
  r.read("delay", c.delay_s);
  r.read("min_disparity", c.min_disparity_px);
  r.read("max_range", c.max_range_m);
  r.read("row_band", c.row_band_px);
  r.read("gate_probability", c.gate_probability);
  readNumberOrInfinity(r, "huber_k", c.huber_k);
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    r.failHere(e.what());
  }
  into = c;
}

YAML::Node stereoCameraToYaml(const StereoCamera& c) {
  YAML::Node node;
  const Pose2& T = c.T_platform_camera;
  const StereoIntrinsics& in = c.intrinsics;
  node["mount"] = flowNumbers({T.x(), T.y(), T.heading()});
  node["height"] = yamlNumber(c.height_m);
  node["image_size"] =
      flowNumbers({static_cast<double>(in.width_px), static_cast<double>(in.height_px)});
  node["pixel_size"] = yamlNumber(in.pixel_size_m);
  node["focal_length"] = yamlNumber(in.focal_length_m);
  node["baseline"] = yamlNumber(in.baseline_m);
  node["principal_point"] = flowNumbers({in.u0_px, in.v0_px});
  const auto correction = [](const PixelCorrection& p) { return flowNumbers({p.a2, p.a1, p.a0}); };
  node["left_correction"] = correction(c.left_correction);
  node["right_correction"] = correction(c.right_correction);
  node["pixel_variance"] = flowNumbers({c.pixel_variance_left_px2, c.pixel_variance_right_px2});
  node["delay"] = yamlNumber(c.delay_s);
  node["min_disparity"] = yamlNumber(c.min_disparity_px);
  node["max_range"] = yamlNumber(c.max_range_m);
  node["row_band"] = yamlNumber(c.row_band_px);
  node["gate_probability"] = yamlNumber(c.gate_probability);
  node["huber_k"] = yamlNumber(c.huber_k);
  return node;
}

Platform platformFromYaml(const YAML::Node& node, const std::string& source,
                          const std::string& key) {
  const MapReader r(node, source, key);
  Platform platform;
  if (r.has("preset")) {
    platform = presetPlatform(r);
  } else {
    r.requireOnly({"name", "modules"});
    r.read("name", platform.name);
    const YAML::Node modules = r.child("modules");
    if (!modules.IsSequence()) {
      r.fail("modules", "expected a list of wheel modules");
    }
    for (std::size_t i = 0; i < modules.size(); ++i) {
      const MapReader m(modules[i], source, r.keyPath("modules") + "[" + std::to_string(i) + "]");
      platform.modules.push_back(moduleFromYaml(m, static_cast<int>(i)));
    }
  }
  try {
    platform.validate();
  } catch (const std::invalid_argument& e) {
    r.failHere(e.what());
  }
  return platform;
}

YAML::Node platformToYaml(const Platform& platform) {
  YAML::Node node;
  node["name"] = platform.name;
  for (const WheelModule& m : platform.modules) {
    YAML::Node module;
    module["name"] = m.name;
    module["position"].push_back(m.p_contact_in_platform.x());
    module["position"].push_back(m.p_contact_in_platform.y());
    module["position"].SetStyle(YAML::EmitterStyle::Flow);
    module["wheel_radius"] = m.wheel_radius_m;
    module["drive_encoder_periods"] = m.drive_encoder_periods;
    module["drive_gear_ratio"] = m.drive_gear_ratio;
    module["steer_encoder_periods"] = m.steer_encoder_periods;
    module["steer_gear_ratio"] = m.steer_gear_ratio;
    module["steering_offset"] = m.steering_offset_rad;
    module["steerable"] = m.steerable;
    node["modules"].push_back(module);
  }
  return node;
}

namespace {

/// The simulator's `stereo:` (the true camera under `camera:`, in the estimator's keys).
void readStereoTruth(const MapReader& r, StereoTruth& truth) {
  r.requireOnly({"camera", "rate", "pixel_noise_std", "survey_std", "images"});
  if (r.has("camera")) {
    stereoCameraFromYaml(r.child("camera"), r.source(), truth.camera, nullptr, r.keyPath("camera"));
  }
  r.read("rate", truth.frame_rate_hz);
  r.read("pixel_noise_std", truth.pixel_noise_std_px);
  r.read("survey_std", truth.landmark_survey_std_m);
  const MapReader images = r.map("images");
  images.requireOnly({"blur", "noise", "lighting", "supersampling"});
  images.read("blur", truth.effects.blur_sigma_px);
  images.read("noise", truth.effects.noise_std_grey);
  images.read("lighting", truth.effects.lighting_gradient);
  images.read("supersampling", truth.effects.supersampling);
  if (!(truth.frame_rate_hz > 0.0)) {
    r.fail("rate", "must be > 0 [Hz]");
  }
  if (!(truth.pixel_noise_std_px >= 0.0) || !(truth.landmark_survey_std_m >= 0.0)) {
    r.failHere("pixel_noise_std and survey_std must be >= 0");
  }
  if (!(truth.effects.blur_sigma_px >= 0.0) || !(truth.effects.noise_std_grey >= 0.0) ||
      !(truth.effects.lighting_gradient >= 0.0 && truth.effects.lighting_gradient < 1.0) ||
      truth.effects.supersampling < 1 || truth.effects.supersampling > 16) {
    r.fail("images", "blur and noise must be >= 0, lighting in [0, 1), supersampling in [1, 16]");
  }
}

YAML::Node stereoTruthToYaml(const StereoTruth& truth) {
  YAML::Node node;
  node["camera"] = stereoCameraToYaml(truth.camera);
  node["rate"] = yamlNumber(truth.frame_rate_hz);
  node["pixel_noise_std"] = yamlNumber(truth.pixel_noise_std_px);
  node["survey_std"] = yamlNumber(truth.landmark_survey_std_m);
  node["images"]["blur"] = yamlNumber(truth.effects.blur_sigma_px);
  node["images"]["noise"] = yamlNumber(truth.effects.noise_std_grey);
  node["images"]["lighting"] = yamlNumber(truth.effects.lighting_gradient);
  node["images"]["supersampling"] = truth.effects.supersampling;
  return node;
}

}  // namespace

SimulatorConfig simulatorConfigFromYaml(const YAML::Node& root, const std::string& source,
                                        SimulatorConfig config) {
  const MapReader r(root, source, "");
  r.requireOnly({"platform", "rate", "substeps", "odometry", "steering", "floor", "gyro", "tracker",
                 "stereo"});
  if (r.has("platform")) {
    config.platform = platformFromYaml(r.child("platform"), source);
    // The default systematic errors describe the four-module reference platform; another
    // platform gets none unless the file gives its own lists.
    if (config.platform.moduleCount() != static_cast<int>(config.odometry.radius_error.size())) {
      config.odometry.radius_error.assign(config.platform.moduleCount(), 0.0);
      config.odometry.steering_offset_error_rad.assign(config.platform.moduleCount(), 0.0);
    }
  }
  r.read("rate", config.odometry_rate_hz);
  r.read("substeps", config.substeps);
  const MapReader odo = r.map("odometry");
  odo.requireOnly({"variance_basis", "slip_correlation", "radius_error", "steering_offset_error",
                   "slip_outlier_probability", "slip_outlier_scale", "radius_error_std",
                   "steering_offset_std"});
  odo.read("variance_basis", config.odometry.variance_basis_m2_per_m);
  odo.read("slip_correlation", config.odometry.slip_correlation);
  odo.read("slip_outlier_probability", config.odometry.slip_outlier_probability);
  odo.read("slip_outlier_scale", config.odometry.slip_outlier_scale);
  odo.read("radius_error_std", config.odometry.radius_error_std);
  odo.read("steering_offset_std", config.odometry.steering_offset_std_rad);
  if (odo.has("radius_error")) {
    config.odometry.radius_error = odo.numbers("radius_error");
  }
  if (odo.has("steering_offset_error")) {
    config.odometry.steering_offset_error_rad = odo.numbers("steering_offset_error");
  }
  const MapReader steer = r.map("steering");
  steer.requireOnly({"bandwidth", "max_rate", "deadband"});
  steer.read("bandwidth", config.steering.bandwidth_radps);
  steer.read("max_rate", config.steering.max_rate_radps);
  steer.read("deadband", config.steering.deadband_rad);
  const MapReader floor = r.map("floor");
  floor.requireOnly({"longitudinal_stiffness", "lateral_stiffness"});
  floor.read("longitudinal_stiffness", config.floor.longitudinal_stiffness);
  floor.read("lateral_stiffness", config.floor.lateral_stiffness);
  const MapReader gyro = r.map("gyro");
  gyro.requireOnly({"scale", "drift", "time_variance", "rate_variance", "scale_asymmetry",
                    "drift_instability", "drift_correlation_time"});
  gyro.read("drift_instability", config.gyro.drift_instability_radps);
  gyro.read("drift_correlation_time", config.gyro.drift_correlation_time_s);
  gyro.read("scale", config.gyro.scale);
  gyro.read("drift", config.gyro.drift_radps);
  gyro.read("time_variance", config.gyro.time_variance_rad2_per_s);
  gyro.read("rate_variance", config.gyro.rate_variance_rad2_per_rad);
  gyro.read("scale_asymmetry", config.gyro.scale_asymmetry);
  const MapReader tracker = r.map("tracker");
  tracker.requireOnly({"rate", "delay", "noise_std", "noise_correlation", "survey_duration",
                       "grid_x", "grid_y", "distortion", "noise_correlation_time", "delay_jitter",
                       "survey_placement_std"});
  tracker.read("rate", config.tracker.rate_hz);
  tracker.read("delay", config.tracker.delay_s);
  tracker.read("noise_std", config.tracker.noise_std_m);
  tracker.read("noise_correlation", config.tracker.noise_correlation);
  tracker.read("noise_correlation_time", config.tracker.noise_correlation_time_s);
  tracker.read("delay_jitter", config.tracker.delay_jitter_std_s);
  tracker.read("survey_duration", config.tracker.survey_duration_s);
  tracker.read("survey_placement_std", config.tracker.survey_placement_std_m);
  if (tracker.has("grid_x")) {
    config.tracker.grid_xs = tracker.numbers("grid_x");
  }
  if (tracker.has("grid_y")) {
    config.tracker.grid_ys = tracker.numbers("grid_y");
  }
  readStereoTruth(r.map("stereo"), config.stereo);
  const MapReader distortion = tracker.map("distortion");
  distortion.requireOnly({"scale_error", "rotation", "source_scale", "sources"});
  distortion.read("scale_error", config.tracker.distortion.scale_error);
  distortion.read("rotation", config.tracker.distortion.rotation_rad);
  distortion.read("source_scale", config.tracker.distortion.source_scale);
  readDistortionSources(distortion, config.tracker.distortion);
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(source, "(simulator)", e.what());
  }
  return config;
}

namespace {

YAML::Node distortionSourcesToYaml(const TrackerDistortion& field) {
  if (field.sources_from_seed) {
    return YAML::Node("seed");
  }
  YAML::Node list(YAML::NodeType::Sequence);
  for (const DistortionSource& source : field.sources) {
    YAML::Node entry;
    entry["centre"] = std::vector<double>{source.centre_m.x(), source.centre_m.y()};
    entry["centre"].SetStyle(YAML::EmitterStyle::Flow);
    entry["amplitude"] = std::vector<double>{source.amplitude_m.x(), source.amplitude_m.y()};
    entry["amplitude"].SetStyle(YAML::EmitterStyle::Flow);
    entry["width"] = source.width_m;
    list.push_back(entry);
  }
  return list;
}

}  // namespace

YAML::Node simulatorConfigToYaml(const SimulatorConfig& config) {
  YAML::Node node;
  node["platform"] = platformToYaml(config.platform);
  node["rate"] = config.odometry_rate_hz;
  node["substeps"] = config.substeps;
  node["odometry"]["variance_basis"] = config.odometry.variance_basis_m2_per_m;
  node["odometry"]["slip_correlation"] = config.odometry.slip_correlation;
  node["odometry"]["slip_outlier_probability"] = config.odometry.slip_outlier_probability;
  node["odometry"]["slip_outlier_scale"] = config.odometry.slip_outlier_scale;
  node["odometry"]["radius_error_std"] = config.odometry.radius_error_std;
  node["odometry"]["steering_offset_std"] = config.odometry.steering_offset_std_rad;
  node["odometry"]["radius_error"] = config.odometry.radius_error;
  node["odometry"]["radius_error"].SetStyle(YAML::EmitterStyle::Flow);
  node["odometry"]["steering_offset_error"] = config.odometry.steering_offset_error_rad;
  node["odometry"]["steering_offset_error"].SetStyle(YAML::EmitterStyle::Flow);
  node["steering"]["bandwidth"] = config.steering.bandwidth_radps;
  node["steering"]["max_rate"] = config.steering.max_rate_radps;
  node["steering"]["deadband"] = config.steering.deadband_rad;
  node["floor"]["longitudinal_stiffness"] = config.floor.longitudinal_stiffness;
  node["floor"]["lateral_stiffness"] = config.floor.lateral_stiffness;
  if (config.simulate_gyro) {
    node["gyro"]["scale"] = config.gyro.scale;
    node["gyro"]["drift"] = config.gyro.drift_radps;
    node["gyro"]["time_variance"] = config.gyro.time_variance_rad2_per_s;
    node["gyro"]["rate_variance"] = config.gyro.rate_variance_rad2_per_rad;
    node["gyro"]["scale_asymmetry"] = config.gyro.scale_asymmetry;
    node["gyro"]["drift_instability"] = config.gyro.drift_instability_radps;
    node["gyro"]["drift_correlation_time"] = config.gyro.drift_correlation_time_s;
  }
  if (config.simulate_stereo) {
    node["stereo"] = stereoTruthToYaml(config.stereo);
  }
  if (config.simulate_tracker) {
    node["tracker"]["rate"] = config.tracker.rate_hz;
    node["tracker"]["delay"] = config.tracker.delay_s;
    node["tracker"]["noise_std"] = config.tracker.noise_std_m;
    node["tracker"]["noise_correlation"] = config.tracker.noise_correlation;
    node["tracker"]["noise_correlation_time"] = config.tracker.noise_correlation_time_s;
    node["tracker"]["delay_jitter"] = config.tracker.delay_jitter_std_s;
    node["tracker"]["survey_duration"] = config.tracker.survey_duration_s;
    node["tracker"]["survey_placement_std"] = config.tracker.survey_placement_std_m;
    node["tracker"]["grid_x"] = config.tracker.grid_xs;
    node["tracker"]["grid_x"].SetStyle(YAML::EmitterStyle::Flow);
    node["tracker"]["grid_y"] = config.tracker.grid_ys;
    node["tracker"]["grid_y"].SetStyle(YAML::EmitterStyle::Flow);
    node["tracker"]["distortion"]["scale_error"] = config.tracker.distortion.scale_error;
    node["tracker"]["distortion"]["rotation"] = config.tracker.distortion.rotation_rad;
    node["tracker"]["distortion"]["source_scale"] = config.tracker.distortion.source_scale;
    node["tracker"]["distortion"]["sources"] = distortionSourcesToYaml(config.tracker.distortion);
  }
  return node;
}

void applyTwistSection(const EstimatorConfig& config, TwistParameters& into) {
  if (config.twist_section.IsMap()) {
    twistParametersFromYaml(config.twist_section, config.source, into);
  }
}

void applyStereoSection(const EstimatorConfig& config, StereoCamera& into) {
  if (config.stereo_section.IsMap()) {
    StereoSettings ignored;  // read when the config was
    stereoCameraFromYaml(config.stereo_section, config.source, into, &ignored);
  }
}

void applyLandmarkSensorSection(const EstimatorConfig& config, RangeBearingSensor& into) {
  if (config.landmark_sensor_section.IsMap()) {
    rangeBearingSensorFromYaml(config.landmark_sensor_section, config.source, into);
  }
}

namespace {

/// A number that must be > 0 (a plausibility limit, a recovery time or bound).
void readPositive(const MapReader& r, const char* key, double& value, const char* unit) {
  r.read(key, value);
  if (r.has(key) && !(value > 0.0)) {
    r.fail(key, std::string("must be > 0 ") + unit);
  }
}

/// The same for a value that may be 0 (a std, a random walk): finite and >= 0.
void readNonNegative(const MapReader& r, const char* key, double& value, const char* unit) {
  r.read(key, value);
  if (r.has(key) && !(value >= 0.0 && std::isfinite(value))) {
    r.fail(key, std::string("must be finite and >= 0 ") + unit);
  }
}

/// The plausibility limits in the odometry, gyro and tracker sections, and the `recovery`
/// section (docs/reliability.md, "Faults and recovery").
void readLimitsAndRecovery(const MapReader& root, FusionSettings& f) {
  const MapReader odo = root.map("odometry");
  readPositive(odo, "max_wheel_speed", f.limits.max_wheel_speed_mps, "[m/s]");
  readPositive(odo, "max_steering_rate", f.limits.max_steering_rate_radps, "[rad/s]");
  const MapReader gyro = root.map("gyro");
  readPositive(gyro, "range", f.limits.gyro_range_radps, "[rad/s]");
  readPositive(gyro, "max_gap", f.gyro_max_gap_s, "[s]");
  const MapReader tracker = root.map("tracker");
  if (tracker.has("working_area")) {
    const std::vector<double> a = tracker.numbers("working_area", 4);
    if (!(a[0] < a[2] && a[1] < a[3])) {
      tracker.fail("working_area", "expected [x_min, y_min, x_max, y_max] with min < max [m]");
    }
    f.limits.tracker_area_min = {a[0], a[1]};
    f.limits.tracker_area_max = {a[2], a[3]};
  }
  const MapReader recovery = root.map("recovery");
  recovery.requireOnly(
      {"max_gap", "max_gated", "min_gated", "window", "max_position_std", "max_heading_std"});
  if (recovery.has("max_gap")) {
    double gap = 0.0;
    readPositive(recovery, "max_gap", gap, "[s]");
    f.recovery.max_gap_s = gap;
  }
  recovery.read("max_gated", f.recovery.max_gated_s);
  if (!(f.recovery.max_gated_s >= 0.0)) {
    recovery.fail("max_gated", "must be >= 0 [s]");
  }
  recovery.read("min_gated", f.recovery.min_gated);
  if (f.recovery.min_gated < 1) {
    recovery.fail("min_gated", "must be >= 1");
  }
  readPositive(recovery, "window", f.recovery.window_s, "[s]");
  readPositive(recovery, "max_position_std", f.recovery.max_position_std_m, "[m]");
  readPositive(recovery, "max_heading_std", f.recovery.max_heading_std_rad, "[rad]");
}

}  // namespace

EstimatorConfig estimatorConfigFromYaml(const YAML::Node& root, const std::string& source) {
  const MapReader r(root, source, "");
  r.requireOnly({"platform", "kinematics", "odometry", "initial_pose", "initial_covariance", "gyro",
                 "tracker", "absolute", "twist", "landmark_sensor", "stereo", "recovery"});
  EstimatorConfig config;
  config.source = source;
  if (r.has("stereo")) {
    StereoCamera checked;
    stereoCameraFromYaml(r.child("stereo"), source, checked, &config.fusion.stereo);
    config.stereo_section = YAML::Clone(r.child("stereo"));
  }
  if (r.has("twist")) {
    TwistParameters checked;  // its errors now, when the file is read
    twistParametersFromYaml(r.child("twist"), source, checked);
    config.twist_section = YAML::Clone(r.child("twist"));
  }
  if (r.has("landmark_sensor")) {
    RangeBearingSensor checked;
    rangeBearingSensorFromYaml(r.child("landmark_sensor"), source, checked);
    config.landmark_sensor_section = YAML::Clone(r.child("landmark_sensor"));
  }
  FusionSettings& f = config.fusion;
  const MapReader gyro = r.map("gyro");
  gyro.requireOnly({"scale", "drift", "drift_std", "time_variance", "rate_variance",
                    "drift_from_standstill", "min_standstill", "max_wait", "max_gap", "range",
                    "drift_random_walk"});
  readNonNegative(gyro, "drift_random_walk", f.absolute.drift_random_walk, "[rad/s/sqrt(s)]");
  gyro.read("scale", f.gyro.scale);
  gyro.read("drift", f.gyro.drift_radps);
  gyro.read("drift_std", f.gyro.drift_std_radps);
  gyro.read("time_variance", f.gyro.time_variance_rad2_per_s);
  gyro.read("rate_variance", f.gyro.rate_variance_rad2_per_rad);
  gyro.read("drift_from_standstill", f.drift_from_standstill);
  gyro.read("min_standstill", f.min_standstill_s);
  gyro.read("max_wait", f.gyro_max_wait_s);
  if (!(f.gyro.scale > 0.0) || f.gyro.time_variance_rad2_per_s < 0.0 ||
      f.gyro.rate_variance_rad2_per_rad < 0.0) {
    gyro.failHere("scale must be > 0 and variances >= 0");
  }
  if (!(f.gyro.drift_std_radps >= 0.0)) {
    gyro.fail("drift_std", "must be >= 0 [rad/s]");
  }
  const MapReader tracker = r.map("tracker");
  tracker.requireOnly({"delay", "delay_compensation", "rate", "systematic_std", "uncalibrated_std",
                       "lever_arm", "max_lead", "calibration", "residual_correlated",
                       "residual_length", "residual_shape", "working_area", "delay_std",
                       "delay_jitter", "delay_random_walk", "noise_correlation_time"});
  readNonNegative(tracker, "delay_std", f.tracker_delay_std_s, "[s]");
  readNonNegative(tracker, "delay_jitter", f.tracker_delay_jitter_std_s, "[s]");
  readNonNegative(tracker, "delay_random_walk", f.absolute.delay_random_walk, "[s/sqrt(s)]");
  if (tracker.has("noise_correlation_time")) {
    double T = 0.0;
    readNonNegative(tracker, "noise_correlation_time", T, "[s]");
    f.tracker_noise_correlation_time_s = T;
  }
  if (tracker.has("residual_shape")) {
    std::string shape;
    tracker.read("residual_shape", shape);
    if (shape != "interpolation" && shape != "uniform") {
      tracker.fail("residual_shape",
                   "expected interpolation or uniform, got '" + printable(shape) + "'");
    }
    config.tracker_residual_shape =
        shape == "uniform" ? ResidualShape::kUniform : ResidualShape::kInterpolation;
  }
  tracker.read("residual_correlated", f.tracker_residual_correlated);
  tracker.read("residual_length", f.tracker_residual_length_m);
  if (!(f.tracker_residual_length_m > 0.0)) {
    tracker.fail("residual_length", "must be > 0 [m]");
  }
  if (tracker.has("calibration")) {
    const YAML::Node table = root["tracker"]["calibration"];
    config.tracker_calibration =
        table.IsScalar() ? readTrackerCalibration(table.as<std::string>())
                         : trackerCalibrationFromYaml(table, source + ": tracker.calibration");
  }
  tracker.read("delay", f.tracker_delay_s);
  tracker.read("delay_compensation", f.delay_compensation);
  if (tracker.has("rate")) {
    double rate = 0.0;
    tracker.read("rate", rate);
    if (!(rate > 0.0)) {
      tracker.fail("rate", "must be > 0 [Hz]");
    }
    f.tracker_min_interval_s = 1.0 / rate;
  }
  if (tracker.has("systematic_std")) {
    double std_m = 0.0;
    tracker.read("systematic_std", std_m);
    if (!(std_m >= 0.0)) {
      tracker.fail("systematic_std", "must be >= 0 [m]");
    }
    config.tracker_systematic_std_m = std_m;
  }
  tracker.read("uncalibrated_std", f.uncalibrated_std_m);
  tracker.read("max_lead", f.max_lead_s);
  if (tracker.has("lever_arm")) {
    const std::vector<double> l = tracker.numbers("lever_arm", 2);
    f.tracker_lever_arm = {l[0], l[1]};
  }
  const MapReader absolute = r.map("absolute");
  absolute.requireOnly({"max_acceleration", "gate_probability", "history_steps"});
  if (absolute.has("max_acceleration")) {
    const std::vector<double> a = absolute.numbers("max_acceleration", 3);
    f.absolute.max_acceleration = {a[0], a[1], a[2]};
  }
  absolute.read("gate_probability", f.absolute.gate_probability);
  if (!(f.absolute.gate_probability > 0.0 && f.absolute.gate_probability < 1.0)) {
    absolute.fail("gate_probability", "must be in (0, 1)");
  }
  int history = static_cast<int>(f.absolute.history_steps);
  absolute.read("history_steps", history);
  if (history < 2 || history > 100000) {
    absolute.fail("history_steps", "must be within 2..100000");
  }
  f.absolute.history_steps = static_cast<std::size_t>(history);
  if (r.has("platform")) {
    config.platform = platformFromYaml(r.child("platform"), source);
  }
  if (r.has("kinematics")) {
    const std::string text = r.get<std::string>("kinematics");
    try {
      config.kinematics = parseKinematicsMethod(text);
    } catch (const std::invalid_argument& e) {
      r.fail("kinematics", e.what());
    }
  }
  const MapReader odo = r.map("odometry");
  odo.requireOnly({"variance_basis", "wheel_correlation", "max_misalignment", "fighting_slip",
                   "max_wheel_speed", "max_steering_rate"});
  odo.read("wheel_correlation", config.odometry.wheel_correlation);
  if (odo.has("max_misalignment")) {
    double max_misalignment = 0.0;
    odo.read("max_misalignment", max_misalignment);
    f.max_wheel_misalignment_rad = max_misalignment;
  }
  if (!(f.max_wheel_misalignment_rad.value_or(0.0) >= 0.0)) {
    odo.fail("max_misalignment", "must be >= 0 [rad]");
  }
  odo.read("fighting_slip", f.fighting_slip_factor);
  if (!(f.fighting_slip_factor >= 0.0)) {
    odo.fail("fighting_slip", "must be >= 0");
  }
  odo.read("variance_basis", config.odometry.variance_basis_m2_per_m);
  if (config.odometry.variance_basis_m2_per_m < 0.0) {
    odo.fail("variance_basis", "must be >= 0");
  }
  readLimitsAndRecovery(r, f);
  if (r.has("initial_pose")) {
    const std::vector<double> p = r.numbers("initial_pose", 3);
    config.initial_pose = Pose2(p[0], p[1], p[2]);
  }
  if (r.has("initial_covariance")) {
    const std::vector<double> d = r.numbers("initial_covariance", 3);
    if (*std::min_element(d.begin(), d.end()) < 0.0) {
      r.fail("initial_covariance", "variances must be >= 0");
    }
    config.initial_covariance = Eigen::Vector3d(d[0], d[1], d[2]).asDiagonal();
  }
  return config;
}

void applySet(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set", assignment, "expected PATH=VALUE");
  }
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError("--set", path, std::string("value is not valid YAML: ") + e.what());
  }
  std::vector<std::string> keys;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    keys.push_back(path.substr(start, dot - start));
    if (keys.back().empty()) {
      throw ConfigError("--set", path, "empty path component");
    }
    if (dot == std::string::npos) {
      break;
    }
    start = dot + 1;
  }
  // Build {k1: {k2: ... {kn: value}}} from the inside out. yaml-cpp nodes are handles whose
  // operator= writes through, so rebind with reset().
  YAML::Node overlay = value;
  for (std::size_t i = keys.size(); i-- > 0;) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[keys[i]] = overlay;
    overlay.reset(parent);
  }
  mergeYaml(root, overlay);
}

void mergeYaml(YAML::Node& base, const YAML::Node& overlay) {
  if (!overlay.IsMap() || !base.IsMap()) {
    base = overlay;
    return;
  }
  for (const auto& entry : overlay) {
    if (!entry.first.IsScalar()) {
      // Not a key name (YAML's "? [a, b]"): kept, for the config's reader to reject by place.
      base[entry.first] = YAML::Clone(entry.second);
      continue;
    }
    const std::string key = entry.first.Scalar();
    if (base[key] && base[key].IsMap() && entry.second.IsMap()) {
      YAML::Node child = base[key];
      mergeYaml(child, entry.second);
    } else {
      base[key] = YAML::Clone(entry.second);
    }
  }
}

}  // namespace omniloc::io
