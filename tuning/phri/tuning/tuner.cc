#include "phri/tuning/tuner.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <new>
#include <nlopt.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "phri/sim/random.h"
#include "phri/tuning/checkpoint.h"
#include "phri/tuning/distributed.h"
#include "phri/util/number_format.h"

namespace phri::tuning {
namespace {

struct AlgorithmInfo {
  const char* name;
  nlopt::algorithm algorithm;  // unused for our own population stage
  bool global;
  bool population = false;  // ours: RunPopulation, not NLopt
};

constexpr std::array<AlgorithmInfo, 13> kAlgorithms = {{
    {"GN_DIRECT", nlopt::GN_DIRECT, true},
    {"GN_DIRECT_L", nlopt::GN_DIRECT_L, true},
    {"GN_DIRECT_L_RAND", nlopt::GN_DIRECT_L_RAND, true},
    {"GN_CRS2_LM", nlopt::GN_CRS2_LM, true},
    {"GN_ISRES", nlopt::GN_ISRES, true},
    {"GN_ESCH", nlopt::GN_ESCH, true},
    {"LN_BOBYQA", nlopt::LN_BOBYQA, false},
    {"LN_SBPLX", nlopt::LN_SBPLX, false},
    {"LN_COBYLA", nlopt::LN_COBYLA, false},
    {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD, false},
    {"LN_NEWUOA_BOUND", nlopt::LN_NEWUOA_BOUND, false},
    {"LN_PRAXIS", nlopt::LN_PRAXIS, false},
    {"DE", nlopt::GN_CRS2_LM, true, true},
}};

const AlgorithmInfo* FindAlgorithm(const std::string& name) {
  for (const AlgorithmInfo& a : kAlgorithms) {
    if (name == a.name) return &a;
  }
  return nullptr;
}

const char* ResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    case nlopt::FAILURE:
      return "FAILURE";
    case nlopt::INVALID_ARGS:
      return "INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "FORCED_STOP";
    default:
      return "UNKNOWN";
  }
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A multi-start stage's starts are at least this far apart (a share of each variable's range,
// max norm) while the history has such points.
constexpr double kStartSeparation = 0.1;

// The stream of a DE stage's generator: the optimiser seed with this plus the stage's index, so
// two DE stages draw different numbers and no stage draws NLopt's.
constexpr std::uint64_t kPopulationStream = 0x4445'0000;

// Thrown through NLopt (as nlopt::forced_stop) when the run must stop; the reason is kept here.
enum class StopReason { kNone, kInterrupted, kMismatch, kFault };

class Driver {
 public:
  Driver(const TuningProblem& problem, const TunerOptions& options, TuningSummary* summary)
      : problem_(problem), options_(options), summary_(*summary) {
    for (const StageOptions& s : options_.stages) budget_ += StageBudget(s);
  }

  void Run() {
    const auto start = std::chrono::steady_clock::now();
    start_ = start;
    nlopt::srand(static_cast<unsigned long>(options_.seed));  // in the optimising thread
    for (std::size_t s = 0; s < options_.stages.size(); ++s) {
      RunStage(static_cast<int>(s));
      if (stop_ != StopReason::kNone) break;
    }
    summary_.time_s = Seconds(start);
  }

  StopReason stop() const { return stop_; }
  const std::string& stop_message() const { return stop_message_; }
  bool any_stage_failed() const { return stage_failed_; }
  void WriteCheckpoint(bool finished, const std::string& termination) {
    if (options_.checkpoint_path.empty()) return;
    Checkpoint c;
    c.fingerprint = problem_.fingerprint();
    c.seed = options_.seed;
    c.stages = options_.stages;
    c.finished = finished;
    c.termination = termination;
    c.best_id = summary_.best_id;
    c.evaluations = summary_.history;
    c.extra_json = options_.checkpoint_extra_json;
    // Rank 0 writes; every rank learns whether it could, so all end the same way.
    std::string error = RunOnRoot([&] { SaveCheckpoint(options_.checkpoint_path, c); });
    if (!error.empty()) checkpoint_error_ = std::move(error);
  }
  const std::string& checkpoint_error() const { return checkpoint_error_; }

 private:
  double StageShare(int stage) const {
    const StageOptions& s = options_.stages[static_cast<std::size_t>(stage)];
    return s.comfort_share.value_or(problem_.cost_options().weights.comfort_share);
  }

  // The best point so far under `share` (ties: the earliest), or the start point.
  std::vector<double> BestUnder(double share) const {
    const EvaluationRecord* best = nullptr;
    double best_value = 0.0;
    for (const EvaluationRecord& r : summary_.history) {
      const double v = problem_.cost_model().TotalWithShare(r.cost, share);
      if (!best || v < best_value) {
        best = &r;
        best_value = v;
      }
    }
    return best ? best->x : problem_.space().start();
  }

