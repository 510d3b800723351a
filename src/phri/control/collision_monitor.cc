#include "phri/control/collision_monitor.h"

#include <algorithm>
#include <cmath>

namespace phri {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTiny = 1e-9;  // [m] rounding allowance when a point must not come closer
// [m] allowance for rounding in the bounding circles that cull groups of points: a circle
// is widened by it (and by kBoundRelative of the coordinates' size) so that every point's
// rounded coordinates lie inside, which keeps every culling test conservative.
constexpr double kBoundSlack = 1e-9;
constexpr double kBoundRelative = 1e-12;

// The pose after a corner path length s along the arc of unit corner speed (unit_u,
// unit_omega): reference point (x, y), heading θ, and cos θ, sin θ (one evaluation each, shared
// by the pose and the caller's rotation).
struct ArcPoint {
  double x, y, theta, cos_theta, sin_theta;
};
ArcPoint ArcPose(double unit_u, double unit_omega, double s) noexcept {
  ArcPoint p;
  p.theta = unit_omega * s;
  p.cos_theta = std::cos(p.theta);
  p.sin_theta = std::sin(p.theta);
  if (std::abs(p.theta) < 1e-9) {
    p.x = unit_u * s;
    p.y = 0.5 * unit_u * s * p.theta;
  } else {
    const double radius = unit_u / unit_omega;
    p.x = radius * p.sin_theta;
    p.y = radius * (1.0 - p.cos_theta);
  }
  return p;
}

// The circle around the bounding box of points [begin, end) (begin < end), its radius widened
// by a relative 1e-9 for the rounding of the half-diagonal; callers add kBoundSlack and their
// own kBoundRelative term.
struct BoundingCircle {
  double x, y, radius;
};
// The circle about the box [x_low, x_high] × [y_low, y_high].
inline BoundingCircle CircleAboutBox(double x_low, double x_high, double y_low,
                                     double y_high) noexcept {
  return {0.5 * (x_low + x_high), 0.5 * (y_low + y_high),
          0.5 * std::hypot(x_high - x_low, y_high - y_low) * (1.0 + 1e-9)};
}
// Inlined, as the two loops it replaced were: it runs for every group of every scan.
[[gnu::always_inline]] inline BoundingCircle BoundingCircleOf(const double* x, const double* y,
                                                              int begin, int end) noexcept {
  double x_low = x[begin], x_high = x_low, y_low = y[begin], y_high = y_low;
  for (int k = begin + 1; k < end; ++k) {
    x_low = std::min(x_low, x[k]);
    x_high = std::max(x_high, x[k]);
    y_low = std::min(y_low, y[k]);
    y_high = std::max(y_high, y[k]);
  }
  return CircleAboutBox(x_low, x_high, y_low, y_high);
}

// GatherMemory's first loop, apart so that its arrays can be declared not to overlap (with six
// arrays the compiler does not test their overlap at run time and would not vectorise it): the
// circles of `chunks` remembered chunks in the robot frame (ChunkInRobotFrame's arithmetic), and
// keep[c] = 1.0 if chunk c is within the reach and not a smooth chunk wholly ahead of the
// scanner (with drop_seen = 1.0), else 0.0.
struct ChunkFrame {
  double pose_x, pose_y, pose_cos, pose_sin, pose_slack, mount_offset, view_sin, view_cos, reach,
      drop_seen;
};
void ChunksInRobotFrame(const ChunkFrame& f, int chunks, const double* __restrict chunk_x,
                        const double* __restrict chunk_y, const double* __restrict chunk_radius,
                        const double* __restrict chunk_smooth, double* __restrict x,
                        double* __restrict y, double* __restrict radius,
                        double* __restrict keep) noexcept {
  const ChunkFrame frame = f;
  for (int c = 0; c < chunks; ++c) {
    const double wx = chunk_x[c] - frame.pose_x, wy = chunk_y[c] - frame.pose_y;
    const double robot_x = frame.pose_cos * wx + frame.pose_sin * wy;
    const double robot_y = -frame.pose_sin * wx + frame.pose_cos * wy;
    const double robot_radius = chunk_radius[c] + frame.pose_slack;
    x[c] = robot_x;
    y[c] = robot_y;
    radius[c] = robot_radius;
    const double farthest = frame.reach + robot_radius;
    const double within = robot_x * robot_x + robot_y * robot_y > farthest * farthest ? 0.0 : 1.0;
    const double view_dot =  // CollisionMonitor::ViewDot
        (robot_x - frame.mount_offset) * frame.view_sin - robot_y * frame.view_cos;
    const double ahead = view_dot > robot_radius + 1e-6 ? 1.0 : 0.0;
    keep[c] = within * (1.0 - ahead * frame.drop_seen * chunk_smooth[c]);
  }
}
// The scan's points in the robot frame, x_i = mount + r_i sin a_i, y_i = −r_i cos a_i, and
// x² + y², for every beam (+inf or NaN where there is no return), in a loop that the compiler
// vectorises; Limit and Remember read them.
void ScanPoints(int beams, double mount_offset, const double* __restrict ranges,
                const double* __restrict sin_a, const double* __restrict cos_a,
                double* __restrict x, double* __restrict y,
                double* __restrict distance_squared) noexcept {
  for (int i = 0; i < beams; ++i) {
    x[i] = mount_offset + ranges[i] * sin_a[i];
    y[i] = -ranges[i] * cos_a[i];
    distance_squared[i] = x[i] * x[i] + y[i] * y[i];
  }
}
}  // namespace

