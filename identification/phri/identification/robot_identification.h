// Output-error identification of the robot model φ1..φ6 (eq. 33–36) from logged commands and
// measured velocities: Ceres minimises the weighted difference between the measured (u, ω) and the
// model's free-run simulation through CVODES, with the Jacobian from the forward sensitivities.
// See docs/identification.md for the method, every option and every report field.
//
// Outline of IdentifyRobot():
//  1. start: options.initial_params, or the equation-error least-squares fit (equation_error.h);
//  2. output weights 1/σ_u, 1/σ_ω: given, or estimated — σ_o starts as the RMS of output o's
//     residuals of the start point's free run, and is re-estimated from the residuals after each
//     fit (reweighting_passes; the fixed point is maximum likelihood for independent Gaussian
//     output noise of unknown variances);
//  3. delay: given, or (estimate_delay) a grid over [delay_min, delay_max] of inner fits followed
//     by a golden-section refinement around the best grid point;
//  4. uncertainty from the whitened Jacobian at the optimum (SVD, rank-deficiency aware);
//  5. fit statistics on the estimation data, the validation data and the baselines.
//
// Nothing here exposes Ceres: the API uses Eigen and the standard library only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "phri/identification/equation_error.h"
#include "phri/identification/interruption.h"
#include "phri/identification/robot_experiment.h"
#include "phri/model/robot_dynamics.h"
#include "phri/model/robot_simulation.h"

namespace phri::identification {

/// How each experiment's initial velocity v(t_0) is obtained.
enum class InitialStateMode {
  kMeasured,   // the first measured sample (not estimated; that sample is not a residual)
  kEstimated,  // two extra parameters per experiment, started at the first measured sample
};

struct RobotIdentificationOptions {
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  /// Start point. Unset: the equation-error least-squares fit (parameters the data do not
  /// determine start at `fallback`).
  std::optional<RobotParams> initial_params;
  RobotParams fallback = RobotParams::Pioneer3AT();

  /// Parameters held at their start value (Ceres SubsetManifold).
  std::array<bool, RobotParams::kSize> fixed{};
  /// Bounds per parameter (infinite = none). The defaults are the model's range of φ
  /// (RobotParams::kLowerBounds/kUpperBounds), the one a controller configuration accepts, so the
  /// identified φ can always be exported; φ1, φ2 > 0 in any case (they divide in eq. 33).
  std::array<double, RobotParams::kSize> lower_bounds = RobotParams::kLowerBounds;
  std::array<double, RobotParams::kSize> upper_bounds = RobotParams::kUpperBounds;

  /// Command delay [s]: used as given, or the start of nothing when estimate_delay.
  double delay = 0.0;
  bool estimate_delay = false;
  double delay_min = 0.0;         // [s] search interval for estimate_delay
  double delay_max = 0.5;         // [s]
  double delay_tolerance = 5e-3;  // [s] width at which the golden-section search stops
  /// What the robot executes before the first logged command reaches it (see robot_simulation.h).
  Vector2 command_before_start = Vector2::Zero();

  InitialStateMode initial_state = InitialStateMode::kMeasured;

  /// Output noise σ_u [m/s], σ_ω [rad/s] for the weights. Unset: estimated (see the outline).
  std::optional<Vector2> output_sigma;
  int reweighting_passes = 1;  // fits after the first, each with σ from the previous residuals

