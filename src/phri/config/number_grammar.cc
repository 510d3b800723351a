#include "phri/config/number_grammar.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <limits>
#include <system_error>

namespace phri {
namespace {

// The integer value strtoll(text, &end, 0) gives when it consumes the whole text without
// overflow (optional sign, then 0x/0X hexadecimal, a leading 0 octal, else decimal).
std::optional<std::int64_t> StrtollWhole(std::string_view text) {
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    text.remove_prefix(2);
  } else if (text.size() > 1 && text[0] == '0') {
    base = 8;
  }
  if (text.empty() || text[0] == '+' || text[0] == '-') return std::nullopt;
  std::uint64_t magnitude = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, magnitude, base);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  constexpr std::uint64_t kMaxPositive = std::numeric_limits<std::int64_t>::max();
  if (magnitude > kMaxPositive + (negative ? 1u : 0u)) return std::nullopt;
  if (negative)
    return magnitude == kMaxPositive + 1 ? std::numeric_limits<std::int64_t>::min()
                                         : -static_cast<std::int64_t>(magnitude);
  return static_cast<std::int64_t>(magnitude);
}

// What strtod(text, &end) gives when it consumes the whole text (decimal or 0x hexadecimal,
// inf, infinity, nan in any case), written with from_chars so the C locale does not matter.
// `out_of_range` is set when strtod would report ERANGE.
std::optional<double> StrtodWhole(std::string_view text, bool* out_of_range) {
  *out_of_range = false;
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  auto format = std::chars_format::general;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    format = std::chars_format::hex;
    text.remove_prefix(2);
  }
  if (text.empty() || text[0] == '+' || text[0] == '-') return std::nullopt;
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value, format);
  if (result.ptr != end) return std::nullopt;
  if (result.ec == std::errc::result_out_of_range) {
    *out_of_range = true;
    return std::nullopt;
  }
  if (result.ec != std::errc()) return std::nullopt;
  return negative ? -value : value;
}

}  // namespace

// ROS 2's order (rcl_yaml_param_parser, get_value): bool words, then strtoll with base 0 over
// the whole text, then strtod (or YAML's .inf/.nan forms), else a string.
TypedScalar TypeRosScalar(std::string_view text) {
  TypedScalar out;
  static constexpr std::array<std::string_view, 11> kTrue = {
      "true", "True", "TRUE", "yes", "Yes", "YES", "y", "Y", "on", "On", "ON"};
  static constexpr std::array<std::string_view, 11> kFalse = {
      "false", "False", "FALSE", "no", "No", "NO", "n", "N", "off", "Off", "OFF"};
  const bool is_true = std::find(kTrue.begin(), kTrue.end(), text) != kTrue.end();
  if (is_true || std::find(kFalse.begin(), kFalse.end(), text) != kFalse.end()) {
    out.kind = TypedScalar::Kind::kBool;
    out.boolean = is_true;
    // true/false in YAML 1.2's three spellings mean the same to every reader.
    static constexpr std::array<std::string_view, 6> kCore = {"true",  "True",  "TRUE",
                                                              "false", "False", "FALSE"};
    const bool core = std::find(kCore.begin(), kCore.end(), text) != kCore.end();
    if (!core) out.caveat = ScalarCaveat::kBoolWord;
    return out;
  }
  std::string_view digits(text);
  if (!digits.empty() && (digits[0] == '+' || digits[0] == '-')) digits.remove_prefix(1);
  const bool all_digits = !digits.empty() && std::all_of(digits.begin(), digits.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  if (all_digits && digits.size() > 1 && digits[0] == '0') out.caveat = ScalarCaveat::kLeadingZero;
  if (const auto integer = StrtollWhole(text)) {
    out.kind = TypedScalar::Kind::kInt;
    out.integer = *integer;
    out.number = static_cast<double>(*integer);
    return out;
  }
  if (all_digits && out.caveat == ScalarCaveat::kNone) out.caveat = ScalarCaveat::kIntOverflow;
  static constexpr std::array<std::string_view, 9> kYamlInf = {
      ".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF"};
  static constexpr std::array<std::string_view, 3> kYamlNan = {".nan", ".NaN", ".NAN"};
  if (std::find(kYamlInf.begin(), kYamlInf.end(), text) != kYamlInf.end()) {
    out.kind = TypedScalar::Kind::kDouble;
    out.number = text[0] == '-' ? -std::numeric_limits<double>::infinity()
                                : std::numeric_limits<double>::infinity();
    return out;
  }
  if (std::find(kYamlNan.begin(), kYamlNan.end(), text) != kYamlNan.end()) {
    out.kind = TypedScalar::Kind::kDouble;
    out.number = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  bool out_of_range = false;
  if (const auto value = StrtodWhole(text, &out_of_range)) {
    out.kind = TypedScalar::Kind::kDouble;
    out.number = *value;
    return out;
  }
  out.kind = TypedScalar::Kind::kString;
  if (out_of_range) out.caveat = ScalarCaveat::kOutOfRange;
  return out;
}

std::optional<double> ParseNumber(std::string_view text) {
  const TypedScalar typed = TypeRosScalar(text);
  if (typed.caveat != ScalarCaveat::kNone) return std::nullopt;
  if (typed.kind != TypedScalar::Kind::kInt && typed.kind != TypedScalar::Kind::kDouble) {
    return std::nullopt;
  }
  return typed.number;
}

std::optional<std::int64_t> ParseInteger(std::string_view text) {
  const TypedScalar typed = TypeRosScalar(text);
  if (typed.caveat != ScalarCaveat::kNone || typed.kind != TypedScalar::Kind::kInt) {
    return std::nullopt;
  }
  return typed.integer;
}

std::optional<bool> ParseBool(std::string_view text) {
  const TypedScalar typed = TypeRosScalar(text);
  if (typed.caveat != ScalarCaveat::kNone || typed.kind != TypedScalar::Kind::kBool) {
    return std::nullopt;
  }
  return typed.boolean;
}

}  // namespace phri
