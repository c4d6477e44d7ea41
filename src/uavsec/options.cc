#include "uavsec/options.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace uavsec {
namespace {

// A limit as people write it: 100000 in digits, 1e12 rather than 1000000000000.
std::string LimitText(double x) {
  if (x == std::floor(x) && std::abs(x) >= 1e6) {
    const int exponent = static_cast<int>(std::floor(std::log10(std::abs(x))));
    const double mantissa = x / std::pow(10.0, exponent);
    if (mantissa == std::floor(mantissa)) {
      return OptionNumberText(mantissa) + "e" + std::to_string(exponent);
    }
  }
  return OptionNumberText(x);
}

}  // namespace

std::string OptionNumberText(double value) {
  std::ostringstream out;
  if (value == std::floor(value) && std::abs(value) < 1e15) {
    out << static_cast<long long>(value);
  } else {
    out.precision(12);
    out << value;
  }
  return out.str();
}

std::string OptionRangeText(const OptionRange& range) {
  std::string text(range.min_open ? "(" : "[");
  text.append(LimitText(range.min_value)).append(", ").append(LimitText(range.max_value));
  return text.append(range.max_open ? ")" : "]");
}

std::string OptionRangeProblem(double value, const OptionRange& range, bool whole) {
  const bool above_min = range.min_open ? value > range.min_value : value >= range.min_value;
  const bool below_max = range.max_open ? value < range.max_value : value <= range.max_value;
  if (whole && value != std::floor(value)) {
    return "must be a whole number in " + OptionRangeText(range);
  }
  if (!above_min || !below_max) return "must be in " + OptionRangeText(range);
  return "";
}

double ParseOptionNumber(const std::string& what, const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  const std::string_view trimmed =
      first == std::string::npos
          ? std::string_view()
          : std::string_view(text).substr(first, text.find_last_not_of(" \t") - first + 1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(trimmed.data(), trimmed.data() + trimmed.size(), value);
  if (trimmed.empty() || ec != std::errc() || end != trimmed.data() + trimmed.size() ||
      !std::isfinite(value)) {
    throw InputError(what + " = '" + text + "' is not a number");
  }
  return value;
}

std::uint64_t ParseUnsigned(const std::string& what, const std::string& text, std::uint64_t max) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  const auto [stop, ec] = std::from_chars(text.data(), end, value);
  if (!digits || ec != std::errc() || stop != end || value > max) {
    throw InputError(what + " = '" + text + "' must be a whole number in [0, " +
                     std::to_string(max) + "]");
  }
  return value;
}

}  // namespace uavsec
