#include "phri/sim/yaml_reader.h"

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "phri/config/document_tree.h"
#include "phri/util/number_format.h"

namespace phri {

namespace {

using internal::RawNode;

std::string Shorten(const std::string& s) { return s.size() > 40 ? s.substr(0, 40) + "..." : s; }

std::string AtLine(const std::string& source, int line) {
  return source + (line > 0 ? ":" + std::to_string(line) : std::string());
}

// A plain scalar's number by the one number grammar (number_grammar.h), as the tree typed it; a
// quoted or tagged scalar is never a number.
std::optional<double> NumberOf(const RawNode& node) {
  if (node.caveat != ScalarCaveat::kNone) return std::nullopt;
  if (node.kind != RawNode::Kind::kInt && node.kind != RawNode::Kind::kDouble) return std::nullopt;
  return node.number;
}

bool IsScalar(const RawNode& node) {
  return node.kind != RawNode::Kind::kNull && node.kind != RawNode::Kind::kMap &&
         node.kind != RawNode::Kind::kSeq && !node.null_word;
}

const RawNode* Find(const RawNode& map, const std::string& key) {
  for (const auto& [k, value] : map.map) {
    if (k == key) return &value;  // the first of duplicate keys, as before
  }
  return nullptr;
}

}  // namespace

YamlField::YamlField(std::shared_ptr<const RawNode> node, std::string path,
                     std::shared_ptr<const std::string> source)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {}

YamlField::YamlField(const YamlField&) = default;
YamlField& YamlField::operator=(const YamlField&) = default;
YamlField::~YamlField() = default;

YamlField YamlField::Parse(const std::string& text, const std::string& source) {
  internal::Problems problems(source);
  internal::TreeOptions options;
  options.allow_empty = true;  // refused below with this reader's own message
  auto root = std::make_shared<RawNode>(internal::ParseYamlTree(text, options, &problems));
  if (!problems.empty()) {
    std::string message;
    for (const std::string& line : problems.lines())
      message += (message.empty() ? "" : "\n") + line;
    throw ScenarioLoadError(message);
  }
  if (root->kind == RawNode::Kind::kNull || root->null_word) {
    throw ScenarioLoadError(source + ": empty file, expected a YAML map");
  }
  return YamlField(std::move(root), "", std::make_shared<const std::string>(source));
}

YamlField YamlField::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioLoadError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioLoadError(path + ": read error");
  return Parse(text.str(), path);
}

int YamlField::line() const { return node_->start_line; }

bool YamlField::IsEmpty() const { return node_->kind == RawNode::Kind::kNull || node_->null_word; }

std::string YamlField::Describe() const {
  if (IsEmpty()) return "an empty value";
  if (node_->kind == RawNode::Kind::kMap) return "a map";
  if (node_->kind == RawNode::Kind::kSeq) {
    return "a sequence of " + std::to_string(node_->seq.size()) + " element(s)";
  }
  return "\"" + Shorten(node_->text) + "\"";
}

void YamlField::Fail(const std::string& expected) const {
  const std::string key = path_.empty() ? "top level" : "key '" + path_ + "'";
  throw ScenarioLoadError(AtLine(*source_, line()) + ": " + key + ": expected " + expected + ", got " +
                  Describe());
}

bool YamlField::IsMap() const { return node_->kind == RawNode::Kind::kMap; }

bool YamlField::Has(const std::string& key) const { return IsMap() && Find(*node_, key); }

YamlField YamlField::Child(const std::string& key) const {
  if (!IsMap()) Fail("a map");
  const RawNode* child = Find(*node_, key);
  const std::string child_path = path_.empty() ? key : path_ + "." + key;
  if (!child) throw ScenarioLoadError(AtLine(*source_, line()) + ": missing key '" + child_path + "'");
  return YamlField(std::shared_ptr<const RawNode>(node_, child), child_path, source_);
}

std::optional<YamlField> YamlField::Optional(const std::string& key) const {
  if (!Has(key)) return std::nullopt;
  return Child(key);
}

void YamlField::CheckKeys(std::initializer_list<const char*> allowed) const {
  CheckKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlField::CheckKeys(const std::vector<std::string>& allowed) const {
  if (!IsMap()) Fail("a map");
  for (const auto& [key, value] : node_->map) {
    bool ok = false;
    for (const std::string& a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ScenarioLoadError(AtLine(*source_, value.line) + ": unknown key '" +
                      (path_.empty() ? key : path_ + "." + key) + "'" +
                      internal::DidYouMean(key, allowed) + ", expected one of: " + list);
    }
  }
}

double YamlField::Number() const {
  const std::optional<double> v = NumberOf(*node_);
  if (!v || !std::isfinite(*v)) Fail("a finite number");
  return *v;
}

double YamlField::NumberIn(double lo, double hi, bool lo_open) const {
  const std::optional<double> v = NumberOf(*node_);
  const std::string range =
      (lo_open ? "(" : "[") + FormatShortest(lo) + ", " + FormatShortest(hi) + "]";
  if (!v || !std::isfinite(*v) || (lo_open ? !(*v > lo) : !(*v >= lo)) || !(*v <= hi)) {
    Fail("a number in " + range);
  }
  return *v;
}

bool YamlField::Bool() const {
  if (node_->kind == RawNode::Kind::kBool && node_->caveat == ScalarCaveat::kNone) {
    return node_->boolean;
  }
  Fail("true or false");
}

std::string YamlField::String() const {
  if (!IsScalar(*node_)) Fail("a string");
  return node_->text;
}

Point YamlField::Point() const {
  if (node_->kind != RawNode::Kind::kSeq || node_->seq.size() != 2) Fail("a point [x, y]");
  const std::vector<YamlField> items = Sequence();
  return {items[0].Number(), items[1].Number()};
}

std::vector<YamlField> YamlField::Sequence() const {
  if (node_->kind != RawNode::Kind::kSeq) Fail("a sequence");
  std::vector<YamlField> items;
  items.reserve(node_->seq.size());
  for (std::size_t i = 0; i < node_->seq.size(); ++i) {
    items.push_back(YamlField(std::shared_ptr<const RawNode>(node_, &node_->seq[i]),
                              path_ + "[" + std::to_string(i) + "]", source_));
  }
  return items;
}

std::vector<double> YamlField::Numbers(int n) const {
  if (node_->kind != RawNode::Kind::kSeq || static_cast<int>(node_->seq.size()) != n) {
    Fail("a sequence of " + std::to_string(n) + " numbers");
  }
  std::vector<double> values;
  for (const YamlField& item : Sequence()) values.push_back(item.Number());
  return values;
}

}  // namespace phri
