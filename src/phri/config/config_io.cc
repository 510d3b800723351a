#include "phri/config/config_io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"
#include "phri/util/yaml_scan.h"

namespace phri {
namespace {

using Json = nlohmann::ordered_json;
using DoublePair = std::array<double, 2>;

// ---------------------------------------------------------------------------------------------
// A parsed file as a format-neutral tree, so YAML and JSON share every check below.

struct RawNode {
  // Defined out of line: clang (with libstdc++) rejects the implicit constructor of a struct that
  // holds std::pair<std::string, RawNode> (the pair's explicit() check sees RawNode incomplete).
  RawNode();
  enum class Kind { kNull, kBool, kInt, kDouble, kString, kMap, kSeq };
  Kind kind = Kind::kNull;
  std::string text;  // scalar text as written (kBool, kInt, kDouble, kString)
  double number = 0.0;
  bool boolean = false;
  std::vector<std::pair<std::string, RawNode>> map;  // in file order (duplicates kept)
  std::vector<RawNode> seq;
  int line = 0;  // 1-based; 0 when unknown (JSON)
};
RawNode::RawNode() = default;

std::string Quote(const std::string& text) {
  std::string shown = text.size() > 40 ? text.substr(0, 40) + "…" : text;
  return "\"" + shown + "\"";
}

std::string Describe(const RawNode& node) {
  switch (node.kind) {
    case RawNode::Kind::kNull:
      return "an empty value";
    case RawNode::Kind::kBool:
      return "the bool " + node.text;
    case RawNode::Kind::kInt:
      return "the integer " + node.text;
    case RawNode::Kind::kDouble:
      return "the double " + node.text;
    case RawNode::Kind::kString:
      return "the string " + Quote(node.text);
    case RawNode::Kind::kMap:
      return "a map";
    case RawNode::Kind::kSeq:
      return "a sequence of " + std::to_string(node.seq.size()) + " element" +
             (node.seq.size() == 1 ? "" : "s");
  }
  return "?";
}

// Collects "source:line: message" lines.
class Problems {
 public:
  explicit Problems(std::string source) : source_(std::move(source)) {}
  void Add(int line, const std::string& message) {
    lines_.push_back(source_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                     message);
  }
  bool empty() const { return lines_.empty(); }
  void ThrowIfAny() const {
    if (!lines_.empty()) throw ConfigError(lines_);
  }