  /// Simulation. The model is non-stiff at every plausible φ (time constants φ1/φ4, φ2/φ6 of
  /// tenths of a second against steps of milliseconds), so Adams with fixed-point iteration is the
  /// cheap default; kBdf (with Newton iteration) is there for stiff trial points. The
  /// sensitivities are integrated as an augmented system (robot_simulation.h). Measured by
  /// BM_RobotOpenLoopSettings and BM_IdentifyWall3 (docs/performance.md).
  /// The tolerances are tighter than the data need (1e-6 would already keep the simulation error
  /// far below any real sensor noise) because the fit needs a smooth cost: at 1e-6 the step-size
  /// control makes the cost jitter by ~2e-6 relative between nearby φ, and Ceres spends ~4× the
  /// iterations chasing that jitter (Wall3: 45 iterations at 1e-6, 12 at 1e-8, the same φ within
  /// its σ), while each simulation costs only ~40 % more.
  /// The integrator (robot_simulation.h). Dormand–Prince by default: the logged command switches
  /// at (nearly) every sample, where CVODES restarts at order 1 and a one-step method only needs
  /// a new first stage (docs/performance.md). `method` applies to kCvodes only.
  RobotSimulationOptions::Integrator integrator =
      RobotSimulationOptions::Integrator::kDormandPrince;
  CvodesMethod method = CvodesMethod::kAdams;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;
  long max_num_steps = 20000;

  /// Ceres.
  int max_num_iterations = 100;
  double function_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  /// Ceres' per-iteration log on stdout (`phri identify` sets it when PHRI_CERES_PROGRESS is set).
  bool solver_progress = false;

  /// Singular values of the column-normalised whitened Jacobian below rank_tolerance × the
  /// largest are null directions; the parameters that make them up are reported not identifiable.
  double rank_tolerance = 1e-6;
  int autocorrelation_lags = 20;

  /// Other parameter sets to simulate on the same data and report (e.g. published values).
  struct Baseline {
    std::string name;
    RobotParams phi;
    double delay = 0.0;
  };
  std::vector<Baseline> baselines;

  /// Stops the fit from outside (IdentifyRobot then throws FitInterrupted).
  FitInterruption interruption;

  bool IsValid(std::string* error = nullptr) const;

  /// Parses "phi3,phi5" (also "3,5") into `fixed`. False with a message on an unknown name.
  static bool ParseFixed(const std::string& spec, std::array<bool, RobotParams::kSize>* fixed,
                         std::string* error);
};

/// A value per output.
struct OutputPair {
  double u = std::numeric_limits<double>::quiet_NaN();
  double omega = std::numeric_limits<double>::quiet_NaN();
};

/// How well a simulation reproduces measured velocities.
struct FitStatistics {
  bool ok = false;
  std::string message;  // why not ok (e.g. the simulation failed)
  int num_samples = 0;  // samples over all experiments
  /// 100 (1 − ‖y − ŷ‖ / ‖y − mean y‖) per output over all samples; NaN when y is constant.
  OutputPair fit_percent;
  OutputPair mse;  // mean squared error [(m/s)², (rad/s)²]
  /// Akaike: N log det(E Eᵀ / N) + 2 n_p + N n_y (log 2π + 1) (as MATLAB's aic); NaN if det = 0.
  double aic = std::numeric_limits<double>::quiet_NaN();
  int num_estimated = 0;  // n_p used in the AIC
  /// Normalised residual autocorrelation r(τ) = Σ e_k e_{k+τ} / Σ e_k², τ = 0..lags, summed
  /// within each experiment; white residuals stay inside ±band = 1.96 / √N for τ ≥ 1.
  std::vector<double> autocorrelation_u, autocorrelation_omega;
  double autocorrelation_band = std::numeric_limits<double>::quiet_NaN();
  std::array<int, 2> lags_outside_band = {0, 0};  // [u, ω], among τ = 1..lags
};

/// Parameter uncertainty at the optimum from the whitened Jacobian J (residuals divided by σ_o):
/// cov = s² (JᵀJ)⁻¹ over the identifiable free parameters, s² = Σ r² / (N_r − p).
struct ParameterUncertainty {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool available = false;
  std::string message;                            // why not available, or caveats
  std::array<double, RobotParams::kSize> stddev;  // NaN for fixed or not-identifiable ones
  std::array<double, RobotParams::kSize> ci95_lower, ci95_upper;
  Eigen::Matrix<double, RobotParams::kSize, RobotParams::kSize> covariance, correlation;
  double residual_variance = kNaN;  // s² of the whitened residuals (≈ 1 when σ_o fits the noise)
  int degrees_of_freedom = 0;       // N_r − p
  double t_quantile = kNaN;         // Student t, 0.975, for the 95 % intervals
  /// Largest / smallest singular value of the column-normalised J over the free parameters
  /// (infinite when rank-deficient); says how close to collinear the sensitivities are.
  double condition_number = kNaN;
  int rank = 0;
  int num_free = 0;  // free parameters including estimated initial states
  std::array<bool, RobotParams::kSize> identifiable{};
  std::vector<std::string> not_identifiable;  // names, e.g. {"phi2", "phi5", "phi6"}
  std::array<bool, RobotParams::kSize> at_bound{};
};

struct ExperimentFit {
  std::string name;
  Vector2 initial_velocity = Vector2::Zero();
  FitStatistics statistics;
  Eigen::Matrix<double, Eigen::Dynamic, 2> simulated;  // N × 2 [û ω̂]
};

struct RobotIdentificationSummary {
  bool success = false;     // a usable estimate (Ceres solution usable, simulation ok)
  std::string termination;  // Ceres: CONVERGENCE, NO_CONVERGENCE, FAILURE…; or INVALID_INPUT
  std::string message;

