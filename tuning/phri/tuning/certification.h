// Certification: a controller file against the paper's gains on a bank of runs nobody tuned for
// (`phri certify`, docs/tuning-method.md, "Certification").
//
// The certification bank is built from its own seeds, disjoint from the tuning and held-out
// banks of the profile (sim_evaluator.h): run i is
//  - scene ⌊i/6⌋ of family i mod 6 (scenario_family.h: corridor, door, turn, room, open_floor,
//    clutter_ramp), generated with the bank's scene seed; a scene whose text equals one of the
//    tuning or held-out banks' scenario files is skipped for the family's next scene;
//  - a person sampled around the profile's operator (SampleOperator, the profile's spread) with
//    the bank's person seed and sample number i + 1 (never the profile as written), the seed
//    distinct from the tuning and held-out banks' seeds;
//  - a plant: the controller file's φ̂, or a draw φ̂ + L z from the identification covariance
//    when the file has one (robustness.h, draw i + 1 of the bank's plant seed), carrying a
//    payload factor (1 or one of the profile's robustness.payload_factors) by rotation;
//  - a controller latency of 0 or 1 sample (SimulationOptions::command_delay_samples),
//    alternating scene by scene within each family;
//  - the family scene's laser noise and the person's force and bar-angle noise, with the bank's
//    noise seed and i.
// Everything is drawn before any run, single-threaded, so the bank depends only on its seed and
// size; the runs are evaluated by a BankEvaluator, whose results do not depend on the thread
// count.
//
// Statistics: each cost term aggregated as the profile aggregates it (cost.h), for the controller
// and for the paper's gains on the same runs; the ratio controller / paper, and C, E and J of the
// controller normalised by the paper on this bank (the paper's C = E = J = 1). The 95 % interval is
// a paired percentile bootstrap: `resamples` resamples of the run indices with replacement (the
// same indices for both controllers), the statistic recomputed on each, the 2.5 % and 97.5 %
// quantiles (linear interpolation). The bootstrap seed is fixed, not the bank seed, so the
// interval of a bank is reproducible.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/tuning/bank_evaluator.h"
#include "phri/tuning/cost.h"
#include "phri/tuning/robustness.h"
#include "phri/tuning/sim_evaluator.h"
#include "phri/tuning/tuning_problem.h"
#include "phri/tuning/tuning_spec.h"
#include "phri/world/world_map.h"

namespace phri::tuning {

inline constexpr const char* kCertificationSchema = "phri.certification/1";

struct BootstrapOptions {
  int resamples = 2000;
  std::uint64_t seed = 20240501;  // fixed, so the interval of a bank is reproducible
  double confidence = 0.95;

  bool IsValid(std::string* error = nullptr) const;
};

struct CertificationOptions {
  int runs = 200;          // ≥ 1; the default is 200
  std::uint64_t seed = 1;  // of the scenes, people, plants and noise (each through its own hash)
  int threads = 0;  // drawing the scenes (≤ 0: one per core); the bank does not depend on it
  BootstrapOptions bootstrap;

