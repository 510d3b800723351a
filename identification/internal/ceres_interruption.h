// The Ceres side of FitInterruption (phri/identification/interruption.h), added to every fit by
// SolveLeastSquares (least_squares.h). Not installed: Ceres is a private dependency of the
// library.
#pragma once

#include <ceres/iteration_callback.h>

#include "phri/identification/interruption.h"

namespace phri::identification::internal {

/// Add to Solver::Options::callbacks: the solver aborts at the next iteration once a stop is
/// requested (the caller then calls ThrowIfInterrupted).
class FitInterruptionCallback : public ceres::IterationCallback {
 public:
  explicit FitInterruptionCallback(const FitInterruption& interruption)
      : interruption_(interruption) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return interruption_.PollRequested() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const FitInterruption& interruption_;
};

}  // namespace phri::identification::internal