CollisionMonitor::CollisionMonitor(const ControllerConfig& config, Search search)
    : params_(config.monitor),
      reaction_time_(config.sample_time + config.monitor.latency +
                     config.monitor.payload_factor * config.robot.phi[0] / config.robot.phi[3]),
      mount_offset_(config.laser.mount_offset),
      max_range_(config.laser.max_range),
      half_length_(0.5 * config.monitor.footprint_length),
      half_width_(0.5 * config.monitor.footprint_width),
      slow_zone_(config.monitor.slowdown_clearance > 0.0 && config.monitor.slowdown_distance > 0.0),
      slow_inflation_(config.monitor.margin + config.monitor.slowdown_clearance),
      sin_(config.laser.num_beams),
      cos_(config.laser.num_beams),
      scan_x_(config.laser.num_beams),
      scan_y_(config.laser.num_beams),
      scan_distance_squared_(config.laser.num_beams),
      search_(search),
      num_beams_(config.laser.num_beams) {
  memory_slots_ = config.monitor.memory_scans;
  if (memory_slots_ > 0) memory_slots_ += 1;  // the current scan's slot
  const std::size_t beams = config.laser.num_beams;
  const std::size_t capacity = beams * (1 + memory_slots_);
  px_.resize(capacity);
  py_.resize(capacity);
  threshold_.resize(capacity);
  slow_threshold_.resize(capacity);
  candidate_.resize(capacity);
  block_candidate_.resize(capacity);
  memory_x_.resize(beams * memory_slots_);
  memory_y_.resize(beams * memory_slots_);
  memory_edge_.resize(beams * memory_slots_);
  memory_count_.assign(memory_slots_, 0);
  memory_nearest_.assign(memory_slots_, kInf);
  memory_stamp_.assign(memory_slots_, 0);
  memory_nearest_point_.assign(memory_slots_, 0);
  chunks_per_slot_ = (config.laser.num_beams + kChunk - 1) / kChunk;
  const std::size_t chunks = static_cast<std::size_t>(chunks_per_slot_) * memory_slots_;
  chunk_x_.resize(chunks);
  chunk_y_.resize(chunks);
  chunk_radius_.resize(chunks);
  chunk_edge_.resize(chunks);
  chunk_smooth_.resize(chunks);
  slot_nearest_squared_.resize(memory_slots_);
  slot_exact_.resize(memory_slots_);
  slot_bin_.resize(memory_slots_);
  // One group per remembered chunk, per kChunk beams of this scan, or one for everything.
  const std::size_t groups = chunks + chunks_per_slot_ + 1;
  group_x_.resize(groups);
  group_y_.resize(groups);
  group_radius_.resize(groups);
  group_begin_.resize(groups);
  group_end_.resize(groups);
  group_chunk_.resize(groups);
  candidate_group_.resize(groups);
  group_list_.resize(groups);
  group_pass_.resize(groups);
  candidate_group_end_.resize(groups);
  // The footprint's reach from its centre, inflated by either inflation (every sweep needs one).
  hit_radius_ = std::hypot(half_length_ + params_.margin, half_width_ + params_.margin);
  slow_hit_radius_ = std::hypot(half_length_ + slow_inflation_, half_width_ + slow_inflation_);
  slow_zone_reach_ = SlowZoneReach();
  // Points farther than a stop from full speed can reach never matter.
  body_ = std::abs(params_.footprint_offset) + hit_radius_;
  memory_reach_ = body_ + kStep +
                  StoppingDistance(FastestCornerSpeed(config.limits.max_linear_speed,
                                                      config.limits.max_angular_speed));
  if (slow_zone_) memory_reach_ = std::max(memory_reach_, slow_zone_reach_);
  first_angle_ = LaserBeamAngle(config.laser, 0);
  if (num_beams_ > 1) angle_increment_ = LaserBeamAngle(config.laser, 1) - first_angle_;
  // The directions NearestBeam maps to a beam: atan2's (−π, π] within half an increment of the
  // first and the last beam, one interval; ViewSide tests it by its middle and half-width.
  if (num_beams_ > 1 && angle_increment_ > 0.0) {
    const double pi = std::acos(-1.0);
    const double low = std::max(first_angle_ - 0.5 * angle_increment_, -pi);
    const double high = std::min(first_angle_ + (num_beams_ - 0.5) * angle_increment_, pi);
    const double middle = 0.5 * (low + high), half = 0.5 * (high - low);
    view_test_ = half > 0.0 && half < pi - 1e-6;
    view_middle_sin_ = std::sin(middle);
    view_middle_cos_ = std::cos(middle);
    view_half_cos_ = std::cos(half);
    wide_view_ = view_test_ && view_half_cos_ + 1e-9 < 0.0;
  }
  for (int i = 0; i < config.laser.num_beams; ++i) {
    const double a = LaserBeamAngle(config.laser, i);
    sin_[i] = std::sin(a);
    cos_[i] = std::cos(a);
  }
}

double CollisionMonitor::SlowZoneReach() const noexcept {
  return params_.slowdown_distance + kStep + std::abs(params_.footprint_offset) +
         std::hypot(half_length_ + slow_inflation_, half_width_ + slow_inflation_);
}

double CollisionMonitor::StoppingDistance(double v) const noexcept {
  return v * reaction_time_ + v * v / (2.0 * params_.deceleration);
}

double CollisionMonitor::MaxSafeSpeed(double free_distance) const noexcept {
  if (!(free_distance > 0.0)) return 0.0;
  const double a = params_.deceleration, t = reaction_time_;
  return a * (-t + std::sqrt(t * t + 2.0 * free_distance / a));
}

double CollisionMonitor::FastestCornerSpeed(double u, double omega) const noexcept {
  const double hl = half_length_ + params_.margin, hw = half_width_ + params_.margin;
  double fastest = 0.0;
  for (double cx : {params_.footprint_offset - hl, params_.footprint_offset + hl}) {
    for (double cy : {-hw, hw}) {
      fastest = std::max(fastest, std::hypot(u - omega * cy, omega * cx));  // v + ω × r
    }
  }
  return fastest;
}

inline void CollisionMonitor::Keep(double x, double y, double distance_squared,
                                   double reach_squared) noexcept {
  if (kept_ >= static_cast<int>(px_.size()) || distance_squared > reach_squared) return;
  const double dx = std::max(std::abs(x - params_.footprint_offset) - half_length_, 0.0);
  const double dy = std::max(std::abs(y) - half_width_, 0.0);
  px_[kept_] = x;
  py_[kept_] = y;
  // Most points are farther from the footprint than both inflations: then d0 below is not
  // needed, and its hypot is spared (the squared test is wider than hypot's rounding).
  const double far = std::max(params_.margin, slow_inflation_) * (1.0 + 1e-9);
  if (dx * dx + dy * dy > far * far) {
    const double limit = params_.margin - kTiny, slow_limit = slow_inflation_ - kTiny;
    threshold_[kept_] = limit > 0.0 ? limit * limit : -1.0;
    slow_threshold_[kept_] = slow_limit > 0.0 ? slow_limit * slow_limit : -1.0;
    ++kept_;
    return;
  }
  const double d0 = std::hypot(dx, dy);
  if (d0 <= 0.0) return;  // inside the footprint: contact already, no motion can help
  const double limit = std::min(params_.margin, d0) - kTiny;
  threshold_[kept_] = limit > 0.0 ? limit * limit : -1.0;
  const double slow_limit = std::min(slow_inflation_, d0) - kTiny;
  slow_threshold_[kept_] = slow_limit > 0.0 ? slow_limit * slow_limit : -1.0;
  ++kept_;
}

