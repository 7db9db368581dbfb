#include "convert.hpp"

#include <algorithm>
#include <cmath>
#include <regex>
#include <stdexcept>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/yaml_config.hpp"

namespace omniloc::python {

namespace {

bool isNull(const std::string& s) {
  return s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL";
}

std::optional<bool> asBool(const std::string& s) {
  if (s == "true" || s == "True" || s == "TRUE") {
    return true;
  }
  if (s == "false" || s == "False" || s == "FALSE") {
    return false;
  }
  return std::nullopt;
}

std::optional<double> asSpecialFloat(const std::string& s) {
  static const std::regex inf(R"([-+]?\.(inf|Inf|INF))");
  static const std::regex nan(R"(\.(nan|NaN|NAN))");
  if (std::regex_match(s, inf)) {
    return s.front() == '-' ? -HUGE_VAL : HUGE_VAL;
  }
  if (std::regex_match(s, nan)) {
    return std::nan("");
  }
  return std::nullopt;
}

}  // namespace

YAML::Node toYaml(const py::handle& value, const std::string& where) {
  if (value.is_none()) {
    return YAML::Node(YAML::NodeType::Null);
  }
  if (py::isinstance<py::bool_>(value)) {
    return YAML::Node(value.cast<bool>() ? "true" : "false");
  }
  if (py::isinstance<py::str>(value)) {
    return YAML::Node(value.cast<std::string>());
  }
  if (py::isinstance<py::int_>(value)) {
    return YAML::Node(py::str(value).cast<std::string>());
  }
  if (py::isinstance<py::float_>(value)) {
    return io::yamlNumber(value.cast<double>());
  }
  if (py::isinstance<py::array>(value)) {
    const py::array array = py::reinterpret_borrow<py::array>(value);
    return toYaml(array.attr(array.ndim() == 0 ? "item" : "tolist")(), where);
  }
  if (py::hasattr(value, "dtype") && py::hasattr(value, "item")) {  // a numpy scalar
    return toYaml(value.attr("item")(), where);
  }
  if (py::isinstance<py::dict>(value) ||
      py::isinstance(value, py::module_::import("collections.abc").attr("Mapping"))) {
    YAML::Node map(YAML::NodeType::Map);
    for (const py::handle key : value.attr("keys")()) {
      const std::string name = py::str(key).cast<std::string>();
      map[name] = toYaml(value[key], where + "." + name);
    }
    return map;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    YAML::Node sequence(YAML::NodeType::Sequence);
    std::size_t i = 0;
    for (const py::handle item : value) {
      sequence.push_back(toYaml(item, where + "[" + std::to_string(i++) + "]"));
    }
    sequence.SetStyle(YAML::EmitterStyle::Flow);
    return sequence;
  }
  throw py::type_error(where + ": cannot be written as YAML (a " +
                       py::str(value.get_type().attr("__name__")).cast<std::string>() +
                       "; expected dict, list, str, number, bool or None)");
}

py::object fromYaml(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return py::none();
    case YAML::NodeType::Sequence: {
      py::list list;
      for (const YAML::Node& item : node) {
        list.append(fromYaml(item));
      }
      return list;
    }
    case YAML::NodeType::Map: {
      py::dict dict;
      for (const auto& entry : node) {
        dict[py::str(entry.first.as<std::string>())] = fromYaml(entry.second);
      }
      return dict;
    }
    case YAML::NodeType::Scalar:
      break;
  }
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") {  // quoted: a string whatever it says
    return py::str(s);
  }
  if (isNull(s)) {
    return py::none();
  }
  if (const std::optional<bool> b = asBool(s)) {
    return py::bool_(*b);
  }
  static const std::regex integer(R"([-+]?[0-9]+)");
  static const std::regex number(R"([-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?)");
  if (std::regex_match(s, integer)) {
    return py::int_(py::str(s));
  }
  if (std::regex_match(s, number)) {
    return py::float_(py::str(s));  // Python's float(): correctly rounded
  }
  if (const std::optional<double> special = asSpecialFloat(s)) {
    return py::float_(*special);
  }
  return py::str(s);
}

std::string pathString(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) {
    return value.cast<std::string>();
  }
  if (py::hasattr(value, "__fspath__")) {
    return py::str(value.attr("__fspath__")()).cast<std::string>();
  }
  throw py::type_error(what + ": expected a path (str or os.PathLike)");
}

