#pragma once
// Text read from files as messages show it: what is shown as it is, and the escape of the rest.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace omniloc::io {

/// A character that printable() escapes.
struct Unprintable {
  std::size_t offset = 0;  ///< of its first byte in the text
  std::size_t length = 1;  ///< its bytes (1 for a byte that is not UTF-8)
  /// "a control character" (C0, DEL, C1), "a byte-order mark" (U+FEFF) or "a byte that is not
  /// UTF-8" (a stray or cut-off byte, an overlong form, a surrogate, past U+10FFFF).
  const char* what = "";
};

/// The first character of `text` that printable() escapes, or nullopt. With
/// `tab_and_line_feed`, those two count as text (as in a YAML scalar).
std::optional<Unprintable> firstUnprintable(std::string_view text, bool tab_and_line_feed = false);

/// `text` as it may appear in a message: printable ASCII and well-formed UTF-8 kept, every other
/// byte (controls, byte-order marks, binary, broken UTF-8) written \xNN, and cut to
/// `max_length` bytes with "..." (std::string_view::npos: never cut). Backslashes are kept, so
/// text that is already escaped comes back the same.
std::string printable(std::string_view text, std::size_t max_length = 64);

}  // namespace omniloc::io
