// The evidence report docs/tuning.md (`phri tune-report`): for each user profile, the cost terms
// at the paper's gains and at the tuned gains, on the tuning bank and on the held-out bank, and
// whether the targets a profile is tuned for are met:
//   elderly: comfort C ≤ 0.8 (−20 %), no collision, error E ≤ 1.1 (+10 %);
//   healthy: error E < 1, comfort C ≤ 1.1;
//   every profile with a target: the held-out improvement ≥ half the in-bank one.
#pragma once

#include <optional>
#include <string>
#include <vector>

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
  double run_time_s = 0.0;
};

struct TargetCheck {
  std::string text;  // the target in words
  bool met = false;
  std::string detail;  // the numbers, and why when not met
};

/// The targets set for this profile (empty for profiles without one).
std::vector<TargetCheck> CheckTargets(const ProfileReport& report);

/// The markdown of docs/tuning.md. `command` is the command line that made it.
std::string TuningReportMarkdown(const std::vector<ProfileReport>& reports,
                                 const std::string& command);

}  // namespace phri::tuning
