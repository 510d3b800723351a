#include "phri/synthetic/robot_log_generator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "phri/model/robot_simulation.h"
#include "phri/sim/random.h"
#include "phri/util/enum_names.h"

namespace phri {
namespace {

// Independent random streams of one seed, so e.g. changing the noise level keeps the commands.
enum Stream : std::uint64_t { kCommands = 11, kNoiseU = 12, kNoiseOmega = 13, kJitter = 14 };

constexpr double kTwoPi = 2.0 * std::numbers::pi;

constexpr EnumName<ExcitationType> kExcitationNames[] = {{ExcitationType::kSteps, "steps"},
                                                         {ExcitationType::kMultisine, "multisine"},
                                                         {ExcitationType::kChirp, "chirp"}};

}  // namespace

const char* ToString(ExcitationType type) { return NameOf(kExcitationNames, type); }

bool ParseExcitationType(const std::string& name, ExcitationType* type) {
  const std::optional<ExcitationType> named = ValueNamed(kExcitationNames, name);
  if (named) *type = *named;
  return named.has_value();
}

bool ExcitationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "excitation: " + message;
    return false;
  };
  if (!(rate_hz > 0.0 && rate_hz <= 10000.0)) return fail("rate_hz must be in (0, 10000]");
  if (!(duration_s > 0.0 && duration_s * rate_hz <= 1e7)) {
    return fail("duration_s must be > 0 (and at most 1e7 samples)");
  }
  for (double v : {u_mean, u_amplitude, omega_mean, omega_amplitude}) {
    if (!std::isfinite(v)) return fail("means and amplitudes must be finite");
  }
  if (u_amplitude < 0.0 || omega_amplitude < 0.0) return fail("amplitudes must be >= 0");
  if (!(min_hold_s > 0.0 && max_hold_s >= min_hold_s)) {
    return fail("need 0 < min_hold_s <= max_hold_s");
  }
  if (!(min_frequency_hz > 0.0 && max_frequency_hz >= min_frequency_hz)) {
    return fail("need 0 < min_frequency_hz <= max_frequency_hz");
  }
  if (num_sines < 1 || num_sines > 1000) return fail("num_sines must be in [1, 1000]");
  if (!(time_jitter >= 0.0 && time_jitter < 1.0)) return fail("time_jitter must be in [0, 1)");
  return true;
}

bool RobotLogOptions::IsValid(std::string* error) const {
  if (!excitation.IsValid(error)) return false;
  std::string inner;
  if (!phi.IsValid(&inner)) {
    if (error) *error = "phi: " + inner;
    return false;
  }
  if (!(delay_s >= 0.0 && std::isfinite(delay_s))) {
    if (error) *error = "delay must be finite and >= 0";
    return false;
  }
  if (!(noise_u >= 0.0 && noise_omega >= 0.0 && std::isfinite(noise_u) &&
        std::isfinite(noise_omega))) {
    if (error) *error = "noise levels must be finite and >= 0";
    return false;
  }
  return true;
}