 private:
  std::string source_;
  std::vector<std::string> lines_;
};

// Classifies a plain (unquoted) YAML scalar the way rclcpp's parameter parser types it: bools
// true/false, integers (digits only), doubles (anything else strtod reads whole, plus YAML's
// .inf/.nan), else a string.
void ClassifyPlainScalar(const std::string& text, RawNode* node) {
  node->text = text;
  if (text == "true" || text == "false") {
    node->kind = RawNode::Kind::kBool;
    node->boolean = text == "true";
    return;
  }
  std::string_view digits(text);
  if (!digits.empty() && (digits[0] == '+' || digits[0] == '-')) digits.remove_prefix(1);
  if (!digits.empty() && std::all_of(digits.begin(), digits.end(), [](char ch) {
        return std::isdigit(static_cast<unsigned char>(ch));
      })) {
    node->kind = RawNode::Kind::kInt;
    node->number = std::strtod(text.c_str(), nullptr);
    return;
  }
  std::string_view number(text);
  const bool negative = !number.empty() && number[0] == '-';
  if (!number.empty() && (number[0] == '+' || number[0] == '-')) number.remove_prefix(1);
  static constexpr std::array<std::string_view, 3> kYamlInf = {".inf", ".Inf", ".INF"};
  static constexpr std::array<std::string_view, 3> kYamlNan = {".nan", ".NaN", ".NAN"};
  if (std::find(kYamlInf.begin(), kYamlInf.end(), number) != kYamlInf.end()) {
    node->kind = RawNode::Kind::kDouble;
    node->number = negative ? -std::numeric_limits<double>::infinity()
                            : std::numeric_limits<double>::infinity();
    return;
  }
  if (std::find(kYamlNan.begin(), kYamlNan.end(), number) != kYamlNan.end()) {
    node->kind = RawNode::Kind::kDouble;
    node->number = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  double value = 0.0;
  const char* end = number.data() + number.size();
  const auto result = std::from_chars(number.data(), end, value);
  if (!number.empty() && result.ec == std::errc() && result.ptr == end) {
    node->kind = RawNode::Kind::kDouble;
    node->number = negative ? -value : value;
    return;
  }
  if (!number.empty() && result.ec == std::errc::result_out_of_range && result.ptr == end) {
    node->kind = RawNode::Kind::kDouble;  // e.g. 1e999: keep it a double, bounds reject it
    node->number = std::strtod(text.c_str(), nullptr);
    return;
  }
  node->kind = RawNode::Kind::kString;
}

RawNode FromYaml(const YAML::Node& yaml, int line, Problems* problems) {
  RawNode node;
  node.line = yaml.Mark().line >= 0 ? yaml.Mark().line + 1 : line;
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      node.kind = RawNode::Kind::kNull;
      node.line = line;
      break;
    case YAML::NodeType::Scalar:
      if (yaml.Tag() == "?") {
        ClassifyPlainScalar(yaml.Scalar(), &node);
      } else {  // quoted ("!") or explicitly tagged: a string, as rclcpp reads it
        node.kind = RawNode::Kind::kString;
        node.text = yaml.Scalar();
      }
      break;
    case YAML::NodeType::Sequence:
      node.kind = RawNode::Kind::kSeq;
      for (const YAML::Node& element : yaml)
        node.seq.push_back(FromYaml(element, node.line, problems));
      break;
    case YAML::NodeType::Map:
      node.kind = RawNode::Kind::kMap;
      for (const auto& entry : yaml) {
        const int key_line = entry.first.Mark().line >= 0 ? entry.first.Mark().line + 1 : node.line;
        if (!entry.first.IsScalar()) {
          problems->Add(key_line, "map keys must be plain strings");
          continue;
        }
        RawNode value = FromYaml(entry.second, key_line, problems);
        value.line = key_line;  // report a value on the line of its key
        node.map.emplace_back(entry.first.Scalar(), std::move(value));
      }
      break;
  }
  return node;
}

RawNode FromJson(const Json& json) {
  RawNode node;
  switch (json.type()) {
    case Json::value_t::null:
    case Json::value_t::discarded:
      node.kind = RawNode::Kind::kNull;
      break;
    case Json::value_t::boolean:
      node.kind = RawNode::Kind::kBool;
      node.boolean = json.get<bool>();
      node.text = node.boolean ? "true" : "false";
      break;
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      node.kind = RawNode::Kind::kInt;
      node.number = json.get<double>();
      node.text = json.dump();
      break;
    case Json::value_t::number_float:
      node.kind = RawNode::Kind::kDouble;
      node.number = json.get<double>();
      node.text = json.dump();
      break;
    case Json::value_t::string:
      node.kind = RawNode::Kind::kString;
      node.text = json.get<std::string>();
      break;
    case Json::value_t::binary:
      node.kind = RawNode::Kind::kString;
      node.text = "<binary>";
      break;
    case Json::value_t::object:
      node.kind = RawNode::Kind::kMap;
      for (const auto& [key, value] : json.items()) node.map.emplace_back(key, FromJson(value));
      break;
    case Json::value_t::array:
      node.kind = RawNode::Kind::kSeq;
      for (const Json& element : json) node.seq.push_back(FromJson(element));
      break;
  }
  return node;
}

// Empty and binary files get a clear message rather than a parser's.
bool CheckText(const std::string& text, Problems* problems) {
  const auto nul = text.find('\0');
  if (nul != std::string::npos) {
    problems->Add(0, "not a text file (NUL byte at offset " + std::to_string(nul) +
                         "); expected a YAML or JSON configuration");
    return false;
  }
  if (std::all_of(text.begin(), text.end(),
                  [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); })) {
    problems->Add(0, "the file is empty; expected the node " + std::string(kConfigNodeName));
    return false;
  }
  return true;
}

RawNode ParseYamlTree(const std::string& text, Problems* problems) {
  if (!CheckText(text, problems)) return {};
  // Documents are counted by an event scan, not YAML::LoadAll (a stray ',' makes it loop).
  const YamlScan scan = ScanYaml(text, /*all_documents=*/true);
  if (!scan.syntax_error.empty()) {
    problems->Add(scan.error_line, "not valid YAML: " + scan.syntax_error + " (column " +
                                       std::to_string(scan.error_column) + ")");
    return {};
  }
  if (scan.stray_comma_line > 0) {
    problems->Add(scan.stray_comma_line, "not valid YAML: unexpected ',' (column " +
                                             std::to_string(scan.stray_comma_column) + ")");
    return {};
  }
  const std::size_t num_documents = static_cast<std::size_t>(scan.documents);
  if (num_documents == 1 && scan.first_alias_line > 0) {
    problems->Add(scan.first_alias_line,
                  "YAML aliases (*name) are not accepted: ROS 2 rejects them, and each one "
                  "repeats its anchor's values");
    return {};
  }
  YAML::Node document;
  try {
    if (num_documents == 1) document = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    problems->Add(
        e.mark.line >= 0 ? e.mark.line + 1 : 0,
        "not valid YAML: " + e.msg + " (column " + std::to_string(e.mark.column + 1) + ")");
    return {};
  }
  if (num_documents == 0) {
    problems->Add(0, "the file holds no YAML document");
    return {};
  }
  if (num_documents > 1) {
    problems->Add(
        0, "the file holds " + std::to_string(num_documents) + " YAML documents; expected one");
    return {};
  }
  return FromYaml(document, 1, problems);
}

RawNode ParseJsonTree(const std::string& text, Problems* problems) {
  if (!CheckText(text, problems)) return {};
  // nlohmann keeps only the last of duplicate keys: detect them while parsing.
  struct Scope {
    std::set<std::string> keys;
    std::string path;
    std::string last_key;
  };
  std::vector<Scope> scopes;
  std::vector<std::string> duplicates;
  auto callback = [&](int /*depth*/, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start: {
        std::string path;
        if (!scopes.empty()) {
          path = scopes.back().path.empty() ? scopes.back().last_key
                                            : scopes.back().path + "." + scopes.back().last_key;
        }
        scopes.push_back({{}, path, ""});
        break;
      }
      case Json::parse_event_t::object_end:
        if (!scopes.empty()) scopes.pop_back();
        break;
      case Json::parse_event_t::key:
        if (!scopes.empty() && parsed.is_string()) {
          Scope& scope = scopes.back();
          scope.last_key = parsed.get<std::string>();
          if (!scope.keys.insert(scope.last_key).second) {
            duplicates.push_back(scope.path.empty() ? scope.last_key
                                                    : scope.path + "." + scope.last_key);
          }
        }
        break;
      default:
        break;
    }
    return true;
  };
  Json json;
  try {
    json = Json::parse(text, callback);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for a number overflow
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    problems->Add(0, "not valid JSON: " + what);
    return {};
  }
  for (const std::string& key : duplicates) problems->Add(0, "duplicate key " + key);
  return FromJson(json);
}

