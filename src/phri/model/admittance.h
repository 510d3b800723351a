// Human intention admittance, eq. 1:  u_VIFH = f_H cos θ̃ / (M_h s + D_h).
//
// The force enters normalised by an explicit force scale (the sensor range, 100 N by default),
// so that the paper's M_h = 0.1, D_h = 1 are used verbatim: a full-scale push gives
// u_VIFH → 1/D_h m/s with time constant M_h / D_h. SI equivalents: mass M_h·scale kg, damping
// D_h·scale N·s/m (docs/model.md).
#pragma once

#include <span>
#include <vector>

namespace phri {

/// The person's force f_H = f_Ht − f_Hr [N]: push sensor minus pull sensor, the input of eq. 1.
inline double HumanForce(double f_push, double f_pull) { return f_push - f_pull; }

/// Human intention admittance (eq. 1): u_VIFH = (f_H / force_scale) cos θ̃ / (M_h s + D_h).
struct AdmittanceParams {
  double mass = 0.1;           // M_h [s] in normalised units; SI: mass · force_scale kg.
  double damping = 1.0;        // D_h [1]; SI: damping · force_scale N·s/m.
  double force_scale = 100.0;  // [N], the force sensor range: a full-scale push → 1/D_h m/s.
  bool operator==(const AdmittanceParams&) const = default;
};

/// Continuous right-hand side of eq. 1: du/dt = (f_H cos θ̃ / scale − D_h u) / M_h.
double AdmittanceRate(const AdmittanceParams& params, double u_vifh, double f_h, double theta_err);

/// Analytic response to a force step f_H (θ̃ = 0) from rest: (f/scale/D)(1 − e^(−D t / M)).
double AdmittanceStepResponse(const AdmittanceParams& params, double f_h, double t);

/// Exact zero-order-hold discretisation of eq. 1 at sample time T, with w = f_H cos θ̃ held over
/// the sample:  u_{k+1} = a u_k + b w_k,  a = e^(−D_h T / M_h),  b = (1 − a) / (scale D_h).
struct AdmittanceZoh {
  double a = 0.0;  // decay per sample
  double b = 0.0;  // [m/s per N] input gain
};

/// a = e^(−D_h T / M_h) of the zero-order-hold form of eq. 1.
double AdmittanceZohDecay(const AdmittanceParams& params, double sample_time);

/// a and b of the zero-order-hold form of eq. 1 at sample time T.
AdmittanceZoh AdmittanceZohCoefficients(const AdmittanceParams& params, double sample_time);

/// One sample of the zero-order-hold form of eq. 1: u_{k+1} = a u_k + forced, where forced is the
/// held input's part, b w_k = (1 − a) u_ss,k with u_ss = w / (scale D_h) the steady state.
inline double AdmittanceZohStep(double a, double u, double forced) { return a * u + forced; }

/// The inverse of the zero-order-hold coefficients: M_h, D_h (with `force_scale`) from a, b at
/// sample time T: D_h = (1 − a) / (b scale), M_h = −D_h T / ln a.
AdmittanceParams AdmittanceFromZoh(const AdmittanceZoh& zoh, double sample_time,
                                   double force_scale);

/// Free-run response of the zero-order-hold form of eq. 1 from u_0 = `u0` with the input w delayed
/// by `delay` samples (w before the log: w_0): u_k = a u_{k−1} + b w_{k−delay}.
void AdmittanceZohFreeRun(const AdmittanceZoh& zoh, int delay, std::span<const double> w, double u0,
                          std::vector<double>* u);

/// The zero-order-hold form of eq. 1 as a running filter (the runtime controller's admittance):
/// u_{k+1} = a u_k + (1 − a) f_k cos θ̃_k / (scale D).
class DiscreteAdmittance {
 public:
  DiscreteAdmittance() = default;
  DiscreteAdmittance(const AdmittanceParams& params, double sample_time);

  /// Advances one sample with the input held over it; returns the new u_VIFH.
  double Step(double f_h, double theta_err) noexcept;
  void Reset() noexcept { u_ = 0.0; }
  double value() const { return u_; }

 private:
  AdmittanceParams params_;
  double decay_ = 0.0;
  double u_ = 0.0;
};

}  // namespace phri
