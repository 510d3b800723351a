// libFuzzer target: phri::Controller::Update on arbitrary sequences of sensor frames.
//
// The fuzz bytes choose a configuration (the paper preset, the defaults, or every field drawn
// inside its declared bounds) and then up to kMaxFrames frames. Every double of a frame (stamp,
// forces, bar angle, odometry, each beam) is decoded by a selector byte into NaN, ±Inf, ±DBL_MAX,
// a denormal, −0, a bound of the valid range, just outside it, any 8-byte double, or a value
// inside the range; the scan length is usually num_beams and sometimes anything in
// [0, 2·num_beams + 1]. Traps (a crash for libFuzzer) when
//  - the command is not finite or exceeds limits.max_linear_speed / limits.max_angular_speed;
//  - the status is not kOk and the command is not exactly (0, 0);
//  - the frame is invalid by the documented rules (controller.h) and the status is kOk;
//  - the frame is valid and the controller stops anyway (other than kNumericalFault on an
//    astronomically large heading, whose unwrapping overflows);
//  - a configuration drawn inside the per-field bounds fails ValidateConfig (a cross-field rule)
//    but still builds a Controller, or passes it and the constructor throws.
#include <fuzzer/FuzzedDataProvider.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "phri/config/controller_config.h"
#include "phri/control/controller.h"

namespace {

using phri::ControllerConfig;
using phri::ControllerStatus;
using phri::fuzz::Fail;

constexpr int kMaxFrames = 64;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A double for a quantity whose valid range is [lo, hi].
double Decode(FuzzedDataProvider& in, double lo, double hi) {
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return kInf;
    case 2:
      return -kInf;
    case 3:
      return std::numeric_limits<double>::max();
    case 4:
      return -std::numeric_limits<double>::max();
    case 5:
      return std::numeric_limits<double>::denorm_min();
    case 6:
      return -0.0;
    case 7:
      return lo;
    case 8:
      return hi;
    case 9:
      return std::nextafter(hi, kInf);
    case 10:
      return std::nextafter(lo, -kInf);
    case 11: {
      const auto bits = in.ConsumeIntegral<std::uint64_t>();
      double x;
      static_assert(sizeof x == sizeof bits);
      __builtin_memcpy(&x, &bits, sizeof x);
      return x;
    }
    default:
      return in.ConsumeFloatingPointInRange<double>(lo, hi);
  }
}

// Every field inside its declared bounds (cross-field rules may still fail).
ControllerConfig DrawConfig(FuzzedDataProvider& in) {
  ControllerConfig c;
  auto draw = [&in](double lo, double hi) {
    switch (in.ConsumeIntegralInRange<int>(0, 3)) {
      case 0:
        return lo;
      case 1:
        return hi;
      default:
        return in.ConsumeFloatingPointInRange<double>(lo, hi);
    }
  };
  phri::VisitConfigFields(c, [&](const char*, auto& field, const auto&, double lo, double hi,
                                 const char*, const char*) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<T, bool>) {
      field = in.ConsumeBool();
    } else if constexpr (std::is_same_v<T, int>) {
      // Few beams keep the scan decoding short; the bounds themselves are still reachable.
      const int hi_int =
          in.ConsumeBool() ? static_cast<int>(hi) : std::min(static_cast<int>(hi), 400);
      field = in.ConsumeIntegralInRange<int>(static_cast<int>(lo), hi_int);
    } else if constexpr (std::is_same_v<T, double>) {
      field = draw(lo, hi);
    } else {
      for (double& x : field) x = draw(lo, hi);
    }
  });
  return c;
}

std::optional<phri::Controller> MakeController(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0:
      return phri::Controller(phri::PaperPreset());
    case 1:
      return phri::Controller(ControllerConfig{});
    default:
      break;
  }
  const ControllerConfig config = DrawConfig(in);
  std::string errors;
  const bool valid = phri::ValidateConfig(config, &errors);
  try {
    phri::Controller controller(config);
    if (!valid) Fail("an invalid configuration built a Controller:", errors);
    return controller;
  } catch (const std::invalid_argument& e) {
    if (valid) Fail("a valid configuration was refused by the Controller:", e.what());
  } catch (const std::exception& e) {
    Fail("Controller constructor threw something other than std::invalid_argument:", e.what());
  }
  return std::nullopt;  // invalid and refused: nothing more to test with this input
}

struct Oracle {
  bool has_previous = false;
  double previous_stamp = 0.0;
};