void CollisionMonitor::CloseGroup(int begin) noexcept {
  if (kept_ <= begin || groups_ >= static_cast<int>(group_x_.size())) return;
  const BoundingCircle circle = BoundingCircleOf(px_.data(), py_.data(), begin, kept_);
  const int g = groups_++;
  group_x_[g] = circle.x;
  group_y_[g] = circle.y;
  group_radius_[g] = circle.radius + kBoundSlack +
                     kBoundRelative * (std::abs(group_x_[g]) + std::abs(group_y_[g]));
  group_begin_[g] = begin;
  group_end_[g] = kept_;
  group_chunk_[g] = -1;
}

double CollisionMonitor::Sweep(double u, double omega, double speed, double horizon, bool slow_zone,
                               int* candidates_tested) noexcept {
  if (candidates_tested) *candidates_tested = 0;
  if (!(speed > 0.0) || !(horizon > 0.0) || groups_ == 0) return kInf;
  // Unit corner speed: after a corner path length s the robot has turned θ = ω' s and its
  // reference point moved along the arc of curvature ω'/u'.
  const double unit_u = u / speed, unit_omega = omega / speed;
  // Steps of kStep, the last one ending exactly at the horizon: a short horizon (a robot that
  // barely moves) tests only the poses it can reach, not a whole step ahead.
  const int steps = static_cast<int>(std::ceil(horizon / kStep));
  // Only points that the inflated footprint can reach somewhere along the arc are tested: the
  // footprint's centre moves on a circle about the turning centre (a line when going straight),
  // and the inflated footprint lies within hit_radius of its centre, so a point farther than
  // that from the whole circle is never hit. Dropping those points leaves the first blocked step,
  // and so the result, exactly as without the test; it saves most of the work in open space.
  const double inflation = slow_zone ? slow_inflation_ : params_.margin;
  const double* threshold = slow_zone ? slow_threshold_.data() : threshold_.data();
  const double hit_radius = slow_zone ? slow_hit_radius_ : hit_radius_;
  const int candidates = SweepCandidates(unit_u, unit_omega, steps * kStep, inflation, hit_radius);
  if (candidates_tested) *candidates_tested = candidates;
  if (candidates == 0) return kInf;
  // Steps in blocks of kBlock: no point of the footprint moves farther than the fastest corner,
  // whose path length s counts, so within a block the footprint stays within half the block's
  // path length of where it is at the block's middle. A point can then be hit within the block
  // only if it lies within hit_radius + that of the footprint's centre there, and within
  // `inflation` + that of the footprint itself (a point is hit only closer than `inflation`);
  // each block tests only those points. Again a saving that leaves the first blocked step
  // unchanged (the 1e-5 m covers the rounding of the poses, R (1 − cos θ) for a wide arc).
  constexpr int kBlock = 8;
  double last_free = 0.0;
  for (int first = 1; first <= steps; first += kBlock) {
    const int last = std::min(first + kBlock - 1, steps);
    const double s_first = std::min(first * kStep, horizon),
                 s_last = std::min(last * kStep, horizon);
    const ArcPoint middle = ArcPose(unit_u, unit_omega, 0.5 * (s_first + s_last));
    const double mx = middle.x, my = middle.y, mc = middle.cos_theta, ms = middle.sin_theta;
    const double cx = mx + params_.footprint_offset * mc;
    const double cy = my + params_.footprint_offset * ms;
    const double block_reach = hit_radius + 0.5 * (s_last - s_first) + 1e-6;
    const double block_reach_squared = block_reach * block_reach;
    const double hit_reach = inflation + 0.5 * (s_last - s_first) + 1e-5;
    const double hit_reach_squared = hit_reach * hit_reach;
    int near = 0;
    for (int cg = 0, i = 0; cg < candidate_groups_; i = candidate_group_end_[cg++]) {
      // First the candidates' group, by its bounding circle.
      const int g = candidate_group_[cg];
      const double gx = group_x_[g] - cx, gy = group_y_[g] - cy;
      const double group_reach = block_reach + group_radius_[g] + kBoundSlack;
      if (gx * gx + gy * gy > group_reach * group_reach) continue;
      for (; i < candidate_group_end_[cg]; ++i) {
        const int j = candidate_[i];
        const double dx = px_[j] - cx, dy = py_[j] - cy;
        if (dx * dx + dy * dy > block_reach_squared) continue;
        const double wx = px_[j] - mx, wy = py_[j] - my;
        const double lx = mc * wx + ms * wy - params_.footprint_offset;
        const double ly = -ms * wx + mc * wy;
        const double ex = std::max(std::abs(lx) - half_length_, 0.0);
        const double ey = std::max(std::abs(ly) - half_width_, 0.0);
        if (ex * ex + ey * ey <= hit_reach_squared) block_candidate_[near++] = j;
      }
    }
    for (int k = first; k <= last; ++k) {
      const double s = std::min(k * kStep, horizon);
      if (near > 0) {
        const ArcPoint pose = ArcPose(unit_u, unit_omega, s);
        const double x = pose.x, y = pose.y, c = pose.cos_theta, sn = pose.sin_theta;
        for (int i = 0; i < near; ++i) {
          const int j = block_candidate_[i];
          // The point in the robot frame at the moved pose: R(−θ) (p − position).
          const double wx = px_[j] - x, wy = py_[j] - y;
          const double lx = c * wx + sn * wy - params_.footprint_offset;
          const double ly = -sn * wx + c * wy;
          const double dx = std::max(std::abs(lx) - half_length_, 0.0);
          const double dy = std::max(std::abs(ly) - half_width_, 0.0);
          if (dx * dx + dy * dy < threshold[j] || (threshold[j] < 0.0 && dx == 0.0 && dy == 0.0)) {
            return last_free;
          }
        }
      }
      last_free = s;
    }
  }
  return kInf;
}

