#include "phri/model/admittance.h"

#include <cmath>

namespace phri {

double AdmittanceRate(const AdmittanceParams& p, double u, double f_h, double theta_err) {
  return (f_h * std::cos(theta_err) / p.force_scale - p.damping * u) / p.mass;
}

double AdmittanceStepResponse(const AdmittanceParams& p, double f_h, double t) {
  return f_h / p.force_scale / p.damping * (1.0 - std::exp(-p.damping * t / p.mass));
}

DiscreteAdmittance::DiscreteAdmittance(const AdmittanceParams& params, double sample_time)
    : params_(params), decay_(std::exp(-params.damping * sample_time / params.mass)) {}

double DiscreteAdmittance::Step(double f_h, double theta_err) noexcept {
  const double steady = f_h * std::cos(theta_err) / (params_.force_scale * params_.damping);
  u_ = decay_ * u_ + (1.0 - decay_) * steady;
  return u_;
}

}  // namespace phri
