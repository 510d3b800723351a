// The collision monitor (phri/control/collision_monitor.h) against brute force: the free distance
// along an arc agrees with a fine-stepped footprint (OrientedRect) test on the same scan
// points, never larger; the stopping distance and its inverse; the reverse limit.
#include "phri/control/collision_monitor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "core/test_scans.h"
#include "phri/world/geometry.h"

namespace phri {
namespace {

// The first corner path length at which a scan point comes within min(margin, d0) of the
// footprint, stepping by 1 mm: the reference the monitor's 1 cm sweep must not exceed.
double BruteForceFreeDistance(const ControllerConfig& c, const std::vector<double>& scan, double u,
                              double omega, double horizon, double corner_speed) {
  std::vector<Point> points;
  for (int i = 0; i < c.laser.num_beams; ++i) {
    if (!std::isfinite(scan[i])) continue;
    const double a = LaserBeamAngle(c.laser, i);
    points.push_back({c.laser.mount_offset + scan[i] * std::sin(a), -scan[i] * std::cos(a)});
  }
  auto rect_at = [&](double s) {
    const double t = s / corner_speed;
    Pose2 pose{0.0, 0.0, 0.0};
    const int sub = 200;  // integrate the unicycle independently of the monitor's closed form
    for (int k = 0; k < sub; ++k) {
      const double mid = pose.psi + 0.5 * omega * t / sub;
      pose.x += u * std::cos(mid) * t / sub;
      pose.y += u * std::sin(mid) * t / sub;
      pose.psi += omega * t / sub;
    }
    OrientedRect r;
    r.centre = {pose.x + c.monitor.footprint_offset * std::cos(pose.psi),
                pose.y + c.monitor.footprint_offset * std::sin(pose.psi)};
    r.heading = pose.psi;
    r.half_length = 0.5 * c.monitor.footprint_length;
    r.half_width = 0.5 * c.monitor.footprint_width;
    return r;
  };
  const OrientedRect start = rect_at(0.0);
  for (double s = 0.001; s <= horizon; s += 0.001) {
    const OrientedRect r = rect_at(s);
    for (const Point& p : points) {
      const double d0 = RectPointDistance(start, p);
      if (d0 <= 0.0) continue;
      if (RectPointDistance(r, p) < std::min(c.monitor.margin, d0) - 1e-9) return s;
    }
  }
  return std::numeric_limits<double>::infinity();
}

TEST(CollisionMonitor, FreeDistanceMatchesBruteForceOnRandomScenes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  ControllerConfig config;
  CollisionMonitor monitor(config);
  int blocked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<double> scan = test::EmptyScan(config.laser.num_beams);
    test::AddDisc(scan, 0.6 + 1.2 * uni(rng), -0.8 + 1.6 * uni(rng), 0.05 + 0.2 * uni(rng));
    if (trial % 3 == 0) test::AddWallAhead(scan, 0.4 + 1.5 * uni(rng));
    const double u = trial % 5 == 0 ? 0.0 : 0.7 * uni(rng);
    const double omega = -2.0 + 4.0 * uni(rng);
    const double speed = monitor.FastestCornerSpeed(u, omega);
    const double horizon = 1.5;
    const double fast = monitor.FreeDistance(scan, u, omega, horizon);
    const double brute = BruteForceFreeDistance(config, scan, u, omega, horizon, speed);
    SCOPED_TRACE("trial " + std::to_string(trial) + " u " + std::to_string(u) + " omega " +
                 std::to_string(omega));
    if (std::isinf(brute)) {
      EXPECT_TRUE(std::isinf(fast) || fast >= horizon - CollisionMonitor::kStep) << fast;
      continue;
    }
    ++blocked;
    EXPECT_LE(fast, brute + 1e-3);  // never optimistic (1 mm: the reference's own step)
    EXPECT_GE(fast, brute - CollisionMonitor::kStep - 2e-3);  // at most one sweep step short
  }
  EXPECT_GE(blocked, 8);  // enough scenes do block (10 of 60 with this seed)
}

// The sweep tests only the scan points that the inflated footprint can reach along the arc
// (those in the ring its rectangle sweeps about the turning centre, or the band it sweeps going
// straight). That is a saving, never a change: the free distance equals, to the last bit, the
// one of the exhaustive 1 cm sweep over every point, here written out independently, over
// random scenes, footprints and their offsets, and arcs (straight, a micro-radian turn, turning
// in place, tight and wide arcs, both directions); side walls reach to within a few
// centimetres of the inflated footprint, where the ring's edges are.
double ExhaustiveSweep(const ControllerConfig& c, const std::vector<double>& scan, double u,
                       double omega, double horizon, double corner_speed) {
  const double hl = 0.5 * c.monitor.footprint_length, hw = 0.5 * c.monitor.footprint_width;
  const double offset = c.monitor.footprint_offset, margin = c.monitor.margin;
  const double reach = horizon + std::abs(offset) + std::hypot(hl + margin, hw + margin);
  std::vector<double> px, py, threshold;
  for (int i = 0; i < c.laser.num_beams; ++i) {
    if (!(scan[i] <= c.laser.max_range)) continue;
    const double a = LaserBeamAngle(c.laser, i);
    const double x = c.laser.mount_offset + scan[i] * std::sin(a), y = -scan[i] * std::cos(a);
    if (std::hypot(x, y) > reach) continue;
    const double d0 =
        std::hypot(std::max(std::abs(x - offset) - hl, 0.0), std::max(std::abs(y) - hw, 0.0));
    if (d0 <= 0.0) continue;
    px.push_back(x);
    py.push_back(y);
    const double limit = std::min(margin, d0) - 1e-9;
    threshold.push_back(limit > 0.0 ? limit * limit : -1.0);
  }
  if (!(corner_speed > 0.0) || px.empty()) return std::numeric_limits<double>::infinity();
  const double unit_u = u / corner_speed, unit_omega = omega / corner_speed;
  const int steps = static_cast<int>(std::ceil(horizon / CollisionMonitor::kStep));
  double last_free = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const double s = std::min(k * CollisionMonitor::kStep, horizon);
    const double theta = unit_omega * s;
    double x, y;
    if (std::abs(theta) < 1e-9) {
      x = unit_u * s;
      y = 0.5 * unit_u * s * theta;
    } else {
      x = unit_u / unit_omega * std::sin(theta);
      y = unit_u / unit_omega * (1.0 - std::cos(theta));
    }
    const double cs = std::cos(theta), sn = std::sin(theta);
    for (size_t j = 0; j < px.size(); ++j) {
      const double wx = px[j] - x, wy = py[j] - y;
      const double lx = cs * wx + sn * wy - offset, ly = -sn * wx + cs * wy;
      const double dx = std::max(std::abs(lx) - hl, 0.0), dy = std::max(std::abs(ly) - hw, 0.0);
      if (dx * dx + dy * dy < threshold[j] || (threshold[j] < 0.0 && dx == 0.0 && dy == 0.0)) {
        return last_free;
      }
    }
    last_free = s;
  }
  return std::numeric_limits<double>::infinity();
}

