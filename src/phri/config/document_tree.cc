#include "phri/config/document_tree.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "phri/util/yaml_scan.h"

namespace phri::internal {
namespace {

using Json = nlohmann::ordered_json;

}  // namespace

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

namespace {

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

}  // namespace

namespace {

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
  node.start_line = node.line;
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      if (IsWrittenNull(text, yaml.Mark(), line)) {
        node.kind = RawNode::Kind::kString;
        node.null_word = true;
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
// An empty file is a problem unless options.allow_empty (then: no problem, and no tree).
bool CheckText(const std::string& text, const TreeOptions& options, Problems* problems) {
  const auto nul = text.find('\0');
  if (nul != std::string::npos) {
    problems->Add(0, "not a text file (NUL byte at offset " + std::to_string(nul) +
                         "); expected a YAML or JSON " +
                         (options.ros_parameters ? "configuration" : "file"));
    return false;
  }
  if (std::all_of(text.begin(), text.end(),
                  [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); })) {
    if (!options.allow_empty) problems->Add(0, "the file is empty; expected " + options.expected);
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
                        (options.ros_parameters
                             ? ": ROS 2's parameter parser rejects the whole file for it (also "
                               "inside a comment)"
                             : ": refused anywhere in the file (also inside a comment)"));
      return false;
    }
    if (text[i] == '\n') ++line;
    i += n;
  }
  return true;
}

// A controller configuration: a ROS 2 parameter file read for `node`.
TreeOptions ConfigTreeOptions(const std::string& node) {
  TreeOptions options;
  options.expected = "the node " + node;
  options.ros_parameters = true;
  return options;
}

}  // namespace

RawNode ParseYamlTree(const std::string& text, const TreeOptions& options, Problems* problems) {
  if (!CheckText(text, options, problems)) return {};
  // Documents are counted by an event scan, not YAML::LoadAll (a stray ',' makes it loop).
  const YamlScan scan = ScanYaml(text, /*all_documents=*/true);
  if (!scan.syntax_error.empty()) {
    problems->Add(scan.error_line, "not valid YAML: " + scan.syntax_error +
                                       " (YAML syntax error at column " +
                                       std::to_string(scan.error_column) + ")");
    return {};
  }
  if (scan.stray_comma_line > 0) {
    problems->Add(scan.stray_comma_line, "not valid YAML: unexpected ',' (column " +
                                             std::to_string(scan.stray_comma_column) + ")");
    return {};
  }
  const std::size_t num_documents = static_cast<std::size_t>(scan.documents);
  // Aliases are refused in every file: each one repeats its anchor's whole subtree, so a short
  // file could expand without bound (yaml_scan.h).
  if (num_documents == 1 && scan.first_alias_line > 0) {
    problems->Add(scan.first_alias_line,
                  options.ros_parameters
                      ? "YAML aliases (*name) are not accepted: ROS 2 rejects them, and each one "
                        "repeats its anchor's values"
                      : "YAML aliases (*name) are not accepted (each one repeats its anchor)");
    return {};
  }
  if (options.ros_parameters && num_documents == 1 && scan.first_anchor_line > 0) {
    problems->Add(scan.first_anchor_line,
                  "YAML anchors (&name) are not accepted: ROS 2's parameter parser rejects the "
                  "file");
    return {};
  }
  YAML::Node document;
  try {
    if (num_documents == 1) document = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    problems->Add(e.mark.line >= 0 ? e.mark.line + 1 : 0,
                  "not valid YAML: " + e.msg + " (YAML syntax error at column " +
                      std::to_string(e.mark.column + 1) + ")");
    return {};
  }
  if (num_documents == 0) {  // comments only
    if (!options.allow_empty) problems->Add(0, "the file holds no YAML document");
    return {};
  }
  if (num_documents > 1) {
    problems->Add(
        0, "the file holds " + std::to_string(num_documents) + " YAML documents; expected one");
    return {};
  }
  return FromYaml(document, 1, text, problems);
}

RawNode ParseYamlTree(const std::string& text, const std::string& node, Problems* problems) {
  return ParseYamlTree(text, ConfigTreeOptions(node), problems);
}

RawNode ParseJsonTree(const std::string& text, const std::string& node, Problems* problems) {
  return ParseJsonTree(text, ConfigTreeOptions(node), problems);
}

RawNode ParseJsonTree(const std::string& text, const TreeOptions& options, Problems* problems) {
  if (!CheckText(text, options, problems)) return {};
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

std::string DidYouMean(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3;  // suggest only close misspellings
  for (const std::string& k : known) {
    const std::size_t d = EditDistance(key, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best.empty() ? std::string() : " (did you mean " + best + "?)";
}

}  // namespace phri::internal