  void RunStage(int stage) {
    const StageOptions& options = options_.stages[static_cast<std::size_t>(stage)];
    StageSummary& out = summary_.stages[static_cast<std::size_t>(stage)];
    out.label = options.label.empty() ? options.algorithm : options.label;
    out.algorithm = options.algorithm;
    stage_ = stage;
    batch_ = BatchSize(options, problem_.space().num_free());
    share_ = StageShare(stage);
    stage_evaluations_ = 0;
    stage_best_ = std::numeric_limits<double>::infinity();
    const auto start = std::chrono::steady_clock::now();
    const int n = problem_.space().num_free();
    std::vector<double> x = stage == 0 ? problem_.space().start() : BestUnder(share_);

    if (StopRequestedOnAnyRank(options_.stop_requested)) {
      stop_ = StopReason::kInterrupted;
      out.result = "FORCED_STOP";
      out.message = "stop requested before the stage";
      return;
    }
    if (n == 0) {
      // Every variable fixed: the only candidate is the start point.
      if (summary_.history.empty()) {
        try {
          Evaluate(x.data(), 0);
          out.result = "SUCCESS";
          out.message = "every variable is fixed: one evaluation";
        } catch (const nlopt::forced_stop&) {
          out.result = "FORCED_STOP";
          out.message = stop_message_;
        }
      } else {
        out.result = "SUCCESS";
        out.message = "every variable is fixed: nothing to search";
      }
      out.evaluations = stage_evaluations_;
      out.best_objective = stage_best_;
      out.time_s = Seconds(start);
      return;
    }
    const AlgorithmInfo* info = FindAlgorithm(options.algorithm);
    if (info->population || options.starts > 1) {
      if (info->population) {
        RunPopulation(options, x, &out);
      } else {
        RunStarts(options, *info, x, &out);
      }
      out.evaluations = stage_evaluations_;
      out.best_objective = std::isfinite(stage_best_) ? stage_best_ : 0.0;
      out.time_s = Seconds(start);
      WriteCheckpoint(false, "running");
      return;
    }
    try {
      nlopt::opt opt(info->algorithm, static_cast<unsigned>(n));
      opt.set_lower_bounds(problem_.space().lower());
      opt.set_upper_bounds(problem_.space().upper());
      opt.set_min_objective(&Driver::Objective, this);
      opt.set_maxeval(options.max_evaluations);
      if (options.max_time_s > 0.0) opt.set_maxtime(options.max_time_s);
      if (options.population > 0) opt.set_population(static_cast<unsigned>(options.population));
      if (!info->global) SetLocalOptions(options, &opt);
      double f = 0.0;
      const nlopt::result r = opt.optimize(x, f);
      out.result = ResultName(r);
    } catch (const nlopt::roundoff_limited&) {
      out.result = "ROUNDOFF_LIMITED";
      out.message = "NLopt stopped on round-off; the best point so far is kept (usually usable)";
    } catch (const nlopt::forced_stop&) {
      out.result = "FORCED_STOP";
      out.message = stop_ == StopReason::kNone ? "NLopt forced stop" : stop_message_;
    } catch (const std::bad_alloc&) {
      out.result = "OUT_OF_MEMORY";
      out.message = "NLopt ran out of memory";
      stage_failed_ = true;
    } catch (const std::invalid_argument& e) {
      out.result = "INVALID_ARGS";
      out.message = std::string("NLopt rejected the arguments: ") + e.what();
      stage_failed_ = true;
    } catch (const std::exception& e) {
      out.result = "FAILURE";
      out.message = std::string("NLopt failed: ") + e.what();
      stage_failed_ = true;
    } catch (...) {
      out.result = "FAILURE";
      out.message = "NLopt failed with an unknown exception";
      stage_failed_ = true;
    }
    out.evaluations = stage_evaluations_;
    out.best_objective = std::isfinite(stage_best_) ? stage_best_ : 0.0;
    out.time_s = Seconds(start);
    WriteCheckpoint(false, "running");
  }

  void SetLocalOptions(const StageOptions& options, nlopt::opt* opt) const {
    const int n = problem_.space().num_free();
    opt->set_xtol_rel(options.xtol_rel);
    opt->set_ftol_rel(options.ftol_rel);
    std::vector<double> step(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double range = problem_.space().upper()[k] - problem_.space().lower()[k];
      const double wanted = options.initial_step > 0.0 ? options.initial_step : 0.3;
      step[k] = std::min(wanted, 0.25 * range);  // BOBYQA: ub − lb ≥ 2 × step
    }
    opt->set_initial_step(step);
  }

