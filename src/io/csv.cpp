#include "omniloc/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "omniloc/io/input_error.hpp"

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

namespace {

double parseField(const std::string& text, const CsvTable& table, int line, int column) {
  const std::string& name = table.header[column - 1];
  if (text.empty()) {
    throw InputError(table.path, line, column, name, "empty field, expected a number");
  }
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (*begin == '+') {
    ++begin;
  }
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::result_out_of_range) {
    throw InputError(table.path, line, column, name, "number '" + text + "' is out of range");
  }
  if (ec != std::errc() || ptr != end) {
    throw InputError(table.path, line, column, name, "expected a number, got '" + text + "'");
  }
  return value;
}

}  // namespace

CsvTable readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path, 0, 0, "",
                     std::filesystem::exists(path) ? "cannot be read" : "no such file");
  }
  CsvTable table;
  table.path = path;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    if (++line_number == 1) {
      skipByteOrderMark(line);
    }
    if (blankOrComment(line)) {
      continue;
    }
    if (table.header.empty()) {
      table.header = splitFields(trim(line));
      table.header_line = line_number;
      continue;
    }
    const std::vector<std::string> fields = splitFields(trim(line));
    const int expected = static_cast<int>(table.header.size());
    const int got = static_cast<int>(fields.size());
    if (got < expected) {
      throw InputError(path, line_number, got + 1, table.header[got],
                       "missing (row has " + std::to_string(got) + " of " +
                           std::to_string(expected) + " fields)");
    }
    if (got > expected) {
      throw InputError(
          path, line_number, expected + 1, "",
          "row has " + std::to_string(got) + " fields, header has " + std::to_string(expected));
    }
    std::vector<double> row(expected);
    for (int c = 0; c < expected; ++c) {
      row[c] = parseField(fields[c], table, line_number, c + 1);
    }
    table.rows.push_back(std::move(row));
    table.line_numbers.push_back(line_number);
  }
  if (table.header.empty()) {
    throw InputError(path, 0, 0, "", "empty file: no header line");
  }
  return table;
}

void requireHeader(const CsvTable& table, const std::vector<std::string>& expected) {
  for (std::size_t c = 0; c < expected.size(); ++c) {
    if (c >= table.header.size()) {
      throw InputError(table.path, table.header_line, static_cast<int>(c) + 1, expected[c],
                       "missing column");
    }
    if (table.header[c] != expected[c]) {
      throw InputError(
          table.path, table.header_line, static_cast<int>(c) + 1, expected[c],
          "header has '" + table.header[c] + "' where '" + expected[c] + "' is expected");
    }
  }
  if (table.header.size() > expected.size()) {
    throw InputError(table.path, table.header_line, static_cast<int>(expected.size()) + 1,
                     table.header[expected.size()], "unexpected extra column");
  }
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
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error(path + ": cannot be written");
    }
    out << contents;
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw std::runtime_error(path + ": write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot be written (" + ec.message() + ")");
  }
}

}  // namespace omniloc::io