YAML::Node configTree(const py::handle& config, std::string& source) {
  YAML::Node merged(YAML::NodeType::Map);
  if (config.is_none()) {
    return merged;
  }
  const auto one = [&](const py::handle& item, const std::string& name) {
    YAML::Node tree;
    std::string label;
    if (py::isinstance<py::str>(item) || py::hasattr(item, "__fspath__")) {
      label = pathString(item, name);
      tree = io::loadYamlFile(label);
    } else if (py::isinstance<py::dict>(item) ||
               py::isinstance(item, py::module_::import("collections.abc").attr("Mapping"))) {
      label = name;
      tree = toYaml(item, name);
    } else {
      throw py::type_error(name + ": expected a dict, a YAML file's path, or a list of them");
    }
    if (!tree.IsNull()) {
      io::mergeYaml(merged, tree);
    }
    source += (source.empty() ? "" : " + ") + label;
  };
  if (py::isinstance<py::list>(config) || py::isinstance<py::tuple>(config)) {
    std::size_t i = 0;
    for (const py::handle item : config) {
      one(item, "config[" + std::to_string(i++) + "]");
    }
  } else {
    one(config, "config");
  }
  return merged;
}

namespace {

std::string shapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    text += (i ? ", " : "") + std::to_string(a.shape(i));
  }
  return text + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

DoubleArray table(const py::handle& value, const std::string& name,
                  const std::vector<std::string>& columns) {
  const auto k = static_cast<py::ssize_t>(columns.size());
  const std::string expected = "expected an array of shape (N, " + std::to_string(k) +
                               ") with columns " + joined(columns, ", ");
  py::object object = py::reinterpret_borrow<py::object>(value);
  if (!py::isinstance<py::array>(object)) {
    // A list of rows, or anything numpy can read; strings and ragged lists are refused below.
    try {
      object = py::module_::import("numpy").attr("asarray")(object);
    } catch (const py::error_already_set&) {
      throw py::value_error(name + ": " + expected + ", got a ragged or non-numeric sequence");
    }
  }
  const py::array array = py::reinterpret_borrow<py::array>(object);
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(name + ": " + expected + ", got an array of dtype " +
                          py::str(array.dtype()).cast<std::string>());
  }
  if ((array.ndim() == 1 || array.ndim() == 2) && array.shape(0) == 0) {
    return DoubleArray(std::vector<py::ssize_t>{0, k});  // no samples
  }
  if (array.ndim() != 2 || array.shape(1) != k) {
    throw py::value_error(name + ": " + expected + ", got shape " + shapeText(array));
  }
  return DoubleArray::ensure(array);
}

void requireIncreasingTime(const DoubleArray& rows, const std::string& name,
                           const std::string& column, bool allow_equal) {
  const auto r = rows.unchecked<2>();
  bool have_previous = false;
  double previous = 0.0;
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    const double t = r(i, 0);
    if (!std::isfinite(t)) {
      continue;  // kept: the estimator rejects and counts it
    }
    if (have_previous && (allow_equal ? t < previous : !(t > previous))) {
      throw py::value_error(name + ": row " + std::to_string(i) + ", column 0 (" + column +
                            "): time " + io::formatNumber(t) +
                            (allow_equal ? " goes back" : " does not increase") + " (previous " +
                            io::formatNumber(previous) + ")");
    }
    previous = t;
    have_previous = true;
  }
}

void rejectNonFinite(const DoubleArray& rows, const std::string& name,
                     const std::vector<std::string>& columns, const std::vector<bool>& checked) {
  const auto r = rows.unchecked<2>();
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    for (py::ssize_t c = 0; c < r.shape(1); ++c) {
      if (!checked.empty() && !checked[static_cast<std::size_t>(c)]) {
        continue;
      }
      if (!std::isfinite(r(i, c))) {
        throw py::value_error(name + ": row " + std::to_string(i) + ", column " +
                              std::to_string(c) + " (" + columns[static_cast<std::size_t>(c)] +
                              "): non-finite value (strict)");
      }
    }
  }
}

std::int64_t integerField(double value, const std::string& name, py::ssize_t row,
                          const std::string& column) {
  if (!std::isfinite(value) || value != std::round(value) || std::abs(value) > 9.0e15) {
    throw py::value_error(name + ": row " + std::to_string(row) + " (" + column + "): '" +
                          io::formatNumber(value) + "' is not an integer");
  }
  return static_cast<std::int64_t>(value);
}

