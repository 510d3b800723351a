#include "phri/model/robot_simulation.h"

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "phri/util/dormand_prince.h"

namespace phri {
namespace {

// Two instants closer than this are the same instant (a delay of 0.2 s on a 0.1 s grid lands on
// the samples up to round-off; a zero-length interval would make CVODES fail).
constexpr double kTimeEpsilon = 1e-9;

constexpr int kNumParams = RobotParams::kSize;

bool Finite(const Vector2& v) { return std::isfinite(v[0]) && std::isfinite(v[1]); }

// What the CVODES callbacks see (user_data).
struct OdeContext {
  RobotParams params;
  Vector2 command = Vector2::Zero();
  bool pose = false;
  bool param_sensitivities = false;  // sensitivities 0..5 are ∂/∂φ, then ∂/∂v0
  // Augmented system: num_augmented sensitivities of [u ω] stored after the first `base` states.
  int num_augmented = 0;
  int base = 2;
};

// s_i' = (∂f/∂v) s_i + ∂f/∂p_i for the augmented sensitivities (∂f/∂v0 = 0).
void AugmentedSensitivityRates(const OdeContext& c, const double* y, double* dy) {
  const Vector2 v(y[0], y[1]);
  const Eigen::Matrix2d jv = RobotAccelerationJacobianVelocity(c.params, v);
  Eigen::Matrix<double, 2, kNumParams> jp;
  if (c.param_sensitivities) jp = RobotAccelerationJacobianParams(c.params, v, c.command);
  for (int i = 0; i < c.num_augmented; ++i) {
    const double* s = y + c.base + 2 * i;
    double* ds = dy + c.base + 2 * i;
    ds[0] = jv(0, 0) * s[0] + jv(0, 1) * s[1];
    ds[1] = jv(1, 0) * s[0] + jv(1, 1) * s[1];
    if (c.param_sensitivities && i < kNumParams) {
      ds[0] += jp(0, i);
      ds[1] += jp(1, i);
    }
  }
}

// y' = f(y) of the simulated system: eq. 33 for [u ω], the unicycle for the pose, and the
// augmented sensitivities. False when the result is not finite.
bool EvaluateRhs(const OdeContext& c, const double* s, double* ds) {
  const Vector2 v(s[0], s[1]);
  const Vector2 a = RobotAcceleration(c.params, v, c.command);  // eq. 33
  ds[0] = a[0];
  ds[1] = a[1];
  if (c.pose) {
    const Eigen::Vector3d rates = UnicycleRates(Pose2{s[2], s[3], s[4]}, v);
    ds[2] = rates[0];
    ds[3] = rates[1];
    ds[4] = rates[2];
  }
  if (c.num_augmented > 0) {
    AugmentedSensitivityRates(c, s, ds);
    for (int i = c.base; i < c.base + 2 * c.num_augmented; ++i) {
      if (!std::isfinite(ds[i])) return false;
    }
  }
  return Finite(a);
}

int Rhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  const auto& c = *static_cast<const OdeContext*>(user_data);
  // > 0: recoverable, CVODES retries with a smaller step.
  return EvaluateRhs(c, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
}

bool DormandPrinceRhs(const double* y, double* dy, void* user_data) {
  return EvaluateRhs(*static_cast<const OdeContext*>(user_data), y, dy);
}

// Fills the full state Jacobian ∂f/∂y (2×2 velocity block from the model; the pose rows from the
// unicycle kinematics ẋ = u cos ψ, ẏ = u sin ψ, ψ̇ = ω). Only the non-zero entries are set.
template <class Setter>
void StateJacobian(const OdeContext& c, const double* s, Setter&& set) {
  const Eigen::Matrix2d jv = RobotAccelerationJacobianVelocity(c.params, Vector2(s[0], s[1]));
  set(0, 0, jv(0, 0));
  set(0, 1, jv(0, 1));
  set(1, 0, jv(1, 0));
  set(1, 1, jv(1, 1));
  if (c.pose) {
    const UnicycleJacobian ju = UnicycleRatesJacobian(s[0], s[4]);
    set(2, 0, ju.dx_du);
    set(2, 4, ju.dx_dpsi);
    set(3, 0, ju.dy_du);
    set(3, 4, ju.dy_dpsi);
    set(4, 1, 1.0);
  }
}

int Jacobian(sunrealtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user_data,
             N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
  const auto& c = *static_cast<const OdeContext*>(user_data);
  SUNMatZero(jac);
  const double* state = N_VGetArrayPointer(y);
  StateJacobian(c, state, [&](int i, int j, double value) { SM_ELEMENT_D(jac, i, j) = value; });
  if (c.num_augmented > 0) {
    // Block diagonal in the sensitivities (the ∂²f/∂v² s_i coupling to v is left out: a modified
    // Newton iteration matrix, which only slows convergence, never the answer).
    const Eigen::Matrix2d jv =
        RobotAccelerationJacobianVelocity(c.params, Vector2(state[0], state[1]));
    for (int i = 0; i < c.num_augmented; ++i) {
      const int b = c.base + 2 * i;
      for (int r = 0; r < 2; ++r) {
        for (int q = 0; q < 2; ++q) SM_ELEMENT_D(jac, b + r, b + q) = jv(r, q);
      }
    }
  }
  return 0;
}

// Analytic sensitivity right-hand side, one parameter at a time (CVodeSensInit1):
// s_i' = (∂f/∂y) s_i + ∂f/∂p_i, with ∂f/∂φ from the model and ∂f/∂v0 = 0.
int SensitivityRhs(int /*num_sensitivities*/, sunrealtype /*t*/, N_Vector y, N_Vector /*ydot*/,
                   int index, N_Vector ys, N_Vector ysdot, void* user_data, N_Vector /*tmp1*/,
                   N_Vector /*tmp2*/) {
  const auto& c = *static_cast<const OdeContext*>(user_data);
  const double* state = N_VGetArrayPointer(y);
  const double* s = N_VGetArrayPointer(ys);
  double* ds = N_VGetArrayPointer(ysdot);
  const int n = c.pose ? 5 : 2;
  for (int i = 0; i < n; ++i) ds[i] = 0.0;
  StateJacobian(c, state, [&](int i, int j, double value) { ds[i] += value * s[j]; });
  if (c.param_sensitivities && index < kNumParams) {
    const Vector2 v(state[0], state[1]);
    const Eigen::Matrix<double, 2, kNumParams> jp =
        RobotAccelerationJacobianParams(c.params, v, c.command);
    ds[0] += jp(0, index);
    ds[1] += jp(1, index);
  }
  return (std::isfinite(ds[0]) && std::isfinite(ds[1])) ? 0 : 1;
}

struct Breakpoint {
  double t;
  int sample;  // index of the sample at this instant, or −1 for a delayed switch only
};

}  // namespace

bool OdeMethodByName(const std::string& name, OdeMethod* method) {
  if (name == "dormand-prince") {
    *method = {RobotSimulationOptions::Integrator::kDormandPrince, CvodesMethod::kBdf};
  } else if (name == "adams" || name == "bdf") {
    *method = {RobotSimulationOptions::Integrator::kCvodes,
               name == "adams" ? CvodesMethod::kAdams : CvodesMethod::kBdf};
  } else {
    return false;
  }
  return true;
}

std::string OdeMethodName(RobotSimulationOptions::Integrator integrator, CvodesMethod method) {
  if (integrator == RobotSimulationOptions::Integrator::kDormandPrince) return "dormand-prince";
  return method == CvodesMethod::kAdams ? "adams" : "bdf";
}

bool RobotSimulationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "RobotSimulationOptions: " + message;
    return false;
  };
  if (!(relative_tolerance > 0.0) || !std::isfinite(relative_tolerance)) {
    return fail("relative_tolerance must be finite and > 0");
  }
  if (!(absolute_tolerance > 0.0) || !std::isfinite(absolute_tolerance)) {
    return fail("absolute_tolerance must be finite and > 0");
  }
  if (max_num_steps <= 0) return fail("max_num_steps must be > 0");
  if (!(delay >= 0.0) || !std::isfinite(delay)) return fail("delay must be finite and >= 0");
  if (!Finite(command_before_start)) return fail("command_before_start must be finite");
  return true;
}

