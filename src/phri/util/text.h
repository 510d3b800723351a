// Small text helpers shared by the option parsers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace phri {

/// "phi3, phi5,," → {"phi3", "phi5"}: splits at `separator`, trims spaces and tabs around each
/// item and drops empty ones.
std::vector<std::string> SplitList(std::string_view text, char separator = ',');

}  // namespace phri
