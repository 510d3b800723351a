// The evidence report docs/tuning.md (`phri tune-report`): for each user profile, the cost terms
// at the paper's gains and at the tuned gains on the tuning, held-out and test (certification)
// banks, and whether the profile's targets hold on the test bank, against the paper's gains on
// the same runs, with 95 % paired bootstrap intervals:
//   every profile: no collision in any run, goals reached at least as often as the paper's;
//   healthy: E ≤ 0.90 with the interval's upper end below 1, C ≤ 1.05;
//   elderly: C ≤ 0.80 with the upper end below 0.90, E ≤ 1.10;
//   visually_impaired: clearance never below twice the default margin, C ≤ 1.0, E ≤ 1.05;
//   load_carrying: E ≤ 0.85 on the runs at payload ×1.5 and on those at ×2.5, C ≤ 1.0.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "phri/tuning/certification.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/tuning_problem.h"
#include "phri/tuning/tuning_spec.h"
#include "phri/tuning/validation.h"

namespace phri::tuning {

struct ProfileReport {
  std::string profile;
  std::string description;
  TuningSpec spec;
  TuningSummary summary;
  std::vector<std::string> bank_labels;
  std::optional<BankComparison> held_out;
  std::vector<std::string> held_out_labels;
  /// Variables at the paper's and the tuned values: (key, unit, paper, tuned, fixed).
  struct Variable {
    std::string key;
    std::string unit;
    double paper = 0.0;
    double tuned = 0.0;
    bool fixed = false;
  };
  std::vector<Variable> variables;
  /// The validation pick (summary.best is then the picked point, what `phri tune` exports) and
  /// the sensitivity table at it; unset / empty when the spec's validation bank is off.
  std::optional<ValidationResult> validation;
  int tuning_best_id = -1;  // the best point on the tuning bank alone
  std::vector<SensitivityRow> sensitivity;
  /// The exported point and the paper's gains on the test bank (the export gate's certification
  /// bank, never used for a decision); unset when it was not run.
  std::optional<CertificationOutcome> certification;
  double run_time_s = 0.0;
};

struct TargetCheck {
  std::string text;  // the target in words
  bool met = false;
  std::string detail;  // the numbers, and why when not met
};

/// The targets of `profile` on the test bank (empty when none are set or no test bank ran).
std::vector<TargetCheck> CheckTestBankTargets(const std::string& profile,
                                              const CertificationOutcome& certification,
                                              const CostOptions& cost);

/// The targets set for this profile (CheckTestBankTargets on its test bank; empty without one).
std::vector<TargetCheck> CheckTargets(const ProfileReport& report);

/// The markdown of docs/tuning.md. `command` is the command line that made it.
std::string TuningReportMarkdown(const std::vector<ProfileReport>& reports,
                                 const std::string& command);

}  // namespace phri::tuning