TEST(CollisionMonitor, SweepOverNearbyPointsEqualsTheExhaustiveSweepExactly) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int blocked = 0, trials = 0;
  struct Footprint {
    double length, width, offset;
  };
  for (const Footprint& footprint : {Footprint{0.5, 0.5, 0.0}, Footprint{0.5, 0.5, 0.12},
                                     Footprint{0.5, 0.5, -0.1}, Footprint{0.7, 0.44, 0.08}}) {
    ControllerConfig config;
    config.monitor.footprint_length = footprint.length;
    config.monitor.footprint_width = footprint.width;
    config.monitor.footprint_offset = footprint.offset;
    const double offset = footprint.offset;
    CollisionMonitor monitor(config);
    for (int trial = 0; trial < 120; ++trial) {
      std::vector<double> scan = test::EmptyScan(config.laser.num_beams);
      for (int d = 0; d < 1 + trial % 3; ++d) {
        test::AddDisc(scan, 0.5 + 2.0 * uni(rng), -1.5 + 3.0 * uni(rng), 0.03 + 0.3 * uni(rng));
      }
      if (trial % 4 == 0) test::AddSideWalls(scan, 0.35 + uni(rng), 0.35 + uni(rng));
      if (trial % 4 == 1) {  // within 0–6 cm of the footprint inflated by the margin
        const double side = 0.5 * footprint.width + config.monitor.margin;
        test::AddSideWalls(scan, side + 0.06 * uni(rng), side + 0.06 * uni(rng));
      }
      if (trial % 5 == 0) test::AddWallAhead(scan, 0.4 + 2.0 * uni(rng));
      double u = 1.0 * uni(rng), omega = -2.5 + 5.0 * uni(rng);
      switch (trial % 6) {
        case 0:
          omega = 0.0;
          break;  // straight
        case 1:
          omega = (uni(rng) < 0.5 ? -1 : 1) * 1e-8;
          break;  // a micro-radian turn
        case 2:
          u = 0.0;
          break;  // turning in place
        case 3:
          omega *= 0.05;
          break;  // a wide arc
        default:
          break;
      }
      const double speed = monitor.FastestCornerSpeed(u, omega);
      const double horizon = 0.05 + 2.5 * uni(rng);
      const double fast = monitor.FreeDistance(scan, u, omega, horizon);
      const double exhaustive = ExhaustiveSweep(config, scan, u, omega, horizon, speed);
      ++trials;
      if (std::isfinite(exhaustive)) ++blocked;
      // Bit-identical (inf == inf included).
      EXPECT_EQ(fast, exhaustive) << "footprint " << footprint.length << " x " << footprint.width
                                  << " offset " << offset << " trial " << trial << " u " << u
                                  << " omega " << omega << " horizon " << horizon;
    }
  }
  EXPECT_EQ(trials, 480);
  EXPECT_GE(blocked, 80);  // enough arcs are blocked for the comparison to mean something
}

