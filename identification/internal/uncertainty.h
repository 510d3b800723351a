// Parameter uncertainty and identifiability at an optimum from the Jacobian of the residuals
// (docs/identification.md, "Uncertainty and identifiability"): one implementation for the robot
// and the person identification. Not installed; the public results are the callers' structs.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace phri::identification::internal {

/// How (JᵀJ)⁻¹ is formed over the identifiable columns.
enum class CovarianceForm {
  /// D⁻¹ V S⁻² Vᵀ D⁻¹ from the SVD of the column-normalised J = Js D: accurate for badly scaled
  /// columns and positive semi-definite by construction. The robot's.
  kNormalisedSvd,
  /// The explicit inverse of JᵀJ, its diagonal clamped at 0 against rounding. The person's: its
  /// few, well-scaled parameters do not need the SVD, and switching would move its reported σ in
  /// the last digits.
  kNormalEquations,
};

struct UncertaintyOptions {
  /// Singular values of the column-normalised J below rank_tolerance × the largest are null
  /// directions.
  double rank_tolerance = 1e-6;
  CovarianceForm covariance = CovarianceForm::kNormalisedSvd;
  /// Estimated parameters that are not columns of J (the robot's delay): they count in p.
  int extra_estimated = 0;
};

/// Over the chosen columns of J, in their order.
struct Uncertainty {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  enum class Status {
    kOk,               // covariance available
    kNoColumns,        // J has no column (every parameter fixed)
    kNoIdentifiable,   // every column is null or in a null direction
    kTooFewResiduals,  // N_r − p ≤ 0
  };
  Status status = Status::kNoColumns;
  /// Column not null and with a share < 0.1 in every null direction.
  std::vector<bool> identifiable;
  int rank = 0;  // of the column-normalised J without its null columns
  /// Largest / smallest singular value of the column-normalised J; infinite with a null column
  /// or a zero singular value; NaN without columns.
  double condition_number = kNaN;
  int degrees_of_freedom = 0;       // N_r − p, p = identifiable columns + extra_estimated
  double residual_variance = kNaN;  // s² = Σ r² / (N_r − p)
  double t_quantile = kNaN;         // Student t 0.975 at the degrees of freedom (when kOk)
  /// s² (JᵀJ)⁻¹ over the identifiable columns, its σ and correlation; NaN elsewhere.
  Eigen::MatrixXd covariance, correlation;
  Eigen::VectorXd stddev;

  bool available() const { return status == Status::kOk; }
};

/// `jacobian`: N_r × parameters at the optimum; `columns`: those of the free parameters (read in
/// place: a copy could change the vectorised sums' alignment, and so the last bits);
/// `sum_squared_residuals`: Σ r² there (the caller's sum, in its own summation order).
Uncertainty EstimateUncertainty(const Eigen::MatrixXd& jacobian, const std::vector<int>& columns,
                                double sum_squared_residuals, const UncertaintyOptions& options);

/// Student t 0.975 quantile (Cornish–Fisher expansion around z = 1.959964; < 1e-3 off for ν ≥ 3);
/// NaN for ν ≤ 0.
double StudentT975(int degrees_of_freedom);

/// value ± quantile·σ.
struct Interval {
  double lower = Uncertainty::kNaN;
  double upper = Uncertainty::kNaN;
};
inline Interval SymmetricInterval(double value, double stddev, double quantile) {
  return {value - quantile * stddev, value + quantile * stddev};
}

}  // namespace phri::identification::internal
