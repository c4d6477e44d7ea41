#ifndef UAVSEC_OPTIONS_H_
#define UAVSEC_OPTIONS_H_

// Descriptor tables of options structs (Ceres' Options::IsValid pattern, with one table per
// struct the way kScenarioKeys describes a scenario): the struct owns the defaults (its in-class
// initializers), the table owns the name on each surface, the range, the unit and the help, and
// IsValid, the command-line flags and the campaign-file keys all follow the table.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "uavsec/error.h"

namespace uavsec {

// Most threads any command takes.
inline constexpr int kMaxThreads = 1024;

// An allowed range: [min, max], an end excluded when open.
struct OptionRange {
  double min_value = 0.0;
  double max_value = 0.0;
  bool min_open = false;
  bool max_open = false;
};

// "[2, 1e12]", "(0, 1)": whole limits in digits below 1e6, else as a power of ten where exact.
std::string OptionRangeText(const OptionRange& range);
// "" when `value` lies in `range` (and is whole if `whole`), else why not: "must be in [2, 1e12]"
// or "must be a whole number in [2, 1e12]".
std::string OptionRangeProblem(double value, const OptionRange& range, bool whole);
// Parses a finite decimal number (the whole text, surrounding blanks allowed); InputError
// "`what` = 'text' is not a number" otherwise.
double ParseOptionNumber(const std::string& what, const std::string& text);
// Parses a whole number in [0, max] written in decimal digits only (no sign, point or exponent:
// "-1" must not wrap around to 2^64 - 1). Throws InputError "`what` = 'text' must be a whole
// number in [0, max]" otherwise.
std::uint64_t ParseUnsigned(const std::string& what, const std::string& text, std::uint64_t max);
// A value for messages and help: whole numbers in digits, others with 12 significant digits.
std::string OptionNumberText(double value);

// One option of struct Options. What kind of value it takes follows from the member's type:
//   int, int64_t  a count: a whole number in `range` (files may write 1e6; |range| <= 2^53)
//   uint32_t, uint64_t  an identifier (seed, stream): decimal digits only, [0, type max], exact
//   double        a finite number in `range`
//   bool          a command-line switch without value; present = the opposite of the default
//   (none)        a word: `get_word` and `set_word` convert it (set_word throws InputError naming
//                 its `what` argument for a word it does not know)
template <typename Options>
struct OptionKey {
  using Member = std::variant<std::monostate, int Options::*, std::int64_t Options::*,
                              std::uint32_t Options::*, std::uint64_t Options::*, double Options::*,
                              bool Options::*>;
  std::string_view name{};  // the member's name (IsValid's messages)
  std::string_view flag{};  // command-line flag without "--"; "" = not on the command line
  std::string_view key{};   // key in [campaign] of campaign files; "" = not in campaign files
  Member member{};
  OptionRange range{};
  // The default is 0 and means "off": outside `range`, but valid (IsValid accepts it); a value
  // that is given must be in the range.
  bool zero_is_off = false;
  std::string_view unit{};  // for --help ("" = none)
  std::string_view help{};
  std::string (*get_word)(const Options&) = nullptr;
  void (*set_word)(Options*, const std::string& what, const std::string& word) = nullptr;
};

template <typename Options, std::size_t N>
using OptionTable = std::array<OptionKey<Options>, N>;

namespace options_internal {

template <typename M>
struct MemberType;
template <typename C, typename T>
struct MemberType<T C::*> {
  using type = T;
};
template <typename M>
using MemberTypeT = typename MemberType<M>::type;

template <typename T>
constexpr bool kIsIdentifier = std::is_same_v<T, std::uint32_t> || std::is_same_v<T, std::uint64_t>;

}  // namespace options_internal

template <typename Options>
bool IsSwitch(const OptionKey<Options>& k) {
  return std::holds_alternative<bool Options::*>(k.member);
}

// The value of `k` in `o` as text: digits, a number, a word, "off" or "on"/"off" for a switch.
template <typename Options>
std::string OptionValueText(const OptionKey<Options>& k, const Options& o) {
  if (k.get_word) return k.get_word(o);
  return std::visit(
      [&](auto member) -> std::string {
        using M = decltype(member);
        if constexpr (std::is_same_v<M, std::monostate>) {
          return "";
        } else {
          using T = options_internal::MemberTypeT<M>;
          const T v = o.*member;
          if constexpr (std::is_same_v<T, bool>) {
            return v ? "on" : "off";
          } else if constexpr (options_internal::kIsIdentifier<T>) {
            return std::to_string(v);
          } else {
            if (k.zero_is_off && v == T{0}) return "off";
            return OptionNumberText(static_cast<double>(v));
          }
        }
      },
      k.member);
}

// Parses `text` as a value of `k`, checks it and stores it in *o. InputError "`what` = text must
// be ..." naming `what` (the flag or the file key, as the caller spells it) otherwise.
template <typename Options>
void SetOption(const OptionKey<Options>& k, const std::string& what, const std::string& text,
               Options* o) {
  if (k.set_word) {
    k.set_word(o, what, text);
    return;
  }
  std::visit(
      [&](auto member) {
        using M = decltype(member);
        if constexpr (std::is_same_v<M, std::monostate>) {
          throw std::logic_error("option " + std::string(k.name) + " has no member");
        } else {
          using T = options_internal::MemberTypeT<M>;
          if constexpr (std::is_same_v<T, bool>) {
            // A switch takes no value: its presence flips the default.
            o->*member = !(Options{}.*member);
          } else if constexpr (options_internal::kIsIdentifier<T>) {
            o->*member = static_cast<T>(ParseUnsigned(what, text, std::numeric_limits<T>::max()));
          } else {
            const double v = ParseOptionNumber(what, text);
            const std::string problem = OptionRangeProblem(v, k.range, std::is_integral_v<T>);
            if (!problem.empty()) throw InputError(what + " = " + text + " " + problem);
            o->*member = static_cast<T>(v);
          }
        }
      },
      k.member);
}

// "" when the value of `k` in `o` is allowed, else "name = value must be ...".
template <typename Options>
std::string OptionProblem(const OptionKey<Options>& k, const Options& o) {
  return std::visit(
      [&](auto member) -> std::string {
        using M = decltype(member);
        if constexpr (std::is_same_v<M, std::monostate>) {
          return "";
        } else {
          using T = options_internal::MemberTypeT<M>;
          if constexpr (std::is_same_v<T, bool> || options_internal::kIsIdentifier<T>) {
            return "";  // every value is allowed
          } else {
            const T v = o.*member;
            if (k.zero_is_off && v == T{0}) return "";
            const std::string problem =
                OptionRangeProblem(static_cast<double>(v), k.range, std::is_integral_v<T>);
            if (problem.empty()) return "";
            return std::string(k.name) + " = " + OptionNumberText(static_cast<double>(v)) + " " +
                   problem;
          }
        }
      },
      k.member);
}

// The ranges part of an IsValid: false with *error naming the first option out of its range.
template <typename Options, std::size_t N>
bool OptionsInRange(const OptionTable<Options, N>& table, const Options& o, std::string* error) {
  for (const OptionKey<Options>& k : table) {
    const std::string problem = OptionProblem(k, o);
    if (!problem.empty()) {
      *error = problem;
      return false;
    }
  }
  return true;
}

// The option of `table` whose campaign-file key is `key`, or nullptr.
template <typename Options, std::size_t N>
const OptionKey<Options>* FindOptionKey(const OptionTable<Options, N>& table,
                                        std::string_view key) {
  for (const OptionKey<Options>& k : table) {
    if (!k.key.empty() && k.key == key) return &k;
  }
  return nullptr;
}

// One line of --help: the help, then the default (from a default-constructed Options) with its
// unit, and the range.
template <typename Options>
std::string OptionHelp(const OptionKey<Options>& k) {
  std::string help(k.help);
  if (IsSwitch(k)) return help;
  help.append(" (default ").append(OptionValueText(k, Options{}));
  if (!k.unit.empty()) help.append(" ").append(k.unit);
  const std::string range = std::visit(
      [&](auto member) -> std::string {
        using M = decltype(member);
        if constexpr (std::is_same_v<M, std::monostate>) {
          return "";
        } else {
          using T = options_internal::MemberTypeT<M>;
          if constexpr (options_internal::kIsIdentifier<T>) {
            return std::string("[0, ").append(std::to_string(std::numeric_limits<T>::max())) + "]";
          } else {
            return OptionRangeText(k.range);
          }
        }
      },
      k.member);
  if (!k.get_word && !range.empty()) help.append(", range ").append(range);
  return help.append(")");
}

}  // namespace uavsec

#endif  // UAVSEC_OPTIONS_H_
