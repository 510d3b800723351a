#include "phri/io/dataset_segment.h"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/io/load_util.h"

namespace phri {

using internal::Num;

void CutSegment(std::optional<double> begin, std::optional<double> end, Dataset* dataset) {
  if (!begin && !end) return;
  const std::string range =
      (begin ? Num(*begin) : std::string()) + ":" + (end ? Num(*end) : std::string());
  const auto& t = dataset->t;
  size_t first = 0;
  while (first < t.size() && begin && t[first] < *begin) ++first;
  size_t last = first;  // one past the last kept row
  while (last < t.size() && (!end || t[last] <= *end)) ++last;
  const size_t kept = last - first;
  if (kept < 2) {
    throw std::runtime_error(dataset->source + ": segment " + range + " s keeps " +
                             std::to_string(kept) + " row(s), a log needs at least 2 (the log " +
                             "spans t = " + Num(t.front()) + " .. " + Num(t.back()) + " s)");
  }
  const bool padded = dataset->LastCommandPadded() && last == t.size();
  auto cut = [&](std::vector<double>* v) {
    v->erase(v->begin() + static_cast<std::ptrdiff_t>(last), v->end());
    v->erase(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(first));
  };
  cut(&dataset->t);
  for (auto& [name, values] : dataset->signals) cut(&values);
  dataset->num_commands = padded ? kept - 1 : kept;
  dataset->source += " (segment " + range + " s)";
  dataset->notes.push_back("kept rows with t in [" + Num(dataset->t.front()) + ", " +
                           Num(dataset->t.back()) + "] s (" + std::to_string(kept) +
                           " rows; t keeps its original values)");
}

}  // namespace phri