// The in-view test that spares the memory's smooth-surface points an atan2 agrees with
// NearestBeam wherever it decides, for the paper's 180° scanner, a 270° one (wider than atan2's
// range) and a narrow one, on random points and on points a hair inside and outside each edge.
TEST(CollisionMonitor, ViewTestAgreesWithTheNearestBeam) {
  struct Scanner {
    double min_deg, max_deg;
    int beams;
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const Scanner& scanner :
       {Scanner{0.0, 180.0, 181}, Scanner{-45.0, 225.0, 541}, Scanner{60.0, 120.0, 61}}) {
    ControllerConfig config;
    config.laser.angle_min_deg = scanner.min_deg;
    config.laser.angle_max_deg = scanner.max_deg;
    config.laser.num_beams = scanner.beams;
    CollisionMonitor monitor(config);
    int decided = 0, unsure = 0;
    auto check = [&](double x, double y) {
      double along = 0.0, across = 0.0;
      const int beam = monitor.NearestBeam(x, y, &along, &across);
      const int side = monitor.ViewSide(x, y);
      if (side == 0) {
        ++unsure;
        return;
      }
      ++decided;
      EXPECT_EQ(side > 0, beam >= 0) << scanner.min_deg << ".." << scanner.max_deg << " at (" << x
                                     << ", " << y << ") beam " << beam;
    };
    for (int i = 0; i < 20000; ++i) check(3.0 * uni(rng), 3.0 * uni(rng));
    const double increment = (scanner.max_deg - scanner.min_deg) / (scanner.beams - 1);
    for (double edge : {scanner.min_deg - 0.5 * increment, scanner.max_deg + 0.5 * increment}) {
      for (double nudge : {-1e-6, -1e-8, 1e-8, 1e-6}) {
        const double a = (edge + nudge) * std::acos(-1.0) / 180.0;
        for (double r : {0.3, 1.0, 4.0}) {
          check(config.laser.mount_offset + r * std::sin(a), -r * std::cos(a));
        }
      }
    }
    EXPECT_GT(decided, 19000);
    EXPECT_LT(unsure, 100);
  }
}

TEST(CollisionMonitor, StoppingDistanceAndSafeSpeedAreInverse) {
  ControllerConfig config;
  CollisionMonitor monitor(config);
  const double t =
      config.sample_time + config.monitor.latency + config.robot.phi[0] / config.robot.phi[3];
  for (double v : {0.05, 0.2, 0.5, 0.7, 1.3}) {
    const double d = monitor.StoppingDistance(v);
    EXPECT_NEAR(d, v * t + v * v / (2.0 * config.monitor.deceleration), 1e-12);
    EXPECT_NEAR(monitor.MaxSafeSpeed(d), v, 1e-12);
  }
  EXPECT_EQ(monitor.MaxSafeSpeed(0.0), 0.0);
}

