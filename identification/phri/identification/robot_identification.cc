#include "phri/identification/robot_identification.h"

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "internal/fit_statistics.h"
#include "internal/least_squares.h"
#include "internal/uncertainty.h"
#include "phri/util/number_format.h"
#include "phri/util/text.h"

namespace phri::identification {
namespace {

// The free-run simulation every fit, statistic and baseline of one identification uses.
RobotSimulationOptions SimulationOptionsFor(const RobotIdentificationOptions& options) {
  RobotSimulationOptions sim;
  sim.integrator = options.integrator;
  sim.method = options.method;
  sim.iteration = options.method == CvodesMethod::kAdams ? CvodesIteration::kFixedPoint
                                                         : CvodesIteration::kNewton;
  sim.relative_tolerance = options.relative_tolerance;
  sim.absolute_tolerance = options.absolute_tolerance;
  sim.max_num_steps = options.max_num_steps;
  sim.command_before_start = options.command_before_start;
  sim.delay = options.delay;
  return sim;
}

constexpr int kP = RobotParams::kSize;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Shared by the cost functions of one identification: changed between fits (delay, weights).
struct FitSettings {
  RobotSimulationOptions simulation;
  Vector2 weight = Vector2::Ones();  // 1/σ_u, 1/σ_ω
};

// One experiment's residuals, measured − simulated, whitened per output:
//   r_{2j} = w_u (u_k − û_k),  r_{2j+1} = w_ω (ω_k − ω̂_k),  k = first + j,
// with the Jacobian from the forward sensitivities (∂r/∂φ = −w ∂ŷ/∂φ). Parameter blocks: φ (6),
// and v(t_0) (2) when the initial state is estimated. Returns false when CVODES fails, so Ceres
// rejects the step.
class ExperimentCost final : public ceres::CostFunction {
 public:
  ExperimentCost(const RobotExperiment& experiment, bool estimate_initial_state,
                 const FitSettings& settings)
      : experiment_(experiment),
        estimate_initial_state_(estimate_initial_state),
        first_(estimate_initial_state ? 0 : 1),
        settings_(settings) {
    set_num_residuals(2 * (static_cast<int>(experiment.size()) - first_));
    mutable_parameter_block_sizes()->push_back(kP);
    if (estimate_initial_state) mutable_parameter_block_sizes()->push_back(2);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    RobotParams phi;
    for (int i = 0; i < kP; ++i) phi.phi[i] = parameters[0][i];
    const Vector2 v0 = estimate_initial_state_ ? Vector2(parameters[1][0], parameters[1][1])
                                               : experiment_.FirstMeasurement();
    const bool want_phi = jacobians != nullptr && jacobians[0] != nullptr;
    const bool want_v0 = estimate_initial_state_ && jacobians != nullptr && jacobians[1] != nullptr;
    // Ceres evaluates a trial point's cost, then, if it accepts the step, the Jacobian at the same
    // point. With the augmented sensitivity system a simulation with sensitivities costs ~1.5x
    // one without, so every simulation computes them and the Jacobian request after an accepted
    // step is served from that run: ~35 % less work per iteration when most steps are accepted.
    const bool cached = cache_valid_ && phi.phi == cached_phi_ && v0 == cached_v0_ &&
                        settings_.simulation.delay == cached_delay_;
    if (!cached) {
      cache_valid_ = false;
      RobotSimulationOptions options = settings_.simulation;
      options.param_sensitivities = true;
      options.initial_state_sensitivities = estimate_initial_state_;
      if (!simulator_.Simulate(phi, experiment_.SimulationInput(v0), options, &result_)) {
        return false;
      }
      cache_valid_ = true;
      cached_phi_ = phi.phi;
      cached_v0_ = v0;
      cached_delay_ = settings_.simulation.delay;
    }
    const Vector2& w = settings_.weight;
    const int n = static_cast<int>(experiment_.size());
    for (int k = first_; k < n; ++k) {
      const int row = 2 * (k - first_);
      residuals[row] = w[0] * (experiment_.u[k] - result_.velocity(k, 0));
      residuals[row + 1] = w[1] * (experiment_.omega[k] - result_.velocity(k, 1));
      for (int o = 0; o < 2; ++o) {
        if (want_phi) {
          for (int i = 0; i < kP; ++i) {
            jacobians[0][(row + o) * kP + i] = -w[o] * result_.dvelocity_dphi(2 * k + o, i);
          }
        }
        if (want_v0) {
          for (int i = 0; i < 2; ++i) {
            jacobians[1][(row + o) * 2 + i] = -w[o] * result_.dvelocity_dv0(2 * k + o, i);
          }
        }
      }
    }
    return true;
  }

