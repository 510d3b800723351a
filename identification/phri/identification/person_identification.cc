#include "phri/identification/person_identification.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "internal/ceres_interruption.h"
#include "phri/model/robot_dynamics.h"
#include "phri/sim/person.h"
#include "phri/util/text.h"

namespace phri {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kStillMovingSpeed = 0.05;  // [m/s] a log ending faster did not end at a stop
constexpr double kStopBeyond = 100.0;       // [m] where the route of such a log is put to end

// r(p) → residuals; false when p is outside the model's domain.
using ResidualFunction = std::function<bool(const double* p, double* r)>;

// Ceres cost over one parameter block, numeric central differences (few parameters; the force
// model has a clamp and discrete waypoint decisions, so there is no analytic Jacobian to write).
struct NumericResidual {
  ResidualFunction function;
  bool operator()(double const* const* parameters, double* residuals) const {
    return function(parameters[0], residuals);
  }
};

struct FitResult {
  bool converged = false;
  std::string termination;
  std::string message;
  int iterations = 0;
};

FitResult Minimise(const ResidualFunction& f, int num_residuals, std::vector<double>* p,
                   const std::vector<double>& lower, const std::vector<double>& upper,
                   int max_iterations, const FitInterruption& interruption) {
  const int n = static_cast<int>(p->size());
  auto* cost = new ceres::DynamicNumericDiffCostFunction<NumericResidual, ceres::CENTRAL>(
      new NumericResidual{f});
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(num_residuals);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, p->data());
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(lower[i])) problem.SetParameterLowerBound(p->data(), i, lower[i]);
    if (std::isfinite(upper[i])) problem.SetParameterUpperBound(p->data(), i, upper[i]);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-10;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-10;
  options.logging_type = ceres::SILENT;
  FitInterruptionCallback interruption_callback(interruption);
  options.callbacks.push_back(&interruption_callback);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ThrowIfInterrupted(interruption, "person identification");
  FitResult result;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  result.message = summary.message;
  result.iterations = static_cast<int>(summary.iterations.size());
  return result;
}

// Central-difference Jacobian at p (the same differences Ceres uses), for the uncertainty.
bool NumericJacobian(const ResidualFunction& f, int num_residuals, const std::vector<double>& p,
                     Eigen::MatrixXd* jacobian) {
  const int n = static_cast<int>(p.size());
  jacobian->resize(num_residuals, n);
  std::vector<double> q = p;
  Eigen::VectorXd plus(num_residuals), minus(num_residuals);
  for (int i = 0; i < n; ++i) {
    const double h = 1e-6 * std::max(std::abs(p[i]), 1e-3);
    q[i] = p[i] + h;
    if (!f(q.data(), plus.data())) return false;
    q[i] = p[i] - h;
    if (!f(q.data(), minus.data())) return false;
    q[i] = p[i];
    jacobian->col(i) = (plus - minus) / (2.0 * h);
  }
  return true;
}

double FitPercent(const std::vector<double>& y, const std::vector<double>& y_hat, size_t first) {
  double mean = 0.0;
  const size_t n = y.size() - first;
  for (size_t k = first; k < y.size(); ++k) mean += y[k];
  mean /= static_cast<double>(n);
  double e2 = 0.0, d2 = 0.0;
  for (size_t k = first; k < y.size(); ++k) {
    e2 += (y[k] - y_hat[k]) * (y[k] - y_hat[k]);
    d2 += (y[k] - mean) * (y[k] - mean);
  }
  return d2 > 0.0 ? 100.0 * (1.0 - std::sqrt(e2 / d2)) : kNaN;
}

nlohmann::ordered_json Number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

// ---------------------------------------------------------------------------------------------
// Apparent admittance

// Free run of u_k = a u_{k−1} + b w_{k−d} from u_0 = y_0 (w before the log: w_0).
void AdmittanceFreeRun(double a, double b, int d, const std::vector<double>& w, double y0,
                       std::vector<double>* y_hat) {
  const size_t n = w.size();
  y_hat->assign(n, y0);
  for (size_t k = 1; k < n; ++k) {
    const long j = static_cast<long>(k) - d;
    (*y_hat)[k] = a * (*y_hat)[k - 1] + b * w[static_cast<size_t>(std::max(0L, j))];
  }
}

}  // namespace

bool ApparentAdmittanceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "ApparentAdmittanceOptions: " + m;
    return false;
  };
  if (!(force_scale > 0.0) || !std::isfinite(force_scale)) return fail("force_scale must be > 0");
  if (max_delay_samples < 0 || max_delay_samples > 50) {
    return fail("max_delay_samples must be in 0..50");
  }
  if (max_num_iterations <= 0) return fail("max_num_iterations must be > 0");
  return true;
}

