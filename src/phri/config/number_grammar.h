// The one number grammar of every file phri reads (controller configurations, scenarios,
// operator profiles, tuning specs): what a plain YAML scalar is, decided in one place.
//
// A plain (unquoted, untagged) scalar is typed as ROS 2's parameter parser types it
// (rcl_yaml_param_parser): a bool word, else an integer when strtoll with base 0 reads the whole
// text (`181`, `+1`, `-3`, `0x10`), else a double when strtod does (`1.0`, `.5`, `1e3`, `1E-3`,
// `0x1p3`, `inf`, `nan`) or it is one of YAML's `.inf`/`.nan` forms, else a string (`1_000`,
// `1,5`, `0o17`). The forms where that typing differs from what the text seems to say, or from
// what a YAML 1.2 core-schema reader makes of it, carry a caveat and are refused by every reader:
// a leading 0 (`010` is octal 8 to ROS 2, 10 to YAML 1.2; `08` a double), the bool words other
// than true/false (`yes`, `on`: bools to ROS 2, strings to YAML 1.2), an integer beyond 64 bits
// (a double to ROS 2), a number beyond a double's range (a string to ROS 2), and a tag
// (`!!float 1`: ROS 2 ignores tags). Quoted scalars are strings, never numbers. Non-finite
// values (`inf`, `.nan`) are numbers of the grammar; every field then refuses them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace phri {

/// Why a scalar that the grammar types is still refused (kNone: it is not).
enum class ScalarCaveat {
  kNone,
  kLeadingZero,  // 010 (ROS 2: octal, the integer 8), 0181 and 08 (not octal: a double)
  kBoolWord,     // yes/no/on/off/y/n...: a bool to ROS 2, a string to YAML 1.2
  kIntOverflow,  // an integer literal beyond int64: a double to ROS 2
  kOutOfRange,   // a number beyond a double's range: strtod reports ERANGE, ROS 2 a string
  kTag,          // !!float 1 etc.: ROS 2 ignores tags (Jazzy honours !!str, Humble not even it)
};

/// A plain scalar as the grammar types it.
struct TypedScalar {
  enum class Kind { kBool, kInt, kDouble, kString };
  Kind kind = Kind::kString;
  double number = 0.0;       // kInt (as a double) and kDouble
  std::int64_t integer = 0;  // kInt
  bool boolean = false;      // kBool
  ScalarCaveat caveat = ScalarCaveat::kNone;
};

/// Types a plain scalar (see the top of this file). The one function that decides what a number
/// is; every reader calls it.
TypedScalar TypeRosScalar(std::string_view text);

/// The number a plain scalar holds, when the grammar types it as an integer or a double without
/// a caveat (so `inf` and `.nan` are numbers: callers that need a finite one check it).
std::optional<double> ParseNumber(std::string_view text);

/// The integer a plain scalar holds, when the grammar types it as an integer without a caveat.
std::optional<std::int64_t> ParseInteger(std::string_view text);

/// The bool a plain scalar holds, when the grammar types it as a bool without a caveat
/// (true/false, True/False, TRUE/FALSE).
std::optional<bool> ParseBool(std::string_view text);

}  // namespace phri
