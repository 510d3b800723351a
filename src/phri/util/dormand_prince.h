// Explicit Runge–Kutta 5(4) of Dormand and Prince (Hairer, Nørsett & Wanner, "Solving Ordinary
// Differential Equations I", II.4–II.6, code DOPRI5): FSAL, local extrapolation, the
// PI step-size control of DOPRI5 and its fourth-order dense output.
//
// Why a one-step method next to CVODES: identification drives the model with a command that is
// piecewise constant and may change at every sample. A multistep method (CVODES's Adams or BDF)
// must restart at order 1 with a tiny step at every switch; a one-step method only needs a new
// first stage there (the right-hand side changed) and keeps its step size, so a switch costs one
// function evaluation.
//
// Tolerances as CVODES's: component i is weighted by 1 / (rtol |y_i| + atol_i) (here with the
// larger |y_i| of the step's two ends, as DOPRI5) and a step is accepted when the RMS norm of the
// weighted local error estimate is ≤ 1.
//
// Fixed capacity (kMaxStates), no allocation after construction except for an error message.
// Not thread-safe: one integrator per thread.
#pragma once

#include <array>
#include <string>

namespace phri {

class DormandPrince {
 public:
  static constexpr int kMaxStates = 24;
  /// dy = f(y) for the current input; false when the result is not finite (the step is retried
  /// with a smaller size, as CVODES does with a recoverable right-hand-side failure).
  using Rhs = bool (*)(const double* y, double* dy, void* user_data);

  struct Problem {
    int num_states = 0;  // 1..kMaxStates
    Rhs rhs = nullptr;
    void* user_data = nullptr;
    double relative_tolerance = 1e-8;
    const double* absolute_tolerances = nullptr;  // num_states values, read by Initialize
    long max_num_steps = 20000;                   // steps allowed per Advance() call
  };

  /// Starts at t0 from y0 (num_states values); the first Advance chooses the initial step
  /// (DOPRI5's hinit). False with last_error() on a bad problem.
  bool Initialize(const Problem& problem, double t0, const double* y0);

  /// The right-hand side changed at the current time (an input switch): the next step starts
  /// from a new first stage; the step size carries over. Call only between steps, i.e. when the
  /// last Advance ended at its t_stop.
  void RhsChanged() { have_derivative_ = false; }

  /// Integrates to t_out without stepping past t_stop ≥ t_out (the next input switch). Output()
  /// is then the solution at t_out: the step's end when it lands there, else the dense output of
  /// the step that went beyond. t_out must not lie before the start of the last step.
  bool Advance(double t_out, double t_stop);

  const double* Output() const { return output_.data(); }
  /// Accepted steps since Initialize.
  long num_steps() const { return num_steps_; }
  const std::string& last_error() const { return error_; }

 private:
  using Vec = std::array<double, kMaxStates>;
  bool Fail(const std::string& message);
  double InitialStep(double t_stop);
  double ErrorNorm(const Vec& e, const Vec& a, const Vec& b) const;

  Problem problem_;
  Vec atol_{};
  double t_ = 0.0;       // end of the last accepted step
  double t_old_ = 0.0;   // its start
  double h_ = 0.0;       // next step to try (0: not chosen yet)
  double h_last_ = 0.0;  // last accepted step
  double fac_old_ = 1e-4;
  bool have_derivative_ = false;
  bool dense_ready_ = false;  // dense_ holds the last step's interpolant
  long num_steps_ = 0;
  Vec y_{}, y_old_{}, y_stage_{}, y_new_{}, err_{}, output_{};
  std::array<Vec, 7> k_{};
  std::array<Vec, 5> dense_{};
  std::string error_;
};

}  // namespace phri
