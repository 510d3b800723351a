#include "phri/tuning/pareto.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "phri/util/number_format.h"

namespace phri::tuning {

std::vector<int> ParetoFront(const std::vector<EvaluationRecord>& history) {
  std::vector<const EvaluationRecord*> feasible;
  for (const EvaluationRecord& r : history) {
    if (r.cost.ok && r.cost.feasible) feasible.push_back(&r);
  }
  // Sort by C, then E, then id; sweep keeping points whose E beats every earlier one.
  std::sort(feasible.begin(), feasible.end(), [](const auto* a, const auto* b) {
    if (a->cost.comfort != b->cost.comfort) return a->cost.comfort < b->cost.comfort;
    if (a->cost.error != b->cost.error) return a->cost.error < b->cost.error;
    return a->id < b->id;
  });
  std::vector<int> front;
  double best_error = 0.0;
  for (const EvaluationRecord* r : feasible) {
    if (front.empty() || r->cost.error < best_error) {
      front.push_back(r->id);
      best_error = r->cost.error;
    }
  }
  return front;
}

std::string ParetoCsv(const std::vector<EvaluationRecord>& history, const DecisionSpace& space,
                      int chosen_id) {
  const std::vector<int> front = ParetoFront(history);
  const std::set<int> on_front(front.begin(), front.end());
  std::ostringstream out;
  out << "id,stage,comfort,error,total,feasible,on_front,chosen";
  for (const std::string& key : space.FreeKeys()) out << "," << key;
  out << "\n";
  // Rows in order of increasing comfort cost (then id), so the front draws as a line.
  std::vector<const EvaluationRecord*> rows;
  for (const EvaluationRecord& r : history) rows.push_back(&r);
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto* a, const auto* b) { return a->cost.comfort < b->cost.comfort; });
  for (const EvaluationRecord* row : rows) {
    const EvaluationRecord& r = *row;
    out << r.id << "," << r.stage << "," << FormatShortest(r.cost.comfort) << ","
        << FormatShortest(r.cost.error) << "," << FormatShortest(r.cost.total) << ","
        << (r.cost.ok && r.cost.feasible ? 1 : 0) << "," << (on_front.count(r.id) ? 1 : 0) << ","
        << (r.id == chosen_id ? 1 : 0);
    for (double v : space.Values(r.x)) out << "," << FormatShortest(v);
    out << "\n";
  }
  return out.str();
}

}  // namespace phri::tuning
