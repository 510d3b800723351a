// Behaviour tests of the model equations: the paper's claims, derivative
// checks and golden values.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/test_scans.h"
#include "phri/config/controller_config.h"
#include "phri/model/abg_filter.h"
#include "phri/model/admittance.h"
#include "phri/model/dual.h"
#include "phri/model/dynamic_compensation.h"
#include "phri/model/kinematic_controller.h"
#include "phri/model/obstacle_field.h"
#include "phri/model/robot_dynamics.h"

namespace phri {
namespace {

using test::AddDisc;
using test::AddSideWalls;
using test::AddWallAhead;
using test::EmptyScan;

// Classic RK4 for x' = f(t, x) with a fixed step: the independent reference integrator.
template <class State>
State Rk4Step(const std::function<State(double, const State&)>& f, double t, const State& x,
              double h) {
  const State k1 = f(t, x);
  const State k2 = f(t + h / 2, x + h / 2 * k1);
  const State k3 = f(t + h / 2, x + h / 2 * k2);
  const State k4 = f(t + h, x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

Vector2 SimulateRobotHeld(const RobotParams& p, const Vector2& v_d, double duration) {
  Vector2 v = Vector2::Zero();
  const double h = 1e-4;
  std::function<Vector2(double, const Vector2&)> f = [&](double, const Vector2& x) {
    return RobotAcceleration(p, x, v_d);
  };
  const int steps = static_cast<int>(std::round(duration / h));
  for (int k = 0; k < steps; ++k) v = Rk4Step<Vector2>(f, k * h, v, h);
  return v;
}

// --- Robot dynamics (eq. 33–36) -------------------------------------------------------------

TEST(RobotDynamics, ReproducesTheGoldenValuesOfThePioneer3AT) {
  const RobotParams p = RobotParams::Pioneer3AT();
  const Vector2 v1 = SimulateRobotHeld(p, {0.3, 0.5}, 1.0);
  EXPECT_NEAR(v1[0], 0.269645, 5e-6);
  EXPECT_NEAR(v1[1], 0.489260, 5e-6);
  const Vector2 v5 = SimulateRobotHeld(p, {0.3, 0.5}, 5.0);
  EXPECT_NEAR(v5[0], 0.293240, 5e-6);
  EXPECT_NEAR(v5[1], 0.506903, 5e-6);
  const Vector2 straight = SimulateRobotHeld(p, {0.5, 0.0}, 1.0);
  const double analytic = 0.5 / p.phi[3] * (1.0 - std::exp(-p.phi[3] * 1.0 / p.phi[0]));
  EXPECT_NEAR(straight[0], analytic, 1e-9);
  EXPECT_NEAR(straight[0], 0.45784222, 1e-8);
}

TEST(RobotDynamics, ParameterVectorRoundTripsInThePapersOrder) {
  const RobotParams p = RobotParams::Pioneer3AT();
  const auto vec = p.ToVector();
  EXPECT_DOUBLE_EQ(vec[0], 0.4072);
  EXPECT_DOUBLE_EQ(vec[2], -0.0287);
  EXPECT_DOUBLE_EQ(vec[5], 0.9865);
  EXPECT_EQ(RobotParams::FromVector(vec), p);
  EXPECT_EQ(RobotParams::kNames[3], "phi4");
}

TEST(RobotDynamics, RejectsNonPositiveInertia) {
  RobotParams p = RobotParams::Pioneer3AT();
  std::string error;
  EXPECT_TRUE(p.IsValid(&error));
  p.phi[1] = -0.1;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("phi2"), std::string::npos);
  p = RobotParams::Pioneer3AT();
  p.phi[4] = std::nan("");
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("phi5"), std::string::npos);
}

TEST(RobotDynamics, AnalyticJacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    RobotParams p = RobotParams::Pioneer3AT();
    for (double& phi : p.phi) phi *= 1.0 + 0.3 * uni(rng);
    const Vector2 v(uni(rng), 2 * uni(rng));
    const Vector2 v_d(uni(rng), 2 * uni(rng));
    const Eigen::Matrix2d J_v = RobotAccelerationJacobianVelocity(p, v);
    const auto J_phi = RobotAccelerationJacobianParams(p, v, v_d);
    const double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
      Vector2 dv = Vector2::Zero();
      dv[j] = h;
      const Vector2 numeric =
          (RobotAcceleration(p, v + dv, v_d) - RobotAcceleration(p, v - dv, v_d)) / (2 * h);
      EXPECT_LT((numeric - J_v.col(j)).norm(), 1e-6 * (1 + numeric.norm()));
    }
    for (int j = 0; j < RobotParams::kSize; ++j) {
      RobotParams plus = p, minus = p;
      plus.phi[j] += h;
      minus.phi[j] -= h;
      const Vector2 numeric =
          (RobotAcceleration(plus, v, v_d) - RobotAcceleration(minus, v, v_d)) / (2 * h);
      EXPECT_LT((numeric - J_phi.col(j)).norm(), 1e-6 * (1 + numeric.norm()))
          << "d v̇ / d " << RobotParams::kNames[j];
    }
  }
}

