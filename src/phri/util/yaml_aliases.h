// YAML aliases are refused by every phri reader. ROS 2's parameter parser rejects anchors and
// aliases too, and an alias repeats its anchor's whole subtree wherever it appears: nested ten
// deep, 630 bytes of "billion laughs" expand to 10^11 values (the configuration reader took
// 23 s and 4 GB before refusing it). Refusing them is what bounds each reader's memory by the
// size of its input (docs/reliability.md).
#pragma once

#include <string>

namespace phri {

/// The 1-based line of the first alias (`*name`) in the first YAML document of `text`, 0 when
/// it has none or is not valid YAML (the caller's parse then reports the syntax error).
int FirstYamlAliasLine(const std::string& text);

}  // namespace phri
