// Runtime safety properties of phri::Controller, over many seeded random and
// adversarial frame sequences and several configurations:
//   P1  the command is always finite and within limits.max_linear_speed / max_angular_speed;
//   P2  whenever the frame breaks a documented validity rule (controller.h), the status is not
//       kOk and the command is exactly (0, 0) — a stop, with the status of the broken rule;
//   P3  whenever the status is not kOk, the command is exactly (0, 0);
//   P4  a valid frame is not refused (no spurious stops);
// and: a configuration that fails validation cannot build a controller, checked for every
// bounded field of VisitConfigFields set just outside its bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "phri/config/controller_config.h"
#include "phri/control/controller.h"

namespace phri {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHuge = 1e300;

// The configurations the properties are checked under.
struct NamedConfig {
  const char* name;
  ControllerConfig config;
};

std::vector<NamedConfig> Configs() {
  std::vector<NamedConfig> configs = {{"default", ControllerConfig{}}, {"paper", PaperPreset()}};
  ControllerConfig c = PaperPreset();
  c.dynamic.enabled = false;
  configs.push_back({"no_dynamic_compensation", c});
  c = PaperPreset();
  c.obstacle.enabled = false;
  configs.push_back({"no_obstacles", c});
  c = PaperPreset();
  c.limits.max_linear_speed = 0.05;  // tight limits: saturation almost always active
  c.limits.max_angular_speed = 0.1;
  configs.push_back({"tight_limits", c});
  c = PaperPreset();
  c.laser.min_range = 0.0;  // a zero range is then a valid reading (an object touching the laser)
  c.laser.num_beams = 31;
  c.obstacle.brake_only = false;
  configs.push_back({"zero_min_range_31_beams", c});
  c = PaperPreset();
  c.human.mass = 1e-3;  // the fastest admittance and stiffest gains the bounds allow
  c.human.damping = 1e-2;
  c.kinematic.k_rho = 20.0;
  c.kinematic.k_omega = 20.0;
  c.dynamic.k_d = {50.0, 50.0};
  c.dynamic.q_d = {20.0, 20.0};
  configs.push_back({"extreme_gains", c});
  return configs;
}

// Which rule a fault breaks, and so the status it must produce (Validate checks in this order).
enum class Fault {
  kNone,
  kStampNaN,
  kStampStale,      // older than stale_timeout
  kStampFuture,     // later than now + stale_timeout
  kStampBackwards,  // before the previous accepted stamp
  kForceNaN,
  kForceInf,
  kForceNegative,
  kForceAboveRange,
  kBarNaN,
  kBarBeyondRange,
  kOdometryNaN,
  kOdometryInf,
  kSpeedHuge,
  kRateHuge,
  kHeadingNaN,
  kScanTooShort,
  kScanTooLong,
  kScanEmpty,
  kBeamNaN,
  kBeamNegative,
  kBeamBelowMin,
  kBeamAboveMax,
  kBeamMinusInf,
  kAllBeamsZero,  // invalid unless laser.min_range == 0
  kCount
};

ControllerStatus ExpectedStatus(Fault f, const ControllerConfig& c) {
  switch (f) {
    case Fault::kStampNaN:
    case Fault::kStampStale:
    case Fault::kStampFuture:
    case Fault::kStampBackwards:
      return ControllerStatus::kStaleFrame;
    case Fault::kForceNaN:
    case Fault::kForceInf:
    case Fault::kForceNegative:
    case Fault::kForceAboveRange:
      return ControllerStatus::kInvalidForce;
    case Fault::kBarNaN:
    case Fault::kBarBeyondRange:
      return ControllerStatus::kInvalidBarAngle;
    case Fault::kOdometryNaN:
    case Fault::kOdometryInf:
    case Fault::kSpeedHuge:
    case Fault::kRateHuge:
    case Fault::kHeadingNaN:
      return ControllerStatus::kInvalidOdometry;
    case Fault::kScanTooShort:
    case Fault::kScanTooLong:
    case Fault::kScanEmpty:
      return ControllerStatus::kScanSizeMismatch;
    case Fault::kBeamNaN:
    case Fault::kBeamNegative:
    case Fault::kBeamAboveMax:
    case Fault::kBeamMinusInf:
      return ControllerStatus::kInvalidScan;
    case Fault::kBeamBelowMin:
    case Fault::kAllBeamsZero:
      return c.laser.min_range > 0.0 ? ControllerStatus::kInvalidScan : ControllerStatus::kOk;
    case Fault::kNone:
    case Fault::kCount:
      break;
  }
  return ControllerStatus::kOk;
}

// A random frame sequence generator: mostly plausible frames (including spikes, saturated force
// sensors, odd scans and large headings, all valid), and with probability `fault_rate` exactly
// one fault of a random kind.
class FrameSource {
 public:
  FrameSource(const ControllerConfig& config, std::uint32_t seed, double fault_rate)
      : c_(config), rng_(seed), fault_rate_(fault_rate), scan_(2 * config.laser.num_beams + 2) {}