// The slow zone caps the forward speed on the same arc when the footprint, inflated by margin +
// slowdown_clearance, meets a point within slowdown_distance: a wall 0.8 m ahead slows a 0.6 m/s
// command to slowdown_speed without the stop test limiting it; the same wall 3 m ahead, the open
// floor, a command already slower than the cap and a zone switched off leave it alone.
TEST(CollisionMonitor, SlowZoneCapsTheSpeedNearObstaclesOnTheSameArc) {
  ControllerConfig config;
  config.monitor.slowdown_clearance = 0.05;
  config.monitor.slowdown_distance = 1.0;
  config.monitor.slowdown_speed = 0.3;
  auto run = [&](const ControllerConfig& c, double wall, double u_in, double* u, double* omega) {
    CollisionMonitor monitor(c);
    std::vector<double> scan = test::EmptyScan(c.laser.num_beams);
    if (wall > 0.0) test::AddWallAhead(scan, wall);
    *u = u_in;
    *omega = 0.1 * u_in;
    return monitor.Limit(scan, Pose2{}, 0.0, 0.0, u, omega);
  };
  double u = 0.0, omega = 0.0;
  MonitorResult r = run(config, 0.8, 0.6, &u, &omega);
  EXPECT_TRUE(r.slowed);
  EXPECT_FALSE(r.limited);
  EXPECT_NEAR(u, config.monitor.slowdown_speed, 1e-12);
  EXPECT_NEAR(omega / u, 0.1, 1e-12);
  EXPECT_NEAR(r.scale, config.monitor.slowdown_speed / 0.6, 1e-12);
  for (double wall : {3.0, 0.0}) {
    r = run(config, wall, 0.6, &u, &omega);
    EXPECT_FALSE(r.slowed) << "wall " << wall;
    EXPECT_EQ(u, 0.6);
  }
  r = run(config, 0.8, 0.25, &u, &omega);
  EXPECT_FALSE(r.slowed);
  EXPECT_EQ(u, 0.25);
  ControllerConfig off = config;
  off.monitor.slowdown_clearance = 0.0;
  r = run(off, 0.8, 0.6, &u, &omega);
  EXPECT_FALSE(r.slowed);
}

TEST(CollisionMonitor, LimitsTowardsAWallAndNotInTheOpen) {
  ControllerConfig config;
  config.monitor.slowdown_clearance = 0.0;  // the stop test alone (the slow zone: below)
  CollisionMonitor monitor(config);
  std::vector<double> open = test::EmptyScan(config.laser.num_beams);
  double u = 0.7, omega = 0.3;
  MonitorResult r = monitor.Limit(open, Pose2{}, 0.7, 0.3, &u, &omega);
  EXPECT_FALSE(r.limited);
  EXPECT_EQ(u, 0.7);
  EXPECT_EQ(omega, 0.3);
  // A wall 0.3 m ahead of the laser: at 0.2 m/s the robot needs more than is free; the arc is
  // kept (u and ω scaled together) and the allowed speed can stop in the free distance.
  CollisionMonitor fresh(config);
  std::vector<double> wall = test::EmptyScan(config.laser.num_beams);
  test::AddWallAhead(wall, 0.3);
  u = 0.5;
  omega = 0.1;
  r = fresh.Limit(wall, Pose2{}, 0.1, 0.02, &u, &omega);
  EXPECT_TRUE(r.limited);
  EXPECT_LT(u, 0.5);
  EXPECT_NEAR(omega / u, 0.1 / 0.5, 1e-12);
  EXPECT_LE(fresh.StoppingDistance(fresh.FastestCornerSpeed(u, omega)), r.free_distance + 1e-12);
  // Backward: limited to the reverse speed whatever the scan.
  u = -0.5;
  omega = 0.5;
  r = fresh.Limit(open, Pose2{}, 0.0, 0.0, &u, &omega);
  EXPECT_TRUE(r.reverse_limited);
  EXPECT_NEAR(u, -config.monitor.reverse_speed, 1e-12);
  EXPECT_NEAR(omega, 0.5 * config.monitor.reverse_speed / 0.5, 1e-12);
}