bool RobotSimulationInput::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "RobotSimulationInput: " + message;
    return false;
  };
  const size_t n = t.size();
  if (n == 0) return fail("no sample times");
  if (u_ref.size() != omega_ref.size()) {
    return fail("u_ref has " + std::to_string(u_ref.size()) + " entries but omega_ref has " +
                std::to_string(omega_ref.size()));
  }
  if (u_ref.size() + 1 < n) {
    return fail("need at least N - 1 = " + std::to_string(n - 1) + " commands, got " +
                std::to_string(u_ref.size()));
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(t[k])) return fail("t[" + std::to_string(k) + "] is not finite");
    if (k > 0 && !(t[k] > t[k - 1])) {
      return fail("t must be strictly increasing (t[" + std::to_string(k) +
                  "] = " + std::to_string(t[k]) + " after " + std::to_string(t[k - 1]) + ")");
    }
    if (k + 1 < n && (!std::isfinite(u_ref[k]) || !std::isfinite(omega_ref[k]))) {
      return fail("command " + std::to_string(k) + " is not finite");
    }
  }
  if (!Finite(initial_velocity)) return fail("initial_velocity must be finite");
  if (!std::isfinite(initial_pose.x) || !std::isfinite(initial_pose.y) ||
      !std::isfinite(initial_pose.psi)) {
    return fail("initial_pose must be finite");
  }
  return true;
}

