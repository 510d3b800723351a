// Text and file helpers the log readers share (csv_reader, mat_reader, assemble_dataset).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace phri::internal {

/// `s` without leading and trailing spaces, tabs and CR/FF/VT.
std::string_view Trim(std::string_view s);

/// Letters, digits and '_', not starting with a digit.
bool IsIdentifier(std::string_view s);

/// One of kCanonicalSignals.
bool IsCanonical(std::string_view name);

std::string Join(const std::vector<std::string>& items, const std::string& separator = ", ");

/// Shortest round-trip text (std::to_chars), for messages and notes.
std::string Num(double value);

enum class CellStatus { kOk, kEmpty, kNotFinite, kText, kOutOfRange };

/// A whole cell as a finite double (a leading '+' allowed).
CellStatus ParseNumber(std::string_view text, double* value);

/// The first `max_bytes` of a file (0: all of it). Throws std::runtime_error naming the path if
/// it is a directory or cannot be read.
std::string ReadPrefix(const std::string& path, size_t max_bytes);

/// Offset of the first byte that cannot be in a text file (NUL or a control character).
std::optional<size_t> FirstBinaryByte(std::string_view content);

}  // namespace phri::internal
