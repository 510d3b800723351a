// Export of a tuning result: the chosen gains as a ROS 2 parameter file for phri_controller (the
// core configuration schema, config_io.h) and a JSON manifest that says where they came from.
//
// Manifest (schema "phri.tuning.manifest/1"; docs/tuning-method.md lists every field):
//   schema, phri_version, git_commit, created_utc, profile, spec (the whole spec: variables with
//   bounds, weights, constraints, banks, optimiser stages and budget, seed), controller_file and
//   its sha256, chosen_id, termination, evaluations, time_s, bank (run labels), variables (key,
//   value, baseline value, bounds, fixed), cost (each term raw at the baseline and at the chosen
//   point and their ratio; comfort, error, total; feasibility and constraint statistics),
//   held_out (the same comparison on the held-out bank, when there is one), validation (the
//   candidates and their costs on the validation bank, the pick), sensitivity, identification
//   (robot file, its sha256, the sidecar report and the fit % it gives, when there is one).
// Both files are validated before anything is written (the configuration by FindConfigProblems,
// the manifest for required fields and finite numbers), and written atomically.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/tuning/cost.h"
#include "phri/tuning/robustness.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/tuning_problem.h"
#include "phri/tuning/tuning_spec.h"

namespace phri::tuning {

inline constexpr const char* kManifestSchema = "phri.tuning.manifest/1";

/// What the robot file and its identification report say.
struct IdentificationInfo {
  std::string robot_file;
  std::string robot_sha256;
  std::string report_file;  // "" when none was given or found next to the robot file
  std::optional<double> fit_percent_u, fit_percent_omega;
  std::optional<double> validation_fit_percent_u, validation_fit_percent_omega;
  std::optional<Matrix6> covariance;  // of φ, from phi_std and correlation (or covariance)
  std::vector<std::string> notes;
};

/// Hashes `robot_file` and reads the identification report: `report_file` if given, else the
/// first of <dir>/<stem>.report.json and <dir>/<stem>_report.json that exists. Throws
/// std::runtime_error naming the file if the robot file cannot be read or a report exists but is
/// malformed.
IdentificationInfo ReadIdentification(const std::string& robot_file,
                                      const std::string& report_file = "");

struct ExportInput {
  std::string profile;
  const TuningSpec* spec = nullptr;
  const TuningProblem* problem = nullptr;
  const TuningSummary* summary = nullptr;
  int chosen_id = -1;  // into summary->history; -1: summary->best_id
  IdentificationInfo identification;
  std::optional<BankComparison> held_out;
  std::vector<std::string> held_out_labels;
  /// The certification of the chosen point (CertificationSummaryJson); "" = none. The manifest
  /// then records it as `certification` and its verdict as `certified`.
  std::string certification_json;
  /// The validation pick and the sensitivity table (ValidationJson, SensitivityJson); "" = none
  /// (the manifest's `validation` and `sensitivity` are then null).
  std::string validation_json;
  std::string sensitivity_json;
  std::string created_utc;             // "" = now
  std::string node = kConfigNodeName;  // the ROS 2 node key the controller file is written for
};

/// The chosen record's configuration and cost. Throws std::invalid_argument for an unknown id.
const EvaluationRecord& ChosenRecord(const ExportInput& input);

/// The manifest text (without the controller file hash when `controller_sha256` is empty).
std::string BuildManifestJson(const ExportInput& input, const std::string& controller_file,
                              const std::string& controller_sha256);

/// Problems of a manifest (missing fields, non-finite numbers, wrong schema); empty when valid.
std::vector<std::string> ValidateManifestJson(const std::string& text);

/// Validates the chosen configuration and the manifest, then writes `controller_file` (ROS 2
/// YAML, or JSON by extension) and `manifest_file`. Throws ConfigError / std::runtime_error with
/// every problem, writing nothing, when either is invalid; refuses an infeasible or failed point.
void ExportTuningResult(const ExportInput& input, const std::string& controller_file,
                        const std::string& manifest_file);

/// Current UTC time as ISO 8601, "2024-05-01T12:34:56Z".
std::string UtcNow();

}  // namespace phri::tuning