  // The start points of a stage with `starts` K > 1: `first` (the best point so far), then the
  // best points of the history under the stage's share (ties: the earliest) that lie at least
  // kStartSeparation of every range (max norm) from those already taken, then, to make up K,
  // the next best distinct points. Fewer than K when the history has fewer distinct points.
  std::vector<std::vector<double>> StartPoints(const std::vector<double>& first, int k) const {
    const DecisionSpace& space = problem_.space();
    std::vector<const EvaluationRecord*> order;
    for (const EvaluationRecord& r : summary_.history) order.push_back(&r);
    std::stable_sort(order.begin(), order.end(), [&](const auto* a, const auto* b) {
      return problem_.cost_model().TotalWithShare(a->cost, share_) <
             problem_.cost_model().TotalWithShare(b->cost, share_);
    });
    std::vector<std::vector<double>> out{first};
    auto distance = [&](const std::vector<double>& a, const std::vector<double>& b) {
      double d = 0.0;
      for (std::size_t i = 0; i < a.size(); ++i) {
        const double range = space.upper()[i] - space.lower()[i];
        d = std::max(d, range > 0.0 ? std::abs(a[i] - b[i]) / range : 0.0);
      }
      return d;
    };
    for (const double separation : {kStartSeparation, 0.0}) {
      for (const EvaluationRecord* r : order) {
        if (static_cast<int>(out.size()) >= k) break;
        bool far = true;
        for (const std::vector<double>& p : out) {
          far = far && (separation > 0.0 ? distance(p, r->x) >= separation : !SameBits(p, r->x));
        }
        if (far) out.push_back(r->x);
      }
    }
    return out;
  }

  // A local stage with K starts in lock-step (see tuner.h): each start's optimiser runs in its
  // own thread against an objective that waits for the round; this thread gathers the round's
  // points in start order, evaluates them as one batch and hands each start its value.
  void RunStarts(const StageOptions& options, const AlgorithmInfo& info,
                 const std::vector<double>& first, StageSummary* out) {
    const std::vector<std::vector<double>> starts = StartPoints(first, options.starts);
    const std::size_t k = starts.size();
    struct Slot {
      std::vector<double> x;
      bool asking = false;    // x waits for its value
      bool answered = false;  // value is set
      bool finished = false;  // the optimiser returned
      double value = 0.0;
      std::string result;
      std::string message;
      bool failed = false;
    };
    std::vector<Slot> slots(k);
    std::mutex mutex;
    std::condition_variable changed;
    bool stop = false;
    struct Context {
      Slot* slot;
      std::mutex* mutex;
      std::condition_variable* changed;
      bool* stop;
    };
    std::vector<Context> contexts;
    for (Slot& slot : slots) contexts.push_back({&slot, &mutex, &changed, &stop});
    auto objective = [](unsigned n, const double* x, double*, void* data) -> double {
      Context& c = *static_cast<Context*>(data);
      std::unique_lock<std::mutex> lock(*c.mutex);
      c.slot->x.assign(x, x + n);
      c.slot->asking = true;
      c.slot->answered = false;
      c.changed->notify_all();
      c.changed->wait(lock, [&] { return c.slot->answered || *c.stop; });
      c.slot->asking = false;
      if (!c.slot->answered) throw nlopt::forced_stop();
      return c.slot->value;
    };
    auto run = [&](std::size_t s) {
      Slot& slot = slots[s];
      try {
        nlopt::opt opt(info.algorithm, static_cast<unsigned>(problem_.space().num_free()));
        opt.set_lower_bounds(problem_.space().lower());
        opt.set_upper_bounds(problem_.space().upper());
        opt.set_min_objective(+objective, &contexts[s]);
        opt.set_maxeval(options.max_evaluations);
        SetLocalOptions(options, &opt);
        std::vector<double> x = starts[s];
        double f = 0.0;
        slot.result = ResultName(opt.optimize(x, f));
      } catch (const nlopt::roundoff_limited&) {
        slot.result = "ROUNDOFF_LIMITED";
      } catch (const nlopt::forced_stop&) {
        slot.result = "FORCED_STOP";
      } catch (const std::bad_alloc&) {
        slot.result = "OUT_OF_MEMORY";
        slot.failed = true;
      } catch (const std::invalid_argument& e) {
        slot.result = "INVALID_ARGS";
        slot.message = e.what();
        slot.failed = true;
      } catch (const std::exception& e) {
        slot.result = "FAILURE";
        slot.message = e.what();
        slot.failed = true;
      } catch (...) {
        slot.result = "FAILURE";
        slot.failed = true;
      }
      std::lock_guard<std::mutex> lock(mutex);
      slot.finished = true;
      changed.notify_all();
    };
    std::vector<std::thread> threads;
    for (std::size_t s = 0; s < k; ++s) threads.emplace_back(run, s);
    {
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        // A round: every start that has not finished asks for a point.
        changed.wait(lock, [&] {
          for (const Slot& slot : slots) {
            if (!slot.finished && !(slot.asking && !slot.answered)) return false;
          }
          return true;
        });
        std::vector<std::size_t> asking;
        for (std::size_t s = 0; s < k; ++s) {
          if (!slots[s].finished) asking.push_back(s);
        }
        if (asking.empty()) break;
        if (stop) {  // the waiting starts throw nlopt::forced_stop
          changed.notify_all();
          changed.wait(lock, [&] {
            for (const Slot& slot : slots) {
              if (!slot.finished) return false;
            }
            return true;
          });
          break;
        }
        std::vector<std::vector<double>> xs;
        for (std::size_t s : asking) xs.push_back(slots[s].x);
        lock.unlock();
        std::vector<double> values;
        const bool go_on = EvaluateRound(xs, asking, &values);
        lock.lock();
        if (!go_on) {
          stop = true;
        } else {
          for (std::size_t j = 0; j < asking.size(); ++j) {
            slots[asking[j]].value = values[j];
            slots[asking[j]].answered = true;
          }
        }
        changed.notify_all();
      }
    }
    for (std::thread& t : threads) t.join();
    out->result = stop ? "FORCED_STOP" : slots[0].result;
    std::string results;
    for (std::size_t s = 0; s < k; ++s) {
      results += (s ? ", " : "") + std::to_string(s) + " " + slots[s].result;
      if (!slots[s].message.empty()) results += " (" + slots[s].message + ")";
      stage_failed_ = stage_failed_ || slots[s].failed;
    }
    out->message = (stop && stop_ != StopReason::kNone ? stop_message_ + "; " : std::string()) +
                   std::to_string(k) + " starts in lock-step: " + results;
  }