int CollisionMonitor::SweepCandidates(double unit_u, double unit_omega, double path_length,
                                      double inflation, double hit_radius) noexcept {
  // Slack for rounding in the distances below, and for the small-angle form of the pose that
  // Sweep uses while the turn is below 1e-9 rad.
  constexpr double kSlack = 1e-6;
  const double offset = params_.footprint_offset;
  const double turn = std::abs(unit_omega) * path_length;
  // And only points near the part of the circle that the arc covers: the footprint's centre
  // moves no faster than the fastest corner, so over the path it stays within path_length / 2
  // of where it is halfway (1e-5 m for the rounding of the poses, as in Sweep).
  const ArcPoint middle = ArcPose(unit_u, unit_omega, 0.5 * path_length);
  const double middle_x = middle.x + offset * middle.cos_theta;
  const double middle_y = middle.y + offset * middle.sin_theta;
  const double path_reach = 0.5 * path_length + hit_radius + 1e-5;
  const double path_reach_squared = path_reach * path_reach;
  auto near_path = [&](double x, double y) {
    const double dx = x - middle_x, dy = y - middle_y;
    return dx * dx + dy * dy <= path_reach_squared;
  };
  // Each test below is made first on a group's bounding circle, widened by the rounding of the
  // point test: a group that fails it has no point that passes, so its points (and, for a
  // remembered chunk, keeping them) are skipped. A group whose circle passes whole has all its
  // points taken without their tests (a candidate that cannot be hit changes nothing: Sweep
  // tests each at every step; only one that can must not be missed).
  auto group_near_path = [&](int g, bool* inside) {
    const double dx = group_x_[g] - middle_x, dy = group_y_[g] - middle_y;
    const double distance_squared = dx * dx + dy * dy;
    const double farthest = path_reach + group_radius_[g] + kBoundSlack;
    const double within = path_reach - group_radius_[g];
    *inside = (within > 0.0) & (distance_squared <= within * within);
    return distance_squared <= farthest * farthest;
  };
  // The groups whose circles pass `passes` are first listed without a branch: which ones do
  // follows no pattern that a branch predictor learns (most fail), and this loop runs for every
  // group of every sweep; only the groups listed take the branches that follow.
  // `passes(x, y, radius)` is 1.0 or 0.0, from selects that the compiler vectorises (this file
  // is compiled with -fno-trapping-math for it: phri reads no floating-point exception flags).
  auto list_groups = [&](auto&& passes) {
    const double* x = group_x_.data();
    const double* y = group_y_.data();
    const double* radius = group_radius_.data();
    double* pass = group_pass_.data();
    for (int g = 0; g < groups_; ++g) pass[g] = passes(x[g], y[g], radius[g]);
    int* listed = group_list_.data();
    int passing = 0;
    for (int g = 0; g < groups_; ++g) {
      listed[passing] = g;
      passing += static_cast<int>(pass[g] != 0.0);
    }
    return passing;
  };
  // group_near_path's test as 1.0 or 0.0, the same comparison.
  auto circle_near_path = [&](double x, double y, double radius) {
    const double dx = x - middle_x, dy = y - middle_y;
    const double farthest = path_reach + radius + kBoundSlack;
    return dx * dx + dy * dy <= farthest * farthest ? 1.0 : 0.0;
  };
  int count = 0;
  // Takes all the points of group g as candidates.
  auto take_all = [&](int g) {
    for (int j = group_begin_[g]; j < group_end_[g]; ++j) candidate_[count++] = j;
  };
  candidate_groups_ = 0;
  // Notes the candidates of group g, from `begin` on, as one candidate group for Sweep's blocks.
  auto close = [&](int g, int begin) {
    if (count == begin) return;
    candidate_group_[candidate_groups_] = g;
    candidate_group_end_[candidate_groups_++] = count;
  };
  if (turn < 1e-6) {
    // Straight (or a turn of at most a micro-radian over the path): the footprint's centre stays
    // within path_length · turn / 2 + |offset| · turn of the line y = 0, and the rectangle,
    // turned by at most `turn`, within half_width + half_length · turn of its centre's line.
    const double reach = half_width_ + inflation + kSlack +
                         (0.5 * path_length + std::abs(offset) + half_length_) * turn;
    // Bitwise: both tests always, one branch on their result (whether a point lies in the
    // region follows no pattern a branch predictor learns).
    auto in_region = [&](double x, double y) {
      return (static_cast<int>(std::abs(y) <= reach) & static_cast<int>(near_path(x, y))) != 0;
    };
    const int passing = list_groups([&](double x, double y, double radius) {
      return (std::abs(y) - radius > reach + kBoundSlack ? 0.0 : 1.0) *
             circle_near_path(x, y, radius);
    });
    for (int l = 0; l < passing; ++l) {
      const int g = group_list_[l];
      bool inside = false;
      group_near_path(g, &inside);
      if (group_chunk_[g] >= 0) {
        if (!ChunkReaches(group_chunk_[g], in_region)) continue;
        KeepChunk(group_chunk_[g], g);
      }
      const int begin = count;
      if (inside && std::abs(group_y_[g]) + group_radius_[g] <= reach) {
        take_all(g);
      } else {
        for (int j = group_begin_[g]; j < group_end_[g]; ++j) {
          candidate_[count] = j;  // kept only if in the region, without a branch
          count += static_cast<int>(in_region(px_[j], py_[j]));
        }
      }
      close(g, begin);
    }
    return count;
  }
  // Turning centre (0, R), R = u'/ω': the footprint turns about it, so each of its points keeps
  // its distance to it, and the inflated footprint stays in the ring between the rectangle's
  // nearest point and its farthest corner, widened by the inflation (kSlack (1 + |R|) for the
  // rounding of the poses).
  const double radius = unit_u / unit_omega;
  const double slack = kSlack * (1.0 + std::abs(radius));
  const double nearest_x = std::clamp(0.0, offset - half_length_, offset + half_length_);
  const double nearest_y = std::clamp(radius, -half_width_, half_width_) - radius;
  const double farthest_x = std::abs(offset) + half_length_;
  const double farthest_y = std::abs(radius) + half_width_;
  // ‖p − centre‖ in [inner, outer], compared in squares (no square root per point).
  const double inner =
      std::max(std::hypot(nearest_x, nearest_y) - inflation - slack, 0.0);
  const double outer = std::hypot(farthest_x, farthest_y) + inflation + slack;
  const double inner_squared = inner * inner, outer_squared = outer * outer;
  const double group_slack = kBoundSlack + kBoundRelative * (std::abs(radius) + outer);
  auto in_region = [&](double x, double y) {
    const double dy = y - radius;
    const double point_squared = x * x + dy * dy;
    return (static_cast<int>(point_squared >= inner_squared) &  // bitwise, as in the straight case
            static_cast<int>(point_squared <= outer_squared) & static_cast<int>(near_path(x, y))) !=
           0;
  };
  const int passing = list_groups([&](double x, double y, double group_radius) {
    const double gy = y - radius;
    const double from_centre_squared = x * x + gy * gy;
    const double farthest = outer + group_slack + group_radius;
    const double nearest = inner - group_slack - group_radius;
    // Culled inside the ring's inner edge only when that is positive (0: never).
    const double inside_edge = nearest > 0.0 ? nearest : 0.0;
    return (from_centre_squared > farthest * farthest ? 0.0 : 1.0) *
           (from_centre_squared < inside_edge * inside_edge ? 0.0 : 1.0) *
           circle_near_path(x, y, group_radius);
  });
  for (int l = 0; l < passing; ++l) {
    const int g = group_list_[l];
    const double gx = group_x_[g], gy = group_y_[g] - radius;
    const double from_centre_squared = gx * gx + gy * gy;
    bool inside = false;
    group_near_path(g, &inside);
    if (group_chunk_[g] >= 0) {
      if (!ChunkReaches(group_chunk_[g], in_region)) continue;
      KeepChunk(group_chunk_[g], g);
    }
    const int begin = count;
    const double inner_bound = inner + group_radius_[g], outer_bound = outer - group_radius_[g];
    if (inside && outer_bound > 0.0 && from_centre_squared <= outer_bound * outer_bound &&
        from_centre_squared >= inner_bound * inner_bound) {
      take_all(g);
    } else {
      for (int j = group_begin_[g]; j < group_end_[g]; ++j) {
        candidate_[count] = j;  // kept only if in the region, without a branch
        count += static_cast<int>(in_region(px_[j], py_[j]));
      }
    }
    close(g, begin);
  }
  return count;
}