TEST(RobotDynamics, RegressorReproducesTheCommand) {
  // Linear-in-φ form: Y(v, v̇) φ = v_D when v̇ is the model's acceleration.
  const RobotParams p = RobotParams::Pioneer3AT();
  const Vector2 v(0.4, -0.7), v_d(0.2, 0.9);
  const Vector2 a = RobotAcceleration(p, v, v_d);
  const Vector2 reconstructed = RobotRegressor(v, a) * p.ToVector();
  EXPECT_NEAR(reconstructed[0], v_d[0], 1e-12);
  EXPECT_NEAR(reconstructed[1], v_d[1], 1e-12);
  EXPECT_LT((RobotInertiaTimes(p, a) + RobotEta(p, v) - v_d).norm(), 1e-12);
}

TEST(RobotDynamics, HandWrittenJacobiansEqualTheDualDerivativesOfTheOneDefinition) {
  // ∂v̇/∂v and ∂v̇/∂φ are written in closed form for speed; here they are compared, bit for bit,
  // with the Dual derivatives of the templated eq. 33–34 (RobotAccelerationOf), and v̇ with its
  // double instantiation. Y and the unicycle Jacobian come from the template; they are compared
  // with the closed forms they replaced (in those forms' rounding).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    RobotParams p = RobotParams::Pioneer3AT();
    for (double& phi : p.phi) phi *= 1.0 + 0.5 * uni(rng);
    const double u = uni(rng), w = 3 * uni(rng), psi = 4 * uni(rng);
    const Vector2 v(u, w), v_d(uni(rng), 2 * uni(rng)), v_dot(uni(rng), 2 * uni(rng));
    const auto a = RobotAccelerationOf(p.phi, u, w, v_d[0], v_d[1]);
    EXPECT_EQ(RobotAcceleration(p, v, v_d), Vector2(a[0], a[1]));

    using D2 = Dual<2>;
    const auto dv =
        RobotAccelerationOf(p.phi, D2::Variable(u, 0), D2::Variable(w, 1), v_d[0], v_d[1]);
    const Eigen::Matrix2d J_v = RobotAccelerationJacobianVelocity(p, v);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(dv[i].v, a[i]);
      for (int j = 0; j < 2; ++j) EXPECT_EQ(J_v(i, j), dv[i].d[j]) << "d v̇" << i << " / d v" << j;
    }

    using D6 = Dual<RobotParams::kSize>;
    std::array<D6, RobotParams::kSize> phi;
    for (int j = 0; j < RobotParams::kSize; ++j) phi[j] = D6::Variable(p.phi[j], j);
    const auto dphi = RobotAccelerationOf(phi, u, w, v_d[0], v_d[1]);
    const auto J_phi = RobotAccelerationJacobianParams(p, v, v_d);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(dphi[i].v, a[i]);
      for (int j = 0; j < RobotParams::kSize; ++j) {
        EXPECT_EQ(J_phi(i, j), dphi[i].d[j]) << "d v̇" << i << " / d " << RobotParams::kNames[j];
      }
    }

    Eigen::Matrix<double, 2, RobotParams::kSize> Y;
    Y << v_dot[0], 0.0, -w * w, u, 0.0, 0.0,  //
        0.0, v_dot[1], 0.0, 0.0, u * w, w;
    EXPECT_EQ(RobotRegressor(v, v_dot), Y);

    const UnicycleJacobian ju = UnicycleRatesJacobian(u, psi);
    EXPECT_EQ(ju.dx_du, std::cos(psi));
    EXPECT_EQ(ju.dx_dpsi, -u * std::sin(psi));
    EXPECT_EQ(ju.dy_du, std::sin(psi));
    EXPECT_EQ(ju.dy_dpsi, u * std::cos(psi));
  }
}