  // A DE stage (see tuner.h): generation 0 is `first` and a Latin hypercube sample of the box;
  // then each generation makes one trial per member, DE/rand/1/bin (v = x_a + F (x_b − x_c)
  // with a, b, c distinct members other than the target, each coordinate from v with
  // probability CR and at least one), evaluates the trials as one batch and keeps each trial
  // that is no worse than its target. A coordinate of v outside the bounds is put halfway
  // between the target's and the bound, so every point lies in the box. It stops at the budget
  // (the last generation is cut to it) or when the population spans less than xtol_rel of
  // every range.
  void RunPopulation(const StageOptions& options, const std::vector<double>& first,
                     StageSummary* out) {
    const DecisionSpace& space = problem_.space();
    const std::size_t n = first.size();
    const std::vector<double>& lo = space.lower();
    const std::vector<double>& hi = space.upper();
    Random rng(options_.seed, kPopulationStream + static_cast<std::uint64_t>(stage_));
    auto index = [&rng](std::size_t k) {  // uniform on [0, k)
      return std::min(k - 1, static_cast<std::size_t>(rng.Uniform() * static_cast<double>(k)));
    };
    const auto size = static_cast<std::size_t>(
        std::min(BatchSize(options, static_cast<int>(n)), options.max_evaluations));
    std::vector<std::vector<double>> members(size, first);
    for (std::size_t d = 0; d < n; ++d) {
      std::vector<std::size_t> strata(size - 1);
      for (std::size_t i = 0; i < strata.size(); ++i) strata[i] = i;
      for (std::size_t i = strata.size(); i > 1; --i) std::swap(strata[i - 1], strata[index(i)]);
      for (std::size_t i = 1; i < size; ++i) {
        const double u =
            (static_cast<double>(strata[i - 1]) + rng.Uniform()) / static_cast<double>(size - 1);
        members[i][d] = std::min(hi[d], lo[d] + u * (hi[d] - lo[d]));
      }
    }
    std::vector<double> values;
    int left = options.max_evaluations;
    int generations = 0;
    auto round = [&](const std::vector<std::vector<double>>& xs, std::vector<double>* f) {
      left -= static_cast<int>(xs.size());
      // Start 0 for all: a generation is not a set of starts for the validation pick.
      return EvaluateRound(xs, std::vector<std::size_t>(xs.size(), 0), f);
    };
    auto stopped = [&] {
      out->result = "FORCED_STOP";
      out->message = stop_message_;
    };
    if (!round(members, &values)) return stopped();
    out->result = "MAXEVAL_REACHED";
    while (left > 0 && size >= 4) {
      double spread = 0.0;  // of the population, as a share of each range (max norm)
      for (std::size_t d = 0; d < n; ++d) {
        double a = members[0][d], b = members[0][d];
        for (const std::vector<double>& m : members) a = std::min(a, m[d]), b = std::max(b, m[d]);
        spread = std::max(spread, hi[d] > lo[d] ? (b - a) / (hi[d] - lo[d]) : 0.0);
      }
      if (spread < options.xtol_rel) {
        out->result = "XTOL_REACHED";
        break;
      }
      const std::size_t m = std::min(size, static_cast<std::size_t>(left));
      std::vector<std::vector<double>> trials(m);
      for (std::size_t i = 0; i < m; ++i) {
        std::size_t abc[3];
        for (int j = 0; j < 3; ++j) {
          do {
            abc[j] = index(size);
          } while (abc[j] == i || (j > 0 && abc[j] == abc[0]) || (j > 1 && abc[j] == abc[1]));
        }
        const std::size_t forced = index(n);
        trials[i] = members[i];
        for (std::size_t d = 0; d < n; ++d) {
          const bool take = rng.Uniform() < options.crossover;
          if (d != forced && !take) continue;
          double v = members[abc[0]][d] +
                     options.differential_weight * (members[abc[1]][d] - members[abc[2]][d]);
          if (v < lo[d]) v = 0.5 * (members[i][d] + lo[d]);
          if (v > hi[d]) v = 0.5 * (members[i][d] + hi[d]);
          trials[i][d] = v;
        }
      }
      std::vector<double> trial_values;
      if (!round(trials, &trial_values)) return stopped();
      for (std::size_t i = 0; i < m; ++i) {
        if (trial_values[i] <= values[i]) {
          members[i] = std::move(trials[i]);
          values[i] = trial_values[i];
        }
      }
      ++generations;
    }
    out->message = std::to_string(size) + " candidates per generation, " +
                   std::to_string(generations) + " generations after the first";
  }

