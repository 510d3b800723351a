// The typed configuration of the runtime controller. Every field is declared exactly once, in
// VisitConfigFields() below, with its key, default, bounds, unit and description; that one
// declaration drives loading, validation, saving (ROS 2 parameter YAML and JSON) and
// docs/config.md. See config_io.h for the file formats.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "phri/model/abg_filter.h"
#include "phri/model/admittance.h"
#include "phri/model/dynamic_compensation.h"
#include "phri/model/kinematic_controller.h"
#include "phri/model/laser_scan.h"
#include "phri/model/obstacle_field.h"
#include "phri/model/robot_dynamics.h"

namespace phri {

struct ControllerConfig {
  /// Controller sample time T [s]. ARIA's default cycle on a Pioneer is 100 ms.
  double sample_time = 0.1;

  /// Robot dynamic model φ1..φ6 (eq. 33–36).
  RobotParams robot = RobotParams::Pioneer3AT();

  /// Human intention admittance (eq. 1), model/admittance.h.
  using Human = AdmittanceParams;
  Human human;

  /// Kinematic controller (eq. 13–14), model/kinematic_controller.h.
  using Kinematic = KinematicGains;
  Kinematic kinematic;

  /// Dynamic compensation (eq. 37–38), model/dynamic_compensation.h.
  using Dynamic = DynamicGains;
  Dynamic dynamic;

  /// Obstacle field from the laser scan (eq. 2–8), model/obstacle_field.h.
  using Obstacle = ObstacleParams;
  Obstacle obstacle;

  /// Laser scanner geometry and validity range, model/laser_scan.h.
  using Laser = LaserParams;
  Laser laser;

  /// Collision monitor (not in the paper): the last stage before the command leaves. From the
  /// scan and the footprint it scales (u_D, ω_D) down so that the robot can always stop before
  /// its footprint, inflated by `margin`, reaches a scan point (docs/safety.md).
  struct Monitor {
    bool enabled = true;
    double deceleration = 0.7;    // [m/s²] braking deceleration the robot can achieve
    double latency = 0.0;         // [s] transport delay beyond the one sample a command is held
    double margin = 0.03;         // [m] footprint inflation kept free of scan points
    double reverse_speed = 0.15;  // [m/s] limit of backward motion (no laser behind)
    double footprint_length = 0.5;  // [m] robot rectangle along the heading (P3AT)
    double footprint_width = 0.5;   // [m]
    double footprint_offset = 0.0;  // [m] rectangle centre ahead of the reference point
    int memory_scans = 20;  // past scans kept (moved by odometry) for the blind sides and edges
    double payload_factor = 1.0;  // heaviest load carried, as its factor on φ1 (stopping lag)
    // Slow zone: within slowdown_distance along the arc, a scan point closer than
    // slowdown_clearance beyond the margin caps the forward speed (a narrow door, a wall ahead).
    double slowdown_clearance = 0.05;  // [m] 0: no slow zone
    double slowdown_distance = 1.0;   // [m] look-ahead along the arc (fastest corner's path)
    double slowdown_speed = 0.3;      // [m/s] forward speed cap inside the slow zone
    bool operator==(const Monitor&) const = default;
  } monitor;

  /// Sensor validity.
  struct Sensors {
    double force_range = 100.0;     // [N] each force sensor reads 0…range
    double bar_angle_range = 1.5708;  // [rad] |bar angle| beyond this is a fault
    double stale_timeout = 0.3;     // [s] a frame older than this after the last is stale
    double max_speed_reading = 2.0;  // [m/s] odometry beyond this is a fault
    double max_rate_reading = 6.0;   // [rad/s]
    bool operator==(const Sensors&) const = default;
  } sensors;

  /// Output limits (Pioneer 3AT datasheet: 0.7 m/s, 140°/s).
  struct Limits {
    double max_linear_speed = 0.7;     // [m/s]
    double max_angular_speed = 2.4435;  // [rad/s] = 140°/s
    bool operator==(const Limits&) const = default;
  } limits;

