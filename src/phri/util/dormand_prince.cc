#include "phri/util/dormand_prince.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace phri {
namespace {

// Butcher tableau of Dormand–Prince 5(4) (Hairer et al., Table II.5.2).
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                 a76 = 11.0 / 84;
// Error estimate: fifth- minus fourth-order solution.
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
// Dense output of order 4 (Shampine; DOPRI5's CONTD5).
constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                 d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                 d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
// DOPRI5's step-size control: safety factor, bounds on the ratio new/old step, PI exponent.
constexpr double kSafety = 0.9, kMaxGrowth = 10.0, kMaxShrink = 5.0, kBeta = 0.04;
constexpr double kExponent = 0.2 - kBeta * 0.75;
constexpr int kMaxConsecutiveFailures = 10;  // non-finite stages in a row (CVODES: MXNCF = 10)

}  // namespace

bool DormandPrince::Fail(const std::string& message) {
  error_ = message;
  return false;
}

bool DormandPrince::Initialize(const Problem& problem, double t0, const double* y0) {
  error_.clear();
  if (problem.num_states < 1 || problem.num_states > kMaxStates) {
    return Fail("DormandPrince: num_states must be in 1.." + std::to_string(kMaxStates));
  }
  if (problem.rhs == nullptr || problem.absolute_tolerances == nullptr) {
    return Fail("DormandPrince: rhs and absolute_tolerances are required");
  }
  if (!(problem.relative_tolerance > 0.0) || problem.max_num_steps <= 0) {
    return Fail("DormandPrince: relative_tolerance and max_num_steps must be > 0");
  }
  problem_ = problem;
  const int n = problem.num_states;
  for (int i = 0; i < n; ++i) {
    atol_[i] = problem.absolute_tolerances[i];
    if (!(atol_[i] > 0.0)) return Fail("DormandPrince: absolute tolerances must be > 0");
    y_[i] = output_[i] = y0[i];
  }
  t_ = t_old_ = t0;
  h_ = h_last_ = 0.0;
  fac_old_ = 1e-4;
  have_derivative_ = dense_ready_ = false;
  num_steps_ = 0;
  return true;
}

// RMS of e_i / (atol_i + rtol max(|a_i|, |b_i|)).
double DormandPrince::ErrorNorm(const Vec& e, const Vec& a, const Vec& b) const {
  const int n = problem_.num_states;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double scale =
        atol_[i] + problem_.relative_tolerance * std::max(std::abs(a[i]), std::abs(b[i]));
    const double q = e[i] / scale;
    sum += q * q;
  }
  return std::sqrt(sum / n);
}

// DOPRI5's HINIT: a step whose explicit Euler error estimate is about the tolerance.
double DormandPrince::InitialStep(double t_stop) {
  const int n = problem_.num_states;
  const double span = t_stop - t_;
  double dnf = 0.0, dny = 0.0;
  for (int i = 0; i < n; ++i) {
    const double scale = atol_[i] + problem_.relative_tolerance * std::abs(y_[i]);
    dnf += (k_[0][i] / scale) * (k_[0][i] / scale);
    dny += (y_[i] / scale) * (y_[i] / scale);
  }
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * std::sqrt(dny / dnf);
  h = std::min(h, span);
  for (int i = 0; i < n; ++i) y_stage_[i] = y_[i] + h * k_[0][i];
  double der2 = 0.0;
  if (problem_.rhs(y_stage_.data(), k_[1].data(), problem_.user_data)) {
    for (int i = 0; i < n; ++i) {
      const double scale = atol_[i] + problem_.relative_tolerance * std::abs(y_[i]);
      const double q = (k_[1][i] - k_[0][i]) / scale;
      der2 += q * q;
    }
    der2 = std::sqrt(der2) / h;
  }
  const double der12 = std::max(der2, std::sqrt(dnf));
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 0.2);
  return std::min({100.0 * h, h1, span});
}

