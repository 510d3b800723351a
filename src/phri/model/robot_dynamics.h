// Robot dynamic model of the paper, eq. 33–36, and unicycle kinematics.
//
//   M v̇ + η(v) = v_D,  v = [u ω] (m/s, rad/s),  M = diag(φ1, φ2),
//   η = [−φ3 ω² + φ4 u,  φ5 u ω + φ6 ω]
// so
//   u̇ = (φ3 ω² − φ4 u + u_D) / φ1,   ω̇ = (−φ5 u ω − φ6 ω + ω_D) / φ2.
//
// v_D is the velocity reference sent to the robot's own low-level controller, so every φ is
// dimensionless or in seconds: φ1, φ2 [s]; φ3 [s/rad²·m]; φ4, φ6 [1]; φ5 [s/rad].
#pragma once

#include <Eigen/Core>
#include <array>
#include <string_view>

namespace phri {

/// The six dynamic parameters φ1..φ6 (eq. 35) in the paper's order. This is the reversible
/// parameter vector that identification estimates and tuning may sample: ToVector() and
/// FromVector() use index i ↔ φ(i+1).
struct RobotParams {
  static constexpr int kSize = 6;
  std::array<double, kSize> phi{};

  /// Parameter names in vector order: "phi1" … "phi6".
  static constexpr std::array<std::string_view, kSize> kNames = {"phi1", "phi2", "phi3",
                                                                 "phi4", "phi5", "phi6"};

  /// The range of each φ a controller model takes, stated once: the controller configuration's
  /// bounds (VisitConfigFields) and the default bounds of robot identification use it, so an
  /// identified φ is always one a configuration accepts; IsValid takes its lower bound of φ1, φ2.
  /// Inclusive. φ1, φ2 > 0 (they divide in eq. 33), φ4, φ6 > 0 (damping); φ3, φ5 (the coupling
  /// terms of eq. 34) of either sign.
  static constexpr std::array<double, kSize> kLowerBounds = {1e-3, 1e-3, -10.0, 1e-3, -10.0, 1e-3};
  static constexpr std::array<double, kSize> kUpperBounds = {100.0, 100.0, 10.0,
                                                             100.0, 10.0,  100.0};

  /// The Pioneer 3AT values identified in the paper (section 4.2).
  static RobotParams Pioneer3AT();

  Eigen::Matrix<double, kSize, 1> ToVector() const;
  static RobotParams FromVector(const Eigen::Matrix<double, kSize, 1>& vector);

  /// Every φ finite, φ1 and φ2 (the inertias, which divide in eq. 33) at least their lower bound
  /// of kLowerBounds. A simulated plant may lie outside the controller's range (an unstable
  /// robot with φ4 < 0, a heavy load), so the other bounds are not required here.
  bool IsValid(std::string* error = nullptr) const;

  bool operator==(const RobotParams&) const = default;
};

using Vector2 = Eigen::Vector2d;

// The one definition of eq. 33–34 (M of eq. 36), on scalar templates: P is the scalar of φ, V that
// of the velocity and C that of the command or the acceleration (double for the values, Dual of
// model/dual.h for the Jacobians and the regressor). Every function below is built on these.

/// η(v) = [−φ3 ω² + φ4 u,  φ5 u ω + φ6 ω] (eq. 34).
template <class P, class V>
auto RobotEtaOf(const std::array<P, RobotParams::kSize>& phi, const V& u, const V& w) {
  using S = decltype(phi[0] * u);
  return std::array<S, 2>{-phi[2] * w * w + phi[3] * u, phi[4] * u * w + phi[5] * w};
}

/// v̇ = M⁻¹ (v_D − η(v)) (eq. 33, M = diag(φ1, φ2)).
template <class P, class V, class C>
auto RobotAccelerationOf(const std::array<P, RobotParams::kSize>& phi, const V& u, const V& w,
                         const C& u_d, const C& w_d) {
  const auto eta = RobotEtaOf(phi, u, w);
  using S = decltype((u_d - eta[0]) / phi[0]);
  return std::array<S, 2>{(u_d - eta[0]) / phi[0], (w_d - eta[1]) / phi[1]};
}

/// v_D = M v̇ + η(v) (eq. 33 solved for the command: the inverse dynamics).
template <class P, class V, class C>
auto RobotInverseDynamicsOf(const std::array<P, RobotParams::kSize>& phi, const V& u, const V& w,
                            const C& u_dot, const C& w_dot) {
  const auto eta = RobotEtaOf(phi, u, w);
  using S = decltype(phi[0] * u_dot + eta[0]);
  return std::array<S, 2>{phi[0] * u_dot + eta[0], phi[1] * w_dot + eta[1]};
}

/// Unicycle kinematics [ẋ, ẏ, ψ̇] = [u cos ψ, u sin ψ, ω].
template <class S>
std::array<S, 3> UnicycleRatesOf(const S& u, const S& w, const S& psi) {
  using std::cos;
  using std::sin;
  return {u * cos(psi), u * sin(psi), w};
}

/// η(v) of eq. 34: the velocity-dependent terms of the model.
Vector2 RobotEta(const RobotParams& params, const Vector2& velocity);

/// M of eq. 36 applied to a vector: M a.
Vector2 RobotInertiaTimes(const RobotParams& params, const Vector2& acceleration);

/// v̇ from eq. 33: M⁻¹ (v_D − η(v)).
Vector2 RobotAcceleration(const RobotParams& params, const Vector2& velocity,
                          const Vector2& command);

/// ∂v̇/∂v (2×2), for the sensitivity equations of identification: the derivative of
/// RobotAccelerationOf in closed form (a tested fast path, see robot_dynamics.cc).
Eigen::Matrix2d RobotAccelerationJacobianVelocity(const RobotParams& params,
                                                  const Vector2& velocity);

/// ∂v̇/∂φ (2×6), for the sensitivity equations of identification: the derivative of
/// RobotAccelerationOf in closed form (a tested fast path, see robot_dynamics.cc).
Eigen::Matrix<double, 2, RobotParams::kSize> RobotAccelerationJacobianParams(
    const RobotParams& params, const Vector2& velocity, const Vector2& command);

/// The regressor of the linear-in-φ form (eq. 33–34): v_D = Y(v, v̇) φ, used by the
/// equation-error least-squares start. Y = ∂v_D/∂φ of RobotInverseDynamicsOf (exact: v_D is linear
/// in φ).
Eigen::Matrix<double, 2, RobotParams::kSize> RobotRegressor(const Vector2& velocity,
                                                            const Vector2& acceleration);

/// Planar pose of the robot in the world: x, y [m], heading ψ [rad].
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double psi = 0.0;
};

/// Unicycle kinematics: ẋ = u cos ψ, ẏ = u sin ψ, ψ̇ = ω (UnicycleRatesOf).
Eigen::Vector3d UnicycleRates(const Pose2& pose, const Vector2& velocity);

/// The non-zero entries of ∂[ẋ ẏ ψ̇]/∂[u ω ψ] of UnicycleRatesOf (Dual numbers): ∂ẋ/∂u, ∂ẋ/∂ψ,
/// ∂ẏ/∂u, ∂ẏ/∂ψ (∂ψ̇/∂ω = 1, the rest 0).
struct UnicycleJacobian {
  double dx_du, dx_dpsi, dy_du, dy_dpsi;
};
UnicycleJacobian UnicycleRatesJacobian(double u, double psi);

/// Wraps an angle to (−π, π].
double WrapAngle(double angle);

}  // namespace phri