// An obstacle at the margin in front of the front-left corner, the person steering right: the
// commanded arc is blocked where the robot stands, and keeping it would hold the robot; the
// monitor turns right on a tighter arc instead (never faster, never the other way).
TEST(CollisionMonitor, TurnsAwayWhenTheArcIsBlockedAtTheMargin) {
  ControllerConfig config;
  CollisionMonitor monitor(config);
  std::vector<double> scan = test::EmptyScan(config.laser.num_beams);
  // A bin 0.5 m across ahead and left, its surface 2.7 cm from the front-left corner (inside the
  // 3 cm margin: those points may not come closer), which is at (0, 0.25) in the laser frame.
  test::AddDisc(scan, 0.12, 0.50, 0.25);
  const double u_in = 0.3, omega_in = -0.15;  // a gentle right turn (radius 2 m)
  double u = u_in, omega = omega_in;
  const MonitorResult r = monitor.Limit(scan, Pose2{}, 0.0, 0.0, &u, &omega);
  EXPECT_TRUE(r.limited);
  EXPECT_LT(u, 0.5 * u_in);  // the arc is blocked: less forward motion...
  EXPECT_LT(omega, -0.1);    // ...but it turns right, as the person steers
  EXPECT_GE(omega, omega_in);
  EXPECT_LE(r.scale, r.omega_scale);
  EXPECT_NEAR(u, r.scale * u_in, 1e-12);
  EXPECT_NEAR(omega, r.omega_scale * omega_in, 1e-12);
}

// A pole passed on the left, now beside the body (out of the laser's view, 7 cm from the side),
// then a person wiggling the bar for many samples, each turning the robot by a few degrees: every
// wiggle is a new remembered scan. The pole must still count when the robot is then told to turn
// on the spot, which swings a corner through it (the corners' circle, 0.354 m, reaches past the
// pole's surface, 0.32 m from the centre). A memory that drops the oldest scan first forgets it.
TEST(CollisionMonitor, TurningOnTheSpotForgetsNoObstacleCloseBy) {
  ControllerConfig config;
  const double pole_x = 0.0, pole_y = 0.42, pole_r = 0.1;  // world frame, robot ends at origin
  auto scan_at = [&](const Pose2& pose) {
    std::vector<double> scan = test::EmptyScan(config.laser.num_beams);
    // The pole in the laser frame of this pose.
    const double c = std::cos(pose.psi), s = std::sin(pose.psi);
    const double wx = pole_x - pose.x, wy = pole_y - pose.y;
    const double rx = c * wx + s * wy, ry = -s * wx + c * wy;
    test::AddDisc(scan, rx - config.laser.mount_offset, ry, pole_r);
    return scan;
  };
  for (const bool seen : {true, false}) {
    CollisionMonitor monitor(config);
    double u = 0.0, omega = 0.0;
    if (seen) {  // approach: the pole in view ahead-left, then beside the body
      for (double x = -0.6; x < 0.0 + 1e-9; x += 0.05) {
        u = 0.0, omega = 0.0;
        monitor.Limit(scan_at({x, 0.0, 0.0}), {x, 0.0, 0.0}, 0.0, 0.0, &u, &omega);
      }
    }
    for (int k = 0; k < 3 * config.monitor.memory_scans; ++k) {
      const Pose2 pose{0.0, 0.0, (k % 2 == 0 ? 3.0 : -3.0) * test::kPi / 180.0};
      const std::vector<double> scan = scan_at(pose);
      EXPECT_TRUE(std::all_of(scan.begin(), scan.end(), [](double r) { return std::isinf(r); }));
      u = 0.0, omega = 0.0;
      monitor.Limit(scan, pose, 0.0, 0.0, &u, &omega);
    }
    u = 0.0;
    omega = -2.0;  // turn right on the spot, fast: the rear-left corner swings into the pole
    const Pose2 pose{0.0, 0.0, 0.0};
    const MonitorResult r = monitor.Limit(scan_at(pose), pose, 0.0, 0.0, &u, &omega);
    if (seen) {
      EXPECT_TRUE(r.limited);
      EXPECT_TRUE(std::isfinite(r.free_distance));
      EXPECT_LE(monitor.StoppingDistance(monitor.FastestCornerSpeed(u, omega)),
                r.free_distance + 1e-12);
    } else {
      EXPECT_FALSE(r.limited);  // never seen: nothing to remember
      EXPECT_EQ(omega, -2.0);
    }
  }
}

// Limit() culls remembered scans chunk by chunk (bounding circles out of reach, off the swept
// arcs, in view without an edge point) and searches the nearest point of a slot only where its
// bin can change. That must be a saving, never a change: over random scenes, walks (driving,
// turning on the spot, wiggling, standing still), commands, measured velocities, scanners,
// footprints and memory sizes, every MonitorResult and every limited command is bit-identical
// to the exhaustive search's, which moves every remembered point at every sample.
struct Disc {
  double x, y, r;
};
struct Segment {
  double x0, y0, x1, y1;
};

