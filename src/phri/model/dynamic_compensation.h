// Dynamic compensation, eq. 37–38:
//   v_D = M σ + η(v),   σ = v̇_C + Q_D tanh(Q_D⁻¹ K_D ṽ),   ṽ = v_C − v,
// with M, η of the robot model (eq. 33–36). With exact φ, the closed loop is
// ṽ̇ + Q_D tanh(Q_D⁻¹ K_D ṽ) = 0, so ṽ → 0.
#pragma once

#include <array>

#include "phri/model/robot_dynamics.h"

namespace phri {

/// Dynamic compensation (eq. 37–38): diagonals of Q_D and K_D, [u, ω] order.
struct DynamicGains {
  bool enabled = true;
  std::array<double, 2> q_d = {0.8, 0.8};
  std::array<double, 2> k_d = {2.8, 1.8};
  bool operator==(const DynamicGains&) const = default;
};

/// v_D of eq. 37 for the reference v_C with derivative v̇_C and the measured velocity v.
Vector2 DynamicCompensationLaw(const RobotParams& robot, const DynamicGains& gains,
                               const Vector2& v_c, const Vector2& v_c_dot, const Vector2& v);

/// Discrete form: v̇_C by a backward difference at the sample time (zero on the first sample).
class DynamicCompensator {
 public:
  DynamicCompensator() = default;
  DynamicCompensator(const RobotParams& robot, const DynamicGains& gains, double sample_time)
      : robot_(robot), gains_(gains), dt_(sample_time) {}

  Vector2 Update(const Vector2& v_c, const Vector2& v) noexcept;
  void Reset() noexcept { has_previous_ = false; }

 private:
  RobotParams robot_;
  DynamicGains gains_;
  double dt_ = 0.1;
  bool has_previous_ = false;
  Vector2 previous_v_c_ = Vector2::Zero();
};

}  // namespace phri