  bool IsValid(std::string* error = nullptr) const;
};

/// What run i of the certification bank is made of.
struct CertificationRun {
  std::string family;
  int scene_index = 0;     // the family's scene number (GenerateFamilyScenario's index)
  std::string scene;       // "<family>_<index>"
  int operator_index = 0;  // into the profile's bank operators
  int person_sample = 0;   // SampleOperator's sample number (≥ 1)
  double payload_factor = 1.0;
  int phi_draw = 0;  // the covariance draw (1, 2, …); 0 = the file's φ̂
  int latency_samples = 0;
};

struct CertificationBank {
  std::shared_ptr<const SimulationBank> simulation;  // one scenario per run, its plant set in it
  std::vector<CertificationRun> runs;
  std::uint64_t seed = 0;  // the options' seed, and what it gives:
  std::uint64_t scene_seed = 0, person_seed = 0, plant_seed = 0, noise_seed = 0;
  double operator_spread = 0.0;
  bool phi_from_covariance = false;
  std::vector<double> payload_factors;      // including 1
  std::vector<std::string> skipped_scenes;  // generated scenes equal to a tuning bank's scenario
  std::vector<std::string> notes;
};

/// The tuning and held-out banks' scenario files (resolved like MakeSimulationBank), their texts.
std::vector<std::string> BankScenarioTexts(const TuningSpec& spec);

/// The certification bank for `spec`'s profile. `nominal`: the controller file's φ̂;
/// `covariance`: its identification covariance (none: every run on φ̂); `footprint`: the robot's
/// (the controller's collision-monitor footprint), which every generated scene is passable for.
/// Throws std::invalid_argument (bad options, no operator) or std::runtime_error (a file, a
/// family that cannot make a passable scene for the footprint).
CertificationBank MakeCertificationBank(const TuningSpec& spec, const RobotParams& nominal,
                                        const std::optional<Matrix6>& covariance,
                                        const Footprint& footprint,
                                        const CertificationOptions& options);

/// A ratio with its bootstrap interval; NaN when undefined (the paper's value is 0).
struct RatioInterval {
  double ratio = 1.0;
  double low = 1.0;
  double high = 1.0;
};

/// "0.8713 [0.8201, 0.9302]" with `digits` significant digits; "–" for an undefined ratio, the
/// ratio alone when its interval is undefined. For people: reports keep every digit.
std::string FormatInterval(const RatioInterval& r, int digits = 4);

struct PairedRatios {
  std::array<RatioInterval, kNumTerms> terms{};
  RatioInterval comfort, error, total;  // C, E, J of the candidate normalised by the paper
  int pairs = 0;
  int resamples = 0;
};

/// Ratios candidate / paper of each term aggregated over the pairs (`aggregation`), C, E and J
/// (`weights`), and their paired percentile bootstrap intervals. `paper[r]` and `candidate[r]`
/// are the terms of the same run. Deterministic: same inputs and options, same bits. Throws
/// std::invalid_argument when the spans differ in length, are empty, or the options are invalid.
PairedRatios PairedBootstrap(std::span<const TermArray> paper, std::span<const TermArray> candidate,
                             const CostWeights& weights, const AggregationOptions& aggregation,
                             const BootstrapOptions& options);

/// One controller on the certification bank.
struct CertifiedController {
  std::vector<RunMetrics> runs;  // in run order
  CostBreakdown cost;            // over the pairs where both controllers ran, paper-normalised
  std::vector<ConstraintCheck> constraints;
  int failed_runs = 0;
  int collision_runs = 0;
  int goals_reached = 0;
  double min_clearance_m = 0.0;
  double monitor_limited_s = 0.0;         // summed over the runs
  double monitor_limited_fraction = 0.0;  // the worst run's share
};

struct CertificationResult {
  CertifiedController paper;
  CertifiedController candidate;
  PairedRatios ratios;
  std::vector<int> unpaired_runs;     // a controller's run failed: left out of the statistics
  std::vector<std::string> failures;  // why the candidate is not certified; empty = certified
  bool certified() const { return failures.empty(); }
};

/// Runs the bank with the paper's gains and with `candidate` (each once, on `evaluator`, which
/// holds the bank's runs) and checks the profile's constraints (`cost.constraints`) on the
/// candidate: every constraint that holds, every one that does not (named in `failures`), and
/// any failed run of the candidate.
CertificationResult Certify(BankEvaluator& evaluator, const ControllerConfig& paper,
                            const ControllerConfig& candidate, const CostOptions& cost,
                            const BootstrapOptions& bootstrap);

/// A certification with what it was run on.
struct CertificationOutcome {
  CertificationOptions options;
  CertificationBank bank;
  CertificationResult result;
};

/// The paired ratios over the runs of `outcome`'s bank that `keep` selects (and both controllers
/// completed), e.g. the runs with one payload; unset when no such run exists.
std::optional<PairedRatios> PairedRatiosOf(
    const CertificationOutcome& outcome, const CostOptions& cost,
    const std::function<bool(const CertificationRun&)>& keep);

/// What the report says besides the result.
struct CertificationReportInput {
  std::string profile;
  std::vector<std::string> spec_sources;
  std::string config_file;  // "" for a preset
  std::string config_sha256;
  std::string identification_report;  // "" when none
  const CertificationBank* bank = nullptr;
  const CertificationResult* result = nullptr;
  const CostOptions* cost = nullptr;
  BootstrapOptions bootstrap;
  std::vector<std::string> notes;
};

/// The report (schema phri.certification/1): no clock, no thread count, so the same inputs give
/// the same bytes.
std::string CertificationReportJson(const CertificationReportInput& input);
/// The report without the list of runs (the bank's seeds and sizes, statistics, verdict): what a
/// tuning manifest records.
std::string CertificationSummaryJson(const CertificationReportInput& input);
/// The same for people (a few tables).
std::string CertificationReportMarkdown(const CertificationReportInput& input);

}  // namespace phri::tuning
