#include "omniloc/io/csv_reader.hpp"

#include <charconv>
#include <cstring>
#include <filesystem>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"

namespace omniloc::io {

namespace {

constexpr std::size_t kChunk = 64 * 1024;

std::string_view trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) {
    return {};
  }
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

bool holdsNoData(std::string_view line) {
  const std::string_view t = trimmed(line);
  return t.empty() || t.front() == '#';
}

std::size_t fieldCount(std::string_view line) {
  std::size_t n = 1;
  const char* end = line.data() + line.size();
  for (const char* p = line.data(); const void* comma = std::memchr(p, ',', end - p);) {
    ++n;
    p = static_cast<const char*>(comma) + 1;
  }
  return n;
}

}  // namespace

CsvReader::CsvReader(std::string path) : path_(std::move(path)), buffer_(kChunk) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) {
    throw InputError(path_, 0, 0, "", "is a directory, expected a CSV file");
  }
  file_.reset(std::fopen(path_.c_str(), "rb"));
  if (file_ == nullptr) {
    throw InputError(path_, 0, 0, "",
                     std::filesystem::exists(path_, ec) ? "cannot be read" : "no such file");
  }
  std::string_view line;
  while (nextLine(line)) {
    if (line_ == 1 && line.starts_with("\xEF\xBB\xBF")) {
      line.remove_prefix(3);  // a byte-order mark some editors write
    }
    if (holdsNoData(line)) {
      continue;
    }
    header_ = splitFields(std::string(trimmed(line)));
    header_line_ = line_;
    return;
  }
  throw InputError(path_, 0, 0, "", "empty file: no header line");
}

bool CsvReader::refill() {
  if (eof_) {
    return false;
  }
  if (begin_ > 0) {  // keep the partial line, at the front
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buffer_.size()) {
    buffer_.resize(2 * buffer_.size());  // a line longer than the buffer
  }
  const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_.get());
  if (got == 0) {
    if (std::ferror(file_.get()) != 0) {
      throw InputError(path_, line_ + 1, 0, "", "read error");
    }
    eof_ = true;
  }
  end_ += got;
  return got > 0;
}

bool CsvReader::nextLine(std::string_view& line) {
  while (true) {
    const char* start = buffer_.data() + begin_;
    if (const void* newline = std::memchr(start, '\n', end_ - begin_); newline != nullptr) {
      const auto length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
      line = std::string_view(start, length);
      begin_ += length + 1;
      ++line_;
      return true;
    }
    if (!refill()) {
      if (begin_ == end_) {
        return false;
      }
      line = std::string_view(buffer_.data() + begin_, end_ - begin_);  // no final newline
      begin_ = end_;
      ++line_;
      return true;
    }
  }
}

bool CsvReader::next(std::span<double> values) {
  std::string_view line;
  while (nextLine(line)) {
    if (!holdsNoData(line)) {
      parseRow(line, values);
      return true;
    }
  }
  return false;
}

void CsvReader::parseRow(std::string_view line, std::span<double> values) const {
  // One pass: each field parsed where it starts, then a comma (or the line's end) expected
  // after it. Anything else goes to the careful path, which finds the fault and names it.
  const std::size_t expected = header_.size();
  const char* p = line.data();
  const char* end = p + line.size();
  for (std::size_t c = 0; c < expected; ++c) {
    while (p < end && (*p == ' ' || *p == '\t')) {
      ++p;
    }
    p += p < end && *p == '+' ? 1 : 0;
    const auto [after, ec] = std::from_chars(p, end, values[c]);
    p = after;
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) {
      ++p;
    }
    const bool last = c + 1 == expected;
    if (ec != std::errc() || (last ? p != end : (p == end || *p != ','))) {
      parseRowCarefully(line, values);
      return;
    }
    ++p;
  }
}

void CsvReader::parseRowCarefully(std::string_view line, std::span<double> values) const {
  const std::size_t expected = header_.size();
  const std::size_t got = fieldCount(line);
  if (got < expected) {
    throw InputError(
        path_, line_, static_cast<int>(got) + 1, header_[got],
        "missing (row has " + std::to_string(got) + " of " + std::to_string(expected) + " fields)");
  }
  if (got > expected) {
    throw InputError(
        path_, line_, static_cast<int>(expected) + 1, "",
        "row has " + std::to_string(got) + " fields, header has " + std::to_string(expected));
  }
  std::size_t start = 0;
  for (std::size_t c = 0; c < expected; ++c) {
    const std::size_t comma = line.find(',', start);
    const std::string_view text = trimmed(line.substr(start, comma - start));
    start = comma + 1;
    values[c] = parseNumber(text, static_cast<int>(c));
  }
}

double CsvReader::parseNumber(std::string_view text, int c) const {
  if (text.empty()) {
    throw InputError(path_, line_, c + 1, header_[c], "empty field, expected a number");
  }
  const char* begin = text.data();
  const char* end = begin + text.size();
  begin += *begin == '+' ? 1 : 0;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::result_out_of_range) {
    throw InputError(path_, line_, c + 1, header_[c],
                     "number '" + printable(text) + "' is out of range");
  }
  if (ec != std::errc() || ptr != end) {
    throw InputError(path_, line_, c + 1, header_[c],
                     "expected a number, got '" + printable(text) + "'");
  }
  return value;
}

}  // namespace omniloc::io