ApparentAdmittance FitApparentAdmittance(const std::vector<double>& t,
                                         const std::vector<double>& force,
                                         const std::vector<double>& angle,
                                         const std::vector<double>& velocity,
                                         const ApparentAdmittanceOptions& options) {
  ApparentAdmittance best;
  std::string error;
  if (!options.IsValid(&error)) {
    best.message = error;
    return best;
  }
  const size_t n = t.size();
  if (force.size() != n || angle.size() != n || velocity.size() != n) {
    best.message = "signals of different lengths";
    return best;
  }
  const int max_delay = options.max_delay_samples;
  if (n < static_cast<size_t>(max_delay) + 10) {
    best.message = "too few samples (" + std::to_string(n) + ")";
    return best;
  }
  // Eq. 1 is discretised at one sample time: the log must be uniform.
  const double T = (t.back() - t.front()) / static_cast<double>(n - 1);
  for (size_t k = 1; k < n; ++k) {
    if (std::abs(t[k] - t[k - 1] - T) > 0.01 * T) {
      best.message = "time not uniform (row " + std::to_string(k) + ": step " +
                     std::to_string(t[k] - t[k - 1]) + " s against " + std::to_string(T) +
                     " s); the discrete admittance needs one sample time";
      return best;
    }
  }
  std::vector<double> w(n);
  for (size_t k = 0; k < n; ++k) w[k] = force[k] * std::cos(angle[k]);

  double best_sse = kInf;
  std::vector<double> y_hat;
  for (int d = 0; d <= max_delay; ++d) {
    // Equation error (ARX) start: least squares of y_k on (y_{k−1}, w_{k−d}).
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    for (size_t k = static_cast<size_t>(std::max(1, d)); k < n; ++k) {
      const Eigen::Vector2d phi(velocity[k - 1], w[k - d]);
      normal += phi * phi.transpose();
      rhs += phi * velocity[k];
    }
    Eigen::Vector2d ab = normal.ldlt().solve(rhs);
    if (!(ab[0] > 0.0 && ab[0] < 1.0 && ab[1] > 0.0)) {
      ab = Eigen::Vector2d(0.5, 0.5 / options.force_scale);  // a neutral start
    }
    std::vector<double> p = {ab[0], ab[1]};
    const int num_residuals = static_cast<int>(n) - 1;
    const ResidualFunction residual = [&, d](const double* q, double* r) {
      std::vector<double> sim;
      AdmittanceFreeRun(q[0], q[1], d, w, velocity[0], &sim);
      for (size_t k = 1; k < n; ++k) r[k - 1] = sim[k] - velocity[k];
      return true;
    };
    const FitResult fit = Minimise(residual, num_residuals, &p, {1e-9, 1e-12}, {1.0 - 1e-12, kInf},
                                   options.max_num_iterations, FitInterruption{});
    AdmittanceFreeRun(p[0], p[1], d, w, velocity[0], &y_hat);
    double sse = 0.0;
    for (size_t k = 1; k < n; ++k) sse += (y_hat[k] - velocity[k]) * (y_hat[k] - velocity[k]);
    if (!(sse < best_sse)) continue;
    best_sse = sse;
    ApparentAdmittance result;
    result.delay_samples = d;
    result.sample_time_s = T;
    result.force_scale = options.force_scale;
    result.num_samples = num_residuals;
    const double a = p[0], b = p[1], s = options.force_scale;
    result.damping = (1.0 - a) / (b * s);
    result.mass = -result.damping * T / std::log(a);
    result.time_constant_s = result.mass / result.damping;
    result.rms_error = std::sqrt(sse / num_residuals);
    result.fit_percent = FitPercent(velocity, y_hat, 1);
    Eigen::MatrixXd J;
    if (NumericJacobian(residual, num_residuals, p, &J) && num_residuals > 2) {
      const double s2 = sse / (num_residuals - 2);
      const Eigen::Matrix2d cov = s2 * (J.transpose() * J).inverse();
      // Delta method through D = (1 − a)/(b s), M = −D T / ln a.
      const double la = std::log(a);
      const double dD_da = -1.0 / (b * s), dD_db = -(1.0 - a) / (b * b * s);
      const double dM_da = -T * (dD_da * la - result.damping / a) / (la * la);
      const double dM_db = -T * dD_db / la;
      Eigen::Matrix2d G;
      G << dM_da, dM_db, dD_da, dD_db;
      const Eigen::Matrix2d cov_md = G * cov * G.transpose();
      result.mass_std = std::sqrt(std::max(0.0, cov_md(0, 0)));
      result.damping_std = std::sqrt(std::max(0.0, cov_md(1, 1)));
    }
    result.ok = std::isfinite(result.mass) && std::isfinite(result.damping);
    if (!result.ok) result.message = "the fitted response is not a first-order lag";
    if (!fit.converged && result.ok) result.message = "Ceres: " + fit.message;
    best = result;
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// The person

const char* PersonParameterName(int index) {
  static constexpr const char* kNames[kNumPersonParameters] = {
      "speed_gain",        "feedforward", "reaction_time", "preferred_speed",
      "acceleration_time", "start_time",  "push_strength", "pull_strength"};
  return index >= 0 && index < kNumPersonParameters ? kNames[index] : "?";
}

PersonLog PersonLogFromDataset(const Dataset& dataset, const std::string& force_column) {
  PersonLog log;
  log.source = dataset.source;
  log.t = dataset.t;
  auto need = [&](const std::string& name) -> const std::vector<double>& {
    if (!dataset.Has(name)) {
      std::string have;
      for (const auto& [key, values] : dataset.signals) have += (have.empty() ? "" : ", ") + key;
      throw std::runtime_error(dataset.source + ": signal '" + name +
                               "' missing (the person fit needs t, u, x, y, psi, bar_angle and a "
                               "force; the log has: " +
                               have + ")");
    }
    return dataset.Get(name);
  };
  log.u = need("u");
  log.x = need("x");
  log.y = need("y");
  log.psi = need("psi");
  log.bar_angle = need("bar_angle");
  if (!force_column.empty()) {
    log.force = need(force_column);
    log.notes.push_back("person force: column '" + force_column + "' (--force-column)");
  } else if (dataset.Has("f_human")) {
    log.force = dataset.Get("f_human");
    log.notes.push_back(
        "person force: column 'f_human' (a phri simulate log: the force before the sensor "
        "filter)");
  } else if (dataset.Has("f_h")) {
    log.force = dataset.Get("f_h");
    log.notes.push_back("person force: column 'f_h'");
  } else if (dataset.Has("f_push") && dataset.Has("f_pull")) {
    const auto& push = dataset.Get("f_push");
    const auto& pull = dataset.Get("f_pull");
    log.force.resize(push.size());
    for (size_t k = 0; k < push.size(); ++k) log.force[k] = push[k] - pull[k];
    log.notes.push_back("person force: f_push - f_pull");
  } else {
    need("f_h");  // throws, naming the alternatives' first
  }
  if (dataset.Has("u_vifh") && dataset.Has("theta_err") && dataset.Has("f_h")) {
    log.u_vifh = dataset.Get("u_vifh");
    log.admittance_angle = dataset.Get("theta_err");
    log.admittance_force = dataset.Get("f_h");
    log.notes.push_back(
        "admittance output: u_vifh from f_h cos theta_err (the controller's own signals)");
  }
  if (log.size() < 20) {
    throw std::runtime_error(dataset.source + ": " + std::to_string(log.size()) +
                             " samples; the person fit needs at least 20");
  }
  return log;
}

sim::Scenario RouteFromLog(const PersonLog& log, double spacing) {
  sim::Scenario scenario;
  scenario.name = "route_from_log";
  scenario.source = log.source;
  scenario.start = Pose2{log.x.front(), log.y.front(), log.psi.front()};
  double along = 0.0;
  const size_t n = log.size();
  for (size_t k = 1; k < n; ++k) {
    along += std::hypot(log.x[k] - log.x[k - 1], log.y[k] - log.y[k - 1]);
    if (along >= spacing && k + 1 < n) {
      scenario.route.push_back(sim::Waypoint{{log.x[k], log.y[k]}, false, 0.0});
      along = 0.0;
    }
  }
  // The last waypoint: where the log ends (drop a previous one too close to it).
  const world::Point end{log.x.back(), log.y.back()};
  if (!scenario.route.empty() && world::Norm(scenario.route.back().point - end) < 0.5 * spacing) {
    scenario.route.pop_back();
  }
  // A log that ends with the robot still moving did not see the person stop: put the last
  // waypoint far ahead, so that the model does not stop them at the end of the log either.
  if (std::abs(log.u.back()) > kStillMovingSpeed) {
    const double psi = log.psi.back();
    const double ahead = log.u.back() > 0.0 ? kStopBeyond : -kStopBeyond;
    scenario.route.push_back(sim::Waypoint{end, false, 0.0});
    scenario.route.push_back(
        sim::Waypoint{{end.x + ahead * std::cos(psi), end.y + ahead * std::sin(psi)}, false, 0.0});
  } else {
    scenario.route.push_back(sim::Waypoint{end, false, 0.0});
  }
  scenario.duration = log.t.back() - log.t.front() + 1.0;
  return scenario;
}

std::vector<double> SimulatePersonForce(const PersonLog& log, const sim::OperatorProfile& profile,
                                        const sim::Scenario& scenario, double initial_force,
                                        int substeps, int* push_clamped, int* pull_clamped) {
  const size_t n = log.size();
  std::vector<double> force(n, initial_force);
  sim::SimulatedPerson person(profile, scenario);
  int push_count = 0, pull_count = 0;
  double f = initial_force;
  for (size_t k = 0; k + 1 < n; ++k) {
    force[k] = f;
    const double t0 = log.t[k], dt = log.t[k + 1] - log.t[k];
    const Pose2 p0{log.x[k], log.y[k], log.psi[k]};
    person.Sample(t0, dt, p0, log.u[k]);  // the discrete decisions, at the sample (as simulated)
    double target = 0.0, bar_target = 0.0;
    person.Targets(t0, p0, log.u[k], &target, &bar_target);
    if (target >= profile.push_strength) ++push_count;
    if (target <= -profile.pull_strength) ++pull_count;
    // RK4 through the interval, pose and u_R interpolated linearly; enough steps for the lag.
    const int steps =
        std::max(substeps, static_cast<int>(std::ceil(dt / (0.5 * profile.reaction_time))));
    const double h = dt / steps;
    const double dpsi = WrapAngle(log.psi[k + 1] - log.psi[k]);
    auto rate = [&](double s, double f_h) {
      const double frac = s / dt;
      const Pose2 pose{log.x[k] + frac * (log.x[k + 1] - log.x[k]),
                       log.y[k] + frac * (log.y[k + 1] - log.y[k]), log.psi[k] + frac * dpsi};
      const double u = log.u[k] + frac * (log.u[k + 1] - log.u[k]);
      double f_rate = 0.0, bar_rate = 0.0;
      person.Rates(t0 + s, pose, u, f_h, 0.0, &f_rate, &bar_rate);
      return f_rate;
    };
    for (int i = 0; i < steps; ++i) {
      const double s = i * h;
      const double k1 = rate(s, f);
      const double k2 = rate(s + 0.5 * h, f + 0.5 * h * k1);
      const double k3 = rate(s + 0.5 * h, f + 0.5 * h * k2);
      const double k4 = rate(s + h, f + h * k3);
      f += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  force[n - 1] = f;
  if (push_clamped) *push_clamped = push_count;
  if (pull_clamped) *pull_clamped = pull_count;
  return force;
}

bool PersonIdentificationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "PersonIdentificationOptions: " + m;
    return false;
  };
  std::string why;
  if (!initial.IsValid(&why)) return fail(why);
  if (scenario && scenario->route.empty()) return fail("the scenario has no route");
  if (substeps < 1) return fail("substeps must be >= 1");
  if (max_num_iterations <= 0) return fail("max_num_iterations must be > 0");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) return fail("rank_tolerance in (0, 1)");
  if (min_saturated_samples < 1) return fail("min_saturated_samples must be >= 1");
  if (min_stop_samples < 0) return fail("min_stop_samples must be >= 0");
  if (!admittance.IsValid(&why)) return fail(why);
  return true;
}

bool PersonIdentificationOptions::ParseFixed(const std::string& spec,
                                             std::array<bool, kNumPersonParameters>* fixed,
                                             std::string* error) {
  std::array<bool, kNumPersonParameters> result = *fixed;
  for (const std::string& item : SplitList(spec)) {
    int found = -1;
    for (int i = 0; i < kNumPersonParameters; ++i) {
      if (item == PersonParameterName(i)) found = i;
    }
    if (found < 0) {
      if (error) {
        *error = "unknown parameter '" + item + "' (expected one of:";
        for (int i = 0; i < kNumPersonParameters; ++i)
          *error += std::string(" ") + PersonParameterName(i);
        *error += ")";
      }
      return false;
    }
    result[found] = true;
  }
  *fixed = result;
  return true;
}

namespace {

using ParameterArray = std::array<double, kNumPersonParameters>;

ParameterArray ToArray(const sim::OperatorProfile& p, double start_time) {
  ParameterArray x{};
  x[kSpeedGain] = p.speed_gain;
  x[kFeedforward] = p.feedforward;
  x[kReactionTime] = p.reaction_time;
  x[kPreferredSpeed] = p.preferred_speed;
  x[kAccelerationTime] = p.acceleration_time;
  x[kStartTime] = start_time;
  x[kPushStrength] = p.push_strength;
  x[kPullStrength] = p.pull_strength;
  return x;
}

void FromArray(const ParameterArray& x, sim::OperatorProfile* p, sim::Scenario* scenario) {
  p->speed_gain = x[kSpeedGain];
  p->feedforward = x[kFeedforward];
  p->reaction_time = x[kReactionTime];
  p->preferred_speed = x[kPreferredSpeed];
  p->acceleration_time = x[kAccelerationTime];
  scenario->person_start_time = x[kStartTime];
  p->push_strength = x[kPushStrength];
  p->pull_strength = x[kPullStrength];
}

}  // namespace

PersonIdentificationSummary IdentifyPerson(const PersonLog& log,
                                           const PersonIdentificationOptions& options) {
  PersonIdentificationSummary s;
  s.profile = options.initial;
  std::string error;
  if (!options.IsValid(&error)) {
    s.termination = "invalid_input";
    s.message = error;
    return s;
  }
  const size_t n = log.size();
  for (const auto* v : {&log.x, &log.y, &log.psi, &log.u, &log.force, &log.bar_angle}) {
    if (v->size() != n) {
      s.termination = "invalid_input";
      s.message = log.source + ": signals of different lengths";
      return s;
    }
  }
  if (n < 20) {
    s.termination = "invalid_input";
    s.message = log.source + ": too few samples for the person fit (" + std::to_string(n) + ")";
    return s;
  }

  // The admittances first: they need nothing of the person model.
  if (!log.u_vifh.empty()) {
    s.admittance_output = FitApparentAdmittance(log.t, log.admittance_force, log.admittance_angle,
                                                log.u_vifh, options.admittance);
    s.admittance_output->output = "u_vifh";
  }
  s.admittance_velocity =
      FitApparentAdmittance(log.t, log.force, log.bar_angle, log.u, options.admittance);
  s.admittance_velocity.output = "u";
  if (s.admittance_velocity.ok && s.admittance_velocity.fit_percent < 50.0) {
    s.notes.push_back(
        "the robot's velocity is poorly explained by an admittance from the person's force (fit " +
        std::to_string(static_cast<int>(std::round(s.admittance_velocity.fit_percent))) +
        " %): obstacles (eq. 4-5) or limits held the robot back; the apparent admittance is "
        "meaningful on a free-space segment (--segment)");
  }

  // Observed extremes, the start values of the strengths.
  double max_push = 0.0, max_pull = 0.0, max_abs = 0.0;
  for (double f : log.force) {
    max_push = std::max(max_push, f);
    max_pull = std::max(max_pull, -f);
    max_abs = std::max(max_abs, std::abs(f));
  }
  s.max_push_observed = max_push;
  s.max_pull_observed = max_pull;
  s.num_samples = static_cast<int>(n) - 1;

  sim::Scenario scenario = options.scenario ? *options.scenario : RouteFromLog(log);
  const bool start_free = options.start_time_free.value_or(!options.scenario.has_value());
  if (!options.scenario) {
    // Start time from the first clear force, less the slow beginning of the minimum-jerk ramp.
    const double threshold = std::max(0.05 * max_abs, 1.0);
    double first = log.t.front();
    for (size_t k = 0; k < n; ++k) {
      if (std::abs(log.force[k]) > threshold) {
        first = log.t[k];
        break;
      }
    }
    scenario.person_start_time =
        std::max(log.t.front() - 5.0, first - 0.25 * options.initial.acceleration_time);
  }

  sim::OperatorProfile start = options.initial;
  start.push_strength = std::max(max_push, 1.0);
  start.pull_strength = std::max(max_pull, 1.0);
  const ParameterArray x0 = ToArray(start, scenario.person_start_time);
  s.initial_value = x0;

  ParameterArray lower{}, upper{};
  lower[kSpeedGain] = 0.0, upper[kSpeedGain] = 1e4;
  lower[kFeedforward] = 0.0, upper[kFeedforward] = 1e4;
  lower[kReactionTime] = 0.02, upper[kReactionTime] = 5.0;
  lower[kPreferredSpeed] = 0.02, upper[kPreferredSpeed] = 5.0;
  lower[kAccelerationTime] = 0.1, upper[kAccelerationTime] = 60.0;
  lower[kStartTime] = log.t.front() - 5.0, upper[kStartTime] = log.t.back();
  lower[kPushStrength] = 1.0, upper[kPushStrength] = 1e4;
  lower[kPullStrength] = 0.0, upper[kPullStrength] = 1e4;

  std::array<bool, kNumPersonParameters> fixed = options.fixed;
  fixed[kStartTime] = fixed[kStartTime] || !start_free;
  const int num_residuals = static_cast<int>(n) - 1;
  const double f0 = log.force.front();

  ParameterArray base = x0;  // values of the fixed parameters, start of the free ones
  std::vector<int> free;
  auto expand = [&](const double* q) {
    ParameterArray x = base;
    for (size_t j = 0; j < free.size(); ++j) x[free[j]] = q[j];
    return x;
  };
  const ResidualFunction residual = [&](const double* q, double* r) {
    sim::OperatorProfile profile = options.initial;
    sim::Scenario route = scenario;
    FromArray(expand(q), &profile, &route);
    if (!profile.IsValid()) return false;
    const std::vector<double> f = SimulatePersonForce(log, profile, route, f0, options.substeps);
    for (size_t k = 1; k < n; ++k) {
      r[k - 1] = f[k] - log.force[k];
      if (!std::isfinite(r[k - 1])) return false;
    }
    return true;
  };
  std::vector<double> q;
  auto fit_free = [&]() {
    free.clear();
    for (int i = 0; i < kNumPersonParameters; ++i) {
      if (!fixed[i]) free.push_back(i);
    }
    const int num_free = static_cast<int>(free.size());
    q.assign(num_free, 0.0);
    std::vector<double> lo(num_free), hi(num_free);
    for (int j = 0; j < num_free; ++j) {
      q[j] = base[free[j]];
      lo[j] = lower[free[j]];
      hi[j] = upper[free[j]];
    }
    FitResult fit;
    if (num_free > 0) {
      fit = Minimise(residual, num_residuals, &q, lo, hi, options.max_num_iterations,
                     options.interruption);
    } else {
      fit.converged = true;
      fit.termination = "NO_FREE_PARAMETERS";
    }
    return fit;
  };
  auto cost_of = [&](const std::vector<double>& point) {
    std::vector<double> r(num_residuals);
    if (!residual(point.data(), r.data())) return kInf;
    double sum = 0.0;
    for (double v : r) sum += v * v;
    return sum;
  };
  // Starts, the best kept: (a) directly, the strengths at the observed extremes; (b) first
  // without the clamp, then with it. From a start far from the person, (a)'s clamp is active
  // almost everywhere and flattens the cost in every other parameter; (b) suffers when the person
  // pushed at full strength for long (the unclamped stage bends the gains to explain the
  // plateau).
  int iterations = 0;
  FitResult fit = fit_free();
  iterations += fit.iterations;
  // Runs another start (`run` sets base/fixed up and fits) and keeps it only if it ends lower.
  auto keep_better = [&](const std::function<FitResult()>& run) {
    const std::vector<double> q_best = q;
    const ParameterArray base_best = base;
    const std::vector<int> free_best = free;
    const double cost_best = cost_of(q);
    const FitResult other = run();
    iterations += other.iterations;
    if (cost_of(q) < cost_best) {
      fit = other;
    } else {
      q = q_best;
      base = base_best;
      free = free_best;
    }
  };
  keep_better([&] {  // (b)
    const auto user_fixed = fixed;
    fixed[kPushStrength] = fixed[kPullStrength] = true;
    if (!user_fixed[kPushStrength]) base[kPushStrength] = upper[kPushStrength];
    if (!user_fixed[kPullStrength]) base[kPullStrength] = upper[kPullStrength];
    iterations += fit_free().iterations;
    base = expand(q.data());
    fixed = user_fixed;
    base[kPushStrength] = x0[kPushStrength];
    base[kPullStrength] = x0[kPullStrength];
    return fit_free();
  });
  // Two more starts, the gain and the reaction time moved the two ways they trade off (a slower
  // person with a larger gain looks alike for a while): from a start on the wrong side the fit
  // can stop in a local minimum (an elderly log, seed 2, from the healthy profile: force fit
  // 95.6 % at speed_gain 26, reaction time 0.02 s, against 99.97 % at the truth 80, 0.25 s).
  for (const std::pair<double, double>& factors : {std::pair{0.5, 2.0}, std::pair{2.0, 0.5}}) {
    const double gain_factor = factors.first, lag_factor = factors.second;
    keep_better([&] {
      base = x0;
      if (!fixed[kSpeedGain]) {
        base[kSpeedGain] =
            std::clamp(x0[kSpeedGain] * gain_factor, lower[kSpeedGain], upper[kSpeedGain]);
      }
      if (!fixed[kReactionTime]) {
        base[kReactionTime] =
            std::clamp(x0[kReactionTime] * lag_factor, lower[kReactionTime], upper[kReactionTime]);
      }
      return fit_free();
    });
  }

  // Feedforward and preferred speed enter the force as (feedforward + speed_gain)·preferred_speed
  // wherever the wanted speed is the start ramp or the full speed; only the stop, whose distance
  // D_stop = v T_a / 1.875 scales with the preferred speed alone, separates them. A log without
  // the stop determines the product only: hold feedforward at its start value and fit again.
  {
    ParameterArray x = expand(q.data());
    sim::OperatorProfile profile = options.initial;
    sim::Scenario route = scenario;
    FromArray(x, &profile, &route);
    sim::SimulatedPerson person(profile, route);
    const double stop_distance = profile.preferred_speed * profile.acceleration_time / 1.875;
    for (size_t k = 0; k < n; ++k) {
      const Pose2 pose{log.x[k], log.y[k], log.psi[k]};
      const double dt = k + 1 < n ? log.t[k + 1] - log.t[k] : log.t[k] - log.t[k - 1];
      person.Sample(log.t[k], dt, pose, log.u[k]);
      if (log.t[k] > route.person_start_time &&
          sim::MinimumJerkStopFactor(person.RemainingDistance(pose) / stop_distance) < 0.9) {
        ++s.stop_samples;
      }
    }
    if (!fixed[kFeedforward] && !fixed[kPreferredSpeed] &&
        s.stop_samples < options.min_stop_samples) {
      const double product = (x[kFeedforward] + x[kSpeedGain]) * x[kPreferredSpeed];
      base = x;
      base[kFeedforward] = x0[kFeedforward];
      base[kPreferredSpeed] = std::clamp(product / (x0[kFeedforward] + x[kSpeedGain]),
                                         lower[kPreferredSpeed], upper[kPreferredSpeed]);
      fixed[kFeedforward] = true;
      s.feedforward_held = true;
      std::ostringstream note;
      note << "feedforward held at its start value " << x0[kFeedforward]
           << " N s/m: the log does not include the person's stop (" << s.stop_samples
           << " samples), where alone feedforward and preferred_speed separate; the log "
              "determines (feedforward + speed_gain) * preferred_speed, reported as wanted_push";
      s.notes.push_back(note.str());
      fit = fit_free();
      iterations += fit.iterations;
    }
  }
  for (int i = 0; i < kNumPersonParameters; ++i) s.estimated[i] = !fixed[i];
  const int num_free = static_cast<int>(free.size());
  s.termination = fit.termination;
  s.message = fit.message;
  s.iterations = iterations;

  ParameterArray x = expand(q.data());
  FromArray(x, &s.profile, &scenario);
  s.simulated_force = SimulatePersonForce(log, s.profile, scenario, f0, options.substeps,
                                          &s.push_saturated_samples, &s.pull_saturated_samples);
  double sse = 0.0;
  for (size_t k = 1; k < n; ++k) {
    sse += (s.simulated_force[k] - log.force[k]) * (s.simulated_force[k] - log.force[k]);
  }
  s.force_rms_residual = std::sqrt(sse / num_residuals);
  s.force_fit_percent = FitPercent(log.force, s.simulated_force, 1);

  // Strength: determined only where the clamp was active. Otherwise report the smallest strength
  // consistent with the fit (the model's largest unclamped target), a lower bound.
  auto strength_bound = [&](bool push) {
    sim::OperatorProfile unclamped = s.profile;
    unclamped.push_strength = kInf;
    unclamped.pull_strength = kInf;
    sim::SimulatedPerson person(unclamped, scenario);
    double extreme = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const Pose2 pose{log.x[k], log.y[k], log.psi[k]};
      const double dt = k + 1 < n ? log.t[k + 1] - log.t[k] : log.t[k] - log.t[k - 1];
      person.Sample(log.t[k], dt, pose, log.u[k]);
      double target = 0.0, bar = 0.0;
      person.Targets(log.t[k], pose, log.u[k], &target, &bar);
      extreme = std::max(extreme, push ? target : -target);
    }
    return extreme;
  };
  const bool push_identified =
      s.estimated[kPushStrength] && s.push_saturated_samples >= options.min_saturated_samples;
  const bool pull_identified =
      s.estimated[kPullStrength] && s.pull_saturated_samples >= options.min_saturated_samples;
  if (s.estimated[kPushStrength] && !push_identified) {
    x[kPushStrength] = std::max({strength_bound(true), max_push, 1.0});
    std::ostringstream note;
    note << "push_strength not identifiable: the person never pushed at full strength (clamp "
            "active on "
         << s.push_saturated_samples << " samples); reported as the lower bound "
         << x[kPushStrength] << " N (largest push observed " << max_push << " N)";
    s.notes.push_back(note.str());
  }
  if (s.estimated[kPullStrength] && !pull_identified) {
    x[kPullStrength] = std::max(strength_bound(false), max_pull);
    std::ostringstream note;
    note << "pull_strength not identifiable: the person never pulled at full strength (clamp "
            "active on "
         << s.pull_saturated_samples << " samples); reported as the lower bound "
         << x[kPullStrength] << " N (largest pull observed " << max_pull << " N)";
    s.notes.push_back(note.str());
  }
  s.value = x;
  FromArray(x, &s.profile, &scenario);
  s.person_start_time = x[kStartTime];
  s.profile.force_noise_std = s.force_rms_residual;

  // Uncertainty: whitened by the residual variance, over the columns the data determine.
  s.stddev.fill(kNaN);
  s.correlation = Eigen::MatrixXd::Constant(kNumPersonParameters, kNumPersonParameters, kNaN);
  s.covariance = s.correlation;
  Eigen::MatrixXd J;
  std::vector<int> candidates;  // indices into `free`
  for (int j = 0; j < num_free; ++j) {
    const int i = free[j];
    if (i == kPushStrength && !push_identified) continue;
    if (i == kPullStrength && !pull_identified) continue;
    candidates.push_back(j);
  }
  if (num_free > 0 && NumericJacobian(residual, num_residuals, q, &J)) {
    const int m = static_cast<int>(candidates.size());
    Eigen::MatrixXd Jc(num_residuals, m);
    Eigen::VectorXd norms(m);
    for (int c = 0; c < m; ++c) {
      norms[c] = J.col(candidates[c]).norm();
      Jc.col(c) = norms[c] > 0.0 ? Eigen::VectorXd(J.col(candidates[c]) / norms[c])
                                 : Eigen::VectorXd::Zero(num_residuals);
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jc, Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    const double largest = m > 0 ? sv[0] : 0.0;
    std::vector<bool> ok(m, true);
    for (int c = 0; c < m; ++c) {
      if (sv[c] > options.rank_tolerance * largest) continue;
      // A null direction: the parameters with a large share in it are not determined.
      for (int r = 0; r < m; ++r) {
        if (std::abs(svd.matrixV()(r, c)) > 0.1) ok[r] = false;
      }
    }
    for (int c = 0; c < m; ++c) {
      if (!(norms[c] > 0.0)) ok[c] = false;
    }
    s.condition_number = m > 0 && sv[m - 1] > 0.0 ? largest / sv[m - 1] : kInf;
    std::vector<int> use;
    for (int c = 0; c < m; ++c) {
      if (ok[c]) use.push_back(c);
    }
    const int p = static_cast<int>(use.size());
    if (p > 0 && num_residuals > p) {
      Eigen::MatrixXd Ju(num_residuals, p);
      for (int c = 0; c < p; ++c) Ju.col(c) = J.col(candidates[use[c]]);
      const double s2 = sse / (num_residuals - p);
      const Eigen::MatrixXd cov = s2 * (Ju.transpose() * Ju).inverse();
      for (int a = 0; a < p; ++a) {
        for (int b = 0; b < p; ++b) {
          s.covariance(free[candidates[use[a]]], free[candidates[use[b]]]) = cov(a, b);
        }
      }
      for (int a = 0; a < p; ++a) {
        const int ia = free[candidates[use[a]]];
        s.stddev[ia] = std::sqrt(std::max(0.0, cov(a, a)));
        s.identifiable[ia] = true;
        for (int b = 0; b < p; ++b) {
          const int ib = free[candidates[use[b]]];
          s.correlation(ia, ib) = cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));
        }
      }
    }
  }
  for (int i = 0; i < kNumPersonParameters; ++i) {
    if (s.estimated[i] && !s.identifiable[i]) s.not_identifiable.push_back(PersonParameterName(i));
  }
  // The combination the log always determines, with its σ by the delta method over the
  // identified parameters (a fixed one contributes nothing).
  s.wanted_push = (s.value[kFeedforward] + s.value[kSpeedGain]) * s.value[kPreferredSpeed];
  {
    std::array<double, kNumPersonParameters> g{};
    g[kFeedforward] = s.value[kPreferredSpeed];
    g[kSpeedGain] = s.value[kPreferredSpeed];
    g[kPreferredSpeed] = s.value[kFeedforward] + s.value[kSpeedGain];
    double variance = 0.0;
    bool determined = s.identifiable[kPreferredSpeed] && s.identifiable[kSpeedGain];
    for (int a = 0; a < kNumPersonParameters; ++a) {
      for (int b = 0; b < kNumPersonParameters; ++b) {
        if (!s.identifiable[a] || !s.identifiable[b] || g[a] == 0.0 || g[b] == 0.0) continue;
        variance += g[a] * s.covariance(a, b) * g[b];
      }
    }
    s.wanted_push_std = determined ? std::sqrt(std::max(0.0, variance)) : kNaN;
  }
  if (s.identifiable[kFeedforward] && s.identifiable[kPreferredSpeed] &&
      std::abs(s.correlation(kFeedforward, kPreferredSpeed)) > 0.99) {
    std::ostringstream note;
    note << "feedforward and preferred_speed are " << std::fixed << std::setprecision(1)
         << 100.0 * std::abs(s.correlation(kFeedforward, kPreferredSpeed))
         << " % correlated: only a short stop in the log separates them (see their std)";
    s.notes.push_back(note.str());
  }
  for (int i : {kSpeedGain, kFeedforward, kReactionTime, kPreferredSpeed, kAccelerationTime}) {
    if (s.estimated[i] && !s.identifiable[i]) {
      s.notes.push_back(std::string(PersonParameterName(i)) +
                        " not identifiable from this log (its effect is confounded with the "
                        "others or absent); value left at the fit's end point");
    }
  }
  s.success = fit.converged && std::isfinite(s.force_rms_residual);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Reports

