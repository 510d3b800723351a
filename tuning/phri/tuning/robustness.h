// Robust tuning: the robots a candidate is tried on besides the nominal one.
//
// Gains tuned on one estimate of φ should survive the real robot. The identification gives φ̂
// with a covariance Σ; we draw φ = φ̂ + L z, z ~ N(0, I) from a seeded generator, L a square root
// of Σ (Cholesky when Σ is positive definite, else the symmetric square root V √max(Λ, 0) of its
// eigen-decomposition, so a rank-deficient covariance — fixed or unidentifiable parameters, whose
// NaN rows the identification leaves — still works), and redraw any sample with φ1 or φ2 ≤ 0
// (they divide, eq. 33). A payload variant scales the inertia terms φ1 and φ2 by a factor (a
// heavier load: more mass and rotational inertia for the same motors). Variant 0 is always the
// nominal φ̂; then each payload factor ≠ 1 on φ̂, then the φ samples (each with payload 1).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "phri/model/robot_dynamics.h"

namespace phri::tuning {

using Matrix6 = Eigen::Matrix<double, RobotParams::kSize, RobotParams::kSize>;

struct RobustnessOptions {
  bool enabled = false;
  int phi_samples = 0;                  // draws of φ from the covariance
  std::vector<double> payload_factors;  // e.g. {1.5}: φ1, φ2 × 1.5
  std::uint64_t seed = 7;               // of the φ draws
  double covariance_scale = 1.0;        // Σ × this (inflate a too-optimistic covariance)

  bool IsValid(std::string* error = nullptr) const;
};

struct PlantVariant {
  std::string label;  // "nominal", "payload×1.5", "phi#2"
  RobotParams phi;
};

/// The plants of the bank. Without robustness (or without a covariance for the φ draws) only the
/// ones that can be built: always the nominal. Throws std::invalid_argument when phi samples are
/// asked for but `covariance` is unset or has a negative eigenvalue beyond round-off, or when a
/// valid sample cannot be drawn in 1000 tries.
std::vector<PlantVariant> MakePlantVariants(const RobotParams& nominal,
                                            const std::optional<Matrix6>& covariance,
                                            const RobustnessOptions& options);

/// `phi` carrying a payload: the inertia terms φ1, φ2 × `factor` (eq. 33).
RobotParams WithPayload(RobotParams phi, double factor);

/// A square root L of a symmetric positive semi-definite matrix (L Lᵀ = Σ). NaN entries count as 0
/// (unidentified parameters). Throws std::invalid_argument if Σ is not symmetric PSD.
Matrix6 CovarianceSquareRoot(const Matrix6& covariance);

}  // namespace phri::tuning