TEST(RobotDynamics, UnicycleJacobianMatchesCentralDifferences) {
  const double h = 1e-6;
  for (double psi : {-2.5, -0.3, 0.0, 0.7, 2.9}) {
    for (double u : {-0.4, 0.0, 0.6}) {
      auto rates = [](double uu, double pp) { return UnicycleRates({0, 0, pp}, {uu, 0.2}); };
      const Eigen::Vector3d d_u = (rates(u + h, psi) - rates(u - h, psi)) / (2 * h);
      const Eigen::Vector3d d_psi = (rates(u, psi + h) - rates(u, psi - h)) / (2 * h);
      const UnicycleJacobian ju = UnicycleRatesJacobian(u, psi);
      EXPECT_NEAR(ju.dx_du, d_u[0], 1e-8);
      EXPECT_NEAR(ju.dy_du, d_u[1], 1e-8);
      EXPECT_NEAR(ju.dx_dpsi, d_psi[0], 1e-8);
      EXPECT_NEAR(ju.dy_dpsi, d_psi[1], 1e-8);
    }
  }
}

TEST(RobotDynamics, InverseDynamicsIsTheCompensationsFeedforward) {
  // v_D = M v̇ + η(v) (eq. 33 solved for v_D) is what eq. 37 sends for σ = v̇.
  const RobotParams p = RobotParams::Pioneer3AT();
  const Vector2 v(0.4, -0.7), sigma(0.3, 0.2);
  const auto v_d = RobotInverseDynamicsOf(p.phi, v[0], v[1], sigma[0], sigma[1]);
  const Vector2 expected = RobotInertiaTimes(p, sigma) + RobotEta(p, v);
  EXPECT_EQ(v_d[0], expected[0]);
  EXPECT_EQ(v_d[1], expected[1]);
}

TEST(Kinematics, UnicycleRatesAndAngleWrapping) {
  const Eigen::Vector3d r = UnicycleRates({0, 0, test::kPi / 2}, {2.0, 0.3});
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(r[2], 0.3);
  EXPECT_NEAR(WrapAngle(3 * test::kPi / 2), -test::kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-test::kPi), test::kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-15);
}

// --- Admittance (eq. 1, Fig. 3) ----------------------------------------------------------------

TEST(Admittance, StepResponseIsTheAnalyticFirstOrderResponse) {
  // Fig. 3: f_H = 1 (normalised, i.e. one force_scale), θ̃ = 0, several M_h with D_h = 1, and
  // several D_h. The exact ZOH discretisation equals the analytic response at every sample.
  for (double mass : {0.05, 0.1, 0.3, 0.5, 1.0}) {
    for (double damping : {0.5, 1.0, 2.0}) {
      AdmittanceParams params{mass, damping, 100.0};
      const double dt = 0.01;
      DiscreteAdmittance admittance(params, dt);
      for (int k = 1; k <= 500; ++k) {
        const double u = admittance.Step(100.0, 0.0);
        const double expected = AdmittanceStepResponse(params, 100.0, k * dt);
        ASSERT_NEAR(u, expected, 1e-12) << "M_h=" << mass << " D_h=" << damping << " k=" << k;
      }
      // Steady state f/D, and the time constant M/D: 63.2 % reached at t = M/D.
      EXPECT_NEAR(AdmittanceStepResponse(params, 100.0, 40 * mass / damping), 1.0 / damping, 1e-12);
      EXPECT_NEAR(AdmittanceStepResponse(params, 100.0, mass / damping),
                  (1 - std::exp(-1.0)) / damping, 1e-12);
    }
  }
}

TEST(Admittance, SmallerMassConvergesFaster) {
  // The paper's reading of Fig. 3: when M_h decreases (D_h = 1) u_VIFH converges sooner.
  const double t = 0.2;
  double previous = 0.0;
  for (double mass : {1.0, 0.5, 0.2, 0.1}) {
    const double u = AdmittanceStepResponse({mass, 1.0, 100.0}, 100.0, t);
    EXPECT_GT(u, previous);
    previous = u;
  }
}