  /// α-β-γ filters for the force, the bar angle and ω_B (gains: model/abg_filter.h).
  struct Filters {
    AbgGains force;
    AbgGains bar_angle;
    bool operator==(const Filters&) const = default;
  } filters;

  bool operator==(const ControllerConfig&) const = default;
};

// clang-format off
/// The single declaration of every field. `visit(key, field, default, min, max, unit, desc)`
/// is called once per field, in this order (which is also the order of the files and the docs);
/// field types are double, int, bool and std::array<double, 2> (min/max apply per element; for
/// bools they are 0, 1 and unused). Bounds are inclusive. Keys are dotted paths: the groups of the
/// ROS 2 parameter file. Fields of one group must be declared contiguously.
template <class Config, class Visitor>
void VisitConfigFields(Config& c, Visitor&& visit) {
  const ControllerConfig d;  // defaults
  constexpr auto kPhiMin = RobotParams::kLowerBounds, kPhiMax = RobotParams::kUpperBounds;
  visit("sample_time", c.sample_time, d.sample_time, 1e-3, 1.0, "s", "Controller sample time T.");
  visit("robot.phi1", c.robot.phi[0], d.robot.phi[0], kPhiMin[0], kPhiMax[0], "s", "φ1: linear inertia term (eq. 36).");
  visit("robot.phi2", c.robot.phi[1], d.robot.phi[1], kPhiMin[1], kPhiMax[1], "s", "φ2: angular inertia term (eq. 36).");
  visit("robot.phi3", c.robot.phi[2], d.robot.phi[2], kPhiMin[2], kPhiMax[2], "s·m/rad²", "φ3: centripetal term in u̇ (eq. 34).");
  visit("robot.phi4", c.robot.phi[3], d.robot.phi[3], kPhiMin[3], kPhiMax[3], "1", "φ4: linear damping (eq. 34).");
  visit("robot.phi5", c.robot.phi[4], d.robot.phi[4], kPhiMin[4], kPhiMax[4], "s/m", "φ5: coupling term in ω̇ (eq. 34).");
  visit("robot.phi6", c.robot.phi[5], d.robot.phi[5], kPhiMin[5], kPhiMax[5], "1", "φ6: angular damping (eq. 34).");
  visit("human.mass", c.human.mass, d.human.mass, 1e-3, 10.0, "s", "M_h of eq. 1 (normalised force); SI mass = M_h·force_scale kg.");
  visit("human.damping", c.human.damping, d.human.damping, 1e-2, 100.0, "1", "D_h of eq. 1; SI damping = D_h·force_scale N·s/m.");
  visit("human.force_scale", c.human.force_scale, d.human.force_scale, 1.0, 1000.0, "N", "Force that maps to 1 unit in eq. 1 (the sensor range).");
  visit("kinematic.k_rho", c.kinematic.k_rho, d.kinematic.k_rho, 1e-3, 20.0, "1/s", "k_ρ of eq. 13.");
  visit("kinematic.q_rho", c.kinematic.q_rho, d.kinematic.q_rho, 1e-3, 5.0, "m/s", "q_ρ of eq. 13 (saturation of the ρ̃ term).");
  visit("kinematic.k_omega", c.kinematic.k_omega, d.kinematic.k_omega, 1e-3, 20.0, "1/s", "k_ω of eq. 14.");
  visit("kinematic.q_omega", c.kinematic.q_omega, d.kinematic.q_omega, 1e-3, 10.0, "rad/s", "q_ω of eq. 14 (saturation of the θ̃ term).");
  visit("kinematic.rho_limit", c.kinematic.rho_limit, d.kinematic.rho_limit, 1e-3, 100.0, "m", "Clamp on ρ̃ (not in the paper).");
  visit("kinematic.anti_windup", c.kinematic.anti_windup, d.kinematic.anti_windup, 0.0, 1.0, "-", "Conditional integration of ρ̃ (not in the paper): no integration that grows |ρ̃| while a limit, the obstacle field or the collision monitor holds the command back; false is eq. 11 literally.");
  visit("dynamic.enabled", c.dynamic.enabled, d.dynamic.enabled, 0.0, 1.0, "-", "Apply the dynamic compensation (eq. 37–38); false sends v_C directly.");
  visit("dynamic.q_d", c.dynamic.q_d, d.dynamic.q_d, 1e-3, 20.0, "1/s²", "Diagonal of Q_D (eq. 38), [u, ω].");
  visit("dynamic.k_d", c.dynamic.k_d, d.dynamic.k_d, 1e-3, 50.0, "1/s", "Diagonal of K_D (eq. 38), [u, ω].");
  visit("obstacle.enabled", c.obstacle.enabled, d.obstacle.enabled, 0.0, 1.0, "-", "Use the laser obstacle field (eq. 2–8).");
  visit("obstacle.gaussian_zone", c.obstacle.gaussian_zone, d.obstacle.gaussian_zone, 0.0, 1.0, "-", "Weight beams by the Gaussian zone y_g (eq. 6–7).");
  visit("obstacle.d_l", c.obstacle.d_l, d.obstacle.d_l, 0.05, 10.0, "m", "d_L: radius of the repulsion zone.");
  visit("obstacle.sigma_deg", c.obstacle.sigma_deg, d.obstacle.sigma_deg, 1.0, 360.0, "deg", "σ of the Gaussian zone (eq. 7).");
  visit("obstacle.m_m", c.obstacle.m_m, d.obstacle.m_m, 0.0, 10.0, "s²", "M_m of eq. 8.");
  visit("obstacle.d_m", c.obstacle.d_m, d.obstacle.d_m, 0.0, 10.0, "s", "D_m of eq. 8.");
  visit("obstacle.k_m", c.obstacle.k_m, d.obstacle.k_m, 0.0, 100.0, "1", "K_m of eq. 8.");
  visit("obstacle.f_n_max", c.obstacle.f_n_max, d.obstacle.f_n_max, 1e-3, 1e4, "m", "f_Nmax of eq. 2 (normalisation).");
  visit("obstacle.f_t_max", c.obstacle.f_t_max, d.obstacle.f_t_max, 1e-3, 1e4, "m", "f_Tmax of eq. 3 (normalisation).");
  visit("obstacle.d_n", c.obstacle.d_n, d.obstacle.d_n, 1e-3, 100.0, "1", "D_N of eq. 4: u_obj = f_N / D_N.");
  visit("obstacle.k_psi", c.obstacle.k_psi, d.obstacle.k_psi, 0.0, 20.0, "rad/s", "k_ψ of eq. 5: ω_obj = k_ψ tanh(f_T).");
  visit("obstacle.brake_only", c.obstacle.brake_only, d.obstacle.brake_only, 0.0, 1.0, "-", "Limit u_obj to the forward command, so an obstacle brakes but never drives the robot back into the person.");
  visit("obstacle.full_authority", c.obstacle.full_authority, d.obstacle.full_authority, 0.0, 1.0, "-", "With brake_only: u_obj may cancel the whole forward command of eq. 13 (u_VIFH + the ρ̃ term); false limits it to max(u_VIFH, 0).");
  visit("laser.num_beams", c.laser.num_beams, d.laser.num_beams, 2, 4096, "-", "Beams evenly spread from angle_min_deg to angle_max_deg.");
  visit("laser.angle_min_deg", c.laser.angle_min_deg, d.laser.angle_min_deg, -180.0, 360.0, "deg", "Angle of the first beam (0° right, 90° ahead, 180° left; a ROS LaserScan angle + 90°).");
  visit("laser.angle_max_deg", c.laser.angle_max_deg, d.laser.angle_max_deg, -180.0, 360.0, "deg", "Angle of the last beam; the increment is (max − min) / (num_beams − 1).");
  visit("laser.min_range", c.laser.min_range, d.laser.min_range, 0.0, 1.0, "m", "Readings below are sensor faults.");
  visit("laser.max_range", c.laser.max_range, d.laser.max_range, 0.1, 100.0, "m", "Readings above (except +inf, no return) are faults.");
  visit("laser.mount_offset", c.laser.mount_offset, d.laser.mount_offset, -2.0, 2.0, "m", "Laser position ahead of the robot's centre.");
  visit("monitor.enabled", c.monitor.enabled, d.monitor.enabled, 0.0, 1.0, "-", "Collision monitor: scale the command so the robot can always stop before contact (not in the paper).");
  visit("monitor.deceleration", c.monitor.deceleration, d.monitor.deceleration, 0.05, 10.0, "m/s²", "Braking deceleration the robot can achieve (of its fastest footprint point).");
  visit("monitor.latency", c.monitor.latency, d.monitor.latency, 0.0, 2.0, "s", "Transport delay of a command beyond the one sample it is held; the reaction latency is sample_time + latency, and the robot's velocity lag φ1/φ4 (eq. 33) is added.");
  visit("monitor.margin", c.monitor.margin, d.monitor.margin, 0.0, 0.5, "m", "Footprint inflation that no scan point may enter.");
  visit("monitor.reverse_speed", c.monitor.reverse_speed, d.monitor.reverse_speed, 0.0, 1.0, "m/s", "Limit of backward motion: the laser does not see behind the robot.");
  visit("monitor.footprint_length", c.monitor.footprint_length, d.monitor.footprint_length, 0.05, 5.0, "m", "Robot rectangle along the heading (P3AT 0.5).");
  visit("monitor.footprint_width", c.monitor.footprint_width, d.monitor.footprint_width, 0.05, 5.0, "m", "Robot rectangle across the heading (P3AT 0.5).");
  visit("monitor.footprint_offset", c.monitor.footprint_offset, d.monitor.footprint_offset, -2.0, 2.0, "m", "Rectangle centre ahead of the reference point.");
  visit("monitor.memory_scans", c.monitor.memory_scans, d.monitor.memory_scans, 0, 200, "-", "Past scans kept, moved by odometry, so that obstacles beside and behind the robot (out of the laser's view) and edges between two beams still count: a new one once the robot has moved 1 cm or turned 1° (standing still forgets nothing); when all are in use the scan whose nearest point is farthest from the robot is replaced, so turning on the spot never forgets an obstacle close by. 0: the current scan only.");
  visit("monitor.payload_factor", c.monitor.payload_factor, d.monitor.payload_factor, 1.0, 10.0, "1", "Heaviest load the robot carries, as the factor it puts on φ1 (and φ2): the stopping distance assumes the velocity lag payload_factor·φ1/φ4 (eq. 33). The tuner raises it to cover the heaviest plant of its bank.");
  visit("monitor.slowdown_clearance", c.monitor.slowdown_clearance, d.monitor.slowdown_clearance, 0.0, 1.0, "m", "Slow zone: when the footprint, inflated by margin + slowdown_clearance and moved up to slowdown_distance along the command's arc, meets a scan point, the forward speed is capped at slowdown_speed, so that a person who cannot see a narrow door (or pushes hard) has the time to line the robot up with it. 0: no slow zone.");
  visit("monitor.slowdown_distance", c.monitor.slowdown_distance, d.monitor.slowdown_distance, 0.0, 5.0, "m", "Look-ahead of the slow zone along the command's arc (path length of the footprint's fastest corner).");
  visit("monitor.slowdown_speed", c.monitor.slowdown_speed, d.monitor.slowdown_speed, 0.0, 2.0, "m/s", "Forward speed cap while the slow zone meets a scan point.");
  visit("sensors.force_range", c.sensors.force_range, d.sensors.force_range, 1.0, 1e4, "N", "Each force sensor reads 0…range; beyond is a fault.");
  visit("sensors.bar_angle_range", c.sensors.bar_angle_range, d.sensors.bar_angle_range, 0.01, 3.1416, "rad", "|bar angle| beyond this is a fault.");
  visit("sensors.stale_timeout", c.sensors.stale_timeout, d.sensors.stale_timeout, 1e-3, 10.0, "s", "A frame later than this after the previous one is stale.");
  visit("sensors.max_speed_reading", c.sensors.max_speed_reading, d.sensors.max_speed_reading, 0.01, 100.0, "m/s", "|u| odometry beyond this is a fault.");
  visit("sensors.max_rate_reading", c.sensors.max_rate_reading, d.sensors.max_rate_reading, 0.01, 100.0, "rad/s", "|ω| odometry beyond this is a fault.");
  visit("limits.max_linear_speed", c.limits.max_linear_speed, d.limits.max_linear_speed, 0.01, 10.0, "m/s", "Saturation of u_D (P3AT: 0.7).");
  visit("limits.max_angular_speed", c.limits.max_angular_speed, d.limits.max_angular_speed, 0.01, 20.0, "rad/s", "Saturation of ω_D (P3AT: 140°/s).");
  visit("filters.force.alpha", c.filters.force.alpha, d.filters.force.alpha, 1e-3, 1.0, "1", "α of the force α-β-γ filter.");
  visit("filters.force.beta", c.filters.force.beta, d.filters.force.beta, 0.0, 2.0, "1", "β of the force α-β-γ filter.");
  visit("filters.force.gamma", c.filters.force.gamma, d.filters.force.gamma, 0.0, 2.0, "1", "γ of the force α-β-γ filter.");
  visit("filters.bar_angle.alpha", c.filters.bar_angle.alpha, d.filters.bar_angle.alpha, 1e-3, 1.0, "1", "α of the bar-angle / ω_B filter.");
  visit("filters.bar_angle.beta", c.filters.bar_angle.beta, d.filters.bar_angle.beta, 0.0, 2.0, "1", "β of the bar-angle / ω_B filter.");
  visit("filters.bar_angle.gamma", c.filters.bar_angle.gamma, d.filters.bar_angle.gamma, 0.0, 2.0, "1", "γ of the bar-angle / ω_B filter.");
}
// clang-format on

/// One violated rule: `key` is the field it is reported against (the first field of a
/// cross-field rule), `message` a complete sentence that names the key, the value and the bound,
/// e.g. "human.damping = -1.5 is out of bounds [0.01, 100] (1)".
struct ConfigProblem {
  std::string key;
  std::string message;
};

/// Every violated rule, in declaration order, then the cross-field rules:
///  - each field within its declared bounds (VisitConfigFields) and finite;
///  - laser.min_range < laser.max_range, obstacle.d_l < laser.max_range (the repulsion zone must
///    be visible), robot φ1, φ2 > 0 (they divide in eq. 33), sample_time < sensors.stale_timeout
///    (else every frame is stale), limits below the sensor fault thresholds
///    (limits.max_linear_speed < sensors.max_speed_reading, same for angular);
///  - each α-β-γ filter inside its stability region. In the convention of abg_filter.h
///    (residual r = z − x⁻; x += α r, v += (β/T) r, a += (2γ/T²) r) the error dynamics have all
///    roots inside the unit circle (Jury test) iff 0 < α < 2, 0 < β < 4 − 2α and
///    0 < γ < αβ / (2 − α). (This is the textbook region 0 < γ' < 4αβ/(2 − α) of the form
///    a += (γ'/(2T²)) r, with γ' = 4γ.)
/// A cross-field rule is skipped when one of its fields already breaks its own bounds.
std::vector<ConfigProblem> FindConfigProblems(const ControllerConfig& config);

/// The cross-field rules of FindConfigProblems in words (markdown), for docs/config.md.
std::vector<std::string> CrossFieldRuleDescriptions();

/// FindConfigProblems as one message per line. Returns true when there is none; `errors` may be
/// null.
bool ValidateConfig(const ControllerConfig& config, std::string* errors);

/// The paper's values (section 5), each set explicitly here so that changing a default above
/// cannot silently change the preset; quantities the paper does not give take the defaults.
ControllerConfig PaperPreset();

/// The paper's equations only, for reproducing its figures (Fig. 12–17): PaperPreset() with the
/// safety additions off (no anti-windup, u_obj ≤ u_VIFH, no collision monitor) and the earlier
/// f_Tmax = f_Nmax = 50.
ControllerConfig PaperLiteralPreset();

}  // namespace phri