 private:
  const RobotExperiment& experiment_;
  const bool estimate_initial_state_;
  const int first_;
  const FitSettings& settings_;
  mutable RobotSimulator simulator_;      // one CVODES memory per cost, reused over all evaluations
  mutable RobotSimulationResult result_;  // the last simulation, with sensitivities
  mutable bool cache_valid_ = false;
  mutable std::array<double, kP> cached_phi_{};
  mutable Vector2 cached_v0_ = Vector2::Zero();
  mutable double cached_delay_ = 0.0;
};

// The free parameters of one identification and their current values.
struct Estimate {
  std::array<double, kP> phi{};
  std::vector<std::array<double, 2>> v0;  // per experiment (used when estimated)
  RobotParams Params() const { return RobotParams{phi}; }
};

using InnerFit = internal::LeastSquaresResult;

// The solver settings of every fit of one identification (the delay search loosens them).
internal::LeastSquaresOptions LeastSquaresOptionsFor(const RobotIdentificationOptions& options) {
  internal::LeastSquaresOptions solver;
  solver.max_num_iterations = options.max_num_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.progress = options.solver_progress;
  solver.interruption = &options.interruption;
  solver.what = "robot identification";
  return solver;
}

class OutputErrorProblem {
 public:
  OutputErrorProblem(std::span<const RobotExperiment> experiments,
                     const RobotIdentificationOptions& options)
      : experiments_(experiments), options_(options) {
    settings_.simulation = SimulationOptionsFor(options);
    const bool estimate_v0 = options.initial_state == InitialStateMode::kEstimated;
    for (const RobotExperiment& e : experiments) {
      costs_.push_back(std::make_unique<ExperimentCost>(e, estimate_v0, settings_));
    }
  }

  FitSettings& settings() { return settings_; }

  // Minimises from `estimate` (updated in place when usable). `coarse`: the looser tolerances
  // of the delay search, whose inner fits only rank delays; `abandon_above` (coarse only): stop
  // once the cost is above it and improving by less than 2 % per iteration.
  InnerFit Fit(Estimate* estimate, bool coarse = false, double abandon_above = kInf) {
    Estimate trial = *estimate;
    for (int i = 0; i < kP; ++i) {
      trial.phi[i] = std::clamp(trial.phi[i], options_.lower_bounds[i], options_.upper_bounds[i]);
    }
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    const bool estimate_v0 = options_.initial_state == InitialStateMode::kEstimated;
    for (size_t e = 0; e < costs_.size(); ++e) {
      if (estimate_v0) {
        problem.AddResidualBlock(costs_[e].get(), nullptr, trial.phi.data(), trial.v0[e].data());
      } else {
        problem.AddResidualBlock(costs_[e].get(), nullptr, trial.phi.data());
      }
    }
    std::vector<int> fixed;
    for (int i = 0; i < kP; ++i) {
      if (options_.fixed[i]) fixed.push_back(i);
    }
    if (static_cast<int>(fixed.size()) == kP) {
      problem.SetParameterBlockConstant(trial.phi.data());
    } else if (!fixed.empty()) {
      problem.SetManifold(trial.phi.data(), new ceres::SubsetManifold(kP, fixed));
    }
    internal::SetFiniteBounds(&problem, trial.phi.data(), options_.lower_bounds,
                              options_.upper_bounds, options_.fixed);
    internal::LeastSquaresOptions solver = LeastSquaresOptionsFor(options_);
    // With bounds, Ceres by default runs a projected line search in every iteration, which
    // evaluates the Jacobian (a simulation with sensitivities) once more; the trust region
    // step projected onto the bounds is good enough here and 1.5x cheaper.
    solver.line_search_on_bounds = false;
    if (coarse) {
      solver.function_tolerance = std::max(options_.function_tolerance, 1e-6);
      solver.parameter_tolerance = std::max(options_.parameter_tolerance, 1e-6);
      // Far from the best delay the fit may crawl towards degenerate (stiff, expensive)
      // parameters; the cost there only has to rank the delay.
      solver.max_num_iterations = std::min(options_.max_num_iterations, 20);
    }
    // A delay far from the best makes the fit crawl towards degenerate, stiff parameters (Wall3
    // at 0.3–0.5 s: φ1, φ2 → their 1e-3 bound, time constants of 1 ms that every input switch
    // excites, ~0.25 s per iteration): once such a fit is clearly losing (cost above 1.2× the
    // best delay's so far and improving by < 2 % per iteration), its cost has ranked the delay.
    struct Abandon : ceres::IterationCallback {
      double above = kInf;
      double previous = kInf;
      ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
        const bool slow = it.cost > (1.0 - 0.02) * previous;
        if (it.step_is_successful) previous = it.cost;
        return (it.iteration > 0 && it.cost > above && slow) ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                                             : ceres::SOLVER_CONTINUE;
      }
    } abandon;
    if (coarse && std::isfinite(abandon_above)) {
      abandon.above = abandon_above;
      solver.callbacks.push_back(&abandon);
    }
    const internal::LeastSquaresResult summary = internal::SolveLeastSquares(&problem, solver);

    if (summary.usable) *estimate = trial;
    return summary;
  }

  // Unweighted residual RMS per output at `estimate` (false if a simulation fails).
  bool ResidualRms(const Estimate& estimate, Vector2* rms) {
    double sum[2] = {0.0, 0.0};
    long count = 0;
    const FitSettings saved = settings_;
    settings_.weight = Vector2::Ones();
    bool ok = true;
    for (size_t e = 0; e < costs_.size() && ok; ++e) {
      std::vector<double> r(costs_[e]->num_residuals());
      const double* blocks[2] = {estimate.phi.data(), estimate.v0[e].data()};
      ok = costs_[e]->Evaluate(blocks, r.data(), nullptr);
      for (size_t j = 0; ok && j < r.size(); j += 2) {
        sum[0] += r[j] * r[j];
        sum[1] += r[j + 1] * r[j + 1];
        ++count;
      }
    }
    settings_ = saved;
    if (!ok || count == 0) return false;
    *rms = Vector2(std::sqrt(sum[0] / count), std::sqrt(sum[1] / count));
    return true;
  }