// The documented validity rules (controller.h, ControllerStatus), written independently.
bool FrameIsValid(const ControllerConfig& c, const Oracle& o, const phri::SensorFrame& f,
                  double now) {
  const auto& s = c.sensors;
  auto fin = [](double x) { return std::isfinite(x); };
  if (!fin(f.stamp) || !fin(now) || now - f.stamp > s.stale_timeout ||
      f.stamp > now + s.stale_timeout || (o.has_previous && f.stamp < o.previous_stamp)) {
    return false;
  }
  for (double force : {f.f_push, f.f_pull}) {
    if (!fin(force) || force < 0.0 || force > s.force_range) return false;
  }
  if (!fin(f.bar_angle) || std::abs(f.bar_angle) > s.bar_angle_range) return false;
  if (!fin(f.u) || !fin(f.omega) || !fin(f.heading) || std::abs(f.u) > s.max_speed_reading ||
      std::abs(f.omega) > s.max_rate_reading) {
    return false;
  }
  if (static_cast<int>(f.ranges.size()) != c.laser.num_beams) return false;
  for (double r : f.ranges) {
    if (r != kInf && !(r >= c.laser.min_range && r <= c.laser.max_range)) return false;
  }
  return true;
}

void CheckCommand(const ControllerConfig& c, const phri::ControlOutput& out) {
  if (!std::isfinite(out.u_d) || !std::isfinite(out.omega_d)) Fail("command not finite");
  if (std::abs(out.u_d) > c.limits.max_linear_speed) Fail("u_d beyond limits.max_linear_speed");
  if (std::abs(out.omega_d) > c.limits.max_angular_speed) {
    Fail("omega_d beyond limits.max_angular_speed");
  }
  if (out.status != ControllerStatus::kOk && (out.u_d != 0.0 || out.omega_d != 0.0)) {
    Fail("not a stop with status", phri::ToString(out.status));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  std::optional<phri::Controller> controller = MakeController(in);
  if (!controller) return 0;
  const ControllerConfig& c = controller->config();
  const auto& s = c.sensors;

  static std::vector<double> scan;
  scan.assign(2 * 4096 + 2, 0.0);
  Oracle oracle;
  double now = in.ConsumeFloatingPointInRange<double>(-1e3, 1e6);
  for (int k = 0; k < kMaxFrames && in.remaining_bytes() > 0; ++k) {
    const int kind = in.ConsumeIntegralInRange<int>(0, 31);
    now += kind == 1 ? Decode(in, -c.sample_time, 10.0 * s.stale_timeout) : c.sample_time;
    if (kind == 0) {  // no frame this cycle
      const phri::ControlOutput out = controller->UpdateWithoutFrame(now);
      if (out.status != ControllerStatus::kMissingFrame) Fail("missing frame not reported");
      CheckCommand(c, out);
      oracle.has_previous = false;
      continue;
    }
    phri::SensorFrame f;
    switch (in.ConsumeIntegralInRange<int>(0, 7)) {
      case 0:
        f.stamp = Decode(in, now - 2.0 * s.stale_timeout, now + 2.0 * s.stale_timeout);
        break;
      case 1:
        f.stamp = oracle.previous_stamp - in.ConsumeFloatingPointInRange<double>(0.0, 1.0);
        break;
      default:
        f.stamp = now - in.ConsumeFloatingPointInRange<double>(0.0, s.stale_timeout);
        break;
    }
    f.f_push = Decode(in, 0.0, s.force_range);
    f.f_pull = Decode(in, 0.0, s.force_range);
    f.bar_angle = Decode(in, -s.bar_angle_range, s.bar_angle_range);
    f.u = Decode(in, -s.max_speed_reading, s.max_speed_reading);
    f.omega = Decode(in, -s.max_rate_reading, s.max_rate_reading);
    f.heading = Decode(in, -10.0, 10.0);

    const int n = c.laser.num_beams;
    const int length = in.ConsumeIntegralInRange<int>(0, 7) == 0
                           ? in.ConsumeIntegralInRange<int>(0, 2 * n + 1)
                           : n;
    switch (in.ConsumeIntegralInRange<int>(0, 3)) {
      case 0: {  // one value for every beam (all zero, all +inf, all at min_range, ...)
        const double r = Decode(in, c.laser.min_range, c.laser.max_range);
        for (int i = 0; i < length; ++i) scan[i] = r;
        break;
      }
      case 1:  // free space
        for (int i = 0; i < length; ++i) scan[i] = kInf;
        break;
      default:  // beam by beam while bytes last, then no return
        for (int i = 0; i < length; ++i) {
          scan[i] =
              in.remaining_bytes() > 0 ? Decode(in, c.laser.min_range, c.laser.max_range) : kInf;
        }
        break;
    }
    f.ranges = std::span<const double>(scan.data(), static_cast<std::size_t>(length));

    const bool valid = FrameIsValid(c, oracle, f, now);
    const phri::ControlOutput out = controller->Update(f, now);
    CheckCommand(c, out);
    if (!valid && out.status == ControllerStatus::kOk) Fail("invalid frame accepted");
    if (valid && out.status != ControllerStatus::kOk &&
        !(out.status == ControllerStatus::kNumericalFault && std::abs(f.heading) > 1e12)) {
      Fail("valid frame refused with status", phri::ToString(out.status));
    }
    if (out.status == ControllerStatus::kOk) {
      oracle.has_previous = true;
      oracle.previous_stamp = f.stamp;
    } else {
      oracle.has_previous = false;  // the controller resets on every stop
    }
  }
  return 0;
}