namespace {

nlohmann::ordered_json AdmittanceJson(const ApparentAdmittance& a) {
  const double scale = a.force_scale;
  nlohmann::ordered_json j;
  j["ok"] = a.ok;
  j["message"] = a.message;
  j["output"] = a.output;
  j["mass"] = Number(a.mass);
  j["damping"] = Number(a.damping);
  j["mass_std"] = Number(a.mass_std);
  j["damping_std"] = Number(a.damping_std);
  j["mass_kg"] = Number(a.mass * scale);
  j["damping_ns_per_m"] = Number(a.damping * scale);
  j["time_constant_s"] = Number(a.time_constant_s);
  j["delay_samples"] = a.delay_samples;
  j["sample_time_s"] = Number(a.sample_time_s);
  j["fit_percent"] = Number(a.fit_percent);
  j["rms_error"] = Number(a.rms_error);
  j["num_samples"] = a.num_samples;
  return j;
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << v;
  return out.str();
}

std::string AdmittanceLine(const ApparentAdmittance& a, const std::string& what) {
  std::ostringstream out;
  out << "  " << std::left << std::setw(30) << what << std::right;
  if (!a.ok) {
    out << "not fitted: " << a.message << "\n";
    return out.str();
  }
  out << " M_h " << Fixed(a.mass, 4) << " ± " << Fixed(a.mass_std, 4) << "  D_h "
      << Fixed(a.damping, 4) << " ± " << Fixed(a.damping_std, 4) << "  M/D "
      << Fixed(a.time_constant_s, 3) << " s  delay " << a.delay_samples << "  fit "
      << Fixed(a.fit_percent, 2) << " %\n";
  return out.str();
}

}  // namespace

