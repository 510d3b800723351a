#include "phri/model/robot_dynamics.h"

#include <cmath>
#include <string>

#include "phri/util/number_format.h"

namespace phri {

RobotParams RobotParams::Pioneer3AT() {
  return RobotParams{{0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865}};
}

Eigen::Matrix<double, RobotParams::kSize, 1> RobotParams::ToVector() const {
  return Eigen::Map<const Eigen::Matrix<double, kSize, 1>>(phi.data());
}

RobotParams RobotParams::FromVector(const Eigen::Matrix<double, kSize, 1>& vector) {
  RobotParams params;
  for (int i = 0; i < kSize; ++i) params.phi[i] = vector[i];
  return params;
}

bool RobotParams::IsValid(std::string* error) const {
  for (int i = 0; i < kSize; ++i) {
    if (!std::isfinite(phi[i])) {
      if (error) *error = std::string(kNames[i]) + " must be finite";
      return false;
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (!(phi[i] >= kLowerBounds[i])) {
      if (error) {
        *error = std::string(kNames[i]) + " must be >= " + FormatShortest(kLowerBounds[i]) +
                 " (it is an inertia and divides in eq. 33), got " + FormatShortest(phi[i]);
      }
      return false;
    }
  }
  return true;
}

Vector2 RobotEta(const RobotParams& p, const Vector2& v) {
  const double u = v[0], w = v[1];
  return {-p.phi[2] * w * w + p.phi[3] * u, p.phi[4] * u * w + p.phi[5] * w};
}

Vector2 RobotInertiaTimes(const RobotParams& p, const Vector2& a) {
  return {p.phi[0] * a[0], p.phi[1] * a[1]};
}

Vector2 RobotAcceleration(const RobotParams& p, const Vector2& v, const Vector2& v_d) {
  const Vector2 rhs = v_d - RobotEta(p, v);
  return {rhs[0] / p.phi[0], rhs[1] / p.phi[1]};
}

Eigen::Matrix2d RobotAccelerationJacobianVelocity(const RobotParams& p, const Vector2& v) {
  const double u = v[0], w = v[1];
  Eigen::Matrix2d J;
  J(0, 0) = -p.phi[3] / p.phi[0];
  J(0, 1) = 2.0 * p.phi[2] * w / p.phi[0];
  J(1, 0) = -p.phi[4] * w / p.phi[1];
  J(1, 1) = (-p.phi[4] * u - p.phi[5]) / p.phi[1];
  return J;
}

Eigen::Matrix<double, 2, RobotParams::kSize> RobotAccelerationJacobianParams(const RobotParams& p,
                                                                             const Vector2& v,
                                                                             const Vector2& v_d) {
  const double u = v[0], w = v[1];
  const Vector2 a = RobotAcceleration(p, v, v_d);
  Eigen::Matrix<double, 2, RobotParams::kSize> J = Eigen::Matrix<double, 2, 6>::Zero();
  J(0, 0) = -a[0] / p.phi[0];
  J(0, 2) = w * w / p.phi[0];
  J(0, 3) = -u / p.phi[0];
  J(1, 1) = -a[1] / p.phi[1];
  J(1, 4) = -u * w / p.phi[1];
  J(1, 5) = -w / p.phi[1];
  return J;
}

Eigen::Matrix<double, 2, RobotParams::kSize> RobotRegressor(const Vector2& v, const Vector2& a) {
  const double u = v[0], w = v[1];
  Eigen::Matrix<double, 2, RobotParams::kSize> Y;
  Y << a[0], 0.0, -w * w, u, 0.0, 0.0,  //
      0.0, a[1], 0.0, 0.0, u * w, w;
  return Y;
}

Eigen::Vector3d UnicycleRates(const Pose2& pose, const Vector2& v) {
  return {v[0] * std::cos(pose.psi), v[0] * std::sin(pose.psi), v[1]};
}

double WrapAngle(double angle) {
  constexpr double kPi = 3.14159265358979323846;
  angle = std::remainder(angle, 2.0 * kPi);
  if (angle <= -kPi) angle += 2.0 * kPi;
  return angle;
}

}  // namespace phri
