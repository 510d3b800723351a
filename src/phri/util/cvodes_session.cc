#include "phri/util/cvodes_session.h"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "phri/util/fast_nvector.h"

namespace phri {

bool CvodesProblem::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (num_states <= 0) return fail("CvodesProblem: num_states must be > 0");
  if (rhs == nullptr) return fail("CvodesProblem: rhs must not be null");
  if (!(relative_tolerance > 0.0) || !std::isfinite(relative_tolerance)) {
    return fail("CvodesProblem: relative_tolerance must be finite and > 0");
  }
  if (!(absolute_tolerance > 0.0) || !std::isfinite(absolute_tolerance)) {
    return fail("CvodesProblem: absolute_tolerance must be finite and > 0");
  }
  if (!absolute_tolerances.empty()) {
    if (static_cast<int>(absolute_tolerances.size()) != num_states) {
      return fail("CvodesProblem: absolute_tolerances must have num_states entries");
    }
    for (double a : absolute_tolerances) {
      if (!(a > 0.0) || !std::isfinite(a)) {
        return fail("CvodesProblem: absolute_tolerances must be finite and > 0");
      }
    }
  }
  if (max_num_steps <= 0) return fail("CvodesProblem: max_num_steps must be > 0");
  if (!(max_step >= 0.0) || !std::isfinite(max_step)) {
    return fail("CvodesProblem: max_step must be finite and >= 0 (0 = no limit)");
  }
  return true;
}

struct CvodesSession::Impl {
  SUNContext context = nullptr;
  void* memory = nullptr;
  N_Vector state = nullptr;
  N_Vector tolerances = nullptr;  // per-state absolute tolerances, when given
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  SUNNonlinearSolver fixed_point = nullptr;              // state, when iteration is fixed-point
  SUNNonlinearSolver fixed_point_sensitivity = nullptr;  // sensitivities, idem
  CvodesIteration iteration = CvodesIteration::kNewton;
  CvodesSensitivityCorrector corrector = CvodesSensitivityCorrector::kStaggered;
  bool sensitivity_error_control = true;
  N_Vector* sensitivities = nullptr;
  int num_states = 0;
  int num_sensitivities = 0;
  CvodesMethod method = CvodesMethod::kBdf;
  CVRhsFn rhs = nullptr;
  CVSensRhs1Fn sensitivity_rhs = nullptr;
  bool sensitivities_allocated = false;  // CVodeSensInit1 has been called
  bool sensitivities_on = false;
  std::vector<double> pbar;
  std::string pending;  // message from the error handler during the current call
  std::string last_error;

  ~Impl() {
    FreeSolver();
    if (context) SUNContext_Free(&context);
  }

  void FreeSensitivities() {
    if (fixed_point_sensitivity) SUNNonlinSolFree(fixed_point_sensitivity);
    fixed_point_sensitivity = nullptr;
    if (sensitivities) N_VDestroyVectorArray(sensitivities, num_sensitivities);
    sensitivities = nullptr;
    num_sensitivities = 0;
    sensitivities_allocated = false;
    sensitivities_on = false;
  }

  void FreeSolver() {
    if (memory && sensitivities_allocated) CVodeSensFree(memory);
    FreeSensitivities();
    if (memory) CVodeFree(&memory);
    if (fixed_point) SUNNonlinSolFree(fixed_point);
    fixed_point = nullptr;
    iteration = CvodesIteration::kNewton;
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (state) N_VDestroy(state);
    if (tolerances) N_VDestroy(tolerances);
    tolerances = nullptr;
    memory = nullptr;
    linear_solver = nullptr;
    matrix = nullptr;
    state = nullptr;
    num_states = 0;
  }

  int Corrector() const {
    return corrector == CvodesSensitivityCorrector::kSimultaneous ? CV_SIMULTANEOUS : CV_STAGGERED;
  }

  // Records `what` plus the handler's message; always returns false.
  bool Fail(const std::string& what, int flag) {
    last_error = what + " failed (flag " + std::to_string(flag) + ")";
    if (!pending.empty()) last_error += ": " + pending;
    return false;
  }

