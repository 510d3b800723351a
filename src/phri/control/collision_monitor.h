// Collision monitor: the last stage of phri::Controller, independent of the paper's fictitious
// forces (docs/safety.md). Like ROS 2 navigation's collision monitor in its "approach" mode, it
// moves the robot's footprint along the arc of the command (u, ω) and finds how far it can go
// before the footprint, inflated by `margin`, reaches a point of the current scan; it then scales
// (u, ω) together (same arc, lower speed) so that the robot can still stop within that distance:
//
//   d_stop(v) = v (t_r + τ) + v² / (2 a),   τ = p φ1 / φ4 (eq. 33: with u_D = 0 the speed decays
//   with time constant φ1/φ4, covering v τ; a payload p = monitor.payload_factor multiplies φ1,
//   so the loaded robot coasts p times as long), t_r = sample_time + monitor.latency the reaction
//   latency (the held sample plus any transport delay), a the
//   braking deceleration; v and the path length are those of the footprint's fastest corner, so
//   turning in place and the swept corners of an arc are covered by the same test.
//   v_max(d) = a (−t + sqrt(t² + 2 d / a)),  t = t_r + τ   (the v with d_stop(v) = d).
//
// If the robot already moves faster than that safe speed (a new obstacle, a lagging plant), the
// command is cut to zero so that braking starts now. A scan point already closer than `margin` to
// the footprint may not come closer; points inside the footprint (contact already) are ignored.
// When the command's arc is blocked where the robot stands, a tighter arc in the same turning
// direction (less forward speed, down to turning in place) is used if it is free, so that a
// person steering away from an obstacle at the margin is not held there. The output is always
// (s_u u, s_ω ω) with 0 ≤ s_u ≤ s_ω ≤ 1: never faster, never another turning direction.
// The scanner sees only ahead of its mount and samples the scene once per beam, so the monitor
// remembers scan points in the odometry frame: monitor.memory_scans past scans, a new one only
// once the robot has moved 1 cm or turned 1° (standing still forgets nothing), replacing the
// scan whose nearest point is farthest from the robot (turning on the spot forgets nothing close).
// Out of the scanner's view (beside and behind the body) every remembered point counts, so a pole
// passed a moment ago still counts when the robot turns. In view, only remembered edge points (a
// neighbouring beam returned from much farther or not at all) count, unless a beam of the current
// scan passes right through them: an edge that fell between two beams of this scan (a door
// frame at a grazing angle) is kept, while the range noise of smooth surfaces, which this scan
// sees anyway, does not pile up into phantom obstacles. Backward motion, where nothing is seen,
// is limited to `reverse_speed`.
// Slow zone (ROS 2's collision monitor has one too): before the stop test, the footprint inflated
// by margin + slowdown_clearance is moved up to slowdown_distance along the command's arc; if it
// meets a point, the forward speed is capped at slowdown_speed (same arc). A person pushing hard
// at a door barely wider than the robot otherwise arrives at full speed a few centimetres off its
// axis, where the stop test holds the robot at the frame; at the slow speed the person's
// steering has the time to line it up. Preallocated: Limit() never allocates or throws.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/model/robot_dynamics.h"

namespace phri {

struct MonitorResult {
  bool limited = false;               // (u, ω) scaled down for the scan ahead
  bool reverse_limited = false;       // backward speed cut to monitor.reverse_speed
  bool slowed = false;                // forward speed capped by the slow zone (slowdown_speed)
  double scale = 1.0;                 // factor applied to u, ≤ omega_scale
  double omega_scale = 1.0;           // factor applied to ω, ≤ 1 (equal to scale: the same arc)
  double u_in = 0.0, omega_in = 0.0;  // [m/s, rad/s] the command before the monitor
  /// [m] path length of the fastest footprint corner before the inflated footprint meets a scan
  /// point along the command's arc, searched up to the stopping distance (+inf: none within it).
  double free_distance = std::numeric_limits<double>::infinity();
};

class CollisionMonitor {
 public:
  CollisionMonitor() = default;
  /// Preallocates one slot per beam. `config` must be valid.
  explicit CollisionMonitor(const ControllerConfig& config);

  /// Scales the command (*u, *omega) [m/s, rad/s] in place so that the robot can stop before
  /// contact with the scan `ranges` (laser.num_beams beams, +inf = no return) and the remembered
  /// points; `odometry` is the robot's dead-reckoned pose, (u_measured, omega_measured) its
  /// measured velocity. Never allocates or throws.
  MonitorResult Limit(std::span<const double> ranges, const Pose2& odometry, double u_measured,
                      double omega_measured, double* u, double* omega) noexcept;
  /// Forgets the remembered points.
  void Reset() noexcept;