  SensorFrame Next(double now, double previous_stamp, bool has_previous, Fault* fault) {
    const auto& s = c_.sensors;
    const int n = c_.laser.num_beams;
    SensorFrame f;
    // Jittered but valid stamp: never older than stale_timeout, never before the previous one.
    const double oldest =
        has_previous ? std::max(previous_stamp, now - s.stale_timeout) : now - s.stale_timeout;
    f.stamp = std::min(now, oldest + Uniform(0.0, 1.0) * (now - oldest));
    f.f_push = Pick({0.0, s.force_range, Uniform(0.0, s.force_range)});  // incl. saturated
    f.f_pull = Pick({0.0, s.force_range, Uniform(0.0, 0.3 * s.force_range)});
    f.bar_angle = Pick({-s.bar_angle_range, s.bar_angle_range,
                        Uniform(-s.bar_angle_range, s.bar_angle_range), 0.0});
    f.u = Pick({Uniform(-s.max_speed_reading, s.max_speed_reading), s.max_speed_reading,
                -s.max_speed_reading, 0.0});
    f.omega = Pick({Uniform(-s.max_rate_reading, s.max_rate_reading), s.max_rate_reading, 0.0});
    f.heading = Pick({Uniform(-4.0, 4.0), Uniform(-1e6, 1e6), 3.14159, -3.14159});
    int length = n;
    const int scan_kind = static_cast<int>(Uniform(0.0, 5.0));
    for (int i = 0; i < n; ++i) {
      switch (scan_kind) {
        case 0:
          scan_[i] = kInf;
          break;  // free space
        case 1:
          scan_[i] = c_.laser.min_range;
          break;  // touching everywhere (valid)
        case 2:
          scan_[i] = c_.laser.max_range;
          break;
        default:
          scan_[i] = Bernoulli(0.1) ? kInf : Uniform(c_.laser.min_range, c_.laser.max_range);
      }
    }

    *fault = Bernoulli(fault_rate_) ? static_cast<Fault>(1 + rng_() % (int(Fault::kCount) - 1))
                                    : Fault::kNone;
    const int beam = static_cast<int>(rng_() % n);
    switch (*fault) {
      case Fault::kStampNaN:
        f.stamp = kNaN;
        break;
      case Fault::kStampStale:
        f.stamp = now - s.stale_timeout * Uniform(1.01, 100.0);
        break;
      case Fault::kStampFuture:
        f.stamp = now + s.stale_timeout * Uniform(1.01, 100.0);
        break;
      case Fault::kStampBackwards:
        if (!has_previous) {
          *fault = Fault::kNone;  // nothing to go back from (the controller reset)
          break;
        }
        f.stamp = std::nextafter(previous_stamp, -kInf);
        if (now - f.stamp > s.stale_timeout) *fault = Fault::kStampStale;  // both rules apply
        break;
      case Fault::kForceNaN:
        (Bernoulli(0.5) ? f.f_push : f.f_pull) = kNaN;
        break;
      case Fault::kForceInf:
        (Bernoulli(0.5) ? f.f_push : f.f_pull) = kInf;
        break;
      case Fault::kForceNegative:
        f.f_pull = -Uniform(1e-9, 10.0);
        break;
      case Fault::kForceAboveRange:
        f.f_push = Pick({std::nextafter(s.force_range, kInf), 10.0 * s.force_range, kHuge});
        break;
      case Fault::kBarNaN:
        f.bar_angle = kNaN;
        break;
      case Fault::kBarBeyondRange:
        f.bar_angle = (Bernoulli(0.5) ? 1 : -1) *
                      Pick({std::nextafter(s.bar_angle_range, kInf), 10.0, kHuge, kInf});
        break;
      case Fault::kOdometryNaN:
        (Bernoulli(0.5) ? f.u : f.omega) = kNaN;
        break;
      case Fault::kOdometryInf:
        (Bernoulli(0.5) ? f.u : f.omega) = -kInf;
        break;
      case Fault::kSpeedHuge:
        f.u = Pick({kHuge, -kHuge, 2.0 * s.max_speed_reading});
        break;
      case Fault::kRateHuge:
        f.omega = Pick({kHuge, -2.0 * s.max_rate_reading});
        break;
      case Fault::kHeadingNaN:
        f.heading = Bernoulli(0.5) ? kNaN : kInf;
        break;
      case Fault::kScanTooShort:
        length = static_cast<int>(rng_() % n);
        break;
      case Fault::kScanTooLong:
        length = n + 1 + static_cast<int>(rng_() % (n + 1));
        break;
      case Fault::kScanEmpty:
        length = 0;
        break;
      case Fault::kBeamNaN:
        scan_[beam] = kNaN;
        break;
      case Fault::kBeamNegative:
        scan_[beam] = -Uniform(1e-9, 5.0);
        break;
      case Fault::kBeamBelowMin:
        if (c_.laser.min_range > 0.0) {
          scan_[beam] = std::nextafter(c_.laser.min_range, -kInf);
        } else {
          scan_[beam] = 0.0;
        }
        break;
      case Fault::kBeamAboveMax:
        scan_[beam] = Pick({std::nextafter(c_.laser.max_range, kInf), kHuge});
        break;
      case Fault::kBeamMinusInf:
        scan_[beam] = -kInf;
        break;
      case Fault::kAllBeamsZero:
        std::fill(scan_.begin(), scan_.begin() + n, 0.0);
        break;
      case Fault::kNone:
      case Fault::kCount:
        break;
    }
    for (int i = n; i < length; ++i) scan_[i] = kInf;
    f.ranges = std::span<const double>(scan_.data(), static_cast<std::size_t>(length));
    return f;
  }

  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  bool Bernoulli(double p) { return std::bernoulli_distribution(p)(rng_); }
  double Pick(std::initializer_list<double> values) {
    return *(values.begin() + rng_() % values.size());
  }