  static void ErrorHandler(int error_code, const char* module, const char* function, char* msg,
                           void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    if (error_code > 0) return;  // warnings (e.g. t + h == t): not failures, ignore
    self->pending = std::string(module ? module : "CVODES") + "::" + (function ? function : "?") +
                    ": " + (msg ? msg : "") + " (code " + std::to_string(error_code) + ")";
  }
};

CvodesSession::CvodesSession() : impl_(std::make_unique<Impl>()) {
  if (SUNContext_Create(nullptr, &impl_->context) != 0 || impl_->context == nullptr) {
    throw std::runtime_error("CvodesSession: SUNContext_Create failed");
  }
}

CvodesSession::~CvodesSession() = default;
CvodesSession::CvodesSession(CvodesSession&&) noexcept = default;
CvodesSession& CvodesSession::operator=(CvodesSession&&) noexcept = default;

bool CvodesSession::Initialize(const CvodesProblem& problem, double t0,
                               std::span<const double> y0) {
  Impl& s = *impl_;
  s.pending.clear();
  std::string error;
  if (!problem.IsValid(&error)) {
    s.last_error = error;
    return false;
  }
  if (static_cast<int>(y0.size()) != problem.num_states) {
    s.last_error = "CvodesSession::Initialize: y0 has " + std::to_string(y0.size()) +
                   " entries, expected " + std::to_string(problem.num_states);
    return false;
  }
  const bool reuse = s.memory != nullptr && s.num_states == problem.num_states &&
                     s.method == problem.method && s.iteration == problem.iteration &&
                     s.corrector == problem.sensitivity_corrector &&
                     s.rhs == problem.rhs;  // ReInit keeps rhs
  if (!reuse) {
    s.FreeSolver();
    s.state = N_VNew_Serial(problem.num_states, s.context);
    if (!s.state) return s.Fail("N_VNew_Serial", -1);
    // Fused and array vector operations: with forward sensitivities CVODES works on arrays of
    // tiny vectors, where one call per array instead of one per vector is much cheaper.
    N_VEnableFusedOps_Serial(s.state, SUNTRUE);
    // Debian's SUNDIALS is built without optimisation: swap in phri's bit-identical kernels
    // (fast_nvector.h); every vector CVODES clones from this template inherits them.
    UseOptimizedSerialKernels(s.state);
    s.num_states = problem.num_states;
    s.method = problem.method;
    s.rhs = problem.rhs;
    for (int i = 0; i < s.num_states; ++i) NV_Ith_S(s.state, i) = y0[i];
    s.memory = CVodeCreate(problem.method == CvodesMethod::kBdf ? CV_BDF : CV_ADAMS, s.context);
    if (!s.memory) return s.Fail("CVodeCreate", -1);
    int flag = CVodeSetErrHandlerFn(s.memory, &Impl::ErrorHandler, &s);
    if (flag < 0) return s.Fail("CVodeSetErrHandlerFn", flag);
    flag = CVodeInit(s.memory, problem.rhs, t0, s.state);
    if (flag < 0) return s.Fail("CVodeInit", flag);
    s.matrix = SUNDenseMatrix(s.num_states, s.num_states, s.context);
    if (!s.matrix) return s.Fail("SUNDenseMatrix", -1);
    s.linear_solver = SUNLinSol_Dense(s.state, s.matrix, s.context);
    if (!s.linear_solver) return s.Fail("SUNLinSol_Dense", -1);
    flag = CVodeSetLinearSolver(s.memory, s.linear_solver, s.matrix);
    if (flag < 0) return s.Fail("CVodeSetLinearSolver", flag);
    s.iteration = problem.iteration;
    s.corrector = problem.sensitivity_corrector;
    if (s.iteration == CvodesIteration::kFixedPoint) {
      s.fixed_point = SUNNonlinSol_FixedPoint(s.state, 0, s.context);
      if (!s.fixed_point) return s.Fail("SUNNonlinSol_FixedPoint", -1);
      flag = CVodeSetNonlinearSolver(s.memory, s.fixed_point);
      if (flag < 0) return s.Fail("CVodeSetNonlinearSolver", flag);
    }
  } else {
    for (int i = 0; i < s.num_states; ++i) NV_Ith_S(s.state, i) = y0[i];
    if (s.sensitivities_on) {
      const int flag = CVodeSensToggleOff(s.memory);
      if (flag < 0) return s.Fail("CVodeSensToggleOff", flag);
      s.sensitivities_on = false;
    }
    const int flag = CVodeReInit(s.memory, t0, s.state);
    if (flag < 0) return s.Fail("CVodeReInit", flag);
  }
  s.sensitivity_error_control = problem.sensitivity_error_control;
  int flag = CVodeSetUserData(s.memory, problem.user_data);
  if (flag < 0) return s.Fail("CVodeSetUserData", flag);
  flag = CVodeSetJacFn(s.memory, problem.jacobian);
  if (flag < 0) return s.Fail("CVodeSetJacFn", flag);
  if (problem.absolute_tolerances.empty()) {
    flag = CVodeSStolerances(s.memory, problem.relative_tolerance, problem.absolute_tolerance);
    if (flag < 0) return s.Fail("CVodeSStolerances", flag);
  } else {
    if (!s.tolerances) {
      s.tolerances = N_VClone(s.state);
      if (!s.tolerances) return s.Fail("N_VClone", -1);
    }
    for (int i = 0; i < s.num_states; ++i)
      NV_Ith_S(s.tolerances, i) = problem.absolute_tolerances[i];
    flag = CVodeSVtolerances(s.memory, problem.relative_tolerance, s.tolerances);  // copies them
    if (flag < 0) return s.Fail("CVodeSVtolerances", flag);
  }
  flag = CVodeSetMaxNumSteps(s.memory, problem.max_num_steps);
  if (flag < 0) return s.Fail("CVodeSetMaxNumSteps", flag);
  flag = CVodeSetMaxStep(s.memory, problem.max_step);
  if (flag < 0) return s.Fail("CVodeSetMaxStep", flag);
  return true;
}