std::string PersonIdentificationSummary::BriefReport() const {
  std::ostringstream out;
  out << (success ? "person identified" : "person fit FAILED") << " (" << termination
      << "): speed_gain " << Fixed(value[kSpeedGain], 1) << " N s/m, feedforward "
      << Fixed(value[kFeedforward], 1) << " N s/m, reaction_time " << Fixed(value[kReactionTime], 3)
      << " s, preferred_speed " << Fixed(value[kPreferredSpeed], 3) << " m/s; force fit "
      << Fixed(force_fit_percent, 2) << " %";
  if (admittance_velocity.ok) {
    out << "; apparent admittance M_h " << Fixed(admittance_velocity.mass, 3) << ", D_h "
        << Fixed(admittance_velocity.damping, 3);
  }
  return out.str();
}

std::string PersonIdentificationSummary::FullReport() const {
  static constexpr const char* kUnits[kNumPersonParameters] = {"N s/m", "N s/m", "s", "m/s",
                                                               "s",     "s",     "N", "N"};
  std::ostringstream out;
  out << "Person (phri/sim/person.h), output-error fit of the force f_H: " << termination << ", "
      << iterations << " iterations, " << num_samples << " samples\n";
  out << "  parameter          unit    initial      value        std     status\n";
  for (int i = 0; i < kNumPersonParameters; ++i) {
    std::string status = !estimated[i] ? "fixed" : identifiable[i] ? "fitted" : "not identifiable";
    if ((i == kPushStrength || i == kPullStrength) && estimated[i] && !identifiable[i]) {
      status = "lower bound (never saturated)";
    }
    out << "  " << std::left << std::setw(18) << PersonParameterName(i) << " " << std::setw(6)
        << kUnits[i] << std::right << std::setw(10) << Fixed(initial_value[i], 4) << std::setw(11)
        << Fixed(value[i], 4) << std::setw(11) << Fixed(stddev[i], 4) << "     " << status << "\n";
  }
  out << "  force fit " << Fixed(force_fit_percent, 2) << " %, rms residual "
      << Fixed(force_rms_residual, 3) << " N, largest push " << Fixed(max_push_observed, 1)
      << " N, pull " << Fixed(max_pull_observed, 1) << " N, clamp active on "
      << push_saturated_samples << " (push) / " << pull_saturated_samples
      << " (pull) samples, condition number " << Fixed(condition_number, 1) << "\n";
  out << "  wanted push (feedforward + speed_gain) * preferred_speed " << Fixed(wanted_push, 2)
      << " ± " << Fixed(wanted_push_std, 2) << " N; stop in the log: " << stop_samples
      << " samples\n";
  for (const std::string& note : notes) out << "  note: " << note << "\n";
  out << "Apparent admittance (eq. 1, force scale as configured)\n";
  if (admittance_output) out << AdmittanceLine(*admittance_output, "f_h cos(theta_err) -> u_vifh");
  out << AdmittanceLine(admittance_velocity, "f_H cos(bar_angle) -> u_R");
  return out.str();
}

