#include "omniloc/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omniloc/io/csv_reader.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"
#include "omniloc/io/text_file_writer.hpp"

namespace omniloc::io {

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) {
    return {};
  }
  const auto last = text.find_last_not_of(" \t\r");
  return std::string(text.substr(first, last - first + 1));
}

bool blankOrComment(const std::string& line) {
  const std::string t = trim(line);
  return t.empty() || t.front() == '#';
}

void skipByteOrderMark(std::string& first_line) {
  constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  if (first_line.starts_with(kUtf8Bom)) {
    first_line.erase(0, kUtf8Bom.size());
  }
}

void keepLines(const CsvTable& table, std::vector<int>* line_numbers) {
  if (line_numbers != nullptr) {
    *line_numbers = table.line_numbers;
  }
}

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(std::string_view(line).substr(start, comma - start)));
    if (comma == std::string::npos) {
      return fields;
    }
    start = comma + 1;
  }
}

CsvTable readCsv(const std::string& path) {
  CsvReader reader(path);
  CsvTable table;
  table.path = path;
  table.header = reader.header();
  table.header_line = reader.headerLine();
  std::vector<double> row(reader.columns());
  while (reader.next(row)) {
    table.rows.push_back(row);
    table.line_numbers.push_back(reader.line());
  }
  return table;
}

void requireColumns(const std::string& path, int header_line,
                    const std::vector<std::string>& header,
                    const std::vector<std::string>& expected) {
  for (std::size_t c = 0; c < expected.size(); ++c) {
    if (c >= header.size()) {
      throw InputError(path, header_line, static_cast<int>(c) + 1, expected[c], "missing column");
    }
    if (header[c] != expected[c]) {
      throw InputError(
          path, header_line, static_cast<int>(c) + 1, expected[c],
          "header has '" + printable(header[c]) + "' where '" + expected[c] + "' is expected");
    }
  }
  if (header.size() > expected.size()) {
    throw InputError(path, header_line, static_cast<int>(expected.size()) + 1,
                     printable(header[expected.size()]), "unexpected extra column");
  }
}

void requireHeader(const CsvTable& table, const std::vector<std::string>& expected) {
  requireColumns(table.path, table.header_line, table.header, expected);
}

void requireIncreasingTime(const CsvTable& table, int time_column) {
  bool have_previous = false;
  double previous = 0.0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const double t = table.rows[r][time_column];
    if (!std::isfinite(t)) {
      continue;
    }
    if (have_previous && !(t > previous)) {
      throw InputError(table.path, table.line_numbers[r], time_column + 1,
                       table.header[time_column],
                       "time " + formatNumber(t) + " does not increase (previous " +
                           formatNumber(previous) + ")");
    }
    previous = t;
    have_previous = true;
  }
}

std::string formatNumber(double value) {
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}

std::string formatForReading(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  TextFileWriter out(path);
  out.text(contents);
  out.commit();
}

}  // namespace omniloc::io