  // Whitened residuals and Jacobian over all experiments: columns 0..5 φ, then 2 per
  // experiment for v0 (when estimated).
  bool Jacobian(const Estimate& estimate, Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) {
    const bool estimate_v0 = options_.initial_state == InitialStateMode::kEstimated;
    int rows = 0;
    for (const auto& c : costs_) rows += c->num_residuals();
    const int cols = kP + (estimate_v0 ? 2 * static_cast<int>(costs_.size()) : 0);
    residuals->setZero(rows);
    jacobian->setZero(rows, cols);
    int row = 0;
    for (size_t e = 0; e < costs_.size(); ++e) {
      const int m = costs_[e]->num_residuals();
      Eigen::Matrix<double, Eigen::Dynamic, kP, Eigen::RowMajor> jp(m, kP);
      Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> jv(m, 2);
      const double* blocks[2] = {estimate.phi.data(), estimate.v0[e].data()};
      double* jacobians[2] = {jp.data(), jv.data()};
      if (!costs_[e]->Evaluate(blocks, residuals->data() + row, jacobians)) return false;
      jacobian->block(row, 0, m, kP) = jp;
      if (estimate_v0) jacobian->block(row, kP + 2 * static_cast<int>(e), m, 2) = jv;
      row += m;
    }
    return true;
  }

 private:
  std::span<const RobotExperiment> experiments_;
  const RobotIdentificationOptions& options_;
  FitSettings settings_;
  std::vector<std::unique_ptr<ExperimentCost>> costs_;
};

// ParameterUncertainty from the whitened residuals r and Jacobian J at the estimate (columns
// 0..5 φ, then the initial states): the shared core over the free columns, mapped to φ.
ParameterUncertainty ComputeUncertainty(const Eigen::VectorXd& r, const Eigen::MatrixXd& J,
                                        const RobotParams& phi,
                                        const RobotIdentificationOptions& options,
                                        int extra_estimated) {
  ParameterUncertainty u;
  u.stddev.fill(kNaN);
  u.ci95_lower.fill(kNaN);
  u.ci95_upper.fill(kNaN);
  u.covariance.setConstant(kNaN);
  u.correlation.setConstant(kNaN);
  for (int i = 0; i < kP; ++i) {
    const double lo = options.lower_bounds[i], hi = options.upper_bounds[i];
    u.at_bound[i] = !options.fixed[i] &&
                    ((std::isfinite(lo) && phi.phi[i] - lo <= 1e-9 * std::max(1.0, std::abs(lo))) ||
                     (std::isfinite(hi) && hi - phi.phi[i] <= 1e-9 * std::max(1.0, std::abs(hi))));
  }
  std::vector<int> free;  // columns of J
  for (int c = 0; c < J.cols(); ++c) {
    if (c >= kP || !options.fixed[c]) free.push_back(c);
  }
  u.num_free = static_cast<int>(free.size());
  internal::UncertaintyOptions core;
  core.rank_tolerance = options.rank_tolerance;
  core.covariance = internal::CovarianceForm::kNormalisedSvd;
  core.extra_estimated = extra_estimated;
  const internal::Uncertainty e = internal::EstimateUncertainty(J, free, r.squaredNorm(), core);
  using Status = internal::Uncertainty::Status;
  if (e.status == Status::kNoColumns) {
    u.message = "every parameter is fixed";
    return u;
  }
  u.rank = e.rank;
  u.condition_number = e.condition_number;
  u.degrees_of_freedom = e.degrees_of_freedom;
  for (size_t j = 0; j < free.size(); ++j) {
    if (free[j] >= kP) continue;
    u.identifiable[free[j]] = e.identifiable[j];
    if (!e.identifiable[j]) u.not_identifiable.emplace_back(RobotParams::kNames[free[j]]);
  }
  if (e.status == Status::kNoIdentifiable) {
    u.message = "no identifiable parameter";
    return u;
  }
  if (e.status == Status::kTooFewResiduals) {
    u.message = "fewer residuals than parameters: no covariance";
    return u;
  }
  u.residual_variance = e.residual_variance;
  u.t_quantile = e.t_quantile;
  for (size_t a = 0; a < free.size(); ++a) {
    const int ia = free[a];
    if (ia >= kP || !e.identifiable[a]) continue;
    for (size_t b = 0; b < free.size(); ++b) {
      const int ib = free[b];
      if (ib >= kP || !e.identifiable[b]) continue;
      u.covariance(ia, ib) = e.covariance(a, b);
      u.correlation(ia, ib) = e.correlation(a, b);
    }
    u.stddev[ia] = e.stddev[a];
    const internal::Interval ci =
        internal::SymmetricInterval(phi.phi[ia], u.stddev[ia], u.t_quantile);
    u.ci95_lower[ia] = ci.lower;
    u.ci95_upper[ia] = ci.upper;
  }
  u.available = true;
  std::vector<std::string> caveats;
  if (!u.not_identifiable.empty()) {
    std::string names;
    for (const auto& n : u.not_identifiable) names += (names.empty() ? "" : ", ") + n;
    caveats.push_back("not identifiable from these data: " + names +
                      " (held at their values for the covariance of the others)");
  }
  for (int i = 0; i < kP; ++i) {
    if (u.at_bound[i]) {
      caveats.push_back(std::string(RobotParams::kNames[i]) +
                        " is at a bound: its interval is not meaningful");
    }
  }
  for (size_t i = 0; i < caveats.size(); ++i) u.message += (i ? "; " : "") + caveats[i];
  return u;
}

// The report's numbers: "n/a" for NaN, "inf" / "-inf" for the infinities.
std::string Fixed(double value, int digits) { return FormatFixed(value, digits, "n/a"); }
std::string General(double value, int digits = 4) {
  return FormatSignificant(value, digits, "n/a");
}

std::string Pad(const std::string& s, size_t width) {
  // Width in code points, so φ and ω line up.
  size_t chars = 0;
  for (unsigned char c : s) chars += (c & 0xC0) != 0x80;
  return chars >= width ? s + " " : s + std::string(width - chars, ' ');
}

}  // namespace

