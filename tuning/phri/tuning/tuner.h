// The search: NLopt stages over the decision vector (log space), with the parts NLopt does not
// provide — our own best-so-far record, every exception handled, a deterministic and replayable
// evaluation log (checkpoint/resume), progress reports and a clean stop on request.
//
// Stages run in order; stage 0 starts from the space's start point (the paper's gains), each later
// stage from the best point so far under that stage's objective. The usual recipe is a global
// stage (GN_DIRECT_L, GN_CRS2_LM or GN_ISRES, a fixed evaluation budget: global algorithms ignore
// xtol/ftol) then a local polish (LN_BOBYQA on smooth costs, LN_SBPLX or LN_COBYLA with kinks).
// Extra stages with `comfort_share` set optimise another weighting of comfort against error (the
// Pareto sweep, pareto.h); the best point overall is always judged by the problem's own weights.
//
// Determinism and resume. nlopt::srand(seed) is called in the optimising thread before the first
// stage, the objective is a deterministic function of x (common random numbers, bit-identical
// for any thread count), and no stage uses a time limit unless asked: so the sequence of points
// NLopt asks for is a function of the options alone. A checkpoint is the evaluation log (every x
// and its cost). Resuming re-runs the same optimiser from the start and answers each request
// from the log while it lasts — after checking that the point asked for is bit-for-bit the one
// logged — then evaluates new points. The resumed run therefore ends exactly where an
// uninterrupted one would (same evaluations, same best point), and the RNG state needs no
// saving: it is reproduced by the replay. (A `max_time_s` that triggers makes the end
// time-dependent; resume still replays the log, but the continuation then depends on the clock.)
//
// Several candidates per round. DIRECT-L and BOBYQA ask for one point at a time, so a bank of N
// runs keeps at most N ranks × threads busy. A local stage with `starts` K > 1 runs K optimisers
// in lock-step: start 0 from the best point so far (the stage of `starts` 1), the others from
// the next best points of the history that are at least a tenth of each range apart. Each runs
// in its own thread against an objective that waits for the round; once every start still
// running has asked for its point, the K points (in start order) are evaluated as one batch of
// K × N runs (TuningProblem::EvaluateMany) and each start gets its value. The records of a round
// are logged in start order, with their start, so the log — and with it resume — does not
// depend on thread timing. Start 0 asks for exactly the points of the one-start stage, so K
// starts end at least as low on the tuning bank as one; each start has the stage's budget.
//
// A population stage (algorithm "DE": differential evolution, our own, not NLopt's) is global
// and batched by construction: NLopt's CRS2 and ISRES ask for one point at a time through a
// callback, so their points cannot be evaluated together without changing what they do. DE
// draws a whole generation from a seeded Random (the optimiser seed and the stage's
// index), evaluates it as one batch (EvaluateMany) and then selects, so its points — and its
// log, resume included — are a function of the options and the costs alone.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/tuning/cost.h"
#include "phri/tuning/tuning_problem.h"

namespace phri::tuning {

/// The most starts a stage may run in lock-step (one thread each).
inline constexpr int kMaxStarts = 64;

struct StageOptions {
  std::string label;                      // "global", "local", "pareto s=0.25"; "" → algorithm
  std::string algorithm = "GN_DIRECT_L";  // NLopt name (derivative-free ones, see IsValid)
  int max_evaluations = 100;              // > 0
  double max_time_s = 0.0;                // 0: none (see the header comment)
  double xtol_rel = 1e-4;                 // local algorithms only (global ones ignore it)
  double ftol_rel = 1e-6;                 // local algorithms only
  /// Local algorithms: initial step in log units (0.3 ≈ ±35 %); 0 = automatic. It is capped to a
  /// quarter of each variable's range (BOBYQA needs ub − lb ≥ 2 × step).
  double initial_step = 0.0;
  /// CRS2 / ISRES population (0 = NLopt's default); DE: candidates per generation, one batch
  /// each (0 = DefaultPopulation).
  int population = 0;
  double differential_weight = 0.6;  // DE: F of v = x_a + F (x_b − x_c), in (0, 2]
  double crossover = 0.9;            // DE: share of coordinates taken from v, in [0, 1]
  /// Local algorithms: K starts run in lock-step, each with this stage's budget (see the header
  /// comment); 1 = one start from the best point so far.
  int starts = 1;
  /// Optimise s C + (1 − s) E with this s instead of the problem's (Pareto sweep stages).
  std::optional<double> comfort_share;

