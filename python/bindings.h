// Shared pieces of the Python module's bindings (python/*.cc): the registration functions, the
// exception boundary and the zero-copy array helpers.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "phri/identification/interruption.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"

namespace phri::python {

namespace py = pybind11;

void RegisterConfig(py::module_& m);
void RegisterSimulation(py::module_& m);
void RegisterIdentification(py::module_& m);
void RegisterTuning(py::module_& m);
void RegisterController(py::module_& m);

/// A scenario / operator profile from a shipped name, a file (str or os.PathLike), a dict with
/// the file's keys, or the bound object itself (sim_bindings.cc).
Scenario ScenarioFromPython(const py::handle& value);
OperatorProfile OperatorFromPython(const py::handle& value);

/// A JSON text (a report, a manifest's part) as Python objects (json.loads).
inline py::object Json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

/// Runs `f` and turns every std::exception it throws into ValueError with the same message: for
/// the loaders and option checks, whose failures are bad input (a missing file, a bad key, an
/// out-of-bounds value), whatever exception type the C++ code uses for them.
template <class F>
auto InputBoundary(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const py::error_already_set&) {
    throw;
  } catch (const py::builtin_exception&) {
    throw;
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

/// Runs the identification `call` without the GIL and with `interruption` wired to Ctrl-C:
/// after every solver iteration the hook takes the GIL and runs Python's signal handlers, and a
/// KeyboardInterrupt (or any exception they raise) stops the fit, is kept, and is raised here
/// once the C++ call has unwound.
template <class F>
auto RunInterruptible(identification::FitInterruption* interruption, F&& call) -> decltype(call()) {
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> raised;
  interruption->stop_requested = &stop;
  interruption->on_iteration = [&] {
    py::gil_scoped_acquire acquire;
    if (raised || PyErr_CheckSignals() == 0) return;
    raised.emplace();  // fetches the pending Python error
    stop = true;
  };
  try {
    py::gil_scoped_release release;
    return call();
  } catch (const identification::FitInterrupted&) {
    if (!raised) throw;
    raised->restore();
    throw py::error_already_set();
  }
}

/// A 1-D float64 array viewing `data` without a copy; `owner` keeps the memory alive.
inline py::array_t<double> View(const std::vector<double>& data, const py::handle& owner) {
  return py::array_t<double>({static_cast<py::ssize_t>(data.size())}, {sizeof(double)}, data.data(),
                             owner);
}

/// Moves `value` to the heap and returns a capsule that owns it, for arrays that view its
/// members (View(…, capsule)).
template <class T>
std::pair<const T*, py::capsule> Own(T value) {
  auto owned = std::make_unique<T>(std::move(value));
  const T* pointer = owned.get();
  py::capsule capsule(owned.get(), [](void* p) { delete static_cast<T*>(p); });
  owned.release();
  return {pointer, std::move(capsule)};
}

/// A copy of a 1-D array-like as std::vector<double> (float64 after conversion); `what` names
/// it in the ValueError.
std::vector<double> ToVector(const py::handle& values, const std::string& what);

}  // namespace phri::python