// ---------------------------------------------------------------------------------------------
// Field metadata, from the single declaration.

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

const char* TypeName(FieldType type) {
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

std::vector<FieldInfo> Fields() {
  std::vector<FieldInfo> fields;
  const ControllerConfig config;
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto&, auto, auto,
                                const char*, const char*) {
    fields.push_back({key, FieldTypeOf<std::decay_t<decltype(field)>>()});
  });
  return fields;
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// ---------------------------------------------------------------------------------------------
// The tree → config step, shared by complete files and overlays.

class TreeReader {
 public:
  explicit TreeReader(Problems* problems) : problems_(problems), fields_(Fields()) {
    for (const FieldInfo& f : fields_) {
      field_keys_.insert(f.key);
      for (auto dot = f.key.find('.'); dot != std::string::npos; dot = f.key.find('.', dot + 1)) {
        groups_.insert(f.key.substr(0, dot));
      }
    }
  }

  // Checks the node structure and collects the parameter leaves; returns false when the
  // structure is too broken to look for parameters.
  bool ReadRoot(const RawNode& root) {
    if (root.kind != RawNode::Kind::kMap) {
      problems_->Add(root.line, "expected a map with the node " + std::string(kConfigNodeName) +
                                    " at the top, found " + Describe(root));
      return false;
    }
    const RawNode* node = nullptr;
    for (const auto& [key, value] : root.map) {
      if (key == kConfigNodeName) {
        if (node) problems_->Add(value.line, "duplicate node " + key);
        node = &value;
      } else {
        problems_->Add(value.line, "unknown node " + key + ": the file may only hold the node " +
                                       kConfigNodeName);
      }
    }
    if (!node) {
      problems_->Add(0, "missing the node " + std::string(kConfigNodeName));
      return false;
    }
    if (node->kind != RawNode::Kind::kMap) {
      problems_->Add(node->line, std::string(kConfigNodeName) +
                                     ": expected a map holding ros__parameters, found " +
                                     Describe(*node));
      return false;
    }
    const RawNode* params = nullptr;
    for (const auto& [key, value] : node->map) {
      if (key == "ros__parameters") {
        if (params) problems_->Add(value.line, "duplicate key ros__parameters");
        params = &value;
      } else {
        problems_->Add(value.line, std::string(kConfigNodeName) + "." + key +
                                       ": only ros__parameters may appear under the node");
      }
    }
    if (!params) {
      problems_->Add(node->line, std::string(kConfigNodeName) + ": missing ros__parameters");
      return false;
    }
    if (params->kind != RawNode::Kind::kMap) {
      problems_->Add(params->line,
                     "ros__parameters: expected a map of parameters, found " + Describe(*params));
      return false;
    }
    ReadGroup(*params, "");
    return true;
  }

