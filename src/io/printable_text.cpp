#include "omniloc/io/printable_text.hpp"

#include <cstdint>

namespace omniloc::io {

namespace {

constexpr const char* kControl = "a control character";
constexpr const char* kByteOrderMark = "a byte-order mark";
constexpr const char* kNotUtf8 = "a byte that is not UTF-8";

/// The character at text[i]: its length and, when printable() escapes it, why (else nullptr).
struct Character {
  std::size_t length = 1;
  const char* unprintable = nullptr;
};

Character characterAt(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  if (lead < 0x80) {
    return {1, lead < 0x20 || lead == 0x7F ? kControl : nullptr};
  }
  // Well-formed UTF-8 (RFC 3629): the length from the lead byte, and the range of the second
  // byte that rules out overlong forms, surrogates (ED A0..BF) and code points past U+10FFFF.
  std::size_t length = 0;
  unsigned char second_min = 0x80;
  unsigned char second_max = 0xBF;
  std::uint32_t code = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
    code = lead & 0x1Fu;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    code = lead & 0x0Fu;
    second_min = lead == 0xE0 ? 0xA0 : 0x80;
    second_max = lead == 0xED ? 0x9F : 0xBF;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    code = lead & 0x07u;
    second_min = lead == 0xF0 ? 0x90 : 0x80;
    second_max = lead == 0xF4 ? 0x8F : 0xBF;
  } else {
    return {1, kNotUtf8};
  }
  if (i + length > text.size() || byte(i + 1) < second_min || byte(i + 1) > second_max) {
    return {1, kNotUtf8};
  }
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) {
      return {1, kNotUtf8};
    }
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  if (code >= 0x80 && code <= 0x9F) {
    return {length, kControl};  // C1: a terminal may act on them
  }
  return {length, code == 0xFEFF ? kByteOrderMark : nullptr};
}

}  // namespace

std::optional<Unprintable> firstUnprintable(std::string_view text, bool tab_and_line_feed) {
  for (std::size_t i = 0; i < text.size();) {
    const Character c = characterAt(text, i);
    const bool allowed = tab_and_line_feed && (text[i] == '\t' || text[i] == '\n');
    if (c.unprintable != nullptr && !allowed) {
      return Unprintable{i, c.length, c.unprintable};
    }
    i += c.length;
  }
  return std::nullopt;
}

std::string printable(std::string_view text, std::size_t max_length) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  std::size_t i = 0;
  while (i < text.size() && out.size() < max_length) {
    const Character c = characterAt(text, i);
    if (c.unprintable == nullptr) {
      out.append(text.substr(i, c.length));
    } else {
      for (std::size_t k = i; k < i + c.length; ++k) {
        const auto b = static_cast<unsigned char>(text[k]);
        out += "\\x";
        out += kHex[b >> 4];
        out += kHex[b & 0xF];
      }
    }
    i += c.length;
  }
  if (i < text.size()) {
    out += "...";
  }
  return out;
}

}  // namespace omniloc::io
