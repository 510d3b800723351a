// Text forms of doubles shared by the file writers: shortest round-trip digits, optionally with a
// guaranteed decimal point (ROS 2 parameter files type `1` as an integer, `1.0` as a double).
#pragma once

#include <string>
#include <string_view>

namespace phri {

/// Shortest text that parses back to exactly `value` (std::to_chars), fixed notation for
/// 1e-4 ≤ |value| < 1e16 and scientific outside (as Python's repr): 0.1 → "0.1", 100.0 → "100",
/// -0.0004 → "-0.0004", 1e-5 → "1e-05", non-finite → "inf", "-inf", "nan".
std::string FormatShortest(double value);

/// FormatShortest with a decimal point always in the mantissa, so every YAML 1.1/1.2 reader and
/// rclcpp type it as a double: 100.0 → "100.0", 1e-5 → "1.0e-05", 0.25 → "0.25".
/// Non-finite values give YAML's ".inf", "-.inf", ".nan".
std::string FormatDoubleWithPoint(double value);

// The two forms for people below print NaN as `nan` and ±∞ as `inf` where those are given (a
// report's "–"), else as printf does ("nan", "inf", "-inf").

/// For people, not files: `digits` significant digits (std::to_chars general form, which is
/// printf's "%.*g", so trailing zeros are dropped): FormatSignificant(2275.2319066906066, 4) →
/// "2275", FormatSignificant(0.7812648577235584, 4) → "0.7813", 1.0 → "1". Does not round-trip.
std::string FormatSignificant(double value, int digits, std::string_view nan = {},
                              std::string_view inf = {});

/// The form of a figure in the summaries and tables people read (tuning, certification and
/// validation reports, their progress and comparison lines): FormatSignificant(value, 4).
/// `not_finite`, when given, stands for NaN and ±∞ (a table's "–"); else printf's text.
std::string FormatReported(double value, std::string_view not_finite = {});

/// For people, not files: `digits` digits after the decimal point (printf's "%.*f"):
/// FormatFixed(2.5, 3) → "2.500", FormatFixed(0.7812, 2) → "0.78".
std::string FormatFixed(double value, int digits, std::string_view nan = {},
                        std::string_view inf = {});

}  // namespace phri
