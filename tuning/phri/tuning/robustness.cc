#include "phri/tuning/robustness.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

#include "phri/sim/random.h"
#include "phri/util/number_format.h"

namespace phri::tuning {

bool RobustnessOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (phi_samples < 0 || phi_samples > 100000) return fail("phi_samples must be in [0, 100000]");
  for (double f : payload_factors) {
    if (!(f > 0.0) || !std::isfinite(f)) {
      return fail("payload factor " + FormatShortest(f) + " must be finite and > 0");
    }
  }
  if (!(covariance_scale > 0.0) || !std::isfinite(covariance_scale)) {
    return fail("covariance_scale must be finite and > 0");
  }
  return true;
}

RobotParams WithPayload(RobotParams phi, double factor) {
  phi.phi[0] *= factor;
  phi.phi[1] *= factor;
  return phi;
}

Matrix6 CovarianceSquareRoot(const Matrix6& covariance) {
  Matrix6 c = covariance.unaryExpr([](double v) { return std::isnan(v) ? 0.0 : v; });
  if (!c.allFinite()) throw std::invalid_argument("the φ covariance has infinite entries");
  const double scale = std::max(c.cwiseAbs().maxCoeff(), 1e-300);
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw std::invalid_argument("the φ covariance is not symmetric");
  }
  c = 0.5 * (c + c.transpose());
  Eigen::LLT<Matrix6> llt(c);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  Eigen::SelfAdjointEigenSolver<Matrix6> eig(c);
  const auto& lambda = eig.eigenvalues();
  if (lambda.minCoeff() < -1e-9 * std::max(lambda.maxCoeff(), 0.0) - 1e-300) {
    throw std::invalid_argument("the φ covariance is not positive semi-definite (eigenvalue " +
                                FormatShortest(lambda.minCoeff()) + ")");
  }
  return eig.eigenvectors() * lambda.cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         eig.eigenvectors().transpose();
}

std::vector<PlantVariant> MakePlantVariants(const RobotParams& nominal,
                                            const std::optional<Matrix6>& covariance,
                                            const RobustnessOptions& options) {
  std::vector<PlantVariant> variants = {{"nominal", nominal}};
  if (!options.enabled) return variants;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("robustness: " + error);
  for (double f : options.payload_factors) {
    if (f == 1.0) continue;
    variants.push_back({"payload×" + FormatShortest(f), WithPayload(nominal, f)});
  }
  if (options.phi_samples == 0) return variants;
  if (!covariance) {
    throw std::invalid_argument(
        "robustness: phi_samples > 0 needs the identification covariance of φ (an "
        "identification report with phi_std and correlation, or covariance)");
  }
  const Matrix6 l = CovarianceSquareRoot(*covariance * options.covariance_scale);
  Random rng(options.seed, /*stream=*/11);
  const Eigen::Matrix<double, 6, 1> mean = nominal.ToVector();
  for (int k = 1; k <= options.phi_samples; ++k) {
    bool drawn = false;
    for (int attempt = 0; attempt < 1000 && !drawn; ++attempt) {
      Eigen::Matrix<double, 6, 1> z;
      for (int i = 0; i < 6; ++i) z[i] = rng.Gaussian();
      const RobotParams p = RobotParams::FromVector(mean + l * z);
      if (p.IsValid()) {
        variants.push_back({"phi#" + std::to_string(k), p});
        drawn = true;
      }
    }
    if (!drawn) {
      throw std::invalid_argument(
          "robustness: could not draw a φ sample with φ1, φ2 > 0 in 1000 tries (the covariance "
          "is too wide for φ̂)");
    }
  }
  return variants;
}

}  // namespace phri::tuning
