#include "internal/uncertainty.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace phri::identification::internal {
namespace {

constexpr double kNaN = Uncertainty::kNaN;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A column this much smaller than the largest is rounding, not information; it is left out of
// the SVD. (Taking only exact zeros as null and keeping them in the SVD, as the person's fit once
// did, gives the same result whenever no column is that small.)
constexpr double kNullColumn = 1e-12;
// A parameter with at least this share (|V| entry) in a null direction is not identifiable:
// docs/identification.md's rule for the robot and the person (> 0.1 differs only on an entry of
// exactly 0.1).
constexpr double kNullShare = 0.1;

// s² (JᵀJ)⁻¹ over the columns columns[keep[·]] of J, whose norms are norms[keep[·]].
Eigen::MatrixXd Covariance(const Eigen::MatrixXd& J, const std::vector<int>& columns,
                           const std::vector<int>& keep, const Eigen::VectorXd& norms, double s2,
                           CovarianceForm form) {
  const int p = static_cast<int>(keep.size());
  Eigen::MatrixXd Jk(J.rows(), p);
  if (form == CovarianceForm::kNormalEquations) {
    for (int j = 0; j < p; ++j) Jk.col(j) = J.col(columns[keep[j]]);
    return s2 * (Jk.transpose() * Jk).inverse();
  }
  Eigen::VectorXd dk(p);
  for (int j = 0; j < p; ++j) {
    dk[j] = norms[keep[j]];
    Jk.col(j) = J.col(columns[keep[j]]) / dk[j];
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jk, Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const Eigen::MatrixXd& V = svd.matrixV();
  // (JᵀJ)⁻¹ = D⁻¹ V S⁻² Vᵀ D⁻¹ for J = Js D.
  const Eigen::MatrixXd inv_scaled = V * s.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
  return s2 * dk.cwiseInverse().asDiagonal() * inv_scaled * dk.cwiseInverse().asDiagonal();
}

}  // namespace

double StudentT975(int degrees_of_freedom) {
  const double z = 1.959963984540054;
  if (degrees_of_freedom <= 0) return kNaN;
  const double n = degrees_of_freedom;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * n) + (5 * z5 + 16 * z3 + 3 * z) / (96 * n * n) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * n * n * n);
}

Uncertainty EstimateUncertainty(const Eigen::MatrixXd& J, const std::vector<int>& columns,
                                double sum_squared_residuals, const UncertaintyOptions& options) {
  Uncertainty u;
  const int n = static_cast<int>(columns.size());
  u.identifiable.assign(n, false);
  u.covariance.setConstant(n, n, kNaN);
  u.correlation.setConstant(n, n, kNaN);
  u.stddev.setConstant(n, kNaN);
  if (n == 0) return u;  // kNoColumns

  // Column equilibration, so the SVD sees collinearity, not units.
  Eigen::VectorXd norms(n);
  for (int j = 0; j < n; ++j) norms[j] = J.col(columns[j]).norm();
  const double max_norm = norms.maxCoeff();
  std::vector<bool> null_param(n, false);
  std::vector<int> nonzero;  // indices into `columns`
  for (int j = 0; j < n; ++j) {
    if (norms[j] > kNullColumn * max_norm && max_norm > 0.0) {
      nonzero.push_back(j);
    } else {
      null_param[j] = true;  // the residuals do not depend on it at all
    }
  }
  if (!nonzero.empty()) {
    Eigen::MatrixXd Js(J.rows(), nonzero.size());
    for (size_t j = 0; j < nonzero.size(); ++j) {
      Js.col(j) = J.col(columns[nonzero[j]]) / norms[nonzero[j]];
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    for (int i = 0; i < s.size(); ++i) {
      if (s[i] > options.rank_tolerance * s[0]) {
        ++u.rank;
      } else {
        // A null direction: every parameter with a sizeable share in it is not identifiable.
        for (size_t j = 0; j < nonzero.size(); ++j) {
          if (std::abs(svd.matrixV()(j, i)) >= kNullShare) null_param[nonzero[j]] = true;
        }
      }
    }
    const double smin = s[s.size() - 1];
    u.condition_number =
        (static_cast<int>(nonzero.size()) < n || !(smin > 0.0)) ? kInf : s[0] / smin;
  } else {
    u.condition_number = kInf;
  }

  // Covariance over the identifiable columns (the others held at their values).
  std::vector<int> keep;  // indices into `columns`
  for (int j = 0; j < n; ++j) {
    u.identifiable[j] = !null_param[j];
    if (!null_param[j]) keep.push_back(j);
  }
  const int p = static_cast<int>(keep.size()) + options.extra_estimated;
  u.degrees_of_freedom = static_cast<int>(J.rows()) - p;
  if (keep.empty()) {
    u.status = Uncertainty::Status::kNoIdentifiable;
    return u;
  }
  if (u.degrees_of_freedom <= 0) {
    u.status = Uncertainty::Status::kTooFewResiduals;
    return u;
  }
  u.residual_variance = sum_squared_residuals / u.degrees_of_freedom;  // = 2·cost/(N − p)
  const Eigen::MatrixXd cov =
      Covariance(J, columns, keep, norms, u.residual_variance, options.covariance);
  for (size_t a = 0; a < keep.size(); ++a) {
    for (size_t b = 0; b < keep.size(); ++b) {
      u.covariance(keep[a], keep[b]) = cov(a, b);
      u.correlation(keep[a], keep[b]) = cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));
    }
    // The explicit inverse can round a tiny variance below 0; the SVD form cannot.
    const double variance = options.covariance == CovarianceForm::kNormalEquations
                                ? std::max(0.0, cov(a, a))
                                : cov(a, a);
    u.stddev[keep[a]] = std::sqrt(variance);
  }
  u.t_quantile = StudentT975(u.degrees_of_freedom);
  u.status = Uncertainty::Status::kOk;
  return u;
}

}  // namespace phri::identification::internal
