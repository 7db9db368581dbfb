#pragma once
// Writes a text file atomically and fast: numbers by std::to_chars into one buffer, flushed in
// 64 KiB blocks to FILE.tmp, renamed over FILE on commit().

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace omniloc::io {

class TextFileWriter {
 public:
  /// Creates `path`.tmp. Throws std::runtime_error naming `path` when it cannot.
  explicit TextFileWriter(std::string path);
  /// Without commit() (an exception on the way), the temporary is removed: a failure never
  /// leaves a half-written file, nor replaces an earlier one.
  ~TextFileWriter();
  TextFileWriter(const TextFileWriter&) = delete;
  TextFileWriter& operator=(const TextFileWriter&) = delete;

  TextFileWriter& text(std::string_view text);
  TextFileWriter& character(char c);
  /// The shortest text that reads back as the same double ("nan", "inf", "-inf" when so).
  TextFileWriter& number(double value);
  /// Numbers separated by `separator`, then a newline.
  TextFileWriter& row(std::initializer_list<double> values, char separator = ',');

  /// Flushes, closes and renames the file into place. Throws std::runtime_error naming the
  /// file on failure.
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flush();
  void reserve(std::size_t bytes);

  std::string path_;
  std::string temporary_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  bool committed_ = false;
};

}  // namespace omniloc::io
