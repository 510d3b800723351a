#include "phri/sim/yaml_reader.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "phri/config/document_tree.h"
#include "phri/config/number_grammar.h"
#include "phri/util/number_format.h"
#include "phri/util/yaml_scan.h"

namespace phri {

namespace {

std::string Shorten(const std::string& s) { return s.size() > 40 ? s.substr(0, 40) + "..." : s; }

// A plain scalar's number by the one number grammar (number_grammar.h); a quoted or tagged
// scalar is never a number.
bool ParseDouble(const YAML::Node& node, double* value) {
  if (!node.IsScalar() || node.Tag() != "?") return false;
  const std::optional<double> number = ParseNumber(node.Scalar());
  if (!number) return false;
  *value = *number;
  return true;
}

}  // namespace

YamlField::YamlField(std::unique_ptr<YAML::Node> node, std::string path,
                     std::shared_ptr<const std::string> source)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {}

YamlField::YamlField(const YamlField& other)
    : node_(std::make_unique<YAML::Node>(*other.node_)),
      path_(other.path_),
      source_(other.source_) {}

YamlField& YamlField::operator=(const YamlField& other) {
  if (this != &other) {
    node_ = std::make_unique<YAML::Node>(*other.node_);
    path_ = other.path_;
    source_ = other.source_;
  }
  return *this;
}

YamlField::~YamlField() = default;

YamlField YamlField::Parse(const std::string& text, const std::string& source) {
  auto shared = std::make_shared<const std::string>(source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioLoadError(source + ":" + std::to_string(e.mark.line + 1) +
                            ": YAML syntax error: " + e.msg);
  }
  if (const int line = ScanYaml(text, /*all_documents=*/false).first_alias_line; line > 0) {
    throw ScenarioLoadError(
        source + ":" + std::to_string(line) +
        ": YAML aliases (*name) are not accepted (each one repeats its anchor)");
  }
  if (!root.IsDefined() || root.IsNull()) {
    throw ScenarioLoadError(source + ": empty file, expected a YAML map");
  }
  return YamlField(std::make_unique<YAML::Node>(root), "", shared);
}

YamlField YamlField::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioLoadError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioLoadError(path + ": read error");
  return Parse(text.str(), path);
}

int YamlField::line() const {
  const int l = node_->Mark().line;
  return l >= 0 ? l + 1 : 0;
}

std::string YamlField::Describe() const {
  const YAML::Node& n = *node_;
  if (!n.IsDefined() || n.IsNull()) return "an empty value";
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a sequence of " + std::to_string(n.size()) + " element(s)";
  return "\"" + Shorten(n.Scalar()) + "\"";
}

void YamlField::Fail(const std::string& expected) const {
  const int l = line();
  const std::string where = *source_ + (l > 0 ? ":" + std::to_string(l) : std::string());
  const std::string key = path_.empty() ? "top level" : "key '" + path_ + "'";
  throw ScenarioLoadError(where + ": " + key + ": expected " + expected + ", got " + Describe());
}

bool YamlField::IsMap() const { return node_->IsMap(); }

bool YamlField::Has(const std::string& key) const {
  return node_->IsMap() && (*node_)[key].IsDefined();
}

YamlField YamlField::Child(const std::string& key) const {
  if (!node_->IsMap()) Fail("a map");
  const YAML::Node child = (*node_)[key];
  const std::string child_path = path_.empty() ? key : path_ + "." + key;
  if (!child.IsDefined()) {
    const int l = line();
    throw ScenarioLoadError(*source_ + (l > 0 ? ":" + std::to_string(l) : std::string()) +
                            ": missing key '" + child_path + "'");
  }
  return YamlField(std::make_unique<YAML::Node>(child), child_path, source_);
}

std::optional<YamlField> YamlField::Optional(const std::string& key) const {
  if (!Has(key)) return std::nullopt;
  return Child(key);
}

void YamlField::CheckKeys(std::initializer_list<const char*> allowed) const {
  CheckKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlField::CheckKeys(const std::vector<std::string>& allowed) const {
  if (!node_->IsMap()) Fail("a map");
  for (const auto& entry : *node_) {
    const std::string key = entry.first.Scalar();
    bool ok = false;
    for (const std::string& a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      const int l = entry.first.Mark().line;
      throw ScenarioLoadError(*source_ + (l >= 0 ? ":" + std::to_string(l + 1) : std::string()) +
                              ": unknown key '" + (path_.empty() ? key : path_ + "." + key) + "'" +
                              internal::DidYouMean(key, allowed) + ", expected one of: " + list);
    }
  }
}

double YamlField::Number() const {
  double v = 0.0;
  if (!ParseDouble(*node_, &v) || !std::isfinite(v)) {
    Fail("a finite number");
  }
  return v;
}

double YamlField::NumberIn(double lo, double hi, bool lo_open) const {
  double v = 0.0;
  const std::string range =
      (lo_open ? "(" : "[") + FormatShortest(lo) + ", " + FormatShortest(hi) + "]";
  if (!ParseDouble(*node_, &v) || !std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) ||
      !(v <= hi)) {
    Fail("a number in " + range);
  }
  return v;
}

bool YamlField::Bool() const {
  if (node_->IsScalar() && node_->Tag() == "?") {
    if (const std::optional<bool> value = ParseBool(node_->Scalar())) return *value;
  }
  Fail("true or false");
}

std::string YamlField::String() const {
  if (!node_->IsScalar()) Fail("a string");
  return node_->Scalar();
}

Point YamlField::Point() const {
  if (!node_->IsSequence() || node_->size() != 2) Fail("a point [x, y]");
  const std::vector<YamlField> items = Sequence();
  return {items[0].Number(), items[1].Number()};
}

std::vector<YamlField> YamlField::Sequence() const {
  if (!node_->IsSequence()) Fail("a sequence");
  std::vector<YamlField> items;
  items.reserve(node_->size());
  for (std::size_t i = 0; i < node_->size(); ++i) {
    items.push_back(YamlField(std::make_unique<YAML::Node>((*node_)[i]),
                              path_ + "[" + std::to_string(i) + "]", source_));
  }
  return items;
}

std::vector<double> YamlField::Numbers(int n) const {
  if (!node_->IsSequence() || static_cast<int>(node_->size()) != n) {
    Fail("a sequence of " + std::to_string(n) + " numbers");
  }
  std::vector<double> values;
  for (const YamlField& item : Sequence()) values.push_back(item.Number());
  return values;
}

}  // namespace phri