TEST(Admittance, ContinuousRateMatchesTheDiscreteForm) {
  const AdmittanceParams params{0.1, 1.0, 100.0};
  std::function<Eigen::Matrix<double, 1, 1>(double, const Eigen::Matrix<double, 1, 1>&)> f =
      [&](double, const Eigen::Matrix<double, 1, 1>& u) {
        return Eigen::Matrix<double, 1, 1>(AdmittanceRate(params, u[0], 40.0, 0.5));
      };
  Eigen::Matrix<double, 1, 1> u = Eigen::Matrix<double, 1, 1>::Zero();
  for (int k = 0; k < 1000; ++k) u = Rk4Step(f, k * 1e-4, u, 1e-4);
  DiscreteAdmittance discrete(params, 0.1);
  EXPECT_NEAR(discrete.Step(40.0, 0.5), u[0], 1e-9);
  // cos θ̃ scales the steady state: a push sideways (θ̃ = 90°) commands nothing.
  DiscreteAdmittance sideways(params, 0.1);
  for (int k = 0; k < 50; ++k) sideways.Step(50.0, test::kPi / 2);
  EXPECT_NEAR(sideways.value(), 0.0, 1e-12);
}

TEST(Admittance, ZeroOrderHoldCoefficientsInvertAndDriveTheDiscreteForm) {
  // The one zero-order-hold form of eq. 1: a, b from M_h, D_h and back (person identification
  // fits a, b), and its free run is DiscreteAdmittance's response to the same input.
  const AdmittanceParams params{0.3, 1.7, 80.0};
  const double dt = 0.1;
  const AdmittanceZoh zoh = AdmittanceZohCoefficients(params, dt);
  EXPECT_EQ(zoh.a, AdmittanceZohDecay(params, dt));
  const AdmittanceParams back = AdmittanceFromZoh(zoh, dt, params.force_scale);
  EXPECT_NEAR(back.mass, params.mass, 1e-12);
  EXPECT_NEAR(back.damping, params.damping, 1e-12);
  EXPECT_EQ(back.force_scale, params.force_scale);

  std::vector<double> force, angle, w;
  for (int k = 0; k < 60; ++k) {
    force.push_back(40.0 + 30.0 * std::sin(0.2 * k));
    angle.push_back(0.4 * std::sin(0.05 * k));
    w.push_back(force.back() * std::cos(angle.back()));
  }
  std::vector<double> free_run;
  AdmittanceZohFreeRun(zoh, 0, w, 0.0, &free_run);
  DiscreteAdmittance discrete(params, dt);
  for (size_t k = 1; k < w.size(); ++k) {
    EXPECT_NEAR(free_run[k], discrete.Step(force[k], angle[k]), 1e-14) << k;  // u_k sees w_k
  }
  // With a delay of d samples u_k sees w_{k−d} (w_0 before the log).
  std::vector<double> delayed;
  AdmittanceZohFreeRun(zoh, 2, w, 0.0, &delayed);
  for (size_t k = 1; k < w.size(); ++k) {
    const double held = w[k >= 2 ? k - 2 : 0];
    EXPECT_EQ(delayed[k], AdmittanceZohStep(zoh.a, delayed[k - 1], zoh.b * held)) << k;
  }
}

TEST(Admittance, HumanForceIsPushMinusPull) {
  EXPECT_EQ(HumanForce(30.0, 0.0), 30.0);
  EXPECT_EQ(HumanForce(0.0, 12.5), -12.5);
  EXPECT_EQ(HumanForce(10.0, 4.0), 6.0);
}

// --- Obstacle field (eq. 2–8, Fig. 5, 16–17) -------------------------------------------------

ObstacleForces StaticForces(const ObstacleParams& params, const std::vector<double>& scan) {
  ControllerConfig::Laser laser;
  laser.num_beams = static_cast<int>(scan.size());
  ObstacleField field(params, laser, 0.1);
  ObstacleForces f;
  for (int k = 0; k < 3; ++k) f = field.Compute(scan);  // derivatives settle to zero
  return f;
}

TEST(ObstacleField, NothingInTheZoneGivesNoForce) {
  const ObstacleParams params;
  auto scan = EmptyScan(181);
  AddWallAhead(scan, 3.0);
  const ObstacleForces f = StaticForces(params, scan);
  EXPECT_EQ(f.f_n, 0.0);
  EXPECT_EQ(f.f_t, 0.0);
  EXPECT_EQ(f.u_obj, 0.0);
  EXPECT_EQ(f.omega_obj, 0.0);
}

TEST(ObstacleField, ObstacleAheadSlowsAndCloserSlowsMore) {
  const ObstacleParams params;
  double previous = 0.0;
  for (double d : {0.9, 0.7, 0.5, 0.3}) {
    auto scan = EmptyScan(181);
    AddDisc(scan, d + 0.2, 0.0, 0.2);
    const ObstacleForces f = StaticForces(params, scan);
    EXPECT_GT(f.u_obj, previous) << "distance " << d;
    EXPECT_NEAR(f.omega_obj, 0.0, 1e-9) << "a centred obstacle must not turn the robot";
    previous = f.u_obj;
  }
}

