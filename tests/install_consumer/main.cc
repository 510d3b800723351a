// Simulates the Pioneer 3AT model for 5 s of a constant command through phri::core (CVODES)
// and checks every sample against the closed-form solution.
#include <cmath>
#include <cstdio>
#include <vector>

#include "phri/model/robot_simulation.h"

int main() {
  const phri::RobotParams phi = phri::RobotParams::Pioneer3AT();
  std::vector<double> t, u_ref, omega_ref;
  for (int k = 0; k <= 50; ++k) {
    t.push_back(0.1 * k);
    u_ref.push_back(0.3);
    omega_ref.push_back(0.0);
  }
  phri::RobotSimulationInput input;
  input.t = t;
  input.u_ref = u_ref;
  input.omega_ref = omega_ref;
  const phri::RobotSimulationResult r = phri::SimulateRobot(phi, input);
  if (!r.ok()) {
    std::fprintf(stderr, "simulate_robot: %s\n", r.message.c_str());
    return 1;
  }
  // Without rotation (ω = 0) the model's u-equation is u' = (u_ref − φ4 u) / φ1, so from rest
  // u(t) = (u_ref / φ4) (1 − exp(−φ4 t / φ1)).
  double worst = 0.0;
  for (int k = 0; k < static_cast<int>(t.size()); ++k) {
    const double exact = 0.3 / phi.phi[3] * (1.0 - std::exp(-phi.phi[3] * t[k] / phi.phi[0]));
    worst = std::fmax(worst, std::abs(r.velocity(k, 0) - exact));
  }
  std::printf("u(5 s) = %.6f, largest error against the closed form %.2e, %ld CVODES steps\n",
              r.velocity(r.velocity.rows() - 1, 0), worst, r.num_steps);
  return worst < 1e-6 ? 0 : 1;
}
