// Strict reading of phri's own YAML files (scenarios, operator profiles): every problem is
// reported as "<file>:<line>: <key>: expected <what>, got <what was there>", unknown keys are
// errors (a typo must not silently fall back to a default), and numbers follow the one number
// grammar of every phri file (phri/config/number_grammar.h), where a double may also be written
// as an integer (these are not ROS parameter files). The file is read through the one strict tree
// of every phri file (phri/config/document_tree.h), so what it refuses as a whole (aliases, a
// stray ',', several documents, bytes that are not UTF-8) is refused here too. JSON, a subset of
// YAML's flow style, reads the same way.
#pragma once

#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/world/geometry.h"

namespace phri::internal {
struct RawNode;
}

namespace phri {

/// A scenario or operator file that cannot be used; what() names file, line, key and expectation.
class ScenarioLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One node of a parsed file, with the dotted key path that led to it ("map.circles[1].radius").
class YamlField {
 public:
  /// Parses `text`; `source` names it in messages. Throws ScenarioLoadError on a syntax error or an
  /// empty document.
  static YamlField Parse(const std::string& text, const std::string& source);
  /// Reads and parses a file; throws ScenarioLoadError naming the path when it cannot be read.
  static YamlField Load(const std::string& path);

  YamlField(const YamlField&);
  YamlField& operator=(const YamlField&);
  ~YamlField();

  bool IsMap() const;
  bool Has(const std::string& key) const;
  /// A required key of this map (ScenarioLoadError "missing key" otherwise).
  YamlField Child(const std::string& key) const;
  std::optional<YamlField> Optional(const std::string& key) const;
  /// Throws ScenarioLoadError if this is not a map or holds a key outside `allowed`.
  void CheckKeys(std::initializer_list<const char*> allowed) const;
  void CheckKeys(const std::vector<std::string>& allowed) const;

  double Number() const;
  /// A number in [lo, hi]; `lo_open` makes the lower bound exclusive.
  double NumberIn(double lo, double hi, bool lo_open = false) const;
  bool Bool() const;
  std::string String() const;
  /// [x, y]
  phri::Point Point() const;
  std::vector<YamlField> Sequence() const;
  /// A sequence of exactly n numbers.
  std::vector<double> Numbers(int n) const;

  const std::string& path() const { return path_; }
  const std::string& source() const { return *source_; }
  int line() const;  // 1-based, 0 when unknown
  /// Throws ScenarioLoadError "<file>:<line>: <path>: expected <expected>, got <description>".
  [[noreturn]] void Fail(const std::string& expected) const;

 private:
  // `node` shares ownership of the whole tree (an aliasing pointer into it).
  YamlField(std::shared_ptr<const internal::RawNode> node, std::string path,
            std::shared_ptr<const std::string> source);
  std::string Describe() const;
  bool IsEmpty() const;  // no value: YAML's null (an empty value, `~`, `null`)

  std::shared_ptr<const internal::RawNode> node_;
  std::string path_;
  std::shared_ptr<const std::string> source_;
};

}  // namespace phri
