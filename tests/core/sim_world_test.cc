// World geometry, footprint clearance/collision and the laser ray cast.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "phri/sim/random.h"
#include "phri/world/geometry.h"
#include "phri/world/laser_scanner.h"
#include "phri/world/world_map.h"

namespace phri {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(GeometryTest, RaySegmentAndCircle) {
  EXPECT_DOUBLE_EQ(RaySegment({0, 0}, {1, 0}, {2, -1}, {2, 1}), 2.0);
  EXPECT_EQ(RaySegment({0, 0}, {-1, 0}, {2, -1}, {2, 1}), kInf);  // behind
  EXPECT_EQ(RaySegment({0, 0}, {1, 0}, {2, 0.5}, {2, 1}), kInf);  // misses
  EXPECT_EQ(RaySegment({0, 0}, {1, 0}, {1, 0}, {3, 0}), kInf);    // parallel
  EXPECT_DOUBLE_EQ(RayCircle({0, 0}, {1, 0}, {3, 0}, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(RayCircle({3, 0}, {1, 0}, {3, 0}, 1.0), 1.0);  // from inside: exit
  EXPECT_EQ(RayCircle({0, 0}, {0, 1}, {3, 0}, 1.0), kInf);
}

TEST(GeometryTest, RectDistances) {
  const OrientedRect rect{{0, 0}, 0.0, 0.25, 0.25};
  EXPECT_DOUBLE_EQ(RectPointDistance(rect, {1.25, 0}), 1.0);
  EXPECT_DOUBLE_EQ(RectPointDistance(rect, {0.1, 0.1}), 0.0);
  EXPECT_NEAR(RectPointDistance(rect, {1.25, 1.25}), std::sqrt(2.0), 1e-15);
  // Segment beside, crossing, wholly inside.
  EXPECT_DOUBLE_EQ(RectSegmentDistance(rect, {-1, 0.75}, {1, 0.75}), 0.5);
  EXPECT_DOUBLE_EQ(RectSegmentDistance(rect, {-1, 0}, {1, 0}), 0.0);
  EXPECT_DOUBLE_EQ(RectSegmentDistance(rect, {-0.1, 0}, {0.1, 0}), 0.0);
  // Rotated by 45°: the corner reaches 0.25√2 along x.
  const OrientedRect diamond{{0, 0}, kPi / 4, 0.25, 0.25};
  EXPECT_NEAR(RectSegmentDistance(diamond, {0.5, -1}, {0.5, 1}), 0.5 - 0.25 * std::sqrt(2.0),
              1e-12);
}

TEST(GeometryTest, SegmentSegmentDistance) {
  EXPECT_DOUBLE_EQ(SegmentSegmentDistance({0, 0}, {1, 0}, {0, 1}, {1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(SegmentSegmentDistance({0, 0}, {1, 1}, {0, 1}, {1, 0}), 0.0);
  EXPECT_DOUBLE_EQ(SegmentSegmentDistance({0, 0}, {1, 0}, {2, 0}, {3, 0}), 1.0);  // collinear
}

TEST(WorldMapTest, ClearanceAndCollision) {
  WorldMap map;
  map.AddSegment({-5, 1}, {5, 1}, "wall");
  const int box = map.AddBox({3, 0}, 1.0, 1.0, 0.0, "box");
  const int disc = map.AddCircle({-3, 0}, 0.5, "disc");
  const Footprint footprint;  // 0.5 × 0.5 centred
  int nearest = -2;
  // At the origin: the wall is 1 − 0.25 away, the box 3 − 0.5 − 0.25, the disc 3 − 0.5 − 0.25.
  EXPECT_DOUBLE_EQ(map.Distance(footprint.At({0, 0, 0}), &nearest), 0.75);
  EXPECT_EQ(nearest, 0);
  EXPECT_DOUBLE_EQ(map.DistanceTo(box, footprint.At({0, 0, 0})), 2.25);
  EXPECT_DOUBLE_EQ(map.DistanceTo(disc, footprint.At({0, 0, 0})), 2.25);
  // Touching and overlapping count as distance 0 (a collision).
  EXPECT_DOUBLE_EQ(map.Distance(footprint.At({0, 0.75, 0})), 0.0);
  EXPECT_DOUBLE_EQ(map.DistanceTo(disc, footprint.At({-2.5, 0, 0.3})), 0.0);
  // Footprint wholly inside the solid box (no edge crossing) is a collision too.
  EXPECT_DOUBLE_EQ(map.DistanceTo(box, Footprint{0.2, 0.2, 0.0}.At({3, 0, 0})), 0.0);
  // Rotating the footprint by 45° brings its corner 0.25(√2 − 1) closer to the wall.
  EXPECT_NEAR(map.Distance(footprint.At({0, 0, kPi / 4})), 1.0 - 0.25 * std::sqrt(2.0), 1e-12);
  // The footprint offset moves the rectangle ahead of the reference point.
  EXPECT_DOUBLE_EQ(map.DistanceTo(box, Footprint{0.5, 0.5, 0.5}.At({0, 0, 0})), 1.75);
  EXPECT_EQ(map.FindPrimitive("disc"), disc);
  EXPECT_EQ(map.FindPrimitive("none"), -1);
}

TEST(WorldMapTest, EmptyMapAndDegeneratePrimitives) {
  WorldMap map;
  int nearest = 0;
  EXPECT_EQ(map.Distance(Footprint{}.At({0, 0, 0}), &nearest), kInf);
  EXPECT_EQ(nearest, -1);
  EXPECT_THROW(map.AddSegment({1, 1}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(map.AddCircle({0, 0}, 0.0), std::invalid_argument);
  const std::vector<Point> two = {{0, 0}, {1, 0}};
  EXPECT_THROW(map.AddPolygon(two), std::invalid_argument);
  EXPECT_THROW(map.AddSegment({0, 0}, {std::nan(""), 1}), std::invalid_argument);
}

TEST(LaserScannerTest, BeamConvention) {
  // Walls 1 m to the right, 2 m ahead, 3 m to the left of a laser mounted 0.25 m ahead.
  WorldMap map;
  map.AddSegment({-10, -1}, {10, -1});
  map.AddSegment({2.25, -10}, {2.25, 10});
  map.AddSegment({-10, 3}, {10, 3});
  LaserScanner scanner(LaserGeometry{181, 8.0, 0.25});
  std::vector<double> r(181);
  scanner.Scan(map, {0, 0, 0}, r);
  EXPECT_NEAR(r[0], 1.0, 1e-12);              // 0°: the robot's right
  EXPECT_NEAR(r[90], 2.0, 1e-12);             // 90°: straight ahead
  EXPECT_NEAR(r[180], 3.0, 1e-12);            // 180°: its left
  EXPECT_NEAR(r[45], std::sqrt(2.0), 1e-12);  // 45°: the right wall, obliquely
  // Turned to face +y, the left wall (y = 3) is ahead at 3 m and the front wall on the right.
  scanner.Scan(map, {0, 0, kPi / 2}, r);
  EXPECT_NEAR(r[90], 2.75, 1e-12);
  EXPECT_NEAR(r[0], 2.25, 1e-12);
}

TEST(LaserScannerTest, MaxRangeAndInside) {
  WorldMap map;
  map.AddCircle({5, 0}, 0.5);
  LaserScanner scanner(LaserGeometry{19, 4.0, 0.0});
  std::vector<double> r(19);
  scanner.Scan(map, {0, 0, 0}, r);
  for (double x : r) EXPECT_EQ(x, kInf);  // the disc is beyond max_range
  scanner.Scan(map, {4.8, 0, 0}, r);      // inside the disc: every beam hits its boundary
  for (double x : r) EXPECT_LE(x, 0.7 + 1e-12);
}

// Random maps: the culled cast must equal the brute-force cast beam for beam.
TEST(LaserScannerTest, MatchesBruteForceOnRandomMaps) {
  Random rng(12345);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * rng.Uniform(); };
  int hits = 0;
  for (int trial = 0; trial < 200; ++trial) {
    WorldMap map;
    const int n_segments = 1 + trial % 12;
    for (int i = 0; i < n_segments; ++i) {
      const Point a{uniform(-6, 6), uniform(-6, 6)};
      const double angle = uniform(-kPi, kPi), length = uniform(0.05, 8.0);
      map.AddSegment(a, {a.x + length * std::cos(angle), a.y + length * std::sin(angle)});
    }
    for (int i = 0; i < trial % 5; ++i) {
      map.AddCircle({uniform(-6, 6), uniform(-6, 6)}, uniform(0.05, 1.5));
    }
    for (int i = 0; i < trial % 4; ++i) {
      map.AddBox({uniform(-6, 6), uniform(-6, 6)}, uniform(0.1, 2), uniform(0.1, 2),
                 uniform(-kPi, kPi));
    }
    const int beams = trial % 3 == 0 ? 181 : 2 + trial % 400;
    LaserScanner scanner(LaserGeometry{beams, uniform(1.0, 10.0), uniform(-0.3, 0.5)});
    std::vector<double> fast(beams), slow(beams);
    for (int pose = 0; pose < 5; ++pose) {
      const Pose2 p{uniform(-4, 4), uniform(-4, 4), uniform(-10, 10)};
      scanner.Scan(map, p, fast);
      scanner.ScanBruteForce(map, p, slow);
      for (int i = 0; i < beams; ++i) {
        ASSERT_EQ(fast[i], slow[i]) << "trial " << trial << " pose " << pose << " beam " << i;
        hits += std::isfinite(fast[i]);
      }
    }
  }
  EXPECT_GT(hits, 10000);  // the maps are not trivially empty
}

// Segments through, beside or in line with the scanner: the culling decides which arc a segment
// subtends from an exact orientation test, so even these cases match the brute force.
TEST(LaserScannerTest, MatchesBruteForceNearDegenerateGeometry) {
  Random rng(777);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * rng.Uniform(); };
  const double offsets[] = {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-2};
  LaserScanner scanner(LaserGeometry{181, 8.0, 0.25});
  std::vector<double> fast(181), slow(181);
  for (int trial = 0; trial < 5000; ++trial) {
    const Pose2 pose{uniform(-3, 3), uniform(-3, 3), uniform(-20, 20)};
    const Point o = scanner.Origin(pose);
    const double angle = trial % 7 == 0 ? pose.psi + kPi / 2 * (trial % 3) : uniform(-kPi, kPi);
    const Point d{std::cos(angle), std::sin(angle)}, normal{-d.y, d.x};
    const double offset = offsets[trial % 6] * (trial % 2 ? 1.0 : -1.0);
    const Point through = o + offset * normal;
    // Mostly spanning the scanner; every fourth lies wholly on one side, in line with it.
    const double s0 = trial % 4 == 3 ? uniform(0.1, 2.0) : -uniform(0.01, 5.0);
    const double s1 = s0 + uniform(0.01, 6.0);
    WorldMap map;
    map.AddSegment(through + s0 * d, through + s1 * d);
    map.AddCircle(o + uniform(0.3, 3.0) * d, uniform(0.05, 0.3));
    scanner.Scan(map, pose, fast);
    scanner.ScanBruteForce(map, pose, slow);
    for (int i = 0; i < 181; ++i) {
      ASSERT_EQ(fast[i], slow[i]) << "trial " << trial << " beam " << i;
    }
  }
}

TEST(GeometryTest, ApproxAtan2IsWithinItsBound) {
  double worst = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const double a = -kPi + 2.0 * kPi * i / 100000.0;
    for (double r : {1e-300, 1e-3, 1.0, 1e6}) {
      worst = std::max(worst, std::abs(ApproxAtan2(r * std::sin(a), r * std::cos(a)) -
                                       std::atan2(r * std::sin(a), r * std::cos(a))));
    }
  }
  EXPECT_LT(worst, kApproxAtan2Error);
  EXPECT_LT(worst, 1.2e-5);
}

}  // namespace
}  // namespace phri
