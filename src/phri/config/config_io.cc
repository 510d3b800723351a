#include "phri/config/config_io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "phri/config/number_grammar.h"
#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"
#include "phri/util/yaml_scan.h"

namespace phri {
namespace {

using Json = nlohmann::ordered_json;
using DoublePair = std::array<double, 2>;

// ---------------------------------------------------------------------------------------------
// A parsed file as a format-neutral tree, so YAML and JSON share every check below.

using Caveat = ScalarCaveat;

struct RawNode {
  // Defined out of line: clang (with libstdc++) rejects the implicit constructor of a struct that
  // holds std::pair<std::string, RawNode> (the pair's explicit() check sees RawNode incomplete).
  RawNode();
  enum class Kind { kNull, kBool, kInt, kDouble, kString, kMap, kSeq };
  Kind kind = Kind::kNull;
  std::string text;  // scalar text as written (kBool, kInt, kDouble, kString)
  double number = 0.0;
  std::int64_t integer = 0;  // kInt
  bool boolean = false;
  std::vector<std::pair<std::string, RawNode>> map;  // in file order (duplicates kept)
  std::vector<RawNode> seq;
  int line = 0;  // 1-based; 0 when unknown (JSON)
  Caveat caveat = Caveat::kNone;
  std::string tag;  // an explicit tag on a scalar (`!!float`), as written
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
      return "the bool " + node.text +
             (node.text == "true" || node.text == "false"
                  ? std::string()
                  : std::string(" (") + (node.boolean ? "true" : "false") + " to ROS 2)");
    case RawNode::Kind::kInt:
      return "the integer " + node.text +
             (node.text == std::to_string(node.integer)
                  ? std::string()
                  : " (" + std::to_string(node.integer) + ")");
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

// The length of the UTF-8 sequence at text[i] and its code point, or 0 when it is not valid
// UTF-8 (a bad lead or continuation byte, an overlong form, a surrogate, beyond U+10FFFF).
std::size_t DecodeUtf8(std::string_view text, std::size_t i, std::uint32_t* cp) {
  const auto c = static_cast<unsigned char>(text[i]);
  if (c < 0x80) {
    *cp = c;
    return 1;
  }
  const std::size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 0;
  std::uint32_t value = n == 4 ? c & 0x07u : n == 3 ? c & 0x0Fu : c & 0x1Fu;
  bool valid = n >= 2 && c <= 0xF4 && i + n <= text.size();
  for (std::size_t k = 1; valid && k < n; ++k) {
    const auto cc = static_cast<unsigned char>(text[i + k]);
    valid = (cc & 0xC0) == 0x80;
    value = (value << 6) | (cc & 0x3Fu);
  }
  const std::uint32_t min = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
  valid = valid && value >= min && value <= 0x10FFFF && !(value >= 0xD800 && value <= 0xDFFF);
  if (!valid) return 0;
  *cp = value;
  return n;
}

// Whether YAML (and so libyaml, under ROS 2's parser) allows the character in a stream: tab,
// line breaks, printable ASCII, NEL, and the rest of Unicode but C1 controls, surrogates and
// U+FFFE/U+FFFF (U+FEFF only as the byte order mark at the start).
bool YamlAllows(std::uint32_t cp, bool at_start) {
  if (cp < 0x80) return cp == '\t' || cp == '\n' || cp == '\r' || (cp >= 0x20 && cp != 0x7F);
  if (cp == 0x85) return true;
  if (cp < 0xA0) return false;
  if (cp == 0xFEFF) return at_start;
  return cp != 0xFFFE && cp != 0xFFFF;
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

// Types a plain (unquoted, untagged) YAML scalar with the one number grammar
// (number_grammar.h: ROS 2's parameter parser's rules); `caveat` marks the forms every reader
// refuses although ROS 2 reads them.
void TypeRosScalar(const std::string& text, RawNode* node) {
  const TypedScalar typed = phri::TypeRosScalar(text);
  node->text = text;
  node->number = typed.number;
  node->integer = typed.integer;
  node->boolean = typed.boolean;
  node->caveat = typed.caveat;
  switch (typed.kind) {
    case TypedScalar::Kind::kBool:
      node->kind = RawNode::Kind::kBool;
      break;
    case TypedScalar::Kind::kInt:
      node->kind = RawNode::Kind::kInt;
      break;
    case TypedScalar::Kind::kDouble:
      node->kind = RawNode::Kind::kDouble;
      break;
    case TypedScalar::Kind::kString:
      node->kind = RawNode::Kind::kString;
      break;
  }
}

// yaml-cpp reads `~` and `null` as null, which ROS 2 reads as strings (only an empty value is
// "no value" to it): the text at the node's mark tells them apart.
bool IsWrittenNull(const std::string& text, const YAML::Mark& mark, int key_line) {
  if (mark.pos < 0 || static_cast<std::size_t>(mark.pos) >= text.size()) return false;
  if (key_line > 0 && mark.line + 1 != key_line) return false;  // an empty value: the next key
  const std::string_view rest = std::string_view(text).substr(static_cast<std::size_t>(mark.pos));
  for (const std::string_view word : {"~", "null", "Null", "NULL"}) {
    if (rest.substr(0, word.size()) != word) continue;
    if (rest.size() == word.size() ||
        std::string_view(" \t\r\n,]}").find(rest[word.size()]) != std::string_view::npos) {
      return true;
    }
  }
  return false;
}

// The tag written on a scalar ("" when none): yaml-cpp gives "?" for a plain scalar and "!" for
// a quoted one or the non-specific tag `!`, else the resolved tag.
std::string WrittenTag(const YAML::Node& yaml, const std::string& text) {
  const std::string& tag = yaml.Tag();
  if (tag == "?") return "";
  if (tag == "!") {
    const auto pos = static_cast<std::size_t>(std::max(0, yaml.Mark().pos));
    return pos < text.size() && text[pos] == '!' ? "!" : "";
  }
  static const std::string kCore = "tag:yaml.org,2002:";
  return tag.rfind(kCore, 0) == 0 ? "!!" + tag.substr(kCore.size()) : tag;
}

RawNode FromYaml(const YAML::Node& yaml, int line, const std::string& text, Problems* problems) {
  RawNode node;
  node.line = yaml.Mark().line >= 0 ? yaml.Mark().line + 1 : line;
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      if (IsWrittenNull(text, yaml.Mark(), line)) {
        node.kind = RawNode::Kind::kString;
        const auto pos = static_cast<std::size_t>(yaml.Mark().pos);
        node.text = text[pos] == '~' ? "~" : text.substr(pos, 4);
        break;
      }
      node.kind = RawNode::Kind::kNull;
      node.line = line;
      break;
    case YAML::NodeType::Scalar:
      node.tag = WrittenTag(yaml, text);
      if (yaml.Tag() == "?" || !node.tag.empty()) {
        TypeRosScalar(yaml.Scalar(), &node);  // ROS 2 ignores tags: typed as if plain
        if (!node.tag.empty()) node.caveat = Caveat::kTag;
      } else {  // quoted: always a string to ROS 2
        node.kind = RawNode::Kind::kString;
        node.text = yaml.Scalar();
      }
      break;
    case YAML::NodeType::Sequence:
      node.kind = RawNode::Kind::kSeq;
      for (const YAML::Node& element : yaml) {
        node.seq.push_back(FromYaml(element, 0, text, problems));
        if (node.seq.back().line == 0) node.seq.back().line = node.line;
      }
      break;
    case YAML::NodeType::Map:
      node.kind = RawNode::Kind::kMap;
      for (const auto& entry : yaml) {
        const int key_line = entry.first.Mark().line >= 0 ? entry.first.Mark().line + 1 : node.line;
        if (!entry.first.IsScalar()) {
          problems->Add(key_line, "map keys must be plain strings");
          continue;
        }
        RawNode value = FromYaml(entry.second, key_line, text, problems);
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
      if (json.is_number_unsigned()) {
        const auto value = json.get<std::uint64_t>();
        constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
        node.integer = static_cast<std::int64_t>(std::min(value, kMax));
      } else {
        node.integer = json.get<std::int64_t>();
      }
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

// Empty and binary files get a clear message rather than a parser's, and so does text that ROS
// 2's parser (libyaml) refuses as a whole: bytes that are not UTF-8, or characters YAML does not
// allow (control characters), even inside a comment.
bool CheckText(const std::string& text, const std::string& node, Problems* problems) {
  const auto nul = text.find('\0');
  if (nul != std::string::npos) {
    problems->Add(0, "not a text file (NUL byte at offset " + std::to_string(nul) +
                         "); expected a YAML or JSON configuration");
    return false;
  }
  if (std::all_of(text.begin(), text.end(),
                  [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); })) {
    problems->Add(0, "the file is empty; expected the node " + node);
    return false;
  }
  int line = 1;
  for (std::size_t i = 0; i < text.size();) {
    std::uint32_t cp = 0;
    const std::size_t n = DecodeUtf8(text, i, &cp);
    if (n == 0 || !YamlAllows(cp, i == 0)) {
      char shown[16];
      if (n == 0) {
        std::snprintf(shown, sizeof shown, "byte 0x%02X",
                      static_cast<unsigned>(static_cast<unsigned char>(text[i])));
      } else {
        std::snprintf(shown, sizeof shown, "U+%04X", static_cast<unsigned>(cp));
      }
      problems->Add(line,
                    std::string(shown) +
                        (n == 0 ? " is not valid UTF-8" : " is a character YAML does not allow") +
                        ": ROS 2's parameter parser rejects the whole file for it (also "
                        "inside a comment)");
      return false;
    }
    if (text[i] == '\n') ++line;
    i += n;
  }
  return true;
}

RawNode ParseYamlTree(const std::string& text, const std::string& node, Problems* problems) {
  if (!CheckText(text, node, problems)) return {};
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
  if (num_documents == 1 && scan.first_anchor_line > 0) {
    problems->Add(scan.first_anchor_line,
                  "YAML anchors (&name) are not accepted: ROS 2's parameter parser rejects the "
                  "file");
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
  return FromYaml(document, 1, text, problems);
}

RawNode ParseJsonTree(const std::string& text, const std::string& node, Problems* problems) {
  if (!CheckText(text, node, problems)) return {};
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
// Node names and the keys ROS 2 applies to a node.

std::vector<std::string> NameTokens(std::string_view name) {
  if (!name.empty() && name[0] == '/') name.remove_prefix(1);
  std::vector<std::string> tokens;
  std::size_t start = 0;
  for (auto slash = name.find('/'); slash != std::string_view::npos;
       slash = name.find('/', start)) {
    tokens.emplace_back(name.substr(start, slash - start));
    start = slash + 1;
  }
  tokens.emplace_back(name.substr(start));
  return tokens;
}

bool HasWildcard(const std::string& name) { return name.find('*') != std::string::npos; }

std::string FullNodeName(const std::string& node) {
  return !node.empty() && node[0] == '/' ? node : "/" + node;
}

// rclcpp's match of a key against a node's full name: `*` is one name token, `**` any number.
bool TokensMatch(const std::vector<std::string>& key, std::size_t k,
                 const std::vector<std::string>& name, std::size_t n) {
  if (k == key.size()) return n == name.size();
  if (key[k] == "**") {
    for (std::size_t skip = n; skip <= name.size(); ++skip) {
      if (TokensMatch(key, k + 1, name, skip)) return true;
    }
    return false;
  }
  if (n == name.size()) return false;
  return (key[k] == "*" || key[k] == name[n]) && TokensMatch(key, k + 1, name, n + 1);
}

// Whether ROS 2 gives the node `node` the parameters under `key`. A requested name with a
// wildcard selects the key written that way (so a /** file reads back with --node /**).
bool NodeKeyApplies(const std::string& key, const std::string& node) {
  if (HasWildcard(node)) return FullNodeName(key) == FullNodeName(node);
  return TokensMatch(NameTokens(key), 0, NameTokens(node), 0);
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

  // Finds the node keys of the file (namespaces may nest as maps), takes the parameters of
  // every key that applies to `node` and collects their leaves; returns false when there is
  // nothing to read parameters from.
  bool ReadRoot(const RawNode& root, const std::string& node) {
    if (root.kind != RawNode::Kind::kMap) {
      problems_->Add(root.line, "expected a map with the node " + node + " at the top, found " +
                                    Describe(root));
      return false;
    }
    std::vector<NodeEntry>& entries = entries_;
    CollectNodes(root, "", &entries);
    if (entries.empty()) {
      problems_->Add(0, "no node key with ros__parameters: expected " + node +
                            ": then ros__parameters: then the parameters");
      return false;
    }
    std::vector<const NodeEntry*> applying;
    for (const NodeEntry& entry : entries) {
      if (NodeKeyApplies(entry.key, node)) applying.push_back(&entry);
    }
    if (applying.empty()) {
      std::string found;
      for (const NodeEntry& entry : entries) {
        found +=
            (found.empty() ? "" : ", ") + entry.key + " (line " + std::to_string(entry.line) + ")";
      }
      problems_->Add(0, "no node key applies to the node " + FullNodeName(node) +
                            " (ROS 2 would give it none of these values); the file holds " + found +
                            " (read it for one of those nodes: --node on the command line)");
      return false;
    }
    for (const NodeEntry* entry : applying) {
      if (entry->params->kind != RawNode::Kind::kMap) {
        problems_->Add(entry->params->line, entry->key +
                                                ": ros__parameters: expected a map of "
                                                "parameters, found " +
                                                Describe(*entry->params));
        continue;
      }
      if (entry->params->map.empty()) {
        problems_->Add(entry->params->line,
                       entry->key +
                           ": ros__parameters is an empty map: ROS 2's parameter "
                           "parser rejects the file");
        continue;
      }
      ReadGroup(*entry->params, "", *entry);
    }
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
      const RawNode& node = *it->second.node;
      if (!Convert(key, node, &field)) failed_.insert(key);
    });
  }

  int LineOf(const std::string& key) const {
    const auto it = leaves_.find(key);
    return it == leaves_.end() ? 0 : it->second.node->line;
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

  struct NodeEntry {
    std::string key;  // as written, nested namespaces joined by '/'
    int line = 0;     // of the node key
    const RawNode* params = nullptr;
  };

  // The node keys under `map` (a map at node level: every key is ros__parameters, a node name
  // or a namespace); values outside ros__parameters are reported, as ROS 2 rejects them.
  void CollectNodes(const RawNode& map, const std::string& prefix,
                    std::vector<NodeEntry>* entries) {
    for (const auto& [name, value] : map.map) {
      if (name == "ros__parameters") {
        if (prefix.empty()) {
          problems_->Add(value.line,
                         "ros__parameters at the top: it must sit under a node key, e.g. " +
                             std::string(kConfigNodeName) + ":");
        } else {
          entries->push_back({prefix, map.line, &value});
        }
        continue;
      }
      std::string inner = name;
      if (!prefix.empty()) {
        while (!inner.empty() && inner[0] == '/') inner.erase(0, 1);
        inner = prefix + "/" + inner;
      }
      if (value.kind != RawNode::Kind::kMap) {
        problems_->Add(value.line, inner + ": expected a map holding ros__parameters, found " +
                                       Describe(value) +
                                       " (ROS 2's parameter parser rejects a value that is not "
                                       "under ros__parameters)");
      } else if (value.map.empty()) {
        problems_->Add(value.line, inner +
                                       ": an empty map: ROS 2's parameter parser rejects "
                                       "the file");
      } else {
        CollectNodes(value, inner, entries);
      }
    }
  }

  void ReadGroup(const RawNode& map, const std::string& prefix, const NodeEntry& entry) {
    for (const auto& [name, value] : map.map) {
      const std::string key = prefix.empty() ? name : prefix + "." + name;
      const bool is_field = field_keys_.count(key) > 0;
      const bool is_group = groups_.count(key) > 0;
      if (value.kind == RawNode::Kind::kMap && value.map.empty()) {
        problems_->Add(value.line,
                       key + ": an empty map: ROS 2's parameter parser rejects the file");
      } else if (value.kind == RawNode::Kind::kMap && is_group) {
        ReadGroup(value, key, entry);
      } else if (is_field) {
        const auto [it, inserted] = leaves_.emplace(key, Leaf{&value, &entry});
        if (inserted) continue;
        if (it->second.entry == &entry) {
          problems_->Add(value.line, "duplicate key " + key);
        } else {
          problems_->Add(value.line, key + " is set under both " + it->second.entry->key +
                                         " (line " + std::to_string(it->second.entry->line) +
                                         ") and " + entry.key + " (line " +
                                         std::to_string(entry.line) +
                                         "), which both apply to the node: ROS 2 takes one of "
                                         "them in no fixed order");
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

  // The value as ROS 2 reads it ("the double 181.0").
  static std::string RosReading(const RawNode& node) {
    switch (node.kind) {
      case RawNode::Kind::kInt:
        return "the integer " + std::to_string(node.integer);
      case RawNode::Kind::kDouble:
        return "the double " + FormatDoubleWithPoint(node.number);
      case RawNode::Kind::kBool:
        return std::string("the bool ") + (node.boolean ? "true" : "false");
      default:
        return Describe(node);
    }
  }

  // A value of `type` as it should be written.
  static std::string Written(double value, FieldType type) {
    return type == FieldType::kInt ? std::to_string(static_cast<long long>(value))
                                   : FormatDoubleWithPoint(value);
  }

  // Refuses a scalar written in a form that ROS 2 types differently from what a reader of the
  // file would expect, naming the rule; false when the form is not one of them.
  bool Refused(const std::string& key, const RawNode& node, FieldType type) {
    if (node.caveat == Caveat::kNone) return false;
    if (node.caveat == Caveat::kBoolWord && type != FieldType::kBool) return false;
    const char* article = type == FieldType::kInt ? "an " : "a ";
    const std::string head = key + ": " + article + TypeName(type) + " field written " +
                             (node.tag.empty() ? "" : node.tag + " ") + node.text + ": ";
    std::string rule;
    switch (node.caveat) {
      case Caveat::kNone:
        return false;
      case Caveat::kLeadingZero: {
        std::string_view digits(node.text);
        const bool negative = digits[0] == '-';
        if (digits[0] == '+' || digits[0] == '-') digits.remove_prefix(1);
        while (digits.size() > 1 && digits[0] == '0') digits.remove_prefix(1);
        double decimal = 0.0;
        std::from_chars(digits.data(), digits.data() + digits.size(), decimal);
        if (negative) decimal = -decimal;
        if (node.kind == RawNode::Kind::kInt) {
          rule = "ROS 2 reads a leading 0 as octal, the integer " + std::to_string(node.integer) +
                 "; write " + Written(decimal, type) +
                 (decimal == node.number
                      ? ""
                      : ", or " + Written(node.number, type) + " if octal was meant");
        } else {
          rule = "ROS 2 reads this as " + RosReading(node) +
                 " (a leading 0 starts an octal integer, and this is not one); write " +
                 Written(decimal, type);
        }
        break;
      }
      case Caveat::kBoolWord:
        rule = "ROS 2 reads this as " + RosReading(node) + ", YAML 1.2 readers as the string " +
               Quote(node.text) + "; write " + (node.boolean ? "true" : "false");
        break;
      case Caveat::kIntOverflow:
        rule = "ROS 2 reads this as " + RosReading(node) +
               " (an integer beyond the 64-bit range is not an integer to it); write a value "
               "within the bounds";
        break;
      case Caveat::kOutOfRange:
        rule =
            "beyond the range of a double, so ROS 2 reads it as a string; write a value "
            "within the bounds";
        break;
      case Caveat::kTag:
        rule = node.tag == "!!str"
                   ? "ROS 2 Jazzy reads a !!str value as a string, Humble ignores the tag and "
                     "reads " +
                         RosReading(node) + "; remove the tag"
                   : "ROS 2 ignores the tag and reads " + RosReading(node) + "; remove the tag";
        break;
    }
    problems_->Add(node.line, head + rule);
    return true;
  }

  bool Convert(const std::string& key, const RawNode& node, double* out) {
    if (Refused(key, node, FieldType::kDouble)) return false;
    if (node.kind != RawNode::Kind::kDouble) {
      return TypeError(key, node, "a double written with a decimal point, e.g. 1.0");
    }
    *out = node.number;
    return true;
  }
  bool Convert(const std::string& key, const RawNode& node, int* out) {
    if (Refused(key, node, FieldType::kInt)) return false;
    if (node.kind != RawNode::Kind::kInt) return TypeError(key, node, "an integer, e.g. 181");
    if (node.integer < std::numeric_limits<int>::min() ||
        node.integer > std::numeric_limits<int>::max()) {
      problems_->Add(node.line, key + " = " + node.text + " does not fit an int");
      return false;
    }
    *out = static_cast<int>(node.integer);
    return true;
  }
  bool Convert(const std::string& key, const RawNode& node, bool* out) {
    if (Refused(key, node, FieldType::kBool)) return false;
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
  std::vector<NodeEntry> entries_;
  struct Leaf {
    const RawNode* node;
    const NodeEntry* entry;
  };
  std::map<std::string, Leaf> leaves_;
  std::set<std::string> failed_;
};

// Reads `root` over `config` (complete: every key required), then validates the result.
void ReadConfigTree(const RawNode& root, const std::string& node, bool complete,
                    ControllerConfig& config, Problems* problems, std::vector<std::string>* keys) {
  if (!problems->empty()) return;  // the text did not parse
  TreeReader reader(problems);
  if (!reader.ReadRoot(root, node)) {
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

void CheckNodeName(const std::string& node) {
  const std::string problem = NodeNameProblem(node);
  if (!problem.empty()) throw std::invalid_argument("node name \"" + node + "\": " + problem);
}

void ParseInto(const std::string& text, const std::string& source, const std::string& node,
               Format format, bool complete, ControllerConfig& config,
               std::vector<std::string>* keys = nullptr) {
  CheckNodeName(node);
  Problems problems(source);
  const RawNode root = format == Format::kJson ? ParseJsonTree(text, node, &problems)
                                               : ParseYamlTree(text, node, &problems);
  problems.ThrowIfAny();
  ReadConfigTree(root, node, complete, config, &problems, keys);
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

std::string NodeNameProblem(const std::string& node) {
  if (node.empty()) return "empty";
  if (node == "/") return "names no node";
  for (const std::string& token : NameTokens(node)) {
    if (token.empty()) return "an empty name token (\"//\" or a trailing \"/\")";
    if (token == "*" || token == "**") continue;
    const bool valid = (std::isalpha(static_cast<unsigned char>(token[0])) || token[0] == '_') &&
                       std::all_of(token.begin(), token.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                       });
    if (!valid) {
      return "\"" + token +
             "\" is not a name token (letters, digits and _, not starting with a digit), * or **";
    }
  }
  if (node[0] == '*') return "a key that starts with * must start with / (/" + node + ")";
  return "";
}

ControllerConfig ParseConfigYaml(const std::string& text, const std::string& source,
                                 const std::string& node) {
  ControllerConfig config;
  ParseInto(text, source, node, Format::kYaml, /*complete=*/true, config);
  return config;
}

ControllerConfig ParseConfigJson(const std::string& text, const std::string& source,
                                 const std::string& node) {
  ControllerConfig config;
  ParseInto(text, source, node, Format::kJson, /*complete=*/true, config);
  return config;
}

ControllerConfig LoadConfigFile(const std::string& path, const std::string& node) {
  CheckNodeName(node);
  const std::string text = ReadFileText(path);
  ControllerConfig config;
  ParseInto(text, path, node, FormatOf(path, &text), /*complete=*/true, config);
  return config;
}

void ApplyConfigOverlayYaml(ControllerConfig& base, const std::string& text,
                            const std::string& source, const std::string& node) {
  ParseInto(text, source, node, Format::kYaml, /*complete=*/false, base);
}

void ApplyConfigOverlayJson(ControllerConfig& base, const std::string& text,
                            const std::string& source, const std::string& node) {
  ParseInto(text, source, node, Format::kJson, /*complete=*/false, base);
}

void ApplyConfigOverlay(ControllerConfig& base, const std::string& path,
                        std::vector<std::string>* keys, const std::string& node) {
  CheckNodeName(node);
  const std::string text = ReadFileText(path);
  ParseInto(text, path, node, FormatOf(path, &text), /*complete=*/false, base, keys);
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
      "A configuration file is a ROS 2 parameter file for the node `phri_controller` (or the "
      "node `--node NAME` names), so a robot program can pass it to its node as is. Groups nest "
      "by the dotted key below "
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
  md +=
      "- node keys are read as ROS 2 applies them to a node: its name (`phri_controller`, "
      "`/robot1/phri_controller`; the leading `/` optional), wildcards (`/*` one name token, "
      "`/**` any number: `/**`, `/*/phri_controller`, `/robot1/*`) and namespaces nested as "
      "maps (`robot1:` then `phri_controller:`). Every key that applies to the node is read "
      "(a parameter set under two of them is refused: ROS 2 takes one of them in no fixed "
      "order); keys for other nodes are skipped; a file where no key applies is refused with "
      "the list of its keys. `--node` selects the node (default `phri_controller`); a name "
      "with a wildcard, e.g. `--node '/**'`, selects the key written that way;\n";
  md +=
      "- under a node key only `ros__parameters` or further namespaces may appear: a value "
      "outside `ros__parameters`, an empty map `{}`, anchors and aliases, text that is not "
      "valid UTF-8 or holds control characters (even in a comment) are refused, as ROS 2's "
      "parser rejects the whole file for them;\n";
  md += "- unknown keys are rejected (with a suggestion for a near miss);\n";
  md +=
      "- plain scalars are typed as ROS 2's parser (`rcl_yaml_param_parser`) types them: a "
      "bool word, else an integer when `strtoll` (base 0) reads the whole text, else a double "
      "when `strtod` does (or `.inf`, `.nan`), else a string; quoted scalars are strings. "
      "Doubles must then be written with a decimal point or an exponent (`1.0`, not `1`: "
      "rclcpp rejects an integer for a double parameter; the JSON form follows the same rule), "
      "integers as integers (`0x10` is 16), bools as `true`/`false` (`True`, `TRUE` too), "
      "arrays as sequences of exactly two doubles;\n";
  md +=
      "- forms that ROS 2 reads otherwise than they seem to say are refused with the rule: a "
      "leading 0 (`010` is octal 8 to ROS 2, `0181` and `08` doubles), the other bool words "
      "(`yes`, `on`, `y`, `off`...: bools to ROS 2, strings to YAML 1.2), tags (`!!float 1` "
      "is an integer to ROS 2, which ignores tags; Jazzy honours `!!str`, Humble does not), "
      "an integer beyond 64 bits (a double to ROS 2), a number beyond a double's range (a "
      "string to ROS 2); `~` and `null` are the strings ROS 2 reads. For example "
      "`gains.yaml:40: laser.num_beams: an int field written 0181: ROS 2 reads this as the "
      "double 181.0 (a leading 0 starts an octal integer, and this is not one); write 181`;\n";
  md +=
      "- a controller file must be complete: every missing key is named. A partial file (an "
      "*overlay*, e.g. only a `robot` section) is applied over a preset or another file with "
      "`ApplyConfigOverlay()` (`--overlay FILE` on the command line);\n";
  md +=
      "- values must lie within the bounds below (inclusive) and satisfy the cross-field "
      "rules.\n\n";
  md +=
      "Files are written for one node key (`--node`, default `phri_controller`; a namespaced "
      "node as its fully qualified name, `/robot1/phri_controller:`, the form `ros2 param dump` "
      "writes), with round-trip precision, doubles always with a decimal point, ints in "
      "decimal, bools `true`/`false`, header comments valid UTF-8, "
      "atomically (a temporary file in the same directory, then a rename); an invalid "
      "configuration is never written.\n\n";
  md +=
      "Commands: `phri config show --preset paper [--format yaml|json] [--node NAME]` prints a "
      "configuration, `phri config validate [--node NAME] FILE...` checks files (exit 0 and `FILE: "
      "valid`, "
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
