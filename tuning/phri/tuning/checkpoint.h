// The checkpoint of a tuning run: a JSON file holding the evaluation log (every decision vector
// and its cost, with round-trip precision), the problem's fingerprint, the seed and the stages.
// Resume = replay the log (tuner.h). Written atomically (phri/util/atomic_file.h), so an
// interruption while writing leaves the previous checkpoint intact.
//
//   {"schema": "phri.tuning.checkpoint/1", "fingerprint": "<sha256>", "seed": 1,
//    "stages": [{"label": "global", "algorithm": "GN_DIRECT_L", "max_evaluations": 120}, …],
//    "finished": false, "termination": "interrupted", "best_id": 17,
//    "evaluations": [{"id": 0, "stage": 0, "x": [...], "objective": 1.0, "ok": true,
//                     "feasible": true, "message": "", "total": 1.0, "comfort": 1.0,
//                     "error": 1.0, "penalty": 0.0, "raw": [...9], "normalised": [...9],
//                     "min_clearance_m": 0.3, "max_speed": 0.6, "tracking_error_u": 0.1,
//                     "collision_runs": 0, "goal_missed_runs": 0, "failed_runs": 0,
//                     "num_runs": 8}, …],
//    "extra": {...}}   // free-form context from the caller (spec, profile, robot file)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "phri/tuning/tuner.h"

namespace phri::tuning {

inline constexpr const char* kCheckpointSchema = "phri.tuning.checkpoint/1";

struct Checkpoint {
  std::string fingerprint;
  std::uint64_t seed = 0;
  std::vector<StageOptions> stages;
  bool finished = false;
  std::string termination;
  int best_id = -1;
  std::vector<EvaluationRecord> evaluations;
  std::string extra_json = "{}";  // caller context, a JSON object as text
};

std::string CheckpointToJson(const Checkpoint& checkpoint);
/// Throws std::runtime_error naming `source` and the problem (missing key, wrong schema, …).
Checkpoint ParseCheckpointJson(const std::string& text, const std::string& source);

void SaveCheckpoint(const std::string& path, const Checkpoint& checkpoint);
Checkpoint LoadCheckpoint(const std::string& path);

}  // namespace phri::tuning
