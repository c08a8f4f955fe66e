// Text from files (names, paths, messages that quote them) in the JSON output of `niff2 dump`,
// `validate --json` and `sample`, which must always be valid JSON however the bytes are encoded
// (Shift-JIS names, file paths that are not UTF-8). nlohmann-json's own choices for such bytes
// (throw, drop, or U+FFFD) lose them, so they are escaped here, reversibly (docs/cli.md):
//
//   * every byte that is not part of a valid UTF-8 sequence becomes the code point of the same
//     value, U+0080..U+00FF (the byte 0x82 prints as "\u0082" in JSON's ASCII view, C2 82 in
//     UTF-8);
//   * the field then has a sibling "<field>_hex" holding the original bytes in hex, since such
//     a code point may also have been in the text as valid UTF-8. Without the sibling, the text
//     is the bytes exactly.
//
// Header-only: tests/tools/cli_json_text_test.cpp checks it directly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace niff2::cli {

// The length of the valid UTF-8 sequence (RFC 3629: no overlong forms, no surrogates, nothing
// above U+10FFFF) that starts at s[i], or 0 when none does.
inline std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto at = [&s](std::size_t k) { return static_cast<std::uint8_t>(s[k]); };
  const std::uint8_t b0 = at(i);
  if (b0 < 0x80) return 1;
  std::size_t n = 0;
  std::uint8_t lo = 0x80, hi = 0xbf;  // the allowed range of the second byte
  if (b0 >= 0xc2 && b0 <= 0xdf) {
    n = 2;
  } else if (b0 >= 0xe0 && b0 <= 0xef) {
    n = 3;
    if (b0 == 0xe0) lo = 0xa0;  // overlong
    if (b0 == 0xed) hi = 0x9f;  // surrogates
  } else if (b0 >= 0xf0 && b0 <= 0xf4) {
    n = 4;
    if (b0 == 0xf0) lo = 0x90;  // overlong
    if (b0 == 0xf4) hi = 0x8f;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (at(i + 1) < lo || at(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (at(i + k) < 0x80 || at(i + k) > 0xbf) return 0;
  return n;
}

inline bool is_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence_length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

// `s` with each byte outside a valid UTF-8 sequence replaced by U+0080..U+00FF of its value.
inline std::string utf8_escaped(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 8);
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence_length(s, i);
    if (n > 0) {
      out.append(s.substr(i, n));
      i += n;
    } else {
      const auto b = static_cast<std::uint8_t>(s[i++]);  // 0x80..0xff: two bytes in UTF-8
      out.push_back(static_cast<char>(0xc0 | (b >> 6)));
      out.push_back(static_cast<char>(0x80 | (b & 0x3f)));
    }
  }
  return out;
}

inline std::string hex_bytes(std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * s.size());
  for (const char c : s) {
    const auto b = static_cast<std::uint8_t>(c);
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 15]);
  }
  return out;
}

// j[key] = s as JSON text; when s is not UTF-8, the escaped text and j[key + "_hex"] its bytes.
template <class Json>
void put_text(Json& j, const std::string& key, std::string_view s) {
  if (is_utf8(s)) {
    j[key] = std::string(s);
    return;
  }
  j[key] = utf8_escaped(s);
  j[key + "_hex"] = hex_bytes(s);
}

// The same for a list of strings: key_hex lists every element's bytes when any one is not UTF-8.
template <class Json, class Strings>
void put_texts(Json& j, const std::string& key, const Strings& strings) {
  Json texts = Json::array(), hexes = Json::array();
  bool escaped = false;
  for (const auto& s : strings) {
    escaped = escaped || !is_utf8(s);
    texts.push_back(utf8_escaped(s));
    hexes.push_back(hex_bytes(s));
  }
  j[key] = std::move(texts);
  if (escaped) j[key + "_hex"] = std::move(hexes);
}

}  // namespace niff2::cli