  // One round of a multi-start stage: the points of the starts `which` (in start order), the
  // logged ones replayed, the others evaluated as one batch. False when the search must stop
  // (stop request, resume mismatch, fault): then nothing of the round is kept.
  bool EvaluateRound(const std::vector<std::vector<double>>& xs,
                     const std::vector<std::size_t>& which, std::vector<double>* values) {
    if (StopRequestedOnAnyRank(options_.stop_requested)) {
      stop_ = StopReason::kInterrupted;
      stop_message_ =
          "stopped on request after " + std::to_string(summary_.history.size()) + " evaluations";
      return false;
    }
    std::vector<EvaluationRecord> records(xs.size());
    std::vector<std::vector<double>> fresh_x;
    std::vector<std::size_t> fresh;
    for (std::size_t j = 0; j < xs.size(); ++j) {
      EvaluationRecord& record = records[j];
      const std::size_t id = summary_.history.size() + j;
      record.id = static_cast<int>(id);
      record.stage = stage_;
      record.start = static_cast<int>(which[j]);
      record.x = problem_.space().Clamp(xs[j]);
      if (id < options_.resume_history.size()) {
        const EvaluationRecord& logged = options_.resume_history[id];
        if (logged.stage != stage_ || logged.start != record.start ||
            !SameBits(logged.x, record.x)) {
          stop_ = StopReason::kMismatch;
          stop_message_ = "the resume log diverges at evaluation " + std::to_string(id) +
                          ": the optimiser asked for another point than the one logged (was the "
                          "spec, the seed or the program changed?)";
          return false;
        }
        record = logged;
        record.replayed = true;
      } else {
        fresh_x.push_back(record.x);
        fresh.push_back(j);
      }
    }
    if (!fresh.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<CostBreakdown> costs;
      try {
        costs = problem_.EvaluateMany(fresh_x);
      } catch (const RunFault& e) {
        stop_ = StopReason::kFault;
        stop_message_ = "evaluations " + std::to_string(records[fresh[0]].id) + "–" +
                        std::to_string(records[fresh.back()].id) + ": " + e.what();
        return false;
      } catch (const std::exception& e) {
        costs.assign(fresh.size(),
                     problem_.cost_model().Failure(std::string("evaluation failed: ") + e.what()));
      }
      CountFresh(Seconds(t0), static_cast<int>(fresh.size()));
      for (std::size_t f = 0; f < fresh.size(); ++f) {
        EvaluationRecord& record = records[fresh[f]];
        record.cost = costs[f];
        record.objective = problem_.cost_model().TotalWithShare(record.cost, share_);
      }
    }
    values->clear();
    for (EvaluationRecord& record : records) {
      const bool replayed = record.replayed;
      if (replayed) ++summary_.replayed_evaluations;
      values->push_back(Commit(std::move(record), !replayed));
    }
    return true;
  }

  static double Objective(unsigned n, const double* x, double* /*grad*/, void* data) {
    return static_cast<Driver*>(data)->Evaluate(x, n);
  }

