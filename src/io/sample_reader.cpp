#include "omniloc/io/sample_reader.hpp"

#include <cmath>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"

namespace omniloc::io {

namespace {

template <typename Sample>
struct FileLayout;

template <>
struct FileLayout<OdometrySample> {
  static constexpr bool kTimeIncreases = true;
  static std::vector<std::string> columns(int module_count) {
    return odometryColumns(module_count);
  }
  static void fill(const double* v, int module_count, OdometrySample& s) {
    s.t_s = v[0];
    s.module_count = module_count;
    for (int i = 0; i < module_count; ++i) {
      s.drive_rad[i] = v[1 + 2 * i];
      s.steer_rad[i] = v[2 + 2 * i];
    }
  }
};

template <>
struct FileLayout<TwistSample> {
  static constexpr bool kTimeIncreases = true;
  static std::vector<std::string> columns(int) { return {"t", "vx", "vy", "omega"}; }
  static void fill(const double* v, int, TwistSample& s) { s = {v[0], v[1], v[2], v[3]}; }
};

template <>
struct FileLayout<GyroSample> {
  static constexpr bool kTimeIncreases = false;  // the estimator rejects and counts
  static std::vector<std::string> columns(int) { return {"t", "rate"}; }
  static void fill(const double* v, int, GyroSample& s) { s = {v[0], v[1]}; }
};

template <>
struct FileLayout<TrackerSample> {
  static constexpr bool kTimeIncreases = false;
  static std::vector<std::string> columns(int) { return {"t", "x", "y"}; }
  static void fill(const double* v, int, TrackerSample& s) {
    s.t_s = v[0];
    s.p_raw = {v[1], v[2]};
  }
};

/// A well-formed header for another number of modules means the file and the platform disagree
/// (often a damaged run.yaml): say so, rather than point at the first column that differs.
void requireModuleCount(const CsvReader& csv, int module_count) {
  const int file_modules = static_cast<int>(csv.columns() - 1) / 2;
  if (file_modules >= 1 && file_modules != module_count &&
      csv.header() == odometryColumns(file_modules)) {
    throw InputError(csv.path(), csv.headerLine(), 0, "",
                     "the header has the columns of " + std::to_string(file_modules) +
                         " modules, but the platform (run.yaml's, or the config's) has " +
                         std::to_string(module_count));
  }
}

}  // namespace

std::vector<std::string> odometryColumns(int module_count) {
  std::vector<std::string> columns{"t"};
  for (int i = 1; i <= module_count; ++i) {
    columns.push_back("drive_" + std::to_string(i));
    columns.push_back("steer_" + std::to_string(i));
  }
  return columns;
}

template <typename Sample>
SampleReader<Sample>::SampleReader(const std::string& path, int module_count,
                                   SampleReaderOptions options)
    : csv_(path), module_count_(module_count), options_(options) {
  if constexpr (std::is_same_v<Sample, OdometrySample>) {
    requireModuleCount(csv_, module_count);
  }
  requireColumns(csv_.path(), csv_.headerLine(), csv_.header(),
                 FileLayout<Sample>::columns(module_count));
}

template <typename Sample>
bool SampleReader<Sample>::next(Sample& sample) {
  const std::span<double> row(values_.data(), csv_.columns());
  if (!csv_.next(row)) {
    return false;
  }
  checkRow();
  FileLayout<Sample>::fill(values_.data(), module_count_, sample);
  return true;
}

template <typename Sample>
void SampleReader<Sample>::checkRow() {
  if (options_.reject_non_finite) {
    for (std::size_t c = 0; c < csv_.columns(); ++c) {
      if (!std::isfinite(values_[c])) {
        throw InputError(csv_.path(), csv_.line(), static_cast<int>(c) + 1, csv_.header()[c],
                         "non-finite value (--strict)");
      }
    }
  }
  const double t = values_[0];
  if (FileLayout<Sample>::kTimeIncreases && std::isfinite(t)) {
    // Non-finite times are left to the estimator (rejected and counted).
    if (have_time_ && !(t > previous_time_)) {
      // Back before a row that led the one before it by more than the lead, and still after
      // that one: the previous row alone was out of line (a time glitch), and the rows go on
      // from this one.
      const bool after_glitch = before_lead_time_ && t < previous_time_ && t > *before_lead_time_;
      if (!after_glitch) {
        throw InputError(csv_.path(), csv_.line(), 1, csv_.header()[0],
                         "time " + formatNumber(t) + " does not increase (previous " +
                             formatNumber(previous_time_) + ")");
      }
      before_lead_time_.reset();
    } else {
      const std::optional<double>& lead = options_.time_glitch_lead_s;
      before_lead_time_ = have_time_ && lead && t - previous_time_ > *lead
                              ? std::optional<double>(previous_time_)
                              : std::nullopt;
    }
    previous_time_ = t;
    have_time_ = true;
  }
}

template <typename Sample>
std::vector<Sample> readAll(SampleReader<Sample>& reader, std::vector<int>* line_numbers) {
  std::vector<Sample> out;
  if (line_numbers != nullptr) {
    line_numbers->clear();
  }
  for (Sample s; reader.next(s);) {
    out.push_back(s);
    if (line_numbers != nullptr) {
      line_numbers->push_back(reader.line());
    }
  }
  return out;
}

#define OMNILOC_SAMPLE_READER(Sample)  \
  template class SampleReader<Sample>; \
  template std::vector<Sample> readAll(SampleReader<Sample>&, std::vector<int>*);
OMNILOC_SAMPLE_READER(OdometrySample)
OMNILOC_SAMPLE_READER(TwistSample)
OMNILOC_SAMPLE_READER(GyroSample)
OMNILOC_SAMPLE_READER(TrackerSample)
#undef OMNILOC_SAMPLE_READER

}  // namespace omniloc::io