TEST(ObstacleField, ObstacleOnTheLeftTurnsRightAndViceVersa) {
  const ObstacleParams params;
  auto left = EmptyScan(181);
  AddDisc(left, 0.6, 0.35, 0.15);
  auto right = EmptyScan(181);
  AddDisc(right, 0.6, -0.35, 0.15);
  const ObstacleForces fl = StaticForces(params, left);
  const ObstacleForces fr = StaticForces(params, right);
  // ω_RC = … − ω_obj (eq. 14): ω_obj > 0 lowers ω_RC, i.e. turns the robot right (clockwise).
  EXPECT_GT(fl.omega_obj, 0.01);
  EXPECT_LT(fr.omega_obj, -0.01);
  EXPECT_NEAR(fl.omega_obj, -fr.omega_obj, 1e-9);
  EXPECT_NEAR(fl.f_n, fr.f_n, 1e-9);
  const KinematicReferences refs_left{0.5, 0.0, fl.u_obj, fl.omega_obj};
  EXPECT_LT(KinematicControlLaw(KinematicGains{}, refs_left, 0.0, 0.0)[1], 0.0);
}

TEST(ObstacleField, SymmetricSceneGivesNoTurn) {
  const ObstacleParams params;
  auto scan = EmptyScan(181);
  AddSideWalls(scan, 0.45, 0.45);
  AddWallAhead(scan, 0.8);
  const ObstacleForces f = StaticForces(params, scan);
  EXPECT_GT(f.f_n, 0.0);
  EXPECT_NEAR(f.f_t, 0.0, 1e-9);
  EXPECT_NEAR(f.omega_obj, 0.0, 1e-9);
}

TEST(ObstacleField, GaussianZoneMakesSideWallsMatterMuchLess) {
  // Fig. 16–17: in a corridor or a door frame, with the Gaussian zone f_N and f_T are much
  // smaller than without it. A 0.9 m door seen from its middle: walls 0.45 m each side; an
  // asymmetric corridor to get a non-zero f_T.
  ObstacleParams with_zone;
  ObstacleParams without_zone;
  without_zone.gaussian_zone = false;
  for (auto [left, right] : {std::pair{0.45, 0.45}, std::pair{0.4, 0.7}, std::pair{0.6, 0.3}}) {
    auto scan = EmptyScan(181);
    AddSideWalls(scan, left, right);
    const ObstacleForces a = StaticForces(with_zone, scan);
    const ObstacleForces b = StaticForces(without_zone, scan);
    EXPECT_GT(b.f_n, 0.0);
    EXPECT_LT(a.f_n, 0.2 * b.f_n) << "walls at " << left << ", " << right;
    if (left != right) {
      EXPECT_LT(std::abs(a.f_t), 0.2 * std::abs(b.f_t));
    }
  }
  // An obstacle straight ahead keeps most of its force: the zone weights the front.
  auto ahead = EmptyScan(181);
  AddDisc(ahead, 0.6, 0.0, 0.15);
  EXPECT_GT(StaticForces(with_zone, ahead).f_n, 0.5 * StaticForces(without_zone, ahead).f_n);
}

TEST(ObstacleField, ClosingObstaclePushesHarderThanAStillOne) {
  // Eq. 8 on time: D_m ẋ̃ adds force while the obstacle approaches.
  const ObstacleParams params;
  ObstacleField field(params, ControllerConfig::Laser{}, 0.1);
  ObstacleForces closing;
  for (double d : {0.9, 0.8, 0.7, 0.6}) {
    auto scan = EmptyScan(181);
    AddWallAhead(scan, d);
    closing = field.Compute(scan);
  }
  auto still = EmptyScan(181);
  AddWallAhead(still, 0.6);
  EXPECT_GT(closing.f_n, StaticForces(params, still).f_n);
}

// --- Kinematic controller (eq. 9–17) ---------------------------------------------------------