const char* ToString(InitialStateMode mode) {
  return mode == InitialStateMode::kMeasured ? "measured" : "estimated";
}

bool RobotIdentificationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "identification options: " + message;
    return false;
  };
  std::string inner;
  if (initial_params && !initial_params->IsValid(&inner)) return fail("initial_params: " + inner);
  if (!fallback.IsValid(&inner)) return fail("fallback: " + inner);
  for (int i = 0; i < kP; ++i) {
    const std::string name(RobotParams::kNames[i]);
    if (std::isnan(lower_bounds[i]) || std::isnan(upper_bounds[i]) ||
        !(lower_bounds[i] < upper_bounds[i])) {
      return fail("bounds of " + name + " must satisfy lower < upper");
    }
    if (i < 2 && !(lower_bounds[i] > 0.0)) {
      return fail("the lower bound of " + name + " must be > 0 (it divides in eq. 33)");
    }
  }
  if (!(delay >= 0.0) || !std::isfinite(delay)) return fail("delay must be finite and >= 0");
  if (estimate_delay) {
    if (!(delay_min >= 0.0) || !(delay_max > delay_min) || !std::isfinite(delay_max)) {
      return fail("need 0 <= delay_min < delay_max < inf to estimate the delay");
    }
    if (!(delay_tolerance > 0.0)) return fail("delay_tolerance must be > 0");
  }
  if (output_sigma &&
      !((*output_sigma)[0] > 0.0 && (*output_sigma)[1] > 0.0 && output_sigma->allFinite())) {
    return fail("output_sigma must be finite and > 0 for both outputs");
  }
  if (reweighting_passes < 0) return fail("reweighting_passes must be >= 0");
  if (!(relative_tolerance > 0.0) || !(absolute_tolerance > 0.0)) {
    return fail("simulation tolerances must be > 0");
  }
  if (max_num_steps <= 0 || max_num_iterations <= 0) {
    return fail("max_num_steps and max_num_iterations must be > 0");
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return fail("rank_tolerance must be in (0, 1)");
  }
  if (autocorrelation_lags < 0) return fail("autocorrelation_lags must be >= 0");
  for (const Baseline& b : baselines) {
    if (!b.phi.IsValid(&inner)) return fail("baseline '" + b.name + "': " + inner);
    if (!(b.delay >= 0.0)) return fail("baseline '" + b.name + "': delay must be >= 0");
  }
  return true;
}

bool RobotIdentificationOptions::ParseFixed(const std::string& spec,
                                            std::array<bool, RobotParams::kSize>* fixed,
                                            std::string* error) {
  for (const std::string& item : SplitList(spec)) {
    int index = -1;
    for (int i = 0; i < kP; ++i) {
      if (item == RobotParams::kNames[i] || item == std::to_string(i + 1)) index = i;
    }
    if (index < 0) {
      if (error) *error = "unknown parameter '" + item + "' (expected phi1 … phi6)";
      return false;
    }
    (*fixed)[index] = true;
  }
  return true;
}

