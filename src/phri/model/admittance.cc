#include "phri/model/admittance.h"

#include <algorithm>
#include <cmath>

namespace phri {

double AdmittanceRate(const AdmittanceParams& p, double u, double f_h, double theta_err) {
  return (f_h * std::cos(theta_err) / p.force_scale - p.damping * u) / p.mass;
}

double AdmittanceStepResponse(const AdmittanceParams& p, double f_h, double t) {
  return f_h / p.force_scale / p.damping * (1.0 - std::exp(-p.damping * t / p.mass));
}

double AdmittanceZohDecay(const AdmittanceParams& p, double sample_time) {
  return std::exp(-p.damping * sample_time / p.mass);
}

AdmittanceZoh AdmittanceZohCoefficients(const AdmittanceParams& p, double sample_time) {
  const double a = AdmittanceZohDecay(p, sample_time);
  return {a, (1.0 - a) / (p.force_scale * p.damping)};
}

AdmittanceParams AdmittanceFromZoh(const AdmittanceZoh& zoh, double sample_time,
                                   double force_scale) {
  AdmittanceParams p;
  p.force_scale = force_scale;
  p.damping = (1.0 - zoh.a) / (zoh.b * force_scale);
  p.mass = -p.damping * sample_time / std::log(zoh.a);
  return p;
}

void AdmittanceZohFreeRun(const AdmittanceZoh& zoh, int delay, std::span<const double> w, double u0,
                          std::vector<double>* u) {
  const size_t n = w.size();
  u->assign(n, u0);
  for (size_t k = 1; k < n; ++k) {
    const long j = static_cast<long>(k) - delay;
    (*u)[k] =
        AdmittanceZohStep(zoh.a, (*u)[k - 1], zoh.b * w[static_cast<size_t>(std::max(0L, j))]);
  }
}

DiscreteAdmittance::DiscreteAdmittance(const AdmittanceParams& params, double sample_time)
    : params_(params), decay_(AdmittanceZohDecay(params, sample_time)) {}

double DiscreteAdmittance::Step(double f_h, double theta_err) noexcept {
  // (1 − a) u_ss rather than b w: the same value, in the rounding the controller has always had.
  const double steady = f_h * std::cos(theta_err) / (params_.force_scale * params_.damping);
  u_ = AdmittanceZohStep(decay_, u_, (1.0 - decay_) * steady);
  return u_;
}

}  // namespace phri