bool DormandPrince::Advance(double t_out, double t_stop) {
  const int n = problem_.num_states;
  const Problem& p = problem_;
  auto f = [&](const Vec& y, Vec& dy) { return p.rhs(y.data(), dy.data(), p.user_data); };
  long steps = 0;
  int failures = 0;
  bool rejected = false;  // the last attempt was rejected: do not grow the step right after
  while (t_ < t_out) {
    if (!have_derivative_) {
      if (!f(y_, k_[0])) {
        return Fail("DormandPrince: right-hand side not finite at t = " + std::to_string(t_));
      }
      have_derivative_ = true;
    }
    if (h_ == 0.0) h_ = InitialStep(t_stop);
    if (++steps > p.max_num_steps) {
      return Fail("DormandPrince: more than " + std::to_string(p.max_num_steps) +
                  " steps before t = " + std::to_string(t_out));
    }
    // Land exactly on t_stop rather than leave a sliver (DOPRI5's 1.01 rule).
    double h = h_;
    const bool last = t_ + 1.01 * h >= t_stop;
    if (last) h = t_stop - t_;
    if (!(h > 16.0 * std::numeric_limits<double>::epsilon() * std::abs(t_))) {
      return Fail("DormandPrince: step size " + std::to_string(h) +
                  " too small at t = " + std::to_string(t_));
    }
    const Vec& k1 = k_[0];
    Vec &k2 = k_[1], &k3 = k_[2], &k4 = k_[3], &k5 = k_[4], &k6 = k_[5], &k7 = k_[6];
    bool finite = true;
    for (int i = 0; i < n; ++i) y_stage_[i] = y_[i] + h * a21 * k1[i];
    finite = finite && f(y_stage_, k2);
    for (int i = 0; i < n; ++i) y_stage_[i] = y_[i] + h * (a31 * k1[i] + a32 * k2[i]);
    finite = finite && f(y_stage_, k3);
    for (int i = 0; i < n; ++i) {
      y_stage_[i] = y_[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    }
    finite = finite && f(y_stage_, k4);
    for (int i = 0; i < n; ++i) {
      y_stage_[i] = y_[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    }
    finite = finite && f(y_stage_, k5);
    for (int i = 0; i < n; ++i) {
      y_stage_[i] =
          y_[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    }
    finite = finite && f(y_stage_, k6);
    for (int i = 0; i < n; ++i) {
      y_new_[i] = y_[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
    }
    finite = finite && f(y_new_, k7);
    double err = std::numeric_limits<double>::quiet_NaN();
    if (finite) {
      for (int i = 0; i < n; ++i) {
        err_[i] = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      }
      err = ErrorNorm(err_, y_, y_new_);
    }
    if (!std::isfinite(err)) {
      if (++failures >= kMaxConsecutiveFailures) {
        return Fail("DormandPrince: right-hand side not finite " +
                    std::to_string(kMaxConsecutiveFailures) +
                    " times in a row at t = " + std::to_string(t_));
      }
      h_ = 0.25 * h;
      rejected = true;
      continue;
    }
    failures = 0;
    const double fac11 = std::pow(err, kExponent);
    if (err > 1.0) {
      h_ = h / std::min(kMaxShrink, fac11 / kSafety);
      rejected = true;
      continue;
    }
    // Accepted. PI control (DOPRI5): the new step from this error and the last accepted one.
    double fac = fac11 / std::pow(fac_old_, kBeta);
    fac = std::max(1.0 / kMaxGrowth, std::min(kMaxShrink, fac / kSafety));
    double h_new = h / fac;
    if (rejected) h_new = std::min(h_new, h);
    // A step cut short to land on t_stop says nothing against the size it was cut from.
    if (last && h < h_) h_new = std::max(h_new, h_);
    fac_old_ = std::max(err, 1e-4);
    const double t_new = last ? t_stop : t_ + h;
    dense_ready_ = t_new > t_out;
    if (dense_ready_) {
      for (int i = 0; i < n; ++i) {
        const double dy = y_new_[i] - y_[i];
        const double bspl = h * k1[i] - dy;
        dense_[0][i] = y_[i];
        dense_[1][i] = dy;
        dense_[2][i] = bspl;
        dense_[3][i] = dy - h * k7[i] - bspl;
        dense_[4][i] =
            h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
      }
    }
    t_old_ = t_;
    t_ = t_new;
    h_last_ = h;
    h_ = h_new;
    y_ = y_new_;
    k_[0] = k7;  // FSAL: the last stage is the next step's first
    rejected = false;
    ++num_steps_;
  }
  if (t_out == t_ || !dense_ready_) {
    for (int i = 0; i < n; ++i) output_[i] = y_[i];
  } else {
    const double theta = (t_out - t_old_) / h_last_, theta1 = 1.0 - theta;
    for (int i = 0; i < n; ++i) {
      output_[i] =
          dense_[0][i] +
          theta * (dense_[1][i] +
                   theta1 * (dense_[2][i] + theta * (dense_[3][i] + theta1 * dense_[4][i])));
    }
  }
  return true;
}

}  // namespace phri
