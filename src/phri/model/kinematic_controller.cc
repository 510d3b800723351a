#include "phri/model/kinematic_controller.h"

#include <algorithm>
#include <cmath>

namespace phri {

Vector2 KinematicControlLaw(const KinematicGains& g, const KinematicReferences& r, double rho_err,
                            double theta_err) {
  return {r.u_vifh + g.q_rho * std::tanh(g.k_rho * rho_err / g.q_rho) - r.u_obj,  // eq. 13
          r.omega_b + g.q_omega * std::tanh(g.k_omega * theta_err / g.q_omega) -
              r.omega_obj};  // eq. 14
}

Vector2 KinematicErrorRates(const KinematicReferences& r, const Vector2& v) {
  return {r.u_vifh - v[0] - r.u_obj, r.omega_b - v[1] - r.omega_obj};  // eq. 11–12
}

double KinematicDesignBound(double q_rho, double k_n_rho) {
  return q_rho * std::tanh(k_n_rho);  // eq. 25
}

double KinematicDesignMargin(double q_rho, double k_n_rho, double delta_rho) {
  return KinematicDesignBound(q_rho, k_n_rho) - std::abs(delta_rho);  // eq. 26
}

Vector2 KinematicController::Update(const KinematicReferences& refs, const Vector2& velocity,
                                    double theta_err, IntegrationHold hold,
                                    double* u_err) noexcept {
  const double u_tilde = KinematicErrorRates(refs, velocity)[0];  // eq. 9
  if (u_err) *u_err = u_tilde;
  const bool held =
      gains_.anti_windup && ((u_tilde > 0.0 && hold.forward) || (u_tilde < 0.0 && hold.backward));
  if (!held) rho_ = std::clamp(rho_ + dt_ * u_tilde, -gains_.rho_limit, gains_.rho_limit);
  return KinematicControlLaw(gains_, refs, rho_, theta_err);
}

double KinematicController::CommandBeforeObstacle(double u_vifh) const noexcept {
  return u_vifh + gains_.q_rho * std::tanh(gains_.k_rho * rho_ / gains_.q_rho);  // eq. 13
}

}  // namespace phri
