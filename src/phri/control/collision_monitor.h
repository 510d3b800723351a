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

#include <cmath>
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
  /// How Limit() finds the remembered points that matter. kCulled skips whole chunks of a
  /// remembered scan by their bounding circles (out of reach, off the swept arcs, in view with no
  /// edge point) and transforms only the points of the chunks that remain, and skips the stop
  /// test's sweep of the command's arc when the slow zone's wider sweep of that arc found no
  /// point near it; kExhaustive moves every remembered point into the robot frame at every sample
  /// and runs every sweep. Both give bit-identical results (tests compare them); kExhaustive is
  /// the reference.
  enum class Search { kCulled, kExhaustive };

  CollisionMonitor() = default;
  /// Preallocates one slot per beam. `config` must be valid.
  explicit CollisionMonitor(const ControllerConfig& config, Search search = Search::kCulled);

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
  static constexpr int kChunk = 12;              // remembered points per bounding circle

 private:
  ControllerConfig::Monitor params_;
  double reaction_time_ = 0.1;  // t_r + τ [s]
  double mount_offset_ = 0.25;
  double max_range_ = 8.0;
  double first_angle_ = 0.0, angle_increment_ = 0.0;  // [rad] beam geometry
  double half_length_ = 0.25, half_width_ = 0.25;     // raw footprint
  bool slow_zone_ = false;       // slowdown_clearance and slowdown_distance > 0
  double slow_inflation_ = 0.0;  // [m] margin + slowdown_clearance
  // [m] the footprint's reach from its centre inflated by the margin and by slow_inflation_,
  // |footprint_offset| + the first (the reference point's), and SlowZoneReach().
  double hit_radius_ = 0.0, slow_hit_radius_ = 0.0, body_ = 0.0, slow_zone_reach_ = 0.0;
  bool view_test_ = false;       // ViewSide usable (a view narrower than a full turn)
  // ViewSide usable and the view wider than a half-turn: every direction less than a quarter
  // turn from the view's middle is in view, which a dot product's sign tells.
  bool wide_view_ = false;
  double view_middle_sin_ = 0.0, view_middle_cos_ = 1.0, view_half_cos_ = 1.0;
  // (x, y) [robot frame] from the scanner, projected on the direction of the view's middle.
  double ViewDot(double x, double y) const noexcept {
    return (x - mount_offset_) * view_middle_sin_ - y * view_middle_cos_;
  }
  // Adds (x, y) [robot frame], at x² + y² = `distance_squared` from the robot, to the points
  // tested this cycle if it is within the reach whose square is `reach_squared`.
  void Keep(double x, double y, double distance_squared, double reach_squared) noexcept;
  // Adds the points kept_ since `begin` to the groups Sweep tests, with their bounding circle.
  void CloseGroup(int begin) noexcept;
  // kExhaustive: every kept point in one group that no test culls.
  void AllInOneGroup() noexcept;
  // Remembered point k in the robot frame of this cycle's pose.
  void ToRobot(int k, double* x, double* y) const noexcept;
  // Keeps remembered point k, at (x, y) [robot frame, x² + y² = distance_squared], if it counts
  // this cycle (the view and edge rules). `view`: +1 (−1) if the point is known to be in (out
  // of) the scanner's view, 0 to test.
  void KeepRemembered(int k, double x, double y, double distance_squared, int view) noexcept;
  // Keeps the points of remembered chunk `chunk` that count this cycle; their kept range becomes
  // group `group`'s.
  void KeepChunk(int chunk, int group) noexcept;
  // Whether a point of remembered chunk `chunk`, in the robot frame, satisfies `in_region`.
  template <typename InRegion>
  bool ChunkReaches(int chunk, InRegion&& in_region) const noexcept;
  // +1 (−1) if every point within `radius` of (x, y) [robot frame] is in (out of) the scanner's
  // view by ViewSide's test, 0 if that is not certain.
  int DiscViewSide(double x, double y, double radius) const noexcept;
  // Chunk `chunk`'s bounding circle in the robot frame of this cycle's pose, widened to hold the
  // points' transformed coordinates.
  void ChunkInRobotFrame(int chunk, double* x, double* y, double* radius) const noexcept;
  // Finds the bin of slot m's nearest point exactly (memory_nearest_), from chunks near enough.
  void SearchNearest(int m) noexcept;
  // Gathers this cycle's remembered points: kCulled notes the chunks within reach as groups for
  // Sweep to keep on demand; kExhaustive keeps every point that counts now. With `nearness`,
  // also sets memory_nearest_.
  void GatherMemory(bool moved, bool nearness) noexcept;
  // Stores the scan `ranges` into memory slot `slot`, in the odometry frame.
  void Remember(std::span<const double> ranges, const Pose2& odometry, int slot,
                bool moved) noexcept;
  // Path length along the arc of (u, ω) before the footprint, inflated by the margin (or, with
  // `slow_zone`, by margin + slowdown_clearance), meets a kept point, up to `horizon` (+inf);
  // `speed` is FastestCornerSpeed(u, omega), which the callers have at hand.
  // `candidates`, if given, is set to the number of kept points the sweep tested (0: none lies
  // near the arc over its path).
  double Sweep(double u, double omega, double speed, double horizon, bool slow_zone = false,
               int* candidates = nullptr) noexcept;
  // [m] distance from the robot within which points can enter the slow zone's sweep.
  double SlowZoneReach() const noexcept;
  // Fills candidate_ with the kept points that the footprint inflated by `inflation` can reach
  // anywhere along the arc of unit corner speed (unit_u, unit_omega) over `path_length`; returns
  // their count. `hit_radius`: that inflated footprint's reach from its centre.
  int SweepCandidates(double unit_u, double unit_omega, double path_length, double inflation,
                      double hit_radius) noexcept;
  // Factor in [0, 1] for (u, ω) along their arc, given the measured corner speed; sets the free
  // distance along the arc. `empty_path` [m]: a path length over which the slow zone's sweep of
  // this same (u, ω) found no point near the arc (0: none known).
  double ArcScale(double u, double omega, double measured_speed, double* free_distance,
                  double empty_path = 0.0) noexcept;
  // The stop test and the slow zone on the points gathered (Limit after the reverse limit).
  void Decide(double u_measured, double omega_measured, double speed, double* u, double* omega,
              MonitorResult* result) noexcept;

  std::vector<double> sin_, cos_;            // beam directions, robot frame
  // This scan's points in the robot frame and their squared distances (ScanPoints).
  std::vector<double> scan_x_, scan_y_, scan_distance_squared_;
  std::vector<double> px_, py_, threshold_;  // points tested this cycle
  std::vector<double> slow_threshold_;       // their thresholds for the slow zone
  int kept_ = 0;
  std::vector<int> candidate_;        // Sweep's scratch: indices of the points it tests
  std::vector<int> block_candidate_;  // and of those near one block of its steps
  // Groups of points for Sweep: a bounding circle (robot frame) and the kept points
  // [group_begin_, group_end_); group_chunk_ ≥ 0 names a remembered chunk not yet kept.
  std::vector<double> group_x_, group_y_, group_radius_;
  std::vector<int> group_begin_, group_end_, group_chunk_;
  int groups_ = 0;
  // Sweep's candidates by group: candidate_[previous end, candidate_group_end_[i]) are points of
  // group candidate_group_[i].
  std::vector<int> candidate_group_, candidate_group_end_;
  std::vector<double> group_pass_;  // and whether each group's circle passes (1.0 or 0.0)
  std::vector<int> group_list_;  // SweepCandidates' scratch: the groups whose circles pass
  int candidate_groups_ = 0;
  // This cycle's pose, reach and scan, for keeping remembered chunks on demand.
  Pose2 pose_;
  double pose_cos_ = 1.0, pose_sin_ = 0.0, reach_squared_ = 0.0, pose_slack_ = 0.0;
  std::span<const double> ranges_;  // this cycle's scan, at most num_beams_ beams
  Search search_ = Search::kCulled;
  // Remembered scans, odometry frame: slot s holds memory_count_[s] points.
  int memory_slots_ = 0, num_beams_ = 0;
  int memory_last_slot_ = -1;  // slot of the last pose moved to (-1: none yet)
  Pose2 memory_pose_;          // odometry pose when that slot was started
  double memory_reach_ = 0.0;  // [m] points kept within this distance
  std::vector<double> memory_x_, memory_y_;
  std::vector<unsigned char> memory_edge_;  // 1: the point was at an edge of its scan
  std::vector<int> memory_count_;
  // [m] each slot's nearest point to the robot; kCulled: the distance of a point in the same
  // bin of kEvictionBin for the slots that may be replaced, an upper bound below their bins for
  // the others (all that the choice of the slot to replace reads).
  std::vector<double> memory_nearest_;
  std::vector<int> memory_nearest_point_;  // the point last found nearest, per slot
  // Chunk c of slot s (index s · chunks_per_slot_ + c): points [c kChunk, (c + 1) kChunk) of
  // the slot and their bounding circle (odometry frame, widened for rounding).
  int chunks_per_slot_ = 0;
  std::vector<double> chunk_x_, chunk_y_, chunk_radius_;
  std::vector<unsigned char> chunk_edge_;  // 1: the chunk holds an edge point
  std::vector<double> chunk_smooth_;       // 1.0: it holds none (0.0: it does)
  // Scratch of the choice of the slot to replace: each slot's squared distance of the nearest
  // point found, and whether it is the nearest of all its points.
  std::vector<double> slot_nearest_squared_;
  std::vector<unsigned char> slot_exact_;
  std::vector<double> slot_bin_;  // floor(memory_nearest_ / kEvictionBin)
  std::vector<std::uint64_t> memory_stamp_;  // when each slot was written (0: never)
  std::uint64_t memory_clock_ = 0;
};

// Inline: Limit() calls it for most remembered points, and the library is position-independent
// code, where an out-of-line member is not inlined.
inline int CollisionMonitor::ViewSide(double x, double y) const noexcept {
  if (!view_test_) return 0;
  const double dx = x - mount_offset_, dy = y;
  const double r2 = dx * dx + dy * dy;
  if (!(r2 > 0.0)) return 0;
  // cos of the angle between the point's direction (sin a, −cos a) and the view's middle: in a
  // view wider than a half-turn a positive one is in view (it exceeds view_half_cos_ + 1e-9 < 0),
  // without the root and the division.
  const double dot = ViewDot(x, y);
  if (wide_view_ && dot > 0.0) return 1;
  const double cos_to_middle = dot / std::sqrt(r2);
  if (cos_to_middle > view_half_cos_ + 1e-9) return 1;
  if (cos_to_middle < view_half_cos_ - 1e-9) return -1;
  return 0;
}

}  // namespace phri