  // Throws nlopt::forced_stop to stop; everything else is caught.
  double Evaluate(const double* x, unsigned n) {
    if (StopRequestedOnAnyRank(options_.stop_requested)) {
      stop_ = StopReason::kInterrupted;
      stop_message_ =
          "stopped on request after " + std::to_string(summary_.history.size()) + " evaluations";
      throw nlopt::forced_stop();
    }
    EvaluationRecord record;
    bool fresh = false;
    try {
      record.id = static_cast<int>(summary_.history.size());
      record.stage = stage_;
      record.x = problem_.space().Clamp(std::span<const double>(x, n));
      const std::size_t id = summary_.history.size();
      if (id < options_.resume_history.size()) {
        const EvaluationRecord& logged = options_.resume_history[id];
        if (logged.stage != stage_ || !SameBits(logged.x, record.x)) {
          stop_ = StopReason::kMismatch;
          stop_message_ = "the resume log diverges at evaluation " + std::to_string(id) +
                          ": the optimiser asked for another point than the one logged (was the "
                          "spec, the seed or the program changed?)";
          throw nlopt::forced_stop();
        }
        record = logged;
        record.replayed = true;
        ++summary_.replayed_evaluations;
      } else {
        const auto t0 = std::chrono::steady_clock::now();
        record.cost = problem_.Evaluate(record.x);
        record.objective = problem_.cost_model().TotalWithShare(record.cost, share_);
        CountFresh(Seconds(t0), 1);
        fresh = true;
      }
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (const RunFault& e) {
      // Not the candidate's cost: the evaluation is not logged, and --resume runs it again.
      stop_ = StopReason::kFault;
      stop_message_ = "evaluation " + std::to_string(summary_.history.size()) + ": " + e.what();
      throw nlopt::forced_stop();
    } catch (const std::exception& e) {
      record.cost = problem_.cost_model().Failure(std::string("evaluation failed: ") + e.what());
      record.objective = record.cost.total;
      fresh = true;
    }
    return Commit(std::move(record), fresh);
  }

  // Appends an evaluated (or replayed) record to the history, then the checkpoint and progress.
  double Commit(EvaluationRecord record, bool fresh) {
    if (!std::isfinite(record.objective)) {  // never hand NLopt a NaN
      record.cost = problem_.cost_model().Failure("non-finite objective");
      record.objective = record.cost.total;
    }
    summary_.history.push_back(std::move(record));
    const EvaluationRecord& r = summary_.history.back();
    if (!r.cost.ok) ++summary_.failed_evaluations;
    if (r.cost.ok && !r.cost.feasible) ++summary_.infeasible_evaluations;
    if (summary_.best_id < 0 || r.cost.total < summary_.best.total) {
      summary_.best_id = r.id;
      summary_.best = r.cost;
      summary_.best_x = r.x;
    }
    ++stage_evaluations_;
    stage_best_ = std::min(stage_best_, r.objective);
    if (fresh && ++since_checkpoint_ >= options_.checkpoint_every) {
      since_checkpoint_ = 0;
      WriteCheckpoint(false, "running");
    }
    Report(!fresh);
    return r.objective;
  }

  void CountFresh(double seconds, int count) {
    for (Rate* r : {&fresh_, &fresh_by_batch_[batch_]}) {
      r->count += count;
      r->seconds += seconds;
    }
  }

  // The budgets left (this stage's own, then every later stage's) at the rate measured for each
  // stage's batch size, or the mean rate where that size has not run yet; < 0 before any fresh
  // evaluation.
  double RemainingSeconds() const {
    if (fresh_.count == 0) return -1.0;
    const int n = problem_.space().num_free();
    double seconds = 0.0;
    for (std::size_t s = static_cast<std::size_t>(stage_); s < options_.stages.size(); ++s) {
      const StageOptions& stage = options_.stages[s];
      const int left =
          StageBudget(stage) - (static_cast<int>(s) == stage_ ? stage_evaluations_ : 0);
      const auto it = fresh_by_batch_.find(BatchSize(stage, n));
      const Rate& rate = it != fresh_by_batch_.end() ? it->second : fresh_;
      seconds += std::max(0, left) * (rate.seconds / rate.count);
    }
    return seconds;
  }

  void Report(bool replaying) {
    if (!options_.progress) return;
    TuningProgress p;
    p.evaluations = static_cast<int>(summary_.history.size());
    p.max_evaluations = budget_;
    p.stage = stage_;
    p.num_stages = static_cast<int>(options_.stages.size());
    p.stage_label = summary_.stages[static_cast<std::size_t>(stage_)].label;
    p.best_total = summary_.best.total;
    p.best_feasible = summary_.best.feasible;
    p.elapsed_s = Seconds(start_);
    p.replaying = replaying;
    p.remaining_s = RemainingSeconds();
    try {
      options_.progress(p);
    } catch (...) {
      // A failing progress display must not end the search.
    }
  }

  const TuningProblem& problem_;
  const TunerOptions& options_;
  TuningSummary& summary_;
  int budget_ = 0;
  int stage_ = 0;
  int batch_ = 1;  // BatchSize of the current stage
  double share_ = 0.5;
  int stage_evaluations_ = 0;
  double stage_best_ = 0.0;
  int since_checkpoint_ = 0;
  // Fresh evaluations and their wall time, over all and per batch size (BatchSize of the stage
  // that made them): a round of K candidates costs less than K rounds of one on enough cores.
  struct Rate {
    int count = 0;
    double seconds = 0.0;
  };
  Rate fresh_;
  std::map<int, Rate> fresh_by_batch_;
  std::chrono::steady_clock::time_point start_;
  StopReason stop_ = StopReason::kNone;
  std::string stop_message_;
  bool stage_failed_ = false;
  std::string checkpoint_error_;
};

}  // namespace