  // Writes the leaves found into `config`; with `complete`, every field must be present.
  void Assign(ControllerConfig& config, bool complete) {
    VisitConfigFields(config, [&](const char* key, auto& field, const auto&, auto min, auto max,
                                  const char* unit, const char*) {
      using Field = std::decay_t<decltype(field)>;
      const auto it = leaves_.find(key);
      if (it == leaves_.end()) {
        if (complete) {
          const std::string range = std::is_same_v<Field, bool> ? "" : Range(min, max, unit);
          problems_->Add(0, "missing key " + std::string(key) + " (" +
                                TypeName(FieldTypeOf<Field>()) + range + ")");
        }
        return;
      }
      const RawNode& node = *it->second;
      if (!Convert(key, node, &field)) failed_.insert(key);
    });
  }

  int LineOf(const std::string& key) const {
    const auto it = leaves_.find(key);
    return it == leaves_.end() ? 0 : it->second->line;
  }
  bool Failed(const std::string& key) const { return failed_.count(key) > 0; }
  std::vector<std::string> Keys() const {
    std::vector<std::string> keys;
    for (const auto& [key, node] : leaves_) keys.push_back(key);
    return keys;
  }

 private:
  template <class T>
  static std::string Range(T min, T max, const char* unit) {
    std::string text = ", bounds [" + FormatShortest(static_cast<double>(min)) + ", " +
                       FormatShortest(static_cast<double>(max)) + "]";
    const std::string u(unit);
    if (!u.empty() && u != "-") text += " " + u;
    return text;
  }

