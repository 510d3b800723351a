// The format-neutral tree of a strict YAML or JSON file: the one tree every phri file is read
// through (the configuration reader and writer, YamlField for scenarios and operator profiles,
// the tuning spec's reader; phri::internal: installed with the other headers, but not an API for
// users, who read files through those readers). Parsing refuses what ROS 2's parameter parser
// refuses as a whole (not UTF-8, control characters, aliases, several documents; anchors in a
// ROS 2 parameter file) and types every plain scalar with the one number grammar
// (number_grammar.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/config/number_grammar.h"

namespace phri::internal {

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
  int line = 0;            // 1-based; 0 when unknown (JSON). A map's value: the line of its key
  int start_line = 0;      // 1-based line the node itself starts on (a block under a key: the next)
  bool null_word = false;  // a plain `~` or `null`: YAML's null, a string to ROS 2 (kString)
  Caveat caveat = Caveat::kNone;
  std::string tag;  // an explicit tag on a scalar (`!!float`), as written
};

// Collects "source:line: message" lines.
class Problems {
 public:
  explicit Problems(std::string source) : source_(std::move(source)) {}
  void Add(int line, const std::string& message) {
    lines_.push_back(source_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                     message);
  }
  bool empty() const { return lines_.empty(); }
  const std::vector<std::string>& lines() const { return lines_; }
  void ThrowIfAny() const {
    if (!lines_.empty()) throw ConfigError(lines_);
  }

 private:
  std::string source_;
  std::vector<std::string> lines_;
};

/// The text in double quotes, shortened to 40 characters.
std::string Quote(const std::string& text);

/// What a node is, for messages: "the double 1.5", "a map", "an empty value".
std::string Describe(const RawNode& node);

/// The length of the UTF-8 sequence at text[i] and its code point, or 0 when it is not valid UTF-8.
std::size_t DecodeUtf8(std::string_view text, std::size_t i, std::uint32_t* cp);

/// What a file is read as, for the tree's rules and messages.
struct TreeOptions {
  /// What the file must hold, named in the message for an empty file ("the node /phri").
  std::string expected = "a YAML map";
  /// An empty file (blanks or comments only) is a null root rather than a problem.
  bool allow_empty = false;
  /// A ROS 2 parameter file: anchors are refused as ROS 2 refuses them, and the messages give
  /// ROS 2's parser as the reason.
  bool ros_parameters = false;
};

/// The tree of a YAML / JSON file; problems (with their lines) go to `problems`.
RawNode ParseYamlTree(const std::string& text, const TreeOptions& options, Problems* problems);
RawNode ParseJsonTree(const std::string& text, const TreeOptions& options, Problems* problems);
/// A controller configuration's tree: `node` names the ROS node it is read for.
RawNode ParseYamlTree(const std::string& text, const std::string& node, Problems* problems);
RawNode ParseJsonTree(const std::string& text, const std::string& node, Problems* problems);

/// Levenshtein distance, for the "did you mean" of an unknown key.
std::size_t EditDistance(const std::string& a, const std::string& b);

/// " (did you mean K?)" for the first of `known` closest to `key` within an edit distance of 2,
/// else "": the suggestion every reader makes for an unknown key.
std::string DidYouMean(const std::string& key, const std::vector<std::string>& known);

}  // namespace phri::internal
