#include "phri/control/collision_monitor.h"

#include <algorithm>
#include <cmath>

namespace phri {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTiny = 1e-9;  // [m] rounding allowance when a point must not come closer
}  // namespace

CollisionMonitor::CollisionMonitor(const ControllerConfig& config)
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
  // Points farther than a stop from full speed can reach never matter.
  const double body = std::abs(params_.footprint_offset) +
                      std::hypot(half_length_ + params_.margin, half_width_ + params_.margin);
  memory_reach_ = body + kStep +
                  StoppingDistance(FastestCornerSpeed(config.limits.max_linear_speed,
                                                      config.limits.max_angular_speed));
  if (slow_zone_) memory_reach_ = std::max(memory_reach_, SlowZoneReach());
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

void CollisionMonitor::Keep(double x, double y, double distance_squared,
                            double reach_squared) noexcept {
  if (kept_ >= static_cast<int>(px_.size()) || distance_squared > reach_squared) return;
  const double dx = std::max(std::abs(x - params_.footprint_offset) - half_length_, 0.0);
  const double dy = std::max(std::abs(y) - half_width_, 0.0);
  const double d0 = std::hypot(dx, dy);
  if (d0 <= 0.0) return;  // inside the footprint: contact already, no motion can help
  px_[kept_] = x;
  py_[kept_] = y;
  const double limit = std::min(params_.margin, d0) - kTiny;
  threshold_[kept_] = limit > 0.0 ? limit * limit : -1.0;
  const double slow_limit = std::min(slow_inflation_, d0) - kTiny;
  slow_threshold_[kept_] = slow_limit > 0.0 ? slow_limit * slow_limit : -1.0;
  ++kept_;
}