std::string PersonIdentificationSummary::ToJson() const {
  nlohmann::ordered_json j;
  j["success"] = success;
  j["termination"] = termination;
  j["message"] = message;
  j["iterations"] = iterations;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  nlohmann::ordered_json order = nlohmann::ordered_json::array();
  for (int i = 0; i < kNumPersonParameters; ++i) {
    order.push_back(PersonParameterName(i));
    nlohmann::ordered_json p;
    p["value"] = Number(value[i]);
    p["initial"] = Number(initial_value[i]);
    p["std"] = Number(stddev[i]);
    p["ci95"] = std::isfinite(stddev[i])
                    ? nlohmann::ordered_json::array(
                          {value[i] - 1.96 * stddev[i], value[i] + 1.96 * stddev[i]})
                    : nlohmann::ordered_json(nullptr);
    p["estimated"] = estimated[i];
    p["identifiable"] = identifiable[i];
    params[PersonParameterName(i)] = p;
  }
  j["parameters"] = params;
  j["parameter_order"] = order;
  nlohmann::ordered_json corr = nlohmann::ordered_json::array();
  for (int a = 0; a < correlation.rows(); ++a) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int b = 0; b < correlation.cols(); ++b) row.push_back(Number(correlation(a, b)));
    corr.push_back(row);
  }
  j["correlation"] = corr;
  j["condition_number"] = Number(condition_number);
  j["not_identifiable"] = not_identifiable;
  j["notes"] = notes;
  nlohmann::ordered_json force;
  force["fit_percent"] = Number(force_fit_percent);
  force["rms_residual_n"] = Number(force_rms_residual);
  force["max_push_observed_n"] = Number(max_push_observed);
  force["max_pull_observed_n"] = Number(max_pull_observed);
  force["push_saturated_samples"] = push_saturated_samples;
  force["pull_saturated_samples"] = pull_saturated_samples;
  force["num_samples"] = num_samples;
  j["force"] = force;
  j["person_start_time_s"] = Number(person_start_time);
  j["wanted_push_n"] = Number(wanted_push);
  j["wanted_push_std_n"] = Number(wanted_push_std);
  j["feedforward_held"] = feedforward_held;
  j["stop_samples"] = stop_samples;
  j["admittance_output"] =
      admittance_output ? AdmittanceJson(*admittance_output) : nlohmann::ordered_json();
  j["admittance_velocity"] = AdmittanceJson(admittance_velocity);
  return j.dump(2);
}

}  // namespace phri
