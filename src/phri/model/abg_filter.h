// α-β-γ tracking filter (Kalata 1984), used on the force and bar-angle signals and to estimate
// the rate ω_B of the desired heading (paper section 5). Constant sample time T; the model is a
// constant-acceleration target:
//   predict  x⁻ = x + T v + T²/2 a,  v⁻ = v + T a,  a⁻ = a
//   correct  r = z − x⁻;  x = x⁻ + α r,  v = v⁻ + (β / T) r,  a = a⁻ + (2γ / T²) r
// Stable for 0 < α, 0 < β, 0 < γ and 4 − 2α − β > 0 ... (see ValidateConfig and docs/model.md);
// a constant-acceleration input is tracked with zero steady-state error.
#pragma once

namespace phri {

/// α-β-γ filter gains (Kalata 1984), in the convention above (a += 2γ r / T²).
/// Defaults: α = 0.5, β = 2(2 − α) − 4√(1 − α) (Kalata's α–β relation) and γ = β² / (8α), a
/// quarter of Kalata's γ = β²/(2α): with that smaller γ a step of the bar angle gives a rate
/// estimate (ω_B) with poles 0.75, 0.75, 0.89 and no sustained ringing, where Kalata's γ rings
/// for ~3 s (poles 0.93) and made the robot wobble after each turn of the bar.
struct AbgGains {
  double alpha = 0.5;
  double beta = 0.17157287525381;
  double gamma = 0.00735931288072;

  bool operator==(const AbgGains&) const = default;
};

class AbgFilter {
 public:
  AbgFilter() = default;
  AbgFilter(const AbgGains& gains, double sample_time) : gains_(gains), dt_(sample_time) {}

  /// Feeds one measurement; the first one initialises the position with zero rate.
  void Update(double measurement) noexcept;
  void Reset() noexcept { initialised_ = false, x_ = v_ = a_ = 0.0; }

  double position() const { return x_; }
  double rate() const { return v_; }
  double acceleration() const { return a_; }
  bool initialised() const { return initialised_; }

 private:
  AbgGains gains_;
  double dt_ = 0.1;
  bool initialised_ = false;
  double x_ = 0.0, v_ = 0.0, a_ = 0.0;
};

}  // namespace phri