  bool IsValid(std::string* error = nullptr) const;
};

/// The algorithms the tuner accepts: the derivative-free NLopt ones GN_DIRECT, GN_DIRECT_L,
/// GN_DIRECT_L_RAND, GN_CRS2_LM, GN_ISRES, GN_ESCH, LN_BOBYQA, LN_SBPLX, LN_COBYLA,
/// LN_NELDERMEAD, LN_NEWUOA_BOUND, LN_PRAXIS, and DE (the batched population stage).
std::vector<std::string> SupportedAlgorithms();

/// A DE stage's generation size when `population` is 0: 5 per free variable, at least 8.
int DefaultPopulation(int num_free);

/// Candidates per round a stage evaluates together: `starts` of a local stage, the generation
/// of a DE stage, else 1.
int BatchSize(const StageOptions& stage, int num_free);

/// The most evaluations a stage may make: max_evaluations per start.
int StageBudget(const StageOptions& stage);

/// One evaluated candidate.
struct EvaluationRecord {
  int id = 0;              // 0, 1, … in the order NLopt asked
  int stage = 0;           // index into TunerOptions::stages
  int start = 0;           // which start of a stage with `starts` > 1 asked for it
  std::vector<double> x;   // decision vector (log space, clamped into the bounds)
  double objective = 0.0;  // what the stage's optimiser was given
  CostBreakdown cost;      // cost.total is J under the problem's own weights
  bool replayed = false;   // answered from the resume log, not evaluated in this process
};

struct TuningProgress {
  int evaluations = 0;      // so far, including replayed ones
  int max_evaluations = 0;  // Σ stage budgets (StageBudget: each start's budget counts)
  int stage = 0;
  int num_stages = 0;
  std::string stage_label;
  double best_total = 0.0;  // best J so far
  bool best_feasible = false;
  double elapsed_s = 0.0;
  /// What the stages' budgets left would take at the rate of fresh evaluations measured in
  /// rounds of each stage's BatchSize (a batch size not seen yet: the mean rate so far); the
  /// current stage counts its own budget left. < 0: unknown.
  double remaining_s = -1.0;
  bool replaying = false;
};

struct TunerOptions {
  std::vector<StageOptions> stages = DefaultStages();
  std::uint64_t seed = 1;  // nlopt::srand (stochastic algorithms)

  /// Checkpoint file (JSON), written atomically every `checkpoint_every` fresh evaluations, at
  /// the end of each stage and at the end of the run; "" = none.
  std::string checkpoint_path;
  int checkpoint_every = 1;
  /// Context stored in the checkpoint's "extra" object (a JSON object as text; "" = {}).
  std::string checkpoint_extra_json;

  /// Evaluation log to replay (resume), from LoadCheckpoint. Its fingerprint must match the
  /// problem's.
  std::vector<EvaluationRecord> resume_history;
  std::string resume_fingerprint;

  /// Called after every evaluation, from the optimising thread.
  std::function<void(const TuningProgress&)> progress;
  /// Polled before every evaluation; when true the run stops cleanly (SIGINT).
  const std::atomic<bool>* stop_requested = nullptr;

  static std::vector<StageOptions> DefaultStages();
  bool IsValid(std::string* error = nullptr) const;
};

enum class TuningTermination {
  kCompleted,       // every stage ran to one of its stopping criteria
  kInterrupted,     // stop_requested: the best point so far is kept and the checkpoint written
  kStageFailed,     // a stage ended with an NLopt error (invalid arguments, out of memory,
                    // failure); later stages still ran; see the stage messages
  kResumeMismatch,  // the checkpoint does not belong to this problem or diverged from it
  kInvalidInput,    // options invalid: nothing was evaluated
  kFault,           // a run could not be executed (RunFault: a rank's fault, not the candidate's);
                    // the checkpoint holds every evaluation before it, --resume goes on
};
const char* ToString(TuningTermination termination);

struct StageSummary {
  std::string label;
  std::string algorithm;
  /// NLopt's result: "SUCCESS", "FTOL_REACHED", "XTOL_REACHED", "MAXEVAL_REACHED",
  /// "MAXTIME_REACHED", "ROUNDOFF_LIMITED" (usually usable), "FORCED_STOP", "INVALID_ARGS",
  /// "OUT_OF_MEMORY", "FAILURE"; "SKIPPED" when it did not run.
  std::string result = "SKIPPED";
  std::string message;
  int evaluations = 0;
  double best_objective = 0.0;  // under the stage's own weighting
  double time_s = 0.0;
};

struct TuningSummary {
  TuningTermination termination = TuningTermination::kInvalidInput;
  std::string message;
  std::vector<StageSummary> stages;

  int evaluations = 0;           // records in history
  int replayed_evaluations = 0;  // of which answered from the resume log
  int failed_evaluations = 0;    // cost not ok (failure_penalty)
  int infeasible_evaluations = 0;
  double time_s = 0.0;
  std::uint64_t seed = 0;
  std::string fingerprint;

  CostBreakdown baseline;  // the paper's gains
  int best_id = -1;        // into history; -1 if nothing was evaluated
  CostBreakdown best;      // cost of the best point (J under the problem's weights)
  std::vector<double> best_x;
  ControllerConfig best_config;
  std::vector<EvaluationRecord> history;

  /// A usable result: a best point that is ok and feasible.
  bool usable() const { return best_id >= 0 && best.ok && best.feasible; }
  /// One paragraph: termination, evaluations, best J, comfort and error against the baseline.
  std::string BriefReport() const;
  /// Stages, then every cost term at the baseline and at the best point.
  std::string FullReport() const;
};

/// Runs the stages. Never throws for optimiser or evaluation failures (they end up in the
/// summary); only std::bad_alloc outside the optimiser can escape.
TuningSummary Tune(const TuningProblem& problem, const TunerOptions& options);

}  // namespace phri::tuning
