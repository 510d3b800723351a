// One pass over a YAML text's events, made before a tree is built (by the one tree of every phri
// file, config/document_tree, and by the bag reader's metadata.yaml; yaml-cpp stays out of this
// header). It finds what yaml-cpp's tree building would mishandle:
// - aliases (`*name`), which every phri reader refuses: ROS 2's parameter parser rejects them
//   too, and an alias repeats its anchor's whole subtree wherever it appears (nested ten deep,
//   630 bytes of "billion laughs" expand to 10^11 values: the configuration reader took 23 s and
//   4 GB before refusing them). Refusing them bounds each reader's memory by its input's size
//   (docs/reliability.md);
// - a top-level ',' on which yaml-cpp 0.7's YAML::LoadAll never returns (every pass yields
//   another empty document and memory grows without bound; found by fuzz/config_yaml_fuzzer).
#pragma once

#include <string>

namespace phri {

struct YamlScan {
  int documents = 0;         // documents read (up to the first one that makes no progress)
  int stray_comma_line = 0;  // > 0: 1-based line and column of a ',' that yields no document
  int stray_comma_column = 0;
  int first_alias_line = 0;   // > 0: 1-based line of the first alias
  int first_anchor_line = 0;  // > 0: 1-based line of the first anchor (`&name`)
  std::string syntax_error;   // yaml-cpp's message when the text is not valid YAML, else ""
  int error_line = 0;         // 1-based line and column of the syntax error (0: unknown)
  int error_column = 0;
};

/// Scans the first document of `text`, or every document when `all_documents` (stopping at a
/// stray ','). Never throws for bad YAML: it is reported in the result.
YamlScan ScanYaml(const std::string& text, bool all_documents);

}  // namespace phri
