#include "phri/io/column_mapping.h"

#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include "phri/io/load_util.h"

namespace phri {
namespace internal {

std::string SplitSource(const std::string& source, SourceSpec* spec) {
  if (IsTopicSource(source)) {
    // A bag topic: /topic or /topic:field.path (the field is checked against the topic's type
    // when the bag is read).
    const auto colon = source.find(':');
    spec->variable = source;
    spec->column = 0;
    if (source.size() == 1 || colon == 1) return "no topic name after '/'";
    if (colon != std::string::npos && colon + 1 == source.size()) {
      return "no field after ':' (expected /topic:field, e.g. /odom:twist.twist.linear.x)";
    }
    return "";
  }
  const auto colon = source.rfind(':');
  if (colon == std::string::npos) {
    spec->variable = source;
    spec->column = 0;
    return source.empty() ? "empty source" : "";
  }
  const std::string variable(Trim(std::string_view(source).substr(0, colon)));
  const std::string column(Trim(std::string_view(source).substr(colon + 1)));
  if (variable.empty()) return "no variable before ':' (expected VAR:COL)";
  size_t value = 0;
  const auto result = std::from_chars(column.data(), column.data() + column.size(), value);
  if (column.empty() || result.ec != std::errc() || result.ptr != column.data() + column.size()) {
    return "column '" + column +
           "' after ':' is not a positive integer (expected VAR:COL, COL "
           "1-based as in MATLAB)";
  }
  if (value == 0) return "column 0: columns are 1-based, as in MATLAB";
  spec->variable = variable;
  spec->column = value;
  return "";
}

// The mapping entry for a name, if any.
const std::string* Mapped(const DatasetLoadOptions& options, const std::string& name) {
  const auto it = options.mapping.find(name);
  return it == options.mapping.end() ? nullptr : &it->second;
}

std::string MapFlag(const std::string& name, const std::string& source) {
  return "--map " + name + "=" + source;
}

}  // namespace internal

using internal::CellStatus;
using internal::IsIdentifier;
using internal::Num;
using internal::ParseNumber;
using internal::SourceSpec;
using internal::SplitSource;
using internal::Trim;

// -----------------------------------------------------------------------------------------------
// DatasetLoadOptions

bool DatasetLoadOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  std::map<std::string, std::string> source_owner;
  for (const auto& [name, source] : mapping) {
    if (!IsIdentifier(name)) {
      return fail("mapping: '" + name + "' is not a valid signal name (letters, digits, '_')");
    }
    SourceSpec spec;
    if (const std::string what = SplitSource(source, &spec); !what.empty()) {
      return fail("mapping " + name + "=" + source + ": " + what);
    }
    const auto [it, inserted] = source_owner.emplace(source, name);
    if (!inserted) {
      return fail("mapping: both '" + it->second + "' and '" + name + "' map to '" + source + "'");
    }
  }
  if (sample_time && !(std::isfinite(*sample_time) && *sample_time > 0)) {
    return fail("sample_time must be a positive number of seconds, got " + Num(*sample_time));
  }
  const int time_sources = static_cast<int>(mapping.count("t")) +
                           static_cast<int>(mapping.count("ts")) +
                           static_cast<int>(sample_time.has_value());
  if (time_sources > 1) {
    return fail(
        "give one time source: --map t=VAR (a time vector), --map ts=VAR (a scalar "
        "sample-time variable) or --sample-time S, not several");
  }
  if (time_variable.empty()) return fail("time_variable is empty");
  if (bag_max_gap && !(std::isfinite(*bag_max_gap) && *bag_max_gap > 0)) {
    return fail("the largest gap (--max-gap) must be a positive number of seconds, got " +
                Num(*bag_max_gap));
  }
  if (!bag_time_base.empty() && !IsTopicSource(bag_time_base)) {
    return fail("the time base (--time-base) is a topic, /name; got '" + bag_time_base + "'");
  }
  for (const auto* bound : {&t_begin, &t_end}) {
    if (*bound && !std::isfinite(**bound)) return fail("segment bounds must be finite numbers");
  }
  if (t_begin && t_end && !(*t_begin < *t_end)) {
    return fail("segment begin " + Num(*t_begin) + " s is not before its end " + Num(*t_end) +
                " s");
  }
  return true;
}

std::map<std::string, std::string> DatasetLoadOptions::ParseMap(const std::string& spec) {
  std::map<std::string, std::string> mapping;
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument("--map '" + spec + "': " + what +
                                 " (expected NAME=VARIABLE or NAME=VARIABLE:COLUMN, comma "
                                 "separated, e.g. u_ref=uref_c,u=DatosConv:3)");
  };
  if (Trim(spec).empty()) throw bad("empty mapping");
  size_t start = 0;
  while (start <= spec.size()) {
    const auto comma = spec.find(',', start);
    const std::string item(Trim(std::string_view(spec).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) throw bad("empty item (a stray comma?)");
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw bad("'" + item + "' has no '='");
    const std::string name(Trim(std::string_view(item).substr(0, eq)));
    const std::string source(Trim(std::string_view(item).substr(eq + 1)));
    if (!IsIdentifier(name)) {
      throw bad("'" + name + "' is not a valid signal name (letters, digits, '_')");
    }
    if (source.empty()) throw bad("no source after '" + name + "='");
    SourceSpec parsed;
    if (const std::string what = SplitSource(source, &parsed); !what.empty()) {
      throw bad("'" + item + "': " + what);
    }
    if (!mapping.emplace(name, source).second) throw bad("'" + name + "' is mapped twice");
  }
  return mapping;
}

std::map<std::string, std::string> DatasetLoadOptions::ParseMap(
    const std::vector<std::string>& specs) {
  std::map<std::string, std::string> merged;
  for (const auto& spec : specs) {
    for (auto& [name, source] : ParseMap(spec)) {
      if (!merged.emplace(name, source).second) {
        throw std::invalid_argument("--map: '" + name + "' is mapped twice (to '" +
                                    merged.at(name) + "' and to '" + source + "')");
      }
    }
  }
  return merged;
}

DatasetLoadOptions::Segment DatasetLoadOptions::ParseSegment(const std::string& spec) {
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument("--segment '" + spec + "': " + what +
                                 " (expected BEGIN:END in seconds, e.g. 10:40, 10: or :40)");
  };
  const auto colon = spec.find(':');
  if (colon == std::string::npos) throw bad("no ':'");
  if (spec.find(':', colon + 1) != std::string::npos) throw bad("more than one ':'");
  Segment segment;
  auto parse = [&](std::string_view text, std::optional<double>* out) {
    text = Trim(text);
    if (text.empty()) return;
    double value = 0.0;
    if (ParseNumber(text, &value) != CellStatus::kOk) {
      throw bad("'" + std::string(text) + "' is not a finite number");
    }
    *out = value;
  };
  parse(std::string_view(spec).substr(0, colon), &segment.begin);
  parse(std::string_view(spec).substr(colon + 1), &segment.end);
  if (!segment.begin && !segment.end) throw bad("neither bound given");
  if (segment.begin && segment.end && !(*segment.begin < *segment.end)) {
    throw bad("begin is not before end");
  }
  return segment;
}

void DatasetLoadOptions::SetSegment(const std::string& spec) {
  const Segment segment = ParseSegment(spec);
  t_begin = segment.begin;
  t_end = segment.end;
}

}  // namespace phri
