#include "omniloc/io/tracker_calibration_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"
#include "omniloc/io/yaml_file.hpp"

namespace omniloc::io {

namespace {

/// The numbers of the list `list` (`size` of them unless 0) of the table `root`, named `key`
/// at `line` in messages.
std::vector<double> listOfNumbers(const YAML::Node& root, const YAML::Node& list,
                                  const std::string& path, const std::string& key, int line,
                                  std::size_t size = 0) {
  if (!list || !list.IsSequence() || (size != 0 && list.size() != size)) {
    throw ConfigError(path, line, key,
                      size ? "expected a list of " + std::to_string(size) + " numbers"
                           : std::string("expected a list of numbers"));
  }
  std::vector<double> out;
  out.reserve(list.size());
  for (const YAML::Node& v : list) {
    try {
      out.push_back(v.as<double>());
    } catch (const YAML::Exception&) {
      throw ConfigError(path, yamlLine(root, v), key, "expected numbers");
    }
  }
  return out;
}

std::vector<double> numbers(const YAML::Node& root, const std::string& path, const char* key,
                            std::size_t size = 0) {
  return listOfNumbers(root, root[key], path, key, yamlKeyLine(root, key), size);
}

std::optional<double> optionalNumber(const YAML::Node& root, const std::string& path,
                                     const char* key) {
  if (!root[key]) {
    return std::nullopt;
  }
  try {
    return root[key].as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(path, yamlKeyLine(root, key), key, "expected a number");
  }
}

YAML::Node flow(const std::vector<double>& values) {
  YAML::Node n;
  for (double v : values) {
    n.push_back(v);
  }
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

}  // namespace

TrackerCalibrationFile readTrackerCalibration(const std::string& path) {
  return trackerCalibrationFromYaml(loadYamlFile(path), path);
}

TrackerCalibrationFile trackerCalibrationFromYaml(const YAML::Node& root, const std::string& path) {
  if (!root.IsMap()) {
    throw ConfigError(path, yamlLine(root, root), "(table)",
                      "expected a mapping with xs, ys, measured, covariance");
  }
  for (const auto& entry : root) {
    // A list or mapping as a key (YAML's "? [a, b]"): as<std::string> would throw yaml-cpp's
    // own exception.
    if (!entry.first.IsScalar()) {
      throw ConfigError(path, yamlLine(root, entry.first), "(table)",
                        "a key must be a name, not a list or mapping");
    }
    const std::string key = entry.first.Scalar();
    if (key != "format_version" && key != "xs" && key != "ys" && key != "measured" &&
        key != "covariance" && key != "residual_std" && key != "rms_raw" &&
        key != "rms_corrected" && key != "interpolation" && key != "readings" &&
        key != "placement_std" && key != "noise_correlation_time") {
      throw ConfigError(path, yamlLine(root, entry.first), key,
                        "unknown key (known: format_version, xs, ys, measured, covariance, "
                        "readings, interpolation, residual_std, placement_std, "
                        "noise_correlation_time, rms_raw, rms_corrected)");
    }
  }
  TrackerCalibrationFile file;
  file.grid.xs = numbers(root, path, "xs");
  file.grid.ys = numbers(root, path, "ys");
  const YAML::Node measured = root["measured"];
  const YAML::Node covariance = root["covariance"];
  if (!measured || !measured.IsSequence() || !covariance || !covariance.IsSequence()) {
    const char* key = measured && measured.IsSequence() ? "covariance" : "measured";
    throw ConfigError(path, yamlKeyLine(root, key), key,
                      "expected lists 'measured' and 'covariance'");
  }
  // Each row read where it is: copying it into a node of its own (as this did) makes yaml-cpp
  // merge the two documents' memory, once per row, which made the table's read quadratic.
  std::size_t k = 0;
  for (const YAML::Node& row : measured) {
    const std::vector<double> m = listOfNumbers(
        root, row, path, "measured[" + std::to_string(k) + "]", yamlLine(root, row), 2);
    ++k;
    file.grid.measured.emplace_back(m[0], m[1]);
  }
  k = 0;
  for (const YAML::Node& row : covariance) {
    const std::vector<double> c = listOfNumbers(
        root, row, path, "covariance[" + std::to_string(k) + "]", yamlLine(root, row), 3);
    ++k;
    Eigen::Matrix2d C;
    C << c[0], c[1], c[1], c[2];
    file.grid.covariance.push_back(C);
  }
  if (const YAML::Node mode = root["interpolation"]) {
    const std::string text = mode.IsScalar() ? mode.Scalar() : std::string();
    if (text != "bilinear" && text != "curvature") {
      throw ConfigError(path, yamlKeyLine(root, "interpolation"), "interpolation",
                        "expected bilinear or curvature, got '" + printable(text) + "'");
    }
    file.interpolation = text == "curvature" ? TrackerInterpolation::kCurvatureCorrected
                                             : TrackerInterpolation::kBilinear;
  }
  if (root["readings"]) {
    for (const double count : numbers(root, path, "readings")) {
      if (!(count >= 1.0) || count != std::floor(count) || count > 1e9) {
        throw ConfigError(path, yamlKeyLine(root, "readings"), "readings",
                          "expected whole numbers >= 1");
      }
      file.grid.readings.push_back(static_cast<int>(count));
    }
  }
  file.residual_std_m = optionalNumber(root, path, "residual_std");
  if (file.residual_std_m &&
      !(std::isfinite(*file.residual_std_m) && *file.residual_std_m >= 0.0)) {
    throw ConfigError(path, yamlKeyLine(root, "residual_std"), "residual_std",
                      "expected a finite number >= 0");
  }
  file.placement_std_m = optionalNumber(root, path, "placement_std").value_or(0.0);
  if (!(std::isfinite(file.placement_std_m) && file.placement_std_m >= 0.0)) {
    throw ConfigError(path, yamlKeyLine(root, "placement_std"), "placement_std",
                      "expected a finite number >= 0");
  }
  file.noise_correlation_time_s =
      optionalNumber(root, path, "noise_correlation_time").value_or(0.0);
  if (!(std::isfinite(file.noise_correlation_time_s) && file.noise_correlation_time_s >= 0.0)) {
    throw ConfigError(path, yamlKeyLine(root, "noise_correlation_time"), "noise_correlation_time",
                      "expected a finite number >= 0 [s]");
  }
  file.rms_raw_m = optionalNumber(root, path, "rms_raw");
  file.rms_corrected_m = optionalNumber(root, path, "rms_corrected");
  try {
    file.grid.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path, "(grid)", e.what());
  }
  return file;
}

YAML::Node trackerCalibrationToYaml(const TrackerSurveyCalibration& calibration) {
  YAML::Node node;
  node["format_version"] = 1;
  node["xs"] = flow(calibration.grid.xs);
  node["ys"] = flow(calibration.grid.ys);
  node["interpolation"] = calibration.interpolation == TrackerInterpolation::kCurvatureCorrected
                              ? "curvature"
                              : "bilinear";
  for (const Eigen::Vector2d& m : calibration.grid.measured) {
    node["measured"].push_back(flow({m.x(), m.y()}));
  }
  for (const Eigen::Matrix2d& c : calibration.grid.covariance) {
    node["covariance"].push_back(flow({c(0, 0), c(0, 1), c(1, 1)}));
  }
  if (!calibration.grid.readings.empty()) {
    node["readings"] = flow(
        std::vector<double>(calibration.grid.readings.begin(), calibration.grid.readings.end()));
  }
  if (!calibration.check_residuals.empty()) {
    node["residual_std"] = calibration.residual_std_m;
    node["rms_corrected"] = calibration.rms_corrected_m;
  }
  node["placement_std"] = calibration.placement_std_m;
  node["noise_correlation_time"] = calibration.noise_correlation_time_s;
  node["rms_raw"] = calibration.rms_raw_m;
  return node;
}

void writeTrackerCalibration(const std::string& path, const TrackerSurveyCalibration& calibration) {
  YAML::Emitter out;
  out << YAML::Comment("omniloc tracker calibration table; covariance rows: cxx, cxy, cyy [m^2]")
      << trackerCalibrationToYaml(calibration);
  writeFileAtomically(path, std::string(out.c_str()) + "\n");
}

}  // namespace omniloc::io
