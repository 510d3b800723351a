// The shared uncertainty core (identification/internal/uncertainty.h) on linear least squares,
// where the covariance, the null directions and the Student t quantile are known in closed form.
#include "internal/uncertainty.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace phri::identification::internal {
namespace {

// Columns 1, t, t² on t = 0..1 (N rows), badly scaled: column 2 multiplied by 1e4.
Eigen::MatrixXd Regressors(int rows) {
  Eigen::MatrixXd J(rows, 3);
  for (int k = 0; k < rows; ++k) {
    const double t = static_cast<double>(k) / (rows - 1);
    J(k, 0) = 1.0;
    J(k, 1) = t;
    J(k, 2) = 1e4 * t * t;
  }
  return J;
}

TEST(UncertaintyCore, CovarianceIsResidualVarianceTimesInverseNormalMatrixInBothForms) {
  const Eigen::MatrixXd J = Regressors(50);
  const double ssr = 2.35;
  const Eigen::MatrixXd expected = ssr / (50 - 3) * (J.transpose() * J).inverse();
  for (CovarianceForm form : {CovarianceForm::kNormalisedSvd, CovarianceForm::kNormalEquations}) {
    UncertaintyOptions options;
    options.covariance = form;
    const Uncertainty u = EstimateUncertainty(J, {0, 1, 2}, ssr, options);
    ASSERT_TRUE(u.available());
    EXPECT_EQ(u.rank, 3);
    EXPECT_EQ(u.degrees_of_freedom, 47);
    EXPECT_DOUBLE_EQ(u.residual_variance, ssr / 47);
    EXPECT_TRUE(std::isfinite(u.condition_number));
    for (int a = 0; a < 3; ++a) {
      EXPECT_TRUE(u.identifiable[a]);
      EXPECT_NEAR(u.stddev[a], std::sqrt(expected(a, a)), 1e-9 * std::sqrt(expected(a, a)));
      EXPECT_NEAR(u.correlation(a, a), 1.0, 1e-12);
      for (int b = 0; b < 3; ++b) {
        EXPECT_NEAR(u.covariance(a, b), expected(a, b), 1e-9 * std::abs(expected(a, a)));
      }
    }
  }
}

TEST(UncertaintyCore, CollinearAndNullColumnsAreNotIdentifiable) {
  Eigen::MatrixXd J = Regressors(30);
  J.conservativeResize(Eigen::NoChange, 5);
  J.col(3) = -2.0 * J.col(1);  // a second parameter with the same effect as column 1
  J.col(4).setZero();          // a parameter the residuals do not depend on
  const Uncertainty u = EstimateUncertainty(J, {0, 1, 2, 3, 4}, 1.0, UncertaintyOptions{});
  ASSERT_TRUE(u.available());
  EXPECT_EQ((std::vector<bool>(u.identifiable.begin(), u.identifiable.end())),
            (std::vector<bool>{true, false, true, false, false}));
  EXPECT_EQ(u.rank, 3);
  EXPECT_TRUE(std::isinf(u.condition_number));
  EXPECT_EQ(u.degrees_of_freedom, 30 - 2);  // p: the identifiable columns only
  EXPECT_TRUE(std::isnan(u.stddev[1]));
  EXPECT_TRUE(std::isnan(u.covariance(0, 3)));
  EXPECT_TRUE(std::isfinite(u.stddev[0]));
}

TEST(UncertaintyCore, OnlyTheChosenColumnsAndExtraParametersCount) {
  const Eigen::MatrixXd J = Regressors(6);
  UncertaintyOptions options;
  options.extra_estimated = 1;  // e.g. a delay, not a column of J
  const Uncertainty u = EstimateUncertainty(J, {2, 0}, 1.0, options);
  ASSERT_TRUE(u.available());
  EXPECT_EQ(u.stddev.size(), 2);
  EXPECT_EQ(u.degrees_of_freedom, 6 - 3);
  EXPECT_DOUBLE_EQ(u.t_quantile, StudentT975(3));

  options.extra_estimated = 4;
  EXPECT_EQ(EstimateUncertainty(J, {2, 0}, 1.0, options).status,
            Uncertainty::Status::kTooFewResiduals);
  EXPECT_EQ(EstimateUncertainty(J, {}, 1.0, options).status, Uncertainty::Status::kNoColumns);
  EXPECT_EQ(
      EstimateUncertainty(Eigen::MatrixXd::Zero(6, 2), {0, 1}, 1.0, UncertaintyOptions{}).status,
      Uncertainty::Status::kNoIdentifiable);
}

TEST(UncertaintyCore, StudentQuantileApproachesTheNormalOne) {
  EXPECT_NEAR(StudentT975(10), 2.228, 2e-3);  // tables: 2.2281
  EXPECT_NEAR(StudentT975(30), 2.042, 1e-3);  // 2.0423
  EXPECT_NEAR(StudentT975(100000), 1.95996, 1e-4);
  EXPECT_TRUE(std::isnan(StudentT975(0)));
  const Interval ci = SymmetricInterval(1.0, 0.5, 2.0);
  EXPECT_DOUBLE_EQ(ci.lower, 0.0);
  EXPECT_DOUBLE_EQ(ci.upper, 2.0);
}

}  // namespace
}  // namespace phri::identification::internal