bool StageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!FindAlgorithm(algorithm)) {
    std::string names;
    for (const AlgorithmInfo& a : kAlgorithms)
      names += (names.empty() ? "" : ", ") + std::string(a.name);
    return fail("algorithm '" + algorithm + "' is not one of the derivative-free algorithms the " +
                "tuner supports (" + names + ")");
  }
  if (max_evaluations <= 0) return fail("max_evaluations must be > 0");
  if (!(max_time_s >= 0.0) || !std::isfinite(max_time_s)) return fail("max_time_s must be ≥ 0");
  if (!(xtol_rel >= 0.0) || !(ftol_rel >= 0.0)) return fail("xtol_rel, ftol_rel must be ≥ 0");
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step)) {
    return fail("initial_step must be ≥ 0");
  }
  if (population < 0) return fail("population must be ≥ 0");
  const AlgorithmInfo* info = FindAlgorithm(algorithm);
  if (info->population) {
    // A generation's trial needs three other members; the clock would make the generations
    // depend on the machine.
    if (population != 0 && population < 4) return fail("DE needs population 0 or ≥ 4");
    if (!(differential_weight > 0.0 && differential_weight <= 2.0)) {
      return fail("differential_weight must be in (0, 2]");
    }
    if (!(crossover >= 0.0 && crossover <= 1.0)) return fail("crossover must be in [0, 1]");
    if (max_time_s > 0.0) return fail("DE needs an evaluation budget, not max_time_s");
  }
  if (starts < 1 || starts > kMaxStarts) {
    return fail("starts must be in [1, " + std::to_string(kMaxStarts) + "]");
  }
  if (starts > 1) {
    // Each start's optimiser runs in a thread of its own: only deterministic local algorithms
    // (PRAXIS draws random numbers), and no clock.
    if (info->global || algorithm == "LN_PRAXIS") {
      return fail(
          "starts > 1 needs a deterministic local algorithm (LN_BOBYQA, LN_SBPLX, "
          "LN_COBYLA, LN_NELDERMEAD, LN_NEWUOA_BOUND), not " +
          algorithm);
    }
    if (max_time_s > 0.0) return fail("starts > 1 needs an evaluation budget, not max_time_s");
  }
  if (comfort_share && !(*comfort_share >= 0.0 && *comfort_share <= 1.0)) {
    return fail("comfort_share must be in [0, 1]");
  }
  return true;
}

std::vector<std::string> SupportedAlgorithms() {
  std::vector<std::string> names;
  for (const AlgorithmInfo& a : kAlgorithms) names.emplace_back(a.name);
  return names;
}

int DefaultPopulation(int num_free) { return std::max(8, 5 * num_free); }

int BatchSize(const StageOptions& stage, int num_free) {
  const AlgorithmInfo* info = FindAlgorithm(stage.algorithm);
  if (info && info->population) {
    return stage.population > 0 ? stage.population : DefaultPopulation(num_free);
  }
  return std::max(1, stage.starts);
}

int StageBudget(const StageOptions& stage) {
  return stage.max_evaluations * std::max(1, stage.starts);
}

std::vector<StageOptions> TunerOptions::DefaultStages() {
  StageOptions global;
  global.label = "global";
  global.algorithm = "GN_DIRECT_L";
  global.max_evaluations = 120;
  StageOptions local;
  local.label = "local";
  local.algorithm = "LN_BOBYQA";
  local.max_evaluations = 80;
  return {global, local};
}

bool TunerOptions::IsValid(std::string* error) const {
  if (stages.empty()) {
    if (error) *error = "no optimisation stage";
    return false;
  }
  for (std::size_t i = 0; i < stages.size(); ++i) {
    std::string e;
    if (!stages[i].IsValid(&e)) {
      if (error) *error = "stage " + std::to_string(i) + ": " + e;
      return false;
    }
  }
  if (checkpoint_every <= 0) {
    if (error) *error = "checkpoint_every must be > 0";
    return false;
  }
  return true;
}

const char* ToString(TuningTermination termination) {
  switch (termination) {
    case TuningTermination::kCompleted:
      return "completed";
    case TuningTermination::kInterrupted:
      return "interrupted";
    case TuningTermination::kStageFailed:
      return "stage_failed";
    case TuningTermination::kResumeMismatch:
      return "resume_mismatch";
    case TuningTermination::kInvalidInput:
      return "invalid_input";
    case TuningTermination::kFault:
      return "fault";
  }
  return "?";
}

