#include "phri/tuning/validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "phri/tuning/pareto.h"
#include "phri/tuning/sim_evaluator.h"
#include "phri/util/number_format.h"

namespace phri::tuning {
namespace {

using nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Tags the validation seed (ASCII "valid"), so validation seed S and certification seed S draw
// different scenes, people, plants and noise.
constexpr std::uint64_t kValidationTag = 0x76616c6964ull;

ordered_json Finite(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json BreakdownJson(const CostBreakdown& b) {
  return {{"ok", b.ok},
          {"feasible", b.feasible},
          {"message", b.message},
          {"comfort", Finite(b.comfort)},
          {"error", Finite(b.error)},
          {"total", Finite(b.total)}};
}

// "0.29 s"; dimensionless values (unit "1") without a unit.
std::string WithUnit(double v, const std::string& unit) {
  return FormatReported(v, "–") + (unit.empty() || unit == "1" ? "" : " " + unit);
}

// d ln f / d ln x by central difference; NaN when a side failed or is not positive.
double LogSlope(double f_minus, double f_plus, double ln_x_minus, double ln_x_plus) {
  if (!(ln_x_plus > ln_x_minus) || !(f_minus > 0.0) || !(f_plus > 0.0) || !std::isfinite(f_minus) ||
      !std::isfinite(f_plus)) {
    return kNaN;
  }
  return (std::log(f_plus) - std::log(f_minus)) / (ln_x_plus - ln_x_minus);
}

}  // namespace

CertificationOptions ValidationBankOptions(const TuningSpec& spec, int threads) {
  CertificationOptions options;
  options.runs = spec.validation.runs;
  options.seed = CombineSeed(spec.validation.seed, {kValidationTag});
  options.threads = threads;
  return options;
}

CertificationBank MakeValidationBank(const TuningSpec& spec, const RobotParams& nominal,
                                     const std::optional<Matrix6>& covariance,
                                     const Footprint& footprint, int threads) {
  if (spec.validation.runs <= 0) throw std::invalid_argument("validation: the bank is off");
  return MakeCertificationBank(spec, nominal, covariance, footprint,
                               ValidationBankOptions(spec, threads));
}

Footprint MonitorFootprint(const ControllerConfig& config) {
  Footprint footprint;
  footprint.length = config.monitor.footprint_length;
  footprint.width = config.monitor.footprint_width;
  footprint.offset = config.monitor.footprint_offset;
  return footprint;
}

std::vector<int> ValidationCandidates(const std::vector<EvaluationRecord>& history,
                                      int max_candidates) {
  std::vector<const EvaluationRecord*> by_cost;
  for (const EvaluationRecord& r : history) {
    if (r.cost.ok && r.cost.feasible) by_cost.push_back(&r);
  }
  std::sort(by_cost.begin(), by_cost.end(), [](const auto* a, const auto* b) {
    if (a->cost.total != b->cost.total) return a->cost.total < b->cost.total;
    return a->id < b->id;
  });
  const std::vector<int> front_ids = ParetoFront(history);
  const std::set<int> front(front_ids.begin(), front_ids.end());

  std::vector<const EvaluationRecord*> chosen;
  // A stage starts from the best point so far, so the same x is often evaluated twice: keep one.
  auto add = [&](const EvaluationRecord* r) {
    if (static_cast<int>(chosen.size()) >= max_candidates) return;
    for (const EvaluationRecord* c : chosen) {
      if (c->x == r->x) return;
    }
    chosen.push_back(r);
  };
  // A stage with several starts: each start's best first (by_cost order: the first record of
  // each (stage, start) is its best), so the validation bank chooses among the starts.
  std::set<int> multi_start_stages;
  for (const EvaluationRecord& r : history) {
    if (r.start > 0) multi_start_stages.insert(r.stage);
  }
  std::set<std::pair<int, int>> seen_starts;
  for (const EvaluationRecord* r : by_cost) {
    if (multi_start_stages.count(r->stage) && seen_starts.insert({r->stage, r->start}).second) {
      add(r);
    }
  }
  for (const EvaluationRecord* r : by_cost) {
    if (static_cast<int>(chosen.size()) >= std::min(kValidationBestByCost, max_candidates)) break;
    add(r);
  }
  for (const EvaluationRecord* r : by_cost) {
    if (front.count(r->id)) add(r);
  }
  for (const EvaluationRecord* r : by_cost) add(r);

  std::sort(chosen.begin(), chosen.end(), [](const auto* a, const auto* b) {
    if (a->cost.total != b->cost.total) return a->cost.total < b->cost.total;
    return a->id < b->id;
  });
  std::vector<int> ids;
  for (const EvaluationRecord* r : chosen) ids.push_back(r->id);
  return ids;
}

ValidationResult ValidateCandidates(const TuningProblem& validation,
                                    const std::vector<EvaluationRecord>& history,
                                    int max_candidates) {
  ValidationResult out;
  out.runs = static_cast<int>(validation.bank().runs().size());
  out.baseline = validation.baseline();
  const std::vector<int> front_ids = ParetoFront(history);
  double best = std::numeric_limits<double>::infinity();
  // The candidates' runs as one batch: as many ranks busy as candidates × runs.
  const std::vector<int> ids = ValidationCandidates(history, max_candidates);
  std::vector<const EvaluationRecord*> records;
  std::vector<std::vector<double>> xs;
  for (const int id : ids) {
    records.push_back(&*std::find_if(history.begin(), history.end(),
                                     [id](const EvaluationRecord& r) { return r.id == id; }));
    xs.push_back(records.back()->x);
  }
  std::vector<CostBreakdown> costs = validation.EvaluateMany(xs);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int id = ids[i];
    ValidatedCandidate c;
    c.id = id;
    c.on_front = std::find(front_ids.begin(), front_ids.end(), id) != front_ids.end();
    c.tuning = records[i]->cost;
    c.validation = std::move(costs[i]);
    if (c.validation.total < best) {  // strict: a tie keeps the better tuning J (listed first)
      best = c.validation.total;
      out.pick = id;
    }
    out.candidates.push_back(std::move(c));
  }
  return out;
}

std::vector<SensitivityRow> Sensitivity(const TuningProblem& problem, std::span<const double> x,
                                        double step) {
  const DecisionSpace& space = problem.space();
  const std::vector<std::string> keys = space.FreeKeys();
  const std::vector<double> values = space.Values(x);
  const double h = std::log1p(step);
  std::vector<SensitivityRow> rows;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    SensitivityRow row;
    row.key = keys[i];
    if (const std::optional<FieldInfo> info = FindField(row.key)) row.unit = info->unit;
    row.value = values[i];
    std::vector<double> at(x.begin(), x.end());
    const double lo = std::max(space.lower()[i], x[i] - h);
    const double hi = std::min(space.upper()[i], x[i] + h);
    row.clipped = lo > x[i] - h || hi < x[i] + h;
    at[i] = lo;
    const CostBreakdown minus = problem.Evaluate(at);
    row.minus_value = space.Values(at)[i];
    at[i] = hi;
    const CostBreakdown plus = problem.Evaluate(at);
    row.plus_value = space.Values(at)[i];
    row.comfort_minus = minus.ok ? minus.comfort : kNaN;
    row.error_minus = minus.ok ? minus.error : kNaN;
    row.comfort_plus = plus.ok ? plus.comfort : kNaN;
    row.error_plus = plus.ok ? plus.error : kNaN;
    row.comfort_slope = LogSlope(row.comfort_minus, row.comfort_plus, lo, hi);
    row.error_slope = LogSlope(row.error_minus, row.error_plus, lo, hi);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string ValidationJson(const ValidationResult& result) {
  ordered_json candidates = ordered_json::array();
  for (const ValidatedCandidate& c : result.candidates) {
    candidates.push_back({{"id", c.id},
                          {"on_front", c.on_front},
                          {"tuning", BreakdownJson(c.tuning)},
                          {"validation", BreakdownJson(c.validation)}});
  }
  const ordered_json j{{"runs", result.runs},
                       {"seed", result.seed},
                       {"max_candidates", kValidationCandidates},
                       {"paper", BreakdownJson(result.baseline)},
                       {"candidates", candidates},
                       {"pick", result.pick}};
  return j.dump();
}

std::string SensitivityJson(const std::vector<SensitivityRow>& rows) {
  ordered_json j = ordered_json::array();
  for (const SensitivityRow& r : rows) {
    j.push_back({{"key", r.key},
                 {"unit", r.unit},
                 {"value", Finite(r.value)},
                 {"minus_value", Finite(r.minus_value)},
                 {"plus_value", Finite(r.plus_value)},
                 {"clipped", r.clipped},
                 {"comfort_minus", Finite(r.comfort_minus)},
                 {"comfort_plus", Finite(r.comfort_plus)},
                 {"error_minus", Finite(r.error_minus)},
                 {"error_plus", Finite(r.error_plus)},
                 {"dlnC_dlnx", Finite(r.comfort_slope)},
                 {"dlnE_dlnx", Finite(r.error_slope)}});
  }
  return j.dump();
}

std::string SensitivityMarkdown(const std::vector<SensitivityRow>& rows) {
  std::ostringstream out;
  out << "| variable | value | C− / C+ | E− / E+ | d ln C / d ln x | d ln E / d ln x |\n"
      << "|---|---|---|---|---|---|\n";
  for (const SensitivityRow& r : rows) {
    out << "| `" << r.key << "` | " << WithUnit(r.value, r.unit)
        << (r.clipped ? " (at a bound)" : "") << " | " << FormatReported(r.comfort_minus, "–")
        << " / " << FormatReported(r.comfort_plus, "–") << " | "
        << FormatReported(r.error_minus, "–") << " / " << FormatReported(r.error_plus, "–") << " | "
        << FormatReported(r.comfort_slope, "–") << " | " << FormatReported(r.error_slope, "–")
        << " |\n";
  }
  return out.str();
}

std::string ValidationText(const ValidationResult& result, int best_id) {
  std::ostringstream out;
  out << "validation bank (" << result.runs << " runs, seed " << result.seed
      << "): " << result.candidates.size()
      << " candidates re-scored by J, normalised by the paper's gains "
      << "on this bank (paper: "
      << (result.baseline.feasible ? "feasible" : "infeasible, " + result.baseline.message)
      << ")\n";
  for (const ValidatedCandidate& c : result.candidates) {
    out << "  #" << c.id << (c.on_front ? " (front)" : "") << ": tuning J "
        << FormatReported(c.tuning.total, "–") << ", validation J "
        << FormatReported(c.validation.total, "–") << " (C "
        << FormatReported(c.validation.comfort, "–") << ", E "
        << FormatReported(c.validation.error, "–")
        << (c.validation.feasible ? "" : ", infeasible: " + c.validation.message) << ")"
        << (c.id == result.pick ? "  <- picked" : "")
        << (c.id == best_id ? "  [best on tuning]" : "") << "\n";
  }
  return out.str();
}

std::string SensitivityText(const std::vector<SensitivityRow>& rows) {
  std::ostringstream out;
  out << "sensitivity on the validation bank (each variable ÷1.1 and ×1.1, within its bounds; "
         "slope = d ln C / d ln x, d ln E / d ln x):\n";
  for (const SensitivityRow& r : rows) {
    char line[256];
    std::snprintf(
        line, sizeof line, "  %-18s %-13s C %s / %s  E %s / %s  slope C %s  E %s%s\n",
        r.key.c_str(), WithUnit(r.value, r.unit).c_str(),
        FormatReported(r.comfort_minus, "–").c_str(), FormatReported(r.comfort_plus, "–").c_str(),
        FormatReported(r.error_minus, "–").c_str(), FormatReported(r.error_plus, "–").c_str(),
        FormatReported(r.comfort_slope, "–").c_str(), FormatReported(r.error_slope, "–").c_str(),
        r.clipped ? "  (at a bound)" : "");
    out << line;
  }
  return out.str();
}

}  // namespace phri::tuning