FitStatistics EvaluateRobotModel(const RobotParams& phi, std::span<const RobotExperiment> data,
                                 const RobotSimulationOptions& simulation, int num_estimated,
                                 int lags, std::vector<ExperimentFit>* per_experiment,
                                 std::span<const Vector2> initial_velocities) {
  FitStatistics stats;
  stats.num_estimated = num_estimated;
  if (per_experiment) per_experiment->clear();
  RobotSimulator simulator;
  RobotSimulationResult result;
  RobotSimulationOptions options = simulation;
  options.param_sensitivities = options.initial_state_sensitivities = false;
  options.integrate_pose = false;
  std::vector<double> y[2], e[2];
  // Autocorrelation sums, within each experiment.
  std::vector<double> acf[2] = {std::vector<double>(lags + 1, 0.0),
                                std::vector<double>(lags + 1, 0.0)};
  for (size_t x = 0; x < data.size(); ++x) {
    const RobotExperiment& ex = data[x];
    std::string error;
    if (!ex.IsValid(&error)) {
      stats.message = error;
      return stats;
    }
    const Vector2 v0 =
        x < initial_velocities.size() ? initial_velocities[x] : ex.FirstMeasurement();
    if (!simulator.Simulate(phi, ex.SimulationInput(v0), options, &result)) {
      stats.message = "simulation of '" + ex.name + "' failed: " + result.message;
      return stats;
    }
    const int n = static_cast<int>(ex.size());
    std::vector<double> ex_e[2];
    for (int k = 0; k < n; ++k) {
      const double meas[2] = {ex.u[k], ex.omega[k]};
      for (int o = 0; o < 2; ++o) {
        y[o].push_back(meas[o]);
        ex_e[o].push_back(meas[o] - result.velocity(k, o));
        e[o].push_back(ex_e[o].back());
      }
    }
    for (int o = 0; o < 2; ++o) {
      for (int tau = 0; tau <= lags && tau < n; ++tau) {
        for (int k = 0; k + tau < n; ++k) acf[o][tau] += ex_e[o][k] * ex_e[o][k + tau];
      }
    }
    if (per_experiment) {
      ExperimentFit fit;
      fit.name = ex.name;
      fit.initial_velocity = v0;
      fit.simulated = result.velocity;
      fit.statistics =
          EvaluateRobotModel(phi, data.subspan(x, 1), simulation, num_estimated, lags, nullptr,
                             initial_velocities.size() > x ? initial_velocities.subspan(x, 1)
                                                           : std::span<const Vector2>{});
      per_experiment->push_back(std::move(fit));
    }
  }
  const int n = static_cast<int>(y[0].size());
  stats.num_samples = n;
  double fit[2], mse[2];
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int o = 0; o < 2; ++o) {
    const internal::ResidualSummary summary = internal::SummariseResiduals(y[o], e[o]);
    fit[o] = summary.fit_percent;
    mse[o] = summary.mean_squared;
  }
  for (int k = 0; k < n; ++k) {
    const Vector2 ek(e[0][k], e[1][k]);
    cov += ek * ek.transpose();
  }
  cov /= n;
  stats.fit_percent = {fit[0], fit[1]};
  stats.mse = {mse[0], mse[1]};
  const double det = cov.determinant();
  stats.aic = det > 0.0 ? n * std::log(det) + 2.0 * num_estimated +
                              n * 2.0 * (std::log(2.0 * std::numbers::pi) + 1.0)
                        : kNaN;
  stats.autocorrelation_band = 1.959963984540054 / std::sqrt(static_cast<double>(n));
  std::vector<double>* out[2] = {&stats.autocorrelation_u, &stats.autocorrelation_omega};
  for (int o = 0; o < 2; ++o) {
    out[o]->resize(lags + 1, kNaN);
    if (!(acf[o][0] > 0.0)) continue;
    for (int tau = 0; tau <= lags; ++tau) {
      (*out[o])[tau] = acf[o][tau] / acf[o][0];
      if (tau > 0 && std::abs((*out[o])[tau]) > stats.autocorrelation_band) {
        ++stats.lags_outside_band[o];
      }
    }
  }
  stats.ok = true;
  return stats;
}

namespace {

// Records the options in the summary; false (termination INVALID_INPUT, with a message) when the
// options or the data are not usable.
bool CheckInputs(std::span<const RobotExperiment> experiments,
                 std::span<const RobotExperiment> validation,
                 const RobotIdentificationOptions& options, RobotIdentificationSummary* s) {
  s->fixed = options.fixed;
  s->initial_state = options.initial_state;
  s->delay_s = options.delay;
  s->termination = "INVALID_INPUT";
  if (!options.IsValid(&s->message)) return false;
  if (experiments.empty()) {
    s->message = "no estimation data";
    return false;
  }
  for (const auto* set : {&experiments, &validation}) {
    for (const RobotExperiment& e : *set) {
      if (!e.IsValid(&s->message)) return false;
    }
  }
  s->message.clear();
  return true;
}

// Step 1: the equation-error least squares (always computed: it is a reported baseline) and the
// start point of the output-error fit.
Estimate EquationErrorStart(std::span<const RobotExperiment> experiments,
                            const RobotIdentificationOptions& options,
                            RobotIdentificationSummary* s) {
  EquationErrorOptions ee_options;
  ee_options.delay = options.delay;
  ee_options.command_before_start = options.command_before_start;
  ee_options.fixed = options.fixed;
  ee_options.fixed_values = options.initial_params.value_or(options.fallback);
  ee_options.fallback = options.fallback;
  s->equation_error = FitEquationError(experiments, ee_options);
  if (s->equation_error.ok) {
    int determined = 0;
    for (bool d : s->equation_error.determined) determined += d;
    s->equation_error_fit =
        EvaluateRobotModel(s->equation_error.phi, experiments, SimulationOptionsFor(options),
                           determined, options.autocorrelation_lags);
    if (!s->equation_error.message.empty()) {
      s->notes.push_back("equation error: " + s->equation_error.message);
    }
  } else {
    s->notes.push_back("equation-error fit failed: " + s->equation_error.message);
  }
  Estimate estimate;
  if (options.initial_params) {
    estimate.phi = options.initial_params->phi;
  } else if (s->equation_error.ok) {
    estimate.phi = s->equation_error.phi.phi;
    // A start whose free run fails (an unstable equation-error model) is useless for the
    // output-error fit: fall back to the preset for the parameters that were free.
    if (!s->equation_error_fit.ok) {
      s->notes.push_back("the equation-error start cannot be simulated (" +
                         s->equation_error_fit.message + "); starting from the fallback values");
      for (int i = 0; i < kP; ++i) {
        if (!options.fixed[i]) estimate.phi[i] = options.fallback.phi[i];
      }
    }
  } else {
    estimate.phi = options.fallback.phi;
  }
  for (const RobotExperiment& e : experiments) {
    estimate.v0.push_back({e.u.front(), e.omega.front()});
  }
  return estimate;
}

// Standard deviation of each measured output over all experiments.
Vector2 OutputScale(std::span<const RobotExperiment> experiments) {
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  long n = 0;
  for (const RobotExperiment& e : experiments) {
    for (size_t k = 0; k < e.size(); ++k) {
      sum[0] += e.u[k];
      sum[1] += e.omega[k];
      sq[0] += e.u[k] * e.u[k];
      sq[1] += e.omega[k] * e.omega[k];
      ++n;
    }
  }
  Vector2 scale = Vector2::Zero();
  for (int o = 0; o < 2; ++o) {
    scale[o] = std::sqrt(std::max(0.0, sq[o] / n - (sum[o] / n) * (sum[o] / n)));
  }
  return scale;
}

// Steps 2–4: the output-error fits of one identification, with their weights and delay, counted
// into the summary.
class OutputErrorSearch {
 public:
  OutputErrorSearch(std::span<const RobotExperiment> experiments,
                    const RobotIdentificationOptions& options, RobotIdentificationSummary* s)
      : experiments_(experiments),
        options_(options),
        s_(*s),
        problem_(experiments, options),
        scale_(OutputScale(experiments)) {}

