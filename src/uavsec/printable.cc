#include "uavsec/printable.h"

#include <cstddef>

namespace uavsec::text {
namespace {

// The length of the well-formed UTF-8 sequence at the front of `s`, 0 if there is none (Unicode
// Table 3-7: no overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t Utf8Length(std::string_view s) {
  const auto byte = [s](std::size_t i) -> unsigned {
    return i < s.size() ? static_cast<unsigned char>(s[i]) : 0u;
  };
  const auto in = [](unsigned b, unsigned lo, unsigned hi) { return b >= lo && b <= hi; };
  const unsigned lead = byte(0);
  if (lead < 0x80) return 1;
  std::size_t length = 0;
  unsigned second_lo = 0x80, second_hi = 0xBF;
  if (in(lead, 0xC2, 0xDF)) {
    length = 2;
  } else if (in(lead, 0xE0, 0xEF)) {
    length = 3;
    if (lead == 0xE0) second_lo = 0xA0;  // overlong
    if (lead == 0xED) second_hi = 0x9F;  // surrogates
  } else if (in(lead, 0xF0, 0xF4)) {
    length = 4;
    if (lead == 0xF0) second_lo = 0x90;  // overlong
    if (lead == 0xF4) second_hi = 0x8F;  // above U+10FFFF
  } else {
    return 0;
  }
  if (!in(byte(1), second_lo, second_hi)) return 0;
  for (std::size_t i = 2; i < length; ++i) {
    if (!in(byte(i), 0x80, 0xBF)) return 0;
  }
  return length;
}

// Whether the well-formed sequence `c` is a control character: C0, DEL or C1 (U+0080..U+009F,
// which some terminals act on like ESC).
bool IsControl(std::string_view c) {
  const auto lead = static_cast<unsigned char>(c[0]);
  if (c.size() == 1) return lead < 0x20 || lead == 0x7F;
  return c.size() == 2 && lead == 0xC2 && static_cast<unsigned char>(c[1]) < 0xA0;
}

// `s` with the bytes of invalid UTF-8, and of control characters if `controls`, as \xNN.
std::string Escape(std::string_view s, bool controls) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t length = Utf8Length(s.substr(i));
    const std::string_view c = s.substr(i, length == 0 ? 1 : length);
    if (length == 0 || (controls && IsControl(c))) {
      for (const char b : c) {
        const auto u = static_cast<unsigned char>(b);
        out += {'\\', 'x', kHex[u >> 4], kHex[u & 0xF]};
      }
    } else {
      out += c;
    }
    i += c.size();
  }
  return out;
}

}  // namespace

std::string Printable(std::string_view s) { return Escape(s, /*controls=*/true); }

std::string ValidUtf8(std::string_view s) { return Escape(s, /*controls=*/false); }

}  // namespace uavsec::text