TuningSummary Tune(const TuningProblem& problem, const TunerOptions& options) {
  TuningSummary summary;
  summary.seed = options.seed;
  summary.fingerprint = problem.fingerprint();
  summary.baseline = problem.baseline();
  summary.best_config = problem.baseline_config();
  std::string error;
  if (!options.IsValid(&error)) {
    summary.termination = TuningTermination::kInvalidInput;
    summary.message = "invalid tuner options: " + error;
    return summary;
  }
  if (!options.resume_history.empty() && options.resume_fingerprint != problem.fingerprint()) {
    summary.termination = TuningTermination::kResumeMismatch;
    summary.message =
        "the checkpoint was made for another problem (its fingerprint differs: spec, robot, bank, "
        "baseline or program changed); start a new run instead of resuming";
    return summary;
  }
  summary.stages.resize(options.stages.size());
  for (std::size_t i = 0; i < options.stages.size(); ++i) {
    summary.stages[i].label =
        options.stages[i].label.empty() ? options.stages[i].algorithm : options.stages[i].label;
    summary.stages[i].algorithm = options.stages[i].algorithm;
  }

  Driver driver(problem, options, &summary);
  driver.Run();

  switch (driver.stop()) {
    case StopReason::kInterrupted:
      summary.termination = TuningTermination::kInterrupted;
      summary.message = driver.stop_message();
      break;
    case StopReason::kMismatch:
      summary.termination = TuningTermination::kResumeMismatch;
      summary.message = driver.stop_message();
      break;
    case StopReason::kFault:
      summary.termination = TuningTermination::kFault;
      summary.message = driver.stop_message();
      break;
    case StopReason::kNone:
      summary.termination = driver.any_stage_failed() ? TuningTermination::kStageFailed
                                                      : TuningTermination::kCompleted;
      summary.message = driver.any_stage_failed() ? "a stage failed (see the stages)" : "";
      break;
  }
  if (summary.replayed_evaluations < static_cast<int>(options.resume_history.size()) &&
      summary.termination != TuningTermination::kResumeMismatch &&
      summary.termination != TuningTermination::kInterrupted &&
      summary.termination != TuningTermination::kFault) {
    summary.message += (summary.message.empty() ? "" : "; ") +
                       std::string("the resume log had more evaluations than the run used");
  }
  if (summary.best_id >= 0) {
    summary.best_config = problem.ConfigAt(summary.best_x);
  }
  summary.evaluations = static_cast<int>(summary.history.size());
  if (summary.termination != TuningTermination::kResumeMismatch) {
    driver.WriteCheckpoint(summary.termination == TuningTermination::kCompleted ||
                               summary.termination == TuningTermination::kStageFailed,
                           ToString(summary.termination));
  }
  if (!driver.checkpoint_error().empty()) {
    summary.message += (summary.message.empty() ? "" : "; ") +
                       std::string("checkpoint not written: ") + driver.checkpoint_error();
  }
  return summary;
}

std::string TuningSummary::BriefReport() const {
  std::ostringstream out;
  out << "Tuning " << ToString(termination);
  if (!message.empty()) out << " (" << message << ")";
  out << ": " << evaluations << " evaluations";
  if (replayed_evaluations > 0) out << " (" << replayed_evaluations << " replayed)";
  out << ", " << failed_evaluations << " failed, " << infeasible_evaluations << " infeasible, "
      << FormatShortest(std::round(time_s * 10) / 10) << " s. ";
  if (best_id < 0) {
    out << "No point was evaluated.";
    return out.str();
  }
  out << "Best #" << best_id << ": J = " << FormatReported(best.total) << " (baseline "
      << FormatReported(baseline.total) << "), comfort " << FormatReported(best.comfort)
      << ", error " << FormatReported(best.error)
      << (best.feasible ? ", feasible" : ", INFEASIBLE: " + best.message) << ".";
  if (!baseline.feasible) {
    // Otherwise a baseline J of 1520 next to a tuned J of 1.2 reads as a 1000-fold improvement.
    out << " The paper's gains are infeasible on this bank, so their J includes the infeasibility "
           "penalty; comfort, error and every ratio are relative to the paper's gains on this "
           "bank (C = E = 1 there).";
  }
  return out.str();
}

std::string TuningSummary::FullReport() const {
  std::ostringstream out;
  out << BriefReport() << "\n\nStages:\n";
  for (const StageSummary& s : stages) {
    out << "  " << s.label << " (" << s.algorithm << "): " << s.result << ", " << s.evaluations
        << " evaluations, best " << FormatReported(s.best_objective) << ", "
        << FormatShortest(std::round(s.time_s * 10) / 10) << " s";
    if (!s.message.empty()) out << " — " << s.message;
    out << "\n";
  }
  out << "\nCost terms (raw; normalised by the baseline):\n";
  out << "  term            baseline        best            best/baseline\n";
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    char line[160];
    std::snprintf(line, sizeof line, "  %-15s %-15.6g %-15.6g %.4f\n", TermName(i), baseline.raw[k],
                  best.raw[k], best.normalised[k]);
    out << line;
  }
  char line[200];
  std::snprintf(
      line, sizeof line,
      "  comfort C       %-15.6g %-15.6g\n  error E         %-15.6g %-15.6g\n  total J    "
      "     %-15.6g %-15.6g\n",
      baseline.comfort, best.comfort, baseline.error, best.error, baseline.total, best.total);
  out << line;
  return out.str();
}

}  // namespace phri::tuning
