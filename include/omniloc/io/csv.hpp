#pragma once
// Plain numeric CSV: a header line of column names, then rows of numbers.

#include <string>
#include <string_view>
#include <vector>

namespace omniloc::io {

/// A numeric table as read from a file. Values may be NaN or infinite when the file says so
/// ("nan", "inf"); anything that is not a number is an InputError.
struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  int header_line = 0;  ///< 1-based file line of the header (after any comments and blanks)
  std::vector<std::vector<double>> rows;
  std::vector<int> line_numbers;  ///< 1-based file line of each row
};

/// Reads a CSV file. Blank lines and lines starting with '#' are skipped. Throws InputError
/// for a missing file, a missing header, a row with too few or too many fields, or a field that
/// is not a number.
CsvTable readCsv(const std::string& path);

/// The text without leading and trailing blanks (spaces, tabs, carriage returns).
std::string trim(std::string_view text);

/// The comma-separated fields of a line, each trimmed (an empty line is one empty field).
std::vector<std::string> splitFields(const std::string& line);

/// A line that holds no data: blank, or a '#' comment.
bool blankOrComment(const std::string& line);

/// Removes the UTF-8 byte-order mark (EF BB BF) that some editors write at the start of a text
/// file. Readers call it on a file's first line only: elsewhere the bytes are data.
void skipByteOrderMark(std::string& first_line);

/// Hands the table's row line numbers to a reader's optional `line_numbers` output.
void keepLines(const CsvTable& table, std::vector<int>* line_numbers);

/// Throws InputError (at the header's line) unless `header` is exactly `expected`.
void requireColumns(const std::string& path, int header_line,
                    const std::vector<std::string>& header,
                    const std::vector<std::string>& expected);
/// requireColumns on a table's header.
void requireHeader(const CsvTable& table, const std::vector<std::string>& expected);

/// Throws InputError at the first row whose time column does not increase. Rows with a
/// non-finite time are skipped here (they are rejected later, and counted).
void requireIncreasingTime(const CsvTable& table, int time_column = 0);

/// Shortest text that reads back as the same double.
std::string formatNumber(double value);
/// Text for people to read, in messages and reports: four significant digits (%.4g). Files
/// keep formatNumber's every digit.
std::string formatForReading(double value);

/// Writes text to a file atomically: into FILE.tmp, then renamed over FILE, so a failure never
/// leaves a half-written file. Throws std::runtime_error naming the file on failure.
void writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace omniloc::io