double CollisionMonitor::FreeDistance(std::span<const double> ranges, double u, double omega,
                                      double horizon) noexcept {
  const double hl = half_length_ + params_.margin, hw = half_width_ + params_.margin;
  const double reach = horizon + std::abs(params_.footprint_offset) + std::hypot(hl, hw);
  kept_ = 0;
  groups_ = 0;
  const int n = std::min<int>(static_cast<int>(ranges.size()), num_beams_);
  for (int first = 0; first < n; first += kChunk) {
    const int begin = kept_;
    for (int i = first; i < std::min(first + kChunk, n); ++i) {
      if (!(ranges[i] <= max_range_)) continue;  // no return
      const double x = mount_offset_ + ranges[i] * sin_[i], y = -ranges[i] * cos_[i];
      Keep(x, y, x * x + y * y, reach * reach);
    }
    if (search_ == Search::kCulled) CloseGroup(begin);
  }
  if (search_ == Search::kExhaustive) AllInOneGroup();
  return Sweep(u, omega, FastestCornerSpeed(u, omega), horizon);
}

int CollisionMonitor::NearestBeam(double x, double y, double* along,
                                  double* across) const noexcept {
  const double dx = x - mount_offset_, dy = y;  // from the scanner; beam i points (sin a, −cos a)
  if (num_beams_ < 2 || !(dx * dx + dy * dy > 0.0)) return -1;
  const double angle = std::atan2(dx, -dy);
  const int i = static_cast<int>(std::lround((angle - first_angle_) / angle_increment_));
  if (i < 0 || i >= num_beams_) return -1;
  *along = dx * sin_[i] - dy * cos_[i];
  *across = std::abs(dx * cos_[i] + dy * sin_[i]);
  return i;
}

void CollisionMonitor::Reset() noexcept {
  std::fill(memory_count_.begin(), memory_count_.end(), 0);
  std::fill(memory_nearest_.begin(), memory_nearest_.end(), kInf);
  std::fill(memory_stamp_.begin(), memory_stamp_.end(), 0);
  memory_clock_ = 0;
  memory_last_slot_ = -1;
}

void CollisionMonitor::AllInOneGroup() noexcept {
  groups_ = kept_ > 0 && !group_x_.empty() ? 1 : 0;
  if (groups_ == 0) return;
  group_x_[0] = group_y_[0] = 0.0;
  group_radius_[0] = kInf;
  group_begin_[0] = 0;
  group_end_[0] = kept_;
  group_chunk_[0] = -1;
}

inline void CollisionMonitor::ToRobot(int k, double* x, double* y) const noexcept {
  const double wx = memory_x_[k] - pose_.x, wy = memory_y_[k] - pose_.y;
  *x = pose_cos_ * wx + pose_sin_ * wy;
  *y = -pose_sin_ * wx + pose_cos_ * wy;
}

inline void CollisionMonitor::KeepRemembered(int k, double x, double y, double distance_squared,
                                             int view) noexcept {
  if (distance_squared > reach_squared_) return;  // Keep would drop it: skip its beam
  const int n = static_cast<int>(ranges_.size());
  if (!memory_edge_[k] && n == num_beams_) {
    // A smooth-surface point needs only whether it is in view, which a dot product tells
    // without atan2 (NearestBeam decides the rare point within 1e-9 of the view's edge).
    const int side = view != 0 ? view : ViewSide(x, y);
    if (side > 0) return;
    if (side < 0) {
      Keep(x, y, distance_squared, reach_squared_);
      return;
    }
  }
  double along = 0.0, across = 0.0;
  const int beam = NearestBeam(x, y, &along, &across);
  if (beam >= 0 && beam < n) {
    if (!memory_edge_[k]) return;
    if (across <= kRefuteWidth && along > 0.0 && !(ranges_[beam] <= along)) return;
  }
  Keep(x, y, distance_squared, reach_squared_);
}

int CollisionMonitor::DiscViewSide(double x, double y, double radius) const noexcept {
  if (!view_test_) return 0;
  const double dx = x - mount_offset_, dy = y;
  const double distance = std::sqrt(dx * dx + dy * dy);
  if (!(distance > radius * (1.0 + 1e-9) + 1e-6)) return 0;  // the scanner is (nearly) inside
  // The disc's directions lie within b = asin(radius / distance) of its centre's, at angle a
  // from the view's middle, so their angle to the middle is in [a − b, a + b]; ViewSide's
  // cosine is then at least cos(a + b) (when a + b ≤ π) and at most cos(a − b) (when a ≥ b).
  const double cos_a = ViewDot(x, y) / distance;
  const double sin_a = std::abs(dx * view_middle_cos_ + dy * view_middle_sin_) / distance;
  const double sin_b = radius / distance, cos_b = std::sqrt(1.0 - sin_b * sin_b);
  constexpr double kEdge = 1e-9 + 1e-9;  // ViewSide's undecided band, and rounding
  if (cos_a >= -cos_b && cos_a * cos_b - sin_a * sin_b > view_half_cos_ + kEdge) return 1;
  if (cos_a <= cos_b && cos_a * cos_b + sin_a * sin_b < view_half_cos_ - kEdge) return -1;
  return 0;
}

template <typename InRegion>
inline bool CollisionMonitor::ChunkReaches(int chunk, InRegion&& in_region) const noexcept {
  const int m = chunk / chunks_per_slot_, c = chunk % chunks_per_slot_;
  const int first = m * num_beams_ + c * kChunk;
  const int last = m * num_beams_ + std::min((c + 1) * kChunk, memory_count_[m]);
  for (int k = first; k < last; ++k) {
    double x, y;
    ToRobot(k, &x, &y);
    if (in_region(x, y)) return true;
  }
  return false;
}

