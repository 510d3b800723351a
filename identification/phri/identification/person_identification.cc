#include "phri/identification/person_identification.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "internal/fit_statistics.h"
#include "internal/least_squares.h"
#include "internal/uncertainty.h"
#include "phri/model/admittance.h"
#include "phri/model/robot_dynamics.h"
#include "phri/sim/person.h"
#include "phri/util/number_format.h"
#include "phri/util/text.h"

namespace phri::identification {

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

using FitResult = internal::LeastSquaresResult;

// The person's fits evaluate no ODE solver, so their cost is smooth to rounding: tolerances two
// orders tighter than the robot's.
internal::LeastSquaresOptions PersonSolverOptions(int max_num_iterations, bool progress,
                                                  const FitInterruption* interruption) {
  internal::LeastSquaresOptions solver;
  solver.max_num_iterations = max_num_iterations;
  solver.progress = progress;
  solver.function_tolerance = 1e-10;
  solver.gradient_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-10;
  solver.interruption = interruption;
  solver.what = "person identification";
  return solver;
}

// The explicit inverse of JᵀJ (CovarianceForm::kNormalEquations): the person's reports have
// always used it, and its few parameters are scaled well enough for it.
internal::UncertaintyOptions PersonUncertaintyOptions(
    double rank_tolerance = internal::UncertaintyOptions{}.rank_tolerance) {
  internal::UncertaintyOptions uncertainty;
  uncertainty.rank_tolerance = rank_tolerance;
  uncertainty.covariance = internal::CovarianceForm::kNormalEquations;
  return uncertainty;
}

FitResult Minimise(const ResidualFunction& f, int num_residuals, std::vector<double>* p,
                   const std::vector<double>& lower, const std::vector<double>& upper,
                   const internal::LeastSquaresOptions& solver) {
  const int n = static_cast<int>(p->size());
  auto* cost = new ceres::DynamicNumericDiffCostFunction<NumericResidual, ceres::CENTRAL>(
      new NumericResidual{f});
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(num_residuals);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, p->data());
  internal::SetFiniteBounds(&problem, p->data(), lower, upper);
  return internal::SolveLeastSquares(&problem, solver);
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

nlohmann::ordered_json Number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

// ---------------------------------------------------------------------------------------------
// Apparent admittance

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
      AdmittanceZohFreeRun({q[0], q[1]}, d, w, velocity[0], &sim);  // eq. 1
      for (size_t k = 1; k < n; ++k) r[k - 1] = sim[k] - velocity[k];
      return true;
    };
    const FitResult fit =
        Minimise(residual, num_residuals, &p, {1e-9, 1e-12}, {1.0 - 1e-12, kInf},
                 PersonSolverOptions(options.max_num_iterations, options.solver_progress, nullptr));
    AdmittanceZohFreeRun({p[0], p[1]}, d, w, velocity[0], &y_hat);
    const internal::ResidualSummary residuals = internal::SummariseResiduals(
        std::span(velocity).subspan(1), internal::Residuals(velocity, y_hat, 1));
    const double sse = residuals.sum_squared;
    if (!(sse < best_sse)) continue;
    best_sse = sse;
    ApparentAdmittance result;
    result.delay_samples = d;
    result.sample_time_s = T;
    result.force_scale = options.force_scale;
    result.num_samples = num_residuals;
    const double a = p[0], b = p[1], s = options.force_scale;
    const AdmittanceParams felt = AdmittanceFromZoh({a, b}, T, s);  // eq. 1
    result.damping = felt.damping;
    result.mass = felt.mass;
    result.time_constant_s = result.mass / result.damping;
    result.rms_error = std::sqrt(residuals.mean_squared);
    result.fit_percent = residuals.fit_percent;
    // σ of (a, b) only when both are determined: collinear sensitivities (no force to speak of)
    // leave M_h, D_h without σ rather than with one from a near-singular inverse.
    Eigen::MatrixXd J;
    const internal::Uncertainty ab_uncertainty =
        NumericJacobian(residual, num_residuals, p, &J)
            ? internal::EstimateUncertainty(J, {0, 1}, sse, PersonUncertaintyOptions())
            : internal::Uncertainty{};
    if (ab_uncertainty.available() && ab_uncertainty.identifiable[0] &&
        ab_uncertainty.identifiable[1]) {
      const Eigen::Matrix2d cov = ab_uncertainty.covariance;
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

std::array<PersonSearchRange, kNumPersonParameters> PersonSearchRanges(const InteractionLog& log) {
  // A limit taken from the profile's declaration (VisitOperatorFields) is the profile's; the
  // others are the fit's own, tighter, for the reason beside each.
  const auto declared = [](const char* key) { return DeclaredOperatorBounds(key); };
  std::array<PersonSearchRange, kNumPersonParameters> r;
  // The gains: a box a tenth of what a profile accepts (1e5), still far above people's (the
  // shipped profiles' are 10² N·s/m), so that the trust region starts where a person can be.
  r[kSpeedGain] = {declared("speed_gain").lower, 1e4};
  r[kFeedforward] = {declared("feedforward").lower, 1e4};
  // The lag: above the profile's open 0 by a margin, and at most 5 s (a profile accepts 10 s),
  // beyond which the logged force no longer follows the robot's motion.
  r[kReactionTime] = {0.02, 5.0};
  // A margin above the profile's open 0: at 0 the person wants no motion and the gains vanish
  // from the force.
  r[kPreferredSpeed] = {0.02, declared("preferred_speed").upper};
  // A margin above the profile's open 0: a ramp shorter than 0.1 s is a step.
  r[kAccelerationTime] = {0.1, declared("acceleration_time").upper};
  // The person may have started up to 5 s before the log (its slow first ramp unlogged), and
  // not after it ends.
  r[kStartTime] = {log.t.front() - 5.0, log.t.back()};
  // A margin above the profile's open 0: the push clamp must stay a push.
  r[kPushStrength] = {1.0, declared("push_strength").upper};
  r[kPullStrength] = {declared("pull_strength").lower, declared("pull_strength").upper};
  return r;
}

Scenario RouteFromLog(const InteractionLog& log, double spacing) {
  Scenario scenario;
  scenario.name = "route_from_log";
  scenario.source = log.source;
  scenario.start = Pose2{log.x.front(), log.y.front(), log.psi.front()};
  double along = 0.0;
  const size_t n = log.size();
  for (size_t k = 1; k < n; ++k) {
    along += std::hypot(log.x[k] - log.x[k - 1], log.y[k] - log.y[k - 1]);
    if (along >= spacing && k + 1 < n) {
      scenario.route.push_back(Waypoint{{log.x[k], log.y[k]}, false, 0.0});
      along = 0.0;
    }
  }
  // The last waypoint: where the log ends (drop a previous one too close to it).
  const Point end{log.x.back(), log.y.back()};
  if (!scenario.route.empty() && Norm(scenario.route.back().point - end) < 0.5 * spacing) {
    scenario.route.pop_back();
  }
  // A log that ends with the robot still moving did not see the person stop: put the last
  // waypoint far ahead, so that the model does not stop them at the end of the log either.
  if (std::abs(log.u.back()) > kStillMovingSpeed) {
    const double psi = log.psi.back();
    const double ahead = log.u.back() > 0.0 ? kStopBeyond : -kStopBeyond;
    scenario.route.push_back(Waypoint{end, false, 0.0});
    scenario.route.push_back(
        Waypoint{{end.x + ahead * std::cos(psi), end.y + ahead * std::sin(psi)}, false, 0.0});
  } else {
    scenario.route.push_back(Waypoint{end, false, 0.0});
  }
  scenario.duration = log.t.back() - log.t.front() + 1.0;
  return scenario;
}

std::vector<double> SimulatePersonForce(const InteractionLog& log, const OperatorProfile& profile,
                                        const Scenario& scenario, double initial_force,
                                        int substeps, int* push_clamped, int* pull_clamped) {
  const size_t n = log.size();
  std::vector<double> force(n, initial_force);
  SimulatedPerson person(profile, scenario);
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

ParameterArray ToArray(const OperatorProfile& p, double start_time) {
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

void FromArray(const ParameterArray& x, OperatorProfile* p, Scenario* scenario) {
  p->speed_gain = x[kSpeedGain];
  p->feedforward = x[kFeedforward];
  p->reaction_time = x[kReactionTime];
  p->preferred_speed = x[kPreferredSpeed];
  p->acceleration_time = x[kAccelerationTime];
  scenario->person_start_time = x[kStartTime];
  p->push_strength = x[kPushStrength];
  p->pull_strength = x[kPullStrength];
}

// Refuses options or a log the fit cannot use (false, with termination and message).
bool CheckPersonInputs(const InteractionLog& log, const PersonIdentificationOptions& options,
                       PersonIdentificationSummary* s) {
  s->termination = "invalid_input";
  if (!options.IsValid(&s->message)) return false;
  const size_t n = log.size();
  for (const auto* v : {&log.x, &log.y, &log.psi, &log.u, &log.force, &log.bar_angle}) {
    if (v->size() != n) {
      s->message = log.source + ": signals of different lengths";
      return false;
    }
  }
  if (n < 20) {
    s->message = log.source + ": too few samples for the person fit (" + std::to_string(n) + ")";
    return false;
  }
  s->termination.clear();
  s->message.clear();
  return true;
}

// The apparent admittances first: they need nothing of the person model.
void FitAdmittances(const InteractionLog& log, const PersonIdentificationOptions& options,
                    PersonIdentificationSummary* s) {
  ApparentAdmittanceOptions admittance = options.admittance;
  admittance.solver_progress = admittance.solver_progress || options.solver_progress;
  if (!log.u_vifh.empty()) {
    s->admittance_output = FitApparentAdmittance(log.t, log.admittance_force, log.admittance_angle,
                                                 log.u_vifh, admittance);
    s->admittance_output->output = "u_vifh";
  }
  s->admittance_velocity =
      FitApparentAdmittance(log.t, log.force, log.bar_angle, log.u, admittance);
  s->admittance_velocity.output = "u";
  if (s->admittance_velocity.ok && s->admittance_velocity.fit_percent < 50.0) {
    s->notes.push_back(
        "the robot's velocity is poorly explained by an admittance from the person's force (fit " +
        std::to_string(static_cast<int>(std::round(s->admittance_velocity.fit_percent))) +
        " %): obstacles (eq. 4-5) or limits held the robot back; the apparent admittance is "
        "meaningful on a free-space segment (--segment)");
  }
}

// The largest push and pull (the start values of the strengths) into the summary; returns the
// largest |f|.
double RecordObservedForces(const InteractionLog& log, PersonIdentificationSummary* s) {
  double max_push = 0.0, max_pull = 0.0, max_abs = 0.0;
  for (double f : log.force) {
    max_push = std::max(max_push, f);
    max_pull = std::max(max_pull, -f);
    max_abs = std::max(max_abs, std::abs(f));
  }
  s->max_push_observed = max_push;
  s->max_pull_observed = max_pull;
  s->num_samples = static_cast<int>(log.size()) - 1;
  return max_abs;
}

// The route and person_start_time: the scenario given, or the logged path with the start time
// from the first clear force, less the slow beginning of the minimum-jerk ramp.
Scenario PersonScenario(const InteractionLog& log, const PersonIdentificationOptions& options,
                        double max_abs_force) {
  if (options.scenario) return *options.scenario;
  Scenario scenario = RouteFromLog(log);
  const double threshold = std::max(0.05 * max_abs_force, 1.0);
  double first = log.t.front();
  for (size_t k = 0; k < log.size(); ++k) {
    if (std::abs(log.force[k]) > threshold) {
      first = log.t[k];
      break;
    }
  }
  scenario.person_start_time = std::max(PersonSearchRanges(log)[kStartTime].lower,
                                        first - 0.25 * options.initial.acceleration_time);
  return scenario;
}

// The start point: the operator profile given, the strengths at the observed extremes (the
// push inside the search box; the pull, whose box reaches 0, from 1 N all the same).
ParameterArray PersonStart(const InteractionLog& log, const PersonIdentificationOptions& options,
                           const Scenario& scenario, const PersonIdentificationSummary& s) {
  OperatorProfile start = options.initial;
  start.push_strength = std::max(s.max_push_observed, PersonSearchRanges(log)[kPushStrength].lower);
  start.pull_strength = std::max(s.max_pull_observed, 1.0);
  return ToArray(start, scenario.person_start_time);
}

// The output-error fit of the person's force over the parameters not fixed; its stages change
// which are fixed and where the free ones start.
class PersonForceFit {
 public:
  PersonForceFit(const InteractionLog& log, const PersonIdentificationOptions& options,
                 const Scenario& scenario, const ParameterArray& x0)
      : log_(log),
        options_(options),
        scenario_(scenario),
        x0_(x0),
        base_(x0),
        num_residuals_(static_cast<int>(log.size()) - 1) {
    const std::array<PersonSearchRange, kNumPersonParameters> box = PersonSearchRanges(log);
    for (int i = 0; i < kNumPersonParameters; ++i) {
      lower_[i] = box[i].lower;
      upper_[i] = box[i].upper;
    }
    const bool start_free = options.start_time_free.value_or(!options.scenario.has_value());
    fixed_ = options.fixed;
    fixed_[kStartTime] = fixed_[kStartTime] || !start_free;
    residual_ = [this](const double* q, double* r) {
      OperatorProfile profile = options_.initial;
      Scenario route = scenario_;
      FromArray(Expand(q), &profile, &route);
      if (!profile.IsValid()) return false;
      const std::vector<double> f =
          SimulatePersonForce(log_, profile, route, log_.force.front(), options_.substeps);
      for (size_t k = 1; k < log_.size(); ++k) {
        r[k - 1] = f[k] - log_.force[k];
        if (!std::isfinite(r[k - 1])) return false;
      }
      return true;
    };
  }
  PersonForceFit(const PersonForceFit&) = delete;  // residual_ refers to this
  PersonForceFit& operator=(const PersonForceFit&) = delete;

  // Starts, the best kept: (a) directly, the strengths at the observed extremes; (b) first
  // without the clamp, then with it. From a start far from the person, (a)'s clamp is active
  // almost everywhere and flattens the cost in every other parameter; (b) suffers when the
  // person pushed at full strength for long (the unclamped stage bends the gains to explain the
  // plateau).
  void FitFromStarts() {
    fit_ = FitFree();
    iterations_ += fit_.iterations;
    KeepBetter([&] {  // (b)
      const auto user_fixed = fixed_;
      fixed_[kPushStrength] = fixed_[kPullStrength] = true;
      if (!user_fixed[kPushStrength]) base_[kPushStrength] = upper_[kPushStrength];
      if (!user_fixed[kPullStrength]) base_[kPullStrength] = upper_[kPullStrength];
      iterations_ += FitFree().iterations;
      base_ = Expand(q_.data());
      fixed_ = user_fixed;
      base_[kPushStrength] = x0_[kPushStrength];
      base_[kPullStrength] = x0_[kPullStrength];
      return FitFree();
    });
    // Two more starts, the gain and the reaction time moved the two ways they trade off (a
    // slower person with a larger gain looks alike for a while): from a start on the wrong side
    // the fit can stop in a local minimum (an elderly log, seed 2, from the healthy profile:
    // force fit 95.6 % at speed_gain 26, reaction time 0.02 s, against 99.97 % at the truth 80,
    // 0.25 s).
    for (const std::pair<double, double>& factors : {std::pair{0.5, 2.0}, std::pair{2.0, 0.5}}) {
      const double gain_factor = factors.first, lag_factor = factors.second;
      KeepBetter([&] {
        base_ = x0_;
        if (!fixed_[kSpeedGain]) {
          base_[kSpeedGain] =
              std::clamp(x0_[kSpeedGain] * gain_factor, lower_[kSpeedGain], upper_[kSpeedGain]);
        }
        if (!fixed_[kReactionTime]) {
          base_[kReactionTime] = std::clamp(x0_[kReactionTime] * lag_factor, lower_[kReactionTime],
                                            upper_[kReactionTime]);
        }
        return FitFree();
      });
    }
  }

  // Feedforward and preferred speed enter the force as (feedforward + speed_gain)·
  // preferred_speed wherever the wanted speed is the start ramp or the full speed; only the stop,
  // whose distance D_stop = v T_a / 1.875 scales with the preferred speed alone, separates them.
  // A log without the stop determines the product only: hold feedforward at its start value and
  // fit again. Counts the stop's samples into the summary.
  void HoldFeedforwardWithoutStop(PersonIdentificationSummary* s) {
    const size_t n = log_.size();
    ParameterArray x = Values();
    OperatorProfile profile = options_.initial;
    Scenario route = scenario_;
    FromArray(x, &profile, &route);
    SimulatedPerson person(profile, route);
    const double stop_distance = profile.preferred_speed * profile.acceleration_time / 1.875;
    for (size_t k = 0; k < n; ++k) {
      const Pose2 pose{log_.x[k], log_.y[k], log_.psi[k]};
      const double dt = k + 1 < n ? log_.t[k + 1] - log_.t[k] : log_.t[k] - log_.t[k - 1];
      person.Sample(log_.t[k], dt, pose, log_.u[k]);
      if (log_.t[k] > route.person_start_time &&
          MinimumJerkStopFactor(person.RemainingDistance(pose) / stop_distance) < 0.9) {
        ++s->stop_samples;
      }
    }
    if (fixed_[kFeedforward] || fixed_[kPreferredSpeed] ||
        s->stop_samples >= options_.min_stop_samples) {
      return;
    }
    const double product = (x[kFeedforward] + x[kSpeedGain]) * x[kPreferredSpeed];
    base_ = x;
    base_[kFeedforward] = x0_[kFeedforward];
    base_[kPreferredSpeed] = std::clamp(product / (x0_[kFeedforward] + x[kSpeedGain]),
                                        lower_[kPreferredSpeed], upper_[kPreferredSpeed]);
    fixed_[kFeedforward] = true;
    s->feedforward_held = true;
    std::ostringstream note;
    note << "feedforward held at its start value " << x0_[kFeedforward]
         << " N s/m: the log does not include the person's stop (" << s->stop_samples
         << " samples), where alone feedforward and preferred_speed separate; the log "
            "determines (feedforward + speed_gain) * preferred_speed, reported as wanted_push";
    s->notes.push_back(note.str());
    fit_ = FitFree();
    iterations_ += fit_.iterations;
  }

  ParameterArray Values() const { return Expand(q_.data()); }
  const FitResult& result() const { return fit_; }
  int iterations() const { return iterations_; }
  const std::array<bool, kNumPersonParameters>& fixed() const { return fixed_; }
  // The free parameters, in the order of the Jacobian's columns.
  const std::vector<int>& free() const { return free_; }

  // Central-difference Jacobian of the residuals at the end point (false if it cannot be taken).
  bool Jacobian(Eigen::MatrixXd* jacobian) const {
    return NumericJacobian(residual_, num_residuals_, q_, jacobian);
  }

 private:
  ParameterArray Expand(const double* q) const {
    ParameterArray x = base_;
    for (size_t j = 0; j < free_.size(); ++j) x[free_[j]] = q[j];
    return x;
  }

  // Fits the parameters not fixed, from base_.
  FitResult FitFree() {
    free_.clear();
    for (int i = 0; i < kNumPersonParameters; ++i) {
      if (!fixed_[i]) free_.push_back(i);
    }
    const int num_free = static_cast<int>(free_.size());
    q_.assign(num_free, 0.0);
    std::vector<double> lo(num_free), hi(num_free);
    for (int j = 0; j < num_free; ++j) {
      q_[j] = base_[free_[j]];
      lo[j] = lower_[free_[j]];
      hi[j] = upper_[free_[j]];
    }
    FitResult fit;
    if (num_free > 0) {
      fit = Minimise(residual_, num_residuals_, &q_, lo, hi,
                     PersonSolverOptions(options_.max_num_iterations, options_.solver_progress,
                                         &options_.interruption));
    } else {
      fit.converged = true;
      fit.termination = "NO_FREE_PARAMETERS";
    }
    return fit;
  }

  double CostOf(const std::vector<double>& point) const {
    std::vector<double> r(num_residuals_);
    if (!residual_(point.data(), r.data())) return kInf;
    double sum = 0.0;
    for (double v : r) sum += v * v;
    return sum;
  }

  // Runs another start (`run` sets base_/fixed_ up and fits) and keeps it only if it ends lower.
  void KeepBetter(const std::function<FitResult()>& run) {
    const std::vector<double> q_best = q_;
    const ParameterArray base_best = base_;
    const std::vector<int> free_best = free_;
    const double cost_best = CostOf(q_);
    const FitResult other = run();
    iterations_ += other.iterations;
    if (CostOf(q_) < cost_best) {
      fit_ = other;
    } else {
      q_ = q_best;
      base_ = base_best;
      free_ = free_best;
    }
  }

  const InteractionLog& log_;
  const PersonIdentificationOptions& options_;
  const Scenario scenario_;  // the route; person_start_time comes from the parameters
  const ParameterArray x0_;
  ParameterArray lower_{}, upper_{};
  std::array<bool, kNumPersonParameters> fixed_{};
  ParameterArray base_;    // values of the fixed parameters, start of the free ones
  std::vector<int> free_;  // indices of the free parameters
  std::vector<double> q_;  // their values
  const int num_residuals_;
  ResidualFunction residual_;
  FitResult fit_;
  int iterations_ = 0;
};

// Which parameters the final fit estimated, how it ended.
void RecordFit(const PersonForceFit& fit, PersonIdentificationSummary* s) {
  for (int i = 0; i < kNumPersonParameters; ++i) s->estimated[i] = !fit.fixed()[i];
  s->termination = fit.result().termination;
  s->message = fit.result().message;
  s->iterations = fit.iterations();
}

// The reported values `x` into the summary and its profile (force_noise_std: the fit's rms
// residual) and into the scenario's person_start_time.
void RecordValues(const ParameterArray& x, Scenario* scenario, PersonIdentificationSummary* s) {
  s->value = x;
  FromArray(x, &s->profile, scenario);
  s->person_start_time = x[kStartTime];
  s->profile.force_noise_std = s->force_rms_residual;
}

// The fitted model's force along the log, its fit and rms residual into the summary; returns
// Σ r².
double EvaluateForceFit(const InteractionLog& log, const PersonIdentificationOptions& options,
                        const Scenario& scenario, PersonIdentificationSummary* s) {
  s->simulated_force =
      SimulatePersonForce(log, s->profile, scenario, log.force.front(), options.substeps,
                          &s->push_saturated_samples, &s->pull_saturated_samples);
  const internal::ResidualSummary residuals = internal::SummariseResiduals(
      std::span(log.force).subspan(1), internal::Residuals(log.force, s->simulated_force, 1));
  s->force_rms_residual = std::sqrt(residuals.mean_squared);
  s->force_fit_percent = residuals.fit_percent;
  return residuals.sum_squared;
}

struct StrengthsIdentified {
  bool push = false, pull = false;
};

// Strength: determined only where the clamp was active. Otherwise report the smallest strength
// consistent with the fit (the model's largest unclamped target), a lower bound, in `x`.
StrengthsIdentified BoundUnsaturatedStrengths(const InteractionLog& log,
                                              const PersonIdentificationOptions& options,
                                              const Scenario& scenario, ParameterArray* x,
                                              PersonIdentificationSummary* s) {
  const size_t n = log.size();
  auto strength_bound = [&](bool push) {
    OperatorProfile unclamped = s->profile;
    unclamped.push_strength = kInf;
    unclamped.pull_strength = kInf;
    SimulatedPerson person(unclamped, scenario);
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
  StrengthsIdentified identified;
  identified.push =
      s->estimated[kPushStrength] && s->push_saturated_samples >= options.min_saturated_samples;
  identified.pull =
      s->estimated[kPullStrength] && s->pull_saturated_samples >= options.min_saturated_samples;
  const double max_push = s->max_push_observed, max_pull = s->max_pull_observed;
  if (s->estimated[kPushStrength] && !identified.push) {
    (*x)[kPushStrength] =
        std::max({strength_bound(true), max_push, PersonSearchRanges(log)[kPushStrength].lower});
    std::ostringstream note;
    note << "push_strength not identifiable: the person never pushed at full strength (clamp "
            "active on "
         << s->push_saturated_samples << " samples); reported as the lower bound "
         << (*x)[kPushStrength] << " N (largest push observed " << max_push << " N)";
    s->notes.push_back(note.str());
  }
  if (s->estimated[kPullStrength] && !identified.pull) {
    (*x)[kPullStrength] = std::max(strength_bound(false), max_pull);
    std::ostringstream note;
    note << "pull_strength not identifiable: the person never pulled at full strength (clamp "
            "active on "
         << s->pull_saturated_samples << " samples); reported as the lower bound "
         << (*x)[kPullStrength] << " N (largest pull observed " << max_pull << " N)";
    s->notes.push_back(note.str());
  }
  return identified;
}

// σ, covariance and identifiability over the free parameters the data can determine (the shared
// core, docs/identification.md), from the Jacobian at the fit's end point and its Σ r².
void EstimatePersonUncertainty(const PersonForceFit& fit,
                               const PersonIdentificationOptions& options,
                               StrengthsIdentified strengths, double sum_squared_residuals,
                               PersonIdentificationSummary* s) {
  s->stddev.fill(kNaN);
  s->correlation = Eigen::MatrixXd::Constant(kNumPersonParameters, kNumPersonParameters, kNaN);
  s->covariance = s->correlation;
  const std::vector<int>& free = fit.free();
  std::vector<int> candidates;  // columns of the Jacobian (indices into `free`)
  for (int j = 0; j < static_cast<int>(free.size()); ++j) {
    const int i = free[j];
    if (i == kPushStrength && !strengths.push) continue;
    if (i == kPullStrength && !strengths.pull) continue;
    candidates.push_back(j);
  }
  Eigen::MatrixXd J;
  if (free.empty() || !fit.Jacobian(&J)) return;
  const internal::Uncertainty u = internal::EstimateUncertainty(
      J, candidates, sum_squared_residuals, PersonUncertaintyOptions(options.rank_tolerance));
  // No candidate (every free parameter an unsaturated strength): nothing is determined.
  s->condition_number =
      u.status == internal::Uncertainty::Status::kNoColumns ? kInf : u.condition_number;
  if (!u.available()) return;
  for (size_t a = 0; a < candidates.size(); ++a) {
    if (!u.identifiable[a]) continue;
    const int ia = free[candidates[a]];
    s->stddev[ia] = u.stddev[a];
    s->identifiable[ia] = true;
    for (size_t b = 0; b < candidates.size(); ++b) {
      if (!u.identifiable[b]) continue;
      const int ib = free[candidates[b]];
      s->covariance(ia, ib) = u.covariance(a, b);
      s->correlation(ia, ib) = u.correlation(a, b);
    }
  }
}

// The 95 % intervals value ± 1.96 σ. The normal quantile (the robot's use Student's t): the
// person's report has always given these, and at its hundreds of residuals the two differ by
// well under 1 %.
void PersonIntervals(PersonIdentificationSummary* s) {
  for (int i = 0; i < kNumPersonParameters; ++i) {
    const internal::Interval ci = internal::SymmetricInterval(s->value[i], s->stddev[i], 1.96);
    s->ci95_lower[i] = ci.lower;
    s->ci95_upper[i] = ci.upper;
  }
}

// (feedforward + speed_gain)·preferred_speed, the combination the log always determines, with
// its σ by the delta method over the identified parameters (a fixed one contributes nothing).
void EstimateWantedPush(PersonIdentificationSummary* s) {
  s->wanted_push = (s->value[kFeedforward] + s->value[kSpeedGain]) * s->value[kPreferredSpeed];
  std::array<double, kNumPersonParameters> g{};
  g[kFeedforward] = s->value[kPreferredSpeed];
  g[kSpeedGain] = s->value[kPreferredSpeed];
  g[kPreferredSpeed] = s->value[kFeedforward] + s->value[kSpeedGain];
  double variance = 0.0;
  const bool determined = s->identifiable[kPreferredSpeed] && s->identifiable[kSpeedGain];
  for (int a = 0; a < kNumPersonParameters; ++a) {
    for (int b = 0; b < kNumPersonParameters; ++b) {
      if (!s->identifiable[a] || !s->identifiable[b] || g[a] == 0.0 || g[b] == 0.0) continue;
      variance += g[a] * s->covariance(a, b) * g[b];
    }
  }
  s->wanted_push_std = determined ? std::sqrt(std::max(0.0, variance)) : kNaN;
}

// What the log did not determine: the names, and in words.
void NoteIdentifiability(PersonIdentificationSummary* s) {
  for (int i = 0; i < kNumPersonParameters; ++i) {
    if (s->estimated[i] && !s->identifiable[i]) {
      s->not_identifiable.push_back(PersonParameterName(i));
    }
  }
  if (s->identifiable[kFeedforward] && s->identifiable[kPreferredSpeed] &&
      std::abs(s->correlation(kFeedforward, kPreferredSpeed)) > 0.99) {
    s->notes.push_back(
        "feedforward and preferred_speed are " +
        FormatFixed(100.0 * std::abs(s->correlation(kFeedforward, kPreferredSpeed)), 1) +
        " % correlated: only a short stop in the log separates them (see their std)");
  }
  for (int i : {kSpeedGain, kFeedforward, kReactionTime, kPreferredSpeed, kAccelerationTime}) {
    if (s->estimated[i] && !s->identifiable[i]) {
      s->notes.push_back(std::string(PersonParameterName(i)) +
                         " not identifiable from this log (its effect is confounded with the "
                         "others or absent); value left at the fit's end point");
    }
  }
}

}  // namespace

PersonIdentificationSummary IdentifyPerson(const InteractionLog& log,
                                           const PersonIdentificationOptions& options) {
  PersonIdentificationSummary s;
  s.profile = options.initial;
  if (!CheckPersonInputs(log, options, &s)) return s;
  FitAdmittances(log, options, &s);
  Scenario scenario = PersonScenario(log, options, RecordObservedForces(log, &s));
  s.initial_value = PersonStart(log, options, scenario, s);

  PersonForceFit fit(log, options, scenario, s.initial_value);
  fit.FitFromStarts();
  fit.HoldFeedforwardWithoutStop(&s);
  RecordFit(fit, &s);

  ParameterArray x = fit.Values();
  FromArray(x, &s.profile, &scenario);
  const double sse = EvaluateForceFit(log, options, scenario, &s);
  const StrengthsIdentified strengths = BoundUnsaturatedStrengths(log, options, scenario, &x, &s);
  RecordValues(x, &scenario, &s);

  EstimatePersonUncertainty(fit, options, strengths, sse, &s);
  PersonIntervals(&s);
  EstimateWantedPush(&s);
  NoteIdentifiability(&s);
  s.success = fit.result().converged && std::isfinite(s.force_rms_residual);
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

// The report's numbers, "-" when not finite.
std::string Fixed(double v, int digits) { return FormatFixed(v, digits, "-", "-"); }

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
                    ? nlohmann::ordered_json::array({ci95_lower[i], ci95_upper[i]})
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

}  // namespace phri::identification