Pose2 poseArgument(const py::handle& value, const std::string& name) {
  const DoubleArray a = floatArray(value);
  if (!a || a.ndim() != 1 || a.shape(0) != 3) {
    throw py::value_error(name + ": expected (x, y, psi), three numbers [m, m, rad]");
  }
  const double x = a.at(0);
  const double y = a.at(1);
  const double psi = a.at(2);
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(psi)) {
    throw py::value_error(name + ": (x, y, psi) must be finite");
  }
  return Pose2(x, y, psi);
}

py::array_t<double> newArray(std::vector<py::ssize_t> shape) {
  return py::array_t<double>(std::move(shape));
}

py::array_t<double> poseArray(const Pose2& pose) {
  py::array_t<double> a(3);
  auto m = a.mutable_unchecked<1>();
  m(0) = pose.x();
  m(1) = pose.y();
  m(2) = pose.heading();
  return a;
}

py::array_t<double> matrixArray(const Eigen::Matrix3d& p) {
  py::array_t<double> a({3, 3});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < 3; ++i) {
    for (py::ssize_t j = 0; j < 3; ++j) {
      m(i, j) = p(i, j);
    }
  }
  return a;
}

std::string stringArgument(const py::handle& value, const std::string& name) {
  if (!py::isinstance<py::str>(value)) {
    throw py::type_error(name + ": expected a str");
  }
  return value.cast<std::string>();
}

double numberArgument(const py::handle& value, const std::string& name) {
  if (py::isinstance<py::bool_>(value) || py::isinstance<py::str>(value) ||
      !py::hasattr(value, "__float__")) {
    throw py::type_error(name + ": expected a number");
  }
  const double v = py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
  if (!std::isfinite(v)) {
    throw py::value_error(name + ": must be a finite number");
  }
  return v;
}

std::optional<std::string> sensorList(const py::handle& value, const char* what) {
  if (value.is_none()) {
    return std::nullopt;
  }
  std::vector<std::string> names;
  if (py::isinstance<py::str>(value)) {
    std::string text = value.cast<std::string>();
    std::string item;
    for (const char c : text + ",") {
      if (c == ',') {
        if (!item.empty()) {
          names.push_back(io::trim(item));
        }
        item.clear();
      } else {
        item += c;
      }
    }
  } else {
    for (const py::handle item : value) {
      if (!py::isinstance<py::str>(item)) {
        throw py::type_error(std::string(what) + ": expected sensor names (str)");
      }
      names.push_back(item.cast<std::string>());
    }
  }
  return joined(names, ",");
}

DoubleArray floatArray(const py::handle& value) {
  return DoubleArray::ensure(py::module_::import("numpy").attr("asarray")(
      py::reinterpret_borrow<py::object>(value), "float64"));
}

py::dict estimateRowsDict(const std::vector<EstimateRow>& rows) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> t(n);
  py::array_t<double> pose({n, py::ssize_t{3}});
  py::array_t<double> covariance({n, py::ssize_t{3}, py::ssize_t{3}});
  auto tm = t.mutable_unchecked<1>();
  auto pm = pose.mutable_unchecked<2>();
  auto cm = covariance.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const EstimateRow& row = rows[static_cast<std::size_t>(i)];
    tm(i) = row.t_s;
    pm(i, 0) = row.T_world_platform.x();
    pm(i, 1) = row.T_world_platform.y();
    pm(i, 2) = row.T_world_platform.heading();
    for (py::ssize_t r = 0; r < 3; ++r) {
      for (py::ssize_t c = 0; c < 3; ++c) {
        cm(i, r, c) = row.covariance(r, c);
      }
    }
  }
  py::dict d;
  d["t"] = t;
  d["pose"] = pose;
  d["covariance"] = covariance;
  return d;
}

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string joined(const std::vector<std::string>& list, const std::string& separator) {
  std::string text;
  for (const std::string& s : list) {
    text += (text.empty() ? "" : separator) + s;
  }
  return text;
}

std::string KeywordSpelling::name(const std::string& option) const {
  if (option == "landmarks") {
    return "landmark_filter";  // `landmarks` is the map's keyword
  }
  std::string keyword = option;
  std::replace(keyword.begin(), keyword.end(), '-', '_');
  return keyword;
}

std::string KeywordSpelling::withValue(const std::string& option, const std::string& value) const {
  return name(option) + " '" + value + "'";
}

std::string KeywordSpelling::missingSensor(const std::string& sensor,
                                           const std::vector<std::string>& available) const {
  return "no '" + sensor + "' in the inputs (they have: " + joined(available, ", ") + ")";
}

}  // namespace omniloc::python
