// Open-loop simulation of the robot dynamic model (eq. 33–36) driven by a logged command
// sequence, through SUNDIALS CVODES or an explicit Runge–Kutta 5(4), with optional forward
// sensitivities for identification.
//
// Input convention (docs/datasets.md): the command in row k (u_ref_k, omega_ref_k) is issued at
// t_k and held (zero-order hold) until t_{k+1}; measurements are taken at t_k. Timestamps need not
// be uniform. With a command delay d the robot executes at time τ the command issued at τ − d, so
// command k acts on [t_k + d, t_{k+1} + d) and before t_0 + d the robot executes
// `command_before_start`. The integrator is stopped and re-initialised at every instant where the
// applied command changes, so it never steps across an input discontinuity; with a fractional
// delay those instants fall between samples and the sample intervals are split there.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "phri/model/robot_dynamics.h"
#include "phri/util/cvodes_session.h"

namespace phri {

struct RobotSimulationOptions {
  /// Which integrator solves the system:
  ///  - kCvodes: SUNDIALS CVODES with `method`, `iteration` and the sensitivity settings below;
  ///    stopped and re-initialised at every input switch (it restarts at order 1 there).
  ///  - kDormandPrince: explicit Runge–Kutta 5(4) (phri/util/dormand_prince.h) on the augmented
  ///    system [v, s_1 … s_k] with the same tolerances and sensitivity weights as
  ///    kAugmentedSystem; it stops at every switch too, but a switch costs one new first stage
  ///    instead of a restart. `method`, `iteration`, `sensitivity_corrector`,
  ///    `sensitivity_error_control` and `sensitivity_integration` do not apply.
  enum class Integrator { kCvodes, kDormandPrince };
  Integrator integrator = Integrator::kCvodes;
  CvodesMethod method = CvodesMethod::kBdf;
  CvodesIteration iteration = CvodesIteration::kNewton;
  CvodesSensitivityCorrector sensitivity_corrector = CvodesSensitivityCorrector::kStaggered;
  bool sensitivity_error_control = true;
  /// How the forward sensitivities are integrated (both use the same analytic right-hand side
  /// s' = (∂f/∂v) s + ∂f/∂p):
  ///  - kAugmentedSystem: as extra states of one CVODES system [v, s_1 … s_k], every component
  ///    under the error test (tolerances for s_i scaled by 1/p̄_i, as CVODES's EE tolerances).
  ///    On this 2-state model CVODES's cost is per vector operation, not per entry, so one
  ///    vector of 2 + 2k entries is ~3× cheaper than k + 1 vectors of 2 (BM_RobotOpenLoopSettings).
  ///    With Newton iteration the iteration matrix ignores ∂²f/∂v² terms (a modified Newton,
  ///    as CVODES's staggered corrector does).
  ///  - kCvodesModule: CVODES's sensitivity module (CVodeSensInit1), staggered or simultaneous
  ///    corrector, sensitivity error control as set below.
  enum class SensitivityIntegration { kAugmentedSystem, kCvodesModule };
  SensitivityIntegration sensitivity_integration = SensitivityIntegration::kAugmentedSystem;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;
  long max_num_steps = 20000;  // internal steps allowed per integration interval

  /// Command delay d [s] (≥ 0): the command applied at τ is the one issued at τ − d.
  double delay = 0.0;
  /// The command the robot executes before the first logged one reaches it (on [t_0, t_0 + d)).
  Vector2 command_before_start = Vector2::Zero();

  /// Forward sensitivities ∂v(t_k)/∂φ (6 columns), from the analytic sensitivity equations
  /// s' = (∂f/∂v) s + ∂f/∂φ.
  bool param_sensitivities = false;
  /// Forward sensitivities ∂v(t_k)/∂v(t_0) (2 columns).
  bool initial_state_sensitivities = false;
  /// Also integrate the unicycle pose x, y, ψ (for `phri generate`).
  bool integrate_pose = false;

