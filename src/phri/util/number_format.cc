#include "phri/util/number_format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace phri {
namespace {

// The text given for a value that is not finite, or nothing (printf's own text then).
std::string NotFinite(double value, std::string_view nan, std::string_view inf) {
  return std::string(std::isnan(value) ? nan : inf);
}

}  // namespace

std::string FormatShortest(double value) {
  // Fixed notation for 1e-4 ≤ |v| < 1e16 (as Python's repr), scientific outside: -0.0004 rather
  // than -4e-04; both with the fewest digits that round-trip.
  const double magnitude = std::fabs(value);
  const bool fixed =
      !std::isfinite(value) || magnitude == 0.0 || (magnitude >= 1e-4 && magnitude < 1e16);
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value,
                    fixed ? std::chars_format::fixed : std::chars_format::scientific);
  if (result.ec != std::errc()) return "?";  // cannot happen with 64 chars
  return std::string(buffer, result.ptr);
}

std::string FormatDoubleWithPoint(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::string text = FormatShortest(value);
  if (text.find('.') != std::string::npos) return text;
  const auto exponent = text.find_first_of("eE");
  if (exponent == std::string::npos) return text + ".0";
  return text.insert(exponent, ".0");
}

std::string FormatSignificant(double value, int digits, std::string_view nan,
                              std::string_view inf) {
  if (!std::isfinite(value)) {
    if (std::string text = NotFinite(value, nan, inf); !text.empty()) return text;
  }
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                    std::chars_format::general, digits < 1 ? 1 : digits);
  if (result.ec != std::errc()) return "?";  // cannot happen with 64 chars and ≤ 17 digits
  return std::string(buffer, result.ptr);
}

std::string FormatReported(double value, std::string_view not_finite) {
  // Four digits: enough to compare two figures by eye; the files keep every digit.
  return FormatSignificant(value, 4, not_finite, not_finite);
}

std::string FormatFixed(double value, int digits, std::string_view nan, std::string_view inf) {
  if (!std::isfinite(value)) {
    if (std::string text = NotFinite(value, nan, inf); !text.empty()) return text;
  }
  char buffer[512];  // %.*f of the largest double with 17 digits: 309 + 1 + 17 characters
  std::snprintf(buffer, sizeof buffer, "%.*f", digits < 0 ? 0 : digits, value);
  return buffer;
}

}  // namespace phri