  OutputErrorProblem& problem() { return problem_; }

  // Step 2: the output weights 1/σ, given or from the start point's free-run residuals (an
  // over-estimate, corrected after the first fit; the outputs' standard deviations if that
  // simulation fails).
  void SetStartWeights(const Estimate& estimate) {
    if (options_.output_sigma) {
      sigma_ = *options_.output_sigma;
      s_.output_sigma_source = "given";
    } else {
      sigma_ = FloorSigma(scale_);
      Vector2 rms;
      if (problem_.ResidualRms(estimate, &rms)) sigma_ = FloorSigma(rms);
      s_.output_sigma_source = "estimated from the residuals";
    }
    problem_.settings().weight = sigma_.cwiseInverse();
    problem_.settings().simulation.delay = options_.delay;
  }

  // Step 3: the delay, from a grid of inner fits and a golden-section refinement around the best.
  void EstimateDelay(Estimate* estimate) {
    // One fit at the start delay first, so the search compares costs under residual-based
    // weights and starts near the optimum.
    Fit(estimate);
    if (!options_.output_sigma) ReestimateWeights(*estimate);

    s_.delay_estimated = true;
    struct Best {
      double delay = 0.0;
      double cost = kInf;
      Estimate estimate;
    } best;
    best.estimate = *estimate;
    auto cost_at = [&](double delay) {
      problem_.settings().simulation.delay = delay;
      Estimate trial = best.cost < kInf ? best.estimate : *estimate;
      const InnerFit fit = Fit(&trial, /*coarse=*/true, 1.2 * best.cost);
      s_.delay_scan.push_back({delay, fit.final_cost});
      if (fit.usable && fit.final_cost < best.cost) best = {delay, fit.final_cost, trial};
      return fit.final_cost;
    };
    std::vector<double> dts;
    for (const RobotExperiment& e : experiments_) {
      for (size_t k = 0; k + 1 < e.size(); ++k) dts.push_back(e.t[k + 1] - e.t[k]);
    }
    std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
    const double range = options_.delay_max - options_.delay_min;
    const double step = std::clamp(dts[dts.size() / 2], range / 100.0, range / 4.0);
    const int points = static_cast<int>(std::ceil(range / step - 1e-9));
    for (int i = 0; i <= points; ++i) {
      cost_at(std::min(options_.delay_min + i * step, options_.delay_max));
    }
    if (best.cost < kInf) {
      // Golden-section search on [best − step, best + step] (the cost is continuous in d: the
      // switch instants move continuously).
      double a = std::max(options_.delay_min, best.delay - step);
      double b = std::min(options_.delay_max, best.delay + step);
      const double g = (std::sqrt(5.0) - 1.0) / 2.0;
      double c = b - g * (b - a), d = a + g * (b - a);
      double fc = cost_at(c), fd = cost_at(d);
      while (b - a > options_.delay_tolerance) {
        if (fc < fd) {
          b = d;
          d = c;
          fd = fc;
          c = b - g * (b - a);
          fc = cost_at(c);
        } else {
          a = c;
          c = d;
          fc = fd;
          d = a + g * (b - a);
          fd = cost_at(d);
        }
      }
      *estimate = best.estimate;
      s_.delay_s = best.delay;
    } else {
      s_.notes.push_back("every fit of the delay search failed; delay left at " +
                         std::to_string(options_.delay) + " s");
    }
    problem_.settings().simulation.delay = s_.delay_s;
  }

  // Step 4: the final fit(s) at the chosen delay, re-estimating σ between them; the result.
  void FinalFits(Estimate* estimate) {
    const int passes = options_.output_sigma ? 1 : 1 + options_.reweighting_passes;
    for (int pass = 0; pass < passes; ++pass) {
      if (!options_.output_sigma && (pass > 0 || options_.estimate_delay)) {
        ReestimateWeights(*estimate);
      }
      Fit(estimate);
    }
    s_.output_sigma = sigma_;
    s_.termination = last_.termination;
    s_.message = last_.message;
    s_.initial_cost = last_.initial_cost;
    s_.final_cost = last_.final_cost;
    s_.phi = estimate->Params();
    s_.success = last_.usable;
    if (!last_.usable) s_.notes.push_back("the output-error fit failed: " + last_.message);
  }

 private:
  InnerFit Fit(Estimate* estimate, bool coarse = false, double abandon_above = kInf) {
    last_ = problem_.Fit(estimate, coarse, abandon_above);
    s_.num_iterations += last_.iterations;
    ++s_.num_fits;
    return last_;
  }

