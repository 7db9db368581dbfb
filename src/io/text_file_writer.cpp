#include "omniloc/io/text_file_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace omniloc::io {

namespace {

constexpr std::size_t kBlock = 64 * 1024;
constexpr std::size_t kLongestNumber = 32;  // "-1.2345678901234567e-308" and room

}  // namespace

TextFileWriter::TextFileWriter(std::string path)
    : path_(std::move(path)), temporary_(path_ + ".tmp"), buffer_(kBlock) {
  file_ = std::fopen(temporary_.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error(path_ + ": cannot be written");
  }
}

TextFileWriter::~TextFileWriter() {
  if (!committed_) {
    if (file_ != nullptr) {
      std::fclose(file_);
    }
    std::remove(temporary_.c_str());
  }
}

void TextFileWriter::flush() {
  if (used_ > 0 && std::fwrite(buffer_.data(), 1, used_, file_) != used_) {
    throw std::runtime_error(path_ + ": write failed");
  }
  used_ = 0;
}

void TextFileWriter::reserve(std::size_t bytes) {
  if (used_ + bytes > buffer_.size()) {
    flush();
    if (bytes > buffer_.size()) {
      buffer_.resize(bytes);
    }
  }
}

TextFileWriter& TextFileWriter::text(std::string_view text) {
  reserve(text.size());
  std::memcpy(buffer_.data() + used_, text.data(), text.size());
  used_ += text.size();
  return *this;
}

TextFileWriter& TextFileWriter::character(char c) {
  reserve(1);
  buffer_[used_++] = c;
  return *this;
}

TextFileWriter& TextFileWriter::number(double value) {
  reserve(kLongestNumber);
  char* begin = buffer_.data() + used_;
  if (std::isnan(value)) {
    std::memcpy(begin, "nan", 3);  // to_chars may write "-nan"
    used_ += 3;
    return *this;
  }
  const auto [end, ec] = std::to_chars(begin, begin + kLongestNumber, value);
  used_ += static_cast<std::size_t>(end - begin);
  return *this;
}

TextFileWriter& TextFileWriter::row(std::initializer_list<double> values, char separator) {
  bool first = true;
  for (double v : values) {
    if (!first) {
      character(separator);
    }
    number(v);
    first = false;
  }
  return character('\n');
}

void TextFileWriter::commit() {
  flush();
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed) {
    throw std::runtime_error(path_ + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(temporary_, path_, ec);
  if (ec) {
    throw std::runtime_error(path_ + ": cannot be written (" + ec.message() + ")");
  }
  committed_ = true;
}

}  // namespace omniloc::io
