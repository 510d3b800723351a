#include "phri/util/yaml_scan.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <sstream>
#include <vector>

namespace phri {
namespace {

class Recorder : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;  // where each document starts
  int first_alias_line = 0;
  int first_anchor_line = 0;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { Anchor(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    if (first_alias_line == 0) first_alias_line = mark.line + 1;
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    Anchor(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Anchor(mark, anchor);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    Anchor(mark, anchor);
  }
  void OnMapEnd() override {}

 private:
  void Anchor(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor && first_anchor_line == 0) first_anchor_line = mark.line + 1;
  }
};

}  // namespace

YamlScan ScanYaml(const std::string& text, bool all_documents) {
  YamlScan scan;
  Recorder recorder;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(recorder)) {
      const std::vector<YAML::Mark>& s = recorder.starts;
      if (s.size() >= 2 && s[s.size() - 1].pos == s[s.size() - 2].pos) {  // no progress
        scan.stray_comma_line = s.back().line + 1;
        scan.stray_comma_column = s.back().column + 1;
        recorder.starts.pop_back();
        break;
      }
      if (!all_documents) break;
    }
  } catch (const YAML::Exception& e) {
    scan.syntax_error = e.msg;
    scan.error_line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    scan.error_column = e.mark.column + 1;
  }
  scan.documents = static_cast<int>(recorder.starts.size());
  scan.first_alias_line = recorder.first_alias_line;
  scan.first_anchor_line = recorder.first_anchor_line;
  return scan;
}

}  // namespace phri
