// Identification of the person from an interaction log (docs/identification.md, "The person"):
//
//  1. the apparent admittance: an effective M_h, D_h of eq. 1, M_h u̇ + D_h u = f_H cos θ̃ / scale,
//     fitted from a force signal to a velocity signal by the exact zero-order-hold form of eq. 1
//     (AdmittanceZohFreeRun and AdmittanceFromZoh, model/admittance.h), u_k = a u_{k−1} + b
//     w_{k−d}, a = e^(−D_h T/M_h), b = (1 − a) / (scale D_h), w = f cos θ: a linear least-squares
//     (ARX) start on (a, b), then an output-error fit of the free-run response with Ceres. Against
//     the admittance's own output u_VIFH (a phri simulate log) this returns the controller's M_h,
//     D_h; against the measured u_R it is what the person felt, including the kinematic controller
//     and the robot's dynamics;
//  2. the simulated person (phri/sim/person.h): an output-error fit of the person's force. Along
//     the logged pose and u_R the force is simulated through SimulatedPerson (wanted speed, clamp
//     by strength, first-order lag; the same functions phri simulate integrates) and Ceres fits
//     speed_gain, feedforward, reaction_time, preferred_speed, acceleration_time, the start time
//     and the push and pull strengths (central numeric derivatives; few parameters). Strength is
//     identifiable only where the clamp was active; feedforward and preferred_speed separate only
//     through the stop (without one the log determines (feedforward + speed_gain)·preferred_speed
//     and feedforward is held); identifiability and σ come from the same uncertainty core as the
//     robot's (identification/internal/uncertainty.h: SVD of the column-normalised Jacobian).
//
// Nothing here exposes Ceres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "phri/identification/interruption.h"
#include "phri/io/typed_logs.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"

namespace phri::identification {

// ---------------------------------------------------------------------------------------------
// Apparent admittance

struct ApparentAdmittanceOptions {
  double force_scale = 100.0;  // [N] the admittance's force scale (ControllerConfig::Human)
  int max_delay_samples = 3;   // delays d = 0..max tried; the best output-error fit is kept
  int max_num_iterations = 50;
  bool solver_progress = false;  // Ceres' per-iteration log on stdout
  bool IsValid(std::string* error = nullptr) const;
};

struct ApparentAdmittance {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool ok = false;
  std::string message;    // why not ok
  std::string output;     // which velocity: "u_vifh" or "u"
  double mass = kNaN;     // M_h (as in eq. 1, with the force scale)
  double damping = kNaN;  // D_h
  double mass_std = kNaN, damping_std = kNaN;
  double time_constant_s = kNaN;  // M_h / D_h
  int delay_samples = 0;          // d
  double sample_time_s = kNaN;
  double force_scale = kNaN;  // [N] as given; SI mass M_h·scale kg, damping D_h·scale N·s/m
  double fit_percent = kNaN;  // free-run response vs the velocity, 100 (1 − ‖e‖ / ‖y − ȳ‖)
  double rms_error = kNaN;  // [m/s]
  int num_samples = 0;
};

/// Fits eq. 1 from force·cos(angle) to `velocity` (same length as t; t uniform to 1 %).
ApparentAdmittance FitApparentAdmittance(const std::vector<double>& t,
                                         const std::vector<double>& force,
                                         const std::vector<double>& angle,
                                         const std::vector<double>& velocity,
                                         const ApparentAdmittanceOptions& options = {});

// ---------------------------------------------------------------------------------------------
// The simulated person

/// The fitted parameters, in this order everywhere (report arrays, --fix names).
enum PersonParameter : int {
  kSpeedGain = 0,     // speed_gain [N·s/m]
  kFeedforward,       // feedforward [N·s/m]
  kReactionTime,      // reaction_time [s]
  kPreferredSpeed,    // preferred_speed [m/s]
  kAccelerationTime,  // acceleration_time [s]
  kStartTime,         // person_start_time [s] (a scenario field)
  kPushStrength,      // push_strength [N]
  kPullStrength,      // pull_strength [N]
  kNumPersonParameters,
};
/// "speed_gain", …, "pull_strength".
const char* PersonParameterName(int index);

/// Where the person fit searches a parameter, [lower, upper] in SI units.
struct PersonSearchRange {
  double lower = 0.0;
  double upper = 0.0;
};

/// The person fit's search box, declared once (person_identification.cc says why each limit is
/// what it is): the box, the start values, the reported lower bounds of the strengths and the
/// start time found in the log all keep to it. Each profile field's range lies inside the range
/// a profile accepts (DeclaredOperatorBounds; a test checks every one), narrower where the
/// fit needs it. kStartTime's is relative to `log` (t must not be empty).
std::array<PersonSearchRange, kNumPersonParameters> PersonSearchRanges(const InteractionLog& log);

/// A scenario for the person's route when none is given: start at the first logged pose, a
/// waypoint about every `spacing` m along the logged path, the last at the final position.
Scenario RouteFromLog(const InteractionLog& log, double spacing = 1.0);

struct PersonIdentificationOptions {
  /// Start values, and the values of everything not fitted (waypoint_radius, patience, ...).
  OperatorProfile initial = HealthyOperator();
  /// The route and person_start_time (the start value of kStartTime). Unset: RouteFromLog, and the
  /// start time from the first clear force.
  std::optional<Scenario> scenario;
  /// Parameters held at their start value. kStartTime is fixed by default when a scenario is
  /// given (set it here explicitly to override: see start_time_free).
  std::array<bool, kNumPersonParameters> fixed{};
  std::optional<bool> start_time_free;  // unset: free iff no scenario
  int substeps = 4;  // RK4 steps per sample interval (pose and u_R interpolated linearly)
  int max_num_iterations = 100;
  /// Singular values below rank_tolerance × the largest are null directions.
  double rank_tolerance = 1e-6;
  /// A strength counts as identified only if the clamp was active on at least this many samples.
  int min_saturated_samples = 5;
  /// Feedforward and preferred_speed are fitted separately only if the person's stop (wanted
  /// speed below 0.9 of preferred by the remaining distance) covers at least this many samples;
  /// otherwise feedforward is held at its start value (they are confounded without the stop).
  int min_stop_samples = 10;
  ApparentAdmittanceOptions admittance;
  /// Ceres' per-iteration log on stdout, for every fit (the apparent admittances' too);
  /// `phri identify-person` sets it when PHRI_CERES_PROGRESS is set.
  bool solver_progress = false;
  /// Stops the fits from outside (IdentifyPerson then throws FitInterrupted).
  FitInterruption interruption;

