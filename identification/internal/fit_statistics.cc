#include "internal/fit_statistics.h"

#include <cmath>

namespace phri::identification::internal {

ResidualSummary SummariseResiduals(std::span<const double> y, std::span<const double> residual) {
  ResidualSummary s;
  const size_t n = y.size();
  s.num_samples = static_cast<int>(n);
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(n);
  double sst = 0.0;
  for (size_t k = 0; k < n; ++k) {
    sst += (y[k] - mean) * (y[k] - mean);
    s.sum_squared += residual[k] * residual[k];
  }
  s.mean_squared = s.sum_squared / static_cast<double>(n);
  s.fit_percent = sst > 0.0 ? 100.0 * (1.0 - std::sqrt(s.sum_squared / sst)) : s.kNaN;
  return s;
}

std::vector<double> Residuals(std::span<const double> y, std::span<const double> y_hat,
                              size_t first) {
  std::vector<double> e;
  e.reserve(y.size() - first);
  for (size_t k = first; k < y.size(); ++k) e.push_back(y[k] - y_hat[k]);
  return e;
}

}  // namespace phri::identification::internal
