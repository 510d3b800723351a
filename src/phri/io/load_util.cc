#include "phri/io/load_util.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "phri/io/dataset_loader.h"

namespace phri::internal {

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\f\v");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\f\v");
  return s.substr(first, last - first + 1);
}

bool IsIdentifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool IsCanonical(std::string_view name) {
  return std::find(std::begin(kCanonicalSignals), std::end(kCanonicalSignals), name) !=
         std::end(kCanonicalSignals);
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

std::string Num(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

CellStatus ParseNumber(std::string_view text, double* value) {
  if (text.empty()) return CellStatus::kEmpty;
  if (text.front() == '+') text.remove_prefix(1);
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (result.ec == std::errc::result_out_of_range) return CellStatus::kOutOfRange;
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    return CellStatus::kText;
  }
  return std::isfinite(*value) ? CellStatus::kOk : CellStatus::kNotFinite;
}

std::string ReadPrefix(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error("cannot read " + path + ": is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::string content;
  if (max_bytes == 0) {
    std::ostringstream buffer;
    buffer << in.rdbuf();
    content = buffer.str();
  } else {
    content.resize(max_bytes);
    in.read(content.data(), static_cast<std::streamsize>(max_bytes));
    content.resize(static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path + ": I/O error");
  return content;
}

std::optional<size_t> FirstBinaryByte(std::string_view content) {
  for (size_t i = 0; i < content.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(content[i]);
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v')) {
      return i;
    }
  }
  return std::nullopt;
}

}  // namespace phri::internal
