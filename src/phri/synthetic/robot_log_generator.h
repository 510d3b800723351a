// Synthetic robot logs with known answers (`phri generate`, tests, datasets/): an excitation
// command sequence, the model's free-run response through RobotSimulator (with an optional
// command delay), and Gaussian measurement noise on u and ω. The pose x, y, ψ is the noise-free
// unicycle integral. Deterministic for a given seed on every platform (phri::Random).
#pragma once

#include <cstdint>
#include <string>

#include "phri/io/dataset.h"
#include "phri/model/robot_dynamics.h"

namespace phri {

enum class ExcitationType {
  kSteps,      // multi-level random steps: levels uniform in mean ± amplitude, random holds
  kMultisine,  // sum of sines, log-spaced frequencies, random phases (u and ω interleaved)
  kChirp,      // linear frequency sweep, up for u and down for ω
};

/// "steps", "multisine", "chirp" ↔ ExcitationType. Parse returns false on an unknown name.
const char* ToString(ExcitationType type);
bool ParseExcitationType(const std::string& name, ExcitationType* type);

struct ExcitationOptions {
  ExcitationType type = ExcitationType::kSteps;
  double rate_hz = 10.0;                                   // command and sample rate
  double duration_s = 60.0;                                // t runs from 0 to duration
  double u_mean = 0.3, u_amplitude = 0.25;                 // [m/s]
  double omega_mean = 0.0, omega_amplitude = 1.0;          // [rad/s]
  double min_hold_s = 0.5, max_hold_s = 3.0;               // steps: hold time of each level
  double min_frequency_hz = 0.02, max_frequency_hz = 1.0;  // multisine, chirp
  int num_sines = 8;                                       // multisine: sines per output
  /// Fraction of the sample period by which timestamps are jittered (uniform ±½·jitter): 0 gives
  /// a uniform grid, e.g. 0.3 a realistic ROS log. Must be < 1 so time keeps increasing.
  double time_jitter = 0.0;

  bool IsValid(std::string* error = nullptr) const;
};

struct RobotLogOptions {
  ExcitationOptions excitation;
  RobotParams phi = RobotParams::Pioneer3AT();
  double delay_s = 0.0;                     // command delay of the simulated robot
  double noise_u = 0.0, noise_omega = 0.0;  // measurement noise σ [m/s], [rad/s]
  std::uint64_t seed = 1;
  Vector2 initial_velocity = Vector2::Zero();  // robot at rest by default
  Pose2 initial_pose;

  bool IsValid(std::string* error = nullptr) const;
};

/// Signals t, u_ref, omega_ref, u, omega, x, y, psi (ψ wrapped to (−π, π]), every row with a
/// command. Throws std::invalid_argument on invalid options and std::runtime_error if the
/// simulation fails (e.g. unstable φ).
Dataset GenerateRobotLog(const RobotLogOptions& options);

}  // namespace phri