inline void CollisionMonitor::KeepChunk(int chunk, int group) noexcept {
  const int m = chunk / chunks_per_slot_, c = chunk % chunks_per_slot_;
  const int first = m * num_beams_ + c * kChunk;
  const int last = m * num_beams_ + std::min((c + 1) * kChunk, memory_count_[m]);
  const int view = static_cast<int>(ranges_.size()) == num_beams_
                       ? DiscViewSide(group_x_[group], group_y_[group], group_radius_[group])
                       : 0;
  group_begin_[group] = kept_;
  for (int k = first; k < last; ++k) {
    if (view > 0 && !memory_edge_[k]) continue;  // in view and smooth: this scan sees it
    double x, y;
    ToRobot(k, &x, &y);
    KeepRemembered(k, x, y, x * x + y * y, view);
  }
  group_end_[group] = kept_;
  group_chunk_[group] = -1;
}

void CollisionMonitor::GatherMemory(bool moved, bool nearness) noexcept {
  const bool culled = search_ == Search::kCulled && std::isfinite(pose_.x) &&
                      std::isfinite(pose_.y) && std::isfinite(pose_cos_) &&
                      std::isfinite(pose_sin_) && std::isfinite(reach_squared_);
  const double reach = std::sqrt(reach_squared_);
  // A chunk without an edge point that lies wholly in the half-plane ahead of the scanner is in
  // view (wide_view_) with every point smooth: with a full scan, none of its points counts, so it
  // is not even a group. The 1e-6 m is far above the rounding of the points' dot products.
  const double drop_seen = wide_view_ && static_cast<int>(ranges_.size()) == num_beams_ ? 1.0 : 0.0;
  for (int m = 0; m < memory_slots_; ++m) {
    if (m == memory_last_slot_ && !moved) continue;  // this scan replaces it
    const int count = memory_count_[m];
    if (!culled) {
      double nearest_squared = kInf;
      for (int j = 0; j < count; ++j) {
        const int k = m * num_beams_ + j;
        double x, y;
        ToRobot(k, &x, &y);
        const double distance_squared = x * x + y * y;
        nearest_squared = std::min(nearest_squared, distance_squared);
        KeepRemembered(k, x, y, distance_squared, 0);
      }
      memory_nearest_[m] = std::sqrt(nearest_squared);
      continue;
    }
    // Culled: a chunk whose circle lies beyond the reach holds no point to keep; the others
    // become groups that Sweep keeps on demand.
    // First every chunk's circle in the robot frame (ChunkInRobotFrame's arithmetic) and whether
    // it is kept, as 1.0 or 0.0, in a loop that the compiler vectorises; then the kept ones are
    // moved down into place (which chunks are culled follows no pattern that a branch predictor
    // learns: a third of them are).
    const int chunks = (count + kChunk - 1) / kChunk;
    const int first_chunk = m * chunks_per_slot_;
    double* circle_x = group_x_.data() + groups_;
    double* circle_y = group_y_.data() + groups_;
    double* circle_radius = group_radius_.data() + groups_;
    ChunksInRobotFrame({pose_.x, pose_.y, pose_cos_, pose_sin_, pose_slack_, mount_offset_,
                        view_middle_sin_, view_middle_cos_, reach, drop_seen},
                       chunks, chunk_x_.data() + first_chunk, chunk_y_.data() + first_chunk,
                       chunk_radius_.data() + first_chunk, chunk_smooth_.data() + first_chunk,
                       circle_x, circle_y, circle_radius, group_pass_.data());
    const double* keep = group_pass_.data();
    for (int c = 0; c < chunks; ++c) {
      const int g = groups_;
      group_x_[g] = circle_x[c];
      group_y_[g] = circle_y[c];
      group_radius_[g] = circle_radius[c];
      group_chunk_[g] = first_chunk + c;  // its kept range is set when KeepChunk keeps it
      groups_ += static_cast<int>(keep[c] != 0.0);
    }
    if (!nearness) continue;
    // The point found nearest last time bounds the slot's nearest point from above.
    slot_exact_[m] = count == 0;
    slot_nearest_squared_[m] = kInf;
    if (count > 0) {
      int& nearest_point = memory_nearest_point_[m];
      if (nearest_point >= count) nearest_point = 0;
      double x, y;
      ToRobot(m * num_beams_ + nearest_point, &x, &y);
      slot_nearest_squared_[m] = x * x + y * y;
    }
    memory_nearest_[m] = std::sqrt(slot_nearest_squared_[m]);
  }
  if (!culled || !nearness) return;
  // Only the slot to replace needs its nearest point's bin exactly: the largest bin, the oldest
  // among equals, the first among those (the order of the choice in Limit). Until no slot's upper
  // bound can beat the best exact one, the slot with the best upper bound is searched; the
  // others keep their upper bounds, which lose to it (and their exact bins would too).
  auto beats = [&](double bin_a, int a, double bin_b, int b) {
    if (bin_a != bin_b) return bin_a > bin_b;
    if (memory_stamp_[a] != memory_stamp_[b]) return memory_stamp_[a] < memory_stamp_[b];
    return a < b;
  };
  for (int m = 0; m < memory_slots_; ++m) {
    slot_bin_[m] = std::floor(memory_nearest_[m] / kEvictionBin);
  }
  const double* bins = slot_bin_.data();
  for (;;) {
    int best = -1, next = -1;
    for (int m = 0; m < memory_slots_; ++m) {
      if (slot_exact_[m]) {
        if (best < 0 || beats(bins[m], m, bins[best], best)) best = m;
      } else if (next < 0 || beats(bins[m], m, bins[next], next)) {
        next = m;
      }
    }
    if (next < 0 || (best >= 0 && !beats(bins[next], next, bins[best], best))) return;
    SearchNearest(next);
    slot_bin_[next] = std::floor(memory_nearest_[next] / kEvictionBin);
  }
}

inline void CollisionMonitor::ChunkInRobotFrame(int chunk, double* x, double* y,
                                                double* radius) const noexcept {
  const double wx = chunk_x_[chunk] - pose_.x, wy = chunk_y_[chunk] - pose_.y;
  *x = pose_cos_ * wx + pose_sin_ * wy;
  *y = -pose_sin_ * wx + pose_cos_ * wy;
  *radius = chunk_radius_[chunk] + pose_slack_;
}