  void ReadGroup(const RawNode& map, const std::string& prefix) {
    for (const auto& [name, value] : map.map) {
      const std::string key = prefix.empty() ? name : prefix + "." + name;
      const bool is_field = field_keys_.count(key) > 0;
      const bool is_group = groups_.count(key) > 0;
      if (value.kind == RawNode::Kind::kMap && is_group) {
        ReadGroup(value, key);
      } else if (is_field) {
        if (!leaves_.emplace(key, &value).second) {
          problems_->Add(value.line, "duplicate key " + key);
        }
      } else if (is_group) {
        problems_->Add(value.line, key + ": expected a group (a map of " + Members(key) +
                                       "), found " + Describe(value));
      } else {
        problems_->Add(value.line, "unknown key " + key + Suggestion(key));
      }
    }
  }

  std::string Members(const std::string& group) const {
    std::string list;
    for (const FieldInfo& f : fields_) {
      if (f.key.rfind(group + ".", 0) != 0) continue;
      list += (list.empty() ? "" : ", ") + f.key.substr(group.size() + 1);
    }
    return list;
  }

  std::string Suggestion(const std::string& key) const {
    std::string best;
    std::size_t best_distance = 3;  // suggest only close misspellings
    for (const FieldInfo& f : fields_) {
      const std::size_t d = EditDistance(key, f.key);
      if (d < best_distance) {
        best_distance = d;
        best = f.key;
      }
    }
    return best.empty() ? std::string() : " (did you mean " + best + "?)";
  }

  bool TypeError(const std::string& key, const RawNode& node, const std::string& expected) {
    problems_->Add(node.line, key + ": expected " + expected + ", found " + Describe(node));
    return false;
  }

  bool Convert(const std::string& key, const RawNode& node, double* out) {
    if (node.kind != RawNode::Kind::kDouble) {
      return TypeError(key, node, "a double written with a decimal point, e.g. 1.0");
    }
    *out = node.number;
    return true;
  }
  bool Convert(const std::string& key, const RawNode& node, int* out) {
    if (node.kind != RawNode::Kind::kInt) return TypeError(key, node, "an integer, e.g. 181");
    if (!(node.number >= std::numeric_limits<int>::min() &&
          node.number <= std::numeric_limits<int>::max())) {
      problems_->Add(node.line, key + " = " + node.text + " does not fit an int");
      return false;
    }
    *out = static_cast<int>(node.number);
    return true;
  }
  bool Convert(const std::string& key, const RawNode& node, bool* out) {
    if (node.kind != RawNode::Kind::kBool) return TypeError(key, node, "true or false");
    *out = node.boolean;
    return true;
  }
  bool Convert(const std::string& key, const RawNode& node, DoublePair* out) {
    const std::string expected = "a sequence of 2 doubles, e.g. [2.8, 1.8]";
    if (node.kind != RawNode::Kind::kSeq || node.seq.size() != out->size()) {
      return TypeError(key, node, expected);
    }
    DoublePair values{};
    bool ok = true;
    for (std::size_t i = 0; i < values.size(); ++i) {
      ok = Convert(key + "[" + std::to_string(i) + "]", node.seq[i], &values[i]) && ok;
    }
    if (ok) *out = values;
    return ok;
  }

  Problems* problems_;
  std::vector<FieldInfo> fields_;
  std::set<std::string> field_keys_;
  std::set<std::string> groups_;
  std::map<std::string, const RawNode*> leaves_;
  std::set<std::string> failed_;
};

// Reads `root` over `config` (complete: every key required), then validates the result.
void ReadConfigTree(const RawNode& root, bool complete, ControllerConfig& config,
                    Problems* problems, std::vector<std::string>* keys) {
  if (!problems->empty()) return;  // the text did not parse
  TreeReader reader(problems);
  if (!reader.ReadRoot(root)) {
    problems->ThrowIfAny();
    throw std::logic_error("ReadRoot failed without a message");
  }
  ControllerConfig result = config;
  reader.Assign(result, complete);
  for (const ConfigProblem& p : FindConfigProblems(result)) {
    if (!reader.Failed(p.key)) problems->Add(reader.LineOf(p.key), p.message);
  }
  problems->ThrowIfAny();
  config = result;
  if (keys) *keys = reader.Keys();
}

enum class Format { kYaml, kJson };