bool CvodesSession::InitializeSensitivities(int num_sensitivities, CVSensRhs1Fn sensitivity_rhs,
                                            std::span<const double> initial,
                                            std::span<const double> pbar) {
  Impl& s = *impl_;
  s.pending.clear();
  if (!s.memory) {
    s.last_error = "CvodesSession::InitializeSensitivities: call Initialize first";
    return false;
  }
  if (num_sensitivities <= 0 || sensitivity_rhs == nullptr ||
      static_cast<int>(pbar.size()) != num_sensitivities ||
      static_cast<int>(initial.size()) != num_sensitivities * s.num_states) {
    s.last_error =
        "CvodesSession::InitializeSensitivities: need num_sensitivities > 0, a sensitivity rhs, "
        "num_sensitivities * num_states initial values and one pbar per sensitivity";
    return false;
  }
  for (double p : pbar) {
    if (!(std::abs(p) > 0.0) || !std::isfinite(p)) {
      s.last_error = "CvodesSession::InitializeSensitivities: pbar entries must be finite, != 0";
      return false;
    }
  }
  s.pbar.assign(pbar.begin(), pbar.end());
  if (s.sensitivities_allocated &&
      (s.num_sensitivities != num_sensitivities || s.sensitivity_rhs != sensitivity_rhs)) {
    CVodeSensFree(s.memory);
    s.FreeSensitivities();
  }
  if (!s.sensitivities) {
    s.sensitivities = N_VCloneVectorArray(num_sensitivities, s.state);
    if (!s.sensitivities) return s.Fail("N_VCloneVectorArray", -1);
    s.num_sensitivities = num_sensitivities;
  }
  for (int i = 0; i < num_sensitivities; ++i) {
    double* data = N_VGetArrayPointer(s.sensitivities[i]);
    for (int j = 0; j < s.num_states; ++j) data[j] = initial[i * s.num_states + j];
  }
  int flag = 0;
  const int corrector = s.Corrector();
  if (!s.sensitivities_allocated) {
    flag = CVodeSensInit1(s.memory, num_sensitivities, corrector, sensitivity_rhs, s.sensitivities);
    if (flag < 0) return s.Fail("CVodeSensInit1", flag);
    s.sensitivities_allocated = true;
    s.sensitivity_rhs = sensitivity_rhs;
    if (s.iteration == CvodesIteration::kFixedPoint) {
      // The simultaneous corrector iterates on the state and all sensitivities together.
      const bool simultaneous = s.corrector == CvodesSensitivityCorrector::kSimultaneous;
      s.fixed_point_sensitivity = SUNNonlinSol_FixedPointSens(
          simultaneous ? num_sensitivities + 1 : num_sensitivities, s.state, 0, s.context);
      if (!s.fixed_point_sensitivity) return s.Fail("SUNNonlinSol_FixedPointSens", -1);
      flag = simultaneous ? CVodeSetNonlinearSolverSensSim(s.memory, s.fixed_point_sensitivity)
                          : CVodeSetNonlinearSolverSensStg(s.memory, s.fixed_point_sensitivity);
      if (flag < 0) return s.Fail("CVodeSetNonlinearSolverSens", flag);
    }
  } else {
    flag = CVodeSensReInit(s.memory, corrector, s.sensitivities);
    if (flag < 0) return s.Fail("CVodeSensReInit", flag);
  }
  s.sensitivities_on = true;
  // Without tolerances CVode fails with -22 (anchors.md); EE tolerances scale atol by 1/pbar.
  flag = CVodeSensEEtolerances(s.memory);
  if (flag < 0) return s.Fail("CVodeSensEEtolerances", flag);
  flag = CVodeSetSensErrCon(s.memory, s.sensitivity_error_control ? SUNTRUE : SUNFALSE);
  if (flag < 0) return s.Fail("CVodeSetSensErrCon", flag);
  flag = CVodeSetSensParams(s.memory, nullptr, s.pbar.data(), nullptr);
  if (flag < 0) return s.Fail("CVodeSetSensParams", flag);
  return true;
}