void CollisionMonitor::SearchNearest(int m) noexcept {
  // A chunk is searched only if its circle reaches into a lower bin than the nearest point
  // found so far: the points left out cannot change that bin.
  double best_squared = slot_nearest_squared_[m];
  double best_bin = std::floor(std::sqrt(best_squared) / kEvictionBin);
  // The test below without its root, division and floor for the chunks clearly beyond the bin's
  // lower edge: farther than 1e-9 beyond it, the rounding of those cannot bring a chunk into a
  // lower bin (best_bin is a whole number, so floor(q) < best_bin exactly when q < best_bin).
  auto clearly_beyond = [](double bin) {
    const double edge = bin * kEvictionBin * (1.0 + 1e-9);
    return std::isfinite(edge) ? edge : kInf;
  };
  double beyond = clearly_beyond(best_bin);
  int nearest_point = memory_nearest_point_[m];
  const int count = memory_count_[m];
  for (int c = 0; c * kChunk < count; ++c) {
    double x, y, radius;
    ChunkInRobotFrame(m * chunks_per_slot_ + c, &x, &y, &radius);
    const double clear = beyond + radius;
    if (x * x + y * y > clear * clear) continue;
    const double low = std::max(std::sqrt(x * x + y * y) - radius, 0.0);
    if (!(std::floor(low / kEvictionBin) < best_bin)) continue;
    const int first = m * num_beams_ + c * kChunk;
    const int last = m * num_beams_ + std::min((c + 1) * kChunk, count);
    for (int k = first; k < last; ++k) {
      double px, py;
      ToRobot(k, &px, &py);
      const double point_squared = px * px + py * py;
      // Without a branch: which point is nearer follows no pattern.
      const bool nearer = point_squared < best_squared;
      best_squared = nearer ? point_squared : best_squared;
      nearest_point = nearer ? k - m * num_beams_ : nearest_point;
    }
    best_bin = std::floor(std::sqrt(best_squared) / kEvictionBin);
    beyond = clearly_beyond(best_bin);
  }
  memory_nearest_point_[m] = nearest_point;
  slot_nearest_squared_[m] = best_squared;
  memory_nearest_[m] = std::sqrt(best_squared);
  slot_exact_[m] = 1;
}

void CollisionMonitor::Remember(std::span<const double> ranges, const Pose2& odometry, int slot,
                                bool moved) noexcept {
  if (memory_slots_ <= 0) return;
  const int n = std::min<int>(static_cast<int>(ranges.size()), num_beams_);
  const double c = pose_cos_, sn = pose_sin_;
  const double memory_reach_squared = memory_reach_ * memory_reach_;
  int stored = 0, nearest_point = 0;
  double nearest_squared = kInf;
  const int base = slot * num_beams_;
  double* memory_x = memory_x_.data() + base;
  double* memory_y = memory_y_.data() + base;
  unsigned char* memory_edge = memory_edge_.data() + base;
  // The chunks' bounding circles, filled as their points are stored: about the middle of their
  // bounding box, widened by the rounding of the points' transforms at any later pose but for
  // that pose's own part (ChunkInRobotFrame adds it).
  double x_low = 0.0, x_high = 0.0, y_low = 0.0, y_high = 0.0;
  unsigned char chunk_edge = 0;
  int in_chunk = 0;
  auto close_chunk = [&] {
    const int chunk = slot * chunks_per_slot_ + (stored - 1) / kChunk;
    const BoundingCircle circle = CircleAboutBox(x_low, x_high, y_low, y_high);
    chunk_x_[chunk] = circle.x;
    chunk_y_[chunk] = circle.y;
    chunk_radius_[chunk] =
        circle.radius + kBoundSlack +
        kBoundRelative * (std::abs(chunk_x_[chunk]) + std::abs(chunk_y_[chunk]) + circle.radius);
    chunk_edge_[chunk] = chunk_edge;
    chunk_smooth_[chunk] = chunk_edge ? 0.0 : 1.0;
    in_chunk = 0;
  };
  for (int i = 0; i < n; ++i) {
    if (!(ranges[i] <= max_range_)) continue;
    const double x = scan_x_[i], y = scan_y_[i];  // ScanPoints, in Limit
    const double distance_squared = scan_distance_squared_[i];
    if (!(distance_squared <= memory_reach_squared)) continue;
    const double odometry_x = odometry.x + c * x - sn * y;
    const double odometry_y = odometry.y + sn * x + c * y;
    memory_x[stored] = odometry_x;
    memory_y[stored] = odometry_y;
    // An edge: a neighbouring beam returns from much farther or not at all, so the surface
    // ends between the two beams (a door frame, a table's corner).
    const double jump = ranges[i] + kEdgeJump;
    const unsigned char edge =
        (i > 0 && !(ranges[i - 1] <= jump)) || (i + 1 < n && !(ranges[i + 1] <= jump));
    memory_edge[stored] = edge;
    if (distance_squared < nearest_squared) {
      nearest_squared = distance_squared;
      nearest_point = stored;
    }
    if (in_chunk == 0) {
      x_low = x_high = odometry_x;
      y_low = y_high = odometry_y;
      chunk_edge = edge;
    } else {
      x_low = std::min(x_low, odometry_x);
      x_high = std::max(x_high, odometry_x);
      y_low = std::min(y_low, odometry_y);
      y_high = std::max(y_high, odometry_y);
      chunk_edge |= edge;
    }
    ++stored;
    if (++in_chunk == kChunk) close_chunk();
  }
  if (in_chunk > 0) close_chunk();
  memory_count_[slot] = stored;
  memory_nearest_[slot] = std::sqrt(nearest_squared);
  memory_nearest_point_[slot] = nearest_point;
  if (moved) {
    memory_last_slot_ = slot;
    memory_pose_ = odometry;
  }
}

