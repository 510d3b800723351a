// An enum's names for files and command lines, written once as a table of {value, name} pairs:
// both directions read the same table.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace phri {

template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
};

/// The name of `value` in `names`, "?" when the table lacks it.
template <class Enum, std::size_t N>
constexpr const char* NameOf(const EnumName<Enum> (&names)[N], Enum value) {
  for (const EnumName<Enum>& n : names) {
    if (n.value == value) return n.name;
  }
  return "?";
}

/// The value named `name` in `names`, nothing when no entry has that name.
template <class Enum, std::size_t N>
constexpr std::optional<Enum> ValueNamed(const EnumName<Enum> (&names)[N], std::string_view name) {
  for (const EnumName<Enum>& n : names) {
    if (name == n.name) return n.value;
  }
  return std::nullopt;
}

}  // namespace phri
