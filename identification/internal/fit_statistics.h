// How well a simulated output reproduces a measured one: the statistics the robot and the person
// reports share (docs/identification.md, "Fit statistics"). Not installed.
#pragma once

#include <limits>
#include <span>
#include <vector>

namespace phri::identification::internal {

struct ResidualSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int num_samples = 0;
  double sum_squared = 0.0;  // Σ e², summed in sample order
  double mean_squared = kNaN;
  /// 100 (1 − ‖e‖ / ‖y − mean y‖), MATLAB compare's NRMSE fit; NaN when y is constant.
  double fit_percent = kNaN;
};

/// Of the residuals e = y − ŷ against the measured y (the same length).
ResidualSummary SummariseResiduals(std::span<const double> y, std::span<const double> residual);

/// y_k − ŷ_k for k = first..end.
std::vector<double> Residuals(std::span<const double> y, std::span<const double> y_hat,
                              size_t first = 0);

}  // namespace phri::identification::internal