double CollisionMonitor::Sweep(double u, double omega, double horizon,
                               bool slow_zone) const noexcept {
  const double speed = FastestCornerSpeed(u, omega);
  if (!(speed > 0.0) || !(horizon > 0.0) || kept_ == 0) return kInf;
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
  const int candidates = SweepCandidates(unit_u, unit_omega, steps * kStep, inflation);
  if (candidates == 0) return kInf;
  const double hit_radius = std::hypot(half_length_ + inflation, half_width_ + inflation);
  // The pose after a corner path length s: reference point (x, y), heading θ.
  auto pose_at = [&](double s, double* x, double* y, double* theta) {
    *theta = unit_omega * s;
    if (std::abs(*theta) < 1e-9) {
      *x = unit_u * s;
      *y = 0.5 * unit_u * s * *theta;
    } else {
      const double radius = unit_u / unit_omega;
      *x = radius * std::sin(*theta);
      *y = radius * (1.0 - std::cos(*theta));
    }
  };
  // Steps in blocks of kBlock: a point can be hit within a block only if it lies within
  // hit_radius + half the block's path length of the footprint's centre at the block's middle
  // (the centre moves no faster than the fastest corner, whose path length s counts), so each
  // block tests only those points. Again a saving that leaves the first blocked step unchanged.
  constexpr int kBlock = 8;
  double last_free = 0.0;
  for (int first = 1; first <= steps; first += kBlock) {
    const int last = std::min(first + kBlock - 1, steps);
    const double s_first = std::min(first * kStep, horizon),
                 s_last = std::min(last * kStep, horizon);
    double mx, my, mtheta;
    pose_at(0.5 * (s_first + s_last), &mx, &my, &mtheta);
    const double cx = mx + params_.footprint_offset * std::cos(mtheta);
    const double cy = my + params_.footprint_offset * std::sin(mtheta);
    const double block_reach = hit_radius + 0.5 * (s_last - s_first) + 1e-6;
    const double block_reach_squared = block_reach * block_reach;
    int near = 0;
    for (int i = 0; i < candidates; ++i) {
      const int j = candidate_[i];
      const double dx = px_[j] - cx, dy = py_[j] - cy;
      if (dx * dx + dy * dy <= block_reach_squared) block_candidate_[near++] = j;
    }
    for (int k = first; k <= last; ++k) {
      const double s = std::min(k * kStep, horizon);
      if (near > 0) {
        double x, y, theta;
        pose_at(s, &x, &y, &theta);
        const double c = std::cos(theta), sn = std::sin(theta);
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
                                      double inflation) const noexcept {
  const double hit_radius = std::hypot(half_length_ + inflation, half_width_ + inflation);
  // Slack for rounding in the distances below, and for the small-angle form of the pose that
  // Sweep uses while the turn is below 1e-9 rad.
  constexpr double kSlack = 1e-6;
  const double offset = params_.footprint_offset;
  const double turn = std::abs(unit_omega) * path_length;
  int count = 0;
  if (turn < 1e-6) {
    // Straight (or a turn of at most a micro-radian over the path): the centre stays within
    // path_length · turn / 2 + |offset| · turn of the line y = 0.
    const double reach = hit_radius + kSlack + (0.5 * path_length + std::abs(offset)) * turn;
    for (int j = 0; j < kept_; ++j) {
      if (std::abs(py_[j]) <= reach) candidate_[count++] = j;
    }
    return count;
  }
  // Turning centre (0, R), R = u'/ω'; the footprint's centre (offset, 0) circles it at radius
  // hypot(offset, R).
  const double radius = unit_u / unit_omega;
  const double centre_radius = std::hypot(offset, radius);
  const double reach = hit_radius + kSlack * (1.0 + std::abs(radius));
  // |‖p − centre‖ − centre_radius| ≤ reach, compared in squares (no square root per point).
  const double inner = std::max(centre_radius - reach, 0.0), outer = centre_radius + reach;
  const double inner_squared = inner * inner, outer_squared = outer * outer;
  for (int j = 0; j < kept_; ++j) {
    const double dy = py_[j] - radius;
    const double from_centre_squared = px_[j] * px_[j] + dy * dy;
    if (from_centre_squared >= inner_squared && from_centre_squared <= outer_squared) {
      candidate_[count++] = j;
    }
  }
  return count;
}

double CollisionMonitor::FreeDistance(std::span<const double> ranges, double u, double omega,
                                      double horizon) noexcept {
  const double hl = half_length_ + params_.margin, hw = half_width_ + params_.margin;
  const double reach = horizon + std::abs(params_.footprint_offset) + std::hypot(hl, hw);
  kept_ = 0;
  const int n = std::min<int>(static_cast<int>(ranges.size()), num_beams_);
  for (int i = 0; i < n; ++i) {
    if (!(ranges[i] <= max_range_)) continue;  // no return
    const double x = mount_offset_ + ranges[i] * sin_[i], y = -ranges[i] * cos_[i];
    Keep(x, y, x * x + y * y, reach * reach);
  }
  return Sweep(u, omega, horizon);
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

int CollisionMonitor::ViewSide(double x, double y) const noexcept {
  if (!view_test_) return 0;
  const double dx = x - mount_offset_, dy = y;
  const double r2 = dx * dx + dy * dy;
  if (!(r2 > 0.0)) return 0;
  // cos of the angle between the point's direction (sin a, −cos a) and the view's middle.
  const double cos_to_middle = (dx * view_middle_sin_ - dy * view_middle_cos_) / std::sqrt(r2);
  if (cos_to_middle > view_half_cos_ + 1e-9) return 1;
  if (cos_to_middle < view_half_cos_ - 1e-9) return -1;
  return 0;
}

void CollisionMonitor::Reset() noexcept {
  std::fill(memory_count_.begin(), memory_count_.end(), 0);
  std::fill(memory_nearest_.begin(), memory_nearest_.end(), kInf);
  std::fill(memory_stamp_.begin(), memory_stamp_.end(), 0);
  memory_clock_ = 0;
  memory_last_slot_ = -1;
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
  const double hl = half_length_ + params_.margin, hw = half_width_ + params_.margin;
  const double body = std::abs(params_.footprint_offset) + std::hypot(hl, hw);
  const double speed = FastestCornerSpeed(*u, *omega);
  const double horizon = StoppingDistance(speed);
  double reach =
      std::max(horizon, StoppingDistance(FastestCornerSpeed(u_measured, omega_measured))) + kStep +
      body;
  if (slow_zone_ && *u > params_.slowdown_speed) reach = std::max(reach, SlowZoneReach());
  const double reach_squared = reach * reach;

  // This scan: tested, and remembered (odometry frame) within the reach of a full-speed stop.
  const int n = std::min<int>(static_cast<int>(ranges.size()), num_beams_);
  kept_ = 0;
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
  for (int m = 0; m < memory_slots_; ++m) {
    if (m == memory_last_slot_ && !moved) continue;  // this scan replaces it
    double nearest_squared = kInf;
    for (int j = 0; j < memory_count_[m]; ++j) {
      const int k = m * num_beams_ + j;
      const double wx = memory_x_[k] - odometry.x, wy = memory_y_[k] - odometry.y;
      const double x = c * wx + sn * wy, y = -sn * wx + c * wy;
      const double distance_squared = x * x + y * y;
      nearest_squared = std::min(nearest_squared, distance_squared);
      if (distance_squared > reach_squared) continue;  // Keep would drop it: skip its beam
      if (!memory_edge_[k] && n == num_beams_) {
        // A smooth-surface point needs only whether it is in view, which a dot product tells
        // without atan2 (NearestBeam decides the rare point within 1e-9 of the view's edge).
        const int side = ViewSide(x, y);
        if (side > 0) continue;
        if (side < 0) {
          Keep(x, y, distance_squared, reach_squared);
          continue;
        }
      }
      double along = 0.0, across = 0.0;
      const int beam = NearestBeam(x, y, &along, &across);
      if (beam >= 0 && beam < n) {
        if (!memory_edge_[k]) continue;
        if (across <= kRefuteWidth && along > 0.0 && !(ranges[beam] <= along)) continue;
      }
      Keep(x, y, distance_squared, reach_squared);
    }
    memory_nearest_[m] = std::sqrt(nearest_squared);
  }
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
  int stored = 0;
  double nearest_squared = kInf;
  const double memory_reach_squared = memory_reach_ * memory_reach_;
  for (int i = 0; i < n; ++i) {
    if (!(ranges[i] <= max_range_)) continue;
    const double x = mount_offset_ + ranges[i] * sin_[i], y = -ranges[i] * cos_[i];
    const double distance_squared = x * x + y * y;
    Keep(x, y, distance_squared, reach_squared);
    if (memory_slots_ > 0 && distance_squared <= memory_reach_squared) {
      const int k = slot * num_beams_ + stored;
      memory_x_[k] = odometry.x + c * x - sn * y;
      memory_y_[k] = odometry.y + sn * x + c * y;
      // An edge: a neighbouring beam returns from much farther or not at all, so the surface
      // ends between the two beams (a door frame, a table's corner).
      auto jump = [&](int j) { return j >= 0 && j < n && !(ranges[j] <= ranges[i] + kEdgeJump); };
      memory_edge_[k] = jump(i - 1) || jump(i + 1);
      nearest_squared = std::min(nearest_squared, distance_squared);
      ++stored;
    }
  }
  if (memory_slots_ > 0) {
    memory_count_[slot] = stored;
    memory_nearest_[slot] = std::sqrt(nearest_squared);
    if (moved) {
      memory_last_slot_ = slot;
      memory_pose_ = odometry;
    }
  }

  // The robot still moves along its measured arc while the plant lags the command: that arc
  // must be stoppable too, else brake now.
  const double measured = FastestCornerSpeed(u_measured, omega_measured);
  if (measured > 0.0) {
    const double free = Sweep(u_measured, omega_measured, StoppingDistance(measured));
    if (std::isfinite(free)) {  // blocked within the stopping distance: faster than safe
      result.free_distance = free;
      result.scale = 0.0;
      result.omega_scale = 0.0;
      result.limited = true;
      *u = 0.0;
      *omega = 0.0;
      return result;
    }
  }
  if (!(speed > 0.0)) return result;
  if (slow_zone_ && *u > params_.slowdown_speed &&
      std::isfinite(Sweep(*u, *omega, params_.slowdown_distance, /*slow_zone=*/true))) {
    const double slow = params_.slowdown_speed / *u;
    *u *= slow;
    *omega *= slow;
    result.scale *= slow;
    result.omega_scale *= slow;
    result.slowed = true;
  }
  double free = 0.0;
  const double scale = ArcScale(*u, *omega, measured, &free);
  result.free_distance = free;
  if (scale >= 1.0) return result;
  result.limited = true;
  if (scale > 0.0 || !(*u > 0.0) || *omega == 0.0) {
    *u *= scale;
    *omega *= scale;
    result.scale *= scale;
    result.omega_scale *= scale;
    return result;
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
      result.free_distance = candidate_free;
    }
  }
  *u *= best_forward;
  *omega *= best_turn;
  result.scale *= best_forward;
  result.omega_scale *= best_turn;
  return result;
}

double CollisionMonitor::ArcScale(double u, double omega, double measured_speed,
                                  double* free_distance) const noexcept {
  const double speed = FastestCornerSpeed(u, omega);
  if (!(speed > 0.0)) {
    *free_distance = kInf;
    return 1.0;
  }
  *free_distance = Sweep(u, omega, StoppingDistance(speed));
  if (std::isinf(*free_distance)) return 1.0;
  const double safe = MaxSafeSpeed(*free_distance);
  // Already faster than the safe speed: brake now rather than follow the lagging limit.
  return measured_speed > safe ? 0.0 : std::min(1.0, safe / speed);
}

}  // namespace phri
