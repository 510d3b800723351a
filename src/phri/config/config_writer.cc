// Writing ControllerConfig files: ROS 2 parameter YAML and JSON (formats in config_io.h).
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "phri/config/config_fields.h"
#include "phri/config/config_io.h"
#include "phri/config/document_tree.h"
#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"

namespace phri {
namespace {

using Json = nlohmann::ordered_json;
using internal::CheckNodeName;
using internal::DecodeUtf8;
using internal::DoublePair;
using internal::Format;
using internal::FormatOf;
using internal::SplitKey;
using internal::YamlValue;

template <class T>
Json JsonValue(const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    if (!std::isfinite(value)) return nullptr;  // JSON has no inf/nan; loading rejects null
    return value;
  } else if constexpr (std::is_same_v<T, DoublePair>) {
    return Json::array({JsonValue(value[0]), JsonValue(value[1])});
  } else {
    return value;
  }
}

// One line of a header comment as text every YAML reader accepts: ROS 2's parser (libyaml)
// rejects the whole file when a comment is not valid UTF-8 or holds a character YAML does not
// allow (control characters, U+FEFF, U+FFFE/U+FFFF), and a carriage return or a YAML line
// break (U+0085, U+2028, U+2029) would end the comment early. Each such byte or character is
// written as \xNN / \u{NNNN} instead, and a backslash as \\, so the original text can be read
// back from the comment (a Latin-1 "caf\xe9" stays recognisable).
std::string CommentLine(std::string_view line) {
  std::string out;
  auto escape_byte = [&](unsigned char c) {
    char buffer[8];
    std::snprintf(buffer, sizeof buffer, "\\x%02x", c);
    out += buffer;
  };
  for (size_t i = 0; i < line.size();) {
    const auto c = static_cast<unsigned char>(line[i]);
    if (c == '\\') {
      out += "\\\\";
      ++i;
      continue;
    }
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t') || c == 0x7f) {
        escape_byte(c);
      } else {
        out += static_cast<char>(c);
      }
      ++i;
      continue;
    }
    uint32_t cp = 0;
    const size_t n = DecodeUtf8(line, i, &cp);
    if (n == 0) {
      escape_byte(c);
      ++i;
      continue;
    }
    const bool allowed = !(cp >= 0x80 && cp <= 0x9F) && cp != 0x2028 && cp != 0x2029 &&
                         cp != 0xFEFF && cp != 0xFFFE && cp != 0xFFFF;
    if (allowed) {
      out.append(line.substr(i, n));
    } else {
      char buffer[16];
      std::snprintf(buffer, sizeof buffer, "\\u{%04X}", static_cast<unsigned>(cp));
      out += buffer;
    }
    i += n;
  }
  return out;
}

}  // namespace

std::string ConfigToYaml(const ControllerConfig& config, const std::string& header_comment,
                         const std::string& node) {
  CheckNodeName(node);
  std::string out;
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    for (std::string line; std::getline(lines, line);) {
      out += line.empty() ? "#\n" : "# " + CommentLine(line) + "\n";
    }
  }
  out += node + ":\n  ros__parameters:\n";
  std::vector<std::string> open;  // groups currently open, outermost first
  std::set<std::string> closed;
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto&, auto, auto,
                                const char*, const char*) {
    std::vector<std::string> parts = SplitKey(key);
    const std::string name = parts.back();
    parts.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    for (std::size_t depth = open.size(); depth > common; --depth) {
      std::string path;
      for (std::size_t i = 0; i < depth; ++i) path += (i ? "." : "") + open[i];
      closed.insert(path);
    }
    open.resize(common);
    for (std::size_t i = common; i < parts.size(); ++i) {
      open.push_back(parts[i]);
      std::string path;
      for (std::size_t j = 0; j < open.size(); ++j) path += (j ? "." : "") + open[j];
      if (closed.count(path)) {
        throw std::logic_error("VisitConfigFields declares the group " + path +
                               " in two places; its fields must be contiguous");
      }
      out += std::string(4 + 2 * i, ' ') + parts[i] + ":\n";
    }
    out += std::string(4 + 2 * parts.size(), ' ') + name + ": " + YamlValue(field) + "\n";
  });
  return out;
}

std::string ConfigToJson(const ControllerConfig& config, const std::string& node) {
  CheckNodeName(node);
  Json params = Json::object();
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto&, auto, auto,
                                const char*, const char*) {
    Json* group = &params;
    const std::vector<std::string> parts = SplitKey(key);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) group = &(*group)[parts[i]];
    (*group)[parts.back()] = JsonValue(field);
  });
  Json root;
  root[node]["ros__parameters"] = std::move(params);
  return root.dump(2) + "\n";
}

std::string ConfigFileText(const std::string& path, const ControllerConfig& config,
                           const std::string& header_comment, const std::string& node) {
  CheckNodeName(node);
  std::vector<std::string> lines;
  for (const ConfigProblem& p : FindConfigProblems(config)) {
    lines.push_back(path + ": refusing to write an invalid configuration: " + p.message);
  }
  if (!lines.empty()) throw ConfigError(lines);
  return FormatOf(path, nullptr) == Format::kJson ? ConfigToJson(config, node)
                                                  : ConfigToYaml(config, header_comment, node);
}

void SaveConfigFile(const std::string& path, const ControllerConfig& config,
                    const std::string& header_comment, const std::string& node) {
  WriteFileAtomically(path, ConfigFileText(path, config, header_comment, node));
}

}  // namespace phri