  void ReestimateWeights(const Estimate& estimate) {
    Vector2 rms;
    if (problem_.ResidualRms(estimate, &rms)) {
      sigma_ = FloorSigma(rms);
      problem_.settings().weight = sigma_.cwiseInverse();
    }
  }

  // σ kept away from 0, so that a perfect output does not get an infinite weight.
  Vector2 FloorSigma(const Vector2& sigma) const {
    const double floor = std::max(1e-12, 1e-6 * scale_.maxCoeff());
    return Vector2(std::max(sigma[0], floor), std::max(sigma[1], floor));
  }

  std::span<const RobotExperiment> experiments_;
  const RobotIdentificationOptions& options_;
  RobotIdentificationSummary& s_;
  OutputErrorProblem problem_;
  const Vector2 scale_;
  Vector2 sigma_ = Vector2::Zero();
  InnerFit last_;
};

// Step 5a: the uncertainty of the estimate (from the whitened Jacobian there).
void EstimateRobotUncertainty(OutputErrorProblem* problem, const Estimate& estimate,
                              const RobotIdentificationOptions& options,
                              RobotIdentificationSummary* s) {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (s->success && problem->Jacobian(estimate, &r, &J)) {
    // The delay is not a column of J; it counts as one estimated parameter in the dof.
    s->uncertainty = ComputeUncertainty(r, J, s->phi, options, options.estimate_delay ? 1 : 0);
  } else {
    s->uncertainty.message = "no Jacobian at the estimate";
    s->uncertainty.stddev.fill(kNaN);
    s->uncertainty.ci95_lower.fill(kNaN);
    s->uncertainty.ci95_upper.fill(kNaN);
    s->uncertainty.covariance.setConstant(kNaN);
    s->uncertainty.correlation.setConstant(kNaN);
  }
}

// Step 5b: the free-run fit statistics of the estimate on the estimation and validation data,
// and of each baseline.
void EvaluateEstimateAndBaselines(std::span<const RobotExperiment> experiments,
                                  std::span<const RobotExperiment> validation,
                                  const Estimate& estimate,
                                  const RobotIdentificationOptions& options,
                                  RobotIdentificationSummary* s) {
  const RobotSimulationOptions sim = SimulationOptionsFor(options);
  int free_phi = 0;
  for (bool f : options.fixed) free_phi += !f;
  const bool estimate_v0 = options.initial_state == InitialStateMode::kEstimated;
  const int extra = (estimate_v0 ? 2 * static_cast<int>(experiments.size()) : 0) +
                    (options.estimate_delay ? 1 : 0);
  RobotSimulationOptions final_sim = sim;
  final_sim.delay = s->delay_s;
  std::vector<Vector2> v0s;
  for (size_t e = 0; e < experiments.size(); ++e) {
    v0s.emplace_back(estimate_v0 ? Vector2(estimate.v0[e][0], estimate.v0[e][1])
                                 : experiments[e].FirstMeasurement());
  }
  s->estimation = EvaluateRobotModel(s->phi, experiments, final_sim, free_phi + extra,
                                     options.autocorrelation_lags, &s->experiments, v0s);
  if (!validation.empty()) {
    s->validation = EvaluateRobotModel(s->phi, validation, final_sim, free_phi + extra,
                                       options.autocorrelation_lags, &s->validation_experiments);
  }
  for (const auto& b : options.baselines) {
    RobotIdentificationSummary::BaselineFit fit;
    fit.name = b.name;
    fit.phi = b.phi;
    fit.delay = b.delay;
    RobotSimulationOptions bsim = sim;
    bsim.delay = b.delay;
    fit.statistics = EvaluateRobotModel(b.phi, experiments, bsim, kP, options.autocorrelation_lags);
    if (!validation.empty()) {
      fit.validation =
          EvaluateRobotModel(b.phi, validation, bsim, kP, options.autocorrelation_lags);
    }
    s->baselines.push_back(std::move(fit));
  }
}

}  // namespace

RobotIdentificationSummary IdentifyRobot(std::span<const RobotExperiment> experiments,
                                         const RobotIdentificationOptions& options,
                                         std::span<const RobotExperiment> validation) {
  const auto t_start = std::chrono::steady_clock::now();
  RobotIdentificationSummary s;
  if (!CheckInputs(experiments, validation, options, &s)) return s;
  Estimate estimate = EquationErrorStart(experiments, options, &s);
  OutputErrorSearch search(experiments, options, &s);
  search.SetStartWeights(estimate);
  if (options.estimate_delay) search.EstimateDelay(&estimate);
  search.FinalFits(&estimate);
  EstimateRobotUncertainty(&search.problem(), estimate, options, &s);
  EvaluateEstimateAndBaselines(experiments, validation, estimate, options, &s);
  if (!s.uncertainty.message.empty()) s.notes.push_back(s.uncertainty.message);
  s.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return s;
}

