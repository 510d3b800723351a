#include "phri/config/config_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "phri/config/config_fields.h"
#include "phri/config/document_tree.h"
#include "phri/util/number_format.h"

namespace phri {
namespace {

using internal::Caveat;
using internal::CheckNodeName;
using internal::Describe;
using internal::DoublePair;
using internal::FieldInfo;
using internal::Fields;
using internal::FieldType;
using internal::FieldTypeOf;
using internal::Format;
using internal::FormatOf;
using internal::ParseJsonTree;
using internal::ParseYamlTree;
using internal::Problems;
using internal::Quote;
using internal::RawNode;
using internal::TypeName;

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
    std::vector<std::string> keys;
    for (const FieldInfo& f : fields_) keys.push_back(f.key);
    return internal::DidYouMean(key, keys);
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

}  // namespace phri