TEST(KinematicController, DesignConditionOfEq26) {
  // δ_ρ = u_R − u_RC (eq. 18); q_ρL = q_ρ tanh(k_Nρ) (eq. 25); eq. 26 holds iff q_ρL > |δ_ρ|.
  EXPECT_EQ(VelocityTrackingError(0.5, 0.45), 0.45 - 0.5);
  // To 4 ulp: a compiler may fold tanh(1) at compile time or fuse the multiply-subtract.
  EXPECT_DOUBLE_EQ(KinematicDesignBound(0.4, 1.0), 0.4 * std::tanh(1.0));
  EXPECT_DOUBLE_EQ(KinematicDesignMargin(0.4, 1.0, 0.35), 0.4 * std::tanh(1.0) - 0.35);
  EXPECT_EQ(KinematicDesignMargin(0.4, 1.0, -0.35), KinematicDesignMargin(0.4, 1.0, 0.35));
  EXPECT_GT(KinematicDesignMargin(0.4, 1.0, 0.2), 0.0);   // 0.4 tanh(1) = 0.305 > 0.2
  EXPECT_LT(KinematicDesignMargin(0.4, 1.0, 0.35), 0.0);  // < 0.35
  EXPECT_TRUE(std::isnan(KinematicDesignMargin(0.4, 1.0, std::nan(""))));
}

TEST(KinematicController, LyapunovFunctionDecreasesUnderPerfectTracking) {
  // Eq. 17: with u_R ≡ u_RC, ω_R ≡ ω_RC, V = ρ̃²/2 + θ̃²/2 decreases along every trajectory,
  // whatever the (time-varying) references.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const KinematicGains gains;
  for (int trial = 0; trial < 50; ++trial) {
    Vector2 err(3.0 * uni(rng), 3.0 * uni(rng));  // [ρ̃, θ̃]
    const double a1 = uni(rng), a2 = uni(rng), w1 = 2 + uni(rng);
    auto refs_at = [&](double t) {
      return KinematicReferences{0.5 + 0.3 * std::sin(w1 * t), a1 * std::cos(t),
                                 0.2 * (1 + std::sin(0.7 * t)), a2 * std::sin(2 * t)};
    };
    std::function<Vector2(double, const Vector2&)> f = [&](double t, const Vector2& e) {
      const KinematicReferences refs = refs_at(t);
      const Vector2 v = KinematicControlLaw(gains, refs, e[0], e[1]);  // perfect tracking
      return KinematicErrorRates(refs, v);
    };
    double previous = KinematicLyapunov(err[0], err[1]);
    const double v0 = previous;
    for (int k = 0; k < 2000; ++k) {
      err = Rk4Step(f, k * 0.01, err, 0.01);
      const double v = KinematicLyapunov(err[0], err[1]);
      ASSERT_LE(v, previous + 1e-15) << "trial " << trial << " step " << k;
      previous = v;
    }
    EXPECT_LT(previous, 1e-3 * v0 + 1e-12) << "errors converge to zero";
  }
}

TEST(KinematicController, ErrorDynamicsAreTheSaturatedFeedback) {
  // Closed loop under perfect tracking, eq. 18–19 with δ = 0: ρ̇̃ = −q_ρ tanh(k_ρ ρ̃ / q_ρ).
  const KinematicGains g;
  const KinematicReferences refs{0.4, 0.2, 0.1, -0.3};
  for (double rho : {-2.0, -0.1, 0.0, 0.3, 5.0}) {
    const Vector2 v = KinematicControlLaw(g, refs, rho, -rho);
    const Vector2 rates = KinematicErrorRates(refs, v);
    EXPECT_NEAR(rates[0], -g.q_rho * std::tanh(g.k_rho * rho / g.q_rho), 1e-12);
    EXPECT_NEAR(rates[1], -g.q_omega * std::tanh(-g.k_omega * rho / g.q_omega), 1e-12);
  }
}

