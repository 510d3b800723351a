// The validation bank and what it decides: which of the search's best candidates is exported, and
// how sensitive that point's comfort and error are to each free variable (docs/tuning-method.md,
// "Banks and their roles").
//
// Three disjoint banks, three roles: the tuning (train) bank is what NLopt minimises over; the
// validation bank picks among the candidates the search found (the tuning bank's own ranking
// flatters the point the search fitted to it); the certification (test) bank only reports and
// gates the export, and never decides anything. The validation bank is built like the
// certification bank (certification.h: generated scenes of every scenario family, sampled people,
// φ draws and latency), from the spec's `validation.seed` tagged with a word of its own, so its
// scenes, people, plants and noise come from other streams than any certification bank's; a
// generated scene equal to a tuning or held-out scenario file is skipped the same way.
//
// The pick: the candidates are up to kValidationCandidates distinct feasible evaluations — the
// kValidationBestByCost best by the tuning bank's J, then the Pareto front points by J, then the
// next best by J — each re-scored on the validation bank by the same cost (the same weights,
// aggregation and constraints, normalised by the paper's gains on the validation bank); the
// lowest validation J is exported, a tie going to the better tuning J. Every evaluation is a
// BankEvaluator pass, so the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "phri/tuning/certification.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/tuning_problem.h"
#include "phri/tuning/tuning_spec.h"

namespace phri::tuning {

inline constexpr int kValidationCandidates = 8;
inline constexpr int kValidationBestByCost = 4;
/// Sensitivity step: each free variable × 1.1 and ÷ 1.1 (±10 % in log space).
inline constexpr double kSensitivityStep = 0.1;

/// The options MakeCertificationBank is given for the validation bank of `spec` (its runs and its
/// tagged seed).
CertificationOptions ValidationBankOptions(const TuningSpec& spec, int threads);

/// The validation bank of `spec` (MakeCertificationBank with ValidationBankOptions). Throws as
/// MakeCertificationBank, and std::invalid_argument when spec.validation.runs is 0.
CertificationBank MakeValidationBank(const TuningSpec& spec, const RobotParams& nominal,
                                     const std::optional<Matrix6>& covariance,
                                     const Footprint& footprint, int threads);

/// Ids of the candidates (see the header comment), in order of increasing tuning J (ties: id).
std::vector<int> ValidationCandidates(const std::vector<EvaluationRecord>& history,
                                      int max_candidates = kValidationCandidates);

struct ValidatedCandidate {
  int id = 0;
  bool on_front = false;
  CostBreakdown tuning;      // on the tuning bank (from the history)
  CostBreakdown validation;  // on the validation bank
};

struct ValidationResult {
  int runs = 0;
  std::uint64_t seed = 0;  // spec.validation.seed (the bank's draws come from its tagged form)
  CostBreakdown baseline;  // the paper's gains on the validation bank
  std::vector<ValidatedCandidate> candidates;  // in ValidationCandidates order
  int pick = -1;  // the exported id (lowest validation J); -1: no feasible candidate
};

/// Scores ValidationCandidates(history, max_candidates) on `validation` (a TuningProblem over
/// the validation bank with the tuning problem's space, base, baseline and cost).
ValidationResult ValidateCandidates(const TuningProblem& validation,
                                    const std::vector<EvaluationRecord>& history,
                                    int max_candidates = kValidationCandidates);

/// One free variable of the sensitivity table: C and E with the variable at value ÷ (1 + step)
/// and × (1 + step) (clipped to its bounds), the others unchanged, and the normalised
/// sensitivities d ln C / d ln x, d ln E / d ln x by central difference. NaN where a side could
/// not be evaluated or the bounds leave no interval.
struct SensitivityRow {
  std::string key;
  std::string unit;
  double value = 0.0;
  double minus_value = 0.0, plus_value = 0.0;
  bool clipped = false;  // a side was clipped to a bound
  double comfort_minus = 0.0, comfort_plus = 0.0;
  double error_minus = 0.0, error_plus = 0.0;
  double comfort_slope = 0.0, error_slope = 0.0;
};

/// The table at x (log space, as EvaluationRecord::x), on `problem` (the validation bank's).
std::vector<SensitivityRow> Sensitivity(const TuningProblem& problem, std::span<const double> x,
                                        double step = kSensitivityStep);

/// JSON texts for the manifest: `validation` (bank, paper, candidates, pick) and `sensitivity`.
std::string ValidationJson(const ValidationResult& result);
std::string SensitivityJson(const std::vector<SensitivityRow>& rows);
/// A markdown table of the sensitivity rows.
std::string SensitivityMarkdown(const std::vector<SensitivityRow>& rows);
/// Plain-text lines for the terminal: the validation candidates and the pick, the sensitivity.
std::string ValidationText(const ValidationResult& result, int best_id);
std::string SensitivityText(const std::vector<SensitivityRow>& rows);

/// The collision-monitor footprint of `config`, which generated scenes must be passable for.
Footprint MonitorFootprint(const ControllerConfig& config);

}  // namespace phri::tuning
