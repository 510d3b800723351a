// The runtime controller that runs on the robot (and, unchanged, inside the simulator):
// sensor frame → α-β-γ filters → admittance (eq. 1) → obstacle field (eq. 2–8) → kinematic
// controller (eq. 9–14) → dynamic compensation (eq. 37–38) → saturated command v_D → collision
// monitor (not in the paper: scales v_D so the robot can always stop before contact).
//
// Real-time safe: the constructor allocates everything; Update() never allocates and never
// throws. Invalid input commands a safe stop (v_D = 0), resets the internal states so that the
// robot does not lurch when valid data returns, and reports why in ControlOutput::status.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/control/collision_monitor.h"
#include "phri/model/abg_filter.h"
#include "phri/model/admittance.h"
#include "phri/model/dynamic_compensation.h"
#include "phri/model/kinematic_controller.h"
#include "phri/model/obstacle_field.h"

namespace phri {

/// One sample of every sensor the controller reads.
struct SensorFrame {
  double stamp = 0.0;      // [s] time the data was taken (monotonic clock)
  double f_push = 0.0;     // [N] push sensor f_Ht, 0…sensors.force_range
  double f_pull = 0.0;     // [N] pull sensor f_Hr, 0…sensors.force_range
  double bar_angle = 0.0;  // [rad] bar angle relative to the heading; > 0: the person wants left
  double u = 0.0;          // [m/s] measured linear velocity u_R (odometry)
  double omega = 0.0;      // [rad/s] measured angular velocity ω_R (odometry)
  double heading = 0.0;  // [rad] odometry heading ψ, used for the rate ω_B of the desired heading
  std::span<const double> ranges;  // [m] laser.num_beams ranges, beam 0 at 0° (right) … 180°
};

enum class ControllerStatus : std::uint8_t {
  kOk = 0,
  kMissingFrame,     // UpdateWithoutFrame(): no data arrived this cycle
  kStaleFrame,       // now − stamp > stale_timeout, or the stamp went backwards
  kInvalidForce,     // NaN/Inf or outside 0…force_range
  kInvalidBarAngle,  // NaN/Inf or |angle| > bar_angle_range
  kInvalidOdometry,  // NaN/Inf or implausible u, ω, heading
  kInvalidScan,      // a beam NaN, negative, below min_range or above max_range (+inf allowed)
  kScanSizeMismatch,
  kNumericalFault,  // the computed command was not finite (cannot happen with a valid config)
};

/// Human-readable name of a status ("ok", "stale_frame", …), for logs.
const char* ToString(ControllerStatus status);

/// The command and every intermediate signal, for logging and plots.
struct ControlOutput {
  double u_d = 0.0;      // [m/s] command to the robot (saturated, then limited by the monitor)
  double omega_d = 0.0;  // [rad/s]
  ControllerStatus status = ControllerStatus::kOk;
  bool saturated = false;   // v_C or v_D hit a limit
  MonitorResult monitor;    // what the collision monitor did (limited, reverse_limited, scale)
  double f_h = 0.0;         // [N] filtered f_Ht − f_Hr
  double theta_err = 0.0;   // θ̃ [rad], filtered bar angle
  double omega_b = 0.0;     // ω_B [rad/s], rate of the desired heading
  double u_vifh = 0.0;      // u_VIFH [m/s] (eq. 1)
  ObstacleForces obstacle;  // f_N, f_T, u_obj, ω_obj (eq. 2–5)
  double u_err = 0.0;       // ũ [m/s] (eq. 9)
  double rho_err = 0.0;     // ρ̃ [m] (eq. 11)
  double u_rc = 0.0;        // u_RC [m/s] (eq. 13)
  double omega_rc = 0.0;    // ω_RC [rad/s] (eq. 14)
};

class Controller {
 public:
  /// Throws std::invalid_argument with every reason when the configuration fails ValidateConfig:
  /// a configuration that fails validation cannot build a controller.
  explicit Controller(const ControllerConfig& config);

  /// One control cycle at time `now` [s]. Never throws, never allocates.
  ControlOutput Update(const SensorFrame& frame, double now) noexcept;
  /// A cycle in which no frame arrived: commands a safe stop.
  ControlOutput UpdateWithoutFrame(double now) noexcept;

  /// Back to the initial state (as after construction).
  void Reset() noexcept;

  const ControllerConfig& config() const { return config_; }

 private:
  ControllerStatus Validate(const SensorFrame& frame, double now) const noexcept;
  ControlOutput SafeStop(ControllerStatus status) noexcept;

  ControllerConfig config_;
  AbgFilter force_filter_;
  AbgFilter bar_angle_filter_;
  AbgFilter heading_filter_;  // filters the desired heading ψ + θ̃ to estimate ω_B
  DiscreteAdmittance admittance_;
  ObstacleField obstacle_field_;
  KinematicController kinematic_;
  DynamicCompensator dynamic_;
  CollisionMonitor monitor_;
  IntegrationHold hold_;  // directions the last command was held back in (anti-windup)
  Pose2 odometry_;        // dead-reckoned pose for the monitor's memory of scan points
  double previous_u_ = 0.0;
  bool has_previous_ = false;
  double previous_stamp_ = 0.0;
  double desired_heading_ = 0.0;  // unwrapped ψ + θ̃
  double previous_raw_heading_ = 0.0;
};

}  // namespace phri