bool EndsWith(const std::string& text, const std::string& suffix) {
  if (text.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), text.rbegin(), [](char a, char b) {
    return std::tolower(static_cast<unsigned char>(a)) ==
           std::tolower(static_cast<unsigned char>(b));
  });
}

Format FormatOf(const std::string& path, const std::string* text) {
  if (EndsWith(path, ".json")) return Format::kJson;
  if (EndsWith(path, ".yaml") || EndsWith(path, ".yml")) return Format::kYaml;
  if (text) {
    const auto first = text->find_first_not_of(" \t\r\n");
    if (first != std::string::npos && (*text)[first] == '{') return Format::kJson;
  }
  return Format::kYaml;
}

std::string ReadFileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError({path + ": cannot read the file: " + std::strerror(errno)});
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw ConfigError({path + ": error while reading the file"});
  return buffer.str();
}

void ParseInto(const std::string& text, const std::string& source, Format format, bool complete,
               ControllerConfig& config, std::vector<std::string>* keys = nullptr) {
  Problems problems(source);
  const RawNode root =
      format == Format::kJson ? ParseJsonTree(text, &problems) : ParseYamlTree(text, &problems);
  problems.ThrowIfAny();
  ReadConfigTree(root, complete, config, &problems, keys);
}

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) {
    if (!text.empty()) text += '\n';
    text += line;
  }
  return text;
}

