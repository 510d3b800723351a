// What the configuration reader, writers and docs generator share (private to src/phri/config):
// field types from VisitConfigFields, the file format of a path, node-name checks, dotted keys
// and the YAML text of a value.
#pragma once

#include <algorithm>
#include <array>
#include <cctype>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/util/number_format.h"

namespace phri::internal {

using DoublePair = std::array<double, 2>;

enum class FieldType { kDouble, kInt, kBool, kDoublePair };

struct FieldInfo {
  std::string key;
  FieldType type;
};

template <class T>
constexpr FieldType FieldTypeOf() {
  if constexpr (std::is_same_v<T, double>) {
    return FieldType::kDouble;
  } else if constexpr (std::is_same_v<T, int>) {
    return FieldType::kInt;
  } else if constexpr (std::is_same_v<T, bool>) {
    return FieldType::kBool;
  } else {
    static_assert(std::is_same_v<T, DoublePair>, "unsupported config field type");
    return FieldType::kDoublePair;
  }
}

inline const char* TypeName(FieldType type) {
  switch (type) {
    case FieldType::kDouble:
      return "double";
    case FieldType::kInt:
      return "int";
    case FieldType::kBool:
      return "bool";
    case FieldType::kDoublePair:
      return "double[2]";
  }
  return "?";
}

inline std::vector<FieldInfo> Fields() {
  std::vector<FieldInfo> fields;
  const ControllerConfig config;
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto&, auto, auto,
                                const char*, const char*) {
    fields.push_back({key, FieldTypeOf<std::decay_t<decltype(field)>>()});
  });
  return fields;
}

enum class Format { kYaml, kJson };

inline bool EndsWith(const std::string& text, const std::string& suffix) {
  if (text.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), text.rbegin(), [](char a, char b) {
    return std::tolower(static_cast<unsigned char>(a)) ==
           std::tolower(static_cast<unsigned char>(b));
  });
}

inline Format FormatOf(const std::string& path, const std::string* text) {
  if (EndsWith(path, ".json")) return Format::kJson;
  if (EndsWith(path, ".yaml") || EndsWith(path, ".yml")) return Format::kYaml;
  if (text) {
    const auto first = text->find_first_not_of(" \t\r\n");
    if (first != std::string::npos && (*text)[first] == '{') return Format::kJson;
  }
  return Format::kYaml;
}

inline void CheckNodeName(const std::string& node) {
  const std::string problem = NodeNameProblem(node);
  if (!problem.empty()) throw std::invalid_argument("node name \"" + node + "\": " + problem);
}

// Splits "a.b.c" into {"a", "b", "c"}.
inline std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', start)) {
    parts.push_back(key.substr(start, dot - start));
    start = dot + 1;
  }
  parts.push_back(key.substr(start));
  return parts;
}

template <class T>
std::string YamlValue(const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    return FormatDoubleWithPoint(value);
  } else if constexpr (std::is_same_v<T, int>) {
    return std::to_string(value);
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else {
    static_assert(std::is_same_v<T, DoublePair>, "unsupported config field type");
    return "[" + FormatDoubleWithPoint(value[0]) + ", " + FormatDoubleWithPoint(value[1]) + "]";
  }
}

}  // namespace phri::internal
