#ifndef UAVSEC_TEXT_H_
#define UAVSEC_TEXT_H_

// Matching of the fixed names uavsec gives its files (job files, shard locks, temporaries)
// without std::regex, whose instantiation costs more compile time than the rest of a file, and
// numbers in messages.

#include <cctype>
#include <charconv>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace uavsec::text {

// Removes `prefix` from the front of `s`; false (and `s` unchanged) if `s` does not start with it.
inline bool Consume(std::string_view& s, std::string_view prefix) {
  if (!s.starts_with(prefix)) return false;
  s.remove_prefix(prefix.size());
  return true;
}

// Removes the decimal digits at the front of `s` and returns their value if there are between
// `min_digits` and `max_digits` (at most 18) of them; otherwise nullopt and `s` unchanged.
inline std::optional<std::int64_t> ConsumeDigits(std::string_view& s, std::size_t min_digits,
                                                 std::size_t max_digits) {
  std::size_t n = 0;
  std::int64_t value = 0;
  for (; n < s.size() && s[n] >= '0' && s[n] <= '9'; ++n) {
    if (n == max_digits) return std::nullopt;
    value = value * 10 + (s[n] - '0');
  }
  if (n < min_digits) return std::nullopt;
  s.remove_prefix(n);
  return value;
}

// `s` with its first letter in lower case: a system's message inside a sentence ("No such file
// or directory" -> "no such file or directory").
// `s` without a leading UTF-8 byte order mark (Windows editors and Excel's "CSV UTF-8" write one).
inline std::string_view WithoutBom(std::string_view s) {
  Consume(s, "\xEF\xBB\xBF");
  return s;
}

inline std::string LowercaseFirst(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

// The job id of a job's name, "job-" and 6 or 7 digits (then `suffix`, e.g. ".h5"), or nullopt.
inline std::optional<int> JobIdOf(std::string_view name, std::string_view suffix) {
  if (!Consume(name, "job-")) return std::nullopt;
  const std::optional<std::int64_t> id = ConsumeDigits(name, 6, 7);
  if (!id || name != suffix) return std::nullopt;
  return static_cast<int>(*id);
}

// The shortest text that reads back as `x`: a value in a message as a file gives it ("0.4",
// where %.17g writes 0.40000000000000002).
inline std::string ShortNumber(double x) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

}  // namespace uavsec::text

#endif  // UAVSEC_TEXT_H_