  RobotParams phi;
  std::array<bool, RobotParams::kSize> fixed{};
  double delay_s = 0.0;
  bool delay_estimated = false;
  struct DelayScanPoint {
    double delay;
    double cost;  // ½ Σ whitened r² at the inner optimum; +inf if the fit failed
  };
  std::vector<DelayScanPoint> delay_scan;  // grid, then golden-section points
  InitialStateMode initial_state = InitialStateMode::kMeasured;

  Vector2 output_sigma = Vector2::Zero();  // σ_u, σ_ω used in the last fit
  std::string output_sigma_source;         // "given" or "estimated from the residuals"
  int num_iterations = 0;                  // Ceres iterations over all fits
  int num_fits = 0;
  double initial_cost = 0.0, final_cost = 0.0;  // of the last fit
  double time_s = 0.0;

  ParameterUncertainty uncertainty;
  FitStatistics estimation;
  std::vector<ExperimentFit> experiments;
  std::optional<FitStatistics> validation;  // when validation data were given
  std::vector<ExperimentFit> validation_experiments;

  EquationErrorResult equation_error;  // the least-squares start (at the start delay)
  FitStatistics equation_error_fit;    // its free-run fit on the estimation data
  struct BaselineFit {
    std::string name;
    RobotParams phi;
    double delay = 0.0;
    FitStatistics statistics;
    std::optional<FitStatistics> validation;
  };
  std::vector<BaselineFit> baselines;

  std::vector<std::string> notes;  // things the user should know, one sentence each

  /// One paragraph: termination, φ, delay, fit %.
  std::string BriefReport() const;
  /// The terminal table: parameters with σ and 95 % intervals, fit % per output (estimation,
  /// validation, baselines), MSE, AIC, whiteness, condition number, correlation matrix.
  std::string FullReport() const;
  /// The JSON report (docs/identification.md lists every field).
  std::string ToJson(int indent = 2) const;
};

/// Identifies φ from one or more experiments (each with its own initial state). `validation`
/// experiments are only simulated with the result (from their first measured sample). Never
/// throws for bad data or solver failure: success = false with termination and message.
RobotIdentificationSummary IdentifyRobot(std::span<const RobotExperiment> experiments,
                                         const RobotIdentificationOptions& options,
                                         std::span<const RobotExperiment> validation = {});

/// Free-run fit of given parameters: each experiment simulated from `initial_velocities[i]`
/// (or its first measured sample when that vector is empty). `num_estimated` is n_p of the AIC.
FitStatistics EvaluateRobotModel(const RobotParams& phi, std::span<const RobotExperiment> data,
                                 const RobotSimulationOptions& simulation, int num_estimated = 6,
                                 int autocorrelation_lags = 20,
                                 std::vector<ExperimentFit>* per_experiment = nullptr,
                                 std::span<const Vector2> initial_velocities = {});

const char* ToString(InitialStateMode mode);

}  // namespace phri::identification
