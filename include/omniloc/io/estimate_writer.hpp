#pragma once
// The estimate file written row by row as the estimator produces it (docs/run-format.md):
// omniloc's CSV with the covariance, or a TUM trajectory.

#include <cstddef>
#include <string>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/io/text_file_writer.hpp"

namespace omniloc::io {

enum class EstimateFormat { kCsv, kTum };

class EstimateWriter {
 public:
  /// Starts FILE (atomically: nothing replaces it until commit()). Throws std::runtime_error
  /// naming the file when it cannot be written.
  EstimateWriter(const std::string& path, EstimateFormat format);

  void write(const EstimateRow& row);
  std::size_t rows() const { return rows_; }
  /// Moves the finished file into place; without it the file is not written.
  void commit() { out_.commit(); }

 private:
  TextFileWriter out_;
  EstimateFormat format_;
  std::size_t rows_ = 0;
};

}  // namespace omniloc::io
