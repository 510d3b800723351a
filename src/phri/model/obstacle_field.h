// Fictitious obstacle forces from a laser scan, eq. 2–8.
//
// Beam i of n has the angle a_i = LaserBeamAngle(laser, i) (laser.angle_min_deg + i × increment):
// 0 at the robot's right, π/2 straight ahead, π at its left. Inside the repulsion zone
// (d_i < d_L) the penetration p_i = d_L − d_i > 0 (= −x̃_i of eq. 8) drives the impedance
// f_m = M_m p̈ + D_m ṗ + K_m p, clamped at ≥ 0 so a receding obstacle never pulls. With the
// Gaussian zone y_g = exp(−((a_i − 90°)/σ)²) (eq. 7) and the beam's angular width Δ in degrees:
//   f_N = Σ y_g f_m max(sin a_i, 0) Δ / f_Nmax          (eq. 2; ≥ 0, obstacles ahead)
//   f_T = −Σ y_g f_m cos a_i Δ / f_Tmax                 (eq. 3; < 0 for an obstacle on the right)
//   u_obj = f_N / D_N,  ω_obj = k_ψ tanh(f_T)           (eq. 4–5)
// The paper's sums over i = 0…180 at 1° are Riemann sums of angular integrals; weighting by Δ
// (1 for 181 beams over 180°, so the paper's numbers are unchanged) makes the same scene give the
// same forces at any resolution. Beams behind the lateral axis (sin a < 0, a scanner wider than
// 180°) never push the robot forward.
// Sign choices (docs/model.md): with u_RC = … − u_obj (eq. 13) an obstacle ahead slows the robot;
// with ω_RC = … − ω_obj (eq. 14) an obstacle on the right (f_T < 0) turns it left, away from it.
// The paper's x̃ = d − d_L < 0 and its unsigned cos would do the opposite, so f_m is written on
// the penetration and f_T measures the angle from the left. Time derivatives are per beam, by
// backward differences at the controller's sample time.
#pragma once

#include <span>
#include <vector>

#include "phri/model/laser_scan.h"

namespace phri {

/// Obstacle field from the laser scan (eq. 2–8).
struct ObstacleParams {
  bool enabled = true;
  bool gaussian_zone = true;  // eq. 6–7; false gives y_g ≡ 1 (the paper's Fig. 16–17 dashed)
  double d_l = 1.0;           // [m] radius of the repulsion zone
  double sigma_deg = 30.0;    // [deg] width of the Gaussian zone (eq. 7)
  double m_m = 0.01;          // M_m [s²] (eq. 8)
  double d_m = 0.1;           // D_m [s]
  double k_m = 1.0;           // K_m [1]
  double f_n_max = 50.0;      // f_Nmax [m], normalisation of eq. 2
  double f_t_max = 5.0;       // f_Tmax [m], normalisation of eq. 3 (steers; docs/model.md)
  double d_n = 0.5;           // D_N [1]: u_obj = f_N / D_N (eq. 4)
  double k_psi = 1.0;         // k_ψ [rad/s]: ω_obj = k_ψ tanh(f_T) (eq. 5)
  bool brake_only = true;     // u_obj ≤ the forward command: obstacles stop, never reverse
  // With brake_only, u_obj may cancel the whole forward command of eq. 13 (u_VIFH plus the ρ̃
  // term), not only u_VIFH. false: u_obj ≤ max(u_VIFH, 0).
  bool full_authority = true;
  bool operator==(const ObstacleParams&) const = default;
};

struct ObstacleForces {
  double f_n = 0.0;        // normal force f_N (eq. 2), normalised
  double f_t = 0.0;        // tangential force f_T (eq. 3), normalised
  double u_obj = 0.0;      // [m/s] (eq. 4)
  double omega_obj = 0.0;  // [rad/s] (eq. 5)
};

class ObstacleField {
 public:
  ObstacleField() = default;
  /// Preallocates the per-beam state for the beams of `laser`.
  ObstacleField(const ObstacleParams& params, const LaserParams& laser, double sample_time);

  /// One scan (ranges.size() must equal num_beams; +inf means no return). Never allocates.
  ObstacleForces Compute(std::span<const double> ranges) noexcept;
  void Reset() noexcept;

  /// Beam angle a_i [rad] and weight y_g(i) Δ (Δ the beam's width in degrees; y_g = 1 when the
  /// zone is off).
  double beam_angle(int i) const { return angles_[i]; }
  double weight(int i) const { return weights_[i]; }
  int num_beams() const { return static_cast<int>(angles_.size()); }

 private:
  ObstacleParams params_;
  double dt_ = 0.1;
  std::vector<double> angles_, weights_, sin_, cos_;  // weights_: y_g Δ
  std::vector<double> previous_, previous2_;          // p_{k−1}, p_{k−2} per beam
  int history_ = 0;  // scans seen since Reset (for the derivatives)
};

}  // namespace phri