// The scan of discs and segments [world frame] from `pose`, with Gaussian range noise σ.
std::vector<double> SceneScan(const ControllerConfig& c, const Pose2& pose,
                              const std::vector<Disc>& discs, const std::vector<Segment>& walls,
                              double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> scan(c.laser.num_beams, std::numeric_limits<double>::infinity());
  const double cs = std::cos(pose.psi), sn = std::sin(pose.psi);
  const double ox = pose.x + cs * c.laser.mount_offset, oy = pose.y + sn * c.laser.mount_offset;
  for (int i = 0; i < c.laser.num_beams; ++i) {
    const double a = LaserBeamAngle(c.laser, i);
    const double lx = std::sin(a), ly = -std::cos(a);  // laser frame
    const double dx = cs * lx - sn * ly, dy = sn * lx + cs * ly;
    double best = std::numeric_limits<double>::infinity();
    for (const Disc& d : discs) {
      const double b = dx * (d.x - ox) + dy * (d.y - oy);
      const double q = (d.x - ox) * (d.x - ox) + (d.y - oy) * (d.y - oy) - d.r * d.r;
      const double disc = b * b - q;
      if (disc < 0.0) continue;
      const double t = b - std::sqrt(disc);
      if (t > 0.0) best = std::min(best, t);
    }
    for (const Segment& w : walls) {
      const double ex = w.x1 - w.x0, ey = w.y1 - w.y0;
      const double denom = dx * ey - dy * ex;
      if (std::abs(denom) < 1e-12) continue;
      const double t = ((w.x0 - ox) * ey - (w.y0 - oy) * ex) / denom;
      const double s = ((w.x0 - ox) * dy - (w.y0 - oy) * dx) / denom;
      if (t > 0.0 && s >= 0.0 && s <= 1.0) best = std::min(best, t);
    }
    if (std::isfinite(best)) {
      best += sigma * noise(rng);
      if (best >= c.laser.min_range && best <= c.laser.max_range) scan[i] = best;
    }
  }
  return scan;
}