const char* ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kOk:
      return "ok";
    case SimulationStatus::kInvalidInput:
      return "invalid input";
    case SimulationStatus::kSolverFailure:
      return "solver failure";
  }
  return "unknown";
}

struct RobotSimulator::Impl {
  CvodesSession session;
  DormandPrince runge_kutta;
  OdeContext context;
  std::vector<Breakpoint> points;
  std::vector<double> initial_sensitivities;
  std::vector<double> pbar;
  std::vector<Vector2> interval_command;
  std::vector<double> y0;                   // augmented initial state
  std::vector<double> absolute_tolerances;  // augmented system
};

RobotSimulator::RobotSimulator() : impl_(std::make_unique<Impl>()) {}
RobotSimulator::~RobotSimulator() = default;
RobotSimulator::RobotSimulator(RobotSimulator&&) noexcept = default;
RobotSimulator& RobotSimulator::operator=(RobotSimulator&&) noexcept = default;

bool RobotSimulator::Simulate(const RobotParams& params, const RobotSimulationInput& input,
                              const RobotSimulationOptions& options,
                              RobotSimulationResult* result) {
  Impl& m = *impl_;
  RobotSimulationResult& r = *result;
  r.status = SimulationStatus::kOk;
  r.message.clear();
  r.num_steps = 0;
  std::string error;
  if (!options.IsValid(&error) || !params.IsValid(&error) || !input.IsValid(&error)) {
    r.status = SimulationStatus::kInvalidInput;
    r.message = error;
    return false;
  }

  const int num_samples = static_cast<int>(input.t.size());
  const int n = options.integrate_pose ? 5 : 2;
  const int num_param_sens = options.param_sensitivities ? kNumParams : 0;
  const int num_sens = num_param_sens + (options.initial_state_sensitivities ? 2 : 0);
  const bool runge_kutta = options.integrator == RobotSimulationOptions::Integrator::kDormandPrince;
  const bool augmented =
      num_sens > 0 &&
      (runge_kutta || options.sensitivity_integration ==
                          RobotSimulationOptions::SensitivityIntegration::kAugmentedSystem);
  r.velocity.resize(num_samples, 2);
  r.pose.resize(options.integrate_pose ? num_samples : 0, 3);
  r.dvelocity_dphi.resize(options.param_sensitivities ? 2 * num_samples : 0, kNumParams);
  r.dvelocity_dv0.resize(options.initial_state_sensitivities ? 2 * num_samples : 0, 2);

  auto record = [&](int k, const double* state) {
    r.velocity(k, 0) = state[0];
    r.velocity(k, 1) = state[1];
    if (options.integrate_pose) r.pose.row(k) << state[2], state[3], state[4];
    for (int i = 0; i < num_sens; ++i) {
      const double* s = augmented  ? state + n + 2 * i
                        : (k == 0) ? &m.initial_sensitivities[i * n]
                                   : m.session.SensitivityData(i);
      if (i < num_param_sens) {
        r.dvelocity_dphi(2 * k, i) = s[0];
        r.dvelocity_dphi(2 * k + 1, i) = s[1];
      } else {
        r.dvelocity_dv0(2 * k, i - num_param_sens) = s[0];
        r.dvelocity_dv0(2 * k + 1, i - num_param_sens) = s[1];
      }
    }
  };

  // Initial state and sensitivities: ∂v0/∂φ = 0, ∂v0/∂v0 = I.
  double y0[5] = {input.initial_velocity[0], input.initial_velocity[1], input.initial_pose.x,
                  input.initial_pose.y, input.initial_pose.psi};
  m.initial_sensitivities.assign(static_cast<size_t>(num_sens) * n, 0.0);
  if (options.initial_state_sensitivities) {
    m.initial_sensitivities[num_param_sens * n + 0] = 1.0;
    m.initial_sensitivities[(num_param_sens + 1) * n + 1] = 1.0;
  }
  // Scale each sensitivity by its parameter's size (φ3 ≈ 0.03 vs φ4 ≈ 1); floor tiny ones.
  m.pbar.assign(num_sens, 1.0);
  for (int i = 0; i < num_param_sens; ++i) m.pbar[i] = std::max(std::abs(params.phi[i]), 1e-2);
  const int num_total = augmented ? n + 2 * num_sens : n;
  m.y0.assign(y0, y0 + n);
  m.absolute_tolerances.clear();
  if (augmented || runge_kutta) m.absolute_tolerances.assign(num_total, options.absolute_tolerance);
  if (augmented) {
    m.y0.resize(num_total, 0.0);
    for (int i = 0; i < num_sens; ++i) {
      m.y0[n + 2 * i] = m.initial_sensitivities[i * n];
      m.y0[n + 2 * i + 1] = m.initial_sensitivities[i * n + 1];
      m.absolute_tolerances[n + 2 * i] = m.absolute_tolerances[n + 2 * i + 1] =
          options.absolute_tolerance / m.pbar[i];
    }
  }
  record(0, m.y0.data());
  if (num_samples == 1) return true;

  // Breakpoints: every sample, plus every delayed switch t_j + d that falls between samples.
  const std::span<const double> t = input.t;
  const double d = options.delay;
  m.points.clear();
  {
    int j = 0;  // next command whose switch instant t_j + d is not yet placed
    for (int i = 0; i < num_samples; ++i) {
      while (j < num_samples - 1 && t[j] + d < t[i] - kTimeEpsilon) {
        if (i > 0) m.points.push_back({t[j] + d, -1});
        ++j;
      }
      while (j < num_samples - 1 && std::abs(t[j] + d - t[i]) <= kTimeEpsilon) ++j;
      m.points.push_back({t[i], i});
    }
  }

  OdeContext& c = m.context;
  c.params = params;
  c.pose = options.integrate_pose;
  c.param_sensitivities = options.param_sensitivities;
  c.command = options.command_before_start;
  c.base = n;
  c.num_augmented = augmented ? num_sens : 0;

  // The command applied on each interval [points[p], points[p + 1]), and where it next changes:
  // the integrator stops (tstop) only there, and reads the samples in between off its
  // interpolant (CVODES's, or the Runge–Kutta dense output: as accurate as the steps themselves)
  // instead of ending a step at each sample.
  const int num_intervals = static_cast<int>(m.points.size()) - 1;
  m.interval_command.resize(num_intervals);
  {
    int next_command = 0;  // first command not yet applied
    Vector2 command = options.command_before_start;
    for (int p = 0; p < num_intervals; ++p) {
      while (next_command < num_samples - 1 &&
             t[next_command] + d <= m.points[p].t + kTimeEpsilon) {
        command = Vector2(input.u_ref[next_command], input.omega_ref[next_command]);
        ++next_command;
      }
      m.interval_command[p] = command;
    }
  }
  // The next instant at which the applied command changes, from interval p on.
  auto next_switch = [&](int p) {
    int q = p + 1;
    while (q < num_intervals && m.interval_command[q] == m.interval_command[p]) ++q;
    return m.points[q].t;
  };
  auto failure = [&](const std::string& what, const std::string& detail) {
    r.status = SimulationStatus::kSolverFailure;
    r.message = what + ": " + detail;
    return false;
  };
  double stop_time = 0.0;

  if (runge_kutta) {
    DormandPrince::Problem problem;
    problem.num_states = num_total;
    problem.rhs = &DormandPrinceRhs;
    problem.user_data = &c;
    problem.relative_tolerance = options.relative_tolerance;
    problem.absolute_tolerances = m.absolute_tolerances.data();
    problem.max_num_steps = options.max_num_steps;
    DormandPrince& rk = m.runge_kutta;
    if (!rk.Initialize(problem, t[0], m.y0.data())) {
      return failure("Dormand-Prince initialisation", rk.last_error());
    }
    for (int p = 0; p < num_intervals; ++p) {
      const double a = m.points[p].t, b = m.points[p + 1].t;
      if (p == 0 || m.interval_command[p] != c.command) {
        // The input switches at a, where the last Advance stopped: a new first stage, same step.
        c.command = m.interval_command[p];
        rk.RhsChanged();
        stop_time = next_switch(p);
      }
      if (!rk.Advance(b, stop_time)) {
        return failure(
            "Dormand-Prince integration from t = " + std::to_string(a) + " to " + std::to_string(b),
            rk.last_error());
      }
      if (m.points[p + 1].sample >= 0) record(m.points[p + 1].sample, rk.Output());
    }
    r.num_steps = rk.num_steps();
    return true;
  }

  CvodesProblem problem;
  problem.num_states = num_total;
  problem.absolute_tolerances = m.absolute_tolerances;
  problem.rhs = &Rhs;
  problem.jacobian = &Jacobian;
  problem.user_data = &c;
  problem.method = options.method;
  problem.iteration = options.iteration;
  problem.sensitivity_corrector = options.sensitivity_corrector;
  problem.sensitivity_error_control = options.sensitivity_error_control;
  problem.relative_tolerance = options.relative_tolerance;
  problem.absolute_tolerance = options.absolute_tolerance;
  problem.max_num_steps = options.max_num_steps;
  auto solver_failure = [&](const std::string& what) {
    return failure(what, m.session.last_error());
  };
  if (!m.session.Initialize(problem, t[0], m.y0)) {
    return solver_failure("CVODES initialisation");
  }
  if (num_sens > 0 && !augmented) {
    if (!m.session.InitializeSensitivities(num_sens, &SensitivityRhs, m.initial_sensitivities,
                                           m.pbar)) {
      return solver_failure("CVODES sensitivity initialisation");
    }
  }

  for (int p = 0; p < num_intervals; ++p) {
    const double a = m.points[p].t, b = m.points[p + 1].t;
    if (p == 0 || m.interval_command[p] != c.command) {
      // The input switches at a: restart so no step straddles the discontinuity.
      if (p > 0) {
        r.num_steps += m.session.NumSteps();
        if (!m.session.Restart(a)) {
          return solver_failure("CVODES restart at t = " + std::to_string(a));
        }
      }
      c.command = m.interval_command[p];
      stop_time = next_switch(p);
    }
    if (!m.session.Advance(b, stop_time)) {
      return solver_failure("CVODES integration from t = " + std::to_string(a) + " to " +
                            std::to_string(b));
    }
    if (m.points[p + 1].sample >= 0) record(m.points[p + 1].sample, m.session.StateData());
  }
  r.num_steps += m.session.NumSteps();
  return true;
}

RobotSimulationResult SimulateRobot(const RobotParams& params, const RobotSimulationInput& input,
                                    const RobotSimulationOptions& options) {
  RobotSimulator simulator;
  RobotSimulationResult result;
  simulator.Simulate(params, input, options, &result);
  return result;
}

}  // namespace phri
