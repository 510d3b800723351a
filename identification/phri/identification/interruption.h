// Stopping a long identification from outside: a host program (the Python module on Ctrl-C, a
// GUI's cancel button) sets a flag, and the fit ends at its next Ceres iteration with
// FitInterrupted instead of a result. The same contract as the tuner's `stop_requested`
// (tuning/phri/tuning/tuner.h), for the identification solvers; the Ceres side is
// identification/internal/ceres_interruption.h.
#pragma once

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>

namespace phri::identification {

struct FitInterruption {
  /// When set (it may be set from another thread), the running fit stops.
  const std::atomic<bool>* stop_requested = nullptr;
  /// Called after every Ceres iteration on the solving thread, before the flag is read: a host
  /// polls for its own stop events here (e.g. Python's signal handlers).
  std::function<void()> on_iteration;

  bool Requested() const {
    return stop_requested != nullptr && stop_requested->load(std::memory_order_relaxed);
  }
  /// What a solver calls after each iteration: the host's poll, then whether to stop.
  bool PollRequested() const {
    if (on_iteration) on_iteration();
    return Requested();
  }
};

/// Thrown by an identification that was asked to stop; no result exists.
class FitInterrupted : public std::runtime_error {
 public:
  explicit FitInterrupted(const std::string& what) : std::runtime_error(what + ": interrupted") {}
};

/// Throws FitInterrupted (naming `what`) when the stop was requested.
inline void ThrowIfInterrupted(const FitInterruption& interruption, const std::string& what) {
  if (interruption.Requested()) throw FitInterrupted(what);
}

}  // namespace phri::identification