 private:
  const ControllerConfig& c_;
  std::mt19937 rng_;
  double fault_rate_;
  std::vector<double> scan_;
};

void ExpectStop(const ControlOutput& out) {
  EXPECT_EQ(out.u_d, 0.0);
  EXPECT_EQ(out.omega_d, 0.0);
}

void ExpectBounded(const ControllerConfig& c, const ControlOutput& out) {
  ASSERT_TRUE(std::isfinite(out.u_d)) << out.u_d;
  ASSERT_TRUE(std::isfinite(out.omega_d)) << out.omega_d;
  ASSERT_LE(std::abs(out.u_d), c.limits.max_linear_speed);
  ASSERT_LE(std::abs(out.omega_d), c.limits.max_angular_speed);
}

// The collision monitor only ever lowers the command: the output is (s_u u, s_ω ω) of its input
// with 0 ≤ s_u ≤ s_ω ≤ 1 (the same arc, or a tighter one in the same turning direction), backward
// motion is at most monitor.reverse_speed, and a limited command can stop within the free
// distance the monitor found.
void ExpectMonitorInvariants(const ControllerConfig& c, const CollisionMonitor& probe,
                             const ControlOutput& out) {
  if (!c.monitor.enabled || out.status != ControllerStatus::kOk) return;
  const MonitorResult& m = out.monitor;
  ASSERT_GE(m.scale, 0.0);
  ASSERT_LE(m.scale, m.omega_scale);
  ASSERT_LE(m.omega_scale, 1.0);
  ASSERT_NEAR(out.u_d, m.u_in * m.scale, 1e-12);  // the reverse limit and the scan's, in turn
  ASSERT_NEAR(out.omega_d, m.omega_in * m.omega_scale, 1e-12);
  ASSERT_GE(out.u_d, -c.monitor.reverse_speed - 1e-12);
  if (!m.limited && !m.reverse_limited && !m.slowed) {
    ASSERT_EQ(m.scale, 1.0);
    ASSERT_EQ(m.omega_scale, 1.0);
  }
  if (m.slowed) {  // the slow zone caps the forward speed, on the same arc
    ASSERT_LE(out.u_d, c.monitor.slowdown_speed + 1e-12);
  }
  if (m.limited && std::isfinite(m.free_distance)) {
    ASSERT_LE(probe.StoppingDistance(probe.FastestCornerSpeed(out.u_d, out.omega_d)),
              m.free_distance + 1e-9);
  }
}

TEST(ControllerProperty, RandomAndAdversarialFramesGiveSafeCommands) {
  constexpr int kSeeds = 40;
  constexpr int kSteps = 400;
  for (const NamedConfig& named : Configs()) {
    const ControllerConfig& c = named.config;
    const CollisionMonitor probe(c);
    long faults = 0, stops = 0, saturated = 0, limited = 0;
    for (std::uint32_t seed = 1; seed <= kSeeds; ++seed) {
      SCOPED_TRACE(std::string(named.name) + ", seed " + std::to_string(seed));
      Controller controller(c);
      // A third of the seeds are mostly clean (long valid stretches), the rest fault-heavy.
      FrameSource source(c, seed, seed % 3 == 0 ? 0.02 : 0.3);
      double now = 100.0 * seed;
      bool has_previous = false;
      double previous_stamp = 0.0;
      for (int k = 0; k < kSteps; ++k) {
        now += c.sample_time;
        Fault fault = Fault::kNone;
        const SensorFrame f = source.Next(now, previous_stamp, has_previous, &fault);
        const ControlOutput out = controller.Update(f, now);
        ASSERT_NO_FATAL_FAILURE(ExpectBounded(c, out)) << "step " << k;
        ASSERT_NO_FATAL_FAILURE(ExpectMonitorInvariants(c, probe, out)) << "step " << k;
        limited += out.monitor.limited;
        const ControllerStatus expected = ExpectedStatus(fault, c);
        if (expected != ControllerStatus::kOk) {
          ++faults;
          ASSERT_EQ(out.status, expected) << "step " << k << ", fault " << static_cast<int>(fault)
                                          << ": got " << ToString(out.status);
        } else {
          ASSERT_EQ(out.status, ControllerStatus::kOk)
              << "step " << k << ": a valid frame was refused (" << ToString(out.status) << ")";
        }
        if (out.status != ControllerStatus::kOk) {
          ++stops;
          ASSERT_NO_FATAL_FAILURE(ExpectStop(out));
          has_previous = false;  // the controller resets: no previous stamp to compare with
        } else {
          has_previous = true;
          previous_stamp = f.stamp;
          saturated += out.saturated;
        }
      }
    }
    std::printf(
        "[ figures  ] %-24s %d frames, %ld faults injected, %ld stops, %ld saturated, %ld limited "
        "by the monitor\n",
        named.name, kSeeds * kSteps, faults, stops, saturated, limited);
    // The generator really exercised both sides (guards the test against a silent no-op).
    EXPECT_GT(faults, kSeeds * kSteps / 20) << named.name;
    EXPECT_GT(kSeeds * kSteps - stops, kSeeds * kSteps / 2) << named.name;
    if (std::string(named.name) == "tight_limits") {
      EXPECT_GT(saturated, 0);
    }
  }
}

TEST(ControllerProperty, MissingFramesStop) {
  Controller controller(PaperPreset());
  const std::vector<double> scan(181, kInf);
  SensorFrame f;
  f.f_push = 80.0;
  f.ranges = scan;
  for (int k = 0; k < 20; ++k) {
    f.stamp = 0.1 * k;
    const ControlOutput out =
        k % 3 == 2 ? controller.UpdateWithoutFrame(f.stamp) : controller.Update(f, f.stamp);
    if (k % 3 == 2) {
      EXPECT_EQ(out.status, ControllerStatus::kMissingFrame);
      ExpectStop(out);
    }
  }
}

TEST(ControllerProperty, NonFiniteClockStops) {
  Controller controller(PaperPreset());
  const std::vector<double> scan(181, kInf);
  SensorFrame f;
  f.ranges = scan;
  for (double now : {kNaN, kInf, -kInf}) {
    f.stamp = 1.0;
    const ControlOutput out = controller.Update(f, now);
    EXPECT_EQ(out.status, ControllerStatus::kStaleFrame) << now;
    ExpectStop(out);
  }
}

// Valid extremes held for a long time: full push against full pull alternating every cycle,
// the bar slammed from end to end, odometry at its fault threshold, an astronomically large
// (finite) heading. The command stays finite and bounded; only the heading overflow may stop.
TEST(ControllerProperty, SpikesAndSaturatedSensorsStayBounded) {
  for (const NamedConfig& named : Configs()) {
    SCOPED_TRACE(named.name);
    const ControllerConfig& c = named.config;
    Controller controller(c);
    const CollisionMonitor probe(c);
    const std::vector<double> scan(c.laser.num_beams, c.laser.min_range);
    for (int k = 0; k < 2000; ++k) {
      SensorFrame f;
      f.stamp = c.sample_time * k;
      f.f_push = k % 2 ? c.sensors.force_range : 0.0;
      f.f_pull = k % 2 ? 0.0 : c.sensors.force_range;
      f.bar_angle = (k % 4 < 2 ? 1 : -1) * c.sensors.bar_angle_range;
      f.u = (k % 3 == 0 ? 1 : -1) * c.sensors.max_speed_reading;
      f.omega = (k % 5 == 0 ? 1 : -1) * c.sensors.max_rate_reading;
      f.heading = k % 100 == 99 ? std::numeric_limits<double>::max() : 1e6 * std::sin(k);
      f.ranges = scan;
      const ControlOutput out = controller.Update(f, f.stamp);
      ASSERT_NO_FATAL_FAILURE(ExpectBounded(c, out)) << "step " << k;
      ASSERT_NO_FATAL_FAILURE(ExpectMonitorInvariants(c, probe, out)) << "step " << k;
      if (k % 100 == 99) {
        if (out.status != ControllerStatus::kOk) {
          EXPECT_EQ(out.status, ControllerStatus::kNumericalFault);
          ExpectStop(out);
        }
      } else {
        ASSERT_EQ(out.status, ControllerStatus::kOk)
            << "step " << k << ": " << ToString(out.status);
      }
    }
  }
}

TEST(ControllerProperty, AllBeamsAtZeroRange) {
  for (const NamedConfig& named : Configs()) {
    SCOPED_TRACE(named.name);
    const ControllerConfig& c = named.config;
    Controller controller(c);
    const std::vector<double> zeros(c.laser.num_beams, 0.0);
    for (int k = 0; k < 50; ++k) {
      SensorFrame f;
      f.stamp = c.sample_time * k;
      f.f_push = 60.0;
      f.ranges = zeros;
      const ControlOutput out = controller.Update(f, f.stamp);
      ASSERT_NO_FATAL_FAILURE(ExpectBounded(c, out));
      if (c.laser.min_range > 0.0) {
        EXPECT_EQ(out.status, ControllerStatus::kInvalidScan);  // a blinded or broken laser
        ExpectStop(out);
      } else {
        EXPECT_EQ(out.status, ControllerStatus::kOk);  // a valid reading: an object at the laser
      }
    }
  }
}

// An object touching the laser on every beam, the person pushing at 60 N: the obstacle field
// holds the robot (u_D <= 0) whatever the beam count, since eq. 2 weighs each beam by its angular
// width (docs/model.md).
void ExpectHeldAtZeroRange(int num_beams) {
  ControllerConfig c = PaperPreset();
  c.laser.min_range = 0.0;
  c.laser.num_beams = num_beams;
  Controller controller(c);
  const std::vector<double> zeros(num_beams, 0.0);
  for (int k = 0; k < 50; ++k) {
    SensorFrame f;
    f.stamp = c.sample_time * k;
    f.f_push = 60.0;
    f.ranges = zeros;
    const ControlOutput out = controller.Update(f, f.stamp);
    ASSERT_EQ(out.status, ControllerStatus::kOk);
    ASSERT_LE(out.u_d, 1e-9) << num_beams << " beams, step " << k << ": drives into the object";
  }
}

TEST(ControllerProperty, ObjectAtZeroRangeHoldsTheRobotWith181Beams) { ExpectHeldAtZeroRange(181); }

TEST(ControllerProperty, ObjectAtZeroRangeHoldsTheRobotWithAnyBeamCount) {
  for (int beams : {31, 91, 181, 361}) ExpectHeldAtZeroRange(beams);
}

TEST(ControllerProperty, StaleAndBackwardsStamps) {
  const ControllerConfig c = PaperPreset();
  Controller controller(c);
  const std::vector<double> scan(c.laser.num_beams, kInf);
  SensorFrame f;
  f.f_push = 50.0;
  f.ranges = scan;
  auto step = [&](double stamp, double now) {
    f.stamp = stamp;
    return controller.Update(f, now);
  };
  EXPECT_EQ(step(1.0, 1.0).status, ControllerStatus::kOk);
  EXPECT_EQ(step(1.1, 1.1).status, ControllerStatus::kOk);
  // The same frame delivered twice is not "backwards" (equal stamps are allowed)...
  EXPECT_EQ(step(1.1, 1.15).status, ControllerStatus::kOk);
  // ...an older one is.
  ControlOutput out = step(1.05, 1.2);
  EXPECT_EQ(out.status, ControllerStatus::kStaleFrame);
  ExpectStop(out);
  // A frame just older than stale_timeout.
  EXPECT_EQ(step(2.0, 2.0).status, ControllerStatus::kOk);
  out = step(2.0, 2.0 + std::nextafter(c.sensors.stale_timeout, kInf) + 1e-9);
  EXPECT_EQ(out.status, ControllerStatus::kStaleFrame);
  ExpectStop(out);
  // A stamp from the future (clock jump).
  out = step(10.0, 3.0);
  EXPECT_EQ(out.status, ControllerStatus::kStaleFrame);
  ExpectStop(out);
  // The clock runs backwards by hours: every frame stamped with it is refused as stale.
  out = step(3.0, 3.0 - 3600.0);
  EXPECT_EQ(out.status, ControllerStatus::kStaleFrame);
  ExpectStop(out);
}

// ---------------------------------------------------------------------------------------------
// A configuration that fails validation cannot build a controller.

struct OutOfBounds {
  std::string key;
  std::string description;
  ControllerConfig config;
};

// For every bounded field (all but bools): the value just below its minimum, just above its
// maximum (the adjacent double, or ±1 for ints), NaN and +inf; for arrays each element.
std::vector<OutOfBounds> JustOutsideBounds() {
  std::vector<OutOfBounds> cases;
  const ControllerConfig base;
  int index = 0;
  ControllerConfig probe;
  VisitConfigFields(probe, [&](const char* key, auto& field, const auto&, double lo, double hi,
                               const char*, const char*) {
    using T = std::decay_t<decltype(field)>;
    const int field_index = index++;
    auto set = [&](auto value, int element, const std::string& what) {
      ControllerConfig c = base;
      int i = 0;
      VisitConfigFields(
          c, [&](const char*, auto& f, const auto&, double, double, const char*, const char*) {
            using U = std::decay_t<decltype(f)>;
            if (i++ != field_index) return;
            if constexpr (std::is_same_v<U, std::array<double, 2>>) {
              f[element] = static_cast<double>(value);
            } else if constexpr (!std::is_same_v<U, bool>) {
              f = static_cast<U>(value);
            }
          });
      cases.push_back({key, std::string(key) + " = " + what, c});
    };
    if constexpr (std::is_same_v<T, bool>) {
      return;
    } else if constexpr (std::is_same_v<T, int>) {
      set(static_cast<int>(lo) - 1, 0, "min - 1");
      set(static_cast<int>(hi) + 1, 0, "max + 1");
    } else {
      const int elements = std::is_same_v<T, double> ? 1 : 2;
      for (int e = 0; e < elements; ++e) {
        const std::string at = elements > 1 ? "[" + std::to_string(e) + "]" : "";
        set(std::nextafter(lo, -kInf), e, at + " just below min");
        set(std::nextafter(hi, kInf), e, at + " just above max");
        set(kNaN, e, at + " NaN");
        set(kInf, e, at + " +inf");
        set(-kInf, e, at + " -inf");
      }
    }
  });
  return cases;
}

TEST(ControllerProperty, EveryFieldJustOutsideItsBoundsIsRefusedEverywhere) {
  const std::vector<OutOfBounds> cases = JustOutsideBounds();
  ASSERT_GT(cases.size(), 150u);  // 40 double fields × 5 + 2 arrays × 10 + 1 int × 2
  std::printf("[ figures  ] %zu out-of-bounds configurations\n", cases.size());
  for (const OutOfBounds& c : cases) {
    SCOPED_TRACE(c.description);
    std::string errors;
    EXPECT_FALSE(ValidateConfig(c.config, &errors));
    EXPECT_NE(errors.find(c.key), std::string::npos) << errors;
    bool found = false;
    for (const ConfigProblem& p : FindConfigProblems(c.config)) found = found || p.key == c.key;
    EXPECT_TRUE(found) << "no problem reported against " << c.key;
    try {
      Controller controller(c.config);
      ADD_FAILURE() << "built a controller";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << e.what();
    }
  }
}

// The bounds themselves are inclusive: a field exactly at its bound breaks no bound (it may
// still break a cross-field rule, which is reported separately).
TEST(ControllerProperty, BoundsAreInclusive) {
  const ControllerConfig base;
  int index = 0;
  ControllerConfig probe;
  VisitConfigFields(probe, [&](const char* key, auto& field, const auto&, double lo, double hi,
                               const char*, const char*) {
    using T = std::decay_t<decltype(field)>;
    const int field_index = index++;
    if constexpr (!std::is_same_v<T, bool>) {
      for (double bound : {lo, hi}) {
        ControllerConfig c = base;
        int i = 0;
        VisitConfigFields(
            c, [&](const char*, auto& f, const auto&, double, double, const char*, const char*) {
              using U = std::decay_t<decltype(f)>;
              if (i++ != field_index) return;
              if constexpr (std::is_same_v<U, std::array<double, 2>>) {
                f = {bound, bound};
              } else if constexpr (!std::is_same_v<U, bool>) {
                f = static_cast<U>(bound);
              }
            });
        for (const ConfigProblem& p : FindConfigProblems(c)) {
          EXPECT_FALSE(p.key == key && p.message.find("out of bounds") != std::string::npos)
              << key << " = " << bound << ": " << p.message;
        }
      }
    }
  });
}

}  // namespace
}  // namespace phri
