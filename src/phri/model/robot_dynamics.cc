#include "phri/model/robot_dynamics.h"

#include <cmath>
#include <string>

#include "phri/model/dual.h"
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
  const auto eta = RobotEtaOf(p.phi, v[0], v[1]);
  return {eta[0], eta[1]};
}

Vector2 RobotInertiaTimes(const RobotParams& p, const Vector2& a) {
  return {p.phi[0] * a[0], p.phi[1] * a[1]};  // M of eq. 36
}

Vector2 RobotAcceleration(const RobotParams& p, const Vector2& v, const Vector2& v_d) {
  const auto a = RobotAccelerationOf(p.phi, v[0], v[1], v_d[0], v_d[1]);
  return {a[0], a[1]};
}

// The two Jacobians of v̇ are the one place eq. 33–34 is also written out by hand: they are on the
// sensitivity equations' hot path (every right-hand side of identification), where the Dual
// derivatives of RobotAccelerationOf cost more (BM_RobotDynamicsAndJacobians against
// BM_RobotDynamicsAndJacobiansDual: about 1.2× inlined, 5× out of line). The test
// RobotDynamics.HandWrittenJacobiansEqualTheDualDerivativesOfTheOneDefinition checks them, bit
// for bit, against those Dual derivatives.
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
  using D = Dual<RobotParams::kSize>;
  std::array<D, RobotParams::kSize> phi;  // the value of φ does not enter Y
  for (int i = 0; i < RobotParams::kSize; ++i) phi[i] = D::Variable(0.0, i);
  const auto v_d = RobotInverseDynamicsOf(phi, v[0], v[1], a[0], a[1]);
  Eigen::Matrix<double, 2, RobotParams::kSize> Y;
  for (int i = 0; i < RobotParams::kSize; ++i) {
    Y(0, i) = v_d[0].d[i];
    Y(1, i) = v_d[1].d[i];
  }
  return Y;
}

Eigen::Vector3d UnicycleRates(const Pose2& pose, const Vector2& v) {
  const auto r = UnicycleRatesOf(v[0], v[1], pose.psi);
  return {r[0], r[1], r[2]};
}

UnicycleJacobian UnicycleRatesJacobian(double u, double psi) {
  using D = Dual<2>;  // directions u, ψ (ω enters ψ̇ = ω only)
  const auto r = UnicycleRatesOf(D::Variable(u, 0), D(0.0), D::Variable(psi, 1));
  return {r[0].d[0], r[0].d[1], r[1].d[0], r[1].d[1]};
}

double WrapAngle(double angle) {
  constexpr double kPi = 3.14159265358979323846;
  angle = std::remainder(angle, 2.0 * kPi);
  if (angle <= -kPi) angle += 2.0 * kPi;
  return angle;
}

}  // namespace phri
