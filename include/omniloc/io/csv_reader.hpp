#pragma once
// Streams a numeric CSV file row by row, in bounded memory and without allocating per row.

#include <cstddef>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace omniloc::io {

/// A header line of column names, then rows of numbers (docs/run-format.md). A UTF-8 byte-order
/// mark, blank lines and lines starting with '#' are skipped. Values may be NaN or infinite when
/// the file says so ("nan", "inf"); anything else that is not a number is an InputError naming
/// the file, line, column and field. Memory is one buffer the size of the longest line (at
/// least 64 KiB), however long the file.
class CsvReader {
 public:
  /// Opens `path` and reads its header. Throws InputError for a missing or unreadable file and
  /// for a file without a header line.
  explicit CsvReader(std::string path);
  CsvReader(CsvReader&&) noexcept = default;
  CsvReader& operator=(CsvReader&&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t columns() const { return header_.size(); }
  int headerLine() const { return header_line_; }

  /// Reads the next data row into `values` (columns() numbers); false at the end of the file.
  /// Throws InputError for a row with too few or too many fields or a field that is not a
  /// number, and for a read error.
  bool next(std::span<double> values);
  /// 1-based file line of the row last read.
  int line() const { return line_; }

 private:
  bool nextLine(std::string_view& line);
  bool refill();
  void parseRow(std::string_view line, std::span<double> values) const;
  void parseRowCarefully(std::string_view line, std::span<double> values) const;
  double parseNumber(std::string_view text, int column_index) const;

  struct FileCloser {
    void operator()(std::FILE* file) const { std::fclose(file); }
  };

  std::string path_;
  /// Owned, so that a constructor that throws after opening (no header line) still closes it.
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  ///< first unread byte in buffer_
  std::size_t end_ = 0;    ///< one past the last valid byte
  bool eof_ = false;
  int line_ = 0;
  std::vector<std::string> header_;
  int header_line_ = 0;
};

}  // namespace omniloc::io
