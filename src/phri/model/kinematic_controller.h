// Kinematic controller, eq. 9–14, with the Lyapunov function of eq. 15.
//   ũ = u_VIFH − u_R − u_obj,  ρ̃ = ∫ ũ dt              (eq. 9, 11)
//   θ̇̃ = ω_B − ω_R − ω_obj                              (eq. 10, 12)
//   u_RC = u_VIFH + q_ρ tanh(k_ρ ρ̃ / q_ρ) − u_obj      (eq. 13)
//   ω_RC = ω_B + q_ω tanh(k_ω θ̃ / q_ω) − ω_obj         (eq. 14)
#pragma once

#include "phri/model/robot_dynamics.h"

namespace phri {

/// Gains of the kinematic controller (eq. 13–14).
struct KinematicGains {
  double k_rho = 0.5;      // [1/s]
  double q_rho = 0.4;      // [m/s] saturation of the ρ̃ correction
  double k_omega = 0.6;    // [1/s]
  double q_omega = 1.5;    // [rad/s] saturation of the θ̃ correction
  double rho_limit = 1.0;  // [m] clamp on ρ̃ = ∫ũ dt (not in the paper)
  // Conditional integration of ρ̃ (not in the paper): ũ is not integrated in the direction
  // that would grow |ρ̃| while the command is held back by a limit, the obstacle field or the
  // collision monitor. false: ρ̃ = ∫ũ dt as in eq. 11 (the paper's literal behaviour).
  bool anti_windup = true;
  bool operator==(const KinematicGains&) const = default;
};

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

/// δ_ρ = u_R − u_RC, the linear part of δ = v − v_C (eq. 18–19): the velocity tracking error that
/// perturbs the closed loop, ρ̇̃ = −q_ρ tanh(k_ρ ρ̃ / q_ρ) + δ_ρ.
inline double VelocityTrackingError(double u_rc, double u_r) { return u_r - u_rc; }

/// q_ρL = q_ρ tanh(k_Nρ) (eq. 25), k_Nρ > 0: the largest |δ_ρ| the design condition allows.
double KinematicDesignBound(double q_rho, double k_n_rho);

/// Design condition eq. 26, q_ρ > |δ_ρ| / tanh(k_Nρ), as a margin: q_ρ tanh(k_Nρ) − |δ_ρ|, which
/// is > 0 iff the condition holds (NaN when δ_ρ is).
double KinematicDesignMargin(double q_rho, double k_n_rho, double delta_rho);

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
