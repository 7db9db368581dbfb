#pragma once
// Conversions between Python values and what the omniloc libraries take: YAML trees for
// configuration, (N, k) numpy arrays for sample streams, dicts for counters and estimates, and
// the keywords' spelling of the option messages. Binding code only, shared by every *_bindings.cpp.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/experiments/run_options.hpp"
#include "omniloc/geometry/pose2.hpp"

namespace omniloc::python {

namespace py = pybind11;

/// A C-contiguous array of doubles (the form every stream is read from).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A Python value as YAML: dict -> map, list/tuple/ndarray -> sequence, str -> scalar, numbers
/// written so that they read back as the same double (io::yamlNumber), bool -> true/false,
/// None -> null. `where` names the value in a TypeError.
YAML::Node toYaml(const py::handle& value, const std::string& where);

/// A YAML tree as Python: map -> dict, sequence -> list, and a plain scalar as None, bool, int,
/// float (.inf/.nan included) or str, as YAML 1.2's core schema reads it; a quoted scalar is a
/// str.
py::object fromYaml(const YAML::Node& node);

/// An estimator or simulator config: None (no keys), a dict, a path to a YAML file (str or
/// os.PathLike), or a list of those merged in order, later keys winning (as `estimate --config`
/// given more than once). `source` receives the names used in error messages.
YAML::Node configTree(const py::handle& config, std::string& source);

/// A str or os.PathLike as a path string; TypeError naming `what` otherwise.
std::string pathString(const py::handle& value, const std::string& what);

/// `value` as an (N, columns) array of doubles (a list of rows is converted; an empty sequence
/// is (0, columns)). ValueError naming `name` and the expected layout otherwise.
DoubleArray table(const py::handle& value, const std::string& name,
                  const std::vector<std::string>& columns);

/// Throws ValueError at the first row whose finite time does not increase (or, with
/// allow_equal, decrease) as the CSV readers do for odometry.csv and twist.csv.
void requireIncreasingTime(const DoubleArray& rows, const std::string& name,
                           const std::string& column, bool allow_equal);

/// With strict: ValueError at the first non-finite value (the CLI's --strict); `checked`
/// says which columns count (all when empty).
void rejectNonFinite(const DoubleArray& rows, const std::string& name,
                     const std::vector<std::string>& columns,
                     const std::vector<bool>& checked = {});

/// A column value that must be an integer (ids, frame numbers); ValueError otherwise.
std::int64_t integerField(double value, const std::string& name, py::ssize_t row,
                          const std::string& column);

/// (x, y, psi) from a sequence of three finite numbers; ValueError naming `name` otherwise.
Pose2 poseArgument(const py::handle& value, const std::string& name);

/// Arrays handed to Python: (n,), (n, k) and (n, 3, 3), filled by the caller.
py::array_t<double> newArray(std::vector<py::ssize_t> shape);
py::array_t<double> poseArray(const Pose2& pose);
py::array_t<double> matrixArray(const Eigen::Matrix3d& m);

/// A str, or a finite number (int or float), for keyword arguments; TypeError / ValueError
/// naming `name` otherwise.
std::string stringArgument(const py::handle& value, const std::string& name);
double numberArgument(const py::handle& value, const std::string& name);

/// A sensor list, None (nullopt), "a,b" or a sequence of names, as the CLI's --sensors takes
/// it ("a,b": parseSensorList reads it, with the CLI's names and messages).
std::optional<std::string> sensorList(const py::handle& value, const char* what);

/// `value` as numpy converts it to an array of doubles (any shape); an empty handle when it
/// cannot.
DoubleArray floatArray(const py::handle& value);

/// Estimate rows as a dict t (N,), pose (N, 3), covariance (N, 3, 3): read_estimate's and
/// estimate()'s layout.
py::dict estimateRowsDict(const std::vector<EstimateRow>& rows);

bool contains(const std::vector<std::string>& list, const std::string& item);
std::string joined(const std::vector<std::string>& list, const std::string& separator);

/// The option messages of the library's builders (run_options.hpp) in the keywords' words:
/// `tracker_rate` for --tracker-rate, `landmark_filter` for --landmarks, a value quoted
/// (`scenario 'standstill'`), and the sensors taken from the inputs given, not from a run.
class KeywordSpelling : public OptionSpelling {
 public:
  std::string name(const std::string& option) const override;
  std::string withValue(const std::string& option, const std::string& value) const override;
  std::string missingSensor(const std::string& sensor,
                            const std::vector<std::string>& available) const override;
};

}  // namespace omniloc::python
