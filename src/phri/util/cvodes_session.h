// RAII owner of one SUNDIALS 6 CVODES integrator: SUNContext, serial state vector, optional
// forward-sensitivity vectors, CVODES memory, dense SUNMatrix and dense SUNLinearSolver.
//
// Why a class: identification simulates the same small ODE thousands of times; the session
// allocates on first use and afterwards only re-initialises (CVodeReInit / CVodeSensReInit), so
// repeated calls do not allocate. CVODES errors are recorded (last_error()) instead of printed to
// stderr, so callers can report them and carry on.
//
// Thread safety: none. SUNDIALS 6 wants one SUNContext and one CVODES memory per thread: give
// each thread its own session. Non-copyable, movable (the state behind the CVODES callbacks lives
// on the heap, so moving a session keeps CVODES's pointers valid).
#pragma once

#include <cvodes/cvodes.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>

#include <memory>
#include <span>
#include <string>

namespace phri {

/// Linear multistep method. BDF suits stiff problems (the usual choice); Adams–Moulton is cheaper
/// on smooth non-stiff ones.
enum class CvodesMethod { kBdf, kAdams };

/// How each implicit step's nonlinear system is solved: Newton with the dense direct linear solver
/// (needed for stiff problems), or fixed-point (functional) iteration, which needs no Jacobian and
/// no linear solve and is the cheap choice for Adams on non-stiff problems.
enum class CvodesIteration { kNewton, kFixedPoint };

/// How forward sensitivities are corrected: after the state converged (staggered, CVODES's usual
/// choice) or together with it (simultaneous).
enum class CvodesSensitivityCorrector { kStaggered, kSimultaneous };

/// What the integrator is asked to solve: y' = rhs(t, y), n states, with a dense Jacobian
/// (jacobian == nullptr makes CVODES use difference quotients).
struct CvodesProblem {
  int num_states = 0;
  CVRhsFn rhs = nullptr;
  CVLsJacFn jacobian = nullptr;
  void* user_data = nullptr;  // passed to rhs, jacobian and the sensitivity rhs
  CvodesMethod method = CvodesMethod::kBdf;
  CvodesIteration iteration = CvodesIteration::kNewton;
  CvodesSensitivityCorrector sensitivity_corrector = CvodesSensitivityCorrector::kStaggered;
  /// Sensitivities take part in the local error test (more accurate sensitivities, smaller steps).
  bool sensitivity_error_control = true;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;
  /// Per-state absolute tolerances (num_states entries) instead of absolute_tolerance; the span
  /// must stay valid until Initialize returns.
  std::span<const double> absolute_tolerances;
  long max_num_steps = 20000;  // internal steps allowed per Advance() call
  double max_step = 0.0;       // [time units]; 0 = no limit

  bool IsValid(std::string* error = nullptr) const;
};

class CvodesSession {
 public:
  /// Creates the SUNContext. Throws std::runtime_error if SUNDIALS cannot create it.
  CvodesSession();
  ~CvodesSession();
  CvodesSession(CvodesSession&&) noexcept;
  CvodesSession& operator=(CvodesSession&&) noexcept;
  CvodesSession(const CvodesSession&) = delete;
  CvodesSession& operator=(const CvodesSession&) = delete;

  /// Prepares the integrator at t0 from y0 (size num_states). The first call, or a call with a
  /// different num_states or method, allocates; later calls only re-initialise. Turns forward
  /// sensitivities off (call InitializeSensitivities() afterwards to use them). Returns false
  /// with last_error() set on a bad problem or a CVODES failure.
  bool Initialize(const CvodesProblem& problem, double t0, std::span<const double> y0);

  /// Turns on forward sensitivities for num_sensitivities parameters with an analytic sensitivity
  /// right-hand side (CVodeSensInit1, staggered corrector), error-estimated tolerances
  /// (CVodeSensEEtolerances), sensitivity error control on, and the parameter scales pbar
  /// (CVodeSetSensParams; |pbar_i| > 0). `initial` holds num_sensitivities × num_states values,
  /// sensitivity i contiguous. Reuses the vectors and the CVODES sensitivity memory when
  /// num_sensitivities and the rhs are unchanged.
  bool InitializeSensitivities(int num_sensitivities, CVSensRhs1Fn sensitivity_rhs,
                               std::span<const double> initial, std::span<const double> pbar);

  /// Restarts the integration at t0 from the current contents of StateData() (and of the
  /// sensitivity vectors, when sensitivities are on): used at each input switch so the solver
  /// never steps across a discontinuity.
  bool Restart(double t0);

  /// Integrates to exactly t_out (CVodeSetStopTime + CV_NORMAL). On return the state vector (and
  /// the sensitivity vectors) hold the solution at t_out. False on CVODES failure.
  bool Advance(double t_out);
  /// Integrates without stepping past t_stop ≥ t_out (the next input switch) and returns the
  /// solution at t_out, interpolated when the last step went beyond it: outputs between switches
  /// cost no extra steps.
  bool Advance(double t_out, double t_stop);

  /// The state, num_states doubles (valid after Initialize).
  double* StateData();
  /// Sensitivity vector i, num_states doubles (valid after InitializeSensitivities).
  double* SensitivityData(int i);

  bool sensitivities_on() const;
  int num_states() const;
  int num_sensitivities() const;
  /// Internal steps taken since the last Initialize or Restart (for diagnostics).
  long NumSteps() const;

  /// The last CVODES error message ("CVode: ... (code -4)"), or the reason a call returned false.
  const std::string& last_error() const;

  /// Escape hatches for CVODES options not wrapped here.
  void* cvode_memory();
  SUNContext context();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phri
