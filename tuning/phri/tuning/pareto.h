// The comfort–error trade-off. Every evaluation of a run has a comfort cost C and an error cost E
// (both 1 at the paper's gains); the Pareto front is the set of feasible evaluations that no
// other feasible evaluation beats on both (infeasible and failed points never enter it). The
// main search explores around one weighting s; the spec's `pareto.comfort_shares` add local
// stages at other weightings (a weight sweep, tuner.h), which fill in the ends of the front.
//
// CSV (one row per evaluation, in order of increasing comfort cost, front rows flagged), for
// `phri plot pareto --front FILE` and spreadsheets:
//   id,stage,comfort,error,total,feasible,on_front,chosen,<variable keys…>
// `chosen` marks the exported point (the best J unless another id was picked).
#pragma once

#include <string>
#include <vector>

#include "phri/tuning/decision_space.h"
#include "phri/tuning/tuner.h"

namespace phri::tuning {

/// Ids of the front, sorted by increasing comfort cost (so decreasing error cost). Of equal
/// (C, E) points only the earliest is kept.
std::vector<int> ParetoFront(const std::vector<EvaluationRecord>& history);

/// The CSV text. `chosen_id` < 0: none marked.
std::string ParetoCsv(const std::vector<EvaluationRecord>& history, const DecisionSpace& space,
                      int chosen_id);

}  // namespace phri::tuning