  bool IsValid(std::string* error = nullptr) const;
};

/// The ODE methods by the names `phri identify|simulate --method` and the Python module take:
/// "dormand-prince", or CVODES with "adams" or "bdf".
struct OdeMethod {
  RobotSimulationOptions::Integrator integrator = RobotSimulationOptions::Integrator::kCvodes;
  CvodesMethod method = CvodesMethod::kBdf;  // with kCvodes
};
/// The method of `name`; false (and *method unchanged) for any other name.
bool OdeMethodByName(const std::string& name, OdeMethod* method);
/// The name of (integrator, method): the inverse of OdeMethodByName.
std::string OdeMethodName(RobotSimulationOptions::Integrator integrator, CvodesMethod method);
/// The names OdeMethodByName accepts, for --help and messages.
inline constexpr const char* kOdeMethodNames[] = {"dormand-prince", "adams", "bdf"};
/// Sets `options->integrator` and, for CVODES, `options->method` (RobotSimulationOptions,
/// RobotIdentificationOptions, SimulationOptions) from `name`; false for any other name.
template <class Options>
bool SetOdeMethod(const std::string& name, Options* options) {
  OdeMethod method;
  if (!OdeMethodByName(name, &method)) return false;
  options->integrator = method.integrator;
  if (method.integrator == RobotSimulationOptions::Integrator::kCvodes) {
    options->method = method.method;
  }
  return true;
}

/// One experiment's inputs. The spans must stay valid during Simulate().
struct RobotSimulationInput {
  std::span<const double> t;      // N ≥ 1 strictly increasing sample times [s]
  std::span<const double> u_ref;  // ≥ N − 1 commands [m/s]; entries beyond N − 1 are unused
  std::span<const double> omega_ref;           // same length as u_ref [rad/s]
  Vector2 initial_velocity = Vector2::Zero();  // v(t_0) = [u ω]
  Pose2 initial_pose;                          // used when integrate_pose

  bool IsValid(std::string* error = nullptr) const;
};

enum class SimulationStatus {
  kOk,
  kInvalidInput,   // options, parameters or input rejected; message says which
  kSolverFailure,  // the integrator failed (e.g. too much work at extreme trial parameters, a
                   // right-hand side that is not finite); message says where
};

const char* ToString(SimulationStatus status);

struct RobotSimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;  // empty when ok

  /// N × 2: [u ω] at each t_k (row 0 is the initial velocity).
  Eigen::Matrix<double, Eigen::Dynamic, 2> velocity;
  /// N × 3: [x y ψ] at each t_k, when integrate_pose (ψ not wrapped).
  Eigen::Matrix<double, Eigen::Dynamic, 3> pose;
  /// 2N × 6, row 2k = ∂u(t_k)/∂φ, row 2k + 1 = ∂ω(t_k)/∂φ, when param_sensitivities.
  Eigen::MatrixXd dvelocity_dphi;
  /// 2N × 2, rows as above, columns ∂/∂u(t_0), ∂/∂ω(t_0), when initial_state_sensitivities.
  Eigen::MatrixXd dvelocity_dv0;
  /// Internal (accepted) integrator steps taken over the whole run.
  long num_steps = 0;

  bool ok() const { return status == SimulationStatus::kOk; }
};

/// Owns one CVODES session and one Dormand–Prince integrator and reuses them across calls: after
/// the first call of a given size, Simulate() allocates nothing unless the result matrices must
/// grow. Not thread-safe: one simulator per thread.
class RobotSimulator {
 public:
  RobotSimulator();
  ~RobotSimulator();
  RobotSimulator(RobotSimulator&&) noexcept;
  RobotSimulator& operator=(RobotSimulator&&) noexcept;
  RobotSimulator(const RobotSimulator&) = delete;
  RobotSimulator& operator=(const RobotSimulator&) = delete;

  /// Simulates; returns result->ok(). Never throws on bad parameters or solver failure: the
  /// status and message say what went wrong.
  bool Simulate(const RobotParams& params, const RobotSimulationInput& input,
                const RobotSimulationOptions& options, RobotSimulationResult* result);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: a one-off simulation with a temporary simulator.
RobotSimulationResult SimulateRobot(const RobotParams& params, const RobotSimulationInput& input,
                                    const RobotSimulationOptions& options = {});

}  // namespace phri