bool CvodesSession::Restart(double t0) {
  Impl& s = *impl_;
  s.pending.clear();
  if (!s.memory) {
    s.last_error = "CvodesSession::Restart: call Initialize first";
    return false;
  }
  int flag = CVodeReInit(s.memory, t0, s.state);
  if (flag < 0) return s.Fail("CVodeReInit", flag);
  if (s.sensitivities_on) {
    flag = CVodeSensReInit(s.memory, s.Corrector(), s.sensitivities);
    if (flag < 0) return s.Fail("CVodeSensReInit", flag);
  }
  return true;
}

bool CvodesSession::Advance(double t_out) { return Advance(t_out, t_out); }

bool CvodesSession::Advance(double t_out, double t_stop) {
  Impl& s = *impl_;
  s.pending.clear();
  if (!s.memory) {
    s.last_error = "CvodesSession::Advance: call Initialize first";
    return false;
  }
  if (!(t_stop >= t_out)) {
    s.last_error = "CvodesSession::Advance: t_stop must be >= t_out";
    return false;
  }
  int flag = CVodeSetStopTime(s.memory, t_stop);
  if (flag < 0) return s.Fail("CVodeSetStopTime", flag);
  sunrealtype t_reached = 0.0;
  flag = CVode(s.memory, t_out, s.state, &t_reached, CV_NORMAL);
  if (flag < 0) return s.Fail("CVode to t = " + std::to_string(t_out), flag);
  if (s.sensitivities_on) {
    flag = CVodeGetSens(s.memory, &t_reached, s.sensitivities);
    if (flag < 0) return s.Fail("CVodeGetSens", flag);
  }
  return true;
}

double* CvodesSession::StateData() {
  return impl_->state ? N_VGetArrayPointer(impl_->state) : nullptr;
}

double* CvodesSession::SensitivityData(int i) {
  if (!impl_->sensitivities || i < 0 || i >= impl_->num_sensitivities) return nullptr;
  return N_VGetArrayPointer(impl_->sensitivities[i]);
}

bool CvodesSession::sensitivities_on() const { return impl_->sensitivities_on; }
int CvodesSession::num_states() const { return impl_->num_states; }
int CvodesSession::num_sensitivities() const { return impl_->num_sensitivities; }

long CvodesSession::NumSteps() const {
  long steps = 0;
  if (impl_->memory) CVodeGetNumSteps(impl_->memory, &steps);
  return steps;
}

const std::string& CvodesSession::last_error() const { return impl_->last_error; }
void* CvodesSession::cvode_memory() { return impl_->memory; }
SUNContext CvodesSession::context() { return impl_->context; }

}  // namespace phri