MonitorResult CollisionMonitor::Limit(std::span<const double> ranges, const Pose2& odometry,
                                      double u_measured, double omega_measured, double* u,
                                      double* omega) noexcept {
  MonitorResult result;
  result.u_in = *u;
  result.omega_in = *omega;
  if (*u < -params_.reverse_speed) {
    // Backward: nothing is seen behind the robot, so only a slow, documented speed.
    const double scale = params_.reverse_speed / -*u;
    *u *= scale;
    *omega *= scale;
    result.scale = scale;
    result.omega_scale = scale;
    result.reverse_limited = true;
  }
  const double c = std::cos(odometry.psi), sn = std::sin(odometry.psi);
  const double body = body_;
  const double speed = FastestCornerSpeed(*u, *omega);
  const double horizon = StoppingDistance(speed);
  double reach =
      std::max(horizon, StoppingDistance(FastestCornerSpeed(u_measured, omega_measured))) + kStep +
      body;
  if (slow_zone_ && *u > params_.slowdown_speed) reach = std::max(reach, slow_zone_reach_);
  const double reach_squared = reach * reach;

  // This scan: tested, and remembered (odometry frame) within the reach of a full-speed stop.
  const int n = std::min<int>(static_cast<int>(ranges.size()), num_beams_);
  kept_ = 0;
  groups_ = 0;
  pose_ = odometry;
  pose_cos_ = c;
  pose_sin_ = sn;
  reach_squared_ = reach_squared;
  // The pose's part of the rounding of the remembered points' transforms (chunk_radius_).
  pose_slack_ = kBoundRelative * (std::abs(odometry.x) + std::abs(odometry.y));
  ranges_ = ranges.first(n);
  // A new slot only once the robot has moved kStep or turned kMemoryTurn since the last one:
  // standing still (held at an obstacle) does not forget what earlier poses saw, such as a door
  // frame's edge that the current scan, from beside it, no longer hits.
  const bool moved =
      memory_last_slot_ < 0 ||
      std::hypot(odometry.x - memory_pose_.x, odometry.y - memory_pose_.y) >= kStep ||
      std::abs(WrapAngle(odometry.psi - memory_pose_.psi)) >= kMemoryTurn;
  // Remembered points, moved into the robot frame: out of the scanner's view they are all it
  // knows. In view the scan samples the scene once per beam and misses what lies between two,
  // such as a door frame's edge at a grazing angle: remembered edge points count there too,
  // unless a beam of this scan passes right through them (free space). Smooth surfaces in view
  // are left to this scan, so that range noise does not pile up into phantom obstacles. Each
  // slot's nearest point is noted for the choice of the slot to replace.
  GatherMemory(moved, moved || search_ == Search::kExhaustive);
  // The slot this scan goes to: the last one while the robot stands still; else an empty slot,
  // or the one whose nearest point is farthest from the robot (in bins of kEvictionBin, the
  // oldest among equals). Not simply the oldest: a robot turning on the spot beside an obstacle
  // that has left the scanner's view would forget it after memory_scans samples and swing its
  // rear into it. The bins keep range noise from selecting the scans whose points it happened to
  // bring closest (phantom obstacles beside the robot).
  int slot = memory_last_slot_;
  if (moved && memory_slots_ > 0) {
    auto bin = [&](int m) { return std::floor(memory_nearest_[m] / kEvictionBin); };
    slot = 0;
    for (int m = 1; m < memory_slots_; ++m) {
      const double bm = bin(m), bs = bin(slot);
      if (bm > bs || (bm == bs && memory_stamp_[m] < memory_stamp_[slot])) slot = m;
    }
    memory_stamp_[slot] = ++memory_clock_;
  }
  ScanPoints(n, mount_offset_, ranges.data(), sin_.data(), cos_.data(), scan_x_.data(),
             scan_y_.data(), scan_distance_squared_.data());
  for (int first = 0; first < n; first += kChunk) {
    const int begin = kept_;
    for (int i = first; i < std::min(first + kChunk, n); ++i) {
      if (!(ranges[i] <= max_range_)) continue;
      Keep(scan_x_[i], scan_y_[i], scan_distance_squared_[i], reach_squared);
    }
    if (search_ == Search::kCulled) CloseGroup(begin);
  }
  if (search_ == Search::kExhaustive) AllInOneGroup();
  Decide(u_measured, omega_measured, speed, u, omega, &result);
  // Stored after the tests: the slot's old points may still be kept on demand until then.
  Remember(ranges, odometry, slot, moved);
  return result;
}

void CollisionMonitor::Decide(double u_measured, double omega_measured, double speed, double* u,
                              double* omega, MonitorResult* result) noexcept {
  // The robot still moves along its measured arc while the plant lags the command: that arc
  // must be stoppable too, else brake now.
  const double measured = FastestCornerSpeed(u_measured, omega_measured);
  if (measured > 0.0) {
    const double free = Sweep(u_measured, omega_measured, measured, StoppingDistance(measured));
    if (std::isfinite(free)) {  // blocked within the stopping distance: faster than safe
      result->free_distance = free;
      result->scale = 0.0;
      result->omega_scale = 0.0;
      result->limited = true;
      *u = 0.0;
      *omega = 0.0;
      return;
    }
  }
  if (!(speed > 0.0)) return;
  // Path length over which the slow zone's sweep of this (u, ω) found no point near the arc.
  double empty_path = 0.0;
  if (slow_zone_ && *u > params_.slowdown_speed) {
    int candidates = 0;
    if (std::isfinite(
            Sweep(*u, *omega, speed, params_.slowdown_distance, /*slow_zone=*/true, &candidates))) {
      const double slow = params_.slowdown_speed / *u;
      *u *= slow;
      *omega *= slow;
      result->scale *= slow;
      result->omega_scale *= slow;
      result->slowed = true;
    } else if (candidates == 0 && search_ == Search::kCulled) {  // kExhaustive: no shortcut
      empty_path = std::ceil(params_.slowdown_distance / kStep) * kStep;
    }
  }
  double free = 0.0;
  const double scale = ArcScale(*u, *omega, measured, &free, empty_path);
  result->free_distance = free;
  if (scale >= 1.0) return;
  result->limited = true;
  if (scale > 0.0 || !(*u > 0.0) || *omega == 0.0) {
    *u *= scale;
    *omega *= scale;
    result->scale *= scale;
    result->omega_scale *= scale;
    return;
  }
  // The arc is blocked where the robot stands (an obstacle at the margin, e.g. beside a front
  // corner): keeping the arc would hold the robot for as long as the person steers this way. A
  // tighter arc in the same turning direction (less forward speed, down to turning in place) is
  // tried instead, so that a person steering away from the obstacle can turn away from it.
  double best_progress = 0.0, best_forward = 0.0, best_turn = 0.0;
  for (double forward : {0.5, 0.25, 0.0}) {
    double candidate_free = 0.0;
    const double s = ArcScale(forward * *u, *omega, measured, &candidate_free);
    const double progress = s * (1.0 + forward);  // share of u plus share of ω kept
    if (progress > best_progress) {
      best_progress = progress;
      best_forward = s * forward;
      best_turn = s;
      result->free_distance = candidate_free;
    }
  }
  *u *= best_forward;
  *omega *= best_turn;
  result->scale *= best_forward;
  result->omega_scale *= best_turn;
}

double CollisionMonitor::ArcScale(double u, double omega, double measured_speed,
                                  double* free_distance, double empty_path) noexcept {
  const double speed = FastestCornerSpeed(u, omega);
  if (!(speed > 0.0)) {
    *free_distance = kInf;
    return 1.0;
  }
  const double horizon = StoppingDistance(speed);
  // The slow zone's region (the same arc, a wider inflation, a path at least as long) holds the
  // region of this sweep: with no point in it, this sweep has none either and is free.
  if (std::ceil(horizon / kStep) * kStep <= empty_path) {
    *free_distance = kInf;
    return 1.0;
  }
  *free_distance = Sweep(u, omega, speed, horizon);
  if (std::isinf(*free_distance)) return 1.0;
  const double safe = MaxSafeSpeed(*free_distance);
  // Already faster than the safe speed: brake now rather than follow the lagging limit.
  return measured_speed > safe ? 0.0 : std::min(1.0, safe / speed);
}

}  // namespace phri