TEST(KinematicController, ClampLimitsRho) {
  KinematicGains g;
  g.rho_limit = 0.5;
  KinematicController c(g, 0.1);
  double u_err = 0.0;
  for (int k = 0; k < 100; ++k) c.Update({0.7, 0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, {}, &u_err);
  EXPECT_DOUBLE_EQ(u_err, 0.7);
  EXPECT_DOUBLE_EQ(c.rho_err(), 0.5);
}

TEST(KinematicController, ConditionalIntegrationStopsWindupInTheHeldDirection) {
  // A blocked robot (u_R = 0) with a forward error: held forward, ρ̃ does not grow, but it still
  // unwinds (ũ < 0 is integrated); without anti-windup it grows as eq. 11 says.
  KinematicGains g;
  KinematicController held(g, 0.1);
  g.anti_windup = false;
  KinematicController literal(g, 0.1);
  for (int k = 0; k < 50; ++k) {
    held.Update({0.7, 0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, {.forward = true}, nullptr);
    literal.Update({0.7, 0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, {.forward = true}, nullptr);
  }
  EXPECT_EQ(held.rho_err(), 0.0);
  EXPECT_NEAR(literal.rho_err(), 1.0, 1e-12);  // at the clamp
  KinematicController unwinding(KinematicGains{}, 0.1);
  unwinding.Update({0.7, 0.0, 0.0, 0.0}, {0.0, 0.0}, 0.0, {}, nullptr);  // ρ̃ = 0.07
  unwinding.Update({0.0, 0.0, 0.0, 0.0}, {0.2, 0.0}, 0.0, {.forward = true}, nullptr);
  EXPECT_NEAR(unwinding.rho_err(), 0.07 - 0.02, 1e-12);
  // Nothing held: exactly eq. 11 (the Lyapunov argument of eq. 15–17 is unchanged).
  KinematicController free_running(KinematicGains{}, 0.1);
  free_running.Update({0.5, 0.0, 0.1, 0.0}, {0.1, 0.0}, 0.0, {}, nullptr);
  EXPECT_NEAR(free_running.rho_err(), 0.1 * (0.5 - 0.1 - 0.1), 1e-15);
}

// --- Dynamic compensation (eq. 37–41) --------------------------------------------------------

struct TrackingResult {
  double final_error;
  double max_error;
};

// Continuous closed loop: robot (eq. 33) driven by v_D of eq. 37 built on `model` φ, while the
// true robot has `truth` φ; v_C(t) a smooth reference with analytic derivative.
TrackingResult TrackContinuous(const RobotParams& truth, const RobotParams& model,
                               double duration) {
  const DynamicGains gains;
  auto v_c = [](double t) {
    return Vector2(0.4 + 0.2 * std::sin(0.8 * t), 0.6 * std::cos(0.5 * t));
  };
  auto v_c_dot = [](double t) {
    return Vector2(0.16 * std::cos(0.8 * t), -0.3 * std::sin(0.5 * t));
  };
  std::function<Vector2(double, const Vector2&)> f = [&](double t, const Vector2& v) {
    const Vector2 v_d = DynamicCompensationLaw(model, gains, v_c(t), v_c_dot(t), v);
    return RobotAcceleration(truth, v, v_d);
  };
  Vector2 v(0.0, 0.0);
  TrackingResult r{0.0, 0.0};
  const double h = 1e-3;
  const int steps = static_cast<int>(duration / h);
  for (int k = 0; k < steps; ++k) {
    v = Rk4Step(f, k * h, v, h);
    r.max_error = std::max(r.max_error, (v_c((k + 1) * h) - v).norm());
  }
  r.final_error = (v_c(steps * h) - v).norm();
  return r;
}

TEST(DynamicCompensation, ExactParametersMakeTheRobotFollowTheReference) {
  const RobotParams p = RobotParams::Pioneer3AT();
  const TrackingResult r = TrackContinuous(p, p, 20.0);
  EXPECT_LT(r.final_error, 1e-6);  // ṽ → 0 (eq. 41)
}

TEST(DynamicCompensation, WrongParametersStayBounded) {
  // ±25 % on every φ, all together and at random per parameter. (Overestimating the damping
  // terms φ4, φ6 by much more turns η into positive feedback that the saturated tanh term
  // cannot beat: docs/model.md.)
  const RobotParams truth = RobotParams::Pioneer3AT();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.75, 1.25);
  for (int trial = 0; trial < 12; ++trial) {
    RobotParams wrong = truth;
    const double common = trial < 4 ? std::array{0.75, 0.9, 1.1, 1.25}[trial] : 0.0;
    for (double& phi : wrong.phi) phi *= trial < 4 ? common : uni(rng);
    const TrackingResult r = TrackContinuous(truth, wrong, 30.0);
    EXPECT_TRUE(std::isfinite(r.final_error)) << "trial " << trial;
    EXPECT_LT(r.max_error, 0.8) << "trial " << trial;
    EXPECT_LT(r.final_error, 0.3) << "trial " << trial;
  }
}

TEST(DynamicCompensation, SampledCompensatorTracksAStep) {
  // The discrete form used at runtime (T = 0.1 s, ZOH on v_D) settles on a constant v_C.
  const RobotParams p = RobotParams::Pioneer3AT();
  DynamicCompensator comp(p, DynamicGains{}, 0.1);
  Vector2 v = Vector2::Zero();
  const Vector2 v_c(0.5, 0.8);
  for (int k = 0; k < 100; ++k) {
    const Vector2 v_d = comp.Update(v_c, v);
    Vector2 x = v;
    std::function<Vector2(double, const Vector2&)> f = [&](double, const Vector2& s) {
      return RobotAcceleration(p, s, v_d);
    };
    for (int j = 0; j < 100; ++j) x = Rk4Step(f, 0.0, x, 1e-3);
    v = x;
  }
  EXPECT_LT((v_c - v).norm(), 1e-6);
}

// --- α-β-γ filter (Kalata 1984) ----------------------------------------------------------------

TEST(AbgFilter, FollowsConstantAccelerationWithoutSteadyStateError) {
  const AbgGains gains;  // Kalata's optimal relations at α = 0.5
  const double dt = 0.1;
  AbgFilter filter(gains, dt);
  const double x0 = 2.0, v0 = -0.5, a = 0.8;
  for (int k = 0; k <= 400; ++k) {
    const double t = k * dt;
    filter.Update(x0 + v0 * t + 0.5 * a * t * t);
  }
  const double t = 400 * dt;
  EXPECT_NEAR(filter.position(), x0 + v0 * t + 0.5 * a * t * t, 1e-8);
  EXPECT_NEAR(filter.rate(), v0 + a * t, 1e-7);
  EXPECT_NEAR(filter.acceleration(), a, 1e-6);
}

TEST(AbgFilter, ReducesWhiteNoise) {
  AbgFilter filter(AbgGains{}, 0.1);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  double sum_sq = 0.0;
  int count = 0;
  for (int k = 0; k < 5000; ++k) {
    filter.Update(10.0 + noise(rng));
    if (k > 100) sum_sq += (filter.position() - 10.0) * (filter.position() - 10.0), ++count;
  }
  EXPECT_LT(std::sqrt(sum_sq / count), 0.8);
}

// Eq. 2–3 weighted per degree of beam width (a Riemann sum of the angular integral): the same
// scene gives nearly the same forces with 181, 361 and 721 beams over 180°, for scenes from a
// 16 cm pole to a wall, ahead and aside, with and without the Gaussian zone.
TEST(ObstacleField, ForcesDoNotDependOnTheBeamCount) {
  struct Scene {
    const char* name;
    void (*add)(std::vector<double>&);
  };
  const Scene scenes[] = {
      {"pole ahead", [](std::vector<double>& s) { test::AddDisc(s, 0.7, 0.0, 0.08); }},
      {"pole aside", [](std::vector<double>& s) { test::AddDisc(s, 0.7, 0.2, 0.08); }},
      {"bin left", [](std::vector<double>& s) { test::AddDisc(s, 0.6, 0.5, 0.25); }},
      {"wall", [](std::vector<double>& s) { test::AddWallAhead(s, 0.6); }},
      {"corridor", [](std::vector<double>& s) { test::AddSideWalls(s, 0.5, 0.7); }},
  };
  for (bool gaussian : {true, false}) {
    for (const Scene& scene : scenes) {
      double f_n[3], f_t[3];
      const int beam_counts[3] = {181, 361, 721};
      for (int b = 0; b < 3; ++b) {
        ControllerConfig::Laser laser;
        laser.num_beams = beam_counts[b];
        ObstacleParams params;
        params.gaussian_zone = gaussian;
        ObstacleField field(params, laser, 0.1);
        std::vector<double> scan = test::EmptyScan(laser.num_beams);
        scene.add(scan);
        const ObstacleForces forces = field.Compute(scan);
        f_n[b] = forces.f_n;
        f_t[b] = forces.f_t;
      }
      SCOPED_TRACE(std::string(scene.name) + (gaussian ? ", Gaussian zone" : ", no zone"));
      EXPECT_GT(f_n[0], 0.0);  // the scene is inside d_L: there is a force to compare
      // A 16 cm pole 0.7 m away spans 13 beams of 181: one beam more or less at its edges is
      // about 4 %. Summing per beam (the literal eq. 2–3) would double and quadruple the forces.
      const double scale = std::max(std::abs(f_n[0]), std::abs(f_t[0]));
      for (int b = 1; b < 3; ++b) {
        EXPECT_NEAR(f_n[b], f_n[0], 0.06 * scale) << beam_counts[b] << " beams";
        EXPECT_NEAR(f_t[b], f_t[0], 0.06 * scale) << beam_counts[b] << " beams";
      }
    }
  }
}

}  // namespace
}  // namespace phri
