#include "phri/util/yaml_aliases.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <sstream>

namespace phri {
namespace {

// Stops at the first alias event (by throwing it, the only way out of a yaml-cpp parse).
class FirstAlias : public YAML::EventHandler {
 public:
  struct Found {
    YAML::Mark mark;
  };
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { throw Found{mark}; }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

int FirstYamlAliasLine(const std::string& text) {
  std::istringstream in(text);
  try {
    YAML::Parser parser(in);
    FirstAlias handler;
    parser.HandleNextDocument(handler);  // the first document only, as YAML::Load reads
  } catch (const FirstAlias::Found& found) {
    return found.mark.line + 1;
  } catch (const YAML::Exception&) {
  }
  return 0;
}

}  // namespace phri