  /// d_stop(v) [m] for a corner speed v ≥ 0, and its inverse v_max(d).
  double StoppingDistance(double v) const noexcept;
  double MaxSafeSpeed(double free_distance) const noexcept;
  /// Speed [m/s] of the footprint's fastest (inflated) corner for the command (u, ω).
  double FastestCornerSpeed(double u, double omega) const noexcept;
  /// Path length of the fastest corner, in steps of kStep, that the inflated footprint can move
  /// along the arc of (u, ω) before a point of the scan `ranges` blocks it (no memory), searched
  /// up to `horizon` (+inf if none blocks within it). Never allocates.
  double FreeDistance(std::span<const double> ranges, double u, double omega,
                      double horizon) noexcept;

  /// Index of the beam nearest in direction to (x, y) [robot frame], or -1 out of the field of
  /// view; sets the point's distance along and across that beam's ray.
  int NearestBeam(double x, double y, double* along, double* across) const noexcept;
  /// Whether NearestBeam finds a beam for (x, y), without its atan2: +1 yes, −1 no, 0 too close
  /// to the edge of the view to tell.
  int ViewSide(double x, double y) const noexcept;

  static constexpr double kStep = 0.01;  // [m] sweep resolution (conservative: last free step)
  static constexpr double kMemoryTurn = 0.0175;  // [rad] (1°) turn that starts a memory slot
  static constexpr double kRefuteWidth = 1e-4;   // [m] a beam this close refutes a memory point
  static constexpr double kEdgeJump = 0.2;       // [m] range step to a neighbour beam: an edge
  static constexpr double kEvictionBin = 0.05;   // [m] nearness bins of the scan to replace

 private:
  ControllerConfig::Monitor params_;
  double reaction_time_ = 0.1;  // t_r + τ [s]
  double mount_offset_ = 0.25;
  double max_range_ = 8.0;
  double first_angle_ = 0.0, angle_increment_ = 0.0;  // [rad] beam geometry
  double half_length_ = 0.25, half_width_ = 0.25;     // raw footprint
  bool slow_zone_ = false;       // slowdown_clearance and slowdown_distance > 0
  double slow_inflation_ = 0.0;  // [m] margin + slowdown_clearance
  bool view_test_ = false;       // ViewSide usable (a view narrower than a full turn)
  double view_middle_sin_ = 0.0, view_middle_cos_ = 1.0, view_half_cos_ = 1.0;
  // Adds (x, y) [robot frame], at x² + y² = `distance_squared` from the robot, to the points
  // tested this cycle if it is within the reach whose square is `reach_squared`.
  void Keep(double x, double y, double distance_squared, double reach_squared) noexcept;
  // Path length along the arc of (u, ω) before the footprint, inflated by the margin (or, with
  // `slow_zone`, by margin + slowdown_clearance), meets a kept point, up to `horizon` (+inf).
  double Sweep(double u, double omega, double horizon, bool slow_zone = false) const noexcept;
  // [m] distance from the robot within which points can enter the slow zone's sweep.
  double SlowZoneReach() const noexcept;
  // Fills candidate_ with the kept points that the footprint inflated by `inflation` can reach
  // anywhere along the arc of unit corner speed (unit_u, unit_omega) over `path_length`; returns
  // their count.
  int SweepCandidates(double unit_u, double unit_omega, double path_length,
                      double inflation) const noexcept;
  // Factor in [0, 1] for (u, ω) along their arc, given the measured corner speed; sets the free
  // distance along the arc.
  double ArcScale(double u, double omega, double measured_speed,
                  double* free_distance) const noexcept;

  std::vector<double> sin_, cos_;            // beam directions, robot frame
  std::vector<double> px_, py_, threshold_;  // points tested this cycle
  std::vector<double> slow_threshold_;       // their thresholds for the slow zone
  int kept_ = 0;
  mutable std::vector<int> candidate_;        // Sweep's scratch: indices of the points it tests
  mutable std::vector<int> block_candidate_;  // and of those near one block of its steps
  // Remembered scans, odometry frame: slot s holds memory_count_[s] points.
  int memory_slots_ = 0, num_beams_ = 0;
  int memory_last_slot_ = -1;  // slot of the last pose moved to (-1: none yet)
  Pose2 memory_pose_;          // odometry pose when that slot was started
  double memory_reach_ = 0.0;  // [m] points kept within this distance
  std::vector<double> memory_x_, memory_y_;
  std::vector<unsigned char> memory_edge_;  // 1: the point was at an edge of its scan
  std::vector<int> memory_count_;
  std::vector<double> memory_nearest_;       // [m] each slot's nearest point to the robot
  std::vector<std::uint64_t> memory_stamp_;  // when each slot was written (0: never)
  std::uint64_t memory_clock_ = 0;
};

}  // namespace phri