// Splits "a.b.c" into {"a", "b", "c"}.
std::vector<std::string> SplitKey(const std::string& key) {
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

std::string EscapeMarkdown(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

}  // namespace

ConfigError::ConfigError(std::vector<std::string> problems)
    : std::runtime_error(JoinLines(problems)), problems_(std::move(problems)) {}

ControllerConfig ParseConfigYaml(const std::string& text, const std::string& source) {
  ControllerConfig config;
  ParseInto(text, source, Format::kYaml, /*complete=*/true, config);
  return config;
}

ControllerConfig ParseConfigJson(const std::string& text, const std::string& source) {
  ControllerConfig config;
  ParseInto(text, source, Format::kJson, /*complete=*/true, config);
  return config;
}

ControllerConfig LoadConfigFile(const std::string& path) {
  const std::string text = ReadFileText(path);
  ControllerConfig config;
  ParseInto(text, path, FormatOf(path, &text), /*complete=*/true, config);
  return config;
}

void ApplyConfigOverlayYaml(ControllerConfig& base, const std::string& text,
                            const std::string& source) {
  ParseInto(text, source, Format::kYaml, /*complete=*/false, base);
}

void ApplyConfigOverlayJson(ControllerConfig& base, const std::string& text,
                            const std::string& source) {
  ParseInto(text, source, Format::kJson, /*complete=*/false, base);
}

void ApplyConfigOverlay(ControllerConfig& base, const std::string& path,
                        std::vector<std::string>* keys) {
  const std::string text = ReadFileText(path);
  ParseInto(text, path, FormatOf(path, &text), /*complete=*/false, base, keys);
}

namespace {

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
    // A UTF-8 sequence: its length from the lead byte, then continuation bytes, no overlong
    // form, no surrogate, at most U+10FFFF.
    const size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 0;
    uint32_t cp = n == 4 ? c & 0x07u : n == 3 ? c & 0x0Fu : c & 0x1Fu;
    bool valid = n >= 2 && c <= 0xF4 && i + n <= line.size();
    for (size_t k = 1; valid && k < n; ++k) {
      const auto cc = static_cast<unsigned char>(line[i + k]);
      valid = (cc & 0xC0) == 0x80;
      cp = (cp << 6) | (cc & 0x3Fu);
    }
    const uint32_t min = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
    valid = valid && cp >= min && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!valid) {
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

std::string ConfigToYaml(const ControllerConfig& config, const std::string& header_comment) {
  std::string out;
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    for (std::string line; std::getline(lines, line);) {
      out += line.empty() ? "#\n" : "# " + CommentLine(line) + "\n";
    }
  }
  out += std::string(kConfigNodeName) + ":\n  ros__parameters:\n";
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

std::string ConfigToJson(const ControllerConfig& config) {
  Json params = Json::object();
  VisitConfigFields(config, [&](const char* key, const auto& field, const auto&, auto, auto,
                                const char*, const char*) {
    Json* group = &params;
    const std::vector<std::string> parts = SplitKey(key);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) group = &(*group)[parts[i]];
    (*group)[parts.back()] = JsonValue(field);
  });
  Json root;
  root[kConfigNodeName]["ros__parameters"] = std::move(params);
  return root.dump(2) + "\n";
}

std::string ConfigFileText(const std::string& path, const ControllerConfig& config,
                           const std::string& header_comment) {
  std::vector<std::string> lines;
  for (const ConfigProblem& p : FindConfigProblems(config)) {
    lines.push_back(path + ": refusing to write an invalid configuration: " + p.message);
  }
  if (!lines.empty()) throw ConfigError(lines);
  return FormatOf(path, nullptr) == Format::kJson ? ConfigToJson(config)
                                                  : ConfigToYaml(config, header_comment);
}

void SaveConfigFile(const std::string& path, const ControllerConfig& config,
                    const std::string& header_comment) {
  WriteFileAtomically(path, ConfigFileText(path, config, header_comment));
}

std::string ConfigDocsMarkdown() {
  const ControllerConfig paper = PaperPreset();
  std::string md;
  md +=
      "<!-- Generated by `phri config docs` from VisitConfigFields "
      "(src/phri/config/controller_config.h). Do not edit: a test compares this file with "
      "the generated text. -->\n";
  md += "# Configuration\n\n";
  md +=
      "The runtime controller (`phri::Controller`) is built from one `ControllerConfig`. Every "
      "field is declared once, in `VisitConfigFields()` in "
      "`src/phri/config/controller_config.h`, with its key, type, default, bounds, unit and "
      "description; that declaration drives loading, validation, saving and this page.\n\n";
  md += "## File format\n\n";
  md +=
      "A configuration file is a ROS 2 parameter file for the node `phri_controller`, so a "
      "robot program can pass it to its node as is. Groups nest by the dotted key below "
      "(`human.damping` is `damping` inside `human`). The same tree is accepted as JSON: "
      "`{\"phri_controller\": {\"ros__parameters\": {...}}}`; the format follows the "
      "extension (`.yaml`/`.yml`, `.json`).\n\n";
  md +=
      "```yaml\n"
      "phri_controller:\n"
      "  ros__parameters:\n"
      "    sample_time: 0.1\n"
      "    human:\n"
      "      mass: 0.1\n"
      "      damping: 1.0\n"
      "    dynamic:\n"
      "      k_d: [2.8, 1.8]\n"
      "    # ... every other key of the tables below\n"
      "```\n\n";
  md +=
      "Loading is strict and reports every problem at once, one line each naming the file, "
      "the line, the key and the bound, e.g. `gains.yaml:6: human.damping = -1.5 is out of "
      "bounds [0.01, 100] (1)`:\n\n";
  md += "- only `ros__parameters` may sit under the node, and only the node at the top;\n";
  md += "- unknown keys are rejected (with a suggestion for a near miss);\n";
  md +=
      "- doubles must be written with a decimal point (`1.0`, not `1`: rclcpp types `1` as an "
      "integer and rejects it for a double parameter; the JSON form follows the same rule), "
      "bools are `true`/`false`, arrays are sequences of exactly two doubles;\n";
  md +=
      "- a controller file must be complete: every missing key is named. A partial file (an "
      "*overlay*, e.g. only a `robot` section) is applied over a preset or another file with "
      "`ApplyConfigOverlay()` (`--overlay FILE` on the command line);\n";
  md +=
      "- values must lie within the bounds below (inclusive) and satisfy the cross-field "
      "rules.\n\n";
  md +=
      "Files are written with round-trip precision, doubles always with a decimal point, "
      "atomically (a temporary file in the same directory, then a rename); an invalid "
      "configuration is never written.\n\n";
  md +=
      "Commands: `phri config show --preset paper [--format yaml|json]` prints a "
      "configuration, `phri config validate FILE...` checks files (exit 0 and `FILE: valid`, "
      "else the reasons and a non-zero exit), `phri config docs` prints this page.\n\n";
  md += "## Units of the human admittance\n\n";
  md +=
      "Eq. 1 is used with the force divided by `human.force_scale` (default 100 N, the force "
      "sensor range): u_VIFH = (f_H / force_scale) cos θ̃ / (M_h s + D_h). The paper's "
      "`M_h = " +
      FormatShortest(paper.human.mass) + "`, `D_h = " + FormatShortest(paper.human.damping) +
      "` are thus used verbatim, and a full-scale push gives 1/D_h m/s. In SI units the "
      "admittance has mass M_h · force_scale = " +
      FormatShortest(paper.human.mass * paper.human.force_scale) +
      " kg and damping D_h · force_scale = " +
      FormatShortest(paper.human.damping * paper.human.force_scale) +
      " N·s/m; its time constant is M_h / D_h = " +
      FormatShortest(paper.human.mass / paper.human.damping) + " s.\n\n";
  md += "## Presets\n\n";
  md +=
      "`paper`: the values of the paper's section 5 (and φ of section 4.2); quantities the "
      "paper does not give take the defaults below, which are the same values.\n\n";
  md += "## Cross-field rules\n\n";
  for (const std::string& rule : CrossFieldRuleDescriptions()) md += "- " + rule + "\n";
  md += "\n## Parameters\n";

  static const std::map<std::string, std::string> kGroupTitles = {
      {"", "General"},
      {"robot", "`robot`: dynamic model φ1..φ6 (eq. 33–36)"},
      {"human", "`human`: human intention admittance (eq. 1)"},
      {"kinematic", "`kinematic`: kinematic controller (eq. 13–14)"},
      {"dynamic", "`dynamic`: dynamic compensation (eq. 37–38)"},
      {"obstacle", "`obstacle`: obstacle field from the laser scan (eq. 2–8)"},
      {"laser", "`laser`: scanner geometry and validity"},
      {"sensors", "`sensors`: sensor validity"},
      {"limits", "`limits`: output saturation"},
      {"filters", "`filters`: α-β-γ filters (Kalata 1984)"},
  };
  std::string current_group = "\x01";
  VisitConfigFields(paper, [&](const char* key, const auto& field, const auto& def, auto min,
                               auto max, const char* unit, const char* desc) {
    using Field = std::decay_t<decltype(field)>;
    const std::string k(key);
    const auto dot = k.find('.');
    const std::string group = dot == std::string::npos ? "" : k.substr(0, dot);
    if (group != current_group) {
      current_group = group;
      const auto title = kGroupTitles.find(group);
      md += "\n### " + (title != kGroupTitles.end() ? title->second : "`" + group + "`") + "\n\n";
      md += "| key | type | default | bounds | unit | description |\n";
      md += "|---|---|---|---|---|---|\n";
    }
    std::string bounds = "—";
    if constexpr (!std::is_same_v<Field, bool>) {
      bounds = "[" + FormatShortest(static_cast<double>(min)) + ", " +
               FormatShortest(static_cast<double>(max)) + "]";
      if constexpr (std::is_same_v<Field, DoublePair>) bounds += " each";
    }
    md += "| `" + k + "` | " + TypeName(FieldTypeOf<Field>()) + " | `" + YamlValue(def) + "` | " +
          bounds + " | " + (std::string(unit) == "-" ? "—" : EscapeMarkdown(unit)) + " | " +
          EscapeMarkdown(desc) + " |\n";
  });
  md += "\n## Example: the paper preset\n\n";
  md += "`phri config show --preset paper` prints:\n\n```yaml\n" + ConfigToYaml(paper) + "```\n";
  return md;
}

}  // namespace phri
