#include "phri/model/obstacle_field.h"

#include <algorithm>
#include <cmath>

namespace phri {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

ObstacleField::ObstacleField(const ObstacleParams& params, const LaserParams& laser,
                             double sample_time)
    : params_(params),
      dt_(sample_time),
      angles_(laser.num_beams),
      weights_(laser.num_beams),
      sin_(laser.num_beams),
      cos_(laser.num_beams),
      previous_(laser.num_beams, 0.0),
      previous2_(laser.num_beams, 0.0) {
  const int n = laser.num_beams;
  const double sigma = params.sigma_deg * kPi / 180.0;
  // Angular width of a beam in degrees: the Riemann weight of the paper's 1°-spaced sums.
  const double width_deg = n > 1 ? (laser.angle_max_deg - laser.angle_min_deg) / (n - 1) : 1.0;
  for (int i = 0; i < n; ++i) {
    const double a = LaserBeamAngle(laser, i);
    angles_[i] = a;
    sin_[i] = std::max(std::sin(a), 0.0);
    cos_[i] = std::cos(a);
    const double z = (a - kPi / 2) / sigma;
    weights_[i] = (params.gaussian_zone ? std::exp(-z * z) : 1.0) * width_deg;  // eq. 7
  }
}

void ObstacleField::Reset() noexcept {
  std::fill(previous_.begin(), previous_.end(), 0.0);
  std::fill(previous2_.begin(), previous2_.end(), 0.0);
  history_ = 0;
}

ObstacleForces ObstacleField::Compute(std::span<const double> ranges) noexcept {
  ObstacleForces out;
  const int n = num_beams();
  if (static_cast<int>(ranges.size()) != n) return out;
  double sum_n = 0.0, sum_t = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = ranges[i];
    const double p = d < params_.d_l ? params_.d_l - d : 0.0;  // −x̃(i), eq. 8
    // Backward differences need two (first) and three (second) scans of history.
    const double p_dot = history_ >= 1 ? (p - previous_[i]) / dt_ : 0.0;
    const double p_ddot =
        history_ >= 2 ? (p - 2.0 * previous_[i] + previous2_[i]) / (dt_ * dt_) : 0.0;
    previous2_[i] = previous_[i];
    previous_[i] = p;
    if (p <= 0.0) continue;
    const double f_m =
        std::max(0.0, params_.m_m * p_ddot + params_.d_m * p_dot + params_.k_m * p);  // eq. 8
    const double f_o = weights_[i] * f_m;                                             // eq. 6
    sum_n += f_o * sin_[i];
    sum_t += f_o * cos_[i];
  }
  history_ = std::min(history_ + 1, 2);
  out.f_n = sum_n / params_.f_n_max;                   // eq. 2
  out.f_t = -sum_t / params_.f_t_max;                  // eq. 3, angle from the left
  out.u_obj = out.f_n / params_.d_n;                   // eq. 4
  out.omega_obj = params_.k_psi * std::tanh(out.f_t);  // eq. 5
  return out;
}

}  // namespace phri