Dataset GenerateRobotLog(const RobotLogOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("phri generate: " + error);
  const ExcitationOptions& x = options.excitation;
  const double dt = 1.0 / x.rate_hz;
  const int n = static_cast<int>(std::floor(x.duration_s * x.rate_hz + 1e-9)) + 1;

  Dataset log;
  log.source = "phri generate (" + std::string(ToString(x.type)) + ", seed " +
               std::to_string(options.seed) + ")";
  std::vector<double>& t = log.t;
  t.resize(n);
  Random jitter(options.seed, kJitter);
  for (int k = 0; k < n; ++k) {
    t[k] = k * dt;
    if (k > 0 && x.time_jitter > 0.0) t[k] += (jitter.Uniform() - 0.5) * x.time_jitter * dt;
  }

  std::vector<double> u_ref(n), omega_ref(n);
  Random rng(options.seed, kCommands);
  switch (x.type) {
    case ExcitationType::kSteps: {
      double next_u = 0.0, next_w = 0.0, level_u = 0.0, level_w = 0.0;
      // u and ω switch at independent random instants, so they are not correlated.
      for (int k = 0; k < n; ++k) {
        if (t[k] >= next_u) {
          level_u = x.u_mean + x.u_amplitude * (2.0 * rng.Uniform() - 1.0);
          next_u = t[k] + x.min_hold_s + (x.max_hold_s - x.min_hold_s) * rng.Uniform();
        }
        if (t[k] >= next_w) {
          level_w = x.omega_mean + x.omega_amplitude * (2.0 * rng.Uniform() - 1.0);
          next_w = t[k] + x.min_hold_s + (x.max_hold_s - x.min_hold_s) * rng.Uniform();
        }
        u_ref[k] = level_u;
        omega_ref[k] = level_w;
      }
      break;
    }
    case ExcitationType::kMultisine: {
      // 2·num_sines log-spaced frequencies, alternately assigned to u and ω; random phases;
      // scaled so the peak equals the amplitude.
      const int m = 2 * x.num_sines;
      std::vector<double> f(m), phase(m);
      for (int i = 0; i < m; ++i) {
        f[i] = m == 1 ? x.min_frequency_hz
                      : x.min_frequency_hz * std::pow(x.max_frequency_hz / x.min_frequency_hz,
                                                      static_cast<double>(i) / (m - 1));
        phase[i] = kTwoPi * rng.Uniform();
      }
      std::vector<double> su(n, 0.0), sw(n, 0.0);
      for (int k = 0; k < n; ++k) {
        for (int i = 0; i < m; ++i) {
          (i % 2 == 0 ? su : sw)[k] += std::sin(kTwoPi * f[i] * t[k] + phase[i]);
        }
      }
      auto peak = [](const std::vector<double>& v) {
        double p = 0.0;
        for (double e : v) p = std::max(p, std::abs(e));
        return p > 0.0 ? p : 1.0;
      };
      const double pu = peak(su), pw = peak(sw);
      for (int k = 0; k < n; ++k) {
        u_ref[k] = x.u_mean + x.u_amplitude * su[k] / pu;
        omega_ref[k] = x.omega_mean + x.omega_amplitude * sw[k] / pw;
      }
      break;
    }
    case ExcitationType::kChirp: {
      const double T = std::max(t.back(), dt);
      const double f0 = x.min_frequency_hz, f1 = x.max_frequency_hz;
      for (int k = 0; k < n; ++k) {
        const double s = t[k];
        // Phase of a linear sweep f(s) = f0 + (f1 − f0) s / T, up for u and down for ω.
        const double up = kTwoPi * (f0 * s + 0.5 * (f1 - f0) * s * s / T);
        const double down = kTwoPi * (f1 * s - 0.5 * (f1 - f0) * s * s / T);
        u_ref[k] = x.u_mean + x.u_amplitude * std::sin(up);
        omega_ref[k] = x.omega_mean + x.omega_amplitude * std::sin(down);
      }
      break;
    }
  }

  RobotSimulationInput input;
  input.t = t;
  input.u_ref = u_ref;
  input.omega_ref = omega_ref;
  input.initial_velocity = options.initial_velocity;
  input.initial_pose = options.initial_pose;
  RobotSimulationOptions sim;
  sim.delay = options.delay_s;
  sim.integrate_pose = true;
  sim.relative_tolerance = 1e-10;
  sim.absolute_tolerance = 1e-12;
  const RobotSimulationResult r = SimulateRobot(options.phi, input, sim);
  if (!r.ok()) throw std::runtime_error("phri generate: simulation failed: " + r.message);

  std::vector<double> u(n), omega(n), px(n), py(n), psi(n);
  Random noise_u(options.seed, kNoiseU), noise_w(options.seed, kNoiseOmega);
  for (int k = 0; k < n; ++k) {
    u[k] = r.velocity(k, 0) + options.noise_u * noise_u.Gaussian();
    omega[k] = r.velocity(k, 1) + options.noise_omega * noise_w.Gaussian();
    px[k] = r.pose(k, 0);
    py[k] = r.pose(k, 1);
    psi[k] = WrapAngle(r.pose(k, 2));
  }
  log.signals["u_ref"] = std::move(u_ref);
  log.signals["omega_ref"] = std::move(omega_ref);
  log.signals["u"] = std::move(u);
  log.signals["omega"] = std::move(omega);
  log.signals["x"] = std::move(px);
  log.signals["y"] = std::move(py);
  log.signals["psi"] = std::move(psi);
  log.num_commands = 0;  // every row carries its command
  return log;
}

}  // namespace phri
