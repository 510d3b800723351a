// Human intention admittance, eq. 1:  u_VIFH = f_H cos θ̃ / (M_h s + D_h).
//
// The force enters normalised by an explicit force scale (the sensor range, 100 N by default),
// so that the paper's M_h = 0.1, D_h = 1 are used verbatim: a full-scale push gives
// u_VIFH → 1/D_h m/s with time constant M_h / D_h. SI equivalents: mass M_h·scale kg, damping
// D_h·scale N·s/m (docs/model.md).
#pragma once

#include "phri/config/controller_config.h"

namespace phri {

using AdmittanceParams = ControllerConfig::Human;

/// Continuous right-hand side of eq. 1: du/dt = (f_H cos θ̃ / scale − D_h u) / M_h.
double AdmittanceRate(const AdmittanceParams& params, double u_vifh, double f_h, double theta_err);

/// Analytic response to a force step f_H (θ̃ = 0) from rest: (f/scale/D)(1 − e^(−D t / M)).
double AdmittanceStepResponse(const AdmittanceParams& params, double f_h, double t);

/// Exact zero-order-hold discretisation of eq. 1 at sample time T:
/// u_{k+1} = a u_k + (1 − a) f_k cos θ̃_k / (scale D),  a = e^(−D T / M).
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
