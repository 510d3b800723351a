// Kinematic controller, eq. 9–14, with the Lyapunov function of eq. 15.
//   ũ = u_VIFH − u_R − u_obj,  ρ̃ = ∫ ũ dt              (eq. 9, 11)
//   θ̇̃ = ω_B − ω_R − ω_obj                              (eq. 10, 12)
//   u_RC = u_VIFH + q_ρ tanh(k_ρ ρ̃ / q_ρ) − u_obj      (eq. 13)
//   ω_RC = ω_B + q_ω tanh(k_ω θ̃ / q_ω) − ω_obj         (eq. 14)
#pragma once

#include "phri/config/controller_config.h"
#include "phri/model/robot_dynamics.h"

namespace phri {

using KinematicGains = ControllerConfig::Kinematic;

struct KinematicReferences {
  double u_vifh = 0.0;     // [m/s]
  double omega_b = 0.0;    // [rad/s]
  double u_obj = 0.0;      // [m/s]
  double omega_obj = 0.0;  // [rad/s]
};

/// v_C = [u_RC, ω_RC] from eq. 13–14 for errors ρ̃ [m], θ̃ [rad].
Vector2 KinematicControlLaw(const KinematicGains& gains, const KinematicReferences& refs,
                            double rho_err, double theta_err);

/// Error dynamics of eq. 11–12: [ρ̇̃, θ̇̃] for robot velocity v.
Vector2 KinematicErrorRates(const KinematicReferences& refs, const Vector2& velocity);

/// V = ρ̃²/2 + θ̃²/2 (eq. 15).
inline double KinematicLyapunov(double rho_err, double theta_err) {
  return 0.5 * (rho_err * rho_err + theta_err * theta_err);
}

/// Which directions of ρ̃'s growth are held back this sample (conditional integration).
struct IntegrationHold {
  bool forward = false;   // the forward command is held back: do not integrate ũ > 0
  bool backward = false;  // the backward command is held back: do not integrate ũ < 0
};

/// Discrete-time form used by the runtime controller: ρ̃ integrated at the sample time (forward
/// Euler), clamped to |ρ̃| ≤ rho_limit, and, with `anti_windup`, by conditional integration: ũ
/// is not integrated in a direction the caller reports as held back (the command saturated, the
/// collision monitor limiting, or the obstacle field cancelling the whole forward command). Not
/// in the paper; when nothing is held back it is eq. 11 exactly, so eq. 15–17 hold unchanged.
class KinematicController {
 public:
  KinematicController() = default;
  KinematicController(const KinematicGains& gains, double sample_time)
      : gains_(gains), dt_(sample_time) {}

  /// Integrates ũ over one sample (conditionally, see above), then returns v_C.
  Vector2 Update(const KinematicReferences& refs, const Vector2& velocity, double theta_err,
                 IntegrationHold hold, double* u_err) noexcept;
  /// The forward part of eq. 13 before the obstacle term, u_VIFH + q_ρ tanh(k_ρ ρ̃ / q_ρ), at the
  /// current ρ̃.
  double CommandBeforeObstacle(double u_vifh) const noexcept;
  void Reset() noexcept { rho_ = 0.0; }
  double rho_err() const { return rho_; }

 private:
  KinematicGains gains_;
  double dt_ = 0.1;
  double rho_ = 0.0;
};

}  // namespace phri