std::string RobotIdentificationSummary::BriefReport() const {
  std::ostringstream out;
  out << "phri identify: " << (success ? "success" : "failed") << ", " << termination << " ("
      << num_fits << " fits, " << num_iterations << " iterations, " << Fixed(time_s, 2)
      << " s). phi = [";
  for (int i = 0; i < kP; ++i) out << (i ? ", " : "") << General(phi.phi[i], 5);
  out << "], delay " << Fixed(delay_s, 3) << " s" << (delay_estimated ? " (estimated)" : "")
      << ". Fit u " << Fixed(estimation.fit_percent.u, 2) << " %, omega "
      << Fixed(estimation.fit_percent.omega, 2) << " %";
  if (validation) {
    out << "; validation u " << Fixed(validation->fit_percent.u, 2) << " %, omega "
        << Fixed(validation->fit_percent.omega, 2) << " %";
  }
  out << ".";
  if (!uncertainty.not_identifiable.empty()) {
    out << " Not identifiable:";
    for (const auto& n : uncertainty.not_identifiable) out << " " << n;
    out << ".";
  }
  return out.str();
}

std::string RobotIdentificationSummary::FullReport() const {
  std::ostringstream out;
  out << "Robot identification (output error, eq. 33-36): " << (success ? "success" : "FAILED")
      << "\n";
  out << "  termination  " << termination << (message.empty() ? "" : " — " + message) << "\n";
  out << "  fits         " << num_fits << " (" << num_iterations << " Ceres iterations, "
      << Fixed(time_s, 2) << " s); last cost " << General(initial_cost) << " -> "
      << General(final_cost) << "\n";
  out << "  data         " << experiments.size() << " experiment(s), " << estimation.num_samples
      << " samples; initial state " << ToString(initial_state) << "\n";
  out << "  delay        " << Fixed(delay_s, 3) << " s "
      << (delay_estimated ? "(estimated)" : "(given)") << "\n";
  out << "  weights      sigma_u " << General(output_sigma[0], 3) << " m/s, sigma_omega "
      << General(output_sigma[1], 3) << " rad/s (" << output_sigma_source << ")\n\n";

  out << Pad("param", 8) << Pad("value", 12) << Pad("std", 12) << Pad("95% interval", 26)
      << "note\n";
  for (int i = 0; i < kP; ++i) {
    std::string note;
    if (fixed[i]) {
      note = "fixed";
    } else if (!uncertainty.identifiable[i]) {
      note = "NOT IDENTIFIABLE";
    } else if (uncertainty.at_bound[i]) {
      note = "at bound";
    } else if (std::isfinite(uncertainty.stddev[i]) &&
               uncertainty.stddev[i] > std::abs(phi.phi[i])) {
      note = "poorly determined";
    }
    const bool has = std::isfinite(uncertainty.stddev[i]);
    out << Pad(std::string(RobotParams::kNames[i]), 8) << Pad(General(phi.phi[i], 6), 12)
        << Pad(has ? General(uncertainty.stddev[i], 3) : "-", 12)
        << Pad(has ? "[" + General(uncertainty.ci95_lower[i], 5) + ", " +
                         General(uncertainty.ci95_upper[i], 5) + "]"
                   : "-",
               26)
        << note << "\n";
  }
  out << "  condition number " << General(uncertainty.condition_number, 4) << ", rank "
      << uncertainty.rank << "/" << uncertainty.num_free << ", residual variance "
      << General(uncertainty.residual_variance, 4) << " (dof " << uncertainty.degrees_of_freedom
      << ")\n";
  if (!uncertainty.not_identifiable.empty()) {
    out << "  not identifiable from these data:";
    for (const auto& n : uncertainty.not_identifiable) out << " " << n;
    out << "\n";
  }
  out << "\n"
      << Pad("fit %", 28) << Pad("u", 10) << Pad("omega", 10) << Pad("MSE u", 12)
      << Pad("MSE omega", 12) << "AIC\n";
  auto row = [&](const std::string& name, const FitStatistics& f) {
    if (!f.ok) {
      out << Pad(name, 28) << "simulation failed: " << f.message << "\n";
      return;
    }
    out << Pad(name, 28) << Pad(Fixed(f.fit_percent.u, 2), 10)
        << Pad(Fixed(f.fit_percent.omega, 2), 10) << Pad(General(f.mse.u, 3), 12)
        << Pad(General(f.mse.omega, 3), 12) << General(f.aic, 6) << "\n";
  };
  row("estimation", estimation);
  if (validation) row("validation", *validation);
  if (equation_error.ok) row("equation-error LS (start)", equation_error_fit);
  for (const auto& b : baselines) {
    row("baseline " + b.name, b.statistics);
    if (b.validation) row("baseline " + b.name + " (val.)", *b.validation);
  }
  out << "\nresidual autocorrelation, lags 1.."
      << (estimation.autocorrelation_u.empty() ? 0 : estimation.autocorrelation_u.size() - 1)
      << " outside +-" << Fixed(estimation.autocorrelation_band, 3) << ": u "
      << estimation.lags_outside_band[0] << ", omega " << estimation.lags_outside_band[1]
      << " (white residuals: about 5 %)\n";
  out << "\ncorrelation\n" << Pad("", 8);
  for (int j = 0; j < kP; ++j) out << Pad(std::string(RobotParams::kNames[j]), 8);
  out << "\n";
  for (int i = 0; i < kP; ++i) {
    out << Pad(std::string(RobotParams::kNames[i]), 8);
    for (int j = 0; j < kP; ++j) {
      const double c = uncertainty.correlation(i, j);
      out << Pad(std::isfinite(c) ? Fixed(c, 3) : "-", 8);
    }
    out << "\n";
  }
  for (const auto& n : notes) out << "note: " << n << "\n";
  return out.str();
}

}  // namespace phri::identification