  bool IsValid(std::string* error = nullptr) const;
  /// Parses "feedforward,acceleration_time" into `fixed`. False with a message on an unknown name.
  static bool ParseFixed(const std::string& spec, std::array<bool, kNumPersonParameters>* fixed,
                         std::string* error);
};

struct PersonIdentificationSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool success = false;
  std::string termination;  // Ceres' termination type, or why it did not run
  std::string message;
  int iterations = 0;

  OperatorProfile profile;  // initial with the fitted values
  double person_start_time = kNaN;
  std::array<double, kNumPersonParameters> value{};
  std::array<double, kNumPersonParameters> initial_value{};
  std::array<double, kNumPersonParameters> stddev{};  // NaN: fixed or not identifiable
  /// 95 % intervals value ± 1.96 σ (the normal quantile; NaN where σ is).
  std::array<double, kNumPersonParameters> ci95_lower{}, ci95_upper{};
  std::array<bool, kNumPersonParameters> estimated{};     // free in the fit
  std::array<bool, kNumPersonParameters> identifiable{};  // estimated and determined by the data
  std::vector<std::string> not_identifiable;
  std::vector<std::string> notes;  // identifiability in words (strength never reached, ...)
  Eigen::MatrixXd covariance;      // over kNumPersonParameters (NaN rows: not determined)
  Eigen::MatrixXd correlation;
  /// (feedforward + speed_gain)·preferred_speed [N]: the push the person wants at full wanted
  /// speed with the robot at rest; determined by any log, unlike its factors (see the header).
  double wanted_push = kNaN, wanted_push_std = kNaN;
  bool feedforward_held = false;  // the log has no stop: feedforward held at its start value
  int stop_samples = 0;           // samples where the stop profile is below 0.9
  double condition_number = kNaN;

  double max_push_observed = kNaN, max_pull_observed = kNaN;   // [N] largest push, pull (≥ 0)
  int push_saturated_samples = 0, pull_saturated_samples = 0;  // fitted model's clamp active
  double force_fit_percent = kNaN;
  double force_rms_residual = kNaN;  // [N]
  int num_samples = 0;
  std::vector<double> simulated_force;  // the fitted model's f_H along the log

  std::optional<ApparentAdmittance> admittance_output;  // f_h cos θ̃ → u_VIFH (simulate logs)
  ApparentAdmittance admittance_velocity;               // f_H cos β → u_R, what the person felt

  std::string FullReport() const;   // readable table
  std::string BriefReport() const;  // one line
  std::string ToJson() const;       // documented in docs/identification.md
};

/// The person's force along the log for `profile` and `scenario` (route, person_start_time),
/// starting from `initial_force`; `push_clamped`/`pull_clamped` (optional) count the samples
/// whose target was clamped. Uses SimulatedPerson, replaying its discrete decisions.
std::vector<double> SimulatePersonForce(const InteractionLog& log, const OperatorProfile& profile,
                                        const Scenario& scenario, double initial_force,
                                        int substeps = 4, int* push_clamped = nullptr,
                                        int* pull_clamped = nullptr);

PersonIdentificationSummary IdentifyPerson(const InteractionLog& log,
                                           const PersonIdentificationOptions& options = {});

}  // namespace phri::identification