::testing::AssertionResult SameBits(double a, double b) {
  if (std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << a << " != " << b;
}

TEST(CollisionMonitor, CulledSearchEqualsTheExhaustiveOneBitForBit) {
  struct Variant {
    double footprint_offset, min_deg, max_deg, slowdown_clearance, world_offset;
    int beams, memory_scans;
  };
  const Variant variants[] = {
      {0.0, 0.0, 180.0, 0.05, 0.0, 181, 20},     // the defaults
      {0.12, 0.0, 180.0, 0.0, 0.0, 181, 20},     // offset footprint, no slow zone
      {-0.1, -45.0, 225.0, 0.05, 0.0, 541, 6},   // a 270° scanner, a small memory
      {0.0, 60.0, 120.0, 0.05, 0.0, 61, 3},      // a narrow scanner, 3 scans
      {0.0, 0.0, 180.0, 0.05, 1500.0, 361, 20},  // far from the odometry origin
      {0.05, 0.0, 180.0, 0.05, 0.0, 181, 40},    // a long memory
  };
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int calls = 0, limited = 0, slowed = 0, blocked = 0, turned_away = 0;
  for (const Variant& v : variants) {
    ControllerConfig config;
    config.monitor.footprint_offset = v.footprint_offset;
    config.monitor.slowdown_clearance = v.slowdown_clearance;
    config.monitor.memory_scans = v.memory_scans;
    config.laser.angle_min_deg = v.min_deg;
    config.laser.angle_max_deg = v.max_deg;
    config.laser.num_beams = v.beams;
    for (int scene = 0; scene < 6; ++scene) {
      CollisionMonitor culled(config);
      CollisionMonitor exhaustive(config, CollisionMonitor::Search::kExhaustive);
      // A corridor with poles and bins along it, sometimes a door frame across.
      std::vector<Disc> discs;
      std::vector<Segment> walls;
      const double o = v.world_offset;
      const double half = 0.5 + 0.6 * uni(rng);
      walls.push_back({o - 2.0, o - half, o + 8.0, o - half});
      walls.push_back({o - 2.0, o + half, o + 8.0, o + half});
      for (int d = 0; d < 2 + scene % 4; ++d) {
        discs.push_back(
            {o + 0.5 + 6.0 * uni(rng), o - half + 2.0 * half * uni(rng), 0.03 + 0.25 * uni(rng)});
      }
      if (scene % 2 == 1) {
        const double x = o + 2.0 + 3.0 * uni(rng), gap = 0.3 + 0.4 * uni(rng);
        walls.push_back({x, o - half, x, o - gap});
        walls.push_back({x, o + gap, x, o + half});
      }
      const double sigma = scene % 3 == 0 ? 0.0 : 0.01;
      Pose2 pose{o, o + (-0.3 + 0.6 * uni(rng)) * half, -0.3 + 0.6 * uni(rng)};
      double u_measured = 0.0, omega_measured = 0.0;
      for (int k = 0; k < 160; ++k) {
        // A walk in phases: driving, turning on the spot, wiggling, standing still, backing.
        const int phase = (k / 20 + scene) % 5;
        double u_cmd = 0.0, omega_cmd = 0.0;
        switch (phase) {
          case 0:
            u_cmd = 0.7 * uni(rng);
            omega_cmd = -0.6 + 1.2 * uni(rng);
            break;
          case 1:
            omega_cmd = (uni(rng) < 0.5 ? -1.0 : 1.0) * 2.0 * uni(rng);
            break;
          case 2:
            u_cmd = 0.2 * uni(rng);
            omega_cmd = k % 2 == 0 ? 1.2 : -1.2;
            break;
          case 3:
            u_cmd = uni(rng) < 0.5 ? 0.0 : 1e-9;
            omega_cmd = uni(rng) < 0.5 ? 0.0 : 1e-8;
            break;
          default:
            u_cmd = -0.4 * uni(rng);
            omega_cmd = -0.5 + uni(rng);
            break;
        }
        const std::vector<double> scan = SceneScan(config, pose, discs, walls, sigma, rng);
        double u_a = u_cmd, omega_a = omega_cmd, u_b = u_cmd, omega_b = omega_cmd;
        const MonitorResult a =
            culled.Limit(scan, pose, u_measured, omega_measured, &u_a, &omega_a);
        const MonitorResult b =
            exhaustive.Limit(scan, pose, u_measured, omega_measured, &u_b, &omega_b);
        SCOPED_TRACE(::testing::Message()
                     << "variant beams " << v.beams << " offset " << v.footprint_offset << " scene "
                     << scene << " k " << k);
        EXPECT_EQ(a.limited, b.limited);
        EXPECT_EQ(a.reverse_limited, b.reverse_limited);
        EXPECT_EQ(a.slowed, b.slowed);
        EXPECT_TRUE(SameBits(a.scale, b.scale));
        EXPECT_TRUE(SameBits(a.omega_scale, b.omega_scale));
        EXPECT_TRUE(SameBits(a.u_in, b.u_in));
        EXPECT_TRUE(SameBits(a.omega_in, b.omega_in));
        EXPECT_TRUE(SameBits(a.free_distance, b.free_distance));
        EXPECT_TRUE(SameBits(u_a, u_b));
        EXPECT_TRUE(SameBits(omega_a, omega_b));
        ++calls;
        limited += a.limited;
        slowed += a.slowed;
        blocked += std::isfinite(a.free_distance);
        turned_away += a.limited && a.scale < a.omega_scale;
        // The robot follows the limited command, with a lag (the measured velocity), and
        // sometimes a measured velocity that the command does not explain (a push, a slip).
        u_measured = 0.5 * (u_measured + u_a);
        omega_measured = 0.5 * (omega_measured + omega_a);
        if (k % 17 == 0) {
          u_measured = 0.6 * uni(rng);
          omega_measured = -1.0 + 2.0 * uni(rng);
        }
        const double dt = 0.1;
        pose.x += dt * u_measured * std::cos(pose.psi);
        pose.y += dt * u_measured * std::sin(pose.psi);
        pose.psi = WrapAngle(pose.psi + dt * omega_measured);
      }
    }
  }
  EXPECT_EQ(calls, 6 * 6 * 160);
  // Enough of each decision for the comparison to mean something.
  EXPECT_GE(limited, 300);
  EXPECT_GE(slowed, 150);
  EXPECT_GE(blocked, 300);
  EXPECT_GE(turned_away, 10);
  std::printf("calls %d limited %d slowed %d blocked %d turned away %d\n", calls, limited, slowed,
              blocked, turned_away);
}

}  // namespace
}  // namespace phri
