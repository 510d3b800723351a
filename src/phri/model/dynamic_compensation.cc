#include "phri/model/dynamic_compensation.h"

#include <cmath>

namespace phri {

Vector2 DynamicCompensationLaw(const RobotParams& robot, const DynamicGains& g, const Vector2& v_c,
                               const Vector2& v_c_dot, const Vector2& v) {
  const Vector2 v_err = v_c - v;
  Vector2 sigma;
  for (int i = 0; i < 2; ++i) {
    sigma[i] = v_c_dot[i] + g.q_d[i] * std::tanh(g.k_d[i] * v_err[i] / g.q_d[i]);  // eq. 38
  }
  const auto v_d = RobotInverseDynamicsOf(robot.phi, v[0], v[1], sigma[0], sigma[1]);  // eq. 37
  return {v_d[0], v_d[1]};
}

Vector2 DynamicCompensator::Update(const Vector2& v_c, const Vector2& v) noexcept {
  const Vector2 v_c_dot = has_previous_ ? Vector2((v_c - previous_v_c_) / dt_) : Vector2::Zero();
  previous_v_c_ = v_c;
  has_previous_ = true;
  if (!gains_.enabled) return v_c;
  return DynamicCompensationLaw(robot_, gains_, v_c, v_c_dot, v);
}

}  // namespace phri
